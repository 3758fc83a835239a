//! What a run does with its samples, in the style of argmin's observers: the loop hands each
//! controller sample to an [`Observer`], which may keep it, write it, count it or stop the
//! run. Recording every sample in memory ([`Record`]) is one observer among others; a long
//! run streams ([`CsvLog`], [`Every`]) in constant memory.

use super::SimulationError;
use super::sample::Sample;
use crate::control::Diagnostics;
use crate::integrate::Flow;
use std::io::{self, Write};

/// Sees every controller sample of a run, in order, and may stop the run early.
///
/// ```
/// use basedamp::integrate::Flow;
/// use basedamp::sim::Sample;
/// use basedamp::sim::observe::Observer;
/// // Any closure over a sample is an observer: here, stop once the base leaves ±1 cm.
/// let mut bound = |s: &Sample<2, 1>| {
///     if s.state.xb[0].abs() > 0.01 { Flow::Stop } else { Flow::Continue }
/// };
/// # let _ = &mut bound as &mut dyn Observer<2, 1>;
/// ```
pub trait Observer<const N: usize, const P: usize, D = ()> {
    /// Told before the first sample how many the run will give at most (the initial
    /// sample included). An error refuses the run before it starts (the default accepts).
    fn start(&mut self, _samples: usize) -> Result<(), SimulationError> {
        Ok(())
    }

    /// One sample; [`Flow::Stop`] ends the run after it.
    fn observe(&mut self, sample: &Sample<N, P, D>) -> Flow;
}

impl<const N: usize, const P: usize, D, F: FnMut(&Sample<N, P, D>) -> Flow> Observer<N, P, D>
    for F
{
    fn observe(&mut self, sample: &Sample<N, P, D>) -> Flow {
        self(sample)
    }
}

impl<const N: usize, const P: usize, D, A: Observer<N, P, D>, B: Observer<N, P, D>>
    Observer<N, P, D> for (A, B)
{
    fn start(&mut self, samples: usize) -> Result<(), SimulationError> {
        self.0.start(samples)?;
        self.1.start(samples)
    }

    /// Both see every sample; the run stops if either asks.
    fn observe(&mut self, sample: &Sample<N, P, D>) -> Flow {
        let a = self.0.observe(sample);
        let b = self.1.observe(sample);
        if a == Flow::Stop || b == Flow::Stop {
            Flow::Stop
        } else {
            Flow::Continue
        }
    }
}

/// The default limit of a [`Record`]: 4 GiB of samples.
pub const RECORD_LIMIT_BYTES: usize = 1 << 32;

/// Keeps every sample in memory, reserved once before the run: the run is refused before it
/// starts when the record would exceed its limit in bytes
/// ([`SimulationError::RecordTooLarge`]).
#[derive(Debug, Clone)]
pub struct Record<const N: usize, const P: usize, D = ()> {
    samples: Vec<Sample<N, P, D>>,
    limit_bytes: usize,
}

impl<const N: usize, const P: usize, D> Default for Record<N, P, D> {
    fn default() -> Self {
        Self::with_limit(RECORD_LIMIT_BYTES)
    }
}

impl<const N: usize, const P: usize, D> Record<N, P, D> {
    /// An empty record with the default limit ([`RECORD_LIMIT_BYTES`]).
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty record that refuses runs whose samples would take more than `limit_bytes`.
    pub fn with_limit(limit_bytes: usize) -> Self {
        Self {
            samples: Vec::new(),
            limit_bytes,
        }
    }

    /// The samples recorded.
    pub fn samples(&self) -> &[Sample<N, P, D>] {
        &self.samples
    }

    /// The samples recorded, by value.
    pub fn into_samples(self) -> Vec<Sample<N, P, D>> {
        self.samples
    }
}

impl<const N: usize, const P: usize, D: Copy> Observer<N, P, D> for Record<N, P, D> {
    fn start(&mut self, samples: usize) -> Result<(), SimulationError> {
        let bytes = samples as f64 * std::mem::size_of::<Sample<N, P, D>>() as f64;
        if bytes > self.limit_bytes as f64 {
            return Err(SimulationError::RecordTooLarge {
                samples,
                bytes,
                limit: self.limit_bytes as f64,
            });
        }
        self.samples.clear();
        self.samples.reserve_exact(samples);
        Ok(())
    }

    fn observe(&mut self, sample: &Sample<N, P, D>) -> Flow {
        self.samples.push(*sample);
        Flow::Continue
    }
}

/// Passes every `k`-th sample (the first included) to the observer inside: a decimated
/// record or log of a long run.
#[derive(Debug, Clone)]
pub struct Every<O> {
    k: usize,
    seen: usize,
    inner: O,
}

impl<O> Every<O> {
    /// Every `k`-th sample to `inner`; `k = 0` is taken as 1.
    pub fn new(k: usize, inner: O) -> Self {
        Self {
            k: k.max(1),
            seen: 0,
            inner,
        }
    }

    /// The observer inside.
    pub fn into_inner(self) -> O {
        self.inner
    }
}

impl<const N: usize, const P: usize, D, O: Observer<N, P, D>> Observer<N, P, D> for Every<O> {
    fn start(&mut self, samples: usize) -> Result<(), SimulationError> {
        self.seen = 0;
        self.inner.start(samples.div_ceil(self.k))
    }

    fn observe(&mut self, sample: &Sample<N, P, D>) -> Flow {
        let pass = self.seen.is_multiple_of(self.k);
        self.seen += 1;
        if pass {
            self.inner.observe(sample)
        } else {
            Flow::Continue
        }
    }
}

/// Which columns a run's CSV holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Columns {
    /// The truth, the reference, the commands, the diagnostics, the excitation, the tip.
    #[default]
    Truth,
    /// Those, then what the controller saw ([`Seen`](crate::sim::Seen)): the measured joint
    /// angles `q_m` and rates `qd_m`, the base displacement `x_b_c` and rate `xd_b_c` it
    /// acted on, and that rate's error from the truth `xd_b_err`. An empty cell is what it
    /// did not see.
    TruthAndSeen,
}

/// Writes each sample as a CSV row as the run goes (the header, with each column's unit,
/// before the first): [`crate::experiments::output::csv`]'s format, streamed. A write error
/// stops the run and is kept for [`finish`](Self::finish).
#[derive(Debug)]
pub struct CsvLog<W: Write> {
    out: W,
    columns: Columns,
    error: Option<io::Error>,
    header: bool,
}

impl<W: Write> CsvLog<W> {
    /// A log of the truth columns into `out` (wrap a file in a `BufWriter`).
    pub fn new(out: W) -> Self {
        Self::with_columns(out, Columns::Truth)
    }

    /// A log of `columns` into `out`.
    pub fn with_columns(out: W, columns: Columns) -> Self {
        Self {
            out,
            columns,
            error: None,
            header: false,
        }
    }

    /// Flush and hand back the writer, or the first write error.
    pub fn finish(mut self) -> io::Result<W> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.out.flush()?;
        Ok(self.out)
    }
}

impl<const N: usize, const P: usize, D: Diagnostics, W: Write> Observer<N, P, D> for CsvLog<W> {
    fn observe(&mut self, sample: &Sample<N, P, D>) -> Flow {
        let written = if self.header {
            Ok(())
        } else {
            self.header = true;
            write_header::<N, P, D>(&mut self.out, self.columns)
        }
        .and_then(|()| write_row(&mut self.out, sample, self.columns));
        match written {
            Ok(()) => Flow::Continue,
            Err(e) => {
                self.error = Some(e);
                Flow::Stop
            }
        }
    }
}

/// The CSV header: each column's name and unit.
pub(crate) fn write_header<const N: usize, const P: usize, D: Diagnostics>(
    out: &mut impl Write,
    columns: Columns,
) -> io::Result<()> {
    let numbered = |out: &mut dyn Write, name: &str, count: usize, unit: &str| {
        (1..=count).try_for_each(|i| write!(out, ",{name}{i} ({unit})"))
    };
    write!(out, "t (s)")?;
    for name in ["q", "q_d", "e"] {
        numbered(out, name, N, "rad")?;
    }
    numbered(out, "x_b", P, "m|rad")?;
    numbered(out, "xd_b", P, "m/s|rad/s")?;
    numbered(out, "tau_cmd", N, "N m")?;
    numbered(out, "tau", N, "N m")?;
    for (name, count, unit) in D::COLUMNS {
        numbered(out, name, *count, unit)?;
    }
    numbered(out, "f_d", P, "N|N m")?;
    write!(
        out,
        ",tip_x (m),tip_y (m),tip_z (m),tip_d_x (m),tip_d_y (m),tip_d_z (m)"
    )?;
    if columns == Columns::TruthAndSeen {
        numbered(out, "q_m", N, "rad")?;
        numbered(out, "qd_m", N, "rad/s")?;
        numbered(out, "x_b_c", P, "m|rad")?;
        numbered(out, "xd_b_c", P, "m/s|rad/s")?;
        numbered(out, "xd_b_err", P, "m/s|rad/s")?;
    }
    writeln!(out)
}

/// One sample as a CSV row.
pub(crate) fn write_row<const N: usize, const P: usize, D: Diagnostics>(
    out: &mut impl Write,
    x: &Sample<N, P, D>,
    columns: Columns,
) -> io::Result<()> {
    write!(out, "{}", x.t)?;
    let e = x.error();
    for v in x
        .state
        .q
        .iter()
        .chain(x.q_d.iter())
        .chain(e.iter())
        .chain(x.state.xb.iter())
        .chain(x.state.xbd.iter())
        .chain(x.tau_command.iter())
        .chain(x.tau.iter())
        .copied()
        .chain(x.diagnostics.values())
        .chain(x.f_d.iter().copied())
    {
        write!(out, ",{v:e}")?;
    }
    write!(
        out,
        ",{:e},{:e},{:e},{:e},{:e},{:e}",
        x.tip.x, x.tip.y, x.tip.z, x.tip_d.x, x.tip_d.y, x.tip_d.z
    )?;
    if columns == Columns::TruthAndSeen {
        let s = &x.seen;
        let err = s.xbd - x.state.xbd;
        for v in
            s.q.iter()
                .chain(&s.qd)
                .chain(&s.xb)
                .chain(&s.xbd)
                .chain(&err)
        {
            // What the controller did not see is an empty cell, not a NaN.
            if v.is_nan() {
                write!(out, ",")?;
            } else {
                write!(out, ",{v:e}")?;
            }
        }
    }
    writeln!(out)
}

/// Reports progress, `(samples seen, samples in the run)`, every `every` samples and at the
/// last: for a progress bar on the command line.
#[derive(Debug, Clone)]
pub struct Progress<F> {
    every: usize,
    seen: usize,
    total: usize,
    report: F,
}

impl<F: FnMut(usize, usize)> Progress<F> {
    /// Call `report` every `every` samples (`0` is taken as 1).
    pub fn new(every: usize, report: F) -> Self {
        Self {
            every: every.max(1),
            seen: 0,
            total: 0,
            report,
        }
    }
}

impl<const N: usize, const P: usize, D, F: FnMut(usize, usize)> Observer<N, P, D> for Progress<F> {
    fn start(&mut self, samples: usize) -> Result<(), SimulationError> {
        self.seen = 0;
        self.total = samples;
        Ok(())
    }

    fn observe(&mut self, _sample: &Sample<N, P, D>) -> Flow {
        self.seen += 1;
        if self.seen.is_multiple_of(self.every) || self.seen == self.total {
            (self.report)(self.seen, self.total);
        }
        Flow::Continue
    }
}
