//! Running a study's shard on a rayon pool, its records kept in run order.

use super::space::RESERVED;
use super::{Experiment, Outcome, ScenarioSpace, Shard, StudyError};
use rayon::prelude::*;
use std::fmt::Write as _;

/// What a study may take; one over a limit is refused before any run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// The most bytes the shard's results may keep in memory (records and their CSV).
    pub memory_bytes: f64,
    /// The most plant (integration) steps one run may take.
    pub plant_steps_per_run: f64,
}

impl Default for Limits {
    /// 1 GiB of results, 10⁹ plant steps per run.
    fn default() -> Self {
        Self {
            memory_bytes: (1u64 << 30) as f64,
            plant_steps_per_run: 1e9,
        }
    }
}

impl Limits {
    /// Check both limits: positive, not NaN (`+∞` for none).
    pub fn validate(&self) -> Result<(), crate::error::ParameterError> {
        crate::error::check::positive_or_infinite("Limits::memory_bytes", self.memory_bytes)?;
        crate::error::check::positive_or_infinite(
            "Limits::plant_steps_per_run",
            self.plant_steps_per_run,
        )?;
        Ok(())
    }
}

/// How a study is run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StudyOptions {
    /// Worker threads; 0 for rayon's default (one per core). The results do not depend on
    /// it.
    pub threads: usize,
    /// The shard of the runs to do.
    pub shard: Shard,
    /// The limits checked before any run.
    pub limits: Limits,
}

/// One run's record.
#[derive(Debug, Clone, PartialEq)]
struct Record {
    run: usize,
    outcome: Outcome,
}

/// The runs of a shard, in run order.
#[derive(Debug, Clone)]
pub struct Results<'a> {
    space: &'a ScenarioSpace,
    metrics: Vec<String>,
    records: Vec<Record>,
}

/// Bytes a run's result takes in memory: its record, its metrics and its CSV row (about 24
/// bytes a field).
fn bytes_per_run(space: &ScenarioSpace, metrics: usize) -> f64 {
    let fields = RESERVED.len() + space.axes().len() + metrics;
    (std::mem::size_of::<Record>() + 8 * metrics + 24 * fields) as f64
}

/// Run the runs of `options.shard` of `space` with `experiment` on `options.threads`
/// threads, calling `progress` after each run (from the worker threads). Refused before any
/// run: an axis the experiment does not know, results above
/// [`Limits::memory_bytes`], a run above [`Limits::plant_steps_per_run`]. A run's error
/// stops the study; of several, the one of the lowest run index is returned (so that the
/// error too does not depend on the thread count).
pub fn run_study<'a, E: Experiment + ?Sized>(
    space: &'a ScenarioSpace,
    experiment: &E,
    options: &StudyOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<Results<'a>, StudyError> {
    experiment.check_space(space)?;
    let metrics = experiment.metrics();
    for m in &metrics {
        if space.axis(m).is_some() || RESERVED.contains(&m.as_str()) {
            return Err(StudyError::Axis {
                axis: m.clone(),
                reason: "an axis has the name of a metric".into(),
            });
        }
    }
    let range = options.shard.range(space.runs());
    let limits = &options.limits;
    let bytes = range.len() as f64 * bytes_per_run(space, metrics.len());
    limits.validate()?;
    if bytes > limits.memory_bytes {
        return Err(StudyError::TooLarge {
            runs: range.len(),
            bytes,
            limit: limits.memory_bytes,
        });
    }
    // The steps depend on the grid point only: each point's first run of the shard.
    let mut last_point = None;
    for run in range.clone() {
        let s = space.scenario(run);
        if last_point == Some(s.point) {
            continue;
        }
        last_point = Some(s.point);
        let steps = experiment.plant_steps(&s)?;
        if steps.is_nan() || steps > limits.plant_steps_per_run {
            return Err(StudyError::RunTooLong {
                run,
                steps,
                limit: limits.plant_steps_per_run,
            });
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.threads)
        .build()
        .map_err(|e| StudyError::ThreadPool(e.to_string()))?;
    let done: Vec<Result<Record, StudyError>> = pool.install(|| {
        range
            .into_par_iter()
            .map(|run| {
                let outcome = experiment
                    .run(&space.scenario(run))
                    .map_err(|e| StudyError::Run {
                        run,
                        source: Box::new(e),
                    });
                progress();
                Ok(Record {
                    run,
                    outcome: outcome?,
                })
            })
            .collect()
    });
    let records = done.into_iter().collect::<Result<Vec<_>, _>>()?;
    Ok(Results {
        space,
        metrics,
        records,
    })
}

impl Results<'_> {
    /// The metrics' column names.
    pub fn metrics(&self) -> &[String] {
        &self.metrics
    }

    /// How many runs.
    pub fn len(&self) -> usize {
        self.records.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.records.is_empty()
    }

    /// The runs, `(run index, outcome)`, in run order.
    pub fn outcomes(&self) -> impl Iterator<Item = (usize, &Outcome)> {
        self.records.iter().map(|r| (r.run, &r.outcome))
    }

    /// The runs that diverged.
    pub fn diverged(&self) -> usize {
        self.records
            .iter()
            .filter(|r| matches!(r.outcome, Outcome::Diverged { .. }))
            .count()
    }

    /// The per-run CSV: `run, seed`, each axis's level, `status` (`completed` or
    /// `diverged`), `diverged_at (s)`, then the metrics (empty fields where there is no
    /// value); numbers in Rust's shortest round-trip form, so that the file reads back to
    /// the same bits.
    pub fn csv(&self) -> String {
        let mut s = String::new();
        let _ = write!(s, "{},{}", RESERVED[0], RESERVED[1]);
        for a in self.space.axes() {
            let _ = write!(s, ",{}", a.name);
        }
        let _ = write!(s, ",{},{}", RESERVED[2], RESERVED[3]);
        for m in &self.metrics {
            let _ = write!(s, ",{m}");
        }
        s.push('\n');
        for r in &self.records {
            let scenario = self.space.scenario(r.run);
            let _ = write!(s, "{},{}", r.run, scenario.seed);
            for f in scenario.fields() {
                let _ = write!(s, ",{f}");
            }
            match &r.outcome {
                Outcome::Completed(values) => {
                    s.push_str(",completed,");
                    for v in values {
                        // A metric without a value (or not defined, NaN) is an empty field.
                        match v {
                            Some(v) if !v.is_nan() => {
                                let _ = write!(s, ",{v}");
                            }
                            _ => s.push(','),
                        }
                    }
                }
                Outcome::Diverged { time } => {
                    let _ = write!(s, ",diverged,{time}");
                    s.push_str(&",".repeat(self.metrics.len()));
                }
            }
            s.push('\n');
        }
        s
    }
}
