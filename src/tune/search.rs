//! The searches over a family's gains: a grid, and the tuner (a coarse scan, then
//! Nelder–Mead from argmin on the logarithm of the gains).

use super::{Evaluation, Objective, Tunable, TuneError};
use crate::error::check;
use crate::study::{ControllerFamily, PlantFamily};
use argmin::core::{CostFunction, Executor, State, TerminationReason, TerminationStatus};
use argmin::solver::neldermead::NelderMead;
use std::sync::Mutex;

/// How the tuner searches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TuneOptions {
    /// Points per gain of the coarse scan the simplex starts from (at least 2: the ends of
    /// each range, log-spaced between).
    pub start_points: usize,
    /// Nelder–Mead iterations at most.
    pub max_iterations: u64,
    /// Nelder–Mead stops when the costs at the simplex's vertices have this standard
    /// deviation or less.
    pub cost_tolerance: f64,
}

impl Default for TuneOptions {
    /// A 3-point scan per gain, at most 40 iterations, a cost tolerance of 10⁻⁴ (a hundredth
    /// of a percent of base rms).
    fn default() -> Self {
        Self {
            start_points: 3,
            max_iterations: 40,
            cost_tolerance: 1e-4,
        }
    }
}

impl TuneOptions {
    /// Check every option, naming the first invalid one.
    pub fn validate(&self) -> Result<(), crate::error::ParameterError> {
        if self.start_points < 2 {
            return Err(crate::error::ParameterError {
                name: "TuneOptions::start_points",
                value: self.start_points as f64,
                expected: "at least 2 (the ends of each range)",
            });
        }
        check::non_negative("TuneOptions::cost_tolerance", self.cost_tolerance)?;
        Ok(())
    }
}

/// A tuned family: its best gains and every point the search evaluated.
#[derive(Debug, Clone)]
pub struct Tuned {
    /// The family and its ranges.
    pub tunable: Tunable,
    /// The best evaluation (the least cost among all evaluated).
    pub best: Evaluation,
    /// Every evaluation, in order (the scan's, then the simplex's).
    pub evaluations: Vec<Evaluation>,
    /// Nelder–Mead's iterations.
    pub iterations: u64,
    /// Whether Nelder–Mead met its cost tolerance (else it ran out of iterations).
    pub converged: bool,
}

impl Tuned {
    /// The tuned controller.
    pub fn family(&self) -> ControllerFamily {
        self.tunable.family(&self.best.gains)
    }

    /// The gains whose tuned value is at an end of its range (within 0.1% of the range's
    /// logarithmic width): there the range, not the objective, stopped the search (widen
    /// it, or read it as the family's limit).
    pub fn at_bounds(&self) -> Vec<&'static str> {
        self.tunable
            .gains()
            .iter()
            .zip(&self.best.gains)
            .filter(|(g, v)| {
                let (a, b) = g.log_range();
                let x = v.ln();
                (x - a).min(b - x) <= 1e-3 * (b - a)
            })
            .map(|(g, _)| g.name)
            .collect()
    }
}

/// `k` log-spaced points over `[low, high]` (the ends included; the centre for `k = 1`).
fn log_levels(low: f64, high: f64, k: usize) -> Vec<f64> {
    let (a, b) = (low.ln(), high.ln());
    if k == 1 {
        return vec![(0.5 * (a + b)).exp()];
    }
    (0..k)
        .map(|i| match i {
            0 => low,
            _ if i == k - 1 => high,
            _ => (a + (b - a) * i as f64 / (k - 1) as f64).exp(),
        })
        .collect()
}

/// The product grid of `points[i]` log-spaced levels over each gain's range, the first
/// gain varying slowest.
fn grid_points(tunable: &Tunable, points: &[usize]) -> Result<Vec<Vec<f64>>, TuneError> {
    let gains = tunable.gains();
    if points.len() != gains.len() || points.contains(&0) {
        return Err(TuneError::GridShape {
            gains: gains.len(),
            given: points.to_vec(),
        });
    }
    let levels: Vec<Vec<f64>> = gains
        .iter()
        .zip(points)
        .map(|(g, k)| log_levels(g.low, g.high, *k))
        .collect();
    let mut out = vec![Vec::new()];
    for l in &levels {
        out = out
            .into_iter()
            .flat_map(|p: Vec<f64>| {
                l.iter().map(move |v| {
                    let mut q = p.clone();
                    q.push(*v);
                    q
                })
            })
            .collect();
    }
    Ok(out)
}

/// The objective at every point of a product grid of `points[i]` log-spaced levels per
/// gain (the first varying slowest). Errors: a shape that does not match the family's
/// gains, an evaluation's error.
pub fn grid<F: PlantFamily<N, P>, const N: usize, const P: usize>(
    objective: &Objective<'_, F, N, P>,
    tunable: &Tunable,
    points: &[usize],
) -> Result<Vec<Evaluation>, TuneError>
where
    F::Plant: Sync,
{
    grid_points(tunable, points)?
        .iter()
        .map(|g| objective.evaluate(tunable.family(g), g))
        .collect()
}

/// The cost Nelder–Mead sees: at log-gains `x` clamped into the box, plus the distance
/// outside it (so that the simplex is drawn back in), every evaluation recorded.
struct LogProblem<'o, 'a, F: PlantFamily<N, P>, const N: usize, const P: usize> {
    objective: &'o Objective<'a, F, N, P>,
    tunable: &'o Tunable,
    log: &'o Mutex<Vec<Evaluation>>,
    failure: &'o Mutex<Option<TuneError>>,
}

impl<F: PlantFamily<N, P>, const N: usize, const P: usize> CostFunction
    for LogProblem<'_, '_, F, N, P>
where
    F::Plant: Sync,
{
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        let mut outside = 0.0;
        let gains: Vec<f64> = x
            .iter()
            .zip(self.tunable.gains())
            .map(|(v, g)| {
                let (a, b) = g.log_range();
                let c = v.clamp(a, b);
                outside += (v - c).abs();
                if c == a {
                    g.low
                } else if c == b {
                    g.high
                } else {
                    c.exp()
                }
            })
            .collect();
        match self.objective.evaluate(self.tunable.family(&gains), &gains) {
            Ok(e) => {
                let cost = e.cost + outside;
                lock(self.log).push(e);
                Ok(cost)
            }
            Err(e) => {
                let text = e.to_string();
                *lock(self.failure) = Some(e);
                Err(argmin::core::Error::msg(text))
            }
        }
    }
}

/// A lock that a panicked holder cannot poison for us (the data are plain records).
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Tune `tunable` on `objective`: a coarse scan of `options.start_points` log-spaced
/// levels per gain, then Nelder–Mead on the gains' logarithm from the scan's best point
/// (a simplex one scan step wide, into the box). The best of all evaluated points is the
/// result. Errors: invalid options, an evaluation's error, the optimizer's.
pub fn tune<F: PlantFamily<N, P>, const N: usize, const P: usize>(
    objective: &Objective<'_, F, N, P>,
    tunable: &Tunable,
    options: &TuneOptions,
) -> Result<Tuned, TuneError>
where
    F::Plant: Sync,
{
    options.validate()?;
    let d = tunable.gains().len();
    let scan = grid(objective, tunable, &vec![options.start_points; d])?;
    let start = least(&scan)
        .gains
        .iter()
        .map(|g| g.ln())
        .collect::<Vec<_>>();
    let mut simplex = vec![start.clone()];
    for (i, g) in tunable.gains().iter().enumerate() {
        let (a, b) = g.log_range();
        let step = (b - a) / (options.start_points - 1) as f64;
        let mut v = start.clone();
        // Into the box: down from the upper end, up otherwise.
        v[i] += if start[i] + step > b { -step } else { step };
        simplex.push(v);
    }
    let (log, failure) = (Mutex::new(Vec::new()), Mutex::new(None));
    let problem = LogProblem {
        objective,
        tunable,
        log: &log,
        failure: &failure,
    };
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(options.cost_tolerance)
        .map_err(|e| TuneError::Optimizer(e.to_string()))?;
    let run = Executor::new(problem, solver)
        .configure(|s| s.max_iters(options.max_iterations))
        .run();
    if let Some(e) = lock(&failure).take() {
        return Err(e);
    }
    let state = run.map_err(|e| TuneError::Optimizer(e.to_string()))?.state;
    let converged = matches!(
        state.get_termination_status(),
        TerminationStatus::Terminated(TerminationReason::SolverConverged)
    );
    let iterations = state.get_iter();
    let mut evaluations = scan;
    evaluations.append(&mut lock(&log));
    let best = least(&evaluations).clone();
    Ok(Tuned {
        tunable: tunable.clone(),
        best,
        evaluations,
        iterations,
        converged,
    })
}

/// The evaluation of least cost (the first of equals).
fn least(evaluations: &[Evaluation]) -> &Evaluation {
    evaluations
        .iter()
        .reduce(|a, b| if b.cost < a.cost { b } else { a })
        .expect("a scan has at least one point")
}
