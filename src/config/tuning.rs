//! The file's `[tune]` table: which controller families `design` tunes, over which seeds,
//! within which budgets.

use super::ConfigError;
use super::build::Lines;
use super::schema::Tune;
use crate::tune::{Budgets, TunableKind, TuneOptions};

/// What `design` tunes and how: every key of `[tune]` is optional.
#[derive(Debug, Clone, PartialEq)]
pub struct Tuning {
    /// The families (`families`: "stabilizer", "addon", "lqr"; default all three).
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
            families: vec![
                TunableKind::Stabilizer,
                TunableKind::AddOn,
                TunableKind::Lqr,
            ],
            seeds: 2,
            base_seed: 1001,
            budgets: Budgets::default(),
            options: TuneOptions::default(),
        }
    }
}

/// `[tune]` checked, each value with its key and line.
pub(super) fn settings(tune: Option<&Tune>, l: &Lines<'_>) -> Result<Tuning, ConfigError> {
    let mut out = Tuning::default();
    let Some(t) = tune else {
        return Ok(out);
    };
    if let Some(f) = &t.families {
        let mut families = Vec::new();
        for name in f.get_ref() {
            let kind = match name.as_str() {
                "stabilizer" => TunableKind::Stabilizer,
                "addon" => TunableKind::AddOn,
                "lqr" => TunableKind::Lqr,
                other => {
                    return Err(l.invalid(
                        "tune.families",
                        f,
                        format!("'{other}' is not one of stabilizer, addon, lqr"),
                    ));
                }
            };
            if families.contains(&kind) {
                return Err(l.invalid("tune.families", f, format!("'{name}' is repeated")));
            }
            families.push(kind);
        }
        if families.is_empty() {
            return Err(l.invalid("tune.families", f, "at least one family"));
        }
        out.families = families;
    }
    if let Some(v) = &t.seeds {
        out.seeds = l.whole("tune.seeds", v, 1)?;
    }
    if let Some(v) = &t.base_seed {
        out.base_seed = l.whole("tune.base_seed", v, 0)? as u64;
    }
    if let Some(v) = &t.joint_error_budget {
        out.budgets.joint_error = l.positive("tune.joint_error_budget", v)?;
    }
    if let Some(v) = &t.tip_error_budget {
        out.budgets.tip_error = l.positive("tune.tip_error_budget", v)?;
    }
    if let Some(v) = &t.peak_torque_budget {
        out.budgets.peak_torque = l.positive("tune.peak_torque_budget", v)?;
    }
    if let Some(v) = &t.start_points {
        out.options.start_points = l.whole("tune.start_points", v, 2)?;
    }
    if let Some(v) = &t.max_iterations {
        out.options.max_iterations = l.whole("tune.max_iterations", v, 0)? as u64;
    }
    Ok(out)
}
