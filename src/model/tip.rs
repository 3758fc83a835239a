//! The tip frame of any arm, planar or spatial: its world pose, its twist, and the geometric
//! Jacobian that maps joint rates to that twist — what world-frame motion compensation
//! needs of a model, whatever its kinematics.
//!
//! Planar arms live in the plane `z = 0` and turn about `z`; their tip frame is the last
//! link's, at the tip, its x axis along the link. Spatial arms report the frame
//! [`SpatialArm::tip`](crate::model::spatial::SpatialArm::tip) places on the last link.

use super::State;
use nalgebra::{Isometry3, SMatrix, SVector, Vector3};

/// The tip frame and its motion, in world coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TipFrame {
    /// The tip frame's pose.
    pub pose: Isometry3<f64>,
    /// The velocity of the tip point (m/s).
    pub velocity: Vector3<f64>,
    /// The tip frame's angular velocity (rad/s).
    pub angular_velocity: Vector3<f64>,
}

/// One tip interface for planar and spatial arms: the 3-D tip frame, its twist, and the
/// 6×N geometric Jacobian `[J_v; J_ω]` (rows: tip-point velocity, then angular velocity).
///
/// The tip twist is linear in the generalized rates, `[v; ω] = J q̇ + J_b ẋ_b`; the
/// Jacobians are its coefficients at the posture `(q, x_b)`.
pub trait TipFrameKinematics<const N: usize, const P: usize> {
    /// The tip frame and its twist at `state` (base motion included).
    fn tip_frame(&self, state: &State<N, P>) -> TipFrame;

    /// The geometric Jacobian `∂[v; ω]/∂q̇` (6×N) at `(q, x_b)`. The default evaluates the
    /// twist of each unit joint rate (exact, the twist being linear in the rates); the
    /// models override it with their one-pass forms.
    fn geometric_jacobian(&self, q: &SVector<f64, N>, xb: &SVector<f64, P>) -> SMatrix<f64, 6, N> {
        SMatrix::from_fn(|r, c| {
            let mut s = State::at_rest(*q, *xb);
            s.qd[c] = 1.0;
            twist(&self.tip_frame(&s))[r]
        })
    }

    /// The tip twist the base's motion alone gives, `J_b ẋ_b` (the joints at rest): what
    /// the joints must cancel to hold the tip still in the world.
    fn base_twist(
        &self,
        q: &SVector<f64, N>,
        xb: &SVector<f64, P>,
        xbd: &SVector<f64, P>,
    ) -> SVector<f64, 6> {
        twist(&self.tip_frame(&State {
            q: *q,
            xb: *xb,
            qd: SVector::zeros(),
            xbd: *xbd,
        }))
    }

    /// The pose and the Jacobians `J`, `J_b` at `(q, x_b)`. The default assembles them
    /// from [`tip_frame`](Self::tip_frame), [`geometric_jacobian`](Self::geometric_jacobian)
    /// and the base twists of unit base rates; the models override it with one pass.
    fn tip_jacobians(&self, q: &SVector<f64, N>, xb: &SVector<f64, P>) -> TipJacobians<N, P> {
        TipJacobians {
            pose: self.tip_frame(&State::at_rest(*q, *xb)).pose,
            arm: self.geometric_jacobian(q, xb),
            base: SMatrix::from_fn(|r, c| {
                let mut unit = SVector::zeros();
                unit[c] = 1.0;
                self.base_twist(q, xb, &unit)[r]
            }),
        }
    }

    /// The velocity-product term `J̇ q̇ + J̇_b ẋ_b` at `state`: the tip twist's rate with no
    /// generalized acceleration, so that `d/dt [v; ω] = J q̈ + J_b ẍ_b + tip_bias`. The
    /// default is a forward difference of the twist along the motion, the rates held, over
    /// 10⁻⁴ s (first order in it); spatial arms override it with the exact one-pass form.
    fn tip_bias(&self, state: &State<N, P>) -> SVector<f64, 6> {
        let ahead = State {
            q: state.q + state.qd * BIAS_STEP,
            xb: state.xb + state.xbd * BIAS_STEP,
            ..*state
        };
        (twist(&self.tip_frame(&ahead)) - twist(&self.tip_frame(state))) / BIAS_STEP
    }
}

/// The tip's pose and both of its Jacobians at one posture `(q, x_b)`: what a
/// differential inverse kinematics step needs, from one pass of the chain where the model
/// has one ([`TipFrameKinematics::tip_jacobians`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TipJacobians<const N: usize, const P: usize> {
    /// The tip frame's world pose.
    pub pose: Isometry3<f64>,
    /// `J = ∂[v; ω]/∂q̇` (6×N).
    pub arm: SMatrix<f64, 6, N>,
    /// `J_b = ∂[v; ω]/∂ẋ_b` (6×P).
    pub base: SMatrix<f64, 6, P>,
}

/// The forward-difference step (s) of the default [`TipFrameKinematics::tip_bias`].
const BIAS_STEP: f64 = 1e-4;

/// The twist `[v; ω]` of a tip frame, as the Jacobians' rows order it.
pub fn twist(tip: &TipFrame) -> SVector<f64, 6> {
    let (v, w) = (tip.velocity, tip.angular_velocity);
    SVector::<f64, 6>::new(v.x, v.y, v.z, w.x, w.y, w.z)
}

impl<T: TipFrameKinematics<N, P> + ?Sized, const N: usize, const P: usize> TipFrameKinematics<N, P>
    for &T
{
    fn tip_frame(&self, state: &State<N, P>) -> TipFrame {
        (**self).tip_frame(state)
    }
    fn geometric_jacobian(&self, q: &SVector<f64, N>, xb: &SVector<f64, P>) -> SMatrix<f64, 6, N> {
        (**self).geometric_jacobian(q, xb)
    }
    fn base_twist(
        &self,
        q: &SVector<f64, N>,
        xb: &SVector<f64, P>,
        xbd: &SVector<f64, P>,
    ) -> SVector<f64, 6> {
        (**self).base_twist(q, xb, xbd)
    }
    fn tip_jacobians(&self, q: &SVector<f64, N>, xb: &SVector<f64, P>) -> TipJacobians<N, P> {
        (**self).tip_jacobians(q, xb)
    }
    fn tip_bias(&self, state: &State<N, P>) -> SVector<f64, 6> {
        (**self).tip_bias(state)
    }
}
