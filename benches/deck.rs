//! A plant on a moving support: one sample period (10 RK4 steps) of a 6-link arm on a 3-DOF
//! base, plain, on springs to a support at rest (the same result, asserted: the wrapper's
//! overhead), on springs to a moving support, and rigidly on the deck; and the mount force
//! beside the forward dynamics it follows.

mod support;

use basedamp::model::{BaseManipulator, MountLoad, Mounting, SupportState};
use basedamp::sim::{PlantStepper, Rk4Stepper, SupportStepper, no_excitation};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::SVector;
use std::hint::black_box;
use support::{chain, state};

fn heave(t: f64) -> SupportState<3> {
    let (w, a) = (2.5, 0.3);
    let (sin, cos) = (w * t).sin_cos();
    let mut s = SupportState::at_rest();
    s.position[0] = a * sin;
    s.velocity[0] = a * w * cos;
    s.acceleration[0] = -a * w * w * sin;
    s
}

fn period<S: PlantStepper<M, 6, 3>, M>(stepper: &mut S, m: &M) -> basedamp::model::State<6, 3> {
    let mut x = black_box(state::<6, 3>());
    let tau = SVector::<f64, 6>::repeat(0.1);
    stepper
        .steps(m, &mut x, 0.0, &tau, &no_excitation::<3>, 1e-4, 10)
        .unwrap();
    x
}

fn bench(c: &mut Criterion) {
    let m = chain::<6, 3>();
    let at_rest = Mounting::fixed();
    assert_eq!(
        period(&mut Rk4Stepper, &m),
        period(&mut SupportStepper::new(at_rest), &m),
        "springs to a support at rest are the plain plant"
    );
    let mut g = c.benchmark_group("support_period_6x3");
    g.bench_function("plain", |b| b.iter(|| period(&mut Rk4Stepper, &m)));
    g.bench_function("springs_at_rest", |b| {
        b.iter(|| period(&mut SupportStepper::new(at_rest), &m))
    });
    g.bench_function("springs_moving", |b| {
        b.iter(|| period(&mut SupportStepper::new(Mounting::Springs(&heave)), &m))
    });
    g.bench_function("rigid_deck", |b| {
        b.iter(|| period(&mut SupportStepper::new(Mounting::Rigid(&heave)), &m))
    });
    g.finish();
    let s = state::<6, 3>();
    let tau = SVector::<f64, 6>::repeat(0.1);
    let acc = m.forward_dynamics(&s, &tau, &SVector::zeros());
    let mut g = c.benchmark_group("mount_6x3");
    g.bench_function("forward_dynamics", |b| {
        b.iter(|| m.forward_dynamics(black_box(&s), black_box(&tau), &SVector::zeros()))
    });
    g.bench_function("mount_force", |b| {
        b.iter(|| m.mount_force(black_box(&s), black_box(&acc)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
