//! The controllers' design: the fuzzy tracking controllers and the base-state estimator.

use super::PaperExperiment;
use crate::control::{KalmanOptions, SteadyStateKalman};
use crate::experiments::ExperimentError;
use crate::fuzzy::FuzzyTracking;
use crate::fuzzy::anfis::AnfisOptions;
use crate::model::{AppendixA, SeedPaper};

impl PaperExperiment {
    /// The two fuzzy tracking controllers (FLC₁, FLC₂, 25 rules each), trained by ANFIS on
    /// the saturated PD surface `ū = sat(ω² e + 2ω ė)` over `|e| ≤ 1.5 rad`, `|ė| ≤ 6 rad/s`.
    pub fn fuzzy_tracking(&self) -> Result<FuzzyTracking<2, 5>, ExperimentError> {
        let (w, lim) = (self.slow_omega, self.slow_limit);
        let law = |_: usize, e: f64, ed: f64| (w * w * e + 2.0 * w * ed).clamp(-lim, lim);
        let options = AnfisOptions {
            epochs: self.anfis_epochs,
            ..AnfisOptions::default()
        };
        let (ctrl, _) = FuzzyTracking::train_from_law(law, [1.5; 2], [6.0; 2], 21, &options)?;
        Ok(ctrl)
    }

    /// The Kalman filter of [`BaseRate::Kalman`](super::BaseRate::Kalman) on the controller's model.
    pub fn kalman(
        &self,
        process_noise: f64,
    ) -> Result<SteadyStateKalman<AppendixA, 2, 1>, ExperimentError> {
        let options = KalmanOptions {
            sample_time: 1.0 / self.timing.sample_rate,
            measurement_noise: self.sensors.base_noise.max(1e-6),
            process_noise,
        };
        SteadyStateKalman::new(self.build_model()?, &SeedPaper::hanging(), &options)
            .map_err(ExperimentError::Estimator)
    }
}
