//! A PD tracking law with acceleration feedforward.

use super::TrackingController;
use crate::reference::Reference;
use nalgebra::SVector;

/// `ū = q̈_d + K_p e + K_d ė` with diagonal gains: on the linearized joints (`q̈ = ū`) the
/// error obeys `ë + K_d ė + K_p e = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pd<const N: usize> {
    /// Proportional gains (1/s²).
    pub kp: SVector<f64, N>,
    /// Derivative gains (1/s).
    pub kd: SVector<f64, N>,
}

impl<const N: usize> Pd<N> {
    /// Every joint's error a second-order system of natural frequency `omega` (rad/s) and
    /// damping ratio `zeta`.
    pub fn from_poles(omega: f64, zeta: f64) -> Self {
        Self {
            kp: SVector::repeat(omega * omega),
            kd: SVector::repeat(2.0 * zeta * omega),
        }
    }
}

impl<const N: usize> TrackingController<N> for Pd<N> {
    fn slow_control(
        &self,
        e: &SVector<f64, N>,
        e_dot: &SVector<f64, N>,
        reference: &Reference<N>,
    ) -> SVector<f64, N> {
        reference.qdd + self.kp.component_mul(e) + self.kd.component_mul(e_dot)
    }

    /// Exact: `dū/dt = K_p ė + K_d ë` with `ë = q̈_d − ū`.
    fn slow_control_with_rate(
        &self,
        e: &SVector<f64, N>,
        e_dot: &SVector<f64, N>,
        reference: &Reference<N>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        let u = self.slow_control(e, e_dot, reference);
        let rate = self.kp.component_mul(e_dot) + self.kd.component_mul(&(reference.qdd - u));
        (u, rate)
    }
}
