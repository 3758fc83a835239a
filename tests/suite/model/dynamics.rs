//! Independent checks of the dynamics terms at random states, for several (N, P) with base
//! DOF of both kinds: M symmetric positive definite; kinetic energy against finite
//! differences of the link motion; velocity terms against the Euler–Lagrange equations with
//! finite-difference derivatives of M; gravity and spring against the gradient of the
//! potential; Ṁ − 2C skew-symmetric; forward dynamics against M Ẍ + bias = input.

use crate::common;
use approx::relative_eq;

use basedamp::integrate::{OdeState, Rk4};
use basedamp::model::{
    AppendixA, BaseJoint, BaseManipulator, Bias, Link, PlanarArmOnBase, PlanarBase, SeedPaper,
    State, TipKinematics,
};
use basedamp::sim::{CarriedTrigRk4, DrivenPlant, NonFiniteStep, PlantStepper, Rk4Stepper};
use common::*;
use nalgebra::{DMatrix, DVector, SMatrix, SVector, Vector2};
use proptest::prelude::*;

const FD: f64 = 1e-6;

fn at<const N: usize, const P: usize>(x: &[f64], v: &[f64], t: f64) -> State<N, P> {
    let y: Vec<f64> = x.iter().zip(v).map(|(a, b)| a + t * b).collect();
    unflat(&y, v)
}

/// Kinetic energy from the finite-difference velocities of each link's centre of mass and
/// angle (angles read from the joint positions with atan2), with the base's own inertia.
fn kinetic_from_motion<const N: usize, const P: usize>(
    m: &PlanarArmOnBase<N, P>,
    s: &State<N, P>,
) -> f64 {
    let (x, v) = flat(s);
    let sample = |t: f64| {
        let st: State<N, P> = at(&x, &v, t);
        let coms = m.com_positions(&st.q, &st.xb);
        let (joints, tip) = m.joint_positions(&st.q, &st.xb);
        let angles: [f64; N] = std::array::from_fn(|i| {
            let next = if i + 1 < N { joints[i + 1] } else { tip };
            let d = next - joints[i];
            d.y.atan2(d.x)
        });
        (coms, angles)
    };
    let (c_plus, a_plus) = sample(FD);
    let (c_minus, a_minus) = sample(-FD);
    let mut t = 0.5 * s.xbd.dot(&(m.base().inertia * s.xbd));
    for (i, link) in m.links().iter().enumerate() {
        let vc: Vector2<f64> = (c_plus[i] - c_minus[i]) / (2.0 * FD);
        let mut dphi = a_plus[i] - a_minus[i];
        dphi -= (dphi / std::f64::consts::TAU).round() * std::f64::consts::TAU;
        let w = dphi / (2.0 * FD);
        t += 0.5 * link.mass * vc.norm_squared() + 0.5 * link.inertia * w * w;
    }
    t
}

fn check_all<const N: usize, const P: usize>(raw: &[f64]) -> Result<(), TestCaseError> {
    let m = mixed_model::<N, P>();
    let s: State<N, P> = state_from(raw);
    // Kinetic energy against the motion of the links.
    let t_model = m.kinetic_energy(&s);
    let t_fd = kinetic_from_motion(&m, &s);
    prop_assert!(
        (t_model - t_fd).abs() < 1e-6 * (1.0 + t_fd),
        "{t_model} vs {t_fd}"
    );
    check_identities(&m, raw)
}

/// The checks that need only the [`BaseManipulator`] interface (and the tip).
fn check_identities<M, const N: usize, const P: usize>(
    m: &M,
    raw: &[f64],
) -> Result<(), TestCaseError>
where
    M: BaseManipulator<N, P> + TipKinematics<N, P>,
{
    let s: State<N, P> = state_from(raw);
    let d = N + P;
    let full = full_mass(m, &s);

    // M symmetric positive definite.
    prop_assert!(relative_eq!(
        full,
        full.transpose(),
        epsilon = 1e-12 * full.amax(),
        max_relative = 0.0
    ));
    let eig = full.clone().symmetric_eigenvalues();
    prop_assert!(eig.min() > 0.0, "eigenvalues {eig}");

    // Euler–Lagrange velocity terms: c_k = Σ_j Ṁ_kj Ẋ_j − ½ Ẋᵀ ∂M/∂X_k Ẋ.
    let (x, v) = flat(&s);
    let vv = DVector::from_column_slice(&v);
    let mdot = (full_mass(m, &at::<N, P>(&x, &v, FD)) - full_mass(m, &at::<N, P>(&x, &v, -FD)))
        / (2.0 * FD);
    let mut c_fd = &mdot * &vv;
    let mut grad_v = DVector::zeros(d);
    for k in 0..d {
        let mut dir = vec![0.0; d];
        dir[k] = 1.0;
        let plus: State<N, P> = unflat(
            &x.iter()
                .zip(&dir)
                .map(|(a, b)| a + FD * b)
                .collect::<Vec<_>>(),
            &v,
        );
        let minus: State<N, P> = unflat(
            &x.iter()
                .zip(&dir)
                .map(|(a, b)| a - FD * b)
                .collect::<Vec<_>>(),
            &v,
        );
        let dm = (full_mass(m, &plus) - full_mass(m, &minus)) / (2.0 * FD);
        c_fd[k] -= 0.5 * vv.dot(&(&dm * &vv));
        grad_v[k] = (m.potential_energy(&plus.q, &plus.xb)
            - m.potential_energy(&minus.q, &minus.xb))
            / (2.0 * FD);
    }
    let c_model = DVector::from_vec(velocity_terms(m, &s));
    let scale = 1.0 + c_fd.amax();
    prop_assert!(
        (&c_model - &c_fd).amax() < 1e-5 * scale,
        "c {c_model} vs {c_fd}"
    );

    // Gravity plus spring against ∂V/∂X.
    let b = m.bias(&s);
    let g_model: DVector<f64> = DVector::from_iterator(
        d,
        b.arm
            .gravity
            .iter()
            .copied()
            .chain((b.base.gravity + b.base.stiffness).iter().copied()),
    );
    prop_assert!((&g_model - &grad_v).amax() < 1e-5 * (1.0 + grad_v.amax()));

    // Ṁ − 2C skew-symmetric, C from polarizing the quadratic velocity terms:
    // C(Ẋ) e_j = (c(e_j + Ẋ) − c(e_j − Ẋ)) / 4.
    let mut c_mat = DMatrix::zeros(d, d);
    for j in 0..d {
        let mut plus = v.clone();
        let mut minus: Vec<f64> = v.iter().map(|a| -a).collect();
        plus[j] += 1.0;
        minus[j] += 1.0;
        let cp = velocity_terms(m, &unflat::<N, P>(&x, &plus));
        let cm = velocity_terms(m, &unflat::<N, P>(&x, &minus));
        for k in 0..d {
            c_mat[(k, j)] = 0.25 * (cp[k] - cm[k]);
        }
    }
    prop_assert!(relative_eq!(
        &c_mat * &vv,
        c_model,
        epsilon = 1e-9 * scale,
        max_relative = 0.0
    ));
    let skew = &mdot - 2.0 * &c_mat;
    prop_assert!((&skew + skew.transpose()).amax() < 1e-5 * (1.0 + mdot.amax()));

    // Forward dynamics: M Ẍ + bias = input.
    let tau = SVector::<f64, N>::from_fn(|i, _| raw[i] * 3.0 - 1.0);
    let fd = SVector::<f64, P>::from_fn(|i, _| raw[N + i] * 2.0);
    let acc = m.forward_dynamics(&s, &tau, &fd);
    let (lhs_arm, lhs_base) = m.mass_blocks(&s.q, &s.xb).mul(&acc.qdd, &acc.xbdd);
    let res_arm = lhs_arm + b.arm.total() - tau;
    let res_base = lhs_base + b.base.total() - fd;
    let tol = 1e-10 * (1.0 + tau.amax() + fd.amax() + b.arm.total().amax() + b.base.total().amax());
    prop_assert!(res_arm.amax() < tol && res_base.amax() < tol);

    // Tip velocity against the finite-difference tip motion.
    let tip = m.tip(&s);
    let vt = (m.tip(&at::<N, P>(&x, &v, FD)).position - m.tip(&at::<N, P>(&x, &v, -FD)).position)
        / (2.0 * FD);
    prop_assert!((tip.velocity - vt).amax() < 1e-6 * (1.0 + vt.amax()));
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn terms_1_1(raw in states(4)) { check_all::<1, 1>(&raw)?; }
    #[test]
    fn terms_2_1(raw in states(6)) { check_all::<2, 1>(&raw)?; }
    #[test]
    fn terms_3_2(raw in states(10)) { check_all::<3, 2>(&raw)?; }
    #[test]
    fn terms_6_3(raw in states(18)) { check_all::<6, 3>(&raw)?; }
    #[test]
    fn appendix_a_identities(raw in states(6)) {
        let paper = SeedPaper { static_equilibrium_origin: false, ..SeedPaper::default() };
        check_identities(&paper.closed_form().unwrap(), &raw)?;
        check_identities(&SeedPaper::default().closed_form().unwrap(), &raw)?;
    }
    #[test]
    fn appendix_a_rk4_step_equals_the_generic_step(
        raw in states(6),
        tau in states(3),
        speed in 0.01f64..40.0,
        h in prop::sample::select(vec![1e-5, 1e-4, 1e-3]),
    ) {
        rk4_steps_agree(&raw, &tau, speed, h)?;
    }
    #[test]
    fn appendix_a_rk4_steps_equal_repeated_generic_steps(
        raw in states(6),
        tau in states(3),
        speed in 0.01f64..40.0,
        h in prop::sample::select(vec![1e-5, 1e-4, 1e-3]),
        n in 1usize..40,
    ) {
        repeated_steps_agree(&raw, &tau, speed, h, n)?;
    }
    #[test]
    fn appendix_a_equals_the_general_chain(raw in states(6), tau in states(3)) {
        for origin in [false, true] {
            let paper = SeedPaper { static_equilibrium_origin: origin, ..SeedPaper::default() };
            appendix_matches_general(&paper, &raw, &tau)?;
        }
    }
    /// Not only Table 1: random Table-1-like parameters (each within a factor of about 3
    /// of the paper's), so that a term the closed form drops or mis-scales cannot hide
    /// behind one parameter set.
    #[test]
    fn appendix_a_equals_the_general_chain_for_random_parameters(
        raw in states(6),
        tau in states(3),
        scale in prop::collection::vec(0.3f64..3.0, 8),
        origin in any::<bool>(),
    ) {
        let d = SeedPaper::default();
        let paper = SeedPaper {
            m1: d.m1 * scale[0],
            m2: d.m2 * scale[1],
            a1: d.a1 * scale[2],
            a2: d.a2 * scale[3],
            mb: d.mb * scale[4],
            kb: d.kb * scale[5],
            damping_ratio: d.damping_ratio * scale[6],
            g: d.g * scale[7],
            static_equilibrium_origin: origin,
            friction: (0.01 * scale[0], 0.02 * scale[1], 100.0 * scale[2]),
        };
        appendix_matches_general(&paper, &raw, &tau)?;
    }
}

/// One case of the RK4 step tests: both models of the paper's plant, a state from `raw`
/// with its joint rates scaled by `speed`, and held inputs.
struct StepCase {
    closed: AppendixA,
    general: PlanarArmOnBase<2, 1>,
    x0: State<2, 1>,
    tau: Vector2<f64>,
    f_d: SVector<f64, 1>,
}

impl StepCase {
    fn new(raw: &[f64], inputs: &[f64], speed: f64) -> Self {
        let paper = SeedPaper::default();
        let mut x0: State<2, 1> = state_from(raw);
        x0.qd *= speed;
        Self {
            closed: paper.closed_form().unwrap(),
            general: paper.build().unwrap(),
            x0,
            tau: Vector2::new(inputs[0], inputs[1]),
            f_d: SVector::<f64, 1>::new(inputs[2]),
        }
    }
}

/// `CarriedTrigRk4` (trigonometric functions shifted between stages) against `Rk4::step`
/// on the same plant, with joint rates scaled by `speed` so that the stages' moves `h q̇`
/// fall on both sides of the shift's limit; `Rk4Stepper` is `Rk4::step` exactly, and
/// references forward the model's methods.
fn rk4_steps_agree(raw: &[f64], inputs: &[f64], speed: f64, h: f64) -> Result<(), TestCaseError> {
    let StepCase {
        closed,
        general,
        x0,
        tau,
        f_d,
    } = StepCase::new(raw, inputs, speed);
    let held = |_t: f64| f_d;
    let generic = |m: &dyn BaseManipulator<2, 1>| {
        let plant = DrivenPlant {
            plant: m,
            tau,
            excitation: held,
        };
        let mut x = x0;
        Rk4::new(h).step(&plant, 0.0, &mut x, h);
        x
    };
    let want = generic(&closed);
    let mut got = x0;
    CarriedTrigRk4::new()
        .steps(&closed, &mut got, 0.0, &tau, &held, h, 1)
        .unwrap();
    let (a, b) = (got.to_vec(), want.to_vec());
    for (u, v) in a.iter().zip(&b) {
        prop_assert!((u - v).abs() <= 1e-13 * (1.0 + v.abs()), "{a:?} vs {b:?}");
    }
    let mut chain = x0;
    Rk4Stepper
        .steps(&general, &mut chain, 0.0, &tau, &held, h, 1)
        .unwrap();
    prop_assert_eq!(chain, generic(&general));
    prop_assert_eq!(
        <&AppendixA as BaseManipulator<2, 1>>::forward_dynamics(&&closed, &x0, &tau, &f_d),
        closed.forward_dynamics(&x0, &tau, &f_d)
    );
    Ok(())
}

/// `CarriedTrigRk4` over `n` steps (trigonometric functions carried from step to step,
/// re-anchored every 16) against `n` generic `Rk4::step`s, under a time-varying excitation
/// evaluated at the stages; `Rk4Stepper`'s `n` steps are `n` single steps exactly.
fn repeated_steps_agree(
    raw: &[f64],
    inputs: &[f64],
    speed: f64,
    h: f64,
    n: usize,
) -> Result<(), TestCaseError> {
    let StepCase {
        closed,
        general,
        x0,
        tau,
        f_d,
    } = StepCase::new(raw, inputs, speed);
    let moving = |t: f64| f_d * (1.0 + (40.0 * t).sin());
    let plant = DrivenPlant {
        plant: &closed,
        tau,
        excitation: moving,
    };
    let t0 = 0.25;
    let mut want = x0;
    for i in 0..n {
        Rk4::new(h).step(&plant, t0 + i as f64 * h, &mut want, h);
    }
    let mut got = x0;
    CarriedTrigRk4::new()
        .steps(&closed, &mut got, t0, &tau, &moving, h, n)
        .unwrap();
    let worst = got
        .to_vec()
        .iter()
        .zip(want.to_vec())
        .map(|(u, v)| (u - v).abs() / (1.0 + v.abs()))
        .fold(0.0, f64::max);
    prop_assert!(worst <= 1e-13, "{n} steps: {got:?} vs {want:?}");
    // The stepper carries its functions from call to call: n calls of one step each are
    // one call of n steps, bit for bit.
    let (mut single, mut stepper) = (x0, CarriedTrigRk4::new());
    for i in 0..n {
        stepper
            .steps(&closed, &mut single, t0 + i as f64 * h, &tau, &moving, h, 1)
            .unwrap();
    }
    prop_assert_eq!(single, got);
    let (mut chain, mut one_by_one) = (x0, x0);
    Rk4Stepper
        .steps(&general, &mut chain, t0, &tau, &moving, h, n)
        .unwrap();
    for i in 0..n {
        Rk4Stepper
            .steps(
                &general,
                &mut one_by_one,
                t0 + i as f64 * h,
                &tau,
                &moving,
                h,
                1,
            )
            .unwrap();
    }
    prop_assert_eq!(chain, one_by_one);
    Ok(())
}

/// A stepper stops at the first step that leaves the finite states, with that step's
/// index and the state it started from, for the carried and the classical stepper alike.
#[test]
fn steppers_report_the_first_non_finite_step() {
    let paper = SeedPaper::default();
    let (closed, general) = (paper.closed_form().unwrap(), paper.build().unwrap());
    let x0 = State::at_rest(Vector2::new(0.3, -0.2), SVector::<f64, 1>::zeros());
    let f_d = |_t: f64| SVector::<f64, 1>::zeros();
    type Run<'a> =
        Box<dyn Fn(&mut State<2, 1>, &Vector2<f64>, usize) -> Result<(), NonFiniteStep<2, 1>> + 'a>;
    let runs: [Run; 3] = [
        Box::new(|x, tau, n| CarriedTrigRk4::new().steps(&closed, x, 0.0, tau, &f_d, 1e-4, n)),
        Box::new(|x, tau, n| Rk4Stepper.steps(&closed, x, 0.0, tau, &f_d, 1e-4, n)),
        Box::new(|x, tau, n| Rk4Stepper.steps(&general, x, 0.0, tau, &f_d, 1e-4, n)),
    ];
    for run in runs {
        // A torque whose velocity terms overflow after some steps (the seventh), so that the
        // failure is found after the run and the replay has to locate it.
        let tau = Vector2::new(1e6, 0.0);
        let mut x = x0;
        let stop = run(&mut x, &tau, 50).unwrap_err();
        assert!(!x.is_finite() && stop.last_finite.is_finite() && stop.step > 0);
        let mut replay = x0;
        run(&mut replay, &tau, stop.step).unwrap();
        assert_eq!(replay, stop.last_finite);
        // A NaN torque: the first step.
        let mut x = x0;
        let stop = run(&mut x, &Vector2::new(f64::NAN, 0.0), 5).unwrap_err();
        assert_eq!((stop.step, stop.last_finite), (0, x0));
    }
}

/// The closed form against the composite-rigid-body chain, term by term: two independent
/// derivations of the same Lagrangian.
fn appendix_matches_general(
    paper: &SeedPaper,
    raw: &[f64],
    inputs: &[f64],
) -> Result<(), TestCaseError> {
    let (closed, general) = (paper.closed_form().unwrap(), paper.build().unwrap());
    let s: State<2, 1> = state_from(raw);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
    let all = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| close(*x, *y));
    let (mc, mg) = (
        closed.mass_blocks(&s.q, &s.xb),
        general.mass_blocks(&s.q, &s.xb),
    );
    prop_assert!(all(mc.m_r.as_slice(), mg.m_r.as_slice()));
    prop_assert!(all(mc.m_rb.as_slice(), mg.m_rb.as_slice()));
    prop_assert!(all(mc.m_bb.as_slice(), mg.m_bb.as_slice()));
    let (bc, bg) = (closed.bias(&s), general.bias(&s));
    type Part = fn(&Bias<2, 1>) -> &[f64];
    let parts: [(&str, Part); 8] = [
        ("V", |b| b.arm.coriolis.as_slice()),
        ("C_b/r", |b| b.arm.coupling.as_slice()),
        ("arm gravity", |b| b.arm.gravity.as_slice()),
        ("friction", |b| b.arm.friction.as_slice()),
        ("C_br", |b| b.base.coupling.as_slice()),
        ("damping", |b| b.base.damping.as_slice()),
        ("spring", |b| b.base.stiffness.as_slice()),
        ("base weight", |b| b.base.gravity.as_slice()),
    ];
    for (name, part) in parts {
        let (a, b) = (part(&bc), part(&bg));
        prop_assert!(all(a, b), "{name}: {a:?} vs {b:?}");
    }
    let (tc, tg) = (closed.terms(&s), general.terms(&s));
    prop_assert!(all(tc.arm.as_slice(), tg.arm.as_slice()));
    prop_assert!(close(
        closed.potential_energy(&s.q, &s.xb),
        general.potential_energy(&s.q, &s.xb)
    ));
    let (pc, pg) = (closed.tip(&s), general.tip(&s));
    prop_assert!(all(pc.position.as_slice(), pg.position.as_slice()));
    prop_assert!(all(pc.velocity.as_slice(), pg.velocity.as_slice()));
    let tau = Vector2::new(inputs[0], inputs[1]);
    let f_d = nalgebra::Vector1::new(5.0 * inputs[2]);
    let (ac, ag) = (
        closed.forward_dynamics(&s, &tau, &f_d),
        general.forward_dynamics(&s, &tau, &f_d),
    );
    let scale = 1.0 + ag.qdd.amax() + ag.xbdd.amax();
    prop_assert!(
        (ac.qdd - ag.qdd).amax() < 1e-10 * scale,
        "{} vs {}",
        ac.qdd,
        ag.qdd
    );
    prop_assert!((ac.xbdd - ag.xbdd).amax() < 1e-10 * scale);
    prop_assert_eq!(closed.base_compliance(), general.base_compliance());
    prop_assert!(closed.base_translational() && general.base_translational());
    Ok(())
}

/// A uniform rod swinging about its end: `m l²/3`, the textbook value (`m l²/12` about its
/// centre plus `m (l/2)²`), and its centre of mass at mid-length.
#[test]
fn a_uniform_rod_has_the_textbook_inertia() {
    let (l, m) = (0.8, 2.5);
    let rod = Link::uniform_rod(l, m);
    assert_eq!(rod.com, 0.5 * l);
    let base = PlanarBase {
        joints: [BaseJoint::Translation {
            direction: Vector2::new(0.0, 1.0),
        }],
        inertia: SMatrix::identity(),
        damping: SMatrix::identity(),
        stiffness: SMatrix::identity() * 100.0,
        own_weight: SVector::zeros(),
        mount: Vector2::zeros(),
    };
    let arm = PlanarArmOnBase::new([rod], base, Vector2::new(0.0, -9.81)).unwrap();
    let mass = arm.mass_blocks(&SVector::from([0.4]), &SVector::zeros());
    let want = m * l * l / 3.0;
    assert!(
        (mass.m_r[(0, 0)] - want).abs() < 1e-14 * want,
        "{}",
        mass.m_r[(0, 0)]
    );
}
