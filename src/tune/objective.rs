//! The tuning objective: a candidate's runs over the tuning set, pooled into one number.

use super::TuneError;
use crate::error::check;
use crate::study::{
    Axis, ControllerFamily, DAMPING_METRICS, Experiment, Outcome, PlantFamily, Scenario,
    ScenarioSpace, StepMetrics, StepStudy, StudyError, StudyOptions, run_study,
};

/// The cost of a candidate any of whose runs diverged, plus the number of divergences
/// (so that fewer divergences still rank better): above any feasible cost.
pub const BARRIER: f64 = 1e3;

/// The weight of the exact penalty on a budget's relative excess: a candidate 1% over a
/// budget costs 0.1 more, as much as 10 points of base rms ratio.
pub const PENALTY: f64 = 10.0;

/// The tuning set: a grid over the study's axes (sea state, mismatch, actuators, …)
/// times Monte Carlo seeds. It may not have the axes the tuner sets itself (`controller`,
/// `zeta`, `lqr_base`).
#[derive(Debug, Clone, PartialEq)]
pub struct Scenarios {
    /// The axes.
    pub axes: Vec<Axis>,
    /// Seeds per grid point.
    pub seeds: usize,
    /// The seeds' base (another base gives seeds outside the set).
    pub base_seed: u64,
}

impl Scenarios {
    /// The scenario space. Errors: zero seeds ([`TuneError::NoScenarios`]), an axis the
    /// tuner sets, the space's own refusals.
    pub fn space(&self) -> Result<ScenarioSpace, TuneError> {
        if self.seeds == 0 {
            return Err(TuneError::NoScenarios);
        }
        if let Some(a) = self
            .axes
            .iter()
            .find(|a| ["controller", "zeta", "lqr_base"].contains(&a.name.as_str()))
        {
            return Err(StudyError::Axis {
                axis: a.name.clone(),
                reason: "the tuner sets the controller and its gains itself".into(),
            }
            .into());
        }
        Ok(ScenarioSpace::new(
            self.axes.clone(),
            self.seeds,
            self.base_seed,
        )?)
    }
}

/// The budgets a tuned controller must keep, each a ratio to the undamped run in the same
/// scenario (so that they mean the same on any plant).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budgets {
    /// The rms joint error (over all joints), mean over the scenarios.
    pub joint_error: f64,
    /// The rms world-frame tip error, mean over the scenarios.
    pub tip_error: f64,
    /// The peak applied torque, worst scenario.
    pub peak_torque: f64,
}

impl Default for Budgets {
    /// 1.5 times the undamped tracking errors, twice its peak torque.
    fn default() -> Self {
        Self {
            joint_error: 1.5,
            tip_error: 1.5,
            peak_torque: 2.0,
        }
    }
}

impl Budgets {
    /// Check every budget: positive, or `+∞` for none.
    pub fn validate(&self) -> Result<(), crate::error::ParameterError> {
        check::positive_or_infinite("Budgets::joint_error", self.joint_error)?;
        check::positive_or_infinite("Budgets::tip_error", self.tip_error)?;
        check::positive_or_infinite("Budgets::peak_torque", self.peak_torque)?;
        Ok(())
    }
}

/// One candidate's gains and its runs over the tuning set, pooled.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// The gains, in the family's order and units.
    pub gains: Vec<f64>,
    /// The objective: `base_ratio` plus [`PENALTY`] times each budget's relative excess;
    /// [`BARRIER`] plus the divergences if any run diverged.
    pub cost: f64,
    /// Base rms over the undamped run's, mean over scenarios and base DOF (`+∞` if a run
    /// diverged, as are the other ratios).
    pub base_ratio: f64,
    /// Rms joint error over the undamped run's, mean over the scenarios.
    pub joint_ratio: f64,
    /// Rms tip error over the undamped run's, mean over the scenarios.
    pub tip_ratio: f64,
    /// Peak torque over the undamped run's, the worst scenario.
    pub torque_ratio: f64,
    /// The runs that diverged.
    pub diverged: usize,
    /// The least damping ratio the controller achieved on the base modes over the runs
    /// ([`DAMPING_METRICS`]); `None` for a family without base damping (a shaper) or if a
    /// run diverged.
    pub achieved_damping: Option<f64>,
    /// The runs whose request exceeded what they could achieve (the
    /// [`DampingWarning::Unachievable`](crate::control::DampingWarning) warning).
    pub unachievable: usize,
}

impl Evaluation {
    /// Whether it keeps the budgets and no run diverged.
    pub fn feasible(&self, budgets: &Budgets) -> bool {
        self.diverged == 0
            && self.joint_ratio <= budgets.joint_error
            && self.tip_ratio <= budgets.tip_error
            && self.torque_ratio <= budgets.peak_torque
    }
}

/// A step study's experiment with the controller a tuner tries.
struct WithFamily<'a, F: PlantFamily<N, P>, const N: usize, const P: usize> {
    study: &'a StepStudy<F, N, P>,
    family: ControllerFamily,
}

impl<F: PlantFamily<N, P>, const N: usize, const P: usize> Experiment for WithFamily<'_, F, N, P>
where
    F::Plant: Sync,
{
    fn metrics(&self) -> Vec<String> {
        self.study.metrics()
    }

    fn check_space(&self, space: &ScenarioSpace) -> Result<(), StudyError> {
        self.study.check_space(space)
    }

    fn plant_steps(&self, scenario: &Scenario<'_>) -> Result<f64, StudyError> {
        self.study.plant_steps(scenario)
    }

    fn run(&self, scenario: &Scenario<'_>) -> Result<Outcome, StudyError> {
        self.study.run_family(&self.family, scenario)
    }
}

/// The tuning objective on a step study over a tuning set: the undamped reference run
/// once per scenario, then any candidate's runs pooled against it.
pub struct Objective<'a, F: PlantFamily<N, P>, const N: usize, const P: usize> {
    study: &'a StepStudy<F, N, P>,
    space: ScenarioSpace,
    budgets: Budgets,
    options: StudyOptions,
    undamped: Vec<Vec<f64>>,
}

impl<'a, F: PlantFamily<N, P>, const N: usize, const P: usize> Objective<'a, F, N, P>
where
    F::Plant: Sync,
{
    /// The objective of `study`'s experiment over `scenarios` within `budgets`, each
    /// evaluation's runs on `threads` threads (0: one per core; the values do not depend
    /// on it). Runs the undamped reference. Errors: the scenarios' or budgets' refusals, an
    /// undamped run that diverges or has a zero metric.
    pub fn new(
        study: &'a StepStudy<F, N, P>,
        scenarios: &Scenarios,
        budgets: Budgets,
        threads: usize,
    ) -> Result<Self, TuneError> {
        budgets.validate()?;
        let space = scenarios.space()?;
        let mut objective = Self {
            study,
            space,
            budgets,
            options: StudyOptions {
                threads,
                ..StudyOptions::default()
            },
            undamped: Vec::new(),
        };
        let names = study.metrics();
        for (run, outcome) in objective
            .runs(ControllerFamily::Undamped)?
            .into_iter()
            .enumerate()
        {
            match outcome {
                Outcome::Completed(m) => {
                    let pooled = &m[..pooled_metrics::<N, P>()];
                    if let Some(k) = pooled
                        .iter()
                        .position(|v| !v.is_some_and(|v| v.is_finite() && v > 0.0))
                    {
                        return Err(TuneError::UndampedDegenerate {
                            run,
                            metric: names[k].clone(),
                        });
                    }
                    objective
                        .undamped
                        .push(pooled.iter().flatten().copied().collect());
                }
                Outcome::Diverged { time } => {
                    return Err(TuneError::UndampedDiverged { run, time });
                }
            }
        }
        Ok(objective)
    }

    /// The tuning set's space.
    pub fn space(&self) -> &ScenarioSpace {
        &self.space
    }

    /// The budgets.
    pub fn budgets(&self) -> &Budgets {
        &self.budgets
    }

    /// The study.
    pub fn study(&self) -> &StepStudy<F, N, P> {
        self.study
    }

    /// The undamped reference's pooled metrics per scenario (the study's order: the base
    /// rms per DOF, the joint and tip errors, the peak torque).
    pub fn undamped(&self) -> &[Vec<f64>] {
        &self.undamped
    }

    /// `family`'s outcome in every scenario of the tuning set, in run order.
    pub fn runs(&self, family: ControllerFamily) -> Result<Vec<Outcome>, TuneError> {
        let experiment = WithFamily {
            study: self.study,
            family,
        };
        let results = run_study(&self.space, &experiment, &self.options, &|| {})?;
        Ok(results.outcomes().map(|(_, o)| o.clone()).collect())
    }

    /// The objective of `family` with `gains` (recorded in the evaluation): the one
    /// function both the optimizer and a grid search call.
    pub fn evaluate(
        &self,
        family: ControllerFamily,
        gains: &[f64],
    ) -> Result<Evaluation, TuneError> {
        Ok(self.pool(gains, &self.runs(family)?))
    }

    /// Pool the outcomes of one candidate against the undamped reference.
    fn pool(&self, gains: &[f64], outcomes: &[Outcome]) -> Evaluation {
        // The pooled metrics of each completed run, if all present and finite: a run
        // without them counts as diverged, so that no NaN reaches the optimizer. The
        // achieved damping is not pooled: its absence (no base damping) is no divergence.
        let k = pooled_metrics::<N, P>();
        let pooled: Vec<Option<Vec<f64>>> = outcomes
            .iter()
            .map(|o| match o {
                Outcome::Completed(m) => {
                    m[..k].iter().map(|v| v.filter(|v| v.is_finite())).collect()
                }
                Outcome::Diverged { .. } => None,
            })
            .collect();
        let diverged = pooled.iter().filter(|p| p.is_none()).count();
        if diverged > 0 {
            return Evaluation {
                gains: gains.to_vec(),
                cost: BARRIER + diverged as f64,
                base_ratio: f64::INFINITY,
                joint_ratio: f64::INFINITY,
                tip_ratio: f64::INFINITY,
                torque_ratio: f64::INFINITY,
                diverged,
                achieved_damping: None,
                unachievable: 0,
            };
        }
        let (joint, tip, torque) = (P, P + 1, P + 2);
        let runs = outcomes.len() as f64;
        let (mut base, mut joint_ratio, mut tip_ratio, mut torque_ratio) = (0.0, 0.0, 0.0, 0.0f64);
        for (m, u) in pooled.iter().flatten().zip(&self.undamped) {
            base += (0..P).map(|i| m[i] / u[i]).sum::<f64>() / P as f64;
            joint_ratio += m[joint] / u[joint];
            tip_ratio += m[tip] / u[tip];
            torque_ratio = torque_ratio.max(m[torque] / u[torque]);
        }
        let (base, joint_ratio, tip_ratio) = (base / runs, joint_ratio / runs, tip_ratio / runs);
        let excess = |ratio: f64, budget: f64| (ratio / budget - 1.0).max(0.0);
        let b = &self.budgets;
        let cost = base
            + PENALTY
                * (excess(joint_ratio, b.joint_error)
                    + excess(tip_ratio, b.tip_error)
                    + excess(torque_ratio, b.peak_torque));
        let damping = |i: usize| {
            outcomes.iter().filter_map(move |o| match o {
                Outcome::Completed(m) => m[k + i],
                Outcome::Diverged { .. } => None,
            })
        };
        Evaluation {
            gains: gains.to_vec(),
            cost,
            base_ratio: base,
            joint_ratio,
            tip_ratio,
            torque_ratio,
            diverged: 0,
            achieved_damping: damping(0).reduce(f64::min),
            unachievable: damping(DAMPING_METRICS.len() - 1)
                .filter(|w| *w == 1.0)
                .count(),
        }
    }
}

/// The step study's metrics the objective pools (the base rms per DOF, the joint and tip
/// errors, the peak torque), ahead of its [`DAMPING_METRICS`].
fn pooled_metrics<const N: usize, const P: usize>() -> usize {
    StepMetrics::<N, P>::names().len()
}
