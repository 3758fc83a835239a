//! One 25-rule TSK evaluation and one ANFIS epoch on the 441-sample reference surface.

use basedamp::fuzzy::Tsk;
use basedamp::fuzzy::anfis::{AnfisOptions, Dataset, train};
use basedamp::integrate::Flow;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn reference() -> Dataset<2> {
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for i in 0..21 {
        for j in 0..21 {
            let (e, ed) = (-1.0 + 0.1 * i as f64, -1.0 + 0.1 * j as f64);
            xs.push([e, ed]);
            ys.push(1.5 * (2.0 * e).tanh() + 0.8 * ed.tanh());
        }
    }
    Dataset::new(xs, ys).unwrap()
}

fn fuzzy(c: &mut Criterion) {
    let data = reference();
    let initial = Tsk::<2, 5>::grid([[-1.0, 1.0], [-1.0, 1.0]]).unwrap();
    // A trained system: slopes no longer integers, as after ANFIS.
    let trained = train(
        &initial,
        &data,
        None,
        &AnfisOptions {
            epochs: 20,
            ..Default::default()
        },
        |_: &_| Flow::Continue,
    )
    .unwrap()
    .system;
    let mut g = c.benchmark_group("fuzzy");
    g.bench_function("eval_25_rules_trained", |b| {
        b.iter(|| trained.eval(black_box(&[0.31, -0.47])))
    });
    g.bench_function("eval_25_rules_integer_b", |b| {
        b.iter(|| initial.eval(black_box(&[0.31, -0.47])))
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
