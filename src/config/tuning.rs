//! What the file's `[tune]` table sets (read with the rest in `build`): which controller
//! families `design` tunes, over which seeds, within which budgets.

use crate::tune::{Budgets, TunableKind, TuneOptions};

/// What `design` tunes and how: every key of `[tune]` is optional.
#[derive(Debug, Clone, PartialEq)]
pub struct Tuning {
    /// The families (`families`, by [`TunableKind::name`]: "stabilizer", "addon", "lqr",
    /// "shaper_zv", "shaper_zvd", "shaper_ei", "world", "rns"; default all of them, those
    /// that cannot act on the plant left out with the reason).
    pub families: Vec<TunableKind>,
    /// Seeds per grid point of the tuning set (`seeds`, default 2), over the study's axes
    /// but the controller.
    pub seeds: usize,
    /// The tuning set's base seed (`base_seed`, default 1001: other seeds than the
    /// study's default 1, so that the comparison runs on seeds the tuning did not see).
    pub base_seed: u64,
    /// The budgets (`joint_error_budget`, `tip_error_budget`, `peak_torque_budget`:
    /// ratios to the undamped run).
    pub budgets: Budgets,
    /// The search (`start_points`, `max_iterations`).
    pub options: TuneOptions,
}

impl Default for Tuning {
    fn default() -> Self {
        Self {
            families: TunableKind::ALL.to_vec(),
            seeds: 2,
            base_seed: 1001,
            budgets: Budgets::default(),
            options: TuneOptions::default(),
        }
    }
}
