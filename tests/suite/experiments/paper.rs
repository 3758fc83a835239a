//! `PaperExperiment` in its three parts (plant, design, bench): every field reaches the
//! runs, the timing's durations are the runs' lengths, and a setting in which a field
//! cannot apply is refused naming it.

use basedamp::control::Stabilizer;
use basedamp::experiments::{
    BaseRate, ExperimentError, JointFriction, PaperExperiment, PaperSample, Structure,
};
use basedamp::fuzzy::FuzzyTracking;
use basedamp::model::State;
use basedamp::presets::Rocking;
use basedamp::reference::StepPulse;
use basedamp::sim::Excitation;
use nalgebra::{SVector, Vector1, Vector2};

/// The paper's setting with few ANFIS epochs, so that retraining is cheap.
fn quick() -> PaperExperiment {
    let mut e = PaperExperiment::default();
    e.design.anfis_epochs = 3;
    e
}

/// The stabilized run over the first pulse (0.5 s) with controllers `tracking`.
fn first_pulse(e: &PaperExperiment, tracking: &FuzzyTracking<2, 5>) -> Vec<PaperSample> {
    let x0 = State::at_rest(Vector2::zeros(), Vector1::zeros());
    e.run(tracking, &StepPulse::paper(SVector::zeros()), x0, 0.5, true)
        .unwrap()
}

/// A changed duration changes the run's length and nothing else: the shorter run is the
/// longer one's beginning, sample for sample (issue 22: the durations were fixed at the
/// paper's 10 s and 4 s whatever the timing said).
#[test]
fn the_timings_durations_are_the_runs_lengths() {
    let e = quick();
    let tracking = e.fuzzy_tracking().unwrap();
    let step = e.step_with(&tracking).unwrap();
    let circle = e.circle_with(&tracking).unwrap();
    // The paper's lengths at 1 kHz, both ends included.
    assert_eq!((step.with.len(), circle.with.len()), (10_001, 4_001));
    let mut other = e.clone();
    other.bench.timing.step_duration = 8.5;
    other.bench.timing.circle_duration = 6.0;
    let short = other.step_with(&tracking).unwrap();
    assert_eq!((short.with.len(), short.without.len()), (8_501, 8_501));
    assert!(short.with[..] == step.with[..8_501] && short.without[..] == step.without[..8_501]);
    let long = other.circle_with(&tracking).unwrap();
    assert_eq!(long.with.len(), 6_001);
    assert!(long.with[..4_001] == circle.with[..]);
}

/// One change to each field of the three parts; each must change the stabilized run.
type Change = (&'static str, fn(&mut PaperExperiment));

#[test]
fn every_field_of_plant_design_and_bench_changes_the_run() {
    let base = quick();
    let tracking = base.fuzzy_tracking().unwrap();
    let reference = first_pulse(&base, &tracking);
    let changes: [Change; 13] = [
        ("plant.table1", |e| e.plant.table1.kb = 900.0),
        ("plant.payload", |e| e.plant.payload = 0.2),
        ("plant.friction", |e| {
            e.plant.friction = Some(JointFriction {
                viscous: 0.002,
                coulomb: 0.005,
                sharpness: 100.0,
            })
        }),
        ("plant.rocking", |e| {
            e.plant.rocking = Some(Rocking::default())
        }),
        ("design.stabilizer", |e| {
            e.design.stabilizer = Stabilizer::off()
        }),
        ("design.structure", |e| {
            e.design.structure = Structure::AddOn
        }),
        ("design.base_rate, filtered difference", |e| {
            e.design.base_rate = BaseRate::FilteredDifference { cutoff: 60.0 };
            e.bench.sensors.base_rate = None;
        }),
        ("design.base_rate, Kalman", |e| {
            e.design.base_rate = BaseRate::Kalman { process_noise: 0.5 };
            e.bench.sensors.base_rate = None;
        }),
        ("bench.timing.sample_rate", |e| {
            e.bench.timing.sample_rate = 500.0
        }),
        ("bench.timing.plant_step", |e| {
            e.bench.timing.plant_step = 5e-5
        }),
        ("bench.excitation", |e| {
            e.bench.excitation = Excitation::sinusoid(Vector1::new(2.0), 2.4, 0.0).unwrap()
        }),
        ("bench.actuators", |e| {
            e.bench.actuators.lag = SVector::repeat(0.01)
        }),
        ("bench.sensors", |e| {
            e.bench.sensors.encoder_resolution = Some(std::f64::consts::TAU / 4096.0)
        }),
    ];
    for (name, change) in changes {
        let mut e = base.clone();
        change(&mut e);
        assert!(
            first_pulse(&e, &tracking) != reference,
            "{name} has no effect"
        );
    }
    // The tracking controllers' design: each change retrains them.
    let retrained: [Change; 3] = [
        ("design.slow_omega", |e| e.design.slow_omega = 6.0),
        ("design.slow_limit", |e| e.design.slow_limit = 30.0),
        ("design.anfis_epochs", |e| e.design.anfis_epochs = 4),
    ];
    for (name, change) in retrained {
        let mut e = base.clone();
        change(&mut e);
        let tracking = e.fuzzy_tracking().unwrap();
        assert!(
            first_pulse(&e, &tracking) != reference,
            "{name} has no effect"
        );
    }
}

/// Where a field cannot apply, the setting is refused before any work, the error naming it.
#[test]
fn settings_in_which_a_field_cannot_apply_are_refused_naming_it() {
    let e = quick();
    e.validate().unwrap();
    e.clone().with_testbed().validate().unwrap();
    let refused = |change: fn(&mut PaperExperiment)| {
        let mut bad = e.clone();
        change(&mut bad);
        bad.validate().unwrap_err()
    };
    let parameter = |err: ExperimentError| match err {
        ExperimentError::Parameter(p) => (p.name, p.value),
        other => panic!("{other:?}"),
    };
    // Runs shorter than what the experiments measure (the step's windows end at 8 s, the
    // circle's sweep takes 3 s).
    assert_eq!(
        parameter(refused(|e| e.bench.timing.step_duration = 7.9)),
        ("PaperTiming::step_duration (s)", 7.9)
    );
    assert_eq!(
        parameter(refused(|e| e.bench.timing.circle_duration = 2.9)),
        ("PaperTiming::circle_duration (s)", 2.9)
    );
    assert_eq!(
        parameter(refused(|e| e.bench.timing.step_duration = f64::INFINITY)).0,
        "PaperTiming::step_duration (s)"
    );
    let inapplicable = |err: ExperimentError| match err {
        ExperimentError::Inapplicable { option, .. } => {
            assert!(err.to_string().contains(option), "{err}");
            option
        }
        other => panic!("{other:?}"),
    };
    assert_eq!(
        inapplicable(refused(|e| e.bench.sensors.base_rate = None)),
        "BaseRate::Measured"
    );
    assert_eq!(
        inapplicable(refused(|e| {
            e.design.base_rate = BaseRate::Kalman { process_noise: 0.5 }
        })),
        "Sensors::base_rate"
    );
    assert_eq!(
        inapplicable(refused(|e| {
            e.plant.rocking = Some(Rocking::default());
            e.plant.table1.static_equilibrium_origin = false;
        })),
        "PaperPlant::rocking"
    );
    // The experiments refuse them too, with the same error.
    let tracking = e.fuzzy_tracking().unwrap();
    let mut short = e.clone();
    short.bench.timing.step_duration = 7.9;
    assert_eq!(
        short.step_with(&tracking).unwrap_err(),
        short.validate().unwrap_err()
    );
}
