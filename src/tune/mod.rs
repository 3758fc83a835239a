//! Robust tuning of the base-damping controllers (feature `tune`): for each controller
//! family, the gains that damp the base most across a set of scenarios (seeds, sea
//! states, model mismatch: a study's scenario space), within budgets on the tracking and
//! the torque, found by Nelder–Mead (argmin) on the logarithm of the gains; and the Pareto
//! frontier between base damping and tracking cost of each family, from the points
//! evaluated.
//!
//! The objective ([`Objective`]) runs a [`StepStudy`](crate::study::StepStudy)'s
//! experiment with the candidate gains on every scenario of the tuning set and pools the
//! runs: the mean over the scenarios and base DOF of the base rms over the undamped run's
//! in the same scenario (same seed, so the same sea: common random numbers make the
//! objective a deterministic function of the gains), plus exact penalties for the
//! budgets ([`Budgets`]) and a barrier for divergence. `docs/studies.md` (Tuning) gives
//! the reasons and the measured comparison with a grid search.

mod error;
mod frontier;
mod objective;
mod search;
mod tunable;

pub use error::TuneError;
pub use frontier::{frontier_csv, frontier_svg, pareto};
pub use objective::{BARRIER, Budgets, Evaluation, Objective, PENALTY, Scenarios};
pub use search::{TuneOptions, Tuned, grid, tune};
pub use tunable::{EI_TOLERANCE, Gain, ShaperType, Tunable, TunableKind};
