//! The damping the reaction-null-space controller reports achieving, at its two ends: the
//! whole push (its design's poles) and none (the base and the return pair each on their
//! own, whose damping ratios have closed forms).

use basedamp::control::{
    Controller, NullSpaceDamping, NullSpaceLaw, ReactionNullSpace, RnsOptions, RnsOutput,
};
use basedamp::experiments::HoldExperiment;
use basedamp::model::{BaseManipulator, PlanarArmOnBase};
use basedamp::presets::RedundantArm;
use basedamp::sim::{LoopOptions, Rk4Stepper, Sample, Testbed};
use nalgebra::SVector;

fn design() -> NullSpaceDamping {
    NullSpaceDamping {
        base_zeta: 0.3,
        base_omega: None,
        return_omega: 3.0,
        return_zeta: 0.7,
    }
}

#[test]
fn with_the_whole_push_it_is_the_designs_least_damping_ratio() {
    let plant = RedundantArm::default().build().unwrap();
    let options = RnsOptions {
        null_space: NullSpaceLaw::Damping(design()),
        ..RnsOptions::default()
    };
    let c = ReactionNullSpace::new(plant, options).unwrap();
    let zeta = c.achieved_damping(1.0);
    assert!((zeta - 0.3).abs() < 1e-9, "{zeta}");
}

#[test]
fn with_no_push_it_is_the_lesser_of_the_bases_own_and_the_return_pairs() {
    let plant = RedundantArm::default().build().unwrap();
    let m = plant.mass_blocks(&SVector::zeros(), &SVector::zeros()).m_bb[(0, 0)];
    let (cb, kb) = (plant.base_damping()[(0, 0)], plant.base_stiffness()[(0, 0)]);
    let [_, _, k3, k4] = design().gains(m, cb, kb);
    // ρ = 0 leaves (s² + c s + κ)(s² + k₄ s + k₃): two pairs with closed-form ratios.
    let base = cb / m / (2.0 * (kb / m).sqrt());
    let ret = k4 / (2.0 * k3.sqrt());
    let options = RnsOptions {
        null_space: NullSpaceLaw::Damping(design()),
        ..RnsOptions::default()
    };
    let c = ReactionNullSpace::new(plant, options).unwrap();
    let zeta = c.achieved_damping(0.0);
    assert!(
        base < ret,
        "the base's own is the lesser here: {base} vs {ret}"
    );
    assert!(
        (zeta - base).abs() < 1e-9 * base.max(1e-3),
        "{zeta} vs {base}"
    );
}

/// A 2 s hold from a base offset of 5 mm on the ideal loop, with `c` as it is.
fn hold(c: &mut ReactionNullSpace<PlanarArmOnBase<3, 1>, 3>) -> Vec<Sample<3, 1, RnsOutput<3>>> {
    let h = HoldExperiment::new(RedundantArm::default(), 5e-3).unwrap();
    let plant = h.arm.build().unwrap();
    let testbed = Testbed::ideal(LoopOptions {
        duration: 2.0,
        ..LoopOptions::default()
    });
    h.run(&plant, Rk4Stepper, c, &testbed).unwrap()
}

fn controller(coupling_floor: f64) -> ReactionNullSpace<PlanarArmOnBase<3, 1>, 3> {
    let options = RnsOptions {
        null_space: NullSpaceLaw::Damping(design()),
        coupling_floor,
        ..RnsOptions::default()
    };
    ReactionNullSpace::new(RedundantArm::default().build().unwrap(), options).unwrap()
}

#[test]
fn a_coupling_floor_that_cuts_the_push_lowers_the_reported_damping() {
    let mut reported = Vec::new();
    for floor in [0.01, 0.5, 1.0] {
        let mut c = controller(floor);
        hold(&mut c);
        let report = c.damping_report().expect("the damping law reports");
        assert_eq!(report.requested, Some(0.3));
        // Between no push and the whole push.
        assert!(
            report.achieved > c.achieved_damping(0.0) && report.achieved < c.achieved_damping(1.0),
            "floor {floor}: {report}"
        );
        reported.push(report.achieved);
    }
    // A larger floor lets through less of the push: less damping.
    assert!(reported.windows(2).all(|w| w[1] < w[0]), "{reported:?}");
}

#[test]
fn a_reset_controller_runs_as_a_fresh_one() {
    let fresh = hold(&mut controller(0.01));
    let mut used = controller(0.01);
    hold(&mut used);
    let again = hold(&mut used);
    assert_eq!(fresh.len(), again.len());
    for (a, b) in fresh.iter().zip(&again) {
        assert_eq!(a.state, b.state, "t = {}", a.t);
    }
    // And the run's record of the coupling starts again: the report is a single run's.
    let mut once = controller(0.01);
    hold(&mut once);
    assert_eq!(used.damping_report(), once.damping_report());
}
