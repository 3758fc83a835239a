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
use crate::error::check;
use crate::integrate::Flow;
use nalgebra::{DMatrix, DVector};
use std::borrow::Cow;
use std::io::BufRead;

/// Input–output training patterns, with the column names of the CSV they came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset<const I: usize> {
    inputs: Vec<[f64; I]>,
    targets: Vec<f64>,
    names: Option<Vec<String>>,
}

/// Rows between two calls of [`EpochObserver::progress`]: often enough that an observer can
/// report on a timer (a large system takes a long time a row), seldom enough to cost
/// nothing next to a row's work.
pub const PROGRESS_ROWS: usize = 1 << 10;

impl<const I: usize> Dataset<I> {
    /// Patterns from inputs and targets of equal length, all finite.
    pub fn new(inputs: Vec<[f64; I]>, targets: Vec<f64>) -> Result<Self, FuzzyError> {
        if inputs.len() != targets.len() {
            return Err(FuzzyError::LengthMismatch {
                inputs: inputs.len(),
                targets: targets.len(),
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
        Ok(Self {
            inputs,
            targets,
            names: None,
        })
    }

    /// Rows `x₁,…,x_I,y` of comma- (or whitespace-) separated numbers, with an optional
    /// header line of column names. Fields may be quoted as RFC 4180 has it (`"x 1","y"`,
    /// `""` for a quote inside quotes), on one line. Errors name the line: ragged rows,
    /// empty fields (`1,,3`, the column named), non-numbers, NaN or infinities, bytes that
    /// are not UTF-8, an unclosed quote.
    pub fn from_csv(text: &str) -> Result<Self, FuzzyError> {
        Self::from_reader(text.as_bytes())
    }

    /// [`from_csv`](Self::from_csv) line by line from a reader, holding only the parsed
    /// samples (`8 (I + 1)` bytes a row) and one line: for files larger than memory would
    /// hold as text. A leading UTF-8 byte-order mark is skipped; a first line that is not
    /// numeric is the header, and must name `I + 1` columns.
    pub fn from_reader(mut reader: impl BufRead) -> Result<Self, FuzzyError> {
        let (mut inputs, mut targets) = (Vec::new(), Vec::new());
        let mut names = None;
        let mut buf = Vec::new();
        for row in 1.. {
            let Some(t) = next_line(&mut reader, &mut buf, row)? else {
                break;
            };
            if t.is_empty() {
                continue;
            }
            let bad = |reason: String| FuzzyError::Data { row, reason };
            let mut x = [0.0; I];
            let mut y = 0.0;
            let mut count = 0;
            let mut numeric = true;
            for field in Fields::new(t) {
                let Ok(v) = field.map_err(|e| e.at(row))?.parse::<f64>() else {
                    numeric = false;
                    break;
                };
                if count < I {
                    x[count] = v;
                } else if count == I {
                    y = v;
                }
                count += 1;
            }
            if !numeric {
                if row == 1 {
                    let header = Fields::new(t)
                        .map(|f| f.map(|f| f.into_owned()).map_err(|e| e.at(row)))
                        .collect::<Result<Vec<String>, _>>()?;
                    if header.len() != I + 1 {
                        return Err(bad(format!(
                            "a header of {} names; expected {} ({I} inputs and 1 output)",
                            header.len(),
                            I + 1
                        )));
                    }
                    names = Some(header);
                    continue;
                }
                return Err(bad(format!("'{}' is not a row of numbers", clip(t))));
            }
            if count != I + 1 {
                return Err(bad(format!(
                    "{count} columns; expected {I} inputs and 1 output"
                )));
            }
            if !(y.is_finite() && x.iter().all(|v| v.is_finite())) {
                return Err(bad("NaN or infinite value".into()));
            }
            inputs.push(x);
            targets.push(y);
        }
        // Growth by doubling leaves up to half the capacity unused.
        inputs.shrink_to_fit();
        targets.shrink_to_fit();
        Ok(Self {
            names,
            ..Self::new(inputs, targets)?
        })
    }

    /// The header's column names (`I` inputs, then the output), if the CSV had one.
    #[must_use]
    pub fn names(&self) -> Option<&[String]> {
        self.names.as_deref()
    }

    /// Number of patterns.
    #[must_use]
    pub fn len(&self) -> usize {
        self.targets.len()
    }

    /// Whether there are none.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.targets.is_empty()
    }

    /// The input rows.
    #[must_use]
    pub fn inputs(&self) -> &[[f64; I]] {
        &self.inputs
    }

    /// The targets.
    #[must_use]
    pub fn targets(&self) -> &[f64] {
        &self.targets
    }

    /// The range `[min, max]` of each input.
    #[must_use]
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

/// The columns of a CSV's first row of numbers (a header line before it is skipped), as
/// [`Dataset::from_reader`] splits it: what its `I + 1` must be. `None` when no line is
/// all numbers. Errors as [`Dataset::from_reader`]'s for the lines read (an empty field,
/// bytes that are not UTF-8, an unclosed quote).
pub fn csv_columns(mut reader: impl BufRead) -> Result<Option<usize>, FuzzyError> {
    let mut buf = Vec::new();
    for row in 1.. {
        let Some(t) = next_line(&mut reader, &mut buf, row)? else {
            break;
        };
        let mut count = 0;
        let mut numeric = !t.is_empty();
        for field in Fields::new(t) {
            if field.map_err(|e| e.at(row))?.parse::<f64>().is_err() {
                numeric = false;
                break;
            }
            count += 1;
        }
        if numeric {
            return Ok(Some(count));
        }
    }
    Ok(None)
}

/// Line `row` of `reader` into `buf`, as text without the byte-order mark (on line 1) and
/// surrounding whitespace; `None` at the end.
fn next_line<'b>(
    reader: &mut impl BufRead,
    buf: &'b mut Vec<u8>,
    row: usize,
) -> Result<Option<&'b str>, FuzzyError> {
    buf.clear();
    let read = reader
        .read_until(b'\n', buf)
        .map_err(|e| FuzzyError::Data {
            row,
            reason: format!("read error: {e}"),
        })?;
    if read == 0 {
        return Ok(None);
    }
    let line = std::str::from_utf8(buf).map_err(|e| FuzzyError::Data {
        row,
        reason: format!("byte {} of the line is not UTF-8", e.valid_up_to() + 1),
    })?;
    let line = if row == 1 {
        line.strip_prefix('\u{feff}').unwrap_or(line)
    } else {
        line
    };
    Ok(Some(line.trim()))
}

/// What is wrong with a field of a CSV line (its 1-based column).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum FieldError {
    /// Nothing between two commas, before the first or after the last, or `""`.
    Empty(usize),
    /// A quote that is not closed on the line.
    Unclosed(usize),
    /// Text right after a closing quote (`"a"b`).
    AfterQuote(usize),
}

impl FieldError {
    fn at(self, row: usize) -> FuzzyError {
        match self {
            Self::Empty(column) => FuzzyError::EmptyField { row, column },
            Self::Unclosed(column) => FuzzyError::Data {
                row,
                reason: format!("column {column}: a quote is not closed on the line"),
            },
            Self::AfterQuote(column) => FuzzyError::Data {
                row,
                reason: format!("column {column}: text after the closing quote"),
            },
        }
    }
}

/// A CSV line's fields (the line trimmed): separated by a comma (with any whitespace
/// around it) or by whitespace alone; a field may be quoted (RFC 4180: `""` inside the
/// quotes is one quote; commas and spaces inside are text). Borrowed from the line unless
/// it holds an escaped quote, so that rows of numbers are split without allocating.
struct Fields<'a> {
    rest: &'a str,
    column: usize,
    /// A comma was the last separator: a field must follow.
    after_comma: bool,
    done: bool,
}

impl<'a> Fields<'a> {
    fn new(line: &'a str) -> Self {
        Self {
            rest: line,
            column: 0,
            after_comma: false,
            done: false,
        }
    }

    /// The field at the start of `s` (not empty, not starting with a comma or space) and
    /// what follows it.
    fn split(&self, s: &'a str) -> Result<(Cow<'a, str>, &'a str), FieldError> {
        let Some(quoted) = s.strip_prefix('"') else {
            let end = s
                .find(|c: char| c == ',' || c.is_whitespace())
                .unwrap_or(s.len());
            return Ok((Cow::Borrowed(&s[..end]), &s[end..]));
        };
        let mut owned: Option<String> = None;
        let mut from = 0;
        loop {
            let k = from
                + quoted[from..]
                    .find('"')
                    .ok_or(FieldError::Unclosed(self.column))?;
            if quoted[k + 1..].starts_with('"') {
                owned
                    .get_or_insert_with(String::new)
                    .push_str(&quoted[from..=k]);
                from = k + 2;
                continue;
            }
            let field = match owned {
                None => Cow::Borrowed(&quoted[..k]),
                Some(mut o) => {
                    o.push_str(&quoted[from..k]);
                    Cow::Owned(o)
                }
            };
            let rest = &quoted[k + 1..];
            if rest.starts_with(|c: char| c != ',' && !c.is_whitespace()) {
                return Err(FieldError::AfterQuote(self.column));
            }
            return Ok((field, rest));
        }
    }
}

impl<'a> Iterator for Fields<'a> {
    type Item = Result<Cow<'a, str>, FieldError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let s = self.rest.trim_start();
        let empty = s.is_empty() || s.starts_with(',');
        if empty && !(self.after_comma || s.starts_with(',')) {
            // The end of the line after a field.
            self.done = true;
            return None;
        }
        self.column += 1;
        // An error ends the line.
        self.done = true;
        if empty {
            return Some(Err(FieldError::Empty(self.column)));
        }
        let (field, rest) = match self.split(s) {
            Ok(split) => split,
            Err(e) => return Some(Err(e)),
        };
        if field.is_empty() {
            return Some(Err(FieldError::Empty(self.column)));
        }
        let rest = rest.trim_start();
        match rest.strip_prefix(',') {
            Some(r) => (self.rest, self.after_comma) = (r, true),
            None => (self.rest, self.after_comma) = (rest, false),
        }
        self.done = false;
        Some(Ok(field))
    }
}

/// At most 80 characters of `s` (a message quoting a line of unknown length).
fn clip(s: &str) -> String {
    match s.char_indices().nth(80) {
        Some((k, _)) => format!("{}...", &s[..k]),
        None => s.to_string(),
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
    /// The most memory training may hold, in bytes ([`training_bytes`]; default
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

/// One of the passes over the training data an epoch makes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pass {
    /// Building the least-squares problem of the consequents.
    LeastSquares,
    /// The training (and checking) error.
    Error,
    /// The premise gradient.
    Gradient,
}

/// Where a long epoch is, for [`EpochObserver::progress`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    /// 1-based epoch.
    pub epoch: usize,
    /// The pass over the data.
    pub pass: Pass,
    /// Rows of the pass done.
    pub done: usize,
    /// Rows of the pass in all.
    pub total: usize,
}

/// Looks at each epoch; may stop the run.
pub trait EpochObserver {
    /// Called after every epoch.
    fn observe(&mut self, report: &EpochReport) -> Flow;

    /// Called within an epoch every [`PROGRESS_ROWS`] rows of a pass (not for passes over
    /// fewer rows); does nothing unless implemented. Often: an observer that prints should
    /// limit itself by time.
    fn progress(&mut self, _progress: &Progress) {}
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

/// A callback `(pass, rows done, rows in all)` every [`PROGRESS_ROWS`] rows.
type Tick<'a> = dyn FnMut(Pass, usize, usize) + 'a;

/// Call `tick` after row `k` (0-based) when a multiple of [`PROGRESS_ROWS`] rows is done.
#[inline]
fn maybe_tick(tick: &mut Tick<'_>, pass: Pass, k: usize, total: usize) {
    if (k + 1).is_multiple_of(PROGRESS_ROWS) {
        tick(pass, k + 1, total);
    }
}

/// The root-mean-square error of a system on a data set.
#[must_use]
pub fn rmse<const I: usize, const M: usize>(sys: &Tsk<I, M>, data: &Dataset<I>) -> f64 {
    rmse_with(sys, data, &mut |_, _, _| {})
}

fn rmse_with<const I: usize, const M: usize>(
    sys: &Tsk<I, M>,
    data: &Dataset<I>,
    tick: &mut Tick<'_>,
) -> f64 {
    (sum_squared_error_with(sys, data, tick) / data.len() as f64).sqrt()
}

/// `Σ (y − ŷ)²` over the data set.
#[must_use]
pub fn sum_squared_error<const I: usize, const M: usize>(
    sys: &Tsk<I, M>,
    data: &Dataset<I>,
) -> f64 {
    sum_squared_error_with(sys, data, &mut |_, _, _| {})
}

fn sum_squared_error_with<const I: usize, const M: usize>(
    sys: &Tsk<I, M>,
    data: &Dataset<I>,
    tick: &mut Tick<'_>,
) -> f64 {
    let total = data.len();
    data.inputs
        .iter()
        .zip(&data.targets)
        .enumerate()
        .map(|(k, (x, y))| {
            maybe_tick(tick, Pass::Error, k, total);
            (y - sys.eval(x)).powi(2)
        })
        .sum()
}

/// The bytes [`train`] holds at its peak to train `initial` on `rows` patterns, beyond the
/// data sets and `initial` itself: the consequents' least squares, as [`train`] builds it
/// for `p = rules · (I + 1)` parameters (a data set of up to `max(4096, 2 (p + 1))` rows
/// as one regressor of `rows · p` numbers, with its QR, `Q`, `Qᵀ` and the rank-deficient
/// fallback's SVD factors; a larger one block by block, the triangular factor `(p + 1)²`
/// and a block, with the QR's copy and the final SVD's factors), and the system's
/// working copies. An estimate from above of what the allocations add up to (the
/// allocator's own overhead aside); saturates at `u64::MAX`.
///
/// ```
/// use basedamp::fuzzy::Tsk;
/// use basedamp::fuzzy::anfis::training_bytes;
/// // 9 rules of 3 parameters on 1000 rows: well under a megabyte.
/// let sys = Tsk::<2, 3>::grid([[-1.0, 1.0], [-2.0, 2.0]]).unwrap();
/// assert!(training_bytes(&sys, 1000) < 1 << 20);
/// ```
#[must_use]
pub fn training_bytes<const I: usize, const M: usize>(initial: &Tsk<I, M>, rows: usize) -> u64 {
    let p = initial.consequents().len() as u128 * (I as u128 + 1);
    let n = rows as u128;
    let numbers = if rows <= dense_rows(p.try_into().unwrap_or(usize::MAX)) {
        // `A`, its QR (a copy), `Q` and `Qᵀ` while `Qᵀy` is formed, then `R`; or `A`, the
        // QR and `R` with the SVD's bidiagonal copy and its factors.
        (4 * n * p + 2 * p * p).max(3 * n * p + 2 * p * p + p * p)
    } else {
        let q = p + 1;
        let block = dense_rows(p.try_into().unwrap_or(usize::MAX)) as u128;
        // `[R | z]` over a block, its copy for the QR and the new `R`; at the end the
        // stack, `R`'s copy, and the SVD's copy and two factors.
        (2 * (q + block) * q + q * q).max((q + block) * q + 4 * q * q)
    };
    // The system, the best one so far and its replacement; the regressor row, the
    // gradient and the step.
    // A rule, its consequent, its label's `String` and the evaluator's layouts of it.
    let per_rule = size_of::<super::Rule<I>>() + 2 * size_of::<super::Linear<I>>() + 64;
    let labels: usize = initial.consequent_labels().iter().map(String::len).sum();
    let system = initial.rules().len() as u128 * per_rule as u128 + labels as u128;
    let vectors = (p + 2 * premise_vector(initial).len() as u128) * 8;
    let bytes = 8 * (numbers + 3 * p) + 3 * system + vectors;
    bytes.try_into().unwrap_or(u64::MAX)
}

/// Up to how many rows the consequents' least squares is one QR of the whole regressor
/// (as it always was for the data sets of the experiments); beyond, it goes block by block.
fn dense_rows(n_params: usize) -> usize {
    4096.max(2 * (n_params + 1))
}

/// Row `x`'s regressor `[w̄_r x, w̄_r]` (normalized firing strengths times the inputs and
/// 1, at each rule's consequent) added into `row` (zero where no rule fires).
fn regressor_row<const I: usize, const M: usize>(sys: &Tsk<I, M>, x: &[f64; I], row: &mut [f64]) {
    let mu = sys.memberships(x);
    let sw: f64 = sys.rules().iter().map(|r| sys.firing(r, &mu)).sum();
    if sw <= 0.0 {
        return;
    }
    for rule in sys.rules() {
        let wn = sys.firing(rule, &mu) / sw;
        let base = rule.consequent * (I + 1);
        for i in 0..I {
            row[base + i] += wn * x[i];
        }
        row[base + I] += wn;
    }
}

/// Least-squares consequents for the current premise (a non-finite solution component,
/// which only a degenerate data set gives, is set to 0). Up to `dense` rows, one QR of the
/// whole regressor; beyond, the QR is updated block by block of `dense` rows, keeping only
/// the triangular factor of `[A | y]` (the same solution to rounding, in memory of the
/// parameter count squared rather than the data set's size).
fn fit_consequents<const I: usize, const M: usize>(
    sys: &mut Tsk<I, M>,
    data: &Dataset<I>,
    dense: usize,
    tick: &mut Tick<'_>,
) -> Result<(), FuzzyError> {
    let cols = sys.consequents().len() * (I + 1);
    let total = data.len();
    let mut row = vec![0.0; cols];
    let theta = if total <= dense {
        let mut a = DMatrix::<f64>::zeros(total, cols);
        for (k, x) in data.inputs.iter().enumerate() {
            row.fill(0.0);
            regressor_row(sys, x, &mut row);
            for (j, v) in row.iter().enumerate() {
                a[(k, j)] = *v;
            }
            maybe_tick(tick, Pass::LeastSquares, k, total);
        }
        let y = DVector::from_column_slice(&data.targets);
        least_squares(a, &y)?
    } else {
        // `[R | z]`, (cols + 1) rows, on top of the next block's `[A_b | y_b]`.
        let mut stack = DMatrix::<f64>::zeros(cols + 1 + dense, cols + 1);
        let mut filled = 0;
        let mut factored = false;
        let rows = data.inputs.iter().zip(&data.targets).enumerate();
        for (k, (x, y)) in rows {
            row.fill(0.0);
            regressor_row(sys, x, &mut row);
            let r = cols + 1 + filled;
            for (j, v) in row.iter().enumerate() {
                stack[(r, j)] = *v;
            }
            stack[(r, cols)] = *y;
            filled += 1;
            if filled == dense || k + 1 == total {
                let used = cols + 1 + filled;
                let top = if factored { 0 } else { cols + 1 };
                let part = stack.rows(top, used - top).clone_owned();
                let r = part.qr().r();
                stack.fill(0.0);
                let n = r.nrows();
                stack.view_mut((0, 0), (n, cols + 1)).copy_from(&r);
                (filled, factored) = (0, true);
            }
            maybe_tick(tick, Pass::LeastSquares, k, total);
        }
        let r = stack.view((0, 0), (cols, cols)).clone_owned();
        let z = stack.view((0, cols), (cols, 1)).clone_owned();
        triangular_least_squares(r, &z)?
    };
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
fn least_squares(a: DMatrix<f64>, y: &DVector<f64>) -> Result<DVector<f64>, FuzzyError> {
    let qr = a.clone().qr();
    let r = qr.r();
    finite_factor(r.as_slice())?;
    let diag = r.diagonal().map(f64::abs);
    if diag.min() > 1e-10 * diag.max() {
        let qty = qr.q().transpose() * y;
        finite_factor(qty.as_slice())?;
        if let Some(theta) = r.solve_upper_triangular(&qty) {
            return Ok(theta);
        }
    }
    truncated_svd_solve(a, y)
}

/// `Ok` if the factors of the consequents' least squares are finite: the regressor is
/// bounded by the inputs, but its column norms overflow for data near `1e154` and beyond,
/// and a NaN would send the SVD below into an endless iteration.
fn finite_factor(factor: &[f64]) -> Result<(), FuzzyError> {
    if factor.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(FuzzyError::LeastSquares {
            reason: "it overflowed: inputs or targets too large (scale the data)",
        })
    }
}

/// The minimum-norm least-squares solution, singular values below `1e-12` of the largest
/// dropped; an error if the SVD does not converge.
fn truncated_svd_solve(a: DMatrix<f64>, y: &DVector<f64>) -> Result<DVector<f64>, FuzzyError> {
    let n = a.ncols();
    // Bounded: nalgebra's own default iterates until convergence.
    let max_iterations = 100 * (a.nrows() + n).max(1);
    let svd =
        a.try_svd(true, true, f64::EPSILON, max_iterations)
            .ok_or(FuzzyError::LeastSquares {
                reason: "its SVD did not converge",
            })?;
    let tol = 1e-12 * svd.singular_values.max();
    Ok(svd.solve(y, tol).unwrap_or_else(|_| DVector::zeros(n)))
}

/// `argmin ‖A θ − y‖` from the triangular factor `R` of `A = QR` and `z = Qᵀy`
/// (`‖Aθ − y‖² = ‖Rθ − z‖² + const`): back substitution, or the truncated SVD of `R`
/// (whose singular values are `A`'s) when it is rank deficient.
fn triangular_least_squares(r: DMatrix<f64>, z: &DMatrix<f64>) -> Result<DVector<f64>, FuzzyError> {
    finite_factor(r.as_slice())?;
    finite_factor(z.as_slice())?;
    let z = DVector::from_column_slice(z.as_slice());
    let diag = r.diagonal().map(f64::abs);
    if diag.min() > 1e-10 * diag.max()
        && let Some(theta) = r.solve_upper_triangular(&z)
    {
        return Ok(theta);
    }
    truncated_svd_solve(r, &z)
}

/// The trainable premise parameters, input by input, function by function.
#[must_use]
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
/// function valid (a bell's slope stays at least `1e-6`, a width never reaches zero).
/// Errors, changing nothing, when `delta` is not that long or not finite.
pub fn apply_premise_step<const I: usize, const M: usize>(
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
#[must_use]
pub fn premise_gradient<const I: usize, const M: usize>(
    sys: &Tsk<I, M>,
    data: &Dataset<I>,
) -> Vec<f64> {
    premise_gradient_with(sys, data, &mut |_, _, _| {})
}

fn premise_gradient_with<const I: usize, const M: usize>(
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
    for (k, (x, y)) in data.inputs.iter().zip(&data.targets).enumerate() {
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
                .inputs
                .iter()
                .map(|[a, b]| [a * sx, b * sx])
                .collect();
            let y = normal.targets.iter().map(|y| (y + 2.0) * sy).collect();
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
}
