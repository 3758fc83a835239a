//! One 25-rule TSK evaluation (fast bell powers against one `powf` per bell) and one ANFIS
//! epoch on the 441-sample reference surface.

mod support;

use basedamp::fuzzy::Tsk;
use basedamp::fuzzy::anfis::{AnfisOptions, train};
use basedamp::fuzzy::kernels::pow_abs_grid;
use basedamp::integrate::Flow;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use support::{naive_eval, reference_surface, trained_fis};

fn fuzzy(c: &mut Criterion) {
    let data = reference_surface();
    let initial = Tsk::<2, 5>::grid([[-1.0, 1.0], [-1.0, 1.0]]).unwrap();
    let trained = trained_fis();
    let x = [0.31, -0.47];
    assert!((trained.eval(&x) - naive_eval(&trained, &x)).abs() < 1e-12);
    let mut g = c.benchmark_group("fuzzy");
    g.bench_function("eval_25_rules", |b| b.iter(|| trained.eval(black_box(&x))));
    g.bench_function("eval_25_rules_naive_powf", |b| {
        b.iter(|| naive_eval(&trained, black_box(&x)))
    });
    g.bench_function("eval_25_rules_with_gradient", |b| {
        b.iter(|| trained.eval_with_gradient(black_box(&x)))
    });
    // The ten bell powers alone, batched and one `powf` each.
    let (bases, exps) = (
        [[0.31, 0.8, 1.7, 2.9, 0.05], [0.47, 1.2, 0.33, 3.1, 0.9]],
        [[4.1, 3.7, 4.4, 3.9, 4.2], [4.3, 3.8, 4.0, 4.6, 3.5]],
    );
    g.bench_function("pow_abs_grid_10", |b| {
        b.iter(|| pow_abs_grid(black_box(&bases), black_box(&exps)))
    });
    g.bench_function("powf_10", |b| {
        b.iter(|| {
            let (x, y) = (black_box(&bases), black_box(&exps));
            std::array::from_fn::<[f64; 5], 2, _>(|i| {
                std::array::from_fn(|m| x[i][m].powf(y[i][m]))
            })
        })
    });
    g.bench_function("eval_25_rules_integer_slopes", |b| {
        b.iter(|| initial.eval(black_box(&x)))
    });
    g.sample_size(20);
    g.bench_function("anfis_epoch_441", |b| {
        b.iter(|| {
            train(
                black_box(&initial),
                &data,
                None,
                &AnfisOptions {
                    epochs: 1,
                    ..Default::default()
                },
                |_: &_| Flow::Continue,
            )
        })
    });
    g.finish();
}

criterion_group!(benches, fuzzy);
criterion_main!(benches);
