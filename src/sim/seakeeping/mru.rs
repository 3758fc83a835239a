//! A measured deck motion: a motion reference unit's (MRU) time series, read from CSV and
//! interpolated by a natural cubic spline, so that the acceleration is continuous.

use super::Dof;
use super::csv::{self, Table};
use super::error::{DataError, Problem, SeaError};
use crate::model::{SupportMotion, SupportState};
use nalgebra::SVector;
use std::cell::Cell;
use std::path::Path;

/// A step longer than this many median steps is a gap in the record.
const GAP: f64 = 1.5;

/// An MRU record: sample times (s) and, per DOF recorded, its samples in SI (m, rad).
#[derive(Debug, Clone, PartialEq)]
pub struct MruRecord {
    file: String,
    time: Vec<f64>,
    channels: Vec<(Dof, Vec<f64>)>,
}

impl MruRecord {
    /// Read the record in `path` (the format of the module docs).
    pub fn read(path: impl AsRef<Path>) -> Result<Self, SeaError> {
        let (file, text) = csv::read(path.as_ref())?;
        Ok(Self::parse(&file, &text)?)
    }

    /// Parse a record's text; `file` names it in errors.
    pub fn parse(file: &str, text: &str) -> Result<Self, DataError> {
        let t = Table::parse(file, text)?;
        t.check_unique()?;
        let time_col = t.find("time")?;
        let time_scale = match t.columns[time_col].unit.as_str() {
            "s" => 1.0,
            "ms" => 1e-3,
            u => {
                return Err(t.error(t.header_row, time_col, Problem::UnknownUnit(u.to_string())));
            }
        };
        let mut channels = Vec::new();
        for (i, c) in t.columns.iter().enumerate().filter(|&(i, _)| i != time_col) {
            let dof = Dof::from_name(&c.name).ok_or_else(|| {
                t.error(t.header_row, i, Problem::UnknownColumn(c.written.clone()))
            })?;
            let scale = dof
                .unit_factor(&c.unit)
                .ok_or_else(|| t.error(t.header_row, i, Problem::UnknownUnit(c.unit.clone())))?;
            channels.push((i, dof, scale, Vec::with_capacity(t.rows.len())));
        }
        if t.rows.len() < 2 {
            return Err(t.error(
                t.header_row,
                time_col,
                Problem::TooFewRows {
                    rows: t.rows.len(),
                    needed: 2,
                },
            ));
        }
        let mut time: Vec<f64> = Vec::with_capacity(t.rows.len());
        for row in &t.rows {
            let s = t.number(row, time_col)? * time_scale;
            if let Some(&previous) = time.last()
                && s <= previous
            {
                return Err(t.error(
                    row.0,
                    time_col,
                    Problem::NotIncreasing {
                        previous: previous / time_scale,
                        value: s / time_scale,
                    },
                ));
            }
            time.push(s);
            for (c, _, scale, samples) in &mut channels {
                samples.push(t.number(row, *c)? * *scale);
            }
        }
        let mut steps: Vec<f64> = time.windows(2).map(|w| w[1] - w[0]).collect();
        steps.sort_by(f64::total_cmp);
        let median = steps[steps.len() / 2];
        for (k, w) in time.windows(2).enumerate() {
            let step = w[1] - w[0];
            if step > GAP * median {
                return Err(t.error(t.rows[k + 1].0, time_col, Problem::Gap { step, median }));
            }
        }
        Ok(Self {
            file: file.to_string(),
            time,
            channels: channels
                .into_iter()
                .map(|(_, dof, _, samples)| (dof, samples))
                .collect(),
        })
    }

    /// The first and last sample times (s).
    pub fn time_range(&self) -> (f64, f64) {
        (self.time[0], self.time[self.time.len() - 1])
    }

    /// The DOF recorded.
    pub fn dofs(&self) -> impl Iterator<Item = Dof> + '_ {
        self.channels.iter().map(|c| c.0)
    }

    /// The deck motion: base DOF `i` follows the recorded DOF `dofs[i]`, splined.
    ///
    /// Errors: a DOF the record lacks ([`SeaError::MissingChannel`]).
    pub fn motion<const P: usize>(&self, dofs: [Dof; P]) -> Result<MruMotion<P>, SeaError> {
        let mut columns = [0; P];
        for (c, dof) in columns.iter_mut().zip(dofs) {
            *c = self
                .channels
                .iter()
                .position(|ch| ch.0 == dof)
                .ok_or_else(|| SeaError::MissingChannel {
                    file: self.file.clone(),
                    dof,
                })?;
        }
        let samples: Vec<SVector<f64, P>> = (0..self.time.len())
            .map(|k| SVector::from_fn(|i, _| self.channels[columns[i]].1[k]))
            .collect();
        Ok(MruMotion::new(self.time.clone(), samples))
    }
}

/// A natural cubic spline through samples of a motion on `P` DOF: position, velocity and
/// acceleration at any time, the acceleration continuous (piecewise linear). Beyond the
/// record it continues as a straight line (the natural ends have zero acceleration, so the
/// continuation keeps it continuous). The last interval is cached, so a run's forward
/// sweep finds its interval in O(1).
#[derive(Debug, Clone)]
pub struct MruMotion<const P: usize> {
    time: Vec<f64>,
    samples: Vec<SVector<f64, P>>,
    /// The second derivatives at the knots.
    curvature: Vec<SVector<f64, P>>,
    last: Cell<usize>,
}

impl<const P: usize> MruMotion<P> {
    /// The spline through `samples` at the strictly increasing `time` (at least two; the
    /// record's reader checks both).
    fn new(time: Vec<f64>, samples: Vec<SVector<f64, P>>) -> Self {
        let n = time.len();
        let mut curvature = vec![SVector::zeros(); n];
        // The tridiagonal system for the interior second derivatives (M₀ = M_n = 0), by
        // the Thomas algorithm: h_{i−1} M_{i−1} + 2(h_{i−1} + h_i) M_i + h_i M_{i+1} = r_i.
        let h = |i: usize| time[i + 1] - time[i];
        let slope = |i: usize| (samples[i + 1] - samples[i]) / h(i);
        let mut diag = vec![0.0; n];
        let mut rhs = vec![SVector::<f64, P>::zeros(); n];
        for i in 1..n - 1 {
            diag[i] = 2.0 * (h(i - 1) + h(i));
            rhs[i] = (slope(i) - slope(i - 1)) * 6.0;
            if i > 1 {
                let m = h(i - 1) / diag[i - 1];
                diag[i] -= m * h(i - 1);
                rhs[i] = rhs[i] - rhs[i - 1] * m;
            }
        }
        for i in (1..n - 1).rev() {
            let next = if i + 1 < n - 1 {
                curvature[i + 1] * h(i)
            } else {
                SVector::zeros()
            };
            curvature[i] = (rhs[i] - next) / diag[i];
        }
        Self {
            time,
            samples,
            curvature,
            last: Cell::new(0),
        }
    }

    /// The interval `[t_i, t_{i+1}]` holding `t` (the first or last beyond the ends).
    fn interval(&self, t: f64) -> usize {
        let n = self.time.len();
        let i = self.last.get();
        let inside = |i: usize| self.time[i] <= t && t < self.time[i + 1];
        let found = if inside(i) {
            i
        } else if i + 2 < n && inside(i + 1) {
            i + 1
        } else {
            self.time.partition_point(|&s| s <= t).clamp(1, n - 1) - 1
        };
        self.last.set(found);
        found
    }
}

impl<const P: usize> SupportMotion<P> for MruMotion<P> {
    fn at(&self, t: f64) -> SupportState<P> {
        let n = self.time.len();
        let i = self.interval(t);
        let (t0, t1) = (self.time[i], self.time[i + 1]);
        let h = t1 - t0;
        let (y0, y1) = (self.samples[i], self.samples[i + 1]);
        let (m0, m1) = (self.curvature[i], self.curvature[i + 1]);
        let slope = (y1 - y0) / h;
        // Beyond the ends: the tangent line at the end.
        let end = if t < t0 {
            Some((t0, y0, slope - (m0 * 2.0 + m1) * (h / 6.0)))
        } else if t > t1 && i + 2 == n {
            Some((t1, y1, slope + (m0 + m1 * 2.0) * (h / 6.0)))
        } else {
            None
        };
        if let Some((te, ye, ve)) = end {
            return SupportState {
                position: ye + ve * (t - te),
                velocity: ve,
                acceleration: SVector::zeros(),
            };
        }
        let b = (t - t0) / h;
        let a = 1.0 - b;
        SupportState {
            position: y0 * a
                + y1 * b
                + (m0 * (a * a * a - a) + m1 * (b * b * b - b)) * (h * h / 6.0),
            velocity: slope + (m1 * (3.0 * b * b - 1.0) - m0 * (3.0 * a * a - 1.0)) * (h / 6.0),
            acceleration: m0 * a + m1 * b,
        }
    }
}
