//! The streamed sum of sines equals the direct sum, on a run's stage grid, at the coarse
//! grid's and the phasors' resetting boundaries, off the grid and backwards; and a run of the
//! loop under a sea state is the run under the same sea evaluated directly.

use basedamp::sim::{Excitation, SineComponent, SineSynthesis, Spectrum};
use nalgebra::{SVector, Vector1, Vector2};

/// `--sea 0.01,1`'s excitation: JONSWAP Hs 0.01 m, Tp 1 s, 200 N per metre, 256 sines.
fn sea() -> Excitation<1> {
    let s = Spectrum::Jonswap {
        hs: 0.01,
        tp: 1.0,
        gamma: 3.3,
    };
    Excitation::random(&s, Vector1::new(200.0), 256, 7).unwrap()
}

fn sines(e: &Excitation<1>) -> &[basedamp::sim::Sine<1>] {
    match e {
        Excitation::Sines(s) => s,
        _ => unreachable!("a random excitation is a sum of sines"),
    }
}

/// `Σ|a_k|`: the bound of the sum, the scale its rounding is relative to.
fn scale(e: &Excitation<1>) -> f64 {
    sines(e).iter().map(|s| s.amplitude[0].abs()).sum()
}

#[test]
fn streamed_sea_equals_the_direct_sum_along_a_long_run() {
    let e = sea();
    let (h, period) = (1e-4, 1e-3);
    // Read on the stage grid (as the loop does), and interpolated at each time.
    let fast = SineSynthesis::from_sines(sines(&e))
        .with_stage_grid(0.5 * h)
        .unwrap();
    let plain = SineSynthesis::from_sines(sines(&e));
    let a = scale(&e);
    // 100 s of RK4 stages at h = 1e-4 (times formed as the loop forms them); every 37th
    // stage against the direct sum (a sin per sine), every one streamed.
    let mut worst: f64 = 0.0;
    let mut compared = 0;
    let mut count = 0usize;
    for k in 0..100_000 {
        let t0 = k as f64 * period;
        for i in 0..10 {
            let ts = t0 + i as f64 * h;
            for t in [ts, ts + 0.5 * h, ts + 0.5 * h, ts + h] {
                let v = fast.at(t)[0][0];
                count += 1;
                if count.is_multiple_of(37) {
                    let d = e.force(t)[0];
                    worst = worst.max((v - d).abs() / a);
                    worst = worst.max((plain.at(t)[0][0] - d).abs() / a);
                    compared += 1;
                }
            }
        }
    }
    assert!(compared > 100_000);
    // The interpolation bound is 7e-15 of Σ|a|; rounding of the phasor rotations and of
    // the direct sum's own arguments (ω t ≈ 4e3 rad at 100 s) adds a few 1e-14.
    assert!(worst < 1e-12, "worst error {worst:e} of Σ|a| = {a}");
    eprintln!("streamed vs direct: worst {worst:.2e} of Σ|a| over {compared} stages");
}

#[test]
fn streamed_values_hold_at_the_coarse_and_reset_boundaries_and_off_the_grid() {
    let e = sea();
    let plain = SineSynthesis::from_sines(sines(&e));
    let grid = SineSynthesis::from_sines(sines(&e))
        .with_stage_grid(5e-5)
        .unwrap();
    let a = scale(&e);
    let dt = plain.coarse_step();
    // Coarse grid points, their neighbours one ulp and 1e-9 Δ either side, around the
    // phasors' exact resetting every 256 coarse steps (the 4th reset is at 1024 Δ).
    let mut times = Vec::new();
    for j in (1000..1050).chain(2040..2060) {
        let t = j as f64 * dt;
        for x in [
            t,
            t.next_down(),
            t.next_up(),
            t - 1e-9 * dt,
            t + 1e-9 * dt,
            t + 0.5 * dt,
        ] {
            times.push(x);
        }
    }
    for fast in [&plain, &grid] {
        for &t in &times {
            let (v, d) = (fast.at(t)[0][0], e.force(t)[0]);
            assert!((v - d).abs() < 1e-12 * a, "t = {t}: {v} vs {d}");
        }
    }
    // Backwards, behind the kept window (the stream restarted there), then a jump far
    // ahead, and irregular times.
    let irregular = [
        0.3,
        0.0,
        -2.5,
        1e4,
        1e4 + 0.123,
        0.7,
        3.0 * std::f64::consts::PI,
    ];
    for fast in [&plain, &grid] {
        for t in irregular {
            let (v, d) = (fast.at(t)[0][0], e.force(t)[0]);
            assert!((v - d).abs() < 1e-12 * a, "t = {t}: {v} vs {d}");
        }
    }
    // On the grid: its points, times within its snapping distance, and between points.
    for k in 0..5000 {
        let t = 20.0 + k as f64 * 5e-5 * [1.0, 1.0 + 1e-9, 1.0 - 3e-7, 1.37][k % 4];
        let (v, d) = (grid.at(t)[0][0], e.force(t)[0]);
        assert!((v - d).abs() < 1e-12 * a, "t = {t}: {v} vs {d}");
    }
    assert!(
        SineSynthesis::from_sines(sines(&e))
            .with_stage_grid(0.0)
            .is_err()
    );
}

#[test]
fn derivatives_are_streamed_sums_of_their_own() {
    // Two channels with sine and cosine parts, value and two derivatives.
    let comps: Vec<SineComponent<2>> = (0..300)
        .map(|k| SineComponent {
            omega: 0.3 + 0.01 * k as f64,
            phase: 0.37 * k as f64,
            sin: Vector2::new(1.0 / (1.0 + k as f64), 0.2),
            cos: Vector2::new(0.1, -0.5 / (1.0 + k as f64)),
        })
        .collect();
    let fast = SineSynthesis::<2, 3>::new(comps.iter().copied());
    let w_max: f64 = 3.29;
    for k in 0..20_000 {
        let t = 0.0137 * k as f64;
        let (s, d) = (fast.at(t), fast.direct(t));
        for order in 0..3 {
            // Σ|a| ω^order bounds the order's sum.
            let bound: f64 = comps
                .iter()
                .map(|c| (c.sin.abs() + c.cos.abs()).max() * c.omega.powi(order as i32))
                .sum();
            assert!(
                (s[order] - d[order]).amax() < 1e-12 * bound,
                "t = {t}, order {order}"
            );
        }
    }
    // The derivative orders are derivatives: a central difference of the value.
    let t = 12.3;
    let eps = 1e-4;
    let fd = (fast.direct(t + eps)[0] - fast.direct(t - eps)[0]) / (2.0 * eps);
    let scale: f64 = comps.iter().map(|c| c.omega * 1.2).sum();
    assert!((fd - fast.at(t)[1]).amax() < w_max.powi(3) * eps * eps * scale);
}

#[test]
fn a_run_under_a_streamed_sea_is_the_run_under_the_direct_sum() {
    use basedamp::control::{CompositeController, Pd, Stabilizer};
    use basedamp::model::{SeedPaper, State};
    use basedamp::reference::StepPulse;
    use basedamp::sim::{CarriedTrigRk4, LoopOptions, Testbed, simulate};
    use std::sync::Arc;
    let model = SeedPaper::default().closed_form().unwrap();
    let e = PaperSea::excitation(0.05);
    let direct = {
        let e = e.clone();
        Excitation::Custom(Arc::new(move |t| e.force(t)))
    };
    let run = |excitation: Excitation<1>| {
        let testbed = Testbed {
            timing: LoopOptions {
                duration: 3.0,
                ..LoopOptions::default()
            },
            excitation,
            ..Testbed::default()
        };
        let mut ctrl = CompositeController::new(
            &model,
            Pd::from_poles(8.0, 1.0),
            Stabilizer::damping(0.3).unwrap(),
        );
        simulate(
            &model,
            &mut CarriedTrigRk4::new(),
            &mut ctrl,
            &StepPulse::paper(SVector::zeros()),
            State::at_rest(Vector2::zeros(), SVector::zeros()),
            &testbed,
        )
        .unwrap()
    };
    let (fast, slow) = (run(e), run(direct));
    let peak = slow.iter().map(|s| s.state.xb[0].abs()).fold(0.0, f64::max);
    assert!(peak > 1e-4, "the sea moves the base ({peak:e} m)");
    for (a, b) in fast.iter().zip(&slow) {
        assert!((a.f_d[0] - b.f_d[0]).abs() < 1e-12 * 200.0);
        assert!((a.state.xb[0] - b.state.xb[0]).abs() < 1e-9 * peak);
        assert!((a.state.q - b.state.q).amax() < 1e-9);
    }
}

/// The step experiment's `--sea HS,1` excitation.
struct PaperSea;
impl PaperSea {
    fn excitation(hs: f64) -> Excitation<1> {
        let s = Spectrum::Jonswap {
            hs,
            tp: 1.0,
            gamma: 3.3,
        };
        Excitation::random(&s, Vector1::new(200.0), 256, 1).unwrap()
    }
}
