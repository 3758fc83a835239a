//! The training options, with MATLAB's defaults.

use crate::error::check;
use crate::fuzzy::FuzzyError;

/// Training options, with MATLAB's defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnfisOptions {
    /// Maximum number of epochs (MATLAB: 10).
    pub epochs: usize,
    /// Stop once the training RMSE is at or below this (MATLAB: 0).
    pub error_goal: f64,
    /// Initial step size, a length in premise-parameter space (MATLAB: 0.01).
    pub initial_step: f64,
    /// Step-size decrease rate (MATLAB: 0.9).
    pub step_decrease: f64,
    /// Step-size increase rate (MATLAB: 1.1).
    pub step_increase: f64,
    /// The most memory training may hold, in bytes ([`training_bytes`](super::training_bytes); default
    /// [`DEFAULT_MAX_BYTES`]): a larger problem is refused before anything is allocated,
    /// rather than aborting the process when an allocation fails.
    pub max_bytes: u64,
}

/// The default [`AnfisOptions::max_bytes`]: 2 GiB.
pub const DEFAULT_MAX_BYTES: u64 = 2 << 30;

/// The most epochs [`AnfisOptions::epochs`] may ask for.
pub const MAX_EPOCHS: usize = 1_000_000;

impl AnfisOptions {
    /// Check the options: `1 ≤ epochs ≤` [`MAX_EPOCHS`], `error_goal ≥ 0`, `initial_step > 0`,
    /// `0 < step_decrease ≤ 1 ≤ step_increase`, all finite; the error names the option.
    ///
    /// ```
    /// use basedamp::fuzzy::anfis::AnfisOptions;
    /// let bad = AnfisOptions { step_decrease: 5.0, ..Default::default() };
    /// assert!(bad.validate().unwrap_err().to_string().contains("step_decrease = 5"));
    /// ```
    pub fn validate(&self) -> Result<(), FuzzyError> {
        use crate::error::ParameterError;
        let fail = |name, value, expected| ParameterError {
            name,
            value,
            expected,
        };
        if !(1..=MAX_EPOCHS).contains(&self.epochs) {
            return Err(fail(
                "AnfisOptions::epochs",
                self.epochs as f64,
                "a whole number from 1 to 1000000",
            )
            .into());
        }
        check::non_negative("AnfisOptions::error_goal", self.error_goal)?;
        check::positive("AnfisOptions::initial_step", self.initial_step)?;
        let d = check::positive("AnfisOptions::step_decrease", self.step_decrease)?;
        if d > 1.0 {
            return Err(fail("AnfisOptions::step_decrease", d, "in (0, 1]").into());
        }
        let i = check::finite("AnfisOptions::step_increase", self.step_increase)?;
        if i < 1.0 {
            return Err(fail("AnfisOptions::step_increase", i, "finite and at least 1").into());
        }
        Ok(())
    }
}

impl Default for AnfisOptions {
    fn default() -> Self {
        Self {
            epochs: 10,
            error_goal: 0.0,
            initial_step: 0.01,
            step_decrease: 0.9,
            step_increase: 1.1,
            max_bytes: DEFAULT_MAX_BYTES,
        }
    }
}
