//! The achieved damping in every run's CSV (issue 23): the column is the damping report the
//! controller itself gives at the end of the same run (the machinery behind the
//! experiments' `Report.damping` and the test bed's `RunEnd.damping`); a controller without
//! base damping has empty fields (absent, not NaN, and not a divergence); a request above
//! what the plant allows carries the warning in its row and in the summary.

use super::runs::step_study;
use basedamp::control::{CompositeController, Pd, Stabilizer};
use basedamp::model::State;
use basedamp::presets::DeckArm;
use basedamp::sim::observe::Record;
use basedamp::sim::{Rk4Stepper, simulate_with};
use basedamp::study::{
    Axis, ControllerFamily, ControllerSpec, DAMPING_METRICS, PlanarPlant, RunTable, ScenarioSpace,
    StepStudy, StudyOptions, run_study, summarize,
};
use nalgebra::SVector;

/// The field of `metric` in the row of `controller`.
fn field<'t>(table: &'t RunTable, controller: &str, metric: &str) -> &'t str {
    let (c, m) = (
        table.column("controller").unwrap(),
        table.column(metric).unwrap(),
    );
    let row = table.rows().iter().find(|r| r[c] == controller).unwrap();
    &row[m]
}

/// Guards the column against another source than the controller's own report, and the
/// absence of a value against NaN: Table 1 without a sea (the run is deterministic), the
/// stabilizer's column against the report of the same run done by hand with
/// `simulate_with`, bit for bit; the LQR (a law given by weights) reports an achieved
/// damping and no request; the undamped row has every damping field empty.
#[test]
fn the_achieved_damping_column_is_the_runs_own_report_and_empty_without_base_damping() {
    let mut study = step_study(1.0);
    study.sea = None;
    study.testbed.sensors = Default::default();
    study.base_rate = basedamp::study::BaseRateSource::Measured;
    let space = ScenarioSpace::new(
        vec![Axis::labels("controller", &["undamped", "stabilizer", "lqr"]).unwrap()],
        1,
        3,
    )
    .unwrap();
    let results = run_study(&space, &study, &StudyOptions::default(), &|| {}).unwrap();
    assert_eq!(results.diverged(), 0);
    let table = RunTable::parse(&results.csv()).unwrap();
    for m in DAMPING_METRICS {
        assert_eq!(field(&table, "undamped", m), "", "{m}");
        assert!(!field(&table, "stabilizer", m).is_empty(), "{m}");
    }
    // The same run by hand: the study's stabilizer family is the safe damping law at
    // ζ = 0.3 on the composite controller, tracking at the study's bandwidth.
    let truth = study.truth();
    let mut controller = CompositeController::new(
        truth,
        Pd::from_poles(study.tracking_omega, 1.0),
        Stabilizer::damping(0.3).unwrap(),
    );
    let end = simulate_with(
        truth,
        &mut Rk4Stepper,
        &mut controller,
        &study.reference(),
        State::at_rest(study.plant.posture, SVector::zeros()),
        &study.testbed,
        &mut Record::new(),
    )
    .unwrap();
    let report = end.damping.expect("the stabilizer reports its damping");
    let read = |m: &str| field(&table, "stabilizer", m).parse::<f64>().unwrap();
    assert_eq!(read(DAMPING_METRICS[0]), report.achieved);
    assert_eq!(Some(read(DAMPING_METRICS[1])), report.requested);
    assert_eq!(read(DAMPING_METRICS[2]), report.share);
    assert_eq!(read(DAMPING_METRICS[3]), 0.0, "{report}");
    assert!(
        report.achieved > 0.0 && report.achieved <= 0.3 + 1e-9,
        "{report}"
    );
    // The LQR: an achieved damping, no request (its law is given by weights).
    assert!(
        field(&table, "lqr", DAMPING_METRICS[0])
            .parse::<f64>()
            .unwrap()
            > 0.0
    );
    assert_eq!(field(&table, "lqr", DAMPING_METRICS[1]), "");
}

/// Guards the warning against a silent clamp: ζ = 0.3 asked of a 6 kg arm on a 200 kg
/// heaving and rolling platform, where the arm's authority does not allow it (issue 23's
/// ζ = 0.0097), is flagged in the run's row, and the summary per controller carries the
/// achieved damping and the share of runs warned.
#[test]
fn a_request_above_the_achievable_is_flagged_in_the_row_and_the_summary() {
    let deck = crate::common::platform();
    let plant = PlanarPlant {
        links: *deck.links(),
        base: *deck.base(),
        gravity: deck.gravity(),
        posture: DeckArm::start(),
    };
    let mut study = StepStudy::new(plant).unwrap();
    study.testbed.timing.duration = 1.5;
    study.testbed.timing.plant_step = 5e-4;
    study.settle = 0.5;
    study.controllers = vec![ControllerSpec {
        name: "stabilizer".into(),
        family: ControllerFamily::Stabilizer {
            zeta: 0.3,
            relative_rate: true,
        },
    }];
    let space = ScenarioSpace::new(
        vec![Axis::labels("controller", &["stabilizer"]).unwrap()],
        2,
        5,
    )
    .unwrap();
    let results = run_study(&space, &study, &StudyOptions::default(), &|| {}).unwrap();
    let table = RunTable::parse(&results.csv()).unwrap();
    let (a, w) = (
        table.column(DAMPING_METRICS[0]).unwrap(),
        table.column(DAMPING_METRICS[3]).unwrap(),
    );
    for r in table.rows() {
        let achieved: f64 = r[a].parse().unwrap();
        assert!(achieved < 0.1, "achieved {achieved}");
        assert_eq!(r[w], "1");
    }
    let summary = summarize(&table, &["controller"]).unwrap();
    let of = |m: &str| {
        summary
            .iter()
            .find(|s| s.metric == m)
            .and_then(|s| s.statistics)
            .unwrap()
    };
    assert!(of(DAMPING_METRICS[0]).max < 0.1);
    assert_eq!(of(DAMPING_METRICS[3]).mean, 1.0);
}
