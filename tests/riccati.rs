//! The CARE solver against known solutions and its own residual.

use basedamp::control::riccati::{RiccatiError, care, care_residual, lqr};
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
    let r = care(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1));
    assert_eq!(r.unwrap_err(), RiccatiError::NoStabilizingSolution);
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
        prop_assert!((&x - x.transpose()).amax() < 1e-10 * x.amax());
        prop_assert!(x.clone().symmetric_eigenvalues().min() > -1e-9);
        let acl = &a - &b * &k;
        let eig = acl.complex_eigenvalues();
        prop_assert!(eig.iter().all(|l| l.re < 0.0), "closed loop {eig}");
    }
}
