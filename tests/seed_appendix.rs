//! The seed paper's plant against Appendix A, corrected by hand (see the misprints listed in
//! `basedamp::model::SeedPaper`'s module docs), at many random states.

use basedamp::model::{BaseManipulator, SeedPaper, State};
use nalgebra::{Matrix2, Vector1, Vector2};
use proptest::prelude::*;

struct Closed {
    m_r: Matrix2<f64>,
    m_rb: Vector2<f64>,
    m_bb: f64,
    v: Vector2<f64>,
    g_arm: Vector2<f64>,
    c_br_vel: f64,
    g_base: f64,
}

/// Appendix A, corrected: `θ̇₁²` in K₂, `C_b/r = 0`, `(m₁+m₂) g` without `x_b`, plus the
/// base's own weight `M_b g` on the base row.
fn closed(p: &SeedPaper, th: Vector2<f64>, w: Vector2<f64>) -> Closed {
    let (m1, m2, a1, a2, g) = (p.m1, p.m2, p.a1, p.a2, p.g);
    let (c1, s1) = (th[0].cos(), th[0].sin());
    let (c2, s2) = (th[1].cos(), th[1].sin());
    let c12 = (th[0] + th[1]).cos();
    let s12 = (th[0] + th[1]).sin();
    let m11 = (m1 + m2) * a1 * a1 + m2 * a2 * a2 + 2.0 * m2 * a1 * a2 * c2;
    let m12 = m2 * a2 * a2 + m2 * a1 * a2 * c2;
    let m22 = m2 * a2 * a2;
    Closed {
        m_r: Matrix2::new(m11, m12, m12, m22),
        m_rb: Vector2::new((m1 + m2) * a1 * c1 + m2 * a2 * c12, m2 * a2 * c12),
        m_bb: p.mb + m1 + m2,
        v: Vector2::new(
            -m2 * a1 * a2 * (2.0 * w[0] * w[1] + w[1] * w[1]) * s2,
            m2 * a1 * a2 * w[0] * w[0] * s2,
        ),
        g_arm: Vector2::new(
            (m1 + m2) * g * a1 * c1 + m2 * g * a2 * c12,
            m2 * g * a2 * c12,
        ),
        c_br_vel: -(m1 + m2) * a1 * w[0] * w[0] * s1
            - m2 * a2 * (w[0] + w[1]) * (w[0] + w[1]) * s12,
        g_base: (m1 + m2 + p.mb) * g,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    #[test]
    fn general_model_matches_corrected_appendix(
        t1 in -4.0..4.0f64, t2 in -4.0..4.0f64, xb in -0.1..0.1f64,
        w1 in -5.0..5.0f64, w2 in -5.0..5.0f64, vb in -1.0..1.0f64,
    ) {
        let p = SeedPaper { static_equilibrium_origin: false, ..SeedPaper::default() };
        let plant = p.build().unwrap();
        let s = State {
            q: Vector2::new(t1, t2), xb: Vector1::new(xb),
            qd: Vector2::new(w1, w2), xbd: Vector1::new(vb),
        };
        let c = closed(&p, s.q, s.qd);
        let m = plant.mass_blocks(&s.q, &s.xb);
        let b = plant.bias(&s);
        let tol = 1e-12;
        prop_assert!((m.m_r - c.m_r).amax() < tol);
        prop_assert!((m.m_rb.column(0) - c.m_rb).amax() < tol);
        prop_assert!((m.m_bb[0] - c.m_bb).abs() < tol);
        prop_assert!((b.arm.coriolis - c.v).amax() < 1e-10);
        prop_assert!(b.arm.coupling.amax() < 1e-10, "C_b/r must vanish: {}", b.arm.coupling);
        prop_assert!((b.arm.gravity - c.g_arm).amax() < 1e-10);
        prop_assert!((b.base.coupling[0] - c.c_br_vel).abs() < 1e-10);
        prop_assert!((b.base.gravity[0] - c.g_base).abs() < 1e-10);
        prop_assert!((b.base.stiffness[0] - p.kb * xb).abs() < 1e-10);
        prop_assert!((b.base.damping[0] - p.base_damping() * vb).abs() < 1e-12);
    }
}

#[test]
fn printed_coupling_term_is_a_misprint() {
    // The printed C_b/r = −(m₁+m₂) a₁ ẋ_b θ̇₁ sin θ₁ is non-zero here, yet the energy
    // balance of the undamped plant only closes with C_b/r = 0 (tests/energy.rs).
    let p = SeedPaper::default();
    let printed = -(p.m1 + p.m2) * p.a1 * 0.7 * 2.0 * (0.4f64).sin();
    assert!(printed.abs() > 1e-2);
    let plant = p.build().unwrap();
    let s = State {
        q: Vector2::new(0.4, 0.2),
        xb: Vector1::new(0.01),
        qd: Vector2::new(2.0, -1.0),
        xbd: Vector1::new(0.7),
    };
    assert!(plant.bias(&s).arm.coupling.amax() < 1e-12);
}
