//! The load at the arm's mount: what a deck or pedestal designer sizes the mount for.
//!
//! Split eq. (4)'s base rows into the base body's own terms and the arm's: the base body
//! obeys
//!
//! ```text
//! M_b ẍ_b + c_b,own + g_b,own + C_b ẋ_b + K_b (x_b − x_rest) = f_d + f_m,
//! f_m = −(M_rbᵀ q̈ + M_b/r ẍ_b + C_br,arm + g_b,arm),
//! ```
//!
//! where `M_b/r`, `C_br,arm` and `g_b,arm` are the arm's parts of `M_bb`, of the base rows'
//! velocity products and of their gravity. `f_m` is the generalized force the arm exerts on
//! its mount: the arm's inertial and gravity loads projected on the base DOF. With the base
//! rigid on a deck ([`Mounting::Rigid`](super::Mounting::Rigid)) it is the deck's load.

use super::{Accelerations, State};
use nalgebra::SVector;

/// Models that can split the arm's part of eq. (4)'s base rows from the base body's own.
pub trait MountLoad<const N: usize, const P: usize> {
    /// The generalized force `f_m` the arm exerts on its mount at `state` with the
    /// accelerations `acc` (N for translational base DOF, N m for rotational ones): the
    /// base rows of eq. (4) without the base body's own inertia, weight, springs and
    /// dampers, reversed (see the module).
    fn mount_force(&self, state: &State<N, P>, acc: &Accelerations<N, P>) -> SVector<f64, P>;
}

impl<T: MountLoad<N, P> + ?Sized, const N: usize, const P: usize> MountLoad<N, P> for &T {
    fn mount_force(&self, state: &State<N, P>, acc: &Accelerations<N, P>) -> SVector<f64, P> {
        (**self).mount_force(state, acc)
    }
}
