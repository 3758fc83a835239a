//! One composite controller step (eq. 19 through eq. 9) against the literal baseline: the
//! same controller written as eqs. (5)–(9) read, on stack matrices (`literal_*`: the full
//! 3×3 inverse for Table 1, the block-inversion formula for the sweeps) and on heap matrices
//! (`literal_heap_*`), asserted equal to the fast step in `tests/suite/control/baseline.rs`. Every row runs
//! at a state with the base moving (`x_b, ẋ_b ≠ 0`), where the fast control is not zero:
//! the Table 1 model with PD and with two 25-rule fuzzy slow parts (the literal step with the
//! library's fuzzy evaluation, and with the straightforward one), and sweeps over N and P.

mod support;

use basedamp::control::{CompositeController, FastGain, Pd, Stabilizer};
use basedamp::model::{BaseManipulator, SeedPaper};
use basedamp::reference::Reference;
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::SVector;
use std::hint::black_box;
use support::{
    NaiveFuzzy, chain, fuzzy_pair, literal_step, literal_step_3x3, literal_step_heap, moving_state,
};

fn bench_pd<M: BaseManipulator<N, P>, const N: usize, const P: usize>(
    c: &mut Criterion,
    label: &str,
    model: &M,
) {
    let s = moving_state::<N, P>();
    let r = Reference::hold(SVector::<f64, N>::repeat(0.5));
    // The paper's law, which the literal steps compute (no relative rate, no budget).
    let st = Stabilizer::paper(FastGain::Damping { zeta: 0.7 }).unwrap();
    let pd = Pd::from_poles(5.0, 1.0);
    let ctrl = CompositeController::new(model, pd, st);
    c.bench_with_input(BenchmarkId::new("composite_pd", label), &s, |b, s| {
        b.iter(|| ctrl.step(black_box(s), black_box(&r)))
    });
    c.bench_with_input(
        BenchmarkId::new("literal_blockwise_pd", label),
        &s,
        |b, s| b.iter(|| literal_step(model, &pd, &st, black_box(s), black_box(&r))),
    );
    c.bench_with_input(BenchmarkId::new("literal_heap_pd", label), &s, |b, s| {
        b.iter(|| literal_step_heap(model, &pd, &st, black_box(s), black_box(&r)))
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
    let s = moving_state::<2, 1>();
    let r = Reference::hold(SVector::<f64, 2>::repeat(0.5));
    // The paper's law, which the literal steps compute (no relative rate, no budget).
    let st = Stabilizer::paper(FastGain::Damping { zeta: 0.7 }).unwrap();
    let pd = Pd::from_poles(5.0, 1.0);
    c.bench_function("literal_pd/table1", |b| {
        b.iter(|| literal_step_3x3(&plant, &pd, &st, black_box(&s), black_box(&r)))
    });
    let fuzzy = fuzzy_pair();
    let ctrl = CompositeController::new(&plant, &fuzzy, st);
    c.bench_function("composite_fuzzy/table1", |b| {
        b.iter(|| ctrl.step(black_box(&s), black_box(&r)))
    });
    c.bench_function("literal_fuzzy/table1", |b| {
        b.iter(|| literal_step_3x3(&plant, &fuzzy, &st, black_box(&s), black_box(&r)))
    });
    c.bench_function("literal_blockwise_fuzzy/table1", |b| {
        b.iter(|| literal_step(&plant, &fuzzy, &st, black_box(&s), black_box(&r)))
    });
    c.bench_function("literal_heap_fuzzy/table1", |b| {
        b.iter(|| literal_step_heap(&plant, &fuzzy, &st, black_box(&s), black_box(&r)))
    });
    // The fully straightforward step: literal eqs. (5)–(9) and one powf per bell.
    let naive = NaiveFuzzy(&fuzzy);
    c.bench_function("literal_naive_fuzzy/table1", |b| {
        b.iter(|| literal_step_3x3(&plant, &naive, &st, black_box(&s), black_box(&r)))
    });
    let rel = CompositeController::new(&plant, &fuzzy, st.with_relative_rate(true));
    c.bench_function("composite_fuzzy_relative_rate/table1", |b| {
        b.iter(|| rel.step(black_box(&s), black_box(&r)))
    });
    let closed = SeedPaper::default().closed_form().unwrap();
    let ctrl = CompositeController::new(&closed, &fuzzy, st);
    c.bench_function("composite_fuzzy/appendix_a", |b| {
        b.iter(|| ctrl.step(black_box(&s), black_box(&r)))
    });
    c.bench_function("literal_fuzzy/appendix_a", |b| {
        b.iter(|| literal_step_3x3(&closed, &fuzzy, &st, black_box(&s), black_box(&r)))
    });
    sweep!(c; (1, 1), (2, 1), (4, 1), (8, 1), (16, 1), (32, 1), (6, 1), (6, 2), (6, 3));
}

criterion_group!(benches, controller);
criterion_main!(benches);
