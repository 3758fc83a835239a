//! The dynamics terms, forward dynamics and one RK4 plant step: the Table 1 plant (as the
//! general chain and in the closed form of Appendix A), and sweeps over N (P = 1) and P
//! (N = 6).

mod support;

use basedamp::integrate::Rk4;
use basedamp::model::{BaseManipulator, SeedPaper};
use basedamp::sim::{CarriedTrigRk4, DrivenPlant, PlantStepper, Rk4Stepper};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::SVector;
use std::hint::black_box;
use support::{chain, state};

fn bench_model<M: BaseManipulator<N, P>, const N: usize, const P: usize>(
    c: &mut Criterion,
    label: &str,
    m: &M,
) {
    let s = state::<N, P>();
    let tau = SVector::<f64, N>::repeat(0.1);
    let fd = SVector::<f64, P>::zeros();
    c.bench_with_input(BenchmarkId::new("terms", label), &s, |b, s| {
        b.iter(|| m.terms(black_box(s)))
    });
    c.bench_with_input(BenchmarkId::new("mass_blocks", label), &s, |b, s| {
        b.iter(|| m.mass_blocks(black_box(&s.q), black_box(&s.xb)))
    });
    c.bench_with_input(BenchmarkId::new("bias_split", label), &s, |b, s| {
        b.iter(|| m.bias(black_box(s)))
    });
    c.bench_with_input(BenchmarkId::new("forward_dynamics", label), &s, |b, s| {
        b.iter(|| m.forward_dynamics(black_box(s), black_box(&tau), black_box(&fd)))
    });
    let sys = DrivenPlant::unexcited(m, tau);
    let rk = Rk4::new(1e-4);
    c.bench_with_input(BenchmarkId::new("rk4_step", label), &s, |b, s| {
        b.iter(|| {
            let mut x = black_box(*s);
            rk.step(&sys, 0.0, &mut x, 1e-4);
            x
        })
    });
}

/// The plant stepper's single step (as `sim::simulate` takes it); 1000 chained single
/// steps: the latency a simulation sees (each step waits for the last), where the
/// single-step rows let independent steps overlap; and the same 1000 steps in one call,
/// which a specialized stepper may carry work across.
fn bench_chained<M, S>(c: &mut Criterion, label: &str, m: &M, mut stepper: S)
where
    M: BaseManipulator<2, 1>,
    S: PlantStepper<M, 2, 1>,
{
    let s = state::<2, 1>();
    let tau = SVector::<f64, 2>::repeat(0.1);
    let fd = |_t: f64| SVector::<f64, 1>::zeros();
    c.bench_with_input(BenchmarkId::new("model_rk4_step", label), &s, |b, s| {
        b.iter(|| {
            let mut x = black_box(*s);
            stepper.steps(m, &mut x, 0.0, &tau, &fd, 1e-4, 1).unwrap();
            x
        })
    });
    c.bench_with_input(
        BenchmarkId::new("model_rk4_1000_chained", label),
        &s,
        |b, s| {
            b.iter(|| {
                let mut x = black_box(*s);
                for _ in 0..1000 {
                    stepper.steps(m, &mut x, 0.0, &tau, &fd, 1e-4, 1).unwrap();
                }
                x
            })
        },
    );
    c.bench_with_input(
        BenchmarkId::new("model_rk4_steps_1000", label),
        &s,
        |b, s| {
            b.iter(|| {
                let mut x = black_box(*s);
                stepper
                    .steps(m, &mut x, 0.0, &tau, &fd, 1e-4, 1000)
                    .unwrap();
                x
            })
        },
    );
}

macro_rules! sweep {
    ($c:expr; $(($n:literal, $p:literal)),*) => {
        $( bench_model(&mut *$c, concat!("N", $n, "_P", $p), &chain::<$n, $p>()); )*
    };
}

fn plant(c: &mut Criterion) {
    let (general, closed) = (
        SeedPaper::default().build().unwrap(),
        SeedPaper::default().closed_form().unwrap(),
    );
    bench_model(c, "table1", &general);
    bench_model(c, "appendix_a", &closed);
    bench_chained(c, "table1", &general, Rk4Stepper);
    bench_chained(c, "appendix_a", &closed, CarriedTrigRk4::new());
    sweep!(c; (1, 1), (2, 1), (4, 1), (8, 1), (16, 1), (32, 1), (6, 1), (6, 2), (6, 3));
}

criterion_group!(benches, plant);
criterion_main!(benches);
