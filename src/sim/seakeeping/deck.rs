//! Deck motion from linear seakeeping: a wave spectrum at a heading times the vessel's RAOs,
//! synthesized as a streamed sum of sines.

use super::Dof;
use super::error::SeaError;
use super::rao::ResponseOperator;
use crate::error::{ParameterError, check};
use crate::model::{SupportMotion, SupportState};
use crate::sim::excitation::{MAX_COMPONENTS, Spectrum, random_phase};
use crate::sim::synthesis::{SineComponent, SineSynthesis};
use nalgebra::SVector;

/// A long-crested sea state: a wave spectrum from one heading, and how
/// it is synthesized.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeaState {
    /// The wave-elevation spectrum (m² s/rad).
    pub spectrum: Spectrum,
    /// The heading β the waves travel towards in the vessel's axes (degrees, in
    /// `[0, 360)`; 180° = head seas).
    pub heading: f64,
    /// Sinusoids of the random-phase synthesis (1 to [`MAX_COMPONENTS`]).
    pub components: usize,
    /// Seed of their frequencies and phases.
    pub seed: u64,
}

impl SeaState {
    /// Check every field (typed error naming it).
    pub(crate) fn validate(&self) -> Result<(), ParameterError> {
        self.spectrum.validate()?;
        check::finite("SeaState heading (deg)", self.heading)?;
        if !(0.0..360.0).contains(&self.heading) {
            return Err(ParameterError {
                name: "SeaState heading (deg)",
                value: self.heading,
                expected: "in [0, 360)",
            });
        }
        if self.components == 0 || self.components > MAX_COMPONENTS {
            return Err(ParameterError {
                name: "SeaState components",
                value: self.components as f64,
                expected: "between 1 and 4096",
            });
        }
        Ok(())
    }
}

/// A deck's motion in a sea state: base DOF `i` moves as the vessel's DOF `dofs[i]` at the
/// centre of motion (m or rad), the sum over the sea's sinusoids of the RAO times each
/// wave component. Position, velocity and acceleration are each an exact sum, streamed at a
/// cost per evaluation independent of the number of sinusoids ([`SineSynthesis`]).
#[derive(Debug, Clone)]
pub struct DeckMotion<const P: usize> {
    dofs: [Dof; P],
    synthesis: SineSynthesis<P, 3>,
}

impl<const P: usize> DeckMotion<P> {
    /// The motion of the DOF `dofs` under `sea` through `rao`.
    ///
    /// Errors: an invalid sea state or RAO parameter ([`SeaError::Parameter`]); a DOF the RAO does not
    /// cover ([`SeaError::MissingDof`]).
    pub fn new(
        rao: &impl ResponseOperator,
        dofs: [Dof; P],
        sea: &SeaState,
    ) -> Result<Self, SeaError> {
        sea.validate()?;
        rao.validate()?;
        let (lo, _) = sea.spectrum.band();
        for dof in dofs {
            if rao.response(dof, lo, sea.heading).is_none() {
                return Err(SeaError::MissingDof {
                    rao: rao.describe(),
                    dof,
                });
            }
        }
        let components =
            random_phase(&sea.spectrum, sea.components, sea.seed).map(|(omega, a, phase)| {
                // a|H| sin(θ + arg H) = a Re H sin θ + a Im H cos θ.
                let h = dofs.map(|d| rao.response(d, omega, sea.heading).unwrap_or_default());
                SineComponent {
                    omega,
                    phase,
                    sin: SVector::from_fn(|i, _| a * h[i].re),
                    cos: SVector::from_fn(|i, _| a * h[i].im),
                }
            });
        Ok(Self {
            dofs,
            synthesis: SineSynthesis::new(components),
        })
    }

    /// The same motion, read from precomputed chunks at the times of a grid of spacing
    /// `spacing` (s): `h/2` for an RK4 plant step `h` ([`SineSynthesis::with_stage_grid`]).
    ///
    /// Errors: a spacing that is not positive and finite.
    pub fn with_stage_grid(self, spacing: f64) -> Result<Self, SeaError> {
        Ok(Self {
            synthesis: self.synthesis.with_stage_grid(spacing)?,
            ..self
        })
    }

    /// The vessel DOF each base DOF follows.
    pub fn dofs(&self) -> [Dof; P] {
        self.dofs
    }

    /// The synthesis: the streamed sums, and their direct evaluation.
    pub fn synthesis(&self) -> &SineSynthesis<P, 3> {
        &self.synthesis
    }
}

impl<const P: usize> SupportMotion<P> for DeckMotion<P> {
    fn at(&self, t: f64) -> SupportState<P> {
        let [position, velocity, acceleration] = self.synthesis.at(t);
        SupportState {
            position,
            velocity,
            acceleration,
        }
    }
}
