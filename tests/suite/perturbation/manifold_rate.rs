//! The slow manifold's rate that [`Stabilizer::relative_rate`] feeds back, held to an
//! independent derivative: central differences of `SlowFast::manifold(q(t), q̇(t), ū(t))`
//! along a simulated slow motion (`q̈ = ū` under the tracking law, a reference moving at
//! constant acceleration). Each sign of the controller's prediction (the joint motion
//! `q̇ δ`, its rate `ū δ`, the slow control's rate `dū/dt δ`) carries a term of `dx̄_b/dt`
//! that is a sizeable share of it at these states, so flipping one fails the comparison.

use basedamp::control::{CompositeController, FastGain, Pd, Stabilizer, TrackingController};
use basedamp::model::{BaseManipulator, SeedPaper, State};
use basedamp::perturbation::SlowFast;
use basedamp::reference::Reference;
use nalgebra::{SVector, Vector1, Vector2};

/// A reference at constant acceleration: `q_d(t) = q₀ + v t + ½ a t²`.
#[derive(Clone, Copy)]
struct Ramp {
    q0: Vector2<f64>,
    v: Vector2<f64>,
    a: Vector2<f64>,
}

impl Ramp {
    fn at(&self, t: f64) -> Reference<2> {
        Reference {
            q: self.q0 + self.v * t + self.a * (0.5 * t * t),
            qd: self.v + self.a * t,
            qdd: self.a,
        }
    }
}

/// The reference the tests track: moving, and accelerating.
fn ramp() -> Ramp {
    Ramp {
        q0: Vector2::new(0.9, -0.6),
        v: Vector2::new(1.5, -2.0),
        a: Vector2::new(-3.0, 4.0),
    }
}

/// A grid of postures and joint rates (some at rest), the base slightly off and moving.
fn states() -> impl Iterator<Item = State<2, 1>> {
    let postures = [-1.2, 0.3, 1.0, 2.4]
        .into_iter()
        .flat_map(|q1| [-2.0, 0.7, 1.9].map(|q2| Vector2::new(q1, q2)));
    postures.flat_map(|q| {
        [(2.5, -1.5), (-1.0, 3.0), (0.0, 0.0)].map(|(w1, w2)| State {
            q,
            xb: Vector1::new(0.004),
            qd: Vector2::new(w1, w2),
            xbd: Vector1::new(0.01),
        })
    })
}

/// `ū` at `(q, q̇)` and time `t` on the ramp.
fn u_bar<T: TrackingController<2>>(
    tracking: &T,
    ramp: &Ramp,
    t: f64,
    q: &Vector2<f64>,
    qd: &Vector2<f64>,
) -> Vector2<f64> {
    let r = ramp.at(t);
    tracking.slow_control(&(r.q - q), &(r.qd - qd), &r)
}

/// The slow motion `q̈ = ū(t, q, q̇)` from `(q, q̇)` at `t = 0` to `t = span` (either sign),
/// by RK4 in 20 steps; returns `(q, q̇, ū)` there.
fn slow_motion<T: TrackingController<2>>(
    tracking: &T,
    ramp: &Ramp,
    q: Vector2<f64>,
    qd: Vector2<f64>,
    span: f64,
) -> (Vector2<f64>, Vector2<f64>, Vector2<f64>) {
    let f = |t: f64, q: &Vector2<f64>, qd: &Vector2<f64>| (*qd, u_bar(tracking, ramp, t, q, qd));
    let h = span / 20.0;
    let (mut q, mut qd, mut t) = (q, qd, 0.0);
    for _ in 0..20 {
        let (k1q, k1v) = f(t, &q, &qd);
        let (k2q, k2v) = f(t + h / 2.0, &(q + k1q * (h / 2.0)), &(qd + k1v * (h / 2.0)));
        let (k3q, k3v) = f(t + h / 2.0, &(q + k2q * (h / 2.0)), &(qd + k2v * (h / 2.0)));
        let (k4q, k4v) = f(t + h, &(q + k3q * h), &(qd + k3v * h));
        q += (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (h / 6.0);
        qd += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
        t += h;
    }
    let u = u_bar(tracking, ramp, t, &q, &qd);
    (q, qd, u)
}

/// First and second derivatives at 0 of `f`, by central differences over `H = 1e-3` and
/// `H/2` combined by Richardson extrapolation (error `O(H⁴ ω⁴)` relative, `ω` the rate scale
/// of the motion; rounding `ε |f| / H²` stays far below it).
fn derivatives<const D: usize>(
    f: impl Fn(f64) -> SVector<f64, D>,
) -> (SVector<f64, D>, SVector<f64, D>) {
    const H: f64 = 1e-3;
    let here = f(0.0);
    let central = |h: f64| {
        let (ahead, behind) = (f(h), f(-h));
        (
            (ahead - behind) / (2.0 * h),
            (ahead - here * 2.0 + behind) / (h * h),
        )
    };
    let ((d1, d2), (h1, h2)) = (central(H), central(H / 2.0));
    ((h1 * 4.0 - d1) / 3.0, (h2 * 4.0 - d2) / 3.0)
}

/// `dx̄_b/dt` and `d²x̄_b/dt²` at `t = 0` along the slow motion from `(q, q̇)`.
fn manifold_rate_fd<M: BaseManipulator<2, 1>, T: TrackingController<2>>(
    model: &M,
    tracking: &T,
    ramp: &Ramp,
    q: Vector2<f64>,
    qd: Vector2<f64>,
) -> (Vector1<f64>, Vector1<f64>) {
    derivatives(|span| {
        let (q, qd, u) = slow_motion(tracking, ramp, q, qd, span);
        SlowFast::manifold(model, &q, &qd, &u)
    })
}

/// The PD law without its exact rate, so the controller takes the trait's default
/// (a forward difference of `slow_control` along the predicted motion).
struct PlainPd(Pd<2>);

impl TrackingController<2> for PlainPd {
    fn slow_control(
        &self,
        e: &SVector<f64, 2>,
        e_dot: &SVector<f64, 2>,
        r: &Reference<2>,
    ) -> SVector<f64, 2> {
        self.0.slow_control(e, e_dot, r)
    }
}

/// At a grid of moving states: the controller's `u_f` with the relative rate equals the
/// command on `η̇ = ẋ_b − dx̄_b/dt` with the independent rate, up to the controller's own
/// forward-difference error. Its difference over `δ = 1e-4 s` along a prediction exact to
/// first order in `ū` is off by `½ δ d²x̄_b/dt²` plus terms of the same order (the
/// prediction's neglected jerk); allowed: `δ |d²x̄_b/dt²|` plus 1e-3 of the rate. A flipped
/// sign instead costs twice one of the rate's terms (`∂x̄/∂q q̇`, `∂x̄/∂q̇ ū`, `∂x̄/∂ū dū/dt`),
/// a sizeable share of the rate itself at these states; that the rate's part of `u_f` is
/// not small (above 10% of `u_f`) at nine states in ten or more is asserted too.
fn check<T: TrackingController<2>>(tracking: &T, label: &str) {
    let plant = SeedPaper::default().build().unwrap();
    let st = Stabilizer::paper(FastGain::Damping { zeta: 0.7 })
        .unwrap()
        .with_relative_rate(true);
    let relative = CompositeController::new(&plant, tracking, st);
    let paper = CompositeController::new(&plant, tracking, st.with_relative_rate(false));
    let ramp = ramp();
    let mut worst: f64 = 0.0;
    let mut cases = 0;
    let mut sizeable = 0;
    for s in states() {
        let r = ramp.at(0.0);
        let out = relative.step(&s, &r).unwrap();
        let u_f_paper = paper.step(&s, &r).unwrap().u_f;
        let sf = SlowFast::new(&plant, &s.q, &s.qd, &out.u_bar).unwrap();
        assert!((sf.slow_manifold - out.slow_manifold).amax() < 1e-12);
        let (rate, second) = manifold_rate_fd(&plant, tracking, &ramp, s.q, s.qd);
        let expected = st.command(&sf, &out.eta, &(s.xbd - rate));
        // The part of u_f due to the rate: u_f is linear in η̇ (no command bound).
        let rate_part = (u_f_paper - expected).norm();
        if rate_part > 0.1 * u_f_paper.norm() {
            sizeable += 1;
        }
        // u_f per unit of η̇ (u_f is linear in η̇; the damping gain ignores η).
        let gain = st
            .command(&sf, &Vector1::zeros(), &Vector1::new(1.0))
            .norm();
        let allowed = gain * (1e-4 * second.norm() + 1e-3 * rate.norm());
        let err = (out.u_f - expected).norm() / allowed;
        assert!(
            err < 1.0,
            "{label}: at {s:?} u_f = {:?}, expected {:?} (dx̄_b/dt = {}, d²x̄_b/dt² = {}): error {err:.3} of the allowance",
            out.u_f,
            expected,
            rate[0],
            second[0]
        );
        worst = worst.max(err);
        cases += 1;
    }
    assert!(
        sizeable * 10 >= cases * 9,
        "{label}: the rate is sizeable at only {sizeable} of {cases} states"
    );
    println!(
        "{label}: {cases} states ({sizeable} with a sizeable rate), worst error {worst:.3} of the allowance"
    );
}

#[test]
fn relative_rate_follows_the_slow_manifold_along_the_slow_motion_pd() {
    check(&Pd::from_poles(5.0, 1.0), "PD (exact dū/dt)");
}

#[test]
fn relative_rate_follows_the_slow_manifold_along_the_slow_motion_default_rate() {
    check(&PlainPd(Pd::from_poles(5.0, 1.0)), "PD (default dū/dt)");
}

/// Sharper, for the PD law (whose `dū/dt` is exact): the controller's rate carries exactly
/// the first-order error of its prediction. Its forward difference over `δ` along
/// `q + q̇δ + ½ūδ²`, `q̇ + ūδ`, `ū + (dū/dt)δ` — which misses the true motion's
/// `½ (dū/dt) δ²` in `q̇` and `½ (d²ū/dt²) δ²` in `ū` — is
/// `dx̄/dt + ½δ (d²x̄/dt² − ∂x̄/∂q̇ · dū/dt − ∂x̄/∂ū · d²ū/dt²) + O(δ²)`. Held to that within
/// 2% of `½δ |d²x̄/dt²|`, it tells even the sign of the `½ūδ²` term (which moves the rate by
/// `δ ∂x̄/∂q · ū`, of the order of the difference's own truncation error).
#[test]
fn relative_rate_has_exactly_its_predictions_first_order_error() {
    const DELTA: f64 = 1e-4;
    let plant = SeedPaper::default().build().unwrap();
    let pd = Pd::from_poles(5.0, 1.0);
    let st = Stabilizer::paper(FastGain::Damping { zeta: 0.7 })
        .unwrap()
        .with_relative_rate(true);
    let ctrl = CompositeController::new(&plant, &pd, st);
    let ramp = ramp();
    let mut worst: f64 = 0.0;
    for s in states() {
        let out = ctrl.step(&s, &ramp.at(0.0)).unwrap();
        let sf = SlowFast::new(&plant, &s.q, &s.qd, &out.u_bar).unwrap();
        // The controller's rate, recovered from u_f = g (ẋ_b − dx̄/dt) (P = 1).
        let g = st.command(&sf, &Vector1::zeros(), &Vector1::new(1.0));
        let rate_ctrl = s.xbd[0] - g.dot(&out.u_f) / g.dot(&g);
        let (rate, second) = manifold_rate_fd(&plant, &pd, &ramp, s.q, s.qd);
        let (u_dot, u_ddot) = derivatives(|span| slow_motion(&pd, &ramp, s.q, s.qd, span).2);
        let u0 = out.u_bar;
        let m = |qd: &Vector2<f64>, u: &Vector2<f64>| SlowFast::manifold(&plant, &s.q, qd, u);
        // x̄ is quadratic in q̇ and linear in ū: these central differences are exact.
        let d_qd = (m(&(s.qd + u_dot * 1e-3), &u0) - m(&(s.qd - u_dot * 1e-3), &u0)) / 2e-3;
        let d_u = (m(&s.qd, &(u0 + u_ddot)) - m(&s.qd, &(u0 - u_ddot))) / 2.0;
        let predicted = rate[0] + 0.5 * DELTA * (second[0] - d_qd[0] - d_u[0]);
        let tol = 0.02 * 0.5 * DELTA * second[0].abs() + 1e-12;
        let err = (rate_ctrl - predicted).abs() / tol;
        assert!(
            err < 1.0,
            "at {s:?}: controller's rate {rate_ctrl}, predicted {predicted} (exact {}): {err:.3} of the tolerance",
            rate[0]
        );
        worst = worst.max(err);
    }
    println!("worst departure {worst:.3} of the tolerance");
}
