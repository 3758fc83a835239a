//! The full 10 s step experiment: plant at 10 kHz, control at 1 kHz (one run with the
//! stabilizer, controllers trained beforehand), on the ideal loop and with the whole
//! test-bed preset, and the whole example's work (training both fuzzy controllers and
//! running both runs).

use basedamp::experiments::{BaseRate, PaperExperiment, StepPulse};
use basedamp::model::State;
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{SVector, Vector2};

fn experiment(c: &mut Criterion) {
    let e = PaperExperiment::default();
    let tracking = e.fuzzy_tracking().unwrap();
    let traj = StepPulse::paper(SVector::zeros());
    let x0 = State::at_rest(Vector2::zeros(), SVector::zeros());
    let mut g = c.benchmark_group("experiment");
    g.sample_size(10);
    g.bench_function("step_10s_one_run", |b| {
        b.iter(|| e.run(&tracking, &traj, x0, 10.0, true).unwrap())
    });
    // The whole test-bed preset: lag and delay (the plant stepped one plant step at a
    // time), friction (the general chain), a noisy displacement sensor, the filtered
    // difference, encoders; and the same with the Kalman estimate instead.
    let testbed = e.clone().with_testbed();
    g.bench_function("step_10s_one_run_testbed", |b| {
        b.iter(|| testbed.run(&tracking, &traj, x0, 10.0, true).unwrap())
    });
    let kalman = PaperExperiment {
        base_rate: BaseRate::Kalman { process_noise: 0.5 },
        ..testbed.clone()
    };
    g.bench_function("step_10s_one_run_testbed_kalman", |b| {
        b.iter(|| kalman.run(&tracking, &traj, x0, 10.0, true).unwrap())
    });
    g.bench_function("step_example_train_and_both_runs", |b| {
        b.iter(|| e.step().unwrap())
    });
    g.finish();
}

criterion_group!(benches, experiment);
criterion_main!(benches);
