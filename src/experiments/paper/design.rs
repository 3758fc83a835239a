//! The controller-design part of the setting: the fuzzy tracking controllers, the
//! stabilizer, the controller structure and where the stabilizer's base rate comes from.

use super::PaperExperiment;
use crate::control::{FastGain, KalmanOptions, Stabilizer, SteadyStateKalman};
use crate::error::check;
use crate::experiments::ExperimentError;
use crate::fuzzy::FuzzyTracking;
use crate::fuzzy::anfis::AnfisOptions;
use crate::model::{AppendixA, SeedPaper};

/// Which controller structure to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Structure {
    /// The paper's composite controller: eq. (9) with `u = ū + u_f`.
    Composite,
    /// An existing tracking controller that ignores the base, with the stabilizer on top
    /// ([`AddOnController`](crate::control::AddOnController)).
    AddOn,
}

/// Where the stabilizer's base rate comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BaseRate {
    /// The loop's base rate sensor ([`Sensors::base_rate`](crate::sim::Sensors::base_rate)
    /// must be set).
    Measured,
    /// The base displacement sensor's filtered difference ([`FilteredDifference`](crate::control::FilteredDifference)),
    /// cutoff in rad/s.
    FilteredDifference {
        /// Cutoff (rad/s).
        cutoff: f64,
    },
    /// A steady-state Kalman filter on the controller's base model
    /// ([`SteadyStateKalman`](crate::control::SteadyStateKalman)), designed for the displacement sensor's noise (at least
    /// 1 µm) and this unknown base acceleration (m/s²).
    Kalman {
        /// Standard deviation of the unknown base acceleration (m/s²).
        process_noise: f64,
    },
}

/// The controllers' design. The defaults are the crate's choices on the paper's plant: the
/// fuzzy controllers learn an 8 rad/s PD law (the pulses switch every second, so the joints
/// must settle within it, while the base's 15 rad/s leaves little room above), and the
/// stabilizer adds damping ratio 0.3 with the base rate taken relative to the slow manifold
/// ([`Stabilizer::with_relative_rate`]); `docs/experiments.md` says why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperDesign {
    /// Bandwidth (rad/s) of the saturated PD law the fuzzy controllers are trained on.
    pub slow_omega: f64,
    /// Saturation (rad/s²) of that law.
    pub slow_limit: f64,
    /// ANFIS epochs for each joint's controller.
    pub anfis_epochs: usize,
    /// The stabilizer of the stabilized runs.
    pub stabilizer: Stabilizer<2, 1>,
    /// Controller structure.
    pub structure: Structure,
    /// Where the stabilizer's base rate comes from.
    pub base_rate: BaseRate,
}

impl Default for PaperDesign {
    fn default() -> Self {
        Self {
            slow_omega: 8.0,
            slow_limit: 60.0,
            anfis_epochs: 50,
            // The paper's law with the relative rate (not the safe variant's joint-motion
            // budget): the paper's experiments as configured (issue 23).
            stabilizer: Stabilizer::paper_law(FastGain::Damping { zeta: 0.3 })
                .with_relative_rate(true),
            structure: Structure::Composite,
            base_rate: BaseRate::Measured,
        }
    }
}

impl PaperDesign {
    /// Check the fields the controllers' constructors do not (typed error naming the field).
    pub fn validate(&self) -> Result<(), ExperimentError> {
        check::positive("PaperDesign::slow_omega (rad/s)", self.slow_omega)?;
        check::positive("PaperDesign::slow_limit (rad/s²)", self.slow_limit)?;
        match self.base_rate {
            BaseRate::Measured => {}
            BaseRate::FilteredDifference { cutoff } => {
                check::positive("BaseRate::FilteredDifference cutoff (rad/s)", cutoff)?;
            }
            BaseRate::Kalman { process_noise } => {
                check::positive("BaseRate::Kalman process_noise (m/s²)", process_noise)?;
            }
        }
        Ok(())
    }
}

impl PaperExperiment {
    /// The two fuzzy tracking controllers (FLC₁, FLC₂, 25 rules each), trained by ANFIS on
    /// the saturated PD surface `ū = sat(ω² e + 2ω ė)` over `|e| ≤ 1.5 rad`, `|ė| ≤ 6 rad/s`.
    pub fn fuzzy_tracking(&self) -> Result<FuzzyTracking<2, 5>, ExperimentError> {
        let (w, lim) = (self.design.slow_omega, self.design.slow_limit);
        let law = |_: usize, e: f64, ed: f64| (w * w * e + 2.0 * w * ed).clamp(-lim, lim);
        let options = AnfisOptions {
            epochs: self.design.anfis_epochs,
            ..AnfisOptions::default()
        };
        let (ctrl, _) = FuzzyTracking::train_from_law(law, [1.5; 2], [6.0; 2], 21, &options)?;
        Ok(ctrl)
    }

    /// The Kalman filter of [`BaseRate::Kalman`] on the controller's model.
    pub fn kalman(
        &self,
        process_noise: f64,
    ) -> Result<SteadyStateKalman<AppendixA, 2, 1>, ExperimentError> {
        let options = KalmanOptions {
            sample_time: 1.0 / self.bench.timing.sample_rate,
            measurement_noise: self.bench.sensors.base_noise.max(1e-6),
            process_noise,
        };
        SteadyStateKalman::new(self.build_model()?, &SeedPaper::hanging(), &options)
            .map_err(ExperimentError::Estimator)
    }
}
