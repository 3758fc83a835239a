//! What the study examples (study, design) share: the progress bar and the outputs of a
//! whole study (per-run CSV, summaries, box plots and heat maps).
#![allow(dead_code)]

use basedamp::study::{
    DAMPING_METRICS, Experiment, Levels, Results, RunTable, ScenarioSpace, Statistics, StudyError,
    StudyOptions, box_plot, heat_map, run_study, summarize, summary_csv,
};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::error::Error;
use std::path::{Path, PathBuf};

/// Run the study with a progress bar (with its ETA) on standard error, hidden when that is
/// not a terminal.
pub fn run_with_progress<'a>(
    space: &'a ScenarioSpace,
    experiment: &dyn Experiment,
    options: &StudyOptions,
) -> Result<Results<'a>, StudyError> {
    let runs = options.shard.range(space.runs()).len() as u64;
    let bar = ProgressBar::with_draw_target(Some(runs), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} runs, {eta} left")
            .expect("a valid template"),
    );
    let results = run_study(space, experiment, options, &|| bar.inc(1));
    bar.finish_and_clear();
    results
}

/// The metric the comparison ranks by: the first base DOF's rms, over the undamped run's in
/// the same sea when the study has an undamped controller.
pub fn ranking_metric(table: &RunTable) -> Result<(RunTable, String), StudyError> {
    let base = table
        .metrics()
        .first()
        .cloned()
        .ok_or_else(|| StudyError::Csv {
            line: 0,
            reason: "the table has no metrics".into(),
        })?;
    let has_undamped = table.column("controller").is_ok()
        && table.levels("controller")?.iter().any(|l| l == "undamped");
    if !has_undamped {
        return Ok((table.clone(), base));
    }
    let mut t = table.clone();
    // The achieved damping has no undamped partner (the undamped run has none): no ratio.
    for m in table.metrics().to_vec() {
        if !DAMPING_METRICS.contains(&m.as_str()) {
            t = t.relative_to(&m, "controller", "undamped")?;
        }
    }
    Ok((t, format!("{base} / undamped")))
}

/// The files written for a whole study.
pub struct Written {
    pub table: RunTable,
    pub ranking: String,
    pub files: Vec<PathBuf>,
}

/// Write a whole study's outputs into `out`: `runs.csv` (as given), `summary.csv` (per grid
/// point, over the seeds), `summary_by_controller.csv`, `boxplot.svg` (the ranking metric
/// per controller) and, with two numeric axes, `heatmap_<controller>.svg` (its mean over
/// the first two).
pub fn write_outputs(
    out: &Path,
    runs_csv: &str,
    write: &dyn Fn(&Path, &[u8]) -> std::io::Result<()>,
) -> Result<Written, Box<dyn Error>> {
    let raw = RunTable::parse(runs_csv)?;
    let (table, ranking) = ranking_metric(&raw)?;
    let mut files = Vec::new();
    let mut put = |name: &str, bytes: &[u8]| -> Result<(), Box<dyn Error>> {
        let path = out.join(name);
        write(&path, bytes).map_err(crate::common::at(&path))?;
        files.push(path);
        Ok(())
    };
    put("runs.csv", runs_csv.as_bytes())?;
    let axes: Vec<String> = table.axes().to_vec();
    let by_point: Vec<&str> = axes.iter().map(String::as_str).collect();
    put(
        "summary.csv",
        summary_csv(&by_point, &summarize(&table, &by_point)?).as_bytes(),
    )?;
    if table.column("controller").is_ok() {
        let rows = summarize(&table, &["controller"])?;
        put(
            "summary_by_controller.csv",
            summary_csv(&["controller"], &rows).as_bytes(),
        )?;
        let groups: Vec<_> = table
            .groups(&ranking, &["controller"])?
            .into_iter()
            .map(|g| {
                (
                    g.levels[0].clone(),
                    basedamp::study::Statistics::of(&g.values),
                    g.diverged,
                )
            })
            .collect();
        put(
            "boxplot.svg",
            box_plot(&format!("{ranking}, per controller"), &ranking, &groups).as_bytes(),
        )?;
        // The heat map over the first two numeric axes, for each controller.
        let numeric: Vec<&String> = axes
            .iter()
            .filter(|a| {
                *a != "controller"
                    && table
                        .levels(a)
                        .is_ok_and(|l| l.iter().all(|v| v.parse::<f64>().is_ok()))
            })
            .collect();
        if let [x, y, ..] = numeric[..] {
            for c in table.levels("controller")? {
                let mean = table.groups(&ranking, &["controller", x, y])?;
                let xs = table.levels(x)?;
                let ys = table.levels(y)?;
                let grid: Vec<Vec<Option<f64>>> = ys
                    .iter()
                    .map(|yl| {
                        xs.iter()
                            .map(|xl| {
                                mean.iter()
                                    .find(|g| g.levels == [c.as_str(), xl, yl])
                                    .and_then(|g| basedamp::study::Statistics::of(&g.values))
                                    .map(|s| s.mean)
                            })
                            .collect()
                    })
                    .collect();
                let svg = heat_map(&format!("{c}: mean {ranking}"), (x, &xs), (y, &ys), &grid);
                put(&format!("heatmap_{c}.svg"), svg.as_bytes())?;
            }
        }
    }
    Ok(Written {
        table,
        ranking,
        files,
    })
}

/// The robust comparison: per controller, the runs, divergences, and the ranking metric's
/// mean, 95th percentile and worst, the joint error's 95th percentile, the least damping
/// ratio achieved over the runs and the runs whose request exceeded it (`—` for a
/// controller without base damping); then the recommendation, the controller of the lowest
/// 95th percentile among those that never diverged (the undamped reference excluded), and
/// that percentile.
pub fn comparison(w: &Written) -> Result<(String, Option<(String, f64)>), StudyError> {
    let mut s = format!(
        "{:<20} {:>6} {:>9} {:>12} {:>12} {:>12} {:>14} {:>10} {:>7}\n",
        "controller",
        "runs",
        "diverged",
        "mean",
        "p95",
        "worst",
        "joint err p95",
        "least ζ",
        "warned"
    );
    let joint = w
        .table
        .metrics()
        .iter()
        .find(|m| m.starts_with("joint_error_rms") && !m.contains('/'))
        .cloned();
    // A metric's statistics for one controller, where the table has the metric.
    let of = |metric: Option<&str>, g: &[String]| -> Result<Option<Statistics>, StudyError> {
        let Some(m) = metric.filter(|m| w.table.column(m).is_ok()) else {
            return Ok(None);
        };
        Ok(w.table
            .groups(m, &["controller"])?
            .into_iter()
            .find(|x| x.levels == g)
            .and_then(|x| Statistics::of(&x.values)))
    };
    let mut best: Option<(f64, String)> = None;
    for group in w.table.groups(&w.ranking, &["controller"])? {
        let (g, runs, diverged) = (&group.levels, group.runs, group.diverged);
        let st = Statistics::of(&group.values);
        let j = of(joint.as_deref(), g)?.map(|s| s.percentiles[4]);
        let achieved = of(Some(DAMPING_METRICS[0]), g)?;
        let warned = of(Some(DAMPING_METRICS[3]), g)?;
        let f = |x: Option<f64>| x.map_or("—".to_string(), |v| format!("{v:.3e}"));
        s += &format!(
            "{:<20} {:>6} {:>9} {:>12} {:>12} {:>12} {:>14} {:>10} {:>7}\n",
            g[0],
            runs,
            diverged,
            f(st.map(|s| s.mean)),
            f(st.map(|s| s.percentiles[4])),
            f(st.map(|s| s.max)),
            f(j),
            achieved.map_or("—".to_string(), |a| format!("{:.4}", a.min)),
            warned.map_or("—".to_string(), |a| format!(
                "{}",
                (a.mean * a.n as f64).round()
            )),
        );
        if let Some(st) = st
            && diverged == 0
            && g[0] != "undamped"
            && best.as_ref().is_none_or(|b| st.percentiles[4] < b.0)
        {
            best = Some((st.percentiles[4], g[0].clone()));
        }
    }
    Ok((s, best.map(|(p95, name)| (name, p95))))
}

/// The levels of every axis, for the header of a study's printout.
pub fn describe(space: &ScenarioSpace) -> String {
    let mut s = format!("{} runs: ", space.runs());
    for a in space.axes() {
        let levels = match &a.levels {
            Levels::Numbers(v) => v.iter().map(|x| format!("{x}")).collect::<Vec<_>>(),
            Levels::Labels(v) => v.clone(),
        };
        s += &format!("{} [{}] × ", a.name, levels.join(", "));
    }
    s + &format!("{} seeds", space.seeds())
}
