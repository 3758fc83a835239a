//! The step study's streamed metrics equal the batch metrics of the recorded run, and a
//! run keeps nothing of its samples: its allocations and its peak memory do not grow with
//! its length.

use super::runs::{space, step_study, table1};
use crate::common::counting::{allocations_in, peak_bytes_in};
use basedamp::control::{CompositeController, Pd, Stabilizer};
use basedamp::experiments::metrics::{base_rms, rms, window};
use basedamp::model::State;
use basedamp::sim::observe::Record;
use basedamp::sim::{Excitation, LoopOptions, Rk4Stepper, Spectrum, Testbed, simulate_with};
use basedamp::study::{Experiment, PlantFamily, StepMetrics};
use nalgebra::{SVector, Vector1};

#[test]
fn streamed_metrics_equal_the_recorded_runs() {
    let plant = table1();
    let truth = plant.build(&Default::default()).unwrap();
    let testbed = Testbed {
        timing: LoopOptions {
            duration: 1.5,
            ..LoopOptions::default()
        },
        excitation: Excitation::random(
            &Spectrum::Jonswap {
                hs: 0.1,
                tp: 1.0,
                gamma: 3.3,
            },
            Vector1::new(200.0),
            64,
            3,
        )
        .unwrap(),
        ..Testbed::default()
    };
    let study = step_study(1.5);
    let reference = study.reference();
    let mut controller = CompositeController::new(
        &truth,
        Pd::from_poles(8.0, 1.0),
        Stabilizer::damping(0.3).unwrap(),
    );
    let settle = 0.55;
    let mut both = (Record::new(), StepMetrics::<2, 1>::new(settle));
    let x0 = State::at_rest(plant.posture, SVector::zeros());
    simulate_with(
        &truth,
        &mut Rk4Stepper,
        &mut controller,
        &reference,
        x0,
        &testbed,
        &mut both,
    )
    .unwrap();
    let (record, streamed) = both;
    let s = record.samples();
    let span = (settle, 1.5);
    let want = [
        base_rms(s, 0, span),
        rms(window(s, span.0, span.1).map(|x| x.error().norm())),
        rms(window(s, span.0, span.1).map(|x| (x.tip - x.tip_d).norm())),
        s.iter()
            .flat_map(|x| x.tau.iter().map(|t| t.abs()))
            .fold(0.0, f64::max),
    ];
    let got = streamed.values();
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() <= 1e-12 * w.abs(), "metric {k}: {g} vs {w}");
        assert!(w > 0.0);
    }
}

#[test]
fn a_runs_memory_does_not_grow_with_its_length() {
    let space = space(1);
    // The stabilized run at the larger sea (run 3: controller 'stabilizer', hs 0.1).
    let scenario = space.scenario(3);
    let measure = |duration: f64| {
        let study = step_study(duration);
        study.run(&scenario).unwrap();
        let mut peak = 0;
        let count = allocations_in(|| {
            peak = peak_bytes_in(|| {
                study.run(&scenario).unwrap();
            })
        });
        (count, peak)
    };
    let (short, long) = (measure(0.2), measure(0.8));
    assert_eq!(short.0, long.0, "allocations of a 0.2 s and a 0.8 s run");
    assert_eq!(short.1, long.1, "peak bytes of a 0.2 s and a 0.8 s run");
    // What a run holds: the sea's sinusoids, the delay line, the controller; no samples.
    assert!(long.1 < 16 * 1024, "peak {} bytes", long.1);
}
