//! The error of a system on a data set.

use super::dataset::Dataset;
use super::progress::{Pass, Tick, maybe_tick};
use crate::fuzzy::Tsk;

/// The root-mean-square error of a system on a data set.
#[must_use]
pub fn rmse<const I: usize, const M: usize>(sys: &Tsk<I, M>, data: &Dataset<I>) -> f64 {
    rmse_with(sys, data, &mut |_, _, _| {})
}

pub(super) fn rmse_with<const I: usize, const M: usize>(
    sys: &Tsk<I, M>,
    data: &Dataset<I>,
    tick: &mut Tick<'_>,
) -> f64 {
    (sum_squared_error_with(sys, data, tick) / data.len() as f64).sqrt()
}

/// `Σ (y − ŷ)²` over the data set.
#[cfg(test)]
pub(crate) fn sum_squared_error<const I: usize, const M: usize>(
    sys: &Tsk<I, M>,
    data: &Dataset<I>,
) -> f64 {
    sum_squared_error_with(sys, data, &mut |_, _, _| {})
}

pub(super) fn sum_squared_error_with<const I: usize, const M: usize>(
    sys: &Tsk<I, M>,
    data: &Dataset<I>,
    tick: &mut Tick<'_>,
) -> f64 {
    let total = data.len();
    data.inputs()
        .iter()
        .zip(data.targets())
        .enumerate()
        .map(|(k, (x, y))| {
            maybe_tick(tick, Pass::Error, k, total);
            (y - sys.eval(x)).powi(2)
        })
        .sum()
}
