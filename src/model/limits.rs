//! A joint's travel, speed and effort limits, as a robot description (a URDF's `<limit>`)
//! gives them: what a controller must respect of the arm it drives.

use crate::error::ParameterError;

/// The limits of one joint; `±∞` where there is none.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// The lowest position (rad or m).
    pub lower: f64,
    /// The highest position (rad or m).
    pub upper: f64,
    /// The largest speed (rad/s or m/s).
    pub velocity: f64,
    /// The largest torque or force (N m or N).
    pub effort: f64,
}

impl JointLimits {
    /// No limit at all.
    pub const NONE: JointLimits = JointLimits {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
        velocity: f64::INFINITY,
        effort: f64::INFINITY,
    };

    /// Check the limits: `lower < upper`, positive speed and effort (`+∞` for none; NaN
    /// refused). Errors name the field and the value.
    pub fn validate(&self) -> Result<(), ParameterError> {
        let fail = |name, value| ParameterError {
            name,
            value,
            expected: "positive (+∞ for no limit), not NaN",
        };
        if self.lower.is_nan() || self.upper.is_nan() || self.lower >= self.upper {
            return Err(ParameterError {
                name: "JointLimits::upper − lower (rad or m)",
                value: self.upper - self.lower,
                expected: "positive: lower < upper",
            });
        }
        if self.velocity.is_nan() || self.velocity <= 0.0 {
            return Err(fail("JointLimits::velocity (rad/s or m/s)", self.velocity));
        }
        if self.effort.is_nan() || self.effort <= 0.0 {
            return Err(fail("JointLimits::effort (N m or N)", self.effort));
        }
        Ok(())
    }

    /// `x` clamped into the travel.
    pub(crate) fn clamp_position(&self, x: f64) -> f64 {
        x.clamp(self.lower, self.upper)
    }

    /// `v` clamped to the speed limit.
    pub(crate) fn clamp_velocity(&self, v: f64) -> f64 {
        v.clamp(-self.velocity, self.velocity)
    }
}

impl Default for JointLimits {
    fn default() -> Self {
        Self::NONE
    }
}
