//! Studies: many closed-loop runs over a scenario space, in parallel, with their metrics
//! streamed and summarized (feature `study`).
//!
//! A study is a [`ScenarioSpace`] — a grid over named parameters ([`Axis`]: sea state,
//! model mismatch, actuator and sensor imperfections, controller family and gains) times
//! Monte Carlo seeds — and an [`Experiment`] that turns one [`Scenario`] into one run's
//! metrics ([`Outcome`]). [`run_study`] runs the runs of one [`Shard`] on a rayon pool:
//! every run depends only on its index (its seed is derived from the seed index, so that
//! every controller meets the same sea), and the records are kept in index order, so the
//! per-run CSV ([`Results::csv`]) is the same bytes for any thread count, and the shards'
//! CSVs merged ([`merge_csv`]) are the whole study's. A study too large for its
//! [`Limits`] (memory, plant steps per run) is refused before any run.
//!
//! [`RunTable`] reads a per-run CSV back; [`summarize`] gives per group the mean, standard
//! deviation, percentiles and a Student-t confidence interval of the mean;
//! [`box_plot`] and [`heat_map`] draw them as SVG. [`StepStudy`] is the experiment the
//! crate ships: the step experiment on the test bed for any plant, under a sea state.
//!
//! Scripts for running shards as a Slurm job array or under GNU parallel are in
//! `docs/studies.md`.

mod error;
mod experiment;
mod first_dof;
mod plot;
mod runner;
mod space;
mod stats;
mod step;
mod table;

pub use error::StudyError;
pub use experiment::{Experiment, Outcome};
pub use plot::{box_plot, heat_map};
pub use runner::{Limits, Results, StudyOptions, run_study};
pub use space::{Axis, Levels, Scenario, ScenarioSpace, Shard};
pub use stats::{Statistics, student_t_quantile};
pub use step::{
    AXES, BaseRateSource, ControllerFamily, ControllerSpec, DAMPING_METRICS, Mismatch, PlanarPlant,
    PlanarTip, PlantFamily, SeaState, SpatialPlant, StepMetrics, StepStudy,
};
pub use table::{Group, RunTable, SummaryRow, merge_csv, summarize, summary_csv};
