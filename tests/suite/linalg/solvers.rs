//! The linear algebra module against closed forms and independent computations: DARE and
//! discrete LQR, the matrix exponential and ZOH, Lyapunov equations, the fixed-size square
//! root and eigenvalues, and the definiteness check.

use basedamp::linalg::{
    Definiteness, DefinitenessError, MatrixError, RiccatiError, care, dare, dare_residual, dlqr,
    dlyap, expm, lyap, matrix_sign, sqrtm_positive, symmetric_definite, symmetric_eigenvalues, zoh,
};
use nalgebra::{DMatrix, DVector, Matrix3, SMatrix};
use proptest::prelude::*;

use crate::common::bounded_eigenvalues;

fn m(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(r, c, v)
}

fn s(v: f64) -> DMatrix<f64> {
    DMatrix::from_element(1, 1, v)
}

/// `None` where the QR iteration does not converge (see `bounded_eigenvalues`).
fn spectral_radius(a: &DMatrix<f64>) -> Option<f64> {
    bounded_eigenvalues(a.clone()).map(|e| e.iter().map(|l| l.norm()).fold(0.0, f64::max))
}

/// The Riccati difference equation iterated from `X = 0` to its fixed point: an independent
/// (slow, linearly convergent) route to the stabilizing DARE solution when `(A, B)` is
/// stabilizable and `(Q^½, A)` detectable.
fn value_iteration(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> DMatrix<f64> {
    let mut x = DMatrix::zeros(a.nrows(), a.nrows());
    for _ in 0..200_000 {
        let s = r + b.transpose() * &x * b;
        let k = s.try_inverse().unwrap() * b.transpose() * &x * a;
        let next = q + a.transpose() * &x * a - a.transpose() * &x * b * k;
        let done = (&next - &x).amax() <= 1e-15 * next.amax();
        x = (&next + next.transpose()) * 0.5;
        if done {
            break;
        }
    }
    x
}

#[test]
fn scalar_dare_matches_closed_form() {
    // x (r + b²x) = a² x r + q (r + b² x)  ⇒  b²x² + (r − a²r − qb²) x − qr = 0.
    for (a, b, q, r) in [
        (1.0, 1.0, 1.0, 1.0),
        (0.5, 2.0, 3.0, 0.1),
        (-1.7, 0.3, 0.2, 2.0),
        (2.0, 1.0, 0.0, 1.0),
        (0.0, 1.0, 1.0, 1.0),
    ] {
        let x = dare(&s(a), &s(b), &s(q), &s(r)).unwrap()[0];
        let p = r - a * a * r - q * b * b;
        let exact = (-p + (p * p + 4.0 * b * b * q * r).sqrt()) / (2.0 * b * b);
        assert!(
            (x - exact).abs() <= 1e-12 * exact.abs().max(1.0),
            "{a} {b} {q} {r}: {x} vs {exact}"
        );
        let (k, _) = dlqr(&s(a), &s(b), &s(q), &s(r)).unwrap();
        assert!((k[0] - b * x * a / (r + b * b * x)).abs() <= 1e-12 * k[0].abs().max(1.0));
        assert!((a - b * k[0]).abs() < 1.0);
    }
}

#[test]
fn scalar_dare_with_its_closed_loop_pole_next_to_plus_or_minus_one() {
    // A marginal a = ±1 barely weighted: the pole sits 1e-6 inside the unit circle, next to
    // where one of the two Cayley transforms of the pencil is singular, so the solver must
    // invert the other one (the better conditioned).
    for a in [1.0, -1.0] {
        let q = 1e-12;
        let x = dare(&s(a), &s(1.0), &s(q), &s(1.0)).unwrap()[0];
        let exact = (q + (q * q + 4.0 * q).sqrt()) / 2.0;
        assert!((x - exact).abs() <= 1e-9 * exact, "a = {a}: {x} vs {exact}");
        let (k, _) = dlqr(&s(a), &s(1.0), &s(q), &s(1.0)).unwrap();
        let pole = a - k[0];
        assert!(
            pole.abs() < 1.0 && pole.abs() > 1.0 - 1e-5,
            "a = {a}: pole {pole}"
        );
    }
}

#[test]
fn unseen_unstable_mode_is_mirrored_by_hand() {
    // a = 2, q = 0: x = r (a² − 1) / b² = 3, K = 1.5, closed loop 1/a = 0.5.
    let (k, x) = dlqr(&s(2.0), &s(1.0), &s(0.0), &s(1.0)).unwrap();
    assert!((x[0] - 3.0).abs() < 1e-13 && (k[0] - 1.5).abs() < 1e-13);
    // Decoupled diag(0.5, 2), B = I, Q = I, R = I: two scalar problems.
    let a = m(2, 2, &[0.5, 0.0, 0.0, 2.0]);
    let i2 = DMatrix::identity(2, 2);
    let x = dare(&a, &i2, &i2, &i2).unwrap();
    for (i, ai) in [0.5f64, 2.0].into_iter().enumerate() {
        let p = 1.0 - ai * ai - 1.0;
        let exact = (-p + (p * p + 4.0).sqrt()) / 2.0;
        assert!(
            (x[(i, i)] - exact).abs() < 1e-13,
            "{} vs {exact}",
            x[(i, i)]
        );
    }
    assert!(x[(0, 1)].abs() < 1e-13);
}

#[test]
fn discretized_double_integrator_matches_value_iteration() {
    let t = 0.1;
    let a = m(2, 2, &[1.0, t, 0.0, 1.0]);
    let b = m(2, 1, &[t * t / 2.0, t]);
    let q = m(2, 2, &[1.0, 0.0, 0.0, 0.5]);
    let r = s(0.3);
    let (k, x) = dlqr(&a, &b, &q, &r).unwrap();
    let reference = value_iteration(&a, &b, &q, &r);
    assert!(
        (&x - &reference).amax() <= 1e-9 * x.amax(),
        "{x} vs {reference}"
    );
    assert!(dare_residual(&a, &b, &q, &r, &x).amax() <= 1e-12 * x.amax());
    let rho = spectral_radius(&(&a - &b * &k)).unwrap();
    assert!(rho < 1.0 && rho > 0.5, "closed-loop radius {rho}");
}

#[test]
fn dare_tends_to_care_as_the_sample_time_vanishes() {
    // ZOH of (A, B) with Q T and R T: X_d(T) = X_c + O(T).
    let a = m(2, 2, &[0.0, 1.0, -4.0, -0.2]);
    let b = m(2, 1, &[0.0, 1.0]);
    let q = m(2, 2, &[2.0, 0.0, 0.0, 1.0]);
    let r = s(0.5);
    let xc = care(&a, &b, &q, &r).unwrap();
    let err = |t: f64| {
        let (phi, gamma) = zoh(&a, &b, t).unwrap();
        let xd = dare(&phi, &gamma, &(&q * t), &(&r * t)).unwrap();
        (&xd - &xc).amax() / xc.amax()
    };
    let (e1, e2) = (err(1e-2), err(1e-3));
    assert!(e2 < 5e-3, "relative difference {e2} at T = 1 ms");
    // First order: ten times smaller T, about ten times closer.
    assert!(e1 / e2 > 7.0 && e1 / e2 < 13.0, "{e1} / {e2}");
}

#[test]
fn steady_state_kalman_filter_from_the_dual_dare() {
    // x⁺ = Φx + w, y = Hx + v: P = dare(Φᵀ, Hᵀ, W, V), L = Φ P Hᵀ (H P Hᵀ + V)⁻¹.
    let phi = m(2, 2, &[0.99, 0.05, -0.4, 0.98]);
    let h = m(1, 2, &[1.0, 0.0]);
    let w = m(2, 2, &[1e-4, 0.0, 0.0, 1e-3]);
    let v = s(1e-2);
    let p = dare(&phi.transpose(), &h.transpose(), &w, &v).unwrap();
    let l = &phi * &p * h.transpose() * (&h * &p * h.transpose() + &v).try_inverse().unwrap();
    // P is the fixed point of the filter's covariance recursion.
    let mut pk = DMatrix::<f64>::identity(2, 2);
    for _ in 0..100_000 {
        let g = &phi * &pk * h.transpose() * (&h * &pk * h.transpose() + &v).try_inverse().unwrap();
        pk = &phi * &pk * phi.transpose() + &w - &g * &h * &pk * phi.transpose();
    }
    assert!((&p - &pk).amax() <= 1e-9 * p.amax(), "{p} vs {pk}");
    assert!(spectral_radius(&(&phi - &l * &h)).unwrap() < 1.0);
}

#[test]
fn dare_refuses_what_has_no_stabilizing_solution() {
    // Unreachable unstable mode |λ| = 2.
    let a = m(2, 2, &[0.5, 0.0, 0.0, 2.0]);
    let b = m(2, 1, &[1.0, 0.0]);
    let e = dare(&a, &b, &DMatrix::identity(2, 2), &s(1.0)).unwrap_err();
    assert!(
        matches!(e, RiccatiError::NotStabilizable { re, .. } if (re - 2.0).abs() < 1e-12),
        "{e:?}"
    );
    // A rotation (|λ| = 1) that B cannot reach.
    let c = 0.6f64;
    let rot = m(2, 2, &[c, -0.8, 0.8, c]);
    let e = dare(
        &rot,
        &DMatrix::zeros(2, 1),
        &DMatrix::identity(2, 2),
        &s(1.0),
    )
    .unwrap_err();
    assert!(matches!(e, RiccatiError::NotStabilizable { .. }), "{e:?}");
    // A mode on the unit circle that Q does not see: x = 0 solves it, but does not stabilize.
    let e = dare(&s(1.0), &s(1.0), &s(0.0), &s(1.0)).unwrap_err();
    assert!(
        matches!(e, RiccatiError::NotDetectable { re, .. } if (re - 1.0).abs() < 1e-12),
        "{e:?}"
    );
    // Also λ = −1 (where the Cayley transform's sum M + L is singular).
    let e = dare(&s(-1.0), &s(1.0), &s(0.0), &s(1.0)).unwrap_err();
    assert!(matches!(e, RiccatiError::NotDetectable { .. }), "{e:?}");
    // Empty and non-finite data.
    let z = DMatrix::<f64>::zeros(0, 0);
    assert_eq!(dare(&z, &z, &z, &z).unwrap_err(), RiccatiError::Empty);
    let e = dare(&s(0.5), &s(f64::NAN), &s(1.0), &s(1.0)).unwrap_err();
    assert!(
        matches!(e, RiccatiError::NotFinite { what: "B", .. }),
        "{e:?}"
    );
    let e = dare(&s(0.5), &s(1.0), &s(1.0), &s(f64::INFINITY)).unwrap_err();
    assert!(
        matches!(e, RiccatiError::NotFinite { what: "R", .. }),
        "{e:?}"
    );
    let e = dare(&s(0.5), &s(1.0), &s(1.0), &s(-1.0)).unwrap_err();
    assert_eq!(e, RiccatiError::BadWeight { what: "R" });
    let q = m(2, 2, &[1.0, 0.5, 0.0, 1.0]);
    let e = dare(
        &DMatrix::identity(2, 2),
        &DMatrix::identity(2, 2),
        &q,
        &DMatrix::identity(2, 2),
    )
    .unwrap_err();
    assert_eq!(e, RiccatiError::BadWeight { what: "Q" });
}

#[test]
fn dare_without_inputs_is_a_lyapunov_equation() {
    // B is n×0: X = AᵀXA + Q for a Schur-stable A.
    let a = m(2, 2, &[0.5, 0.2, 0.0, -0.3]);
    let q = m(2, 2, &[1.0, 0.1, 0.1, 2.0]);
    let x = dare(&a, &DMatrix::zeros(2, 0), &q, &DMatrix::zeros(0, 0)).unwrap();
    let y = dlyap(&a, &q).unwrap();
    assert!((&x - &y).amax() < 1e-13);
    let e = dare(
        &s(1.5),
        &DMatrix::zeros(1, 0),
        &s(1.0),
        &DMatrix::zeros(0, 0),
    )
    .unwrap_err();
    assert!(matches!(e, RiccatiError::NotStabilizable { .. }), "{e:?}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn random_dare_matches_value_iteration(
        av in prop::collection::vec(-1.2..1.2f64, 9),
        bv in prop::collection::vec(-1.0..1.0f64, 6),
        qd in prop::collection::vec(0.1..3.0f64, 3),
        rd in prop::collection::vec(0.2..2.0f64, 2),
    ) {
        let a = DMatrix::from_column_slice(3, 3, &av);
        let b = DMatrix::from_column_slice(3, 2, &bv);
        let mut ctrb = DMatrix::zeros(3, 6);
        let mut blk = b.clone();
        for i in 0..3 { ctrb.view_mut((0, 2 * i), (3, 2)).copy_from(&blk); blk = &a * blk; }
        let sv = ctrb.singular_values();
        prop_assume!(sv.min() > 1e-2 * sv.max());
        let q = DMatrix::from_diagonal(&DVector::from_vec(qd));
        let r = DMatrix::from_diagonal(&DVector::from_vec(rd));
        let (k, x) = dlqr(&a, &b, &q, &r).unwrap();
        let Some(rho) = spectral_radius(&(&a - &b * &k)) else {
            return Err(TestCaseError::reject("no Schur form within the bound"));
        };
        prop_assert!(rho < 1.0, "closed-loop radius {rho}");
        let res = dare_residual(&a, &b, &q, &r, &x);
        prop_assert!(res.amax() <= 1e-11 * x.amax(), "residual {}", res.amax());
        prop_assert!(x.clone().symmetric_eigenvalues().min() > 0.0);
        // Value iteration converges like rho², so only where that is fast enough.
        if rho < 0.95 {
            let reference = value_iteration(&a, &b, &q, &r);
            prop_assert!((&x - &reference).amax() <= 1e-8 * x.amax(), "{x} vs {reference}");
        }
    }
}

#[test]
fn expm_matches_closed_forms() {
    // Rotation generator: e^{[0 −w; w 0] t} = [cos −sin; sin cos], small and large angles
    // (the large one goes through scaling and squaring).
    for wt in [1e-3, 0.3, 2.0, 50.0] {
        let e = expm(&m(2, 2, &[0.0, -wt, wt, 0.0])).unwrap();
        let (c, sn) = (wt.cos(), wt.sin());
        let exact = m(2, 2, &[c, -sn, sn, c]);
        assert!((&e - &exact).amax() <= 1e-14 * wt.max(1.0), "{wt}: {e}");
    }
    // Nilpotent: e^N = I + N + N²/2.
    let n = m(3, 3, &[0.0, 2.0, -1.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0]);
    let exact = DMatrix::identity(3, 3) + &n + &n * &n * 0.5;
    assert!((expm(&n).unwrap() - exact).amax() < 1e-14);
    // Diagonal, over a wide range (the 30 needs five squarings).
    let d = [-30.0, -1.0, 0.0, 0.5, 30.0];
    let e = expm(&DMatrix::from_diagonal(&DVector::from_row_slice(&d))).unwrap();
    for (i, di) in d.iter().enumerate() {
        let exact = di.exp();
        assert!(
            (e[(i, i)] - exact).abs() <= 1e-13 * exact,
            "{di}: {} vs {exact}",
            e[(i, i)]
        );
    }
    assert!((e.sum() - e.diagonal().sum()).abs() == 0.0);
    // A similarity: e^{S D S⁻¹} = S e^D S⁻¹.
    let sm = m(2, 2, &[1.0, 2.0, 0.5, 3.0]);
    let si = sm.clone().try_inverse().unwrap();
    let dm = m(2, 2, &[-2.0, 0.0, 0.0, 1.5]);
    let lhs = expm(&(&sm * &dm * &si)).unwrap();
    let rhs = &sm * m(2, 2, &[(-2f64).exp(), 0.0, 0.0, 1.5f64.exp()]) * &si;
    assert!((&lhs - &rhs).amax() < 1e-13 * rhs.amax());
    // e^A e^{−A} = I, and the empty matrix.
    let a = m(3, 3, &[0.3, -1.2, 4.0, 2.0, -0.5, 0.1, -3.0, 0.7, 1.1]);
    let p = expm(&a).unwrap() * expm(&(-&a)).unwrap();
    assert!((p - DMatrix::identity(3, 3)).amax() < 1e-12);
    assert_eq!(expm(&DMatrix::zeros(0, 0)).unwrap().shape(), (0, 0));
}

#[test]
fn expm_rejects_bad_input() {
    assert!(matches!(
        expm(&DMatrix::zeros(2, 3)),
        Err(MatrixError::NotSquare { what: "A", .. })
    ));
    let e = expm(&m(2, 2, &[0.0, f64::NAN, 0.0, 0.0])).unwrap_err();
    assert!(
        matches!(
            e,
            MatrixError::NotFinite {
                what: "A",
                row: 0,
                col: 1,
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(
        expm(&s(1000.0)).unwrap_err(),
        MatrixError::Overflow { what: "expm" }
    );
}

#[test]
fn zoh_matches_closed_forms() {
    // Double integrator: Φ = [1 T; 0 1], Γ = [T²/2; T].
    let t = 0.02;
    let (phi, gamma) = zoh(&m(2, 2, &[0.0, 1.0, 0.0, 0.0]), &m(2, 1, &[0.0, 1.0]), t).unwrap();
    assert!((phi - m(2, 2, &[1.0, t, 0.0, 1.0])).amax() < 1e-16);
    assert!((gamma - m(2, 1, &[t * t / 2.0, t])).amax() < 1e-17);
    // Scalar: Φ = e^{aT}, Γ = (e^{aT} − 1) b / a.
    let (a, b, t) = (-3.0, 2.0, 0.7);
    let (phi, gamma) = zoh(&s(a), &s(b), t).unwrap();
    assert!((phi[0] - (a * t).exp()).abs() < 1e-15);
    assert!((gamma[0] - ((a * t).exp() - 1.0) * b / a).abs() < 1e-15);
    // Errors name the argument.
    let e = zoh(&s(1.0), &DMatrix::zeros(2, 1), 0.1).unwrap_err();
    assert!(matches!(
        e,
        MatrixError::DimensionMismatch { what: "B", .. }
    ));
    let e = zoh(&s(1.0), &s(1.0), f64::NAN).unwrap_err();
    assert!(matches!(e, MatrixError::NotFinite { what: "t", .. }));
}

#[test]
fn lyapunov_equations_solve_and_refuse() {
    let a = m(3, 3, &[-1.0, 2.0, 0.0, -0.5, -0.3, 1.0, 0.2, 0.0, -2.0]);
    let q = m(3, 3, &[2.0, 0.3, 0.0, 0.3, 1.0, -0.2, 0.0, -0.2, 0.5]);
    let x = lyap(&a, &q).unwrap();
    assert!((a.transpose() * &x + &x * &a + &q).amax() < 1e-13);
    let ad = &a * 0.3;
    let x = dlyap(&ad, &q).unwrap();
    assert!((ad.transpose() * &x * &ad - &x + &q).amax() < 1e-13);
    // Scalar closed forms: 2 a x + q = 0, a² x − x + q = 0.
    assert!((lyap(&s(-2.0), &s(3.0)).unwrap()[0] - 0.75).abs() < 1e-15);
    assert!((dlyap(&s(0.5), &s(3.0)).unwrap()[0] - 4.0).abs() < 1e-14);
    // λ + λ = 0 and λ² = 1 have no unique solution.
    assert!(matches!(
        lyap(&s(0.0), &s(1.0)),
        Err(MatrixError::Singular { .. })
    ));
    assert!(matches!(
        dlyap(&s(-1.0), &s(1.0)),
        Err(MatrixError::Singular { .. })
    ));
    assert!(matches!(
        lyap(&s(-1.0), &DMatrix::zeros(2, 2)),
        Err(MatrixError::DimensionMismatch { what: "Q", .. })
    ));
}

#[test]
fn matrix_sign_of_a_diagonalizable_matrix() {
    let sm = m(2, 2, &[1.0, 2.0, 0.5, 3.0]);
    let si = sm.clone().try_inverse().unwrap();
    let z = &sm * m(2, 2, &[-4.0, 0.0, 0.0, 0.1]) * &si;
    let w = matrix_sign(&z).unwrap();
    let exact = &sm * m(2, 2, &[-1.0, 0.0, 0.0, 1.0]) * &si;
    assert!((w - exact).amax() < 1e-12);
    // Eigenvalues ±i: no sign.
    assert!(matches!(
        matrix_sign(&m(2, 2, &[0.0, 1.0, -1.0, 0.0])),
        Err(MatrixError::Singular { .. })
    ));
}

#[test]
fn fixed_size_square_root_and_eigenvalues() {
    // K = M⁻¹ S with M, S symmetric positive definite has real positive eigenvalues.
    let mm = Matrix3::new(2.0, 0.3, 0.1, 0.3, 1.5, -0.2, 0.1, -0.2, 1.0);
    let ss = Matrix3::new(50.0, -4.0, 2.0, -4.0, 30.0, 1.0, 2.0, 1.0, 80.0);
    let k = mm.try_inverse().unwrap() * ss;
    let r = sqrtm_positive(&k);
    assert!((r * r - k).amax() < 1e-12 * k.amax());
    // Principal: its eigenvalues are the positive roots.
    let mut got: Vec<f64> = r.complex_eigenvalues().iter().map(|l| l.re).collect();
    let mut want: Vec<f64> = k
        .complex_eigenvalues()
        .iter()
        .map(|l| l.re.sqrt())
        .collect();
    got.sort_by(f64::total_cmp);
    want.sort_by(f64::total_cmp);
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).abs() < 1e-12 * w, "{g} vs {w}");
    }
    let k2 = SMatrix::<f64, 2, 2>::new(5.0, 1.0, 2.0, 3.0);
    let r2 = sqrtm_positive(&k2);
    assert!((r2 * r2 - k2).amax() < 1e-14);
    assert!(r2.trace() > 0.0);
    let k1 = SMatrix::<f64, 1, 1>::new(9.0);
    assert_eq!(sqrtm_positive(&k1)[0], 3.0);

    for a in [
        SMatrix::<f64, 4, 4>::from_fn(|i, j| 1.0 / (1.0 + i as f64 + j as f64)),
        SMatrix::<f64, 4, 4>::from_fn(|i, j| ((i * 3 + j * 5) % 7) as f64 - 3.0).symmetric_part(),
    ] {
        let e = symmetric_eigenvalues(&a);
        let mut want: Vec<f64> = DMatrix::from_fn(4, 4, |i, j| a[(i, j)])
            .symmetric_eigenvalues()
            .iter()
            .copied()
            .collect();
        want.sort_by(f64::total_cmp);
        for i in 0..4 {
            assert!((e[i] - want[i]).abs() < 1e-13 * a.amax(), "{e} vs {want:?}");
        }
    }
    let e = symmetric_eigenvalues(&SMatrix::<f64, 2, 2>::new(2.0, 1.0, 1.0, 2.0));
    assert!((e[0] - 1.0).abs() < 1e-15 && (e[1] - 3.0).abs() < 1e-15);
}

#[test]
fn definiteness_check() {
    let a = SMatrix::<f64, 2, 2>::new(2.0, 1.0, 1.0, 2.0);
    assert!((symmetric_definite(&a, Definiteness::Positive).unwrap() - 1.0).abs() < 1e-15);
    let sing = SMatrix::<f64, 2, 2>::new(1.0, 1.0, 1.0, 1.0);
    assert!(symmetric_definite(&sing, Definiteness::Semidefinite).is_ok());
    assert!(matches!(
        symmetric_definite(&sing, Definiteness::Positive),
        Err(DefinitenessError::NotDefinite { .. })
    ));
    let asym = SMatrix::<f64, 2, 2>::new(2.0, 1.0, 0.0, 2.0);
    assert!(matches!(
        symmetric_definite(&asym, Definiteness::Semidefinite),
        Err(DefinitenessError::NotSymmetric { .. })
    ));
    let nan = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, f64::NAN]);
    assert!(matches!(
        symmetric_definite(&nan, Definiteness::Semidefinite),
        Err(DefinitenessError::NotFinite { row: 1, col: 1, .. })
    ));
    assert!(matches!(
        symmetric_definite(&DMatrix::zeros(2, 3), Definiteness::Positive),
        Err(DefinitenessError::NotSquare { .. })
    ));
}

#[test]
fn kalman_filter_of_a_lightly_damped_base_sampled_fast() {
    // The base mode of the Table 1 plant (ω ≈ 15 rad/s, ζ = 0.02) sampled at 1 kHz: the
    // pencil's eigenvalues sit within 3e-4 of the unit circle, where the Cayley transform
    // puts them near the imaginary axis; Hewer's steps must still deliver full accuracy.
    let (w, z, t) = (15.0, 0.02, 1e-3);
    let a = m(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]);
    let (phi, _) = zoh(&a, &DMatrix::zeros(2, 1), t).unwrap();
    let h = m(1, 2, &[1.0, 0.0]);
    let q = m(2, 2, &[0.0, 0.0, 0.0, 1e-2 * t]);
    let v = s(1e-8);
    let p = dare(&phi.transpose(), &h.transpose(), &q, &v).unwrap();
    assert!(dare_residual(&phi.transpose(), &h.transpose(), &q, &v, &p).amax() <= 1e-12 * p.amax());
    let mut pk = DMatrix::<f64>::identity(2, 2) * 1e-6;
    for _ in 0..200_000 {
        let g = &phi * &pk * h.transpose() * (&h * &pk * h.transpose() + &v).try_inverse().unwrap();
        pk = &phi * &pk * phi.transpose() + &q - &g * &h * &pk * phi.transpose();
        pk = (&pk + pk.transpose()) * 0.5;
    }
    assert!((&p - &pk).amax() <= 1e-8 * p.amax(), "{p} vs {pk}");
}

#[test]
fn extreme_magnitudes_give_errors_or_finite_results() {
    // nalgebra's decompositions panic on the NaN an overflow leaves and the squaring count
    // of expm grows with log ‖A‖: entries up to f64::MAX must neither panic nor hang.
    for big in [1e100, 1e200, 1e300, f64::MAX] {
        let a = m(2, 2, &[big, big, -big, 1e-300]);
        let b = m(2, 1, &[0.0, big]);
        let q = m(2, 2, &[big, big / 10.0, big / 10.0, big]);
        let i1 = DMatrix::identity(1, 1);
        let finite = |x: &DMatrix<f64>| x.iter().all(|v| v.is_finite());
        for x in [
            care(&a, &b, &q, &(&i1 * big)),
            dare(&a, &b, &q, &(&i1 * big)),
            care(&(&a / big), &b, &q, &i1),
            dare(&(&a / big), &(&b / big), &q, &i1),
        ]
        .into_iter()
        .flatten()
        {
            assert!(finite(&x));
        }
        assert!(
            symmetric_definite(&q, Definiteness::Semidefinite).is_ok(),
            "{big}"
        );
        if let Ok(e) = expm(&a) {
            assert!(finite(&e));
        }
        if let Ok(x) = lyap(&a, &q) {
            assert!(finite(&x));
        }
    }
    assert_eq!(
        expm(&s(f64::MAX)).unwrap_err(),
        MatrixError::Overflow { what: "expm" }
    );
    let e = expm(&m(2, 2, &[f64::MAX, f64::MAX, 0.0, 0.0])).unwrap_err();
    assert_eq!(e, MatrixError::Overflow { what: "expm" });
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]
    #[test]
    fn linearization_sized_dare_and_care_are_verified(
        av in prop::collection::vec(-1.0..1.0f64, 100),
        bv in prop::collection::vec(-1.0..1.0f64, 30),
    ) {
        // n = 10, m = 3: the size of a (3, 2) arm-on-base linearization (2N + 2P states).
        let a = DMatrix::from_column_slice(10, 10, &av) * 0.4;
        let b = DMatrix::from_column_slice(10, 3, &bv);
        let q = DMatrix::identity(10, 10);
        let r = DMatrix::identity(3, 3) * 0.5;
        let (k, x) = dlqr(&a, &b, &q, &r).unwrap();
        let Some(rho) = spectral_radius(&(&a - &b * &k)) else {
            return Err(TestCaseError::reject("no Schur form within the bound"));
        };
        prop_assert!(rho < 1.0, "closed-loop radius {rho}");
        prop_assert!(dare_residual(&a, &b, &q, &r, &x).amax() <= 1e-11 * x.amax());
        let reference = value_iteration(&a, &b, &q, &r);
        prop_assert!((&x - &reference).amax() <= 1e-8 * x.amax());
        let (kc, xc) = basedamp::linalg::lqr(&a, &b, &q, &r).unwrap();
        prop_assert!(basedamp::linalg::care_residual(&a, &b, &q, &r, &xc).amax() <= 1e-10 * xc.amax().powi(2).max(1.0));
        let Some(closed) = bounded_eigenvalues(&a - &b * &kc) else {
            return Err(TestCaseError::reject("no Schur form within the bound"));
        };
        prop_assert!(closed.iter().all(|l| l.re < 0.0));
    }
}
