//! The printed Appendix A against the plant. The corrected closed form is the library's
//! `model::AppendixA`, held term by term to the general chain and to the dynamics
//! identities in `tests/suite/model/dynamics.rs`; here, what each misprint (src/model/paper.rs) would do
//! to the physics, measured on the plant: the printed `K₂` is not a kinetic energy, the
//! printed `C_b/r` breaks the energy balance of the undamped plant, and the printed gravity
//! term of `C_br` would stiffen the base spring.

use basedamp::model::{BaseManipulator, PlanarArmOnBase, SeedPaper, State};
use nalgebra::{Vector1, Vector2};

/// A few moving states (angles in rad, rates in rad/s and m/s).
fn states() -> Vec<State<2, 1>> {
    let mut v = Vec::new();
    for (i, q1) in [-1.3, 0.4, 2.2].into_iter().enumerate() {
        for (j, q2) in [-2.1, 0.2, 1.1].into_iter().enumerate() {
            let k = (3 * i + j) as f64;
            v.push(State {
                q: Vector2::new(q1, q2),
                xb: Vector1::new(0.01 * (k - 4.0)),
                qd: Vector2::new(2.0 - 0.5 * k, 0.3 * k - 1.0),
                xbd: Vector1::new(0.7 - 0.15 * k),
            });
        }
    }
    v
}

/// The kinetic energy `K_b + K₁ + K₂` as Appendix A writes it; `printed_k2` takes its `K₂`
/// with `(θ̇₁ + θ̇₁θ̇₂)`, otherwise the corrected `(θ̇₁² + θ̇₁θ̇₂)`.
fn appendix_kinetic(p: &SeedPaper, s: &State<2, 1>, printed_k2: bool) -> f64 {
    let (t1, t2) = (s.q[0], s.q[1]);
    let (w1, w2, vb) = (s.qd[0], s.qd[1], s.xbd[0]);
    let kb = 0.5 * p.mb * vb * vb;
    let k1 = 0.5 * p.m1 * (p.a1 * p.a1 * w1 * w1 + vb * vb + 2.0 * p.a1 * w1 * vb * t1.cos());
    let cross = if printed_k2 {
        w1 + w1 * w2
    } else {
        w1 * w1 + w1 * w2
    };
    let k2 = 0.5
        * p.m2
        * (p.a1 * p.a1 * w1 * w1
            + p.a2 * p.a2 * (w1 + w2) * (w1 + w2)
            + 2.0 * p.a1 * p.a2 * cross * t2.cos()
            + 2.0 * p.a1 * w1 * vb * t1.cos()
            + 2.0 * p.a2 * vb * (w1 + w2) * (t1 + t2).cos()
            + vb * vb);
    kb + k1 + k2
}

/// Misprint 1: the printed `K₂` is not a kinetic energy — not homogeneous of degree 2 in
/// the rates, and not the plant's `½ Ẋᵀ M Ẋ` — while the corrected one is both, and the
/// printed `M_r` is the corrected energy's Hessian.
#[test]
fn printed_k2_is_not_a_kinetic_energy() {
    let p = SeedPaper::default();
    let plant = p.build().unwrap();
    let mut worst_printed: f64 = 0.0;
    for s in states() {
        let t = plant.kinetic_energy(&s);
        let corrected = appendix_kinetic(&p, &s, false);
        assert!(
            (corrected - t).abs() <= 1e-13 * t.max(1e-3),
            "{corrected} vs {t}"
        );
        // Doubling every rate multiplies a kinetic energy by exactly 4.
        let fast = State {
            qd: s.qd * 2.0,
            xbd: s.xbd * 2.0,
            ..s
        };
        let t_fast = plant.kinetic_energy(&fast);
        assert!((t_fast - 4.0 * t).abs() <= 1e-13 * t_fast);
        let printed = appendix_kinetic(&p, &s, true);
        let printed_fast = appendix_kinetic(&p, &fast, true);
        let off = (printed_fast - 4.0 * printed)
            .abs()
            .max((printed - t).abs());
        worst_printed = worst_printed.max(off / t);
        // The printed M_r is consistent with the corrected K₂.
        let c2 = s.q[1].cos();
        let m12 = p.m2 * p.a2 * p.a2 + p.m2 * p.a1 * p.a2 * c2;
        let m11 = (p.m1 + p.m2) * p.a1 * p.a1 + p.m2 * p.a2 * p.a2 + 2.0 * p.m2 * p.a1 * p.a2 * c2;
        let m_r = plant.mass_blocks(&s.q, &s.xb).m_r;
        for (a, b) in m_r.iter().zip([m11, m12, m12, p.m2 * p.a2 * p.a2]) {
            assert!(
                (a - b).abs() < 1e-14,
                "M_r {m_r} against the printed {m11}, {m12}"
            );
        }
    }
    println!("printed K₂: worst relative departure from a kinetic energy {worst_printed:.3}");
    assert!(
        worst_printed > 1e-2,
        "the printed K₂ should be visibly wrong"
    );
}

/// The printed `C_b/r = [−(m₁+m₂) a₁ ẋ_b θ̇₁ sin θ₁, 0]ᵀ` at `s`.
fn printed_coupling(p: &SeedPaper, s: &State<2, 1>) -> Vector2<f64> {
    Vector2::new(
        -(p.m1 + p.m2) * p.a1 * s.xbd[0] * s.qd[0] * s.q[0].sin(),
        0.0,
    )
}

/// `(q̈, ẍ_b)` of the unforced plant, with the printed `C_b/r` added to its arm-row bias
/// if `with_printed`.
fn accel(
    plant: &PlanarArmOnBase<2, 1>,
    p: &SeedPaper,
    s: &State<2, 1>,
    with_printed: bool,
) -> (Vector2<f64>, Vector1<f64>) {
    let tau = if with_printed {
        -printed_coupling(p, s)
    } else {
        Vector2::zeros()
    };
    let a = plant.forward_dynamics(s, &tau, &Vector1::zeros());
    (a.qdd, a.xbdd)
}

/// The state after `span` (either sign) of the motion, by RK4 in 40 steps.
fn advance(
    plant: &PlanarArmOnBase<2, 1>,
    p: &SeedPaper,
    s: State<2, 1>,
    span: f64,
    with_printed: bool,
) -> State<2, 1> {
    let h = span / 40.0;
    let f = |s: &State<2, 1>| {
        let (qdd, xbdd) = accel(plant, p, s, with_printed);
        State {
            q: s.qd,
            xb: s.xbd,
            qd: qdd,
            xbd: xbdd,
        }
    };
    let add = |s: &State<2, 1>, d: &State<2, 1>, k: f64| State {
        q: s.q + d.q * k,
        xb: s.xb + d.xb * k,
        qd: s.qd + d.qd * k,
        xbd: s.xbd + d.xbd * k,
    };
    let mut s = s;
    for _ in 0..40 {
        let k1 = f(&s);
        let k2 = f(&add(&s, &k1, h / 2.0));
        let k3 = f(&add(&s, &k2, h / 2.0));
        let k4 = f(&add(&s, &k3, h));
        let k = add(&add(&add(&k1, &k2, 2.0), &k3, 2.0), &k4, 1.0);
        s = add(&s, &k, h / 6.0);
    }
    s
}

/// Misprint 2: with no damping and no input, `dE/dt = 0`. Measured along the motion by a
/// central difference of the plant's energy, it is zero with the plant's `C_b/r = 0`; with
/// the printed `C_b/r` put into the dynamics, energy flows at `−θ̇₁ C_b/r,1` — the amount
/// the test measures.
#[test]
fn printed_coupling_term_breaks_the_energy_balance() {
    let p = SeedPaper {
        damping_ratio: 0.0,
        ..SeedPaper::default()
    };
    let plant = p.build().unwrap();
    // Central difference: its error (H ω)²/6 relative, ω ≲ 20 rad/s here, is below 1e-6.
    const H: f64 = 1e-4;
    let power = |s: &State<2, 1>, printed: bool| {
        let e = |span| plant.total_energy(&advance(&plant, &p, *s, span, printed));
        (e(H) - e(-H)) / (2.0 * H)
    };
    let mut checked = 0;
    for s in states() {
        assert!(plant.bias(&s).arm.coupling.amax() < 1e-12);
        let leak = -s.qd[0] * printed_coupling(&p, &s)[0];
        // The scale of the power terms: the largest joint or base power of gravity or spring.
        let b = plant.bias(&s);
        let scale = (s.qd.component_mul(&b.arm.gravity).amax())
            .max((s.xbd[0] * (b.base.gravity[0] + b.base.stiffness[0])).abs());
        let closed = power(&s, false);
        assert!(
            closed.abs() < 1e-8 * scale,
            "dE/dt = {closed} (scale {scale})"
        );
        let broken = power(&s, true);
        if leak.abs() > 1e-3 * scale {
            assert!(
                (broken - leak).abs() < 1e-5 * leak.abs(),
                "measured dE/dt {broken}, printed term's power {leak}"
            );
            checked += 1;
        }
    }
    assert!(checked >= 5, "only {checked} states with a visible leak");
}

/// Misprint 3: the base row's potential force is `∂P/∂x_b` of the plant's potential, which
/// has slope `K_b` in `x_b` (the paper's own `P₁ + P₂ + P_b` gives `(m₁+m₂) g + K_b x_b`);
/// the printed `(m₁+m₂) g x_b` would add `(m₁+m₂) g` to the base's stiffness.
#[test]
fn printed_gravity_term_of_c_br_would_stiffen_the_base() {
    let p = SeedPaper::default();
    let plant = p.build().unwrap();
    const H: f64 = 1e-3;
    for s in states() {
        let pot = |xb: f64| plant.potential_energy(&s.q, &Vector1::new(xb));
        let x = s.xb[0];
        let slope = (pot(x + H) - pot(x - H)) / (2.0 * H);
        let b = plant.bias(&s).base;
        let force = b.gravity[0] + b.stiffness[0];
        assert!(
            (slope - force).abs() < 1e-7 * force.abs().max(1.0),
            "{slope} vs {force}"
        );
        let stiffness = (pot(x + H) - 2.0 * pot(x) + pot(x - H)) / (H * H);
        // P is quadratic in x_b: the second difference is exact up to rounding, ε|P|/H².
        let tol = 1e-6 * p.kb;
        assert!((stiffness - p.kb).abs() < tol, "∂²P/∂x_b² = {stiffness}");
        // The printed term's slope is off by (m₁+m₂) g ≈ 5 N/m, 6000 times that tolerance.
        let printed = p.kb + (p.m1 + p.m2) * p.g;
        assert!((stiffness - printed).abs() > 1e3 * tol);
    }
}
