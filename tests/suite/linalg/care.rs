//! The CARE solver against known solutions and its own residual.

use basedamp::linalg::{RiccatiError, care, care_residual, lqr};
use nalgebra::DMatrix;

use crate::common::bounded_eigenvalues;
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
        let (Some(eh), Some(ecl)) = (bounded_eigenvalues(h), bounded_eigenvalues(&a - &b * &k)) else {
            return Err(proptest::test_runner::TestCaseError::reject("no Schur form within the bound"));
        };
        let mut stable: Vec<f64> = eh.iter().filter(|l| l.re < 0.0).map(|l| l.re).collect();
        let mut closed: Vec<f64> = ecl.iter().map(|l| l.re).collect();
        stable.sort_by(f64::total_cmp);
        closed.sort_by(f64::total_cmp);
        prop_assert_eq!(stable.len(), 4);
        for (s, c) in stable.iter().zip(&closed) {
            prop_assert!((s - c).abs() < 1e-7 * s.abs().max(1.0), "{:?} vs {:?}", stable, closed);
        }
        prop_assert!((&x - x.transpose()).amax() < 1e-10 * x.amax());
        prop_assert!(x.clone().symmetric_eigenvalues().min() > -1e-9);
        prop_assert!(ecl.iter().all(|l| l.re < 0.0), "closed loop {ecl:?}");
    }
}

/// A case of `fixtures/care_lightly_damped.txt` (written by `care_lightly_damped.py`).
struct Fixture {
    name: String,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    q: DMatrix<f64>,
    r: DMatrix<f64>,
    x: DMatrix<f64>,
    kappa: f64,
    abscissa: f64,
}

fn lightly_damped_cases() -> Vec<Fixture> {
    let text = include_str!("../../fixtures/care_lightly_damped.txt");
    let mut cases = Vec::new();
    let mut fields = std::collections::HashMap::<&str, Vec<f64>>::new();
    let mut name = String::new();
    let mut finish = |name: &str, f: &mut std::collections::HashMap<&str, Vec<f64>>| {
        if name.is_empty() {
            return;
        }
        let m = |k: &str, r: usize, c: usize| DMatrix::from_row_slice(r, c, &f[k]);
        cases.push(Fixture {
            name: name.to_owned(),
            a: m("A", 8, 8),
            b: m("B", 8, 2),
            q: m("Q", 8, 8),
            r: m("R", 2, 2),
            x: m("X", 8, 8),
            kappa: f["kappa"][0],
            abscissa: f["abscissa"][0],
        });
        f.clear();
    };
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let mut words = line.split_whitespace();
        let Some(key) = words.next() else { continue };
        if key == "case" {
            finish(&name, &mut fields);
            name = words.next().unwrap().to_owned();
        } else {
            fields.insert(key, words.map(|w| w.parse().unwrap()).collect());
        }
    }
    finish(&name, &mut fields);
    cases
}

/// The limit `care` holds the componentwise relative residual to, `4 (2n + 5) u` (see
/// `care_residual_limit` in `src/linalg/riccati.rs`).
fn care_limit(n: usize) -> f64 {
    4.0 * (2 * n + 5) as f64 * f64::EPSILON / 2.0
}

/// Four lightly damped modes (ζ from 2e-6 to 4e-3, ω from 1.43 to 26), two strong, cheap
/// inputs: well posed (Hamiltonian gap 0.80, `X ≻ 0`) but with `‖G‖‖X‖²` far above the
/// terms `XGX` and `Q` it cancels into. The former check (`‖R‖_F` against
/// `2‖AᵀX‖ + ‖XGX‖ + ‖Q‖` at most 1e-10) refused all three, at 2.57e-9, 1.95e-9 and
/// 2.24e-9: the residual's own rounding is above that limit, as the exact solution rounded
/// to f64 shows (asserted below). The solution agrees with the 50-digit reference far inside
/// what the conditioning allows (`κ` times the residual limit).
#[test]
fn lightly_damped_plants_with_cheap_inputs_are_solved_to_their_conditioning() {
    let cases = lightly_damped_cases();
    assert_eq!(cases.len(), 3);
    for c in &cases {
        let (k, x) = lqr(&c.a, &c.b, &c.q, &c.r).unwrap_or_else(|e| panic!("{}: {e}", c.name));
        let err = (&x - &c.x).norm() / c.x.norm();
        let allowed = c.kappa * care_limit(8);
        assert!(err <= allowed, "{}: error {err:e} > {allowed:e}", c.name);
        let abscissa = (&c.a - &c.b * &k)
            .complex_eigenvalues()
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            (abscissa - c.abscissa).abs() <= 1e-6 * c.abscissa.abs(),
            "{}: closed-loop abscissa {abscissa} vs {}",
            c.name,
            c.abscissa
        );
        // The former metric of the reference itself, evaluated in f64 as the solver does.
        let g = &c.b * c.r.clone().try_inverse().unwrap() * c.b.transpose();
        let ax = c.a.transpose() * &c.x;
        let xgx = &c.x * &g * &c.x;
        let res = &ax + ax.transpose() - &xgx + &c.q;
        let old = res.norm() / (2.0 * ax.norm() + xgx.norm() + c.q.norm());
        assert!(old > 1e-10, "{}: former metric {old:e}", c.name);
        // The limit still refuses an X wrong by 1e-4, less than `allowed` (3.2e-4); 1e-6 is
        // within the rounding noise here (componentwise 2.4e-15 against 3.4e-16 for `x`).
        assert!(componentwise_residual(c, &x) <= care_limit(8), "{}", c.name);
        let mut corner = DMatrix::zeros(8, 8);
        corner[(0, 0)] = 1e-4 * c.x.norm();
        for wrong in [&c.x * (1.0 + 1e-4), &c.x + corner] {
            let eta = componentwise_residual(c, &wrong);
            assert!(eta > 10.0 * care_limit(8), "{}: {eta:e}", c.name);
        }
    }
}

/// `‖AᵀX + XA − XGX + Q‖_F / ‖|Aᵀ||X| + |X||A| + |X||G||X| + |Q|‖_F`, the solver's metric.
fn componentwise_residual(c: &Fixture, x: &DMatrix<f64>) -> f64 {
    let g = &c.b * c.r.clone().try_inverse().unwrap() * c.b.transpose();
    let res = care_residual(&c.a, &c.b, &c.q, &c.r, x);
    let ax = c.a.abs().transpose() * x.abs();
    let bound = &ax + ax.transpose() + x.abs() * g.abs() * x.abs() + c.q.abs();
    res.norm() / bound.norm()
}
