//! One composite controller step (eq. 19 through eq. 9) with a PD slow part.

mod support;

use basedamp::control::{CompositeController, Pd, Reference, Stabilizer};
use basedamp::model::{BaseManipulator, SeedPaper};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::SVector;
use std::hint::black_box;
use support::{chain, state};

fn bench_step<M: BaseManipulator<N, P>, const N: usize, const P: usize>(
    c: &mut Criterion,
    name: &str,
    model: M,
) {
    let s = state::<N, P>();
    let r = Reference::hold(SVector::<f64, N>::repeat(0.5));
    let mut g = c.benchmark_group(name);
    for (label, st) in [
        ("pd_damping", Stabilizer::damping(0.7)),
        ("pd_pole_placement", Stabilizer::pole_placement(20.0, 0.7)),
        ("pd_off", Stabilizer::off()),
    ] {
        let ctrl = CompositeController::new(&model, Pd::from_poles(3.0, 1.0), st);
        g.bench_function(label, |b| {
            b.iter(|| ctrl.step(black_box(&s), black_box(&r)))
        });
    }
    g.finish();
}

fn controller(c: &mut Criterion) {
    bench_step(c, "controller_2x1", SeedPaper::default().build().unwrap());
    bench_step(c, "controller_6x3", chain::<6, 3>());
}

criterion_group!(benches, controller);
criterion_main!(benches);
