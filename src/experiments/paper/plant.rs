//! The truth plant the runs simulate and the controller's model of it.

use super::PaperExperiment;
use crate::experiments::ExperimentError;
use crate::model::{AppendixA, SeedPaper};

/// Joint friction in the truth plant (the same on both joints): viscous plus smooth
/// Coulomb, `F_v q̇ + F_c tanh(k q̇)` ([`Link::with_friction`](crate::model::Link::with_friction)). The controller's model has
/// none.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointFriction {
    /// Viscous coefficient `F_v` (N m s/rad).
    pub viscous: f64,
    /// Coulomb level `F_c` (N m).
    pub coulomb: f64,
    /// Sharpness `k` of the smooth sign (s/rad).
    pub sharpness: f64,
}

impl PaperExperiment {
    /// The plant being simulated, in the closed form of Appendix A (the same dynamics as
    /// [`SeedPaper::build`]'s general chain, about three times cheaper to evaluate).
    pub fn build_plant(&self) -> Result<AppendixA, ExperimentError> {
        Ok(self.plant.closed_form()?)
    }

    /// The controller's model of the plant (with the payload mismatch), in closed form too.
    pub fn build_model(&self) -> Result<AppendixA, ExperimentError> {
        Ok(SeedPaper {
            m2: self.plant.m2 * (1.0 + self.payload),
            ..self.plant
        }
        .closed_form()?)
    }

    /// Which truth plant and stepper the runs simulate.
    pub fn truth_description(&self) -> &'static str {
        match (self.rocking, self.friction) {
            (Some(_), _) => {
                "general planar chain, base translating and rocking (2 base DOF), classical RK4"
            }
            (None, Some(_)) => {
                "closed form of Appendix A with joint friction, carried-trigonometry RK4"
            }
            (None, None) => "closed form of Appendix A, carried-trigonometry RK4",
        }
    }

    /// The truth plant's parameters: Table 1 with the configured joint friction.
    pub fn truth_paper(&self) -> SeedPaper {
        let friction = self
            .friction
            .map_or(self.plant.friction, |f| (f.viscous, f.coulomb, f.sharpness));
        SeedPaper {
            friction,
            ..self.plant
        }
    }
}
