//! Sea-state synthesis: the 10 s step-pulse run under `step_experiment --sea 0.01,1`'s
//! excitation against the same run unexcited (ideal loop and test-bed preset), and the
//! cost of a run's worth of deck motion or excitation against the number of sinusoids.

use basedamp::experiments::PaperExperiment;
use basedamp::model::{State, SupportMotion};
use basedamp::reference::StepPulse;
use basedamp::sim::seakeeping::{DeckMotion, Dof, ParametricRao, Resonance, SeaState};
use basedamp::sim::{Excitation, SineSynthesis, Spectrum};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::{SVector, Vector2};
use std::hint::black_box;
use std::sync::Arc;

/// `--sea 0.01,1` with the default seed: JONSWAP Hs 0.01 m, Tp 1 s, γ 3.3, 200 N/m, 256 sines.
fn sea_force() -> Excitation<1> {
    let s = Spectrum::Jonswap {
        hs: 0.01,
        tp: 1.0,
        gamma: 3.3,
    };
    Excitation::random(&s, SVector::repeat(200.0), 256, 1).unwrap()
}

fn step_runs(c: &mut Criterion) {
    let e = PaperExperiment::default();
    let tracking = e.fuzzy_tracking().unwrap();
    let traj = StepPulse::paper(SVector::zeros());
    let x0 = State::at_rest(Vector2::zeros(), SVector::zeros());
    let with_sea = |e: &PaperExperiment| {
        let mut sea = e.clone();
        sea.bench.excitation = sea_force();
        sea
    };
    let mut g = c.benchmark_group("sea_step_10s");
    g.sample_size(10);
    for (name, base) in [("ideal", e.clone()), ("testbed", e.clone().with_testbed())] {
        let sea = with_sea(&base);
        g.bench_function(format!("{name}_unexcited"), |b| {
            b.iter(|| base.run(&tracking, &traj, x0, 10.0, true).unwrap())
        });
        g.bench_function(format!("{name}_sea_streamed"), |b| {
            b.iter(|| sea.run(&tracking, &traj, x0, 10.0, true).unwrap())
        });
    }
    // The direct sum (a sin per sine per stage, as before the streaming), over 1 s: the same
    // run as the streamed one, to the streaming's rounding.
    let sea = with_sea(&e);
    let force = sea_force();
    let mut direct = e.clone();
    direct.bench.excitation = Excitation::Custom(Arc::new(move |t| force.force(t)));
    let (a, b) = (
        sea.run(&tracking, &traj, x0, 1.0, true).unwrap(),
        direct.run(&tracking, &traj, x0, 1.0, true).unwrap(),
    );
    assert_eq!(a.len(), b.len());
    for (sa, sb) in a.iter().zip(&b) {
        assert!((sa.state.xb - sb.state.xb).amax() < 1e-12);
        assert!((sa.state.q - sb.state.q).amax() < 1e-9);
    }
    g.bench_function("ideal_sea_direct_1s", |b| {
        b.iter(|| direct.run(&tracking, &traj, x0, 1.0, true).unwrap())
    });
    g.bench_function("ideal_sea_streamed_1s", |b| {
        b.iter(|| sea.run(&tracking, &traj, x0, 1.0, true).unwrap())
    });
    g.finish();
}

/// A 10 s run's evaluations (RK4 stages at h = 1e-4: t, t + h/2 twice, t + h, read on the
/// stage grid as the loop reads them), the synthesis built inside (part of a run's cost).
fn sweep<M, F: Fn() -> M>(build: F, eval: impl Fn(&M, f64) -> f64) -> f64 {
    let m = build();
    let h = 1e-4;
    let mut acc = 0.0;
    for k in 0..100_000 {
        let t = k as f64 * h;
        for s in [t, t + 0.5 * h, t + 0.5 * h, t + h] {
            acc += eval(&m, black_box(s));
        }
    }
    acc
}

fn components(c: &mut Criterion) {
    let vessel = ParametricRao {
        heave: Resonance {
            natural_period: 8.0,
            damping_ratio: 0.3,
        },
        roll: Resonance {
            natural_period: 10.0,
            damping_ratio: 0.1,
        },
        pitch: Resonance {
            natural_period: 7.0,
            damping_ratio: 0.25,
        },
    };
    let mut g = c.benchmark_group("sea_synthesis_10s");
    g.sample_size(10);
    for k in [64, 256, 1024, 4096] {
        let sea = SeaState {
            spectrum: Spectrum::Jonswap {
                hs: 2.0,
                tp: 8.0,
                gamma: 3.3,
            },
            heading: 150.0,
            components: k,
            seed: 4,
        };
        g.bench_with_input(BenchmarkId::new("deck_motion", k), &sea, |b, sea| {
            b.iter(|| {
                sweep(
                    || {
                        DeckMotion::new(&vessel, [Dof::Heave, Dof::Roll, Dof::Pitch], sea)
                            .unwrap()
                            .with_stage_grid(5e-5)
                            .unwrap()
                    },
                    |m, t| m.at(t).acceleration[1],
                )
            })
        });
        let s = Spectrum::Jonswap {
            hs: 0.01,
            tp: 1.0,
            gamma: 3.3,
        };
        let force = Excitation::<1>::random(&s, SVector::repeat(200.0), k, 1).unwrap();
        let Excitation::Sines(sines) = &force else {
            unreachable!("a random excitation is a sum of sines")
        };
        g.bench_with_input(BenchmarkId::new("sea_force", k), sines, |b, sines| {
            b.iter(|| {
                sweep(
                    || {
                        SineSynthesis::from_sines(sines)
                            .with_stage_grid(5e-5)
                            .unwrap()
                    },
                    |m, t| m.at(t)[0][0],
                )
            })
        });
    }
    g.finish();
}

criterion_group!(benches, step_runs, components);
criterion_main!(benches);
