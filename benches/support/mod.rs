//! Shared bench models.
#![allow(dead_code)]

use basedamp::model::{BaseJoint, Link, PlanarArmOnBase, PlanarBase, State};
use nalgebra::{SMatrix, SVector, Vector2};

/// A chain of uniform rods on a base alternating translations and rotations.
pub fn chain<const N: usize, const P: usize>() -> PlanarArmOnBase<N, P> {
    let links = [Link::uniform_rod(0.3, 1.0); N];
    let joints: [BaseJoint; P] = std::array::from_fn(|j| {
        if j % 2 == 0 {
            BaseJoint::Translation {
                direction: Vector2::new((j as f64).cos(), (j as f64).sin()),
            }
        } else {
            BaseJoint::Rotation {
                pivot: Vector2::new(0.1, 0.0),
            }
        }
    });
    let base = PlanarBase {
        joints,
        inertia: SMatrix::identity() * 3.0,
        damping: SMatrix::identity(),
        stiffness: SMatrix::identity() * 800.0,
        own_weight: SVector::zeros(),
        mount: Vector2::zeros(),
    };
    PlanarArmOnBase::new(links, base, Vector2::new(0.0, -9.81)).unwrap()
}

/// A generic moving state.
pub fn state<const N: usize, const P: usize>() -> State<N, P> {
    State {
        q: SVector::from_fn(|i, _| 0.3 + 0.1 * i as f64),
        xb: SVector::from_fn(|i, _| 0.01 * i as f64),
        qd: SVector::from_fn(|i, _| 0.5 - 0.2 * i as f64),
        xbd: SVector::from_fn(|i, _| 0.1 * i as f64),
    }
}
