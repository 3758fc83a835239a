//! Response amplitude operators: a vessel's complex response per metre of wave amplitude,
//! from a table (CSV) or from a parametric second-order model per DOF.

use super::Dof;
use super::csv::{self, Table};
use super::error::{DataError, Problem, SeaError};
use crate::error::{ParameterError, check};
use nalgebra::Complex;
use std::path::Path;

/// Gravity (m/s²) of the deep-water dispersion relation `k = ω²/g`.
pub const GRAVITY: f64 = 9.80665;

/// A vessel's response amplitude operator `H_dof(ω, β)`: the complex motion of a DOF at the
/// centre of motion per metre of wave amplitude there (m/m or rad/m), for waves of angular
/// frequency ω (rad/s) from heading β (degrees, 180° = head seas). The motion to a wave
/// `ζ = a sin(ω t + ε)` is `|H| a sin(ω t + ε + arg H)` (the module docs' convention).
pub trait ResponseOperator {
    /// `H_dof(ω, β)`, or `None` where the operator does not cover `dof`.
    fn response(&self, dof: Dof, omega: f64, heading: f64) -> Option<Complex<f64>>;

    /// A name for errors (a table's file).
    fn describe(&self) -> String;

    /// Check its parameters (a table is checked as it is read).
    fn validate(&self) -> Result<(), ParameterError> {
        Ok(())
    }
}

/// A second-order resonance: natural period and damping ratio.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resonance {
    /// Natural period `T_n` (s).
    pub natural_period: f64,
    /// Damping ratio ζ (dimensionless, > 0).
    pub damping_ratio: f64,
}

impl Resonance {
    /// `1/(1 − r² + 2iζr)`, `r = ω T_n/(2π)`: the dynamic amplification of a quasi-static
    /// response, 1 at low frequency.
    pub fn amplification(&self, omega: f64) -> Complex<f64> {
        let r = omega * self.natural_period / std::f64::consts::TAU;
        Complex::new(1.0 - r * r, 2.0 * self.damping_ratio * r).inv()
    }

    fn validate(&self, period: &'static str, damping: &'static str) -> Result<(), ParameterError> {
        check::positive(period, self.natural_period)?;
        check::positive(damping, self.damping_ratio)?;
        Ok(())
    }
}

/// A parametric RAO for users without a table: heave, roll and pitch each a second-order
/// resonance on the quasi-static response of a hull that follows the wave surface.
///
/// With a wave `ζ = a sin(ω t − k(x cos β + y sin β))` (deep water, `k = ω²/g`; β the
/// direction the waves travel towards in the body axes, so β = 180° is head seas, 90° beam
/// seas from starboard, 0° following seas, as in DNV and ITTC), the quasi-static motions at
/// the centre of motion are the elevation and the surface's slopes: heave `H = 1`, pitch
/// `H = i k cos β` (bow down as the slope ahead falls), roll `H = −i k sin β`; each times
/// [`Resonance::amplification`]. Surge, sway and yaw have no restoring force and are not
/// covered (a deck motion asking for them is a [`SeaError::MissingDof`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParametricRao {
    /// Heave.
    pub heave: Resonance,
    /// Roll.
    pub roll: Resonance,
    /// Pitch.
    pub pitch: Resonance,
}

impl ParametricRao {
    /// Check every period and damping ratio (typed error naming it).
    pub(crate) fn validate(&self) -> Result<(), ParameterError> {
        self.heave.validate(
            "ParametricRao heave natural_period (s)",
            "ParametricRao heave damping_ratio",
        )?;
        self.roll.validate(
            "ParametricRao roll natural_period (s)",
            "ParametricRao roll damping_ratio",
        )?;
        self.pitch.validate(
            "ParametricRao pitch natural_period (s)",
            "ParametricRao pitch damping_ratio",
        )
    }
}

impl ResponseOperator for ParametricRao {
    fn response(&self, dof: Dof, omega: f64, heading: f64) -> Option<Complex<f64>> {
        let k = omega * omega / GRAVITY;
        let (s, c) = heading.to_radians().sin_cos();
        let (quasi_static, resonance) = match dof {
            Dof::Heave => (Complex::new(1.0, 0.0), self.heave),
            Dof::Pitch => (Complex::new(0.0, k * c), self.pitch),
            Dof::Roll => (Complex::new(0.0, -k * s), self.roll),
            Dof::Surge | Dof::Sway | Dof::Yaw => return None,
        };
        Some(quasi_static * resonance.amplification(omega))
    }

    fn describe(&self) -> String {
        "ParametricRao".to_string()
    }

    fn validate(&self) -> Result<(), ParameterError> {
        ParametricRao::validate(self)
    }
}

/// One DOF's table: the complex RAO on a grid of headings (sorted, degrees) × frequencies
/// (increasing, rad/s).
#[derive(Debug, Clone, PartialEq)]
struct DofTable {
    dof: Dof,
    headings: Vec<f64>,
    omegas: Vec<f64>,
    /// `values[h * omegas.len() + i]`.
    values: Vec<Complex<f64>>,
}

/// RAOs read from a CSV table (the format of the module docs), interpolated linearly in
/// frequency (held beyond the table's ends) and cyclically in heading, on the complex value.
#[derive(Debug, Clone, PartialEq)]
pub struct RaoTable {
    file: String,
    dofs: Vec<DofTable>,
}

impl RaoTable {
    /// Read the table in `path`.
    pub fn read(path: impl AsRef<Path>) -> Result<Self, SeaError> {
        let (file, text) = csv::read(path.as_ref())?;
        Ok(Self::parse(&file, &text)?)
    }

    /// Parse a table's text; `file` names it in errors.
    pub fn parse(file: &str, text: &str) -> Result<Self, DataError> {
        let t = Table::parse(file, text)?;
        t.check_unique()?;
        for (i, c) in t.columns.iter().enumerate() {
            if !["dof", "heading", "frequency", "amplitude", "phase"].contains(&c.name.as_str()) {
                return Err(t.error(t.header_row, i, Problem::UnknownColumn(c.written.clone())));
            }
        }
        let unit = |name: &str, units: &[(&str, f64)]| -> Result<(usize, f64), DataError> {
            let c = t.find(name)?;
            let given = &t.columns[c].unit;
            units
                .iter()
                .find(|(u, _)| u == given)
                .map(|&(_, f)| (c, f))
                .ok_or_else(|| t.error(t.header_row, c, Problem::UnknownUnit(given.clone())))
        };
        let deg = std::f64::consts::PI / 180.0;
        let dof_col = t.find("dof")?;
        let (heading_col, to_deg) = unit("heading", &[("deg", 1.0), ("rad", 1.0 / deg)])?;
        let (freq_col, to_rad_s) = unit(
            "frequency",
            &[("rad/s", 1.0), ("Hz", std::f64::consts::TAU)],
        )?;
        let (amp_col, rotation) = unit("amplitude", &[("rad/m", 1.0), ("deg/m", deg)])?;
        let (phase_col, to_rad) = unit("phase", &[("rad", 1.0), ("deg", deg)])?;
        // Rows per (DOF, heading as written), in file order.
        let mut blocks: Vec<Block> = Vec::new();
        for row in &t.rows {
            let name = t.text(row, dof_col)?;
            let dof = Dof::from_name(name)
                .ok_or_else(|| t.error(row.0, dof_col, Problem::UnknownDof(name.to_string())))?;
            let heading = t.number(row, heading_col)?;
            if !(0.0..360.0).contains(&(heading * to_deg)) {
                return Err(t.error(row.0, heading_col, Problem::HeadingOutOfRange(heading)));
            }
            let freq = t.number(row, freq_col)?;
            if freq < 0.0 {
                return Err(t.error(row.0, freq_col, Problem::Negative(freq)));
            }
            let amplitude = t.number(row, amp_col)?;
            if amplitude < 0.0 {
                return Err(t.error(row.0, amp_col, Problem::Negative(amplitude)));
            }
            let phase = t.number(row, phase_col)? * to_rad;
            let scale = if dof.is_rotation() { rotation } else { 1.0 };
            let value = Complex::from_polar(amplitude * scale, phase);
            match blocks.iter_mut().find(|b| b.0 == dof && b.1 == heading) {
                Some(b) => {
                    let previous = b.2.last().map_or(f64::NEG_INFINITY, |r| r.1);
                    if freq <= previous {
                        return Err(t.error(
                            row.0,
                            freq_col,
                            Problem::NotIncreasing {
                                previous,
                                value: freq,
                            },
                        ));
                    }
                    b.2.push((row.0, freq, value));
                }
                None => blocks.push((dof, heading, vec![(row.0, freq, value)])),
            }
        }
        if t.rows.is_empty() {
            return Err(t.error_named(
                t.header_row,
                "",
                Problem::TooFewRows { rows: 0, needed: 1 },
            ));
        }
        let mut dofs: Vec<DofTable> = Vec::new();
        for dof in Dof::ALL {
            let mut mine: Vec<_> = blocks.iter().filter(|b| b.0 == dof).collect();
            let Some(first) = mine.first().copied() else {
                continue;
            };
            for b in &mine[1..] {
                same_frequencies(&t, freq_col, first, b)?;
            }
            mine.sort_by(|a, b| a.1.total_cmp(&b.1));
            dofs.push(DofTable {
                dof,
                headings: mine.iter().map(|b| b.1 * to_deg).collect(),
                omegas: first.2.iter().map(|r| r.1 * to_rad_s).collect(),
                values: mine.iter().flat_map(|b| b.2.iter().map(|r| r.2)).collect(),
            });
        }
        Ok(Self {
            file: file.to_string(),
            dofs,
        })
    }

    /// The DOF the table covers.
    pub fn dofs(&self) -> impl Iterator<Item = Dof> + '_ {
        self.dofs.iter().map(|d| d.dof)
    }
}

/// One DOF and heading's rows: (line, frequency, RAO), in file order.
type Block = (Dof, f64, Vec<(usize, f64, Complex<f64>)>);

/// Block `b` lists exactly the frequencies of the DOF's first heading `first`; else the
/// error names the row where they first differ.
fn same_frequencies(t: &Table, freq_col: usize, first: &Block, b: &Block) -> Result<(), DataError> {
    let missing = |row, heading, frequency| {
        t.error(
            row,
            freq_col,
            Problem::MissingFrequency { heading, frequency },
        )
    };
    for i in 0..first.2.len().max(b.2.len()) {
        match (first.2.get(i), b.2.get(i)) {
            (Some(f), Some(r)) if f.1 == r.1 => {}
            // This heading skips the first's frequency (or ends before it).
            (Some(f), Some(r)) if f.1 < r.1 => return Err(missing(r.0, b.1, f.1)),
            (Some(f), None) => return Err(missing(b.2[b.2.len() - 1].0, b.1, f.1)),
            // This heading has a frequency the first lacks.
            (_, Some(r)) => return Err(missing(r.0, first.1, r.1)),
            (None, None) => unreachable!("within the longer block"),
        }
    }
    Ok(())
}

impl DofTable {
    /// Linear interpolation in frequency on heading row `h` (held beyond the ends).
    fn at_heading(&self, h: usize, omega: f64) -> Complex<f64> {
        let n = self.omegas.len();
        let row = &self.values[h * n..(h + 1) * n];
        let i = self.omegas.partition_point(|&w| w <= omega);
        match i {
            0 => row[0],
            i if i == n => row[n - 1],
            i => {
                let (w0, w1) = (self.omegas[i - 1], self.omegas[i]);
                let s = (omega - w0) / (w1 - w0);
                row[i - 1] * (1.0 - s) + row[i] * s
            }
        }
    }

    /// Linear interpolation between the neighbouring headings, around the circle.
    fn at(&self, omega: f64, heading: f64) -> Complex<f64> {
        let m = self.headings.len();
        let beta = heading.rem_euclid(360.0);
        let j = self.headings.partition_point(|&h| h <= beta);
        let (a, b) = ((j + m - 1) % m, j % m);
        let span = (self.headings[b] - self.headings[a]).rem_euclid(360.0);
        if span == 0.0 {
            return self.at_heading(a, omega);
        }
        let s = (beta - self.headings[a]).rem_euclid(360.0) / span;
        self.at_heading(a, omega) * (1.0 - s) + self.at_heading(b, omega) * s
    }
}

impl ResponseOperator for RaoTable {
    fn response(&self, dof: Dof, omega: f64, heading: f64) -> Option<Complex<f64>> {
        let table = self.dofs.iter().find(|d| d.dof == dof)?;
        Some(table.at(omega, heading))
    }

    fn describe(&self) -> String {
        self.file.clone()
    }
}
