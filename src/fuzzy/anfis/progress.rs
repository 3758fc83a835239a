//! What training reports: each epoch, and progress within a long one.

use crate::integrate::Flow;

/// Rows between two calls of [`EpochObserver::progress`]: often enough that an observer can
/// report on a timer (a large system takes a long time a row), seldom enough to cost
/// nothing next to a row's work.
pub const PROGRESS_ROWS: usize = 1 << 10;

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

/// A callback `(pass, rows done, rows in all)` every [`PROGRESS_ROWS`] rows.
pub(super) type Tick<'a> = dyn FnMut(Pass, usize, usize) + 'a;

/// Call `tick` after row `k` (0-based) when a multiple of [`PROGRESS_ROWS`] rows is done.
#[inline]
pub(super) fn maybe_tick(tick: &mut Tick<'_>, pass: Pass, k: usize, total: usize) {
    if (k + 1).is_multiple_of(PROGRESS_ROWS) {
        tick(pass, k + 1, total);
    }
}
