//! The support a base is mounted on (a deck, the ground, a gantry), when it moves by itself.
//!
//! The springs and dampers of eq. (1) act between the base and its support. A support that
//! moves as prescribed — a ship's deck in a sea state, ground motion — is given, per base
//! DOF and in the base's own coordinates, by its position, velocity and acceleration at each
//! instant: a [`SupportMotion`].

use nalgebra::SVector;

/// The support's position, velocity and acceleration on every base DOF at one instant, in
/// the base coordinates `x_b` (m or rad; per s; per s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupportState<const P: usize> {
    /// Position `x_s`.
    pub position: SVector<f64, P>,
    /// Velocity `ẋ_s`.
    pub velocity: SVector<f64, P>,
    /// Acceleration `ẍ_s`.
    pub acceleration: SVector<f64, P>,
}

impl<const P: usize> SupportState<P> {
    /// A support at rest at the origin.
    pub fn at_rest() -> Self {
        Self {
            position: SVector::zeros(),
            velocity: SVector::zeros(),
            acceleration: SVector::zeros(),
        }
    }
}

/// A support whose motion is given as a function of time.
///
/// Implementors that cache (a synthesis advanced along the run) do so behind `&self` with
/// interior mutability, so that the motion can be read from an ODE's right-hand side.
pub trait SupportMotion<const P: usize> {
    /// The support's state at time `t` (s).
    fn at(&self, t: f64) -> SupportState<P>;
}

impl<F: Fn(f64) -> SupportState<P>, const P: usize> SupportMotion<P> for F {
    fn at(&self, t: f64) -> SupportState<P> {
        self(t)
    }
}
