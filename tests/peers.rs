//! The peers of the paper's controller: linear analysis, input shaping, full-state LQR,
//! world-frame tip tracking (issue 15).

use basedamp::analysis::{base_modes, fast_subsystem_modes, linearize, modes_of};
use basedamp::model::{BaseManipulator, SeedPaper, State};
use nalgebra::{DMatrix, Matrix3, SVector, Vector2, Vector3};

const G: f64 = 9.81;

/// Independent point-mass formulas for the Table 1 arm on its vertical base (y up, angles
/// from the x axis): `M(q)` of `[q1, q2, y_b]`.
fn table1_mass(p: &SeedPaper, q: &Vector2<f64>) -> Matrix3<f64> {
    let (m1, m2, a1, a2) = (p.m1, p.m2, p.a1, p.a2);
    let c2 = q[1].cos();
    let m11 = m1 * a1 * a1 + m2 * (a1 * a1 + a2 * a2 + 2.0 * a1 * a2 * c2);
    let m12 = m2 * (a2 * a2 + a1 * a2 * c2);
    let m22 = m2 * a2 * a2;
    let r1 = (m1 + m2) * a1 * q[0].cos() + m2 * a2 * (q[0] + q[1]).cos();
    let r2 = m2 * a2 * (q[0] + q[1]).cos();
    let mbb = p.mb + m1 + m2;
    Matrix3::new(m11, m12, r1, m12, m22, r2, r1, r2, mbb)
}

#[test]
fn linearization_hanging_at_rest_matches_the_analytic_one() {
    let p = SeedPaper::default();
    for plant in [
        Box::new(p.closed_form().unwrap()) as Box<dyn BaseManipulator<2, 1>>,
        Box::new(p.build().unwrap()),
    ] {
        let q = SeedPaper::hanging();
        let x = State::at_rest(q, SVector::zeros());
        let lin = linearize(&*plant, &x, &Vector2::zeros(), &SVector::zeros()).unwrap();
        let m_inv = table1_mass(&p, &q).try_inverse().unwrap();
        // Gravity stiffness dG/dq at the hanging posture, and the spring on the base.
        let k = Matrix3::new(
            G * ((p.m1 + p.m2) * p.a1 + p.m2 * p.a2),
            G * p.m2 * p.a2,
            0.0,
            G * p.m2 * p.a2,
            G * p.m2 * p.a2,
            0.0,
            0.0,
            0.0,
            p.kb,
        );
        let c = Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, p.base_damping());
        let stiff = -m_inv * k;
        let damp = -m_inv * c;
        for i in 0..3 {
            for j in 0..3 {
                let id = if i == j { 1.0 } else { 0.0 };
                assert_eq!(lin.a[(i, j)], 0.0);
                assert_eq!(lin.a[(i, 3 + j)], id);
                let tol = 1e-7 * stiff.norm();
                assert!(
                    (lin.a[(3 + i, j)] - stiff[(i, j)]).abs() < tol,
                    "A[{},{}]",
                    3 + i,
                    j
                );
                assert!(
                    (lin.a[(3 + i, 3 + j)] - damp[(i, j)]).abs() < 1e-7,
                    "A[{},{}]",
                    3 + i,
                    3 + j
                );
                if j < 2 {
                    assert!((lin.b[(3 + i, j)] - m_inv[(i, j)]).abs() < 1e-6 * m_inv.norm());
                }
            }
            assert!((lin.e[(3 + i, 0)] - m_inv[(i, 2)]).abs() < 1e-6 * m_inv.norm());
        }
        // Hanging, M_rb = 0: the base row is decoupled from the joints.
        assert!(lin.a[(5, 0)].abs() < 1e-6 && lin.a[(5, 1)].abs() < 1e-6);
        // Base stiffness block: −K_b/(M_b+m1+m2).
        let w2 = p.kb / (p.mb + p.m1 + p.m2);
        assert!((lin.a[(5, 2)] + w2).abs() < 1e-6 * w2);
    }
}

#[test]
fn linearization_structure_at_a_moving_state() {
    // Horizontal arm, moving: the kinematic rows are exact, the input block is M⁻¹ (so
    // symmetric positive definite in its square part) and the mass blocks are independent
    // of x_b for the translational base (zero x_b columns except the spring's).
    let p = SeedPaper::default();
    let plant = p.closed_form().unwrap();
    let q = Vector2::new(0.3, -0.7);
    let x = State {
        q,
        xb: SVector::<f64, 1>::new(0.01),
        qd: Vector2::new(1.5, -2.0),
        xbd: SVector::<f64, 1>::new(0.2),
    };
    let tau = Vector2::new(0.4, -0.1);
    let lin = linearize(&plant, &x, &tau, &SVector::zeros()).unwrap();
    let m_inv = table1_mass(&p, &q).try_inverse().unwrap();
    let bt = Matrix3::from_fn(|i, j| {
        if j < 2 {
            lin.b[(3 + i, j)]
        } else {
            lin.e[(3 + i, 0)]
        }
    });
    assert!((bt - m_inv).norm() < 1e-7 * m_inv.norm(), "{bt} vs {m_inv}");
    // ∂q̈/∂x_b = −M⁻¹ e_3 K_b: the spring is the only x_b dependence.
    let col = lin.a.column(2).rows(3, 3).into_owned();
    let expect = -m_inv.column(2) * p.kb;
    assert!((Vector3::from_iterator(col.iter().copied()) - expect).norm() < 1e-6 * expect.norm());
    // The damping column: C_b only (no velocity-product term in ẋ_b for a translation).
    let col = lin.a.column(5).rows(3, 3).into_owned();
    let expect = -m_inv.column(2) * p.base_damping();
    assert!((Vector3::from_iterator(col.iter().copied()) - expect).norm() < 1e-6);
    // Errors name a bad input.
    let mut bad = x;
    bad.qd[1] = f64::NAN;
    assert!(linearize(&plant, &bad, &tau, &SVector::zeros()).is_err());
}

#[test]
fn table1_base_mode_is_15_rad_per_s_with_2_percent_damping() {
    let p = SeedPaper::default();
    let plant = p.closed_form().unwrap();
    let w = (p.kb / (p.mb + p.m1 + p.m2)).sqrt();
    assert!((w - 15.046).abs() < 1e-3);
    for q in [
        SeedPaper::hanging(),
        Vector2::new(0.0, 0.0),
        Vector2::new(1.0, 1.0),
    ] {
        for modes in [
            base_modes(&plant, &q, &SVector::zeros()).unwrap(),
            fast_subsystem_modes(&plant, &q).unwrap(),
        ] {
            assert_eq!(modes.len(), 1);
            assert!((modes[0].natural_frequency - w).abs() < 1e-6 * w);
            assert!((modes[0].damping_ratio - 0.02).abs() < 1e-8);
            let mn = modes[0].shape[0] * modes[0].shape[0] * (p.mb + p.m1 + p.m2);
            assert!((mn - 1.0).abs() < 1e-12);
        }
    }
}

#[test]
fn two_dof_modes_match_the_closed_form() {
    // Two equal masses, three equal springs in a chain: ω² = k/m and 3k/m, shapes (1,1)
    // and (1,−1); proportional damping C = αK gives ζ = αω/2.
    let (m, k, alpha) = (2.0, 50.0, 0.01);
    let mm = DMatrix::from_row_slice(2, 2, &[m, 0.0, 0.0, m]);
    let kk = DMatrix::from_row_slice(2, 2, &[2.0 * k, -k, -k, 2.0 * k]);
    let cc = &kk * alpha;
    let modes = modes_of(&mm, &kk, &cc).unwrap();
    for (mode, (w2, sign)) in modes.iter().zip([(k / m, 1.0), (3.0 * k / m, -1.0)]) {
        let w: f64 = w2.sqrt();
        assert!((mode.natural_frequency - w).abs() < 1e-10 * w);
        assert!((mode.damping_ratio - alpha * w / 2.0).abs() < 1e-10);
        assert!((mode.shape[0] * sign - mode.shape[1]).abs() < 1e-10);
    }
}
