//! The Pareto frontier between base damping and tracking cost, from the points a search
//! evaluated: as records, CSV and SVG.

use super::{Evaluation, Tuned};
use crate::experiments::output::{Panel, Series, svg};
use std::fmt::Write as _;

/// The evaluations no other one beats on both the base rms ratio and the joint-error
/// ratio (both lower is better; the runs that diverged left out), by joint-error ratio.
pub fn pareto(evaluations: &[Evaluation]) -> Vec<Evaluation> {
    let mut candidates: Vec<&Evaluation> = evaluations.iter().filter(|e| e.diverged == 0).collect();
    candidates.sort_by(|a, b| {
        a.joint_ratio
            .total_cmp(&b.joint_ratio)
            .then(a.base_ratio.total_cmp(&b.base_ratio))
    });
    // A sweep by rising joint ratio keeps each point that lowers the best base ratio.
    let mut front: Vec<Evaluation> = Vec::new();
    for e in candidates {
        if front.last().is_none_or(|l| e.base_ratio < l.base_ratio) {
            front.push(e.clone());
        }
    }
    front
}

/// Every evaluated point of each tuned family, one row each: `family`, the gains
/// (`name=value` separated by `;`), the cost, the four ratios to the undamped run, the
/// divergences, and whether the point is on the family's Pareto frontier and is the tuned
/// one. Numbers in Rust's shortest round-trip form.
pub fn frontier_csv(tuned: &[Tuned]) -> String {
    let mut s = String::from(
        "family,gains,cost,base_ratio,joint_error_ratio,tip_error_ratio,peak_torque_ratio,\
         diverged,on_frontier,tuned\n",
    );
    for t in tuned {
        let front = pareto(&t.evaluations);
        for e in &t.evaluations {
            let gains: Vec<String> = t
                .tunable
                .gains()
                .iter()
                .zip(&e.gains)
                .map(|(g, v)| format!("{}={v}", g.name.split(' ').next().unwrap_or(g.name)))
                .collect();
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{}",
                t.tunable.name(),
                gains.join(";"),
                e.cost,
                e.base_ratio,
                e.joint_ratio,
                e.tip_ratio,
                e.torque_ratio,
                e.diverged,
                u8::from(front.contains(e)),
                u8::from(*e == t.best)
            );
        }
    }
    s
}

const COLORS: [&str; 4] = ["#c0392b", "#1f5fbf", "#27ae60", "#8e44ad"];

/// The Pareto frontier of each tuned family across the scenarios: base rms ratio against
/// joint-error ratio (both to the undamped run), one line per family.
pub fn frontier_svg(tuned: &[Tuned]) -> String {
    let series = tuned
        .iter()
        .enumerate()
        .map(|(k, t)| Series {
            label: t.tunable.name().into(),
            color: COLORS[k % COLORS.len()],
            dash: "",
            points: pareto(&t.evaluations)
                .iter()
                .map(|e| (e.joint_ratio, e.base_ratio))
                .collect(),
        })
        .collect();
    svg(&[Panel {
        title: "Pareto frontier per family across the tuning scenarios".into(),
        x_label: "rms joint error (all joints) / undamped".into(),
        y_label: "base rms / undamped".into(),
        x_range: None,
        equal_aspect: false,
        series,
    }])
}
