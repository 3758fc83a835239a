//! No panic, no hang, no silent NaN: each bad input of issue 17's table (outside the fuzzy
//! code, which `tests/suite/fuzzy/` covers) gets a typed error naming it, or a documented
//! finite result; and proptests throw arbitrary numbers at the model constructors, the
//! loop's options and the SVG writer.

use crate::cli as common;

use basedamp::control::{CompositeController, ControlError, Pd, Stabilizer};
use basedamp::experiments::output::{Panel, Series, svg};
use basedamp::integrate::IntegrationError;
use basedamp::integrate::{Flow, integrate};
use basedamp::model::{BaseJoint, Link, PlanarArmOnBase, PlanarBase, SeedPaper, State};
use basedamp::model::{DynamicsError, ModelError};
use basedamp::reference::Reference;
use basedamp::sim::{Actuators, CarriedTrigRk4, LoopOptions, Sensors, Testbed, simulate};
use nalgebra::{Matrix1, Vector1, Vector2};
use proptest::prelude::*;

fn state() -> State<2, 1> {
    State {
        q: Vector2::new(0.3, 0.4),
        xb: Vector1::new(0.01),
        qd: Vector2::new(0.5, -0.2),
        xbd: Vector1::new(0.1),
    }
}

#[test]
fn non_finite_readings_and_references_are_errors_not_nan_torques() {
    let plant = SeedPaper::default().closed_form().unwrap();
    let ctrl = CompositeController::new(
        &plant,
        Pd::from_poles(8.0, 1.0),
        Stabilizer::damping(0.3).unwrap(),
    );
    let r = Reference::hold(Vector2::new(0.5, 0.5));
    let cases = [
        (
            State {
                xbd: Vector1::new(f64::NAN),
                ..state()
            },
            "base rate ẋ_b",
        ),
        (
            State {
                qd: Vector2::new(f64::INFINITY, 0.0),
                ..state()
            },
            "joint rate q̇",
        ),
        (
            State {
                q: Vector2::new(0.0, f64::NAN),
                ..state()
            },
            "joint angle q",
        ),
    ];
    for (s, what) in cases {
        match ctrl.step(&s, &r) {
            Err(ControlError::Dynamics(DynamicsError::NotFinite { what: w, .. })) => {
                assert_eq!(w, what)
            }
            other => panic!("{what}: {other:?}"),
        }
    }
    let bad_reference = Reference::hold(Vector2::new(f64::NAN, 0.0));
    assert!(matches!(
        ctrl.step(&state(), &bad_reference),
        Err(ControlError::Dynamics(DynamicsError::NotFinite {
            what: "reference q_d",
            ..
        }))
    ));
    // A PD law built from NaN poles gives a NaN slow control: reported, not applied.
    let nan_pd = CompositeController::new(&plant, Pd::from_poles(f64::NAN, 1.0), Stabilizer::off());
    assert!(matches!(
        nan_pd.step(&state(), &r),
        Err(ControlError::Dynamics(DynamicsError::NotFinite {
            what: "slow control ū",
            ..
        }))
    ));
}

#[test]
fn an_integration_step_too_small_for_its_interval_is_refused() {
    let f = |_t: f64, x: &Vector1<f64>, dx: &mut Vector1<f64>| *dx = -x;
    let r = integrate(&f, 0.0, Vector1::new(1.0), 1.0, 1e-300, |_t, _x: &_| {
        Flow::Continue
    });
    assert!(
        matches!(r, Err(IntegrationError::TooManySteps { .. })),
        "{r:?}"
    );
}

/// The experiment examples' options, through their parser: each bad value is an error
/// naming the option and the value (exit status 2), before any run; an option that does
/// not apply is refused too.
#[test]
fn experiment_options_are_checked_before_the_run() {
    let parse = |args: &[&str]| match common::parse_args(
        "step",
        "Step-pulse experiment",
        args.iter().map(|s| s.to_string()),
    ) {
        Ok(_) => Ok(true),
        Err(e) if e.kind() == clap::error::ErrorKind::DisplayHelp => Ok(false),
        Err(e) => {
            assert_eq!(e.exit_code(), 2, "{args:?}: {e}");
            Err(e.to_string())
        }
    };
    let cases: [(&[&str], &[&str]); 28] = [
        (
            &["--torque-limit", "-1"],
            &["--torque-limit", "Actuators::torque_limit"],
        ),
        (
            &["--torque-limit", "NaN"],
            &["--torque-limit", "not a finite number"],
        ),
        (
            &["--torque-limit", "inf"],
            &["--torque-limit", "not a finite number"],
        ),
        (&["--plant-step", "1e-12"], &["--plant-step", "steps"]),
        (&["--sample-rate", "1e9"], &["--sample-rate", "samples"]),
        (
            &["--sample-rate", "0"],
            &["--sample-rate", "LoopOptions::sample_rate"],
        ),
        (&["--noise", "NaN"], &["--noise", "not a finite number"]),
        (&["--noise", "-1"], &["--noise", "Sensors::base_noise"]),
        (
            &["--encoder", "-0.01"],
            &["--encoder", "Sensors::encoder_resolution"],
        ),
        (
            &["--slow-omega", "0"],
            &["--slow-omega", "PaperDesign::slow_omega"],
        ),
        (&["--lag", "-0.01"], &["--lag", "Actuators::lag"]),
        (&["--delay", "-1"], &["--delay"]),
        (&["--rocking", "0"], &["--rocking", "Rocking::frequency"]),
        // Issue 24: the stabilizer is checked here too, not by its constructor after the
        // training.
        (&["--zeta", "-1"], &["--zeta", "FastGain::Damping::zeta"]),
        (
            &["--stabilizer", "pole", "--omega", "0"],
            &["--omega", "PolePlacement::omega"],
        ),
        (
            &["--stabilizer", "pole", "--zeta", "NaN"],
            &["--zeta", "not a finite number"],
        ),
        // Options that do not apply.
        (&["--omega", "3"], &["--omega", "--stabilizer pole"]),
        (
            &["--stabilizer", "off", "--zeta", "0.2"],
            &["--zeta", "--stabilizer off"],
        ),
        (
            &["--rate-cutoff", "30"],
            &["--rate-cutoff", "--rate difference"],
        ),
        (
            &["--process-noise", "1"],
            &["--process-noise", "--rate kalman"],
        ),
        (
            &["--sine", "1,2", "--sea", "0.01,1.5"],
            &["--sine", "--sea"],
        ),
        (
            &["--testbed", "--rate-cutoff", "0"],
            &["--rate-cutoff", "cutoff"],
        ),
        (&["--friction", "1"], &["--friction", "two numbers"]),
        (&["--bogus"], &["--bogus"]),
        // Issue 24, row 14: frequencies the plant step cannot resolve, and errors in the
        // unit the user typed.
        (
            &["--sine", "1,1e9"],
            &["--sine", "Nyquist", "(Hz) = 1000000000"],
        ),
        (&["--sea", "1,1e-12"], &["--sea", "Nyquist"]),
        (&["--sine", "0,-1"], &["--sine", "frequency (Hz) = -1"]),
        (
            &["--plant-step", "0.01", "--sine", "1,60"],
            &["--sine", "Nyquist"],
        ),
    ];
    for (args, needles) in cases {
        match parse(args) {
            Err(msg) => {
                for needle in needles {
                    assert!(msg.contains(needle), "{args:?}: {needle}: {msg}");
                }
            }
            Ok(_) => panic!("{args:?} was accepted"),
        }
    }
    assert_eq!(parse(&["--testbed", "--structure", "addon"]), Ok(true));
    // Below the Nyquist rate of the plant step: accepted.
    assert_eq!(parse(&["--plant-step", "0.01", "--sine", "1,40"]), Ok(true));
    assert_eq!(parse(&["--sea", "0.05,1"]), Ok(true));
    assert_eq!(
        parse(&[
            "--stabilizer",
            "pole",
            "--omega",
            "20",
            "--testbed",
            "--rate-cutoff",
            "30"
        ]),
        Ok(true)
    );
    assert_eq!(parse(&["--help"]), Ok(false));
}

#[test]
fn an_unwritable_output_folder_is_found_before_the_run() {
    let file = std::env::temp_dir().join(format!("basedamp-not-a-folder-{}", std::process::id()));
    std::fs::write(&file, b"x").unwrap();
    assert!(common::writable(&file.join("out")).is_err());
    std::fs::remove_file(&file).unwrap();
    let dir = std::env::temp_dir().join(format!("basedamp-out-{}", std::process::id()));
    assert!(common::writable(&dir).is_ok());
    std::fs::remove_dir_all(&dir).unwrap();
}

fn panel(points: Vec<(f64, f64)>) -> Panel {
    Panel {
        title: "t".into(),
        x_label: "x".into(),
        y_label: "y".into(),
        x_range: None,
        equal_aspect: false,
        series: vec![Series {
            label: "s".into(),
            color: "#000",
            dash: "",
            points,
        }],
    }
}

#[test]
fn svg_of_degenerate_series_finishes_with_finite_coordinates() {
    // A one-point series (a one-sample run) and a span below float resolution used to
    // loop forever on the ticks.
    for points in [
        vec![(1.0, 2.0)],
        vec![(1e6, 0.0), (1e6 + 1e-10, 1.0)],
        vec![(0.0, 1e300), (1.0, -1e300)],
    ] {
        let s = svg(&[panel(points)]);
        assert!(s.ends_with("</svg>\n"));
        assert!(!s.contains("NaN") && !s.contains("inf"), "{s}");
    }
}

#[test]
fn a_one_sample_run_records_and_plots() {
    let plant = SeedPaper::default().closed_form().unwrap();
    let mut ctrl = CompositeController::new(
        &plant,
        Pd::from_poles(8.0, 1.0),
        Stabilizer::damping(0.3).unwrap(),
    );
    let testbed = Testbed::ideal(LoopOptions {
        duration: 1e-3,
        ..LoopOptions::default()
    });
    let r = Reference::hold(Vector2::new(0.3, 0.4));
    let x0 = State::at_rest(Vector2::new(0.3, 0.4), Vector1::zeros());
    let run = simulate(
        &plant,
        &mut CarriedTrigRk4::new(),
        &mut ctrl,
        &r,
        x0,
        &testbed,
    )
    .unwrap();
    assert_eq!(run.len(), 2);
    let s = svg(&[panel(
        run.iter().map(|s| (s.t, s.state.xb[0])).take(1).collect(),
    )]);
    assert!(s.ends_with("</svg>\n"));
}

fn link(v: &[f64]) -> Link {
    Link {
        length: v[0],
        mass: v[1],
        com: v[2],
        inertia: v[3],
        viscous: v[4],
        coulomb: v[5],
        sharpness: v[6],
    }
}

/// Any f64, with the awkward ones often: NaN, ±inf, zero, negatives, tiny and huge.
fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(1e-300),
        Just(1e300),
        -10.0f64..10.0,
        any::<f64>(),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// The model constructors never panic: an error, or a model whose terms at rest are
    /// finite.
    #[test]
    fn model_constructors_never_panic(v in prop::collection::vec(wild(), 7 + 7 + 8)) {
        let base = PlanarBase {
            joints: [BaseJoint::Translation { direction: Vector2::new(v[14], v[15]) }],
            inertia: Matrix1::new(v[16]),
            damping: Matrix1::new(v[17]),
            stiffness: Matrix1::new(v[18]),
            own_weight: Vector1::new(v[19]),
            mount: Vector2::new(v[20], v[21]),
        };
        let built = PlanarArmOnBase::new([link(&v[0..7]), link(&v[7..14])], base, Vector2::new(0.0, -9.81));
        match built {
            Err(e) => prop_assert!(!e.to_string().is_empty()),
            Ok(m) => {
                let t = basedamp::model::BaseManipulator::terms(&m, &State::at_rest(Vector2::new(0.3, 0.4), Vector1::zeros()));
                prop_assert!(t.mass.m_r.iter().all(|x| x.is_finite()) || v.iter().any(|x| x.abs() > 1e100));
            }
        }
        // The paper's builder too.
        let p = SeedPaper { m1: v[0], m2: v[1], a1: v[2], a2: v[3], mb: v[4], kb: v[5], damping_ratio: v[6], g: v[7], ..SeedPaper::default() };
        if let Err(e) = p.closed_form() {
            let typed = matches!(
                e,
                ModelError::NotFinite { .. }
                    | ModelError::NotPositive { .. }
                    | ModelError::Negative { .. }
                    | ModelError::NotPositiveDefinite { .. }
                    | ModelError::NotSymmetric { .. }
            );
            prop_assert!(typed, "{e:?}");
        }
    }

    /// The loop's options never panic: invalid ones are errors before the run, valid ones
    /// run (a short run) to a result or a typed error.
    #[test]
    fn loop_options_never_panic(v in prop::collection::vec(wild(), 10), delay in 0usize..20_000) {
        let testbed = Testbed::<2, 1> {
            timing: LoopOptions { sample_rate: v[0], plant_step: v[1], duration: v[2].abs().min(0.05) },
            actuators: Actuators {
                lag: Vector2::repeat(v[3]),
                delay,
                torque_limit: Vector2::repeat(v[4]),
                rate_limit: Vector2::repeat(v[5]),
            },
            sensors: Sensors {
                encoder_resolution: Some(v[6]),
                base_noise: v[7],
                base_bias: v[8],
                base_rate: Some(v[9]),
                ..Sensors::default()
            },
            ..Testbed::default()
        };
        if testbed.validate().is_ok() {
            let plant = SeedPaper::default().closed_form().unwrap();
            let mut ctrl = CompositeController::new(&plant, Pd::from_poles(8.0, 1.0), Stabilizer::damping(0.3).unwrap());
            let r = Reference::hold(Vector2::new(0.3, 0.4));
            let x0 = State::at_rest(Vector2::new(0.3, 0.4), Vector1::zeros());
            let short = testbed.timing.plan().map(|(n, s, _)| n * s < 200_000).unwrap_or(false);
            if short
                && let Ok(run) = simulate(&plant, &mut CarriedTrigRk4::new(), &mut ctrl, &r, x0, &testbed)
            {
                prop_assert!(run.iter().all(|s| s.tau.iter().all(|t| t.is_finite())));
            }
        }
    }

    /// The SVG writer never panics or hangs, whatever the points.
    #[test]
    fn svg_never_panics(points in prop::collection::vec((wild(), wild()), 0..40)) {
        let s = svg(&[panel(points)]);
        prop_assert!(s.ends_with("</svg>\n"));
    }
}
