//! Inverse dynamics (eqs. 5–12): the block identities against a full inverse, and the
//! linearizing torque against the plant's forward dynamics.

use crate::common;
use approx::relative_eq;

use basedamp::integrate::{Flow, integrate};
use basedamp::inverse::{FeedbackLinearization, InverseBlocks, h22a, ha};
use basedamp::model::{BaseManipulator, SeedPaper, State};
use basedamp::sim::ClosedLoop;
use common::*;
use nalgebra::{DMatrix, SVector, Vector1, Vector2};
use proptest::prelude::*;

fn check<const N: usize, const P: usize>(raw: &[f64]) -> Result<(), TestCaseError> {
    let m = mixed_model::<N, P>();
    let s: State<N, P> = state_from(raw);
    let full = full_mass(&m, &s);
    let inv = full.clone().try_inverse().unwrap();
    let blocks = m.mass_blocks(&s.q, &s.xb);
    let f = blocks.factor().unwrap();
    let h = InverseBlocks::new(&f);
    let scale = inv.amax();
    let close = |a: DMatrix<f64>, b: DMatrix<f64>| (a - b).amax() < 1e-9 * scale;
    let h11 = inv.view((0, 0), (N, N)).clone_owned();
    let h12 = inv.view((0, N), (N, P)).clone_owned();
    let h21 = inv.view((N, 0), (P, N)).clone_owned();
    let h22 = inv.view((N, N), (P, P)).clone_owned();
    let dm = |x: &[f64], r: usize, c: usize| DMatrix::from_column_slice(r, c, x);
    prop_assert!(close(dm(h.h11.as_slice(), N, N), h11.clone()));
    prop_assert!(close(dm(h.h12.as_slice(), N, P), h12.clone()));
    prop_assert!(close(dm(h.h21().as_slice(), P, N), h21.clone()));
    prop_assert!(close(dm(h.h22.as_slice(), P, P), h22.clone()));
    // Schur complements of eq. (12) from the full inverse's blocks.
    let h11_inv = h11.clone().try_inverse().unwrap();
    let h22a_full = &h22 - &h21 * &h11_inv * &h12;
    let ha_full = &h21 * &h11_inv;
    prop_assert!(close(dm(h22a(&f).as_slice(), P, P), h22a_full));
    prop_assert!(close(dm(ha(&f).as_slice(), P, N), ha_full));

    // The torque of eq. (9) makes the plant's joints obey q̈ = u, and the base eq. (12).
    let u = SVector::<f64, N>::from_fn(|i, _| raw[i] * 5.0);
    let bias = m.bias(&s);
    let fl = FeedbackLinearization::new(&blocks, &bias).unwrap();
    let acc = m.forward_dynamics(&s, &fl.torque(&u), &SVector::zeros());
    let tol = 1e-9 * (1.0 + u.amax() + bias.arm.total().amax() + bias.base.total().amax());
    // Absolute tolerances: relative_eq! with no relative part is |a - b| ≤ tol entrywise.
    prop_assert!(
        relative_eq!(acc.qdd, u, epsilon = tol, max_relative = 0.0),
        "q̈ {} vs u {}",
        acc.qdd,
        u
    );
    prop_assert!(relative_eq!(
        acc.xbdd,
        fl.base_acceleration(&u),
        epsilon = tol,
        max_relative = 0.0
    ));
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn identities_2_1(raw in states(6)) { check::<2, 1>(&raw)?; }
    #[test]
    fn identities_3_2(raw in states(10)) { check::<3, 2>(&raw)?; }
    #[test]
    fn identities_6_3(raw in states(18)) { check::<6, 3>(&raw)?; }
}

#[test]
fn linearized_loop_has_exactly_linear_error_dynamics() {
    // u = q̈_d + Kp e + Kd ė with a constant q_d: e(t) = e0 (1 + ω t) e^(−ωt) at critical damping.
    let plant = SeedPaper::default().build().unwrap();
    let omega = 6.0;
    let qd = Vector2::new(0.8, -0.4);
    let law = |_t: f64, s: &State<2, 1>| {
        let u = (qd - s.q) * omega * omega - s.qd * (2.0 * omega);
        let fl =
            FeedbackLinearization::new(&plant.mass_blocks(&s.q, &s.xb), &plant.bias(s)).unwrap();
        fl.torque(&u)
    };
    let sys = ClosedLoop::unexcited(&plant, law);
    let s0 = State::at_rest(Vector2::new(0.1, 0.2), Vector1::new(0.0));
    let e0 = qd - s0.q;
    let mut worst: f64 = 0.0;
    integrate(&sys, 0.0, s0, 3.0, 1e-4, |t: f64, s: &State<2, 1>| {
        let e = e0 * ((1.0 + omega * t) * (-omega * t).exp());
        worst = worst.max((qd - s.q - e).amax());
        Flow::Continue
    })
    .unwrap();
    assert!(
        worst < 1e-9,
        "deviation from the linear error dynamics {worst}"
    );
}

fn llt_matches_nalgebra<const D: usize>(v: &[f64]) -> Result<(), TestCaseError> {
    let b = nalgebra::SMatrix::<f64, D, D>::from_fn(|i, j| v[i * D + j]);
    let a = b * b.transpose() + nalgebra::SMatrix::<f64, D, D>::identity() * 0.1;
    let ours = basedamp::linalg::ldlt(&a).unwrap();
    let theirs = a.cholesky().unwrap();
    prop_assert!((ours.cholesky_factor() - theirs.l()).amax() < 1e-12 * a.amax().sqrt());
    let rhs = nalgebra::SVector::<f64, D>::from_fn(|i, _| v[i] - 0.5);
    prop_assert!((a * ours.solve(&rhs) - rhs).amax() < 1e-9 * (1.0 + rhs.amax()));
    // Not positive definite, or NaN: None, never a panic.
    prop_assert!(basedamp::linalg::ldlt(&(-a)).is_none());
    let mut nan = a;
    nan[(0, 0)] = f64::NAN;
    prop_assert!(basedamp::linalg::ldlt(&nan).is_none());
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn small_cholesky_matches_nalgebra(v in prop::collection::vec(-2.0..2.0f64, 36)) {
        llt_matches_nalgebra::<1>(&v)?;
        llt_matches_nalgebra::<2>(&v)?;
        llt_matches_nalgebra::<3>(&v)?;
        llt_matches_nalgebra::<6>(&v)?;
    }
}
