//! World-frame motion compensation of a UR5-class arm on a vessel's deck (issue 25 items 4
//! and 5): the tool error against the uncompensated excursion with 20 ms of latency and
//! prediction, prediction against none at 50 ms (at Hs 0.5 m, and within reach at the
//! issue's Hs 1.5 m), the one-pass kinematics against the plain forms, a run's
//! allocations, the plant step's convergence, the deck
//! predictor and the MRU on signals with known answers, the DLS of any task size against an
//! SVD pseudo-inverse, the URDF's joint limits, and an allocation-free controller step.

use crate::common::counting::allocations_in;
use basedamp::control::{
    Controller, DampedLeastSquares, DeckPredictor, Measurement, MotionCompensation,
    PredictorOptions,
};
use basedamp::experiments::vessel::{SeaDeck, ToolScore, VesselCase, supply_vessel_rao};
use basedamp::model::spatial::urdf::parse_arm_with_limits;
use basedamp::model::spatial::{SpatialArm, SpatialArmOnBase};
use basedamp::model::{
    BaseManipulator, Bias, JointLimits, MassBlocks, SpringBase, State, SupportMotion, SupportState,
    TipFrame, TipFrameKinematics,
};
use basedamp::reference::Reference;
use basedamp::sim::{Mru, MruReader};
use nalgebra::{SMatrix, SVector};

const UR5_CLASS: &str = include_str!("../../../examples/common/ur5_class.urdf");

fn ur5() -> (SpatialArm<6>, [JointLimits; 6]) {
    parse_arm_with_limits::<6>(UR5_CLASS, "tool").expect("the built-in URDF parses")
}

/// A sea the UR5 holds everywhere within its reach on this deck: Hs 0.5 m, Tp 9 s, head
/// seas (the issue's Hs 1.5–2.5 m heave the deck beyond the arm's reach part of the time:
/// [`issue_sea`]).
fn sea() -> SeaDeck {
    SeaDeck::jonswap(&supply_vessel_rao(), (0.5, 9.0, 180.0), 200, 3).unwrap()
}

/// The example's sea state, the issue's smallest: Hs 1.5 m, Tp 9 s, head seas.
fn issue_sea() -> SeaDeck {
    SeaDeck::jonswap(&supply_vessel_rao(), (1.5, 9.0, 180.0), 200, 3).unwrap()
}

fn case(latency: f64, prediction: bool, duration: f64) -> VesselCase {
    let (arm, limits) = ur5();
    VesselCase::ur5(arm, limits, latency, duration, 1.0)
        .unwrap()
        .with_prediction(prediction.then(PredictorOptions::default))
}

fn score(latency: f64, prediction: bool, duration: f64) -> ToolScore {
    case(latency, prediction, duration)
        .run(&sea(), |_, _| {})
        .unwrap()
}

fn within_limits(s: &ToolScore) {
    assert!(
        s.limited == 0.0,
        "a limit clipped {:.3}% of samples",
        100.0 * s.limited
    );
    assert!(
        s.speed_demand.max() < 1.0 && s.torque_demand.max() < 1.0,
        "{s:?}"
    );
}

#[test]
fn vessel_arm_tool_error_is_within_5_percent_of_the_excursion_at_20_ms_with_prediction() {
    let s = score(0.02, true, 40.0);
    within_limits(&s);
    eprintln!(
        "20 ms, prediction: tool error rms {:.2} mm of excursion {:.1} mm ({:.2}%)",
        s.error_rms * 1e3,
        s.excursion_rms * 1e3,
        100.0 * s.relative_error()
    );
    assert!(
        s.excursion_rms > 0.1,
        "the deck moves the locked tool: {s:?}"
    );
    assert!(s.relative_error() <= 0.05, "{s:?}");
    let p = s.prediction.unwrap();
    assert!(p.samples > 10_000 && p.predicted[2] < p.held[2], "{p:?}");
}

#[test]
fn at_50_ms_prediction_at_least_halves_the_error() {
    let (plain, pred) = (score(0.05, false, 40.0), score(0.05, true, 40.0));
    within_limits(&pred);
    eprintln!(
        "50 ms: {:.2} mm without prediction, {:.2} mm with (ratio {:.2})",
        plain.error_rms * 1e3,
        pred.error_rms * 1e3,
        pred.error_rms / plain.error_rms
    );
    assert!(
        pred.error_rms <= 0.5 * plain.error_rms,
        "{plain:?} {pred:?}"
    );
}

/// At Hs 1.5 m the deck heaves by about the wave elevation (the mount 0.48 m rms, nearly
/// 1 m peak), beyond the UR5's reach part of the time. Within reach, the criteria hold:
/// ≤ 5% of the excursion at 20 ms with prediction, and prediction at least halves the
/// error at 50 ms. At Hs 0.5 m the target is within reach throughout.
#[test]
fn at_hs_1_5_m_the_criteria_hold_within_reach() {
    let rough = issue_sea();
    let reach = case(0.02, false, 40.0).reach(&rough).unwrap();
    let within = |latency, prediction| {
        case(latency, prediction, 40.0)
            .run_within(&rough, Some(&reach), |_, _| {})
            .unwrap()
            .within_reach
            .unwrap()
    };
    let (w20, plain50, pred50) = (within(0.02, true), within(0.05, false), within(0.05, true));
    eprintln!(
        "Hs 1.5 m: mount rms {:.0} mm (peak {:.0}) vertical, out of reach {:.1}%; within \
         reach: 20 ms + prediction {:.2}% of the excursion ({:.2} mm); 50 ms {:.2} mm without \
         prediction, {:.2} mm with (ratio {:.2}); limits clipped {:.2}%",
        reach.mount_rms.z * 1e3,
        reach.mount_peak.z * 1e3,
        100.0 * reach.out_of_reach,
        100.0 * w20.relative_error(),
        w20.error_rms * 1e3,
        plain50.error_rms * 1e3,
        pred50.error_rms * 1e3,
        pred50.error_rms / plain50.error_rms,
        100.0 * w20.limited
    );
    assert!(
        reach.mount_rms.z > 0.3 && reach.out_of_reach > 0.05,
        "{reach:?}"
    );
    assert!(w20.fraction > 0.5, "{w20:?}");
    assert!(w20.relative_error() <= 0.05, "{w20:?}");
    assert!(
        pred50.error_rms <= 0.5 * plain50.error_rms,
        "{plain50:?} {pred50:?}"
    );
    let calm = case(0.02, false, 40.0).reach(&sea()).unwrap();
    assert_eq!(calm.out_of_reach, 0.0, "{calm:?}");
}

/// A model seen through the traits' required methods only: the plain forms (the tip
/// frame's unit-rate Jacobians, the forward-difference velocity product, the dynamics
/// from the terms).
struct Plain<'a>(&'a SpatialArmOnBase<6, 6>);

impl BaseManipulator<6, 6> for Plain<'_> {
    fn mass_blocks(&self, q: &SVector<f64, 6>, xb: &SVector<f64, 6>) -> MassBlocks<6, 6> {
        self.0.mass_blocks(q, xb)
    }
    fn bias(&self, s: &State<6, 6>) -> Bias<6, 6> {
        self.0.bias(s)
    }
    fn spring_base(&self) -> &SpringBase<6> {
        self.0.spring_base()
    }
    fn potential_energy(&self, q: &SVector<f64, 6>, xb: &SVector<f64, 6>) -> f64 {
        self.0.potential_energy(q, xb)
    }
}

impl TipFrameKinematics<6, 6> for Plain<'_> {
    fn tip_frame(&self, s: &State<6, 6>) -> TipFrame {
        self.0.tip_frame(s)
    }
}

/// The compensation's references on the one-pass kinematics equal those on the plain
/// forms: the positions and rates to rounding, the accelerations to the forward
/// difference's first order.
#[test]
fn one_pass_kinematics_give_the_plain_references() {
    let case = case(0.02, false, 1.0);
    let fast = case.controller().unwrap();
    let plain =
        MotionCompensation::new(Plain(&case.model), case.target(), case.compensation).unwrap();
    let deck = issue_sea();
    for t in [0.0, 3.7, 11.2, 25.0] {
        let d = deck.at(t);
        let (a, la) = fast.joint_references(&d, &case.posture).unwrap();
        let (b, lb) = plain.joint_references(&d, &case.posture).unwrap();
        assert_eq!(la, lb);
        assert!((a.q - b.q).amax() < 1e-12, "{} vs {}", a.q, b.q);
        assert!((a.qd - b.qd).amax() < 1e-10 * (1.0 + a.qd.amax()));
        assert!(
            (a.qdd - b.qdd).amax() < 1e-3 * (1.0 + a.qdd.amax()),
            "{} vs {}",
            a.qdd,
            b.qdd
        );
    }
}

/// A run allocates its delay lines once: as much for 2 s as for 0.5 s.
#[test]
fn a_vessel_run_allocates_nothing_per_step() {
    let sea = sea();
    let count = |duration| {
        let case = case(0.02, true, duration);
        allocations_in(|| {
            case.run(&sea, |_, _| {}).unwrap();
        })
    };
    let (short, long) = (count(0.5), count(2.0));
    assert_eq!(short, long, "0.5 s: {short} allocations, 2 s: {long}");
}

/// The tool path at plant steps 1, 0.5 and 0.25 ms (1 kHz control, no noise): the
/// difference falls by ~2⁴ per halving (RK4 between samples), and at 1 ms it is far below
/// the compensation's own error.
#[test]
fn the_1_ms_plant_step_has_converged() {
    let (arm, limits) = ur5();
    let path = |h: f64| {
        let mut case = VesselCase::ur5(arm, limits, 0.02, 6.0, 0.0).unwrap();
        case.deck_loop.timing.plant_step = h;
        let case = case.with_prediction(Some(PredictorOptions::default()));
        let mut tool = Vec::new();
        let s = case
            .run(&sea(), |s, _| tool.push(s.tool.translation.vector))
            .unwrap();
        (tool, s)
    };
    let (a, s) = path(1e-3);
    let (b, _) = path(5e-4);
    let (c, _) = path(2.5e-4);
    let diff = |x: &[nalgebra::Vector3<f64>], y: &[nalgebra::Vector3<f64>]| {
        x.iter()
            .zip(y)
            .map(|(p, q)| (p - q).norm())
            .fold(0.0, f64::max)
    };
    let (d1, d2) = (diff(&a, &c), diff(&b, &c));
    eprintln!(
        "plant step 1 ms: {d1:.2e} m, 0.5 ms: {d2:.2e} m from 0.25 ms; tool error rms {:.2e} m",
        s.error_rms
    );
    assert!(d1 / d2 > 8.0, "order: {d1:e} / {d2:e}");
    assert!(d1 < 0.01 * s.error_rms, "{d1:e} vs {:e}", s.error_rms);
}

/// A sum of three sines, as a deck's heave: known at every time.
fn sines(t: f64) -> SupportState<1> {
    let parts = [(0.5, 0.7, 0.3), (0.2, 0.9, 1.1), (0.1, 0.55, 2.0)];
    let mut s = SupportState::at_rest();
    for (a, w, phi) in parts {
        let (sin, cos) = (w * t + phi).sin_cos();
        s.position[0] += a * cos;
        s.velocity[0] -= a * w * sin;
        s.acceleration[0] -= a * w * w * cos;
    }
    s
}

#[test]
fn predictor_forecasts_a_narrow_band_motion_over_its_horizon() {
    let options = PredictorOptions {
        horizon: 0.05,
        ..PredictorOptions::default()
    };
    let mut p = DeckPredictor::<1>::new(options).unwrap();
    let mut worst: f64 = 0.0;
    for k in 0..60_000 {
        let t = k as f64 * 1e-3;
        let out = p.update(&sines(t));
        if t > 30.0 {
            // Position, rate and acceleration of the same prediction, against the truth.
            let truth = sines(t + 0.05);
            worst = worst.max((out.position[0] - truth.position[0]).abs());
            assert!((out.velocity[0] - truth.velocity[0]).abs() < 1e-3);
            assert!((out.acceleration[0] - truth.acceleration[0]).abs() < 1e-3);
        }
    }
    let e = p.error();
    eprintln!(
        "predictor: worst {worst:.2e} m; rms {:.2e} m (held {:.2e} m)",
        e.predicted[0], e.held[0]
    );
    assert!(worst < 1e-3 && e.predicted[0] < 0.01 * e.held[0], "{e:?}");
    assert!(e.samples > 40_000);
}

#[test]
fn bad_predictor_options_are_named() {
    for (options, name) in [
        (
            PredictorOptions {
                horizon: f64::NAN,
                ..Default::default()
            },
            "horizon",
        ),
        (
            PredictorOptions {
                spacing: 0.0,
                ..Default::default()
            },
            "spacing",
        ),
        (
            PredictorOptions {
                memory: -1.0,
                ..Default::default()
            },
            "memory",
        ),
        (
            PredictorOptions {
                sample_time: 0.0,
                ..Default::default()
            },
            "sample_time",
        ),
    ] {
        let e = DeckPredictor::<2>::new(options).unwrap_err();
        assert!(e.name.contains(name), "{e}");
    }
}

#[test]
fn mru_delays_by_its_latency_and_drifts_as_a_random_walk() {
    let exact = Mru::<1> {
        latency: 0.025,
        ..Mru::default()
    };
    let mut r = MruReader::new(&exact, 1e-3).unwrap();
    for k in 0..200 {
        let out = r.read(&sines(k as f64 * 1e-3));
        let late = sines((k.max(25) - 25) as f64 * 1e-3);
        assert_eq!(out, if k < 25 { sines(0.0) } else { late });
    }
    // The bias after 100 s over 200 seeds: variance σ_b² t.
    let (sigma, t) = (1e-3, 100.0);
    let mut sum_sq = 0.0;
    for seed in 0..200 {
        let spec = Mru::<1> {
            bias_drift: SVector::from([sigma]),
            seed,
            ..Mru::default()
        };
        let mut r = MruReader::new(&spec, 1e-2).unwrap();
        for _ in 0..(t / 1e-2) as usize {
            r.read(&SupportState::at_rest());
        }
        sum_sq += r.bias()[0].powi(2);
    }
    let var = sum_sq / 200.0;
    assert!((var / (sigma * sigma * t) - 1.0).abs() < 0.25, "{var:e}");
    let bad = Mru::<1> {
        latency: -1.0,
        ..Mru::default()
    };
    assert!(
        MruReader::new(&bad, 1e-3)
            .unwrap_err()
            .name
            .contains("latency")
    );
}

#[test]
fn dls_of_any_task_size_is_the_pseudo_inverse_away_from_singularities() {
    let dls = DampedLeastSquares {
        lambda_max: 0.1,
        sigma0: 0.05,
        iterations: 1,
    };
    let j = SMatrix::<f64, 3, 5>::from_fn(|i, k| {
        ((i * 5 + k) as f64 * 0.7).sin() + if i == k { 1.0 } else { 0.0 }
    });
    let v = SVector::<f64, 3>::new(0.3, -0.2, 0.5);
    let x = dls.solve(&j, &v).unwrap();
    let pinv = j.pseudo_inverse(1e-12).unwrap();
    assert!((x - pinv * v).amax() < 1e-12, "{x} vs {}", pinv * v);
    // At a singularity (two equal rows) the damped solve stays finite and bounded.
    let mut s = j;
    let row = s.row(0).into_owned();
    s.set_row(1, &row);
    let y = dls.solve(&s, &v).unwrap();
    assert!(y.iter().all(|c| c.is_finite()) && y.norm() < 1e3);
    assert!(dls.damping_squared(&(s * s.transpose())) > 0.0);
}

#[test]
fn urdf_joint_limits_are_read_and_missing_ones_are_none() {
    let (_, limits) = ur5();
    assert_eq!(
        limits[0],
        JointLimits {
            lower: -6.3,
            upper: 6.3,
            velocity: 3.0,
            effort: 150.0
        }
    );
    assert_eq!(limits[3].effort, 28.0);
    let continuous = UR5_CLASS.replacen(
        r#"type="revolute"><parent link="base_link"/>"#,
        r#"type="continuous"><parent link="base_link"/>"#,
        1,
    );
    let (_, l) = parse_arm_with_limits::<6>(&continuous, "tool").unwrap();
    assert_eq!((l[0].lower, l[0].upper), (f64::NEG_INFINITY, f64::INFINITY));
    let nan = UR5_CLASS.replacen(r#"effort="150""#, r#"effort="nan""#, 1);
    let e = parse_arm_with_limits::<6>(&nan, "tool").unwrap_err();
    assert!(e.to_string().contains("shoulder_pan"), "{e}");
}

#[test]
fn compensation_step_allocates_nothing() {
    let (arm, limits) = ur5();
    let case = VesselCase::ur5(arm, limits, 0.02, 1.0, 1.0)
        .unwrap()
        .with_prediction(Some(PredictorOptions::default()));
    let mut c = case.controller().unwrap();
    let deck = sea();
    let hold = Reference::hold(case.posture);
    let measure = |t: f64| {
        let d = deck.at(t);
        let s = State {
            q: case.posture,
            xb: d.position,
            qd: SVector::zeros(),
            xbd: d.velocity,
        };
        Measurement {
            xbdd: Some(d.acceleration),
            ..Measurement::exact(&s)
        }
    };
    for k in 0..100 {
        c.control(k as f64 * 1e-3, &measure(k as f64 * 1e-3), &hold)
            .unwrap();
    }
    let n = allocations_in(|| {
        for k in 100..200 {
            c.control(k as f64 * 1e-3, &measure(k as f64 * 1e-3), &hold)
                .unwrap();
        }
    });
    assert_eq!(n, 0);
}
