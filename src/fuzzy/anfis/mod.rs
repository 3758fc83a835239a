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

mod dataset;
mod error_measure;
mod least_squares;
mod options;
mod premise;
mod progress;

pub use dataset::{Dataset, csv_columns};
pub use error_measure::rmse;
#[cfg(test)]
use error_measure::sum_squared_error;
pub use least_squares::training_bytes;
pub use options::{AnfisOptions, DEFAULT_MAX_BYTES, MAX_EPOCHS};
use premise::apply_premise_step;
#[cfg(test)]
use premise::{premise_gradient, premise_vector};
pub use progress::{EpochObserver, EpochReport, PROGRESS_ROWS, Pass, PrintEpochs, Progress};

use super::{FuzzyError, Tsk};
use crate::integrate::Flow;
use error_measure::rmse_with;
use least_squares::{dense_rows, fit_consequents};
use premise::premise_gradient_with;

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

/// MATLAB's step-size rule: after two oscillations of the training error (down, up,
/// down, up over the last five epochs) the step shrinks by `step_decrease`; after four
/// decreases in a row it grows by `step_increase`; each change waits four epochs after
/// the last of its kind, and a decrease is looked for first.
#[derive(Debug, Default)]
struct StepRule {
    last_increase: usize,
    last_decrease: usize,
}

impl StepRule {
    /// The factor on the step after epoch `epoch` (0-based), `errors` holding the
    /// training errors of epochs `0..=epoch`.
    fn after(&mut self, epoch: usize, errors: &[f64], o: &AnfisOptions) -> f64 {
        if epoch < 4 {
            return 1.0;
        }
        let e = &errors[epoch - 4..=epoch];
        let oscillating = e[4] < e[3] && e[3] > e[2] && e[2] < e[1] && e[1] > e[0];
        let descending = e[4] < e[3] && e[3] < e[2] && e[2] < e[1] && e[1] < e[0];
        if epoch - self.last_decrease >= 4 && oscillating {
            self.last_decrease = epoch;
            o.step_decrease
        } else if epoch - self.last_increase >= 4 && descending {
            self.last_increase = epoch;
            o.step_increase
        } else {
            1.0
        }
    }
}

/// Train `initial` on `data` by hybrid learning.
///
/// Errors: invalid options ([`FuzzyError::InvalidOption`], see
/// [`AnfisOptions::validate`]), fewer patterns than consequent parameters, checking data
/// that is empty, or more memory than [`AnfisOptions::max_bytes`]
/// ([`FuzzyError::MemoryLimit`], checked before training).
///
/// Memory ([`training_bytes`]): beside the data sets, copies of the system and the
/// consequents' least squares: for `p = rules · (I + 1)` parameters, the regressor
/// (`rows · p` numbers) of a small data set, or else its triangular factor (`(p + 1)²`
/// numbers) and one block of rows, with the factorization's working copies; no copy of
/// the data set's size.
pub fn train<const I: usize, const M: usize>(
    initial: &Tsk<I, M>,
    data: &Dataset<I>,
    checking: Option<&Dataset<I>>,
    options: &AnfisOptions,
    mut observer: impl EpochObserver,
) -> Result<Training<I, M>, FuzzyError> {
    options.validate()?;
    let n_params = initial.consequents().len() * (I + 1);
    if data.len() < n_params {
        return Err(FuzzyError::TooFewPatterns {
            patterns: data.len(),
            parameters: n_params,
        });
    }
    if checking.is_some_and(|c| c.is_empty()) {
        return Err(FuzzyError::EmptyCheckingData);
    }
    let needed = training_bytes(initial, data.len());
    if needed > options.max_bytes {
        return Err(FuzzyError::MemoryLimit {
            needed,
            limit: options.max_bytes,
            parameters: n_params,
            rows: data.len(),
        });
    }
    let o = options;
    let mut sys = initial.clone();
    let mut step = o.initial_step;
    // Capacity bounded so that a large epoch count does not allocate up front.
    let mut history: Vec<EpochReport> = Vec::with_capacity(o.epochs.min(1024));
    let mut errors = Vec::with_capacity(o.epochs.min(1024));
    let mut rule = StepRule::default();
    let mut best: Option<(f64, usize, Tsk<I, M>)> = None;
    let mut termination = Termination::EpochLimit;
    for epoch in 0..o.epochs {
        let mut tick = |pass, done, total| {
            observer.progress(&Progress {
                epoch: epoch + 1,
                pass,
                done,
                total,
            })
        };
        fit_consequents(&mut sys, data, dense_rows(n_params), &mut tick)?;
        let training_rmse = rmse_with(&sys, data, &mut tick);
        let checking_rmse = checking.map(|c| rmse_with(&sys, c, &mut tick));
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
        let g = premise_gradient_with(&sys, data, &mut |pass, done, total| {
            observer.progress(&Progress {
                epoch: epoch + 1,
                pass,
                done,
                total,
            })
        });
        let norm = g.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm > 0.0 && norm.is_finite() {
            let delta: Vec<f64> = g.iter().map(|v| -step * v / norm).collect();
            apply_premise_step(&mut sys, &delta)?;
        }
        step *= rule.after(epoch, &errors, o);
    }
    let (_, best_epoch, system) = best.ok_or(FuzzyError::NoEpoch)?;
    Ok(Training {
        system,
        best_epoch,
        history,
        termination,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fuzzy::{Linear, Rule};

    /// `n` rows of a smooth surface; `x₂` constant when `degenerate` (collinear regressor
    /// columns: the truncated SVD path).
    fn surface(n: usize, degenerate: bool) -> Dataset<2> {
        let x: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let a = (k as f64 * 0.618_034).fract() * 2.0 - 1.0;
                let b = if degenerate {
                    0.25
                } else {
                    (k as f64 * 0.414_214).fract() * 4.0 - 2.0
                };
                [a, b]
            })
            .collect();
        let y = x
            .iter()
            .map(|[a, b]| (2.0 * a).tanh() + 0.3 * b * a)
            .collect();
        Dataset::new(x, y).unwrap()
    }

    #[test]
    fn blocked_least_squares_equals_one_qr() {
        for degenerate in [false, true] {
            let data = surface(3001, degenerate);
            let mut initial = Tsk::<2, 3>::grid([[-1.0, 1.0], [-2.0, 2.0]]).unwrap();
            // Off the symmetric start, fractional slopes.
            let n = premise_vector(&initial).len();
            let jitter: Vec<f64> = (0..n).map(|k| 0.03 * ((k * 7 % 5) as f64 - 2.0)).collect();
            apply_premise_step(&mut initial, &jitter).unwrap();
            let (mut dense, mut blocked) = (initial.clone(), initial.clone());
            fit_consequents(&mut dense, &data, usize::MAX, &mut |_, _, _| {}).unwrap();
            // 100-row blocks: 31 of them, the last one partial.
            fit_consequents(&mut blocked, &data, 100, &mut |_, _, _| {}).unwrap();
            let (e_dense, e_blocked) = (rmse(&dense, &data), rmse(&blocked, &data));
            assert!(
                (e_dense - e_blocked).abs() <= 1e-12 * e_dense.max(1e-3),
                "{e_dense} vs {e_blocked}"
            );
            assert!(e_dense < 0.05, "a poor fit: {e_dense}");
            for (a, b) in dense.consequents().iter().zip(blocked.consequents()) {
                let scale = a.constant.abs().max(1.0);
                assert!(
                    (a.constant - b.constant).abs() <= 1e-8 * scale,
                    "{a:?} vs {b:?}"
                );
                for i in 0..2 {
                    assert!(
                        (a.coeffs[i] - b.coeffs[i]).abs() <= 1e-8 * scale,
                        "{a:?} vs {b:?}"
                    );
                }
            }
        }
    }

    /// Errors from a start of 10 by steps of sign `signs` (+1 up, −1 down, 0 level).
    fn errors_from(signs: &[i32]) -> Vec<f64> {
        let mut e = vec![10.0];
        for (k, s) in signs.iter().enumerate() {
            e.push(e[k] + *s as f64 * (1.0 + 0.1 * k as f64));
        }
        e
    }

    /// Every pattern of four moves: the step shrinks after exactly up, down, up, down
    /// (two oscillations), grows after exactly four decreases, else stays.
    #[test]
    fn step_rule_reads_the_last_four_moves_as_matlab_does() {
        let o = AnfisOptions::default();
        for code in 0..81 {
            let signs: Vec<i32> = (0..4).map(|k| (code / 3i32.pow(k)) % 3 - 1).collect();
            let want = match signs.as_slice() {
                [1, -1, 1, -1] => o.step_decrease,
                [-1, -1, -1, -1] => o.step_increase,
                _ => 1.0,
            };
            let factor = StepRule::default().after(4, &errors_from(&signs), &o);
            assert_eq!(factor, want, "moves {signs:?}");
        }
    }

    /// Nothing changes before five errors are known, and a change of either kind waits
    /// four epochs after the last of its kind.
    #[test]
    fn step_rule_spaces_its_changes_four_epochs_apart() {
        let o = AnfisOptions::default();
        let changes = |signs: &[i32]| -> Vec<(usize, f64)> {
            let e = errors_from(signs);
            let mut rule = StepRule::default();
            (0..e.len())
                .map(|epoch| (epoch, rule.after(epoch, &e, &o)))
                .filter(|(_, f)| *f != 1.0)
                .collect()
        };
        // Oscillating throughout: a pattern at every even epoch, a decrease every fourth.
        let zigzag: Vec<i32> = (0..12).map(|k| if k % 2 == 0 { 1 } else { -1 }).collect();
        let d = o.step_decrease;
        assert_eq!(changes(&zigzag), vec![(4, d), (8, d), (12, d)]);
        // Falling throughout: a pattern at every epoch from the fourth, an increase every
        // fourth.
        let i = o.step_increase;
        assert_eq!(changes(&[-1; 11]), vec![(4, i), (8, i)]);
        // A decrease does not hold back an increase: oscillation, then a steady fall (four
        // decreases by epoch 7, three epochs after the decrease).
        let mixed = [1, -1, 1, -1, -1, -1, -1, -1];
        assert_eq!(changes(&mixed), vec![(4, d), (7, i)]);
    }

    fn train_for(
        initial: &Tsk<2, 3>,
        data: &Dataset<2>,
        epochs: usize,
    ) -> Result<Training<2, 3>, FuzzyError> {
        let options = AnfisOptions {
            epochs,
            ..Default::default()
        };
        train(initial, data, None, &options, |_: &_| Flow::Continue)
    }

    /// As many patterns as consequent parameters (9 rules × 3) is enough: the least
    /// squares is square and fits them; one fewer is an error.
    #[test]
    fn training_needs_exactly_one_pattern_per_consequent_parameter() {
        let initial = Tsk::<2, 3>::grid([[-1.0, 1.0], [-2.0, 2.0]]).unwrap();
        let fit = train_for(&initial, &surface(27, false), 1).unwrap();
        assert!(fit.history[0].training_rmse < 1e-9, "{:?}", fit.history[0]);
        assert!(matches!(
            train_for(&initial, &surface(26, false), 1),
            Err(FuzzyError::TooFewPatterns {
                patterns: 26,
                parameters: 27
            })
        ));
    }

    /// A rule that cares about no input fires with its weight whatever the memberships
    /// are: the premise gradient is exactly zero though the error is not, and training
    /// leaves the bells where they were.
    #[test]
    fn a_premise_the_output_ignores_is_left_alone() {
        let bells = Tsk::<2, 3>::grid([[-1.0, 1.0], [-2.0, 2.0]]).unwrap();
        let initial = Tsk::new(
            "flat",
            bells.inputs().clone(),
            "y",
            [-2.0, 2.0],
            vec!["plane".into()],
            vec![Linear {
                coeffs: [0.0; 2],
                constant: 0.0,
            }],
            vec![Rule {
                antecedent: [None; 2],
                consequent: 0,
                weight: 1.0,
            }],
        )
        .unwrap();
        let fit = train_for(&initial, &surface(50, false), 3).unwrap();
        assert!(
            fit.history.iter().all(|r| r.training_rmse > 0.1),
            "{:?}",
            fit.history
        );
        assert_eq!(fit.system.inputs(), initial.inputs());
    }

    /// Data so large that the least squares overflows (inputs near `1e200`: the regressor's
    /// column norms; targets near `1e308`: `Qᵀy`) is an error naming it, in one QR and
    /// block by block, not consequents silently set to zero (nor a NaN sent into the SVD,
    /// which does not return).
    #[test]
    fn overflowing_least_squares_is_an_error() {
        let normal = surface(300, false);
        let scaled = |sx: f64, sy: f64| {
            let x = normal
                .inputs()
                .iter()
                .map(|[a, b]| [a * sx, b * sx])
                .collect();
            let y = normal.targets().iter().map(|y| (y + 2.0) * sy).collect();
            Dataset::new(x, y).unwrap()
        };
        for (data, sx) in [(scaled(1e200, 1.0), 1e200), (scaled(1.0, 4e307), 1.0)] {
            let initial = Tsk::<2, 3>::grid([[-sx, sx], [-2.0 * sx, 2.0 * sx]]).unwrap();
            for dense in [usize::MAX, 100] {
                let mut sys = initial.clone();
                match fit_consequents(&mut sys, &data, dense, &mut |_, _, _| {}) {
                    Err(FuzzyError::LeastSquares { reason }) => {
                        assert!(reason.contains("overflowed"), "{reason}")
                    }
                    other => panic!("scale {sx:e}, blocks of {dense}: {other:?}"),
                }
            }
        }
        // The same data at ordinary scale fits.
        let mut sys = Tsk::<2, 3>::grid([[-1.0, 1.0], [-2.0, 2.0]]).unwrap();
        fit_consequents(&mut sys, &scaled(1.0, 1.0), 100, &mut |_, _, _| {}).unwrap();
        assert!(rmse(&sys, &scaled(1.0, 1.0)) < 0.1);
    }

    /// The premise gradient (step 3 of an epoch) against central differences of the
    /// squared error, off the symmetric start and with non-trivial consequents, so that
    /// every derivative is exercised.
    #[test]
    fn premise_gradient_matches_finite_differences() {
        let data = surface(400, false);
        let mut sys = Tsk::<2, 5>::grid([[-1.0, 1.0], [-2.0, 2.0]]).unwrap();
        let n = premise_vector(&sys).len();
        let jitter: Vec<f64> = (0..n)
            .map(|k| 0.01 * ((k * 37 % 11) as f64 - 5.0))
            .collect();
        apply_premise_step(&mut sys, &jitter).unwrap();
        sys.update_consequents(|k, c| {
            c.coeffs = [0.1 * (k % 3) as f64, -0.2];
            c.constant = 0.05 * k as f64;
        })
        .unwrap();
        let g = premise_gradient(&sys, &data);
        let h = 1e-6;
        for k in 0..n {
            let mut d = vec![0.0; n];
            d[k] = h;
            let mut plus = sys.clone();
            apply_premise_step(&mut plus, &d).unwrap();
            d[k] = -h;
            let mut minus = sys.clone();
            apply_premise_step(&mut minus, &d).unwrap();
            let fd =
                (sum_squared_error(&plus, &data) - sum_squared_error(&minus, &data)) / (2.0 * h);
            assert!(
                (g[k] - fd).abs() < 1e-5 * (1.0 + fd.abs()),
                "param {k}: {} vs {fd}",
                g[k]
            );
        }
    }

    /// A premise step rebuilds the compiled evaluator: afterwards the packed evaluation
    /// equals the rule-by-rule one, value and gradient.
    #[test]
    fn a_premise_step_rebuilds_the_compiled_evaluator() {
        let mut sys = Tsk::<2, 5>::grid([[-1.0, 1.0], [-2.0, 2.0]]).unwrap();
        // Distinct consequents, so that moving the premises moves the output.
        sys.update_consequents(|k, c| {
            c.coeffs = [(k as f64 * 0.7).sin(), (k as f64 * 1.3).cos()];
            c.constant = k as f64 / 10.0 - 1.0;
        })
        .unwrap();
        let before = sys.eval(&[0.3, -0.7]);
        let n = premise_vector(&sys).len();
        apply_premise_step(&mut sys, &vec![0.01; n]).unwrap();
        assert_ne!(sys.eval(&[0.3, -0.7]), before, "the step moved nothing");
        for x in [[0.3, -0.7], [-1.2, 2.2], [0.05, 0.0], [1e200, -1e200]] {
            let (y, g) = sys.eval_with_gradient(&x);
            let (yr, gr) = sys.eval_rule_by_rule(&x);
            let scale = yr.abs().max(1.0);
            assert!((sys.eval(&x) - yr).abs() <= 1e-12 * scale, "at {x:?}");
            assert!((y - yr).abs() <= 1e-12 * scale, "at {x:?}");
            for k in 0..2 {
                assert!((g[k] - gr[k]).abs() <= 1e-12 * gr[k].abs().max(scale));
            }
        }
    }
}
