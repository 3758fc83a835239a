//! Dynamics terms, forward dynamics and one RK4 plant step.

mod support;

use basedamp::integrate::{DrivenPlant, Rk4};
use basedamp::model::{BaseManipulator, PlanarArmOnBase, SeedPaper};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::SVector;
use std::hint::black_box;
use support::{chain, state};

fn bench_model<const N: usize, const P: usize>(
    c: &mut Criterion,
    name: &str,
    m: &PlanarArmOnBase<N, P>,
) {
    let s = state::<N, P>();
    let mut g = c.benchmark_group(name);
    g.bench_function("mass_blocks", |b| {
        b.iter(|| m.mass_blocks(black_box(&s.q), black_box(&s.xb)))
    });
    g.bench_function("bias", |b| b.iter(|| m.bias(black_box(&s))));
    let tau = SVector::<f64, N>::repeat(0.1);
    let fd = SVector::<f64, P>::zeros();
    g.bench_function("forward_dynamics", |b| {
        b.iter(|| m.forward_dynamics(black_box(&s), black_box(&tau), black_box(&fd)))
    });
    let sys = DrivenPlant::unexcited(m, tau);
    let rk = Rk4::new(1e-4);
    g.bench_function("rk4_step", |b| {
        b.iter(|| {
            let mut x = black_box(s);
            rk.step(&sys, 0.0, &mut x, 1e-4);
            x
        })
    });
    g.finish();
}

fn plant(c: &mut Criterion) {
    bench_model(c, "table1_2x1", &SeedPaper::default().build().unwrap());
    bench_model(c, "chain_6x3", &chain::<6, 3>());
}

criterion_group!(benches, plant);
criterion_main!(benches);
