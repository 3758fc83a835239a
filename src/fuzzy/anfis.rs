//! ANFIS hybrid learning (Jang 1993), with MATLAB `anfis` as the reference behaviour.
//!
//! Each epoch: (1) the consequent parameters by linear least squares with the premise
//! fixed (Householder QR, falling back to a truncated SVD when the regressor is rank
//! deficient; never the normal equations); (2) the training error of that system, which is
//! the epoch's reported error; (3) one gradient step on the premise parameters of length
//! `step` in parameter space (`θ ← θ − step · g/‖g‖`); (4) MATLAB's step-size rule: ×`decrease`
//! after two consecutive up–down oscillations of the error, ×`increase` after four
//! consecutive decreases, each at most every four epochs. The returned system is that of
//! the epoch with the lowest training error, or lowest checking error when checking data
//! is given. Only bell and gaussian premises are trained; others are held fixed.

use super::{FuzzyError, Tsk};
use crate::integrate::Flow;
use nalgebra::{DMatrix, DVector};

/// Input–output training patterns.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset<const I: usize> {
    inputs: Vec<[f64; I]>,
    targets: Vec<f64>,
}

impl<const I: usize> Dataset<I> {
    /// Patterns from inputs and targets of equal length, all finite.
    pub fn new(inputs: Vec<[f64; I]>, targets: Vec<f64>) -> Result<Self, FuzzyError> {
        if inputs.len() != targets.len() {
            return Err(FuzzyError::Data {
                row: 0,
                reason: format!("{} input rows but {} targets", inputs.len(), targets.len()),
            });
        }
        for (k, (x, y)) in inputs.iter().zip(&targets).enumerate() {
            if !(y.is_finite() && x.iter().all(|v| v.is_finite())) {
                return Err(FuzzyError::Data {
                    row: k + 1,
                    reason: "values must be finite".into(),
                });
            }
        }
        Ok(Self { inputs, targets })
    }

    /// Rows `x₁,…,x_I,y` of comma- (or whitespace-) separated numbers, with an optional
    /// header line. Errors name the line: ragged rows, non-numbers, NaN or infinities.
    pub fn from_csv(text: &str) -> Result<Self, FuzzyError> {
        let (mut inputs, mut targets) = (Vec::new(), Vec::new());
        for (k, line) in text.lines().enumerate() {
            let t = line.trim();
            if t.is_empty() {
                continue;
            }
            let fields: Vec<&str> = t
                .split(|c: char| c == ',' || c.is_whitespace())
                .filter(|f| !f.is_empty())
                .collect();
            let parsed: Result<Vec<f64>, _> = fields.iter().map(|f| f.parse::<f64>()).collect();
            let values = match parsed {
                Ok(v) => v,
                // A first line that is not numeric is the header.
                Err(_) if inputs.is_empty() && k == 0 => continue,
                Err(_) => {
                    return Err(FuzzyError::Data {
                        row: k + 1,
                        reason: format!("'{t}' is not a row of numbers"),
                    });
                }
            };
            if values.len() != I + 1 {
                return Err(FuzzyError::Data {
                    row: k + 1,
                    reason: format!(
                        "{} columns; expected {} inputs and 1 output",
                        values.len(),
                        I
                    ),
                });
            }
            if values.iter().any(|v| !v.is_finite()) {
                return Err(FuzzyError::Data {
                    row: k + 1,
                    reason: "NaN or infinite value".into(),
                });
            }
            inputs.push(std::array::from_fn(|i| values[i]));
            targets.push(values[I]);
        }
        Self::new(inputs, targets)
    }

    /// Number of patterns.
    pub fn len(&self) -> usize {
        self.targets.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.targets.is_empty()
    }

    /// The input rows.
    pub fn inputs(&self) -> &[[f64; I]] {
        &self.inputs
    }

    /// The targets.
    pub fn targets(&self) -> &[f64] {
        &self.targets
    }

    /// The range `[min, max]` of each input.
    pub fn ranges(&self) -> [[f64; 2]; I] {
        let mut r = [[f64::INFINITY, f64::NEG_INFINITY]; I];
        for x in &self.inputs {
            for i in 0..I {
                r[i][0] = r[i][0].min(x[i]);
                r[i][1] = r[i][1].max(x[i]);
            }
        }
        r
    }
}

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
}

impl Default for AnfisOptions {
    fn default() -> Self {
        Self {
            epochs: 10,
            error_goal: 0.0,
            initial_step: 0.01,
            step_decrease: 0.9,
            step_increase: 1.1,
        }
    }
}

/// What one epoch did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpochReport {
    /// 1-based epoch number.
    pub epoch: usize,
    /// Training RMSE after this epoch's least-squares step.
    pub training_rmse: f64,
    /// Checking RMSE of the same system, when checking data is given.
    pub checking_rmse: Option<f64>,
    /// The step size used for this epoch's gradient step.
    pub step_size: f64,
}

/// Looks at each epoch; may stop the run.
pub trait EpochObserver {
    /// Called after every epoch.
    fn observe(&mut self, report: &EpochReport) -> Flow;
}

impl<F: FnMut(&EpochReport) -> Flow> EpochObserver for F {
    fn observe(&mut self, report: &EpochReport) -> Flow {
        self(report)
    }
}

/// An observer that prints `epoch rmse [checking] step` lines to standard output.
#[derive(Debug, Clone, Copy, Default)]
pub struct PrintEpochs;

impl EpochObserver for PrintEpochs {
    fn observe(&mut self, r: &EpochReport) -> Flow {
        match r.checking_rmse {
            Some(c) => println!(
                "epoch {:4}  training rmse {:.6e}  checking rmse {:.6e}  step {:.4e}",
                r.epoch, r.training_rmse, c, r.step_size
            ),
            None => println!(
                "epoch {:4}  training rmse {:.6e}  step {:.4e}",
                r.epoch, r.training_rmse, r.step_size
            ),
        }
        Flow::Continue
    }
}

/// Why training ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// All epochs ran.
    EpochLimit,
    /// The training error reached the goal.
    ErrorGoal,
    /// The observer stopped the run.
    Observer,
}

/// The outcome of training.
#[derive(Debug, Clone, PartialEq)]
pub struct Training<const I: usize, const M: usize> {
    /// The best system (lowest training error, or lowest checking error with checking data).
    pub system: Tsk<I, M>,
    /// Its 1-based epoch.
    pub best_epoch: usize,
    /// Every epoch's report.
    pub history: Vec<EpochReport>,
    /// Why training ended.
    pub termination: Termination,
}

/// Train `initial` on `data` by hybrid learning.
///
/// Errors: fewer patterns than consequent parameters, invalid options, or checking data
/// that is empty.
pub fn train<const I: usize, const M: usize>(
    initial: &Tsk<I, M>,
    data: &Dataset<I>,
    checking: Option<&Dataset<I>>,
    options: &AnfisOptions,
    mut observer: impl EpochObserver,
) -> Result<Training<I, M>, FuzzyError> {
    let n_params = initial.consequents().len() * (I + 1);
    if data.len() < n_params {
        return Err(FuzzyError::Data {
            row: 0,
            reason: format!(
                "{} patterns for {n_params} consequent parameters: need at least as many patterns",
                data.len()
            ),
        });
    }
    if checking.is_some_and(|c| c.is_empty()) {
        return Err(FuzzyError::Data {
            row: 0,
            reason: "checking data is empty".into(),
        });
    }
    let o = options;
    if !(o.initial_step > 0.0
        && o.initial_step.is_finite()
        && o.step_decrease > 0.0
        && o.step_increase > 0.0
        && o.error_goal >= 0.0
        && o.epochs > 0)
    {
        return Err(FuzzyError::Data {
            row: 0,
            reason: format!("invalid training options {o:?}"),
        });
    }
    let mut sys = initial.clone();
    let mut step = o.initial_step;
    // Capacity bounded so that an absurd epoch count cannot abort on allocation.
    let mut history: Vec<EpochReport> = Vec::with_capacity(o.epochs.min(100_000));
    let mut errors = Vec::with_capacity(o.epochs.min(100_000));
    let (mut last_inc, mut last_dec) = (0usize, 0usize);
    let mut best: Option<(f64, usize, Tsk<I, M>)> = None;
    let mut termination = Termination::EpochLimit;
    for epoch in 0..o.epochs {
        fit_consequents(&mut sys, data)?;
        let training_rmse = rmse(&sys, data);
        let checking_rmse = checking.map(|c| rmse(&sys, c));
        let score = checking_rmse.unwrap_or(training_rmse);
        if best.as_ref().is_none_or(|b| score < b.0) {
            best = Some((score, epoch + 1, sys.clone()));
        }
        let report = EpochReport {
            epoch: epoch + 1,
            training_rmse,
            checking_rmse,
            step_size: step,
        };
        history.push(report);
        errors.push(training_rmse);
        if training_rmse <= o.error_goal {
            termination = Termination::ErrorGoal;
            break;
        }
        if observer.observe(&report) == Flow::Stop {
            termination = Termination::Observer;
            break;
        }
        let g = premise_gradient(&sys, data);
        let norm = g.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm > 0.0 && norm.is_finite() {
            let delta: Vec<f64> = g.iter().map(|v| -step * v / norm).collect();
            apply_premise_step(&mut sys, &delta);
        }
        // MATLAB's rule: decrease on oscillation first, else increase on steady descent.
        if epoch >= 4 {
            let e = &errors[epoch - 4..=epoch];
            if epoch - last_dec >= 4 && e[4] < e[3] && e[3] > e[2] && e[2] < e[1] && e[1] > e[0] {
                step *= o.step_decrease;
                last_dec = epoch;
            } else if epoch - last_inc >= 4
                && e[4] < e[3]
                && e[3] < e[2]
                && e[2] < e[1]
                && e[1] < e[0]
            {
                step *= o.step_increase;
                last_inc = epoch;
            }
        }
    }
    let (_, best_epoch, system) = best.ok_or_else(|| FuzzyError::Data {
        row: 0,
        reason: "no epoch ran".into(),
    })?;
    Ok(Training {
        system,
        best_epoch,
        history,
        termination,
    })
}

/// The root-mean-square error of a system on a data set.
pub fn rmse<const I: usize, const M: usize>(sys: &Tsk<I, M>, data: &Dataset<I>) -> f64 {
    (sum_squared_error(sys, data) / data.len() as f64).sqrt()
}

/// `Σ (y − ŷ)²` over the data set.
pub fn sum_squared_error<const I: usize, const M: usize>(
    sys: &Tsk<I, M>,
    data: &Dataset<I>,
) -> f64 {
    data.inputs
        .iter()
        .zip(&data.targets)
        .map(|(x, y)| (y - sys.eval(x)).powi(2))
        .sum()
}

/// Least-squares consequents for the current premise (a non-finite solution component,
/// which only a degenerate data set gives, is set to 0).
fn fit_consequents<const I: usize, const M: usize>(
    sys: &mut Tsk<I, M>,
    data: &Dataset<I>,
) -> Result<(), FuzzyError> {
    let n_cons = sys.consequents().len();
    let cols = n_cons * (I + 1);
    let mut a = DMatrix::<f64>::zeros(data.len(), cols);
    for (k, x) in data.inputs.iter().enumerate() {
        let mu = sys.memberships(x);
        let sw: f64 = sys.rules().iter().map(|r| sys.firing(r, &mu)).sum();
        if sw <= 0.0 {
            continue;
        }
        for rule in sys.rules() {
            let wn = sys.firing(rule, &mu) / sw;
            let base = rule.consequent * (I + 1);
            for i in 0..I {
                a[(k, base + i)] += wn * x[i];
            }
            a[(k, base + I)] += wn;
        }
    }
    let y = DVector::from_column_slice(&data.targets);
    let theta = least_squares(a, &y);
    sys.update_consequents(|c, cons| {
        let base = c * (I + 1);
        let value = |j: usize| {
            if theta[base + j].is_finite() {
                theta[base + j]
            } else {
                0.0
            }
        };
        cons.coeffs = std::array::from_fn(value);
        cons.constant = value(I);
    })
}

/// `argmin ‖A θ − y‖` by Householder QR, or a truncated SVD (minimum-norm solution) when
/// `A` is rank deficient.
fn least_squares(a: DMatrix<f64>, y: &DVector<f64>) -> DVector<f64> {
    let qr = a.clone().qr();
    let r = qr.r();
    let diag = r.diagonal().map(f64::abs);
    if diag.min() > 1e-10 * diag.max() {
        let qty = qr.q().transpose() * y;
        if let Some(theta) = r.solve_upper_triangular(&qty) {
            return theta;
        }
    }
    let svd = a.svd(true, true);
    let tol = 1e-12 * svd.singular_values.max();
    svd.solve(y, tol)
        .unwrap_or_else(|_| DVector::zeros(r.ncols()))
}

/// The trainable premise parameters, input by input, function by function.
pub fn premise_vector<const I: usize, const M: usize>(sys: &Tsk<I, M>) -> Vec<f64> {
    let mut v = Vec::new();
    for input in sys.inputs() {
        for mf in &input.mfs {
            v.extend_from_slice(&mf.params().0[..mf.trainable()]);
        }
    }
    v
}

/// Add `delta` (laid out as [`premise_vector`]) to the premise parameters, keeping every
/// function valid.
pub fn apply_premise_step<const I: usize, const M: usize>(sys: &mut Tsk<I, M>, delta: &[f64]) {
    let mut k = 0;
    sys.update_memberships(|_, _, mf| {
        let n = mf.trainable();
        if k + n <= delta.len() {
            mf.nudge(&delta[k..k + n]);
        }
        k += n;
    });
}

/// The gradient of `Σ (y − ŷ)²` with respect to the premise parameters (layout of
/// [`premise_vector`]).
pub fn premise_gradient<const I: usize, const M: usize>(
    sys: &Tsk<I, M>,
    data: &Dataset<I>,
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
    for (x, y) in data.inputs.iter().zip(&data.targets) {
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
