//! The per-run CSV read back: merging shards, paired ratios, and the summary per group.

use super::space::RESERVED;
use super::{Statistics, StudyError};
use std::collections::HashMap;
use std::fmt::Write as _;

/// A per-run CSV ([`Results::csv`](super::Results::csv), or shards merged), read back:
/// columns `run, seed`, the axes, `status, diverged_at (s)`, the metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct RunTable {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

fn csv_error(line: usize, reason: impl Into<String>) -> StudyError {
    StudyError::Csv {
        line,
        reason: reason.into(),
    }
}

impl RunTable {
    /// Read a per-run CSV; errors name the line (a row of another length, a run index that
    /// is not a whole number, a header without the study's columns).
    pub fn parse(text: &str) -> Result<Self, StudyError> {
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .ok_or_else(|| csv_error(0, "the file is empty"))?
            .split(',')
            .map(String::from)
            .collect();
        for name in RESERVED {
            if !header.iter().any(|h| h == name) {
                return Err(csv_error(1, format!("the header has no column '{name}'")));
            }
        }
        if header[0] != RESERVED[0] {
            return Err(csv_error(1, "the first column is not 'run'"));
        }
        let mut rows = Vec::new();
        for (k, line) in lines.enumerate() {
            let fields: Vec<String> = line.split(',').map(String::from).collect();
            if fields.len() != header.len() {
                return Err(csv_error(
                    k + 2,
                    format!("{} fields, the header has {}", fields.len(), header.len()),
                ));
            }
            if fields[0].parse::<usize>().is_err() {
                return Err(csv_error(
                    k + 2,
                    format!("run '{}' is not a whole number", fields[0]),
                ));
            }
            rows.push(fields);
        }
        Ok(Self { header, rows })
    }

    /// The column names.
    pub fn header(&self) -> &[String] {
        &self.header
    }

    /// The rows, as fields.
    pub fn rows(&self) -> &[Vec<String>] {
        &self.rows
    }

    /// The column of this name.
    pub fn column(&self, name: &str) -> Result<usize, StudyError> {
        self.header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| csv_error(0, format!("no column '{name}'")))
    }

    /// The metric columns (after `diverged_at (s)`).
    pub fn metrics(&self) -> &[String] {
        let first = self
            .header
            .iter()
            .position(|h| h == RESERVED[3])
            .map_or(self.header.len(), |i| i + 1);
        &self.header[first..]
    }

    /// The axis columns (between `seed` and `status`).
    pub fn axes(&self) -> &[String] {
        let end = self
            .header
            .iter()
            .position(|h| h == RESERVED[2])
            .unwrap_or(2);
        &self.header[2..end]
    }

    /// The distinct levels of column `name`, in order of first appearance.
    pub fn levels(&self, name: &str) -> Result<Vec<String>, StudyError> {
        let c = self.column(name)?;
        let mut out: Vec<String> = Vec::new();
        for r in &self.rows {
            if !out.contains(&r[c]) {
                out.push(r[c].clone());
            }
        }
        Ok(out)
    }

    /// The values of `metric` grouped by the levels of the columns `group_by`, groups in
    /// order of first appearance.
    pub fn groups(&self, metric: &str, group_by: &[&str]) -> Result<Vec<Group>, StudyError> {
        let m = self.column(metric)?;
        let keys = group_by
            .iter()
            .map(|g| self.column(g))
            .collect::<Result<Vec<_>, _>>()?;
        let status = self.column(RESERVED[2])?;
        let mut order: Vec<Group> = Vec::new();
        let mut index: HashMap<Vec<String>, usize> = HashMap::new();
        for (k, r) in self.rows.iter().enumerate() {
            let key: Vec<String> = keys.iter().map(|&c| r[c].clone()).collect();
            let i = *index.entry(key.clone()).or_insert_with(|| {
                order.push(Group {
                    levels: key,
                    values: Vec::new(),
                    runs: 0,
                    diverged: 0,
                });
                order.len() - 1
            });
            let g = &mut order[i];
            g.runs += 1;
            if r[status] != "completed" {
                g.diverged += 1;
                continue;
            }
            if r[m].is_empty() {
                continue;
            }
            let v: f64 = r[m]
                .parse()
                .map_err(|_| csv_error(k + 2, format!("'{}' is not a number", r[m])))?;
            g.values.push(v);
        }
        Ok(order)
    }

    /// A new metric column `"{metric} / {reference}"`: each run's `metric` over that of its
    /// partner, the run with the same seed and the same levels on every other axis but
    /// `reference` on `axis` (e.g. each controller's base rms over the undamped run's in
    /// the same sea). Empty where either run has no value.
    pub fn relative_to(
        &self,
        metric: &str,
        axis: &str,
        reference: &str,
    ) -> Result<Self, StudyError> {
        let m = self.column(metric)?;
        let a = self.column(axis)?;
        let seed = self.column(RESERVED[1])?;
        let axes: Vec<usize> = self
            .axes()
            .iter()
            .filter_map(|n| self.column(n).ok())
            .filter(|&c| c != a)
            .collect();
        let key = |r: &[String]| -> Vec<String> {
            std::iter::once(r[seed].clone())
                .chain(axes.iter().map(|&c| r[c].clone()))
                .collect()
        };
        let partners: HashMap<Vec<String>, f64> = self
            .rows
            .iter()
            .filter(|r| r[a] == reference)
            .filter_map(|r| Some((key(r), r[m].parse::<f64>().ok()?)))
            .collect();
        let mut out = self.clone();
        out.header.push(format!("{metric} / {reference}"));
        for r in &mut out.rows {
            let ratio = match (r[m].parse::<f64>().ok(), partners.get(&key(r))) {
                (Some(v), Some(p)) if *p != 0.0 => format!("{}", v / p),
                _ => String::new(),
            };
            r.push(ratio);
        }
        Ok(out)
    }
}

/// Merge the per-run CSVs of a study's shards into the whole study's, rows in run order:
/// the headers must be the same, each run must appear once, and the runs must be
/// `0, 1, …` without a gap (a missing shard is an error naming the first missing run).
/// The rows are kept as written, so the merged file is byte for byte the one a single
/// process would write.
pub fn merge_csv(shards: &[&str]) -> Result<String, StudyError> {
    let mut header: Option<&str> = None;
    let mut rows: Vec<(usize, &str)> = Vec::new();
    for (k, text) in shards.iter().enumerate() {
        let mut lines = text.lines();
        let h = lines
            .next()
            .ok_or_else(|| csv_error(0, format!("shard file {} is empty", k + 1)))?;
        match header {
            None => header = Some(h),
            Some(first) if first != h => {
                return Err(csv_error(
                    1,
                    format!("shard file {} has another header than the first", k + 1),
                ));
            }
            _ => {}
        }
        for (i, line) in lines.enumerate() {
            let run = line
                .split(',')
                .next()
                .and_then(|f| f.parse::<usize>().ok())
                .ok_or_else(|| csv_error(i + 2, format!("shard file {}: no run index", k + 1)))?;
            rows.push((run, line));
        }
    }
    let header = header.ok_or_else(|| csv_error(0, "no shard files"))?;
    rows.sort_by_key(|r| r.0);
    for (expected, (run, _)) in rows.iter().enumerate() {
        if *run != expected {
            let reason = if *run < expected {
                format!("run {run} appears twice")
            } else {
                format!("run {expected} is missing (a shard not run or not given?)")
            };
            return Err(csv_error(0, reason));
        }
    }
    let mut out = String::with_capacity(shards.iter().map(|s| s.len()).sum());
    out.push_str(header);
    out.push('\n');
    for (_, line) in rows {
        out.push_str(line);
        out.push('\n');
    }
    Ok(out)
}

/// The runs of one group: their levels on the grouping columns, the values of a metric in
/// the completed runs (where defined), the runs and the diverged ones.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// The levels on the grouping columns.
    pub levels: Vec<String>,
    /// The metric's values in the completed runs.
    pub values: Vec<f64>,
    /// The group's runs.
    pub runs: usize,
    /// Of them, those that diverged.
    pub diverged: usize,
}

/// One metric's summary over a group of runs.
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryRow {
    /// The group's levels on the grouping columns.
    pub group: Vec<String>,
    /// The metric.
    pub metric: String,
    /// The group's runs.
    pub runs: usize,
    /// Of them, those that diverged.
    pub diverged: usize,
    /// The statistics of the completed runs' values (`None` if there are none).
    pub statistics: Option<Statistics>,
}

/// Every metric of `table` summarized per group of the columns `group_by` (e.g. every
/// axis but the seeds: the Monte Carlo statistics of each grid point; or `controller`
/// alone).
pub fn summarize(table: &RunTable, group_by: &[&str]) -> Result<Vec<SummaryRow>, StudyError> {
    let mut out = Vec::new();
    for metric in table.metrics() {
        for g in table.groups(metric, group_by)? {
            out.push(SummaryRow {
                statistics: Statistics::of(&g.values),
                group: g.levels,
                metric: metric.clone(),
                runs: g.runs,
                diverged: g.diverged,
            });
        }
    }
    Ok(out)
}

/// The summary as CSV: the grouping columns, `metric, runs, diverged, n, mean, std, min,
/// p5, p25, p50, p75, p95, max, ci95_low, ci95_high` (empty where not defined). The metric
/// names carry commas-free units, so no field needs quoting.
pub fn summary_csv(group_by: &[&str], rows: &[SummaryRow]) -> String {
    let mut s = String::new();
    for g in group_by {
        let _ = write!(s, "{g},");
    }
    s.push_str("metric,runs,diverged,n,mean,std,min,p5,p25,p50,p75,p95,max,ci95_low,ci95_high\n");
    for r in rows {
        for g in &r.group {
            let _ = write!(s, "{g},");
        }
        let _ = write!(s, "{},{},{}", r.metric, r.runs, r.diverged);
        match &r.statistics {
            Some(st) => {
                let _ = write!(s, ",{},{},{},{}", st.n, st.mean, st.std, st.min);
                for p in st.percentiles {
                    let _ = write!(s, ",{p}");
                }
                let _ = write!(s, ",{}", st.max);
                match st.ci95 {
                    Some((lo, hi)) => {
                        let _ = write!(s, ",{lo},{hi}");
                    }
                    None => s.push_str(",,"),
                }
            }
            None => s.push_str(",0,,,,,,,,,,,"),
        }
        s.push('\n');
    }
    s
}
