//! The full 10 s step experiment: plant at 10 kHz, control at 1 kHz (one run with the
//! stabilizer, controllers trained beforehand), and the whole example's work (training
//! both fuzzy controllers and running both runs).

use basedamp::experiments::{PaperExperiment, StepPulse};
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
    g.bench_function("step_example_train_and_both_runs", |b| {
        b.iter(|| e.step().unwrap())
    });
    g.finish();
}

criterion_group!(benches, experiment);
criterion_main!(benches);
