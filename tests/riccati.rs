//! The CARE solver against known solutions and its own residual.

use basedamp::linalg::{RiccatiError, care, care_residual, lqr};
use nalgebra::DMatrix;
use proptest::prelude::*;

#[test]
fn scalar_care_matches_closed_form() {
    // 2 a x − x² b²/r + q = 0  ⇒  x = r (a + √(a² + b² q / r)) / b².
    for (a, b, q, r) in [
        (1.0, 1.0, 1.0, 1.0),
        (-2.0, 0.5, 3.0, 0.1),
        (5.0, 2.0, 0.0, 1.0),
    ] {
        let x = care(
            &DMatrix::from_element(1, 1, a),
            &DMatrix::from_element(1, 1, b),
            &DMatrix::from_element(1, 1, q),
            &DMatrix::from_element(1, 1, r),
        )
        .unwrap()[0];
        let exact = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
        assert!(
            (x - exact).abs() < 1e-12 * exact.abs().max(1.0),
            "{x} vs {exact}"
        );
    }
}

#[test]
fn double_integrator_matches_known_solution() {
    // A = [0 1; 0 0], B = [0; 1], Q = I, R = 1: X = [√3 1; 1 √3], K = [1 √3].
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let (k, x) = lqr(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap();
    let s3 = 3f64.sqrt();
    let expected = DMatrix::from_row_slice(2, 2, &[s3, 1.0, 1.0, s3]);
    assert!((x - expected).amax() < 1e-12);
    assert!((k[0] - 1.0).abs() < 1e-12 && (k[1] - s3).abs() < 1e-12);
}

#[test]
fn uncontrollable_mode_on_the_axis_is_an_error() {
    // A harmonic oscillator that B cannot reach.
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, 0.0]);
    let b = DMatrix::zeros(2, 1);
    let e = care(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap_err();
    assert!(
        matches!(e, RiccatiError::NotStabilizable { re, im, .. } if re.abs() < 1e-12 && (im.abs() - 1.0).abs() < 1e-12),
        "{e:?}"
    );
}

#[test]
fn uncontrollable_unstable_mode_is_an_error() {
    // diag(1, 2) with B = [1; 0]: the mode +2 cannot be reached. (The unchecked solver
    // returned an X that is not positive semidefinite and a closed loop with eigenvalue +2.)
    let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 2.0]);
    let b = DMatrix::from_row_slice(2, 1, &[1.0, 0.0]);
    let e = care(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap_err();
    assert!(
        matches!(e, RiccatiError::NotStabilizable { re, im, margin } if (re - 2.0).abs() < 1e-12 && im == 0.0 && margin < 1e-12),
        "{e:?}"
    );
    // The same mode reached through B, however weakly, is fine.
    let b = DMatrix::from_row_slice(2, 1, &[1.0, 1e-3]);
    let (k, x) = lqr(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap();
    assert!(x.clone().symmetric_eigenvalues().min() > 0.0);
    assert!(
        (&a - &b * &k)
            .complex_eigenvalues()
            .iter()
            .all(|l| l.re < 0.0)
    );
}

#[test]
fn mode_on_the_axis_unseen_by_q_is_an_error() {
    // ẋ = u with Q = 0: x = 0 solves the CARE but leaves the closed loop at λ = 0.
    let one = DMatrix::from_element(1, 1, 1.0);
    let zero = DMatrix::from_element(1, 1, 0.0);
    let e = care(&zero, &one, &zero, &one).unwrap_err();
    assert!(
        matches!(e, RiccatiError::NotDetectable { re, .. } if re == 0.0),
        "{e:?}"
    );
    // An unstable mode unseen by Q is mirrored (the least-cost stabilizing control):
    // 2 a x − x² = 0 ⇒ x = 2a, closed loop a − x = −a.
    let x = care(&DMatrix::from_element(1, 1, 3.0), &one, &zero, &one).unwrap();
    assert!((x[0] - 6.0).abs() < 1e-13);
}

#[test]
fn empty_and_non_finite_data_are_errors() {
    let z = DMatrix::<f64>::zeros(0, 0);
    assert_eq!(care(&z, &z, &z, &z).unwrap_err(), RiccatiError::Empty);
    assert_eq!(
        lqr(&z, &DMatrix::zeros(0, 1), &z, &DMatrix::identity(1, 1)).unwrap_err(),
        RiccatiError::Empty
    );
    let good = || {
        (
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]),
            DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
            DMatrix::<f64>::identity(2, 2),
            DMatrix::<f64>::identity(1, 1),
        )
    };
    for (which, bad) in [
        ("A", f64::NAN),
        ("B", f64::INFINITY),
        ("Q", f64::NAN),
        ("R", f64::NEG_INFINITY),
    ] {
        let (mut a, mut b, mut q, mut r) = good();
        match which {
            "A" => a[(1, 0)] = bad,
            "B" => b[(0, 0)] = bad,
            "Q" => q[(1, 1)] = bad,
            _ => r[(0, 0)] = bad,
        }
        let e = care(&a, &b, &q, &r).unwrap_err();
        assert!(
            matches!(e, RiccatiError::NotFinite { what, .. } if what == which),
            "{which}: {e:?}"
        );
    }
    // Q must be symmetric.
    let (a, b, _, r) = good();
    let q = DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.0, 1.0]);
    assert_eq!(
        care(&a, &b, &q, &r).unwrap_err(),
        RiccatiError::BadWeight { what: "Q" }
    );
}

#[test]
fn no_inputs_is_a_lyapunov_equation() {
    // B is n×0 and A Hurwitz: AᵀX + XA + Q = 0.
    let a = DMatrix::from_row_slice(2, 2, &[-1.0, 2.0, 0.0, -3.0]);
    let q = DMatrix::identity(2, 2);
    let x = care(&a, &DMatrix::zeros(2, 0), &q, &DMatrix::zeros(0, 0)).unwrap();
    assert!((a.transpose() * &x + &x * &a + &q).amax() < 1e-13);
}

#[test]
fn bad_arguments_are_errors() {
    let a = DMatrix::identity(2, 2);
    let b = DMatrix::zeros(2, 1);
    let e = care(&a, &b, &DMatrix::identity(3, 3), &DMatrix::identity(1, 1)).unwrap_err();
    assert!(matches!(
        e,
        RiccatiError::DimensionMismatch { what: "Q", .. }
    ));
    let e = care(
        &a,
        &b,
        &DMatrix::identity(2, 2),
        &DMatrix::from_element(1, 1, -1.0),
    )
    .unwrap_err();
    assert_eq!(e, RiccatiError::BadWeight { what: "R" });
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn random_systems_have_small_residual_and_stable_closed_loop(
        av in prop::collection::vec(-3.0..3.0f64, 16),
        bv in prop::collection::vec(-2.0..2.0f64, 8),
        qd in prop::collection::vec(0.1..5.0f64, 4),
    ) {
        let a = DMatrix::from_column_slice(4, 4, &av);
        let b = DMatrix::from_column_slice(4, 2, &bv);
        // Generic random (A, B) are controllable; skip the rare near-uncontrollable draw.
        let ctrb = {
            let mut c = DMatrix::zeros(4, 8);
            let mut blk = b.clone();
            for i in 0..4 { c.view_mut((0, 2 * i), (4, 2)).copy_from(&blk); blk = &a * blk; }
            c
        };
        let sv = ctrb.singular_values();
        prop_assume!(sv.min() > 1e-3 * sv.max());
        let q = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(qd));
        let r = DMatrix::identity(2, 2);
        let (k, x) = lqr(&a, &b, &q, &r).unwrap();
        let res = care_residual(&a, &b, &q, &r, &x);
        prop_assert!(res.amax() < 1e-9 * (1.0 + x.amax() * x.amax()), "residual {}", res.amax());
        // Hamiltonian eigenvalues: the closed loop's poles are its stable half.
        let mut h = DMatrix::zeros(8, 8);
        h.view_mut((0, 0), (4, 4)).copy_from(&a);
        h.view_mut((0, 4), (4, 4)).copy_from(&(-(&b * b.transpose())));
        h.view_mut((4, 0), (4, 4)).copy_from(&(-&q));
        h.view_mut((4, 4), (4, 4)).copy_from(&(-a.transpose()));
        let mut stable: Vec<f64> = h.complex_eigenvalues().iter().filter(|l| l.re < 0.0).map(|l| l.re).collect();
        let mut closed: Vec<f64> = (&a - &b * &k).complex_eigenvalues().iter().map(|l| l.re).collect();
        stable.sort_by(f64::total_cmp);
        closed.sort_by(f64::total_cmp);
        prop_assert_eq!(stable.len(), 4);
        for (s, c) in stable.iter().zip(&closed) {
            prop_assert!((s - c).abs() < 1e-7 * s.abs().max(1.0), "{:?} vs {:?}", stable, closed);
        }
        prop_assert!((&x - x.transpose()).amax() < 1e-10 * x.amax());
        prop_assert!(x.clone().symmetric_eigenvalues().min() > -1e-9);
        let acl = &a - &b * &k;
        let eig = acl.complex_eigenvalues();
        prop_assert!(eig.iter().all(|l| l.re < 0.0), "closed loop {eig}");
    }
}
