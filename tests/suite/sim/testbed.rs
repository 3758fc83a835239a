//! The virtual test bed: each imperfection of the loop does what its documentation says,
//! checked against closed forms (a first-order lag's step response, a delay line, a
//! static deflection, a spectrum's moments), and every option is validated.

use basedamp::control::FilteredDifference;
use basedamp::control::{
    BaseEstimator, Command, CompositeController, ControlError, ControlOutput, Controller, FastGain,
    Measurement, Pd, Stabilizer,
};
use basedamp::experiments::PaperExperiment;
use basedamp::experiments::metrics::base_rms;
use basedamp::integrate::IntegrationError;
use basedamp::model::{AppendixA, BaseManipulator, SeedPaper, State};
use basedamp::presets::Rocking;
use basedamp::reference::Reference;
use basedamp::reference::StepPulse;
use basedamp::sim::SimulationError;
use basedamp::sim::{
    Actuators, CarriedTrigRk4, Excitation, LoopOptions, Rk4Stepper, Sample, Sensors, Spectrum,
    Testbed, simulate,
};
use nalgebra::{SVector, Vector1, Vector2};

/// A controller that commands a torque profile of time, whatever it measures.
struct Open<F>(F);

impl<F: Fn(f64) -> Vector2<f64>> Controller<2, 1> for Open<F> {
    type Diagnostics = ();

    fn control(
        &mut self,
        t: f64,
        _m: &Measurement<2, 1>,
        _r: &Reference<2>,
    ) -> Result<Command<2>, ControlError> {
        Ok(Command::torque((self.0)(t)))
    }
}

fn timing(duration: f64) -> LoopOptions {
    LoopOptions {
        duration,
        ..LoopOptions::default()
    }
}

fn hold() -> Reference<2> {
    Reference::hold(Vector2::new(0.3, 0.4))
}

/// A run of the closed form on its carried-trigonometry stepper, holding [`hold`]'s
/// posture from rest there ([`x0`]).
fn run_held<C: Controller<2, 1>>(
    plant: &AppendixA,
    ctrl: &mut C,
    testbed: &Testbed<2, 1>,
) -> Result<Vec<Sample<2, 1, C::Diagnostics>>, SimulationError> {
    simulate(
        plant,
        &mut CarriedTrigRk4::new(),
        ctrl,
        &hold(),
        x0(),
        testbed,
    )
}

fn x0() -> State<2, 1> {
    State::at_rest(Vector2::new(0.3, 0.4), Vector1::zeros())
}

#[test]
fn lag_gives_the_first_order_step_response() {
    let plant = SeedPaper::default().closed_form().unwrap();
    let lag = 0.02;
    let testbed = Testbed {
        timing: timing(0.1),
        actuators: Actuators {
            lag: SVector::repeat(lag),
            ..Actuators::default()
        },
        ..Testbed::default()
    };
    let mut step = Open(|t: f64| {
        if t > 0.0 {
            Vector2::new(1.0, -2.0)
        } else {
            Vector2::zeros()
        }
    });
    let run = run_held(&plant, &mut step, &testbed).unwrap();
    // The applied torque advances once at each record and then every plant step: at
    // record k ≥ 1 it has seen (k − 1)·10 + 1 plant steps of the lag's exact decay.
    let a = (-1e-4 / lag).exp();
    for (k, s) in run.iter().enumerate().skip(1) {
        let n = ((k - 1) * 10 + 1) as i32;
        let want = 1.0 - a.powi(n);
        assert!(
            (s.tau[0] - want).abs() < 1e-12,
            "k = {k}: {} vs {want}",
            s.tau[0]
        );
        assert!((s.tau[1] + 2.0 * want).abs() < 1e-12);
    }
    // About 63% one time constant after the command's step (at the first sample, 1 ms).
    let at_lag = run.iter().find(|s| s.t >= lag + 1e-3 - 1e-12).unwrap();
    assert!((at_lag.tau[0] - (1.0 - (-1.0f64).exp())).abs() < 0.01);
}

#[test]
fn delay_shifts_the_command_by_whole_samples() {
    let plant = SeedPaper::default().closed_form().unwrap();
    let testbed = Testbed {
        timing: timing(0.05),
        actuators: Actuators {
            delay: 3,
            ..Actuators::default()
        },
        ..Testbed::default()
    };
    let mut ramp = Open(|t: f64| Vector2::new(0.5 + t, 0.2));
    let run = run_held(&plant, &mut ramp, &testbed).unwrap();
    for (k, s) in run.iter().enumerate() {
        let source = k.saturating_sub(3);
        assert_eq!(s.tau, run[source].tau_command, "k = {k}");
    }
}

#[test]
fn rate_limit_and_saturation_bound_the_applied_torque() {
    let plant = SeedPaper::default().closed_form().unwrap();
    let testbed = Testbed {
        timing: timing(0.2),
        actuators: Actuators {
            torque_limit: SVector::repeat(0.8),
            rate_limit: SVector::repeat(20.0),
            ..Actuators::default()
        },
        ..Testbed::default()
    };
    let mut square = Open(|t: f64| {
        let v = if (t * 20.0).floor() as i64 % 2 == 0 {
            2.0
        } else {
            -2.0
        };
        Vector2::new(v, -v)
    });
    let run = simulate(
        &plant,
        &mut Rk4Stepper,
        &mut square,
        &hold(),
        x0(),
        &testbed,
    )
    .unwrap();
    let period = 1e-3;
    for w in run.windows(2) {
        let change = (w[1].tau - w[0].tau).amax();
        assert!(change <= 20.0 * period + 1e-12, "{change}");
        assert!(w[1].tau.amax() <= 0.8);
    }
    // It does reach the limit between the command's switches.
    assert!(run.iter().any(|s| (s.tau[0] - 0.8).abs() < 1e-12));
}

#[test]
fn a_constant_base_force_deflects_the_base_by_force_over_stiffness() {
    // Once the loop has settled (the force also pushes the joints through the coupling,
    // a slow transient), everything is at rest and the base rows reduce to K_b Δx = f:
    // the static deflection a hand computation gives, whatever posture the joints took.
    let paper = SeedPaper::default();
    let plant = paper.closed_form().unwrap();
    let model = paper.closed_form().unwrap();
    let force = 4.0;
    let testbed = Testbed {
        timing: timing(30.0),
        excitation: Excitation::Constant(Vector1::new(force)),
        ..Testbed::default()
    };
    let mut ctrl = CompositeController::new(
        &model,
        Pd::from_poles(8.0, 1.0),
        Stabilizer::paper(FastGain::Damping { zeta: 0.5 }).unwrap(),
    );
    let run = run_held(&plant, &mut ctrl, &testbed).unwrap();
    let last = run.last().unwrap();
    assert!(
        (last.state.xb[0] - force / paper.kb).abs() < 1e-8,
        "{}",
        last.state.xb[0]
    );
    assert!(run.iter().all(|s| s.f_d[0] == force));
}

#[test]
fn sea_spectra_carry_their_significant_height() {
    // m₀ = ∫ S dω = H_s²/16 for Pierson–Moskowitz exactly; JONSWAP's normalization holds
    // it to a few percent (DNV-RP-C205). Trapezoid quadrature over a wide band.
    let hs = 2.0;
    for (s, tol) in [
        (Spectrum::PiersonMoskowitz { hs, tp: 8.0 }, 1e-3),
        (
            Spectrum::Jonswap {
                hs,
                tp: 8.0,
                gamma: 3.3,
            },
            0.03,
        ),
        (
            Spectrum::Jonswap {
                hs,
                tp: 8.0,
                gamma: 1.0,
            },
            1e-3,
        ),
    ] {
        let (n, w1) = (200_000, 20.0);
        let dw = w1 / n as f64;
        let m0: f64 = (1..n).map(|i| s.density(i as f64 * dw) * dw).sum();
        let want = hs * hs / 16.0;
        assert!((m0 / want - 1.0).abs() < tol, "{s:?}: m0 {m0} vs {want}");
    }
}

#[test]
fn random_excitation_has_its_spectrum_variance_and_is_seeded() {
    let s = Spectrum::BandLimitedWhite {
        level: 0.5,
        omega_min: 1.0,
        omega_max: 21.0,
    };
    let a = Excitation::<1>::random(&s, Vector1::new(3.0), 400, 7).unwrap();
    let b = Excitation::<1>::random(&s, Vector1::new(3.0), 400, 7).unwrap();
    let c = Excitation::<1>::random(&s, Vector1::new(3.0), 400, 8).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, c);
    // Variance: gain² ∫ S dω = 9 · 0.5 · 20 = 90, over a long record.
    let (n, dt) = (400_000, 0.01);
    let var = (0..n)
        .map(|k| a.force(k as f64 * dt)[0].powi(2))
        .sum::<f64>()
        / n as f64;
    assert!((var / 90.0 - 1.0).abs() < 0.05, "variance {var}");
    // Embedding on a 2-DOF base: the first coordinate carries it, the second none.
    let e = a.embed::<2>();
    for t in [0.0, 0.37, 5.0] {
        assert_eq!(e.force(t)[0], a.force(t)[0]);
        assert_eq!(e.force(t)[1], 0.0);
    }
}

#[test]
fn filtered_difference_tracks_a_rate_with_its_first_order_lag() {
    // x_b = sin(ωt) sampled at 1 kHz: the filtered difference of a sampled sinusoid is the
    // first-order low-pass of the (delayed-by-half-a-sample) derivative, whose steady
    // amplitude is ω/√(1 + (ω/ω_c)²).
    let (w, wc, dt) = (15.0, 60.0, 1e-3);
    let mut f = FilteredDifference::<1>::new(wc).unwrap();
    let mut peak: f64 = 0.0;
    for k in 0..5000 {
        let t = k as f64 * dt;
        let m = Measurement::<2, 1> {
            xb: Vector1::new((w * t).sin()),
            xbd: None,
            ..Measurement::exact(&x0())
        };
        let (_, rate) = f.estimate(t, &m, &Vector2::zeros()).unwrap();
        if t > 2.0 {
            peak = peak.max(rate[0].abs());
        }
    }
    let want = w / (1.0 + (w / wc).powi(2)).sqrt();
    assert!((peak / want - 1.0).abs() < 0.01, "{peak} vs {want}");
    assert!(FilteredDifference::<1>::new(0.0).is_err());
    assert!(FilteredDifference::<1>::new(f64::NAN).is_err());
}

#[test]
fn unmeasured_rate_without_an_estimator_is_a_typed_error() {
    let plant = SeedPaper::default().closed_form().unwrap();
    let mut ctrl = CompositeController::new(
        &plant,
        Pd::from_poles(8.0, 1.0),
        Stabilizer::damping(0.5).unwrap(),
    );
    let testbed = Testbed {
        timing: timing(0.1),
        sensors: Sensors {
            base_rate: None,
            ..Sensors::default()
        },
        ..Testbed::default()
    };
    let r = run_held(&plant, &mut ctrl, &testbed);
    match r {
        Err(SimulationError::Control { time, error }) => {
            assert_eq!(time, 0.0);
            assert!(matches!(error, ControlError::Unmeasured { .. }));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_two_dof_truth_plant_under_a_one_dof_model_is_still_damped() {
    // The truth base translates and rocks (4 Hz); the controller models the translation
    // only. The stabilizer must still damp the translation on the step.
    let mut plain = PaperExperiment::default();
    plain.design.anfis_epochs = 10;
    let mut e = plain.clone();
    e.plant.rocking = Some(Rocking::default());
    let tracking = e.fuzzy_tracking().unwrap();
    let traj = StepPulse::paper(SVector::zeros());
    let start = State::at_rest(Vector2::zeros(), Vector1::zeros());
    let without = e.run(&tracking, &traj, start, 4.0, false).unwrap();
    let with = e.run(&tracking, &traj, start, 4.0, true).unwrap();
    let (a, b) = (
        base_rms(&without, 0, (1.0, 4.0)),
        base_rms(&with, 0, (1.0, 4.0)),
    );
    println!("rocking truth plant: base rms {a:.3e} → {b:.3e}");
    assert!(b < 0.5 * a, "{a} → {b}");
    assert!(e.truth_description().contains("rocking"));
    // And the rocking DOF is really there: a rocking plant differs from the 1-DOF one.
    let rigid = plain.run(&tracking, &traj, start, 4.0, false).unwrap();
    let gap = rigid
        .iter()
        .zip(&without)
        .map(|(p, q)| (p.tip - q.tip).norm())
        .fold(0.0, f64::max);
    assert!(gap > 1e-4, "{gap}");
}

/// Every option of the loop is checked before a run, with the option's name and value.
#[test]
fn bad_options_are_typed_errors_before_the_run() {
    let plant = SeedPaper::default().closed_form().unwrap();
    let ideal = Testbed::<2, 1>::ideal(timing(0.1));
    let cases: Vec<(Testbed<2, 1>, &str)> = vec![
        (
            Testbed {
                actuators: Actuators {
                    lag: SVector::repeat(-0.01),
                    ..Actuators::default()
                },
                ..ideal.clone()
            },
            "Actuators::lag (s)",
        ),
        (
            Testbed {
                actuators: Actuators::saturated(-1.0),
                ..ideal.clone()
            },
            "Actuators::torque_limit (N m)",
        ),
        (
            Testbed {
                actuators: Actuators::saturated(f64::NAN),
                ..ideal.clone()
            },
            "Actuators::torque_limit (N m)",
        ),
        (
            Testbed {
                actuators: Actuators {
                    rate_limit: SVector::repeat(0.0),
                    ..Actuators::default()
                },
                ..ideal.clone()
            },
            "Actuators::rate_limit (N m/s)",
        ),
        (
            Testbed {
                actuators: Actuators {
                    delay: 1_000_000,
                    ..Actuators::default()
                },
                ..ideal.clone()
            },
            "Actuators::delay (samples)",
        ),
        (
            Testbed {
                sensors: Sensors {
                    base_noise: f64::NAN,
                    ..Sensors::default()
                },
                ..ideal.clone()
            },
            "Sensors::base_noise",
        ),
        (
            Testbed {
                sensors: Sensors {
                    base_noise: -1.0,
                    ..Sensors::default()
                },
                ..ideal.clone()
            },
            "Sensors::base_noise",
        ),
        (
            Testbed {
                sensors: Sensors {
                    encoder_resolution: Some(-0.01),
                    ..Sensors::default()
                },
                ..ideal.clone()
            },
            "Sensors::encoder_resolution (rad)",
        ),
        (
            Testbed {
                excitation: Excitation::Constant(Vector1::new(f64::INFINITY)),
                ..ideal.clone()
            },
            "Excitation::Constant",
        ),
        (
            Testbed::ideal(LoopOptions {
                sample_rate: 0.0,
                ..timing(0.1)
            }),
            "LoopOptions::sample_rate (Hz)",
        ),
        (
            Testbed::ideal(LoopOptions {
                plant_step: f64::NAN,
                ..timing(0.1)
            }),
            "LoopOptions::plant_step (s)",
        ),
    ];
    for (testbed, name) in cases {
        let mut ctrl = Open(|_t: f64| -> Vector2<f64> { panic!("the run must not start") });
        match run_held(&plant, &mut ctrl, &testbed) {
            Err(SimulationError::Parameter(e)) => assert_eq!(e.name, name, "{e}"),
            other => panic!("{name}: {other:?}"),
        }
    }
    // Spectra name their parameter too.
    let bad = Spectrum::Jonswap {
        hs: 1.0,
        tp: 8.0,
        gamma: f64::NAN,
    };
    let e = Excitation::<1>::random(&bad, Vector1::new(1.0), 10, 1).unwrap_err();
    assert_eq!(e.name, "Spectrum::Jonswap gamma");
    let e = Excitation::<1>::random(
        &Spectrum::PiersonMoskowitz { hs: -1.0, tp: 8.0 },
        Vector1::new(1.0),
        10,
        1,
    )
    .unwrap_err();
    assert_eq!(
        (e.name, e.value),
        ("Spectrum::PiersonMoskowitz hs (m)", -1.0)
    );
    assert!(Excitation::<1>::random(&bad, Vector1::new(1.0), 0, 1).is_err());
}

/// Runs that would never finish, or not fit in memory, are refused at once.
#[test]
fn runs_too_long_for_their_steps_are_refused() {
    let plant = SeedPaper::default().closed_form().unwrap();
    let mut ctrl = Open(|_t: f64| -> Vector2<f64> { panic!("the run must not start") });
    let tiny = Testbed::ideal(LoopOptions {
        plant_step: 1e-12,
        ..timing(10.0)
    });
    let r = run_held(&plant, &mut ctrl, &tiny);
    assert!(
        matches!(
            r,
            Err(SimulationError::Integration(
                IntegrationError::TooManySteps { .. }
            ))
        ),
        "{r:?}"
    );
    let fast = Testbed::ideal(LoopOptions {
        sample_rate: 1e9,
        ..timing(10.0)
    });
    let r = run_held(&plant, &mut ctrl, &fast);
    assert!(
        matches!(r, Err(SimulationError::TooManySamples { .. })),
        "{r:?}"
    );
}

/// A free base (no spring, no damper) is the classic constant-velocity tracking model, whose
/// steady-state Kalman gains have a closed form (the α–β filter of Kalata 1984, with the
/// tracking index λ = σ_w T²/σ_v): the DARE-designed gains must be those.
#[test]
fn kalman_gains_on_a_free_base_are_the_alpha_beta_closed_form() {
    use basedamp::control::{KalmanOptions, SteadyStateKalman};
    use basedamp::model::{BaseJoint, Link, PlanarArmOnBase, PlanarBase};
    use nalgebra::{Matrix1, Vector2 as V2};
    let base = PlanarBase {
        joints: [BaseJoint::Translation {
            direction: V2::new(0.0, 1.0),
        }],
        inertia: Matrix1::new(3.0),
        damping: Matrix1::new(0.0),
        stiffness: Matrix1::new(1e-12),
        own_weight: Vector1::zeros(),
        mount: V2::zeros(),
    };
    let plant =
        PlanarArmOnBase::new([Link::point_mass(0.2, 0.5)], base, V2::new(0.0, -9.81)).unwrap();
    for (t, sv, sw) in [(1e-3, 1e-4, 0.5), (1e-2, 1e-3, 2.0), (1e-3, 1e-5, 10.0)] {
        let options = KalmanOptions {
            sample_time: t,
            measurement_noise: sv,
            process_noise: sw,
        };
        let kf = SteadyStateKalman::new(&plant, &SVector::<f64, 1>::new(0.3), &options).unwrap();
        let [l1, l2] = kf.gain();
        let lam: f64 = sw * t * t / sv;
        let r = (lam * lam + 8.0 * lam).sqrt();
        let alpha = -(lam * lam + 8.0 * lam - (lam + 4.0) * r) / 8.0;
        let beta = (lam * lam + 4.0 * lam - lam * r) / 4.0;
        assert!((l1[0] / alpha - 1.0).abs() < 1e-6, "α {} vs {alpha}", l1[0]);
        assert!(
            (l2[0] * t / beta - 1.0).abs() < 1e-6,
            "β {} vs {beta}",
            l2[0] * t
        );
    }
    let bad = KalmanOptions {
        sample_time: 1e-3,
        measurement_noise: -1.0,
        process_noise: 1.0,
    };
    assert!(SteadyStateKalman::new(&plant, &SVector::<f64, 1>::new(0.3), &bad).is_err());
}

/// A controller that records the base rate it is given, around another.
struct Recorder<C> {
    inner: C,
    rates: Vec<f64>,
}

impl<C: Controller<2, 1>> Controller<2, 1> for Recorder<C> {
    type Diagnostics = C::Diagnostics;

    fn control(
        &mut self,
        t: f64,
        m: &Measurement<2, 1>,
        r: &Reference<2>,
    ) -> Result<Command<2, C::Diagnostics>, ControlError> {
        self.rates.push(m.xbd.map_or(f64::NAN, |v| v[0]));
        self.inner.control(t, m, r)
    }
}

/// In the loop, with a noisy displacement sensor and no rate sensor, the Kalman filter
/// (which knows the arm's reaction) estimates the base rate better than the filtered
/// difference of the displacement.
#[test]
fn kalman_estimates_the_base_rate_better_than_the_filtered_difference() {
    use basedamp::control::{Estimated, KalmanOptions, SteadyStateKalman};
    let paper = SeedPaper::default();
    let plant = paper.closed_form().unwrap();
    let testbed = Testbed {
        timing: timing(3.0),
        sensors: Sensors {
            base_noise: 1e-4,
            base_rate: None,
            ..Sensors::default()
        },
        ..Testbed::default()
    };
    let traj = StepPulse::paper(SVector::zeros());
    let start = State::at_rest(Vector2::zeros(), Vector1::zeros());
    let composite = || {
        CompositeController::new(
            &plant,
            Pd::from_poles(8.0, 1.0),
            Stabilizer::damping(0.3).unwrap(),
        )
    };
    let rms_error = |rates: &[f64], run: &[basedamp::sim::Sample<2, 1, ControlOutput<2, 1>>]| {
        let sq: f64 = rates
            .iter()
            .zip(run)
            .skip(100)
            .map(|(e, s)| (e - s.state.xbd[0]).powi(2))
            .sum();
        (sq / (rates.len() - 100) as f64).sqrt()
    };
    let mut difference = Estimated::new(
        Recorder {
            inner: composite(),
            rates: Vec::new(),
        },
        FilteredDifference::<1>::new(60.0).unwrap(),
    );
    let run = simulate(
        &plant,
        &mut CarriedTrigRk4::new(),
        &mut difference,
        &traj,
        start,
        &testbed,
    );
    let e_diff = rms_error(&difference.controller().rates, &run.unwrap());
    let options = KalmanOptions {
        sample_time: 1e-3,
        measurement_noise: 1e-4,
        process_noise: 0.5,
    };
    let kalman = SteadyStateKalman::new(&plant, &SeedPaper::hanging(), &options).unwrap();
    let mut kf = Estimated::new(
        Recorder {
            inner: composite(),
            rates: Vec::new(),
        },
        kalman,
    );
    let run = simulate(
        &plant,
        &mut CarriedTrigRk4::new(),
        &mut kf,
        &traj,
        start,
        &testbed,
    );
    let e_kf = rms_error(&kf.controller().rates, &run.unwrap());
    println!("base rate estimate rms error: difference {e_diff:.3e}, Kalman {e_kf:.3e} m/s");
    assert!(e_kf < 0.5 * e_diff, "{e_kf} vs {e_diff}");
}

/// Commands a torque profile of time and keeps what the accelerometer read.
struct Recording<F> {
    torque: F,
    read: Vec<SVector<f64, 1>>,
}

impl<F: Fn(f64) -> Vector2<f64>> Controller<2, 1> for Recording<F> {
    type Diagnostics = ();

    fn control(
        &mut self,
        t: f64,
        m: &Measurement<2, 1>,
        r: &Reference<2>,
    ) -> Result<Command<2>, ControlError> {
        self.read.push(m.xbdd.expect("an accelerometer"));
        Open(&self.torque).control(t, m, r)
    }
}

/// The accelerometer reads the base's acceleration at the sample under the torque applied
/// over the last plant step: with actuators that pass the command through (or delay it),
/// the previous sample's applied torque, recorded as `tau` (zero before the first).
#[test]
fn the_accelerometer_reads_the_acceleration_under_the_torque_applied() {
    let plant = SeedPaper::default().closed_form().unwrap();
    for delay in [0, 2] {
        let testbed = Testbed {
            timing: timing(0.05),
            actuators: Actuators {
                delay,
                ..Actuators::default()
            },
            sensors: Sensors {
                accelerometer: Some(0.0),
                ..Sensors::default()
            },
            ..Testbed::default()
        };
        let mut ctrl = Recording {
            torque: |t: f64| Vector2::new(2.0 + 30.0 * t, -1.0 + 10.0 * t),
            read: Vec::new(),
        };
        let run = run_held(&plant, &mut ctrl, &testbed).unwrap();
        assert_eq!(ctrl.read.len(), run.len());
        for (k, s) in run.iter().enumerate() {
            let applied = if k == 0 {
                Vector2::zeros()
            } else {
                run[k - 1].tau
            };
            let want = plant
                .forward_dynamics(&s.state, &applied, &Vector1::zeros())
                .xbdd;
            assert!(
                (ctrl.read[k] - want).amax() <= 1e-12 * want.amax().max(1.0),
                "delay {delay}, sample {k}: read {} want {}",
                ctrl.read[k],
                want
            );
        }
    }
}

/// Issue 24, row 10: a NaN in the initial state is refused before the run, naming the
/// component (it used to be reported as a divergence at t = 0).
#[test]
fn a_non_finite_initial_state_is_refused_naming_its_component() {
    use basedamp::model::DynamicsError;
    let plant = SeedPaper::default().closed_form().unwrap();
    let mut ctrl = Open(|_t: f64| -> Vector2<f64> { panic!("the run must not start") });
    let mut start = x0();
    start.q[1] = f64::NAN;
    let r = simulate(
        &plant,
        &mut CarriedTrigRk4::new(),
        &mut ctrl,
        &hold(),
        start,
        &Testbed::ideal(timing(0.1)),
    );
    match r {
        Err(SimulationError::InitialState(DynamicsError::NotFinite { what, index, .. })) => {
            assert_eq!((what, index), ("joint angle q", 1));
        }
        other => panic!("{other:?}"),
    }
    start = x0();
    start.xbd[0] = f64::INFINITY;
    let r = simulate(
        &plant,
        &mut CarriedTrigRk4::new(),
        &mut ctrl,
        &hold(),
        start,
        &Testbed::ideal(timing(0.1)),
    );
    assert!(
        matches!(
            r,
            Err(SimulationError::InitialState(DynamicsError::NotFinite {
                what: "base rate ẋ_b",
                index: 0,
                ..
            }))
        ),
        "{r:?}"
    );
}

/// Issue 24, row 9: a Kalman filter (or a discrete LQR) designed at 1 kHz does not run in
/// a 100 Hz loop: an error naming both rates, before the run; at its own rate it runs.
#[test]
fn a_controller_designed_for_another_sample_rate_is_refused() {
    use basedamp::control::{
        Estimated, FullStateLqr, FullStateWeights, KalmanOptions, SteadyStateKalman,
    };
    let paper = SeedPaper::default();
    let plant = paper.closed_form().unwrap();
    let options = KalmanOptions {
        sample_time: 1e-3,
        measurement_noise: 1e-4,
        process_noise: 0.5,
    };
    let kalman = SteadyStateKalman::new(&plant, &SeedPaper::hanging(), &options).unwrap();
    let composite = CompositeController::new(
        &plant,
        Pd::from_poles(8.0, 1.0),
        Stabilizer::damping(0.3).unwrap(),
    );
    let mut ctrl = Estimated::new(composite, kalman);
    let at = |rate: f64| {
        Testbed::ideal(LoopOptions {
            sample_rate: rate,
            ..timing(0.2)
        })
    };
    match run_held(&plant, &mut ctrl, &at(100.0)) {
        Err(SimulationError::SampleRateMismatch {
            designed,
            sample_rate,
        }) => {
            assert!((designed - 1000.0).abs() < 1e-9, "{designed}");
            assert_eq!(sample_rate, 100.0);
        }
        other => panic!("{other:?}"),
    }
    assert!(run_held(&plant, &mut ctrl, &at(1000.0)).is_ok());
    let w = FullStateWeights::new(8.0, 1e7, 1e4).unwrap();
    let mut lqr = FullStateLqr::discrete(&plant, w, 1e-3).unwrap();
    assert!(matches!(
        run_held(&plant, &mut lqr, &at(500.0)),
        Err(SimulationError::SampleRateMismatch { .. })
    ));
    assert!(run_held(&plant, &mut lqr, &at(1000.0)).is_ok());
    // A law that works at any rate runs at any rate.
    let mut continuous = FullStateLqr::new(&plant, w).unwrap();
    assert!(run_held(&plant, &mut continuous, &at(500.0)).is_ok());
}

/// Issue 24, row 14: an excitation at or above the plant step's Nyquist rate is refused
/// (meaningless work), and a sinusoid's frequency is checked in hertz, as it was given.
#[test]
fn excitations_the_plant_step_cannot_resolve_are_refused_in_hertz() {
    let at = |hz: f64, plant_step: f64| Testbed::<2, 1> {
        timing: LoopOptions {
            plant_step,
            ..timing(1.0)
        },
        excitation: Excitation::sinusoid(Vector1::new(1.0), hz, 0.0).unwrap(),
        ..Testbed::default()
    };
    // The Nyquist rate of a 1e-4 s step is 5 kHz.
    assert!(at(4999.0, 1e-4).validate().is_ok());
    match at(5000.0, 1e-4).validate() {
        Err(SimulationError::Parameter(e)) => {
            assert_eq!((e.name, e.value), ("Excitation frequency (Hz)", 5000.0));
        }
        other => panic!("{other:?}"),
    }
    assert!(at(60.0, 1e-2).validate().is_err());
    // A sea state whose spectrum lies above it (a peak period of 1e-12 s).
    let sea = Excitation::random(
        &Spectrum::Jonswap {
            hs: 1.0,
            tp: 1e-12,
            gamma: 3.3,
        },
        Vector1::new(200.0),
        64,
        1,
    )
    .unwrap();
    let testbed = Testbed {
        excitation: sea,
        ..Testbed::<2, 1>::ideal(timing(1.0))
    };
    assert!(matches!(
        testbed.validate(),
        Err(SimulationError::Parameter(e)) if e.name == "Excitation frequency (Hz)"
    ));
    match Excitation::<1>::sinusoid(Vector1::new(1.0), -1.0, 0.0) {
        Err(e) => assert_eq!(
            (e.name, e.value),
            ("Excitation::sinusoid frequency (Hz)", -1.0)
        ),
        Ok(_) => panic!("a negative frequency was accepted"),
    }
}
