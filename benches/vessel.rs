//! The `vessel_arm` case: a 10 s run of a UR5 holding its tool in the world on a supply
//! vessel's deck (1 kHz control, 1 ms plant step — the step the accuracy needs, as the test
//! `the_1_ms_plant_step_has_converged` shows), with compensation and deck-motion
//! prediction over 20 ms of latency. Real time is 10 s: the run's time against it is the
//! speed ratio (the target is ≥ 50×, a run ≤ 200 ms).
//!
//! The UR5 comes from `$BASEDAMP_URDF_DIR/ur5_robot.urdf` (chain to `ee_link`); without it the
//! built-in UR5-class URDF of the examples stands in, and the bench says so.

use basedamp::control::PredictorOptions;
use basedamp::experiments::vessel::{SeaDeck, VesselCase, supply_vessel_rao};
use basedamp::model::spatial::urdf::parse_arm_with_limits;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

const UR5_CLASS: &str = include_str!("../examples/common/ur5_class.urdf");

fn case() -> VesselCase {
    let text = std::env::var_os("BASEDAMP_URDF_DIR").and_then(|d| {
        std::fs::read_to_string(std::path::Path::new(&d).join("ur5_robot.urdf")).ok()
    });
    let (arm, limits) = match &text {
        Some(t) => parse_arm_with_limits::<6>(t, "ee_link").expect("the UR5 URDF parses"),
        None => {
            eprintln!("vessel bench: BASEDAMP_URDF_DIR not set, using the built-in UR5-class URDF");
            parse_arm_with_limits::<6>(UR5_CLASS, "tool").expect("the built-in URDF parses")
        }
    };
    VesselCase::ur5(arm, limits, 0.02, 10.0, 1.0)
        .expect("a valid case")
        .with_prediction(Some(PredictorOptions::default()))
}

fn vessel(c: &mut Criterion) {
    let case = case();
    // The case as the first version of the example placed it (5 m aft, 3 m to port), for a
    // comparison with builds from before the pedestal moved.
    let first = case
        .clone()
        .with_pedestal(nalgebra::Vector3::new(-5.0, 3.0, 2.0))
        .expect("a valid pedestal");
    let sea = SeaDeck::jonswap(&supply_vessel_rao(), (1.5, 9.0, 180.0), 200, 3).expect("a sea");
    let mut g = c.benchmark_group("vessel_arm");
    g.sample_size(10);
    g.bench_function("ur5_10s_1kHz_prediction", |b| {
        b.iter(|| black_box(case.run(&sea, |_, _| {}).expect("the run completes")))
    });
    g.bench_function("ur5_10s_1kHz_prediction_pedestal_-5_3_2", |b| {
        b.iter(|| black_box(first.run(&sea, |_, _| {}).expect("the run completes")))
    });
    g.finish();
}

criterion_group!(benches, vessel);
criterion_main!(benches);
