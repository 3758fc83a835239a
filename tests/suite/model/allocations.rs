//! No heap allocation in the spatial hot paths (mass blocks, bias, terms, ABA and block
//! forward dynamics, RNEA inverse dynamics, tip, an RK4 step) on the 12-DOF UR5-class
//! system, nor in the planar chain's articulated-body forward dynamics.

use basedamp::integrate::Rk4;
use basedamp::model::spatial::{
    Joint, JointFriction, RigidBody, SpatialArm, SpatialArmOnBase, SpatialBase, SpatialLink,
};
use basedamp::model::{
    Accelerations, BaseJoint, BaseManipulator, Link, PlanarArmOnBase, PlanarBase, State,
};
use basedamp::sim::DrivenPlant;
use nalgebra::{Isometry3, Matrix3, SMatrix, SVector, Vector2, Vector3};
use std::hint::black_box;

use crate::common::counting;
use counting::allocations_in;

#[test]
fn spatial_hot_paths_allocate_nothing() {
    let links: [SpatialLink; 6] = std::array::from_fn(|i| SpatialLink {
        joint: Joint::revolute(
            Isometry3::translation(0.0, 0.1, 0.2),
            Vector3::ith([2, 1, 1, 1, 2, 1][i], 1.0),
        ),
        body: RigidBody {
            mass: 2.0,
            com: Vector3::new(0.0, 0.0, 0.1),
            inertia: Matrix3::identity() * 0.01,
        },
        friction: JointFriction {
            viscous: 0.1,
            coulomb: 0.2,
            sharpness: 10.0,
        },
    });
    let k = SMatrix::<f64, 6, 6>::identity() * 1e5;
    let deck = SpatialBase::six_dof(
        RigidBody {
            mass: 500.0,
            com: Vector3::new(0.1, -0.2, -0.3),
            inertia: Matrix3::from_diagonal(&Vector3::new(100.0, 150.0, 200.0)),
        },
        k,
        k * 1e-3,
        Isometry3::translation(0.3, 0.1, 0.05),
    );
    let m =
        SpatialArmOnBase::new(SpatialArm::new(links), deck, Vector3::new(0.0, 0.0, -9.81)).unwrap();
    let s = State::<6, 6> {
        q: SVector::repeat(0.3),
        xb: SVector::repeat(0.01),
        qd: SVector::repeat(0.5),
        xbd: SVector::repeat(0.1),
    };
    let (tau, fd) = (
        SVector::<f64, 6>::repeat(1.0),
        SVector::<f64, 6>::repeat(5.0),
    );
    let acc = Accelerations {
        qdd: SVector::repeat(0.2),
        xbdd: SVector::repeat(0.01),
    };
    let sys = DrivenPlant::unexcited(&m, tau);
    let rk = Rk4::new(1e-4);
    let n = allocations_in(|| {
        black_box(m.mass_blocks(&s.q, &s.xb));
        black_box(m.bias(&s));
        black_box(m.terms(&s));
        black_box(m.forward_dynamics(&s, &tau, &fd));
        black_box(m.forward_dynamics_blocks(&s, &tau, &fd));
        black_box(m.inverse_dynamics(&s, &acc));
        black_box(m.tip(&s));
        black_box(m.total_energy(&s));
        let mut x = s;
        rk.step(&sys, 0.0, &mut x, 1e-4);
        black_box(x);
    });
    assert_eq!(n, 0, "spatial hot paths allocated {n} times");
    // The composite controller on the 12-DOF system (both stabilizer laws).
    let r = basedamp::reference::Reference::hold(SVector::<f64, 6>::repeat(0.4));
    for st in [
        basedamp::control::Stabilizer::damping(0.3).unwrap(),
        basedamp::control::Stabilizer::pole_placement(10.0, 0.7).unwrap(),
    ] {
        let ctrl = basedamp::control::CompositeController::new(
            &m,
            basedamp::control::Pd::from_poles(6.0, 1.0),
            st,
        );
        let first = ctrl.step(&s, &r);
        assert!(first.is_ok(), "{first:?}");
        let n = allocations_in(|| {
            for _ in 0..10 {
                let _ = black_box(ctrl.step(black_box(&s), &r));
            }
        });
        assert_eq!(
            n, 0,
            "the composite step on the 12-DOF system allocated {n} times"
        );
    }

    let base = PlanarBase {
        joints: [BaseJoint::Translation {
            direction: Vector2::x(),
        }],
        inertia: SMatrix::identity() * 3.0,
        damping: SMatrix::identity(),
        stiffness: SMatrix::identity() * 800.0,
        own_weight: SVector::zeros(),
        mount: Vector2::zeros(),
    };
    let p = PlanarArmOnBase::new(
        [Link::uniform_rod(0.3, 1.0); 8],
        base,
        Vector2::new(0.0, -9.81),
    )
    .unwrap();
    let ps = State::<8, 1>::at_rest(SVector::repeat(0.2), SVector::zeros());
    let n = allocations_in(|| {
        black_box(p.forward_dynamics(&ps, &SVector::zeros(), &SVector::zeros()));
    });
    assert_eq!(n, 0, "planar ABA allocated {n} times");
}
