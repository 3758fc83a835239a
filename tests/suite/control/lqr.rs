//! The full-state LQR's wiring on a plant where a slip would show: three links (so the
//! gain's column blocks do not fall on the same indices by accident, as they can for two)
//! and a base whose slow manifold is away from zero.

use basedamp::control::{Controller, FullStateLqr, FullStateWeights, Measurement};
use basedamp::model::State;
use basedamp::perturbation::SlowFast;
use basedamp::presets::RedundantArm;
use basedamp::reference::Reference;
use nalgebra::{DMatrix, Vector1, Vector3};

fn posture() -> Vector3<f64> {
    Vector3::new(-1.2, 0.5, -0.3)
}

#[test]
fn gain_blocks_are_the_columns_of_the_lqr_gain_of_the_linear_model() {
    let plant = RedundantArm::default().build().unwrap();
    let w = FullStateWeights::new(8.0, 1e6, 10.0).unwrap();
    let c = FullStateLqr::new(&plant, w).unwrap();
    let g = c.gain_at(&posture()).unwrap();
    // The gain of the same problem, solved here from the controller's own linear model with
    // the weights' diagonal Q (joints, joint rates, base offset, base rate) and R.
    let (a, b) = c.linear_model(&posture()).unwrap();
    let diag = [w.joint; 3]
        .into_iter()
        .chain([w.joint_rate; 3])
        .chain([w.base, w.base_rate]);
    let q = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(8, diag));
    let r = DMatrix::identity(3, 3) * w.input;
    let (k, _) = basedamp::linalg::lqr(&a, &b, &q, &r).unwrap();
    let blocks = [
        (g.k_q.as_slice().to_vec(), 0, 3),
        (g.k_qd.as_slice().to_vec(), 3, 3),
        (g.k_eta.as_slice().to_vec(), 6, 1),
        (g.k_etad.as_slice().to_vec(), 7, 1),
    ];
    for (block, first, cols) in blocks {
        let want = k.columns(first, cols).clone_owned();
        let got = DMatrix::from_column_slice(3, cols, &block);
        assert!(
            (&got - &want).amax() <= 1e-12 * k.amax(),
            "columns {first}..{}: {got} vs {want}",
            first + cols
        );
    }
    assert!(
        g.k_etad.amax() > 1e-6,
        "the base-rate gain is not zero here"
    );
}

#[test]
fn the_base_feedback_acts_on_the_offset_from_the_slow_manifold() {
    let plant = RedundantArm::default().build().unwrap();
    // No joint-motion budget: the correction is the linear law's, unscaled.
    let mut c = FullStateLqr::new(&plant, FullStateWeights::new(8.0, 1e6, 10.0).unwrap())
        .unwrap()
        .with_motion_budget(f64::INFINITY)
        .unwrap();
    let reference = Reference {
        q: posture(),
        qd: Vector3::new(0.2, -0.1, 0.3),
        qdd: Vector3::new(1.5, -2.0, 0.8),
    };
    let manifold = SlowFast::manifold(&plant, &reference.q, &reference.qd, &reference.qdd);
    assert!(
        manifold.amax() > 1e-5,
        "a manifold away from zero: {manifold}"
    );
    let at = |xb: Vector1<f64>| State {
        q: reference.q,
        qd: reference.qd,
        xb,
        xbd: Vector1::zeros(),
    };
    // On the reference the slow control is its feedforward; on the manifold and at rest
    // there, the base needs no fast correction.
    let on = c
        .control(0.0, &Measurement::exact(&at(manifold)), &reference)
        .unwrap();
    assert_eq!(on.diagnostics.u_bar, reference.qdd);
    assert_eq!(on.diagnostics.eta, Vector1::zeros());
    assert_eq!(on.diagnostics.u_f, Vector3::zeros());
    // Off it by δ, the offset fed back is δ, and the correction is the base gain's.
    let delta = Vector1::new(2e-3);
    let off = c
        .control(0.0, &Measurement::exact(&at(manifold + delta)), &reference)
        .unwrap();
    assert!(
        (off.diagnostics.eta - delta).amax() < 1e-15,
        "{}",
        off.diagnostics.eta
    );
    let g = c.gain().unwrap();
    let want = -(g.k_eta * delta);
    assert!(
        (off.diagnostics.u_f - want).amax() <= 1e-12 * want.amax(),
        "{} vs {want}",
        off.diagnostics.u_f
    );
}
