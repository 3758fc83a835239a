//! The wrench the arm exerts on its mount: Newton–Euler on the arm's bodies (its root
//! included), the base body left out.

use super::algebra::{M3, V3, V6, bottom, rotate_inertia, top};
use super::{Inertia, SpatialArmOnBase, Split, rnea};
use crate::model::{Accelerations, MountLoad, State};
use nalgebra::{SVector, Vector3, Vector6};

/// A force and a torque in the arm's mount frame ([`SpatialBase::mount`](super::SpatialBase)):
/// what the arm exerts on its mount, the torque about the mount frame's origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MountWrench {
    /// Force (N), in mount-frame axes.
    pub force: Vector3<f64>,
    /// Torque about the mount frame's origin (N m), in mount-frame axes.
    pub torque: Vector3<f64>,
}

impl MountWrench {
    /// `[force; torque]`, as a load cell reports it.
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.force.x,
            self.force.y,
            self.force.z,
            self.torque.x,
            self.torque.y,
            self.torque.z,
        )
    }
}

/// What [`SpatialArmOnBase::mount_reaction`] gives.
struct Reaction<const P: usize> {
    wrench: V6,
    rot: M3,
    origin: V3,
    axes: [V6; P],
}

impl<const N: usize, const P: usize> SpatialArmOnBase<N, P> {
    /// The mount frame's world pose at base coordinates `xb` (rotation, origin).
    fn mount_pose(&self, base_rot: &M3, base_trans: &V3) -> (M3, V3) {
        let m = &self.base.mount;
        (
            base_rot * m.rotation.to_rotation_matrix().into_inner(),
            base_trans + base_rot * m.translation.vector,
        )
    }

    /// The world wrench `[n_O; f]` (about the world origin) the mount exerts on the arm at
    /// `state` with accelerations `acc` (the sum of the arm bodies' net forces
    /// `I a + v ×* I v`, gravity included), the mount frame's world pose, and the base DOF's
    /// motion vectors.
    fn mount_reaction(&self, state: &State<N, P>, acc: &Accelerations<N, P>) -> Reaction<P> {
        let mut pos = self.positions(&state.q, &state.xb);
        let (rot, origin) = self.mount_pose(&pos.base_rot, &pos.base_trans);
        // The last base DOF carries the base body merged with the arm's root: keep the root.
        let root = &self.arm.root;
        pos.body.base[P - 1] = if root.mass > 0.0 {
            Inertia::from_com(
                root.mass,
                &(origin + rot * root.com),
                &rotate_inertia(&rot, &root.inertia),
            )
        } else {
            Inertia::ZERO
        };
        let vel = rnea::velocities(&pos, &Split::from_parts(&state.xbd, &state.qd));
        let qdd = Split::from_parts(&acc.xbdd, &acc.qdd);
        let f = rnea::body_forces(&pos, &vel, Some(&qdd), Some(&self.gravity));
        let total = f.arm.iter().fold(f.base[P - 1], |sum, fk| sum + fk);
        Reaction {
            wrench: total,
            rot,
            origin,
            axes: pos.s.base,
        }
    }

    /// The force and torque the arm exerts on its mount, in the mount frame, at `state`
    /// with accelerations `acc` (from the truth plant's dynamics, or a deck's given
    /// motion and [`rigid_forward_dynamics`](crate::model::rigid_forward_dynamics)). Its
    /// projection on the base DOF is [`MountLoad::mount_force`].
    pub fn mount_wrench(&self, state: &State<N, P>, acc: &Accelerations<N, P>) -> MountWrench {
        let Reaction {
            wrench,
            rot,
            origin,
            ..
        } = self.mount_reaction(state, acc);
        let (n_o, f) = (-top(&wrench), -bottom(&wrench));
        MountWrench {
            force: rot.transpose() * f,
            torque: rot.transpose() * (n_o - origin.cross(&f)),
        }
    }
}

impl<const N: usize, const P: usize> MountLoad<N, P> for SpatialArmOnBase<N, P> {
    /// The mount wrench projected on the base DOF's motion vectors, `−S_bᵀ w`.
    fn mount_force(&self, state: &State<N, P>, acc: &Accelerations<N, P>) -> SVector<f64, P> {
        let r = self.mount_reaction(state, acc);
        SVector::from_fn(|j, _| -r.axes[j].dot(&r.wrench))
    }
}
