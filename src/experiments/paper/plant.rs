//! The plant part of the setting: the Table 1 plant, the controller's model of it and how
//! the truth plant the runs simulate differs from that model.

use super::PaperExperiment;
use crate::error::{ParameterError, check};
use crate::experiments::ExperimentError;
use crate::model::{AppendixA, SeedPaper};
use crate::presets::Rocking;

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

/// The plant of the experiments: what the controller models and what the truth plant adds.
/// The default is Table 1 with no mismatch.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PaperPlant {
    /// The Table 1 plant, the controller's model and the truth plant alike (its own
    /// friction in both).
    pub table1: SeedPaper,
    /// Controller-model mismatch: the controller believes `m₂` is `(1 + payload) m₂`.
    pub payload: f64,
    /// Joint friction in the truth plant alone, in place of `table1`'s.
    pub friction: Option<JointFriction>,
    /// An unmodelled rocking DOF in the truth plant (then simulated as the general chain).
    /// It puts `x_b = 0` at the static equilibrium, so it needs `table1`'s
    /// [`static_equilibrium_origin`](SeedPaper::static_equilibrium_origin).
    pub rocking: Option<Rocking>,
}

impl PaperPlant {
    /// Check the fields the model constructors do not (typed error naming the field).
    pub fn validate(&self) -> Result<(), ExperimentError> {
        check::finite("PaperPlant::payload", self.payload)?;
        if self.payload <= -1.0 {
            return Err(ParameterError {
                name: "PaperPlant::payload",
                value: self.payload,
                expected: "above -1 (a positive mass)",
            }
            .into());
        }
        if let Some(f) = self.friction {
            check::non_negative("JointFriction::viscous (N m s/rad)", f.viscous)?;
            check::non_negative("JointFriction::coulomb (N m)", f.coulomb)?;
            check::positive("JointFriction::sharpness (s/rad)", f.sharpness)?;
        }
        if let Some(r) = self.rocking {
            check::positive("Rocking::frequency (Hz)", r.frequency)?;
            check::non_negative("Rocking::pivot_depth (m)", r.pivot_depth)?;
            check::positive("Rocking::inertia (kg m²)", r.inertia)?;
            check::non_negative("Rocking::damping_ratio", r.damping_ratio)?;
            if !self.table1.static_equilibrium_origin {
                return Err(ExperimentError::Inapplicable {
                    option: "PaperPlant::rocking",
                    reason: "the rocking plant puts x_b = 0 at its static equilibrium, so \
                             SeedPaper::static_equilibrium_origin must be true",
                });
            }
        }
        Ok(())
    }
}

impl PaperExperiment {
    /// The plant being simulated, in the closed form of Appendix A (the same dynamics as
    /// [`SeedPaper::build`]'s general chain, about three times cheaper to evaluate).
    pub fn build_plant(&self) -> Result<AppendixA, ExperimentError> {
        Ok(self.plant.table1.closed_form()?)
    }

    /// The controller's model of the plant (with the payload mismatch), in closed form too.
    pub fn build_model(&self) -> Result<AppendixA, ExperimentError> {
        let table1 = &self.plant.table1;
        Ok(SeedPaper {
            m2: table1.m2 * (1.0 + self.plant.payload),
            ..*table1
        }
        .closed_form()?)
    }

    /// Which truth plant and stepper the runs simulate.
    pub fn truth_description(&self) -> &'static str {
        match (self.plant.rocking, self.plant.friction) {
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
        let table1 = self.plant.table1;
        let friction = self
            .plant
            .friction
            .map_or(table1.friction, |f| (f.viscous, f.coulomb, f.sharpness));
        SeedPaper { friction, ..table1 }
    }
}
