//! One composite controller step (eq. 19 through eq. 9) against the literal baseline: the
//! Table 1 model with PD and with two 25-rule fuzzy slow parts (the literal step with the
//! library's fuzzy evaluation, and with the straightforward one), and sweeps over N and P.

mod support;

use basedamp::control::{CompositeController, Pd, Reference, Stabilizer};
use basedamp::model::{BaseManipulator, SeedPaper};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::SVector;
use std::hint::black_box;
use support::{NaiveFuzzy, chain, fuzzy_pair, literal_step, state};

fn bench_pd<M: BaseManipulator<N, P>, const N: usize, const P: usize>(
    c: &mut Criterion,
    label: &str,
    model: &M,
) {
    let s = state::<N, P>();
    let r = Reference::hold(SVector::<f64, N>::repeat(0.5));
    let st = Stabilizer::damping(0.7);
    let pd = Pd::from_poles(5.0, 1.0);
    let ctrl = CompositeController::new(model, pd, st);
    c.bench_with_input(BenchmarkId::new("composite_pd", label), &s, |b, s| {
        b.iter(|| ctrl.step(black_box(s), black_box(&r)))
    });
    c.bench_with_input(BenchmarkId::new("literal_pd", label), &s, |b, s| {
        b.iter(|| literal_step(model, &pd, &st, black_box(s), black_box(&r)))
    });
}

macro_rules! sweep {
    ($c:expr; $(($n:literal, $p:literal)),*) => {
        $( bench_pd(&mut *$c, concat!("N", $n, "_P", $p), &chain::<$n, $p>()); )*
    };
}

fn controller(c: &mut Criterion) {
    let plant = SeedPaper::default().build().unwrap();
    bench_pd(c, "table1", &plant);
    let fuzzy = fuzzy_pair();
    let s = state::<2, 1>();
    let r = Reference::hold(SVector::<f64, 2>::repeat(0.5));
    let st = Stabilizer::damping(0.7);
    let ctrl = CompositeController::new(&plant, &fuzzy, st);
    c.bench_function("composite_fuzzy/table1", |b| {
        b.iter(|| ctrl.step(black_box(&s), black_box(&r)))
    });
    c.bench_function("literal_fuzzy/table1", |b| {
        b.iter(|| literal_step(&plant, &fuzzy, &st, black_box(&s), black_box(&r)))
    });
    // The fully straightforward step: literal eqs. (5)–(9) and one powf per bell.
    let naive = NaiveFuzzy(&fuzzy);
    c.bench_function("literal_naive_fuzzy/table1", |b| {
        b.iter(|| literal_step(&plant, &naive, &st, black_box(&s), black_box(&r)))
    });
    let rel = CompositeController::new(
        &plant,
        &fuzzy,
        Stabilizer {
            relative_rate: true,
            ..st
        },
    );
    c.bench_function("composite_fuzzy_relative_rate/table1", |b| {
        b.iter(|| rel.step(black_box(&s), black_box(&r)))
    });
    let closed = SeedPaper::default().closed_form().unwrap();
    let ctrl = CompositeController::new(&closed, &fuzzy, st);
    c.bench_function("composite_fuzzy/appendix_a", |b| {
        b.iter(|| ctrl.step(black_box(&s), black_box(&r)))
    });
    c.bench_function("literal_fuzzy/appendix_a", |b| {
        b.iter(|| literal_step(&closed, &fuzzy, &st, black_box(&s), black_box(&r)))
    });
    sweep!(c; (1, 1), (2, 1), (4, 1), (8, 1), (16, 1), (32, 1), (6, 1), (6, 2), (6, 3));
}

criterion_group!(benches, controller);
criterion_main!(benches);
