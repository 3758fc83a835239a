//! Dynamics terms, forward dynamics and one RK4 plant step.

use basedamp::integrate::{DrivenPlant, Rk4};
use basedamp::model::{
    BaseJoint, BaseManipulator, Link, PlanarArmOnBase, PlanarBase, SeedPaper, State,
};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{SMatrix, SVector, Vector2};
use std::hint::black_box;

fn chain<const N: usize, const P: usize>() -> PlanarArmOnBase<N, P> {
    let links = [Link::uniform_rod(0.3, 1.0); N];
    let joints: [BaseJoint; P] = std::array::from_fn(|j| {
        if j % 2 == 0 {
            BaseJoint::Translation {
                direction: Vector2::new((j as f64).cos(), (j as f64).sin()),
            }
        } else {
            BaseJoint::Rotation {
                pivot: Vector2::new(0.1, 0.0),
            }
        }
    });
    let base = PlanarBase {
        joints,
        inertia: SMatrix::identity() * 3.0,
        damping: SMatrix::identity(),
        stiffness: SMatrix::identity() * 800.0,
        own_weight: SVector::zeros(),
        mount: Vector2::zeros(),
    };
    PlanarArmOnBase::new(links, base, Vector2::new(0.0, -9.81)).unwrap()
}

fn state<const N: usize, const P: usize>() -> State<N, P> {
    State {
        q: SVector::from_fn(|i, _| 0.3 + 0.1 * i as f64),
        xb: SVector::from_fn(|i, _| 0.01 * i as f64),
        qd: SVector::from_fn(|i, _| 0.5 - 0.2 * i as f64),
        xbd: SVector::from_fn(|i, _| 0.1 * i as f64),
    }
}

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
