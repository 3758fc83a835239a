//! The metrics of both runs of an experiment, beside the paper's figures.

use super::PaperSample;
use crate::control::{ControlOutput, DampingReport};
use crate::experiments::metrics::reduction;
use crate::sim::Sample;

/// One metric of the paper, measured with and without the stabilizer.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricRow {
    /// What is measured (and its unit).
    pub name: &'static str,
    /// Without the stabilizer.
    pub without: f64,
    /// With the stabilizer.
    pub with: f64,
    /// The paper's figures: without, with, reduction (%); NaN where the paper gives none.
    pub paper: (f64, f64, f64),
}

impl MetricRow {
    /// `1 − with/without` in percent.
    pub fn reduction(&self) -> f64 {
        reduction(self.without, self.with)
    }
}

/// Both runs of an experiment and its metrics.
#[derive(Debug, Clone)]
pub struct Report {
    /// The run without the stabilizer.
    pub without: Vec<PaperSample>,
    /// The run with it.
    pub with: Vec<PaperSample>,
    /// The metrics.
    pub rows: Vec<MetricRow>,
    /// Both runs with every DOF of the truth plant, where it has more base DOF than the
    /// controller's model (the unmodelled rocking): the runs above hold its translation.
    pub truth: Option<RockingRuns>,
    /// What the stabilized run's controller achieved on the base, against what it was
    /// asked, with its warnings (`None` with the stabilizer off).
    pub damping: Option<DampingReport>,
}

/// A sample of the rocking truth plant: the translation and the rocking angle.
pub type RockingSample = Sample<2, 2, ControlOutput<2, 1>>;

/// Both runs on the rocking truth plant, every base DOF kept.
#[derive(Debug, Clone)]
pub struct RockingRuns {
    /// The run without the stabilizer.
    pub without: Vec<RockingSample>,
    /// The run with it.
    pub with: Vec<RockingSample>,
}

impl Report {
    /// The metrics as a plain-text table.
    pub fn table(&self) -> String {
        let mut s = format!(
            "{:<46} {:>11} {:>11} {:>8}   {:>21}\n",
            "metric", "without", "with", "reduct.", "paper (w/o → with, %)"
        );
        // A metric that is not defined (a 0/0: a run with none of the quantity) prints as
        // a dash with the reason below the table, never as NaN.
        let value = |v: f64| {
            if v.is_finite() {
                format!("{v:>11.3e}")
            } else {
                format!("{:>11}", "—")
            }
        };
        let mut undefined = false;
        for r in &self.rows {
            let paper = if r.paper.0.is_nan() {
                "—".to_string()
            } else {
                format!("{:.3e} → {:.3e}, {:.1}%", r.paper.0, r.paper.1, r.paper.2)
            };
            let reduction = r.reduction();
            let reduction = if reduction.is_finite() {
                format!("{reduction:>7.1}%")
            } else {
                format!("{:>8}", "—")
            };
            undefined |= !(r.without.is_finite() && r.with.is_finite()) || reduction.ends_with('—');
            s += &format!(
                "{:<46} {} {} {reduction}   {paper}\n",
                r.name,
                value(r.without),
                value(r.with),
            );
        }
        if undefined {
            s += "—: not defined, a 0/0 (the run without the stabilizer has none of the quantity to \
                  compare with or normalize by)\n";
        }
        if let Some(d) = &self.damping {
            s += &format!("with the stabilizer: {d}\n");
            for w in d.warnings() {
                s += &format!("warning: {w}\n");
            }
        }
        s
    }
}

/// Both runs on the rocking truth plant, where there is one.
pub(super) fn rocking_runs(
    without: Option<Vec<RockingSample>>,
    with: Option<Vec<RockingSample>>,
) -> Option<RockingRuns> {
    Some(RockingRuns {
        without: without?,
        with: with?,
    })
}
