//! The premise parameters and their gradient (step 3 of an epoch).

use super::dataset::Dataset;
use super::progress::{Pass, Tick, maybe_tick};
use crate::error::check;
use crate::fuzzy::{FuzzyError, Tsk};

/// The trainable premise parameters, input by input, function by function.
#[must_use]
pub(crate) fn premise_vector<const I: usize, const M: usize>(sys: &Tsk<I, M>) -> Vec<f64> {
    let mut v = Vec::new();
    for input in sys.inputs() {
        for mf in &input.mfs {
            v.extend_from_slice(&mf.params().0[..mf.trainable()]);
        }
    }
    v
}

/// Add `delta` (laid out as [`premise_vector`]) to the premise parameters, keeping every
/// function valid (a bell's slope stays at least `1e-6`, a width never reaches zero).
/// Errors, changing nothing, when `delta` is not that long or not finite.
pub(crate) fn apply_premise_step<const I: usize, const M: usize>(
    sys: &mut Tsk<I, M>,
    delta: &[f64],
) -> Result<(), FuzzyError> {
    let n = premise_vector(sys).len();
    if delta.len() != n {
        return Err(FuzzyError::Layout {
            what: "premise parameters (the step's length)".into(),
            found: delta.len(),
            expected: n,
        });
    }
    check::all_finite("apply_premise_step::delta", delta)?;
    let mut k = 0;
    sys.update_memberships(|_, _, mf| {
        let n = mf.trainable();
        mf.nudge(&delta[k..k + n]);
        k += n;
    })
}

/// The gradient of `Σ (y − ŷ)²` with respect to the premise parameters (layout of
/// [`premise_vector`]).
#[cfg(test)]
pub(crate) fn premise_gradient<const I: usize, const M: usize>(
    sys: &Tsk<I, M>,
    data: &Dataset<I>,
) -> Vec<f64> {
    premise_gradient_with(sys, data, &mut |_, _, _| {})
}

pub(super) fn premise_gradient_with<const I: usize, const M: usize>(
    sys: &Tsk<I, M>,
    data: &Dataset<I>,
    tick: &mut Tick<'_>,
) -> Vec<f64> {
    // Offsets of each function's parameters in the flat vector.
    let mut offset = [[0usize; M]; I];
    let mut count = [[0usize; M]; I];
    let mut total = 0;
    for (i, input) in sys.inputs().iter().enumerate() {
        for (m, mf) in input.mfs.iter().enumerate() {
            offset[i][m] = total;
            count[i][m] = mf.trainable();
            total += count[i][m];
        }
    }
    let mut g = vec![0.0; total];
    let rows = data.len();
    for (k, (x, y)) in data.inputs().iter().zip(data.targets()).enumerate() {
        maybe_tick(tick, Pass::Gradient, k, rows);
        let mut mu = [[0.0; M]; I];
        let mut dmu = [[[0.0; 3]; M]; I];
        for (i, input) in sys.inputs().iter().enumerate() {
            for (m, mf) in input.mfs.iter().enumerate() {
                let (v, d, _) = mf.gradient(x[i]);
                mu[i][m] = v;
                dmu[i][m] = d;
            }
        }
        let sw: f64 = sys.rules().iter().map(|r| sys.firing(r, &mu)).sum();
        if sw <= 0.0 {
            continue;
        }
        let y_hat = sys
            .rules()
            .iter()
            .map(|r| sys.firing(r, &mu) * sys.consequents()[r.consequent].eval(x))
            .sum::<f64>()
            / sw;
        let e = y - y_hat;
        for rule in sys.rules() {
            // ∂ŷ/∂w_r = (f_r − ŷ)/Σw, and ∂w_r/∂μ_i = weight · Π_{j≠i} μ_j.
            let coef = -2.0 * e * (sys.consequents()[rule.consequent].eval(x) - y_hat) / sw;
            for i in 0..I {
                let Some(m) = rule.antecedent[i] else {
                    continue;
                };
                let mut others = rule.weight;
                for j in 0..I {
                    if j != i
                        && let Some(mj) = rule.antecedent[j]
                    {
                        others *= mu[j][mj];
                    }
                }
                for p in 0..count[i][m] {
                    g[offset[i][m] + p] += coef * others * dmu[i][m][p];
                }
            }
        }
    }
    g
}
