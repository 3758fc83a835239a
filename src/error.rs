//! The bottom layer's error: an argument outside its domain, shared by every layer's options
//! and constructors. Each layer above has its own error type beside its code.

use std::fmt;

/// An option or argument outside its domain: which one, its value, and what it must be.
///
/// The common error of the crate's options structs and controller constructors
/// (loop options, stabilizer settings, estimator and actuator parameters).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct ParameterError {
    /// The option or argument, as the user wrote it (e.g. `"LoopOptions::plant_step"`).
    pub name: &'static str,
    /// The value given (the first offending entry for vectors).
    pub value: f64,
    /// What it must be (e.g. `"positive and finite"`).
    pub expected: &'static str,
}

impl fmt::Display for ParameterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} = {} is invalid: it must be {}",
            self.name, self.value, self.expected
        )
    }
}

impl std::error::Error for ParameterError {}

/// Checks that return [`ParameterError`]s naming the argument.
#[allow(dead_code)] // until every options struct uses it
pub(crate) mod check {
    use super::ParameterError;

    fn fail(name: &'static str, value: f64, expected: &'static str) -> ParameterError {
        ParameterError {
            name,
            value,
            expected,
        }
    }

    /// `value` is finite.
    pub fn finite(name: &'static str, value: f64) -> Result<f64, ParameterError> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(fail(name, value, "finite"))
        }
    }

    /// `value` is finite and `> 0`.
    pub fn positive(name: &'static str, value: f64) -> Result<f64, ParameterError> {
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else {
            Err(fail(name, value, "positive and finite"))
        }
    }

    /// `value` is finite and `≥ 0`.
    pub fn non_negative(name: &'static str, value: f64) -> Result<f64, ParameterError> {
        if value.is_finite() && value >= 0.0 {
            Ok(value)
        } else {
            Err(fail(name, value, "non-negative and finite"))
        }
    }

    /// `value` is `> 0`, possibly `+∞` (a bound that may be absent), never NaN.
    pub fn positive_or_infinite(name: &'static str, value: f64) -> Result<f64, ParameterError> {
        if value > 0.0 {
            Ok(value)
        } else {
            Err(fail(name, value, "positive (or +inf for none)"))
        }
    }

    /// Every entry of `values` is finite.
    pub fn all_finite<'a>(
        name: &'static str,
        values: impl IntoIterator<Item = &'a f64>,
    ) -> Result<(), ParameterError> {
        for v in values {
            finite(name, *v)?;
        }
        Ok(())
    }
}
