//! The paper's experiments on the Table 1 plant: what physics guarantees, the metrics'
//! definitions on signals with known answers, and the closed loop's options.

mod paper;

use basedamp::control::{CompositeController, Pd, Stabilizer};
use basedamp::experiments::MetricRow;
use basedamp::experiments::metrics::*;
use basedamp::experiments::*;
use basedamp::model::{SeedPaper, State, TipKinematics};
use basedamp::reference::{JointSweep, StepPulse, Trajectory};
use basedamp::sim::SimulationError;
use basedamp::sim::{Actuators, LoopOptions, Rk4Stepper, Sample, Seen, Sensors, Testbed, simulate};
use nalgebra::{SVector, Vector1, Vector2, Vector3};

fn sample(t: f64, e2: f64, xb: f64, tip_err: f64) -> Sample<2, 1> {
    Sample {
        t,
        state: State {
            xb: Vector1::new(xb),
            ..State::at_rest(Vector2::new(0.0, -e2), Vector1::zeros())
        },
        q_d: Vector2::zeros(),
        tau_command: Vector2::zeros(),
        tau: Vector2::zeros(),
        diagnostics: (),
        f_d: Vector1::zeros(),
        tip: Vector3::new(tip_err, 0.0, 0.0),
        tip_d: Vector3::zeros(),
        seen: Seen::exact(&State::zeros()),
    }
}

#[test]
fn metrics_compute_their_definitions_on_known_signals() {
    let w = std::f64::consts::TAU * 5.0;
    let s: Vec<Sample<2, 1>> = (0..=10_000)
        .map(|k| {
            let t = k as f64 * 1e-3;
            // e₂ = 1 during the first 0.5 s after each whole second, 0.1 after; x_b a sine.
            let e2 = if t.fract() < 0.5 { 1.0 } else { 0.1 };
            sample(t, e2, 2.0 * (w * t).sin(), 0.03)
        })
        .collect();
    let switches: Vec<f64> = (0..=10).map(f64::from).collect();
    assert!((steady_state_error(&s, 1, (5.0, 8.0), &switches, 0.5) - 0.1).abs() < 1e-12);
    assert!(steady_state_error(&s, 1, (5.0, 8.0), &switches, 0.0) > 0.5);
    assert!((base_rms(&s, 0, (6.0, 7.0)) - 2.0 / 2f64.sqrt()).abs() < 1e-3);
    assert!((base_peak(&s, 0) - 2.0).abs() < 1e-6);
    assert!((normalized_base_rms(&s, 0, 4.0) - 0.5 / 2f64.sqrt()).abs() < 1e-3);
    assert!((normalized_tip_error(&s, 0.3) - 0.1).abs() < 1e-12);
    assert!((reduction(2.0, 0.5) - 75.0).abs() < 1e-12);
    assert_eq!(rms(std::iter::empty()), 0.0);
}

#[test]
fn trajectories_are_the_papers() {
    let p = StepPulse::paper(Vector2::zeros());
    assert_eq!(p.at(0.5).q, Vector2::new(1.0, 1.0));
    assert_eq!(p.at(1.5).q, Vector2::zeros());
    assert_eq!(p.at(2.0).q, Vector2::new(1.0, 1.0));
    assert_eq!(p.switch_times(3.0), vec![0.0, 1.0, 2.0, 3.0]);
    let c = JointSweep {
        start: Vector2::zeros(),
        sweep: std::f64::consts::TAU,
        duration: 3.0,
    };
    assert_eq!(c.at(0.0).q[0], 0.0);
    assert!((c.at(3.0).q[0] - std::f64::consts::TAU).abs() < 1e-12);
    assert_eq!(c.at(3.5).qd[0], 0.0);
    // Rates are the derivatives of the angles.
    for t in [0.3, 1.1, 2.2] {
        let h = 1e-6;
        let fd = (c.at(t + h).q[0] - c.at(t - h).q[0]) / (2.0 * h);
        let fdd = (c.at(t + h).qd[0] - c.at(t - h).qd[0]) / (2.0 * h);
        assert!((fd - c.at(t).qd[0]).abs() < 1e-6 && (fdd - c.at(t).qdd[0]).abs() < 1e-5);
    }
}

fn per_step_ratios(r: &Report) -> (f64, f64) {
    let (mut rms_worst, mut peak_worst) = (0.0f64, 0.0f64);
    for k in 0..10 {
        let (a, b) = (k as f64, k as f64 + 1.0);
        let pk = |s: &[PaperSample]| {
            window(s, a, b)
                .map(|x| x.state.xb[0].abs())
                .fold(0.0, f64::max)
        };
        rms_worst = rms_worst.max(base_rms(&r.with, 0, (a, b)) / base_rms(&r.without, 0, (a, b)));
        peak_worst = peak_worst.max(pk(&r.with) / pk(&r.without));
    }
    (rms_worst, peak_worst)
}

#[test]
fn composite_stabilizer_lowers_base_rms_and_peak_after_every_step_and_tracks() {
    let r = PaperExperiment::default().step().unwrap();
    let (rms_ratio, peak_ratio) = per_step_ratios(&r);
    // Measured worst ratios over the ten pulses: 0.32 (rms) and 0.38 (peak).
    println!("composite: worst per-step base rms ratio {rms_ratio:.3}, peak ratio {peak_ratio:.3}");
    assert!(rms_ratio < 0.5 && peak_ratio < 0.55);
    // It tracks the step train: the settled error (≥ 0.5 s after each switch) is small on
    // both links.
    let switches: Vec<f64> = (0..=10).map(f64::from).collect();
    for j in 0..2 {
        let e = steady_state_error(&r.with, j, (0.0, 10.0), &switches, 0.5);
        assert!(e < 0.1, "link {} settled error {e}", j + 1);
    }
    let e_late = steady_state_error(&r.with, 1, (0.0, 10.0), &switches, 0.9);
    assert!(
        e_late < 0.02,
        "link 2 error at the end of each pulse {e_late}"
    );
    // The run's summary says what the stabilizer achieved of the ζ = 0.3 asked, and prints it.
    let d = r.damping.expect("the stabilized run reports its damping");
    assert_eq!(d.requested, Some(0.3));
    assert!(d.achieved > 0.0 && d.achieved <= 0.3 + 1e-9, "{d}");
    assert!(r.table().contains(&format!("with the stabilizer: {d}")));
}

#[test]
fn addon_stabilizer_also_lowers_the_link2_tracking_error() {
    let mut addon = PaperExperiment::default();
    addon.design.structure = Structure::AddOn;
    let r = addon.step().unwrap();
    let (rms_ratio, peak_ratio) = per_step_ratios(&r);
    println!("add-on: worst per-step base rms ratio {rms_ratio:.3}, peak ratio {peak_ratio:.3}");
    assert!(rms_ratio < 0.55 && peak_ratio < 0.6);
    let row = &r.rows[0];
    // Measured 4.7e-2 → 3.6e-2 rad (−25%).
    println!(
        "add-on link-2 steady-state error {:.3e} → {:.3e}",
        row.without, row.with
    );
    assert!(row.with < 0.9 * row.without);
}

#[test]
fn runs_are_reproducible_and_options_are_checked() {
    let plant = SeedPaper::default().build().unwrap();
    let mut ctrl = CompositeController::new(
        &plant,
        Pd::from_poles(5.0, 1.0),
        Stabilizer::damping(0.5).unwrap(),
    );
    let traj = StepPulse::paper(SVector::zeros());
    let x0 = State::at_rest(Vector2::zeros(), Vector1::zeros());
    let noisy = Testbed {
        timing: LoopOptions {
            duration: 1.0,
            ..Default::default()
        },
        sensors: Sensors {
            base_noise: 1e-4,
            base_rate: Some(1e-3),
            encoder_resolution: Some(1e-3),
            seed: 7,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut run =
        |testbed: &Testbed<2, 1>| simulate(&plant, &mut Rk4Stepper, &mut ctrl, &traj, x0, testbed);
    let a = run(&noisy).unwrap();
    let b = run(&noisy).unwrap();
    assert_eq!(a, b);
    let mut other_seed = noisy.clone();
    other_seed.sensors.seed = 8;
    let c = run(&other_seed).unwrap();
    assert_ne!(a, c);
    assert_eq!(a.len(), 1001);
    let limited = Testbed {
        timing: LoopOptions {
            duration: 0.2,
            ..Default::default()
        },
        actuators: Actuators::saturated(0.5),
        ..Default::default()
    };
    let limited = run(&limited).unwrap();
    assert!(limited.iter().all(|s| s.tau.amax() <= 0.5));
    assert!(limited.iter().any(|s| s.tau_command.amax() > 0.5));
    let bad = run(&Testbed::ideal(LoopOptions {
        sample_rate: 0.0,
        ..Default::default()
    }));
    match bad {
        Err(SimulationError::Parameter(e)) => {
            assert_eq!((e.name, e.value), ("LoopOptions::sample_rate (Hz)", 0.0))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn recorded_tips_are_the_plants_tips() {
    // The desired tip is kept between samples whose desired angles are equal: it must still
    // be the plant's tip at those angles, through the step's switches and along a sweep
    // whose desired angles change every sample.
    let plant = SeedPaper::default().closed_form().unwrap();
    let mut ctrl = CompositeController::new(
        &plant,
        Pd::from_poles(5.0, 1.0),
        Stabilizer::damping(0.5).unwrap(),
    );
    let x0 = State::at_rest(Vector2::zeros(), Vector1::zeros());
    let options = Testbed::ideal(LoopOptions {
        duration: 2.5,
        ..Default::default()
    });
    let step = simulate(
        &plant,
        &mut Rk4Stepper,
        &mut ctrl,
        &StepPulse::paper(SVector::zeros()),
        x0,
        &options,
    );
    let sweep = JointSweep {
        start: Vector2::zeros(),
        sweep: 1.0,
        duration: 2.0,
    };
    let sweep = simulate(&plant, &mut Rk4Stepper, &mut ctrl, &sweep, x0, &options);
    for run in [step.unwrap(), sweep.unwrap()] {
        let switches = run.windows(2).filter(|w| w[0].q_d != w[1].q_d).count();
        assert!(switches >= 2, "{switches} changes of the desired angles");
        for s in &run {
            let at_rest = State::at_rest(s.q_d, Vector1::zeros());
            let (want_d, want) = (plant.tip(&at_rest).position, plant.tip(&s.state).position);
            assert_eq!(
                s.tip_d,
                Vector3::new(want_d.x, want_d.y, 0.0),
                "t = {}",
                s.t
            );
            assert_eq!(s.tip, Vector3::new(want.x, want.y, 0.0), "t = {}", s.t);
        }
    }
}

/// Issue 24, row 5: a metric that is a 0/0 (a run with no base motion to normalize by, a
/// reduction of nothing) prints as a dash with its reason, never as NaN.
#[test]
fn undefined_metrics_print_as_a_dash_with_the_reason() {
    let nan = f64::NAN;
    let report = Report {
        without: Vec::new(),
        with: Vec::new(),
        rows: vec![
            MetricRow {
                name: "normalized rms base displacement",
                without: nan,
                with: nan,
                paper: (0.632, 0.382, 40.0),
            },
            MetricRow {
                name: "steady-state base displacement (m)",
                without: 0.0,
                with: 0.0,
                paper: (nan, nan, nan),
            },
            MetricRow {
                name: "link-2 steady-state error (rad)",
                without: 2.0e-2,
                with: 1.0e-2,
                paper: (nan, nan, nan),
            },
        ],
        truth: None,
        damping: None,
    };
    let table = report.table();
    assert!(!table.contains("NaN") && !table.contains("inf"), "{table}");
    assert_eq!(table.matches('—').count(), 2 + 1 + 1 + 2 + 1, "{table}");
    assert!(table.contains("not defined, a 0/0"), "{table}");
    // A defined row is printed as before.
    assert!(table.contains("2.000e-2    1.000e-2    50.0%"), "{table}");
}

/// The load summary of two sinusoids about a mean: peak, mean and RMS in closed form, the
/// dominant period the larger sinusoid's; bad input is a typed error naming the argument.
#[test]
fn load_summary_has_the_closed_forms_and_refuses_bad_series() {
    use std::f64::consts::TAU;
    let dt = 1e-3;
    let (mean, a, b, ta, tb) = (5.0, 2.0, 0.8, 0.7, 0.23);
    // 50 periods of the first, so that the series holds whole periods of it.
    let n = (50.0 * ta / dt) as usize;
    let x = (0..n).map(|i| {
        let t = i as f64 * dt;
        mean + a * (TAU * t / ta).sin() + b * (TAU * t / tb + 0.4).cos()
    });
    let s = load_summary(x, dt).unwrap();
    assert!((s.mean - mean).abs() < 2e-3 * mean, "{s:?}");
    let fluctuation = ((a * a + b * b) / 2.0).sqrt();
    assert!((s.fluctuation / fluctuation - 1.0).abs() < 2e-3, "{s:?}");
    assert!((s.rms / (mean * mean + fluctuation * fluctuation).sqrt() - 1.0).abs() < 2e-3);
    assert!(s.peak <= mean + a + b && s.peak > mean + a, "{s:?}");
    let period = s.dominant_period.unwrap();
    assert!(
        (period / ta - 1.0).abs() < 2e-3,
        "{period} s against {ta} s"
    );
    // A constant load has no dominant period.
    assert_eq!(load_summary([3.0; 10], dt).unwrap().dominant_period, None);
    for (series, dt, name) in [
        (vec![1.0, f64::NAN, 2.0], 1e-3, "load_summary loads"),
        (vec![1.0, 2.0], 0.0, "load_summary sample_time (s)"),
        (vec![1.0], 1e-3, "load_summary loads (count)"),
    ] {
        let e = load_summary(series, dt).unwrap_err();
        assert_eq!(e.name, name);
    }
}
