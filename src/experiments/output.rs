//! Output without plotting dependencies: CSV time series and small SVG line charts.

use crate::analysis::Achievability;
use crate::control::Diagnostics;
use crate::sim::Sample;
use crate::sim::observe::{Columns, write_header, write_row};
use std::fmt::Write as _;
use std::io;
use std::path::Path;

/// Write a run as CSV, one row per sample, with a header naming each column and its unit:
/// `t (s)`, joint angles `q`, desired angles `q_d`, errors `e` (rad), base coordinates
/// `x_b` and rates `xd_b` (SI: m, m/s for translations; rad, rad/s for rotations), the
/// controller's command `tau_cmd` and the applied torque `tau` (N m), the controller's
/// diagnostics ([`Diagnostics::COLUMNS`]: the stabilizer's `u_f` (rad/s²) for the composite
/// controller), the base excitation `f_d` (N or N m), and the tip and desired tip
/// (m, world frame); with [`Columns::TruthAndSeen`], what the controller saw after them.
pub fn write_csv<const N: usize, const P: usize, D: Diagnostics>(
    path: &Path,
    samples: &[Sample<N, P, D>],
    columns: Columns,
) -> io::Result<()> {
    std::fs::write(path, csv(samples, columns))
}

/// The CSV text [`write_csv`] writes (the format [`crate::sim::observe::CsvLog`] streams).
pub fn csv<const N: usize, const P: usize, D: Diagnostics>(
    samples: &[Sample<N, P, D>],
    columns: Columns,
) -> String {
    let mut out = Vec::new();
    // Writing into memory cannot fail.
    let _ = write_header::<N, P, D>(&mut out, columns);
    for x in samples {
        let _ = write_row(&mut out, x, columns);
    }
    String::from_utf8(out).unwrap_or_default()
}

/// One data series of a chart.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// SVG colour.
    pub color: &'static str,
    /// Dash pattern (`""` for solid).
    pub dash: &'static str,
    /// Points.
    pub points: Vec<(f64, f64)>,
}

/// One chart panel.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Title.
    pub title: String,
    /// Axis labels.
    pub x_label: String,
    /// Axis labels.
    pub y_label: String,
    /// The x range to show (the data are clipped to it); `None` for all.
    pub x_range: Option<(f64, f64)>,
    /// Equal scales on both axes (for paths in the plane).
    pub equal_aspect: bool,
    /// The series.
    pub series: Vec<Series>,
}

impl Series {
    /// The points `f(sample)` of one run.
    pub fn of_run<const N: usize, const P: usize, D>(
        label: &str,
        color: &'static str,
        dash: &'static str,
        run: &[Sample<N, P, D>],
        f: impl Fn(&Sample<N, P, D>) -> (f64, f64),
    ) -> Self {
        Self {
            label: label.into(),
            color,
            dash,
            points: run.iter().map(f).collect(),
        }
    }
}

impl Panel {
    /// One quantity `f` over time for a run without (dashed blue) and with (red) the
    /// stabilizer, over `x_range` (all of it for `None`).
    pub fn without_with<const N: usize, const P: usize, D>(
        title: &str,
        y_label: &str,
        x_range: Option<(f64, f64)>,
        without: &[Sample<N, P, D>],
        with: &[Sample<N, P, D>],
        f: impl Fn(&Sample<N, P, D>) -> f64,
    ) -> Self {
        let over_time = |s: &Sample<N, P, D>| (s.t, f(s));
        Self {
            title: title.into(),
            x_label: "t (s)".into(),
            y_label: y_label.into(),
            x_range,
            equal_aspect: false,
            series: vec![
                Series::of_run("without stabilizer", "#1f5fbf", "6 3", without, over_time),
                Series::of_run("with stabilizer", "#c0392b", "", with, over_time),
            ],
        }
    }
}

/// The colours of successive base modes in the achievability plots.
const MODE_COLORS: [&str; 6] = [
    "#1f5fbf", "#c0392b", "#27ae60", "#8e44ad", "#d35400", "#7f8c8d",
];

impl Panel {
    /// The frontier between base damping and joint motion at one posture: the damping
    /// ratio each base mode reaches within the limits of `a` as the joint-motion budget
    /// runs over `budgets` (rad) ([`Achievability::frontier`]).
    pub fn damping_frontier<const N: usize, const P: usize>(
        a: &Achievability<N, P>,
        budgets: &[f64],
    ) -> Self {
        let frontier: Vec<Vec<f64>> = budgets.iter().map(|b| a.frontier(*b)).collect();
        Self {
            title: "achievable base damping against the joint-motion budget".into(),
            x_label: "joint-motion budget (rad)".into(),
            y_label: "damping ratio ζ".into(),
            x_range: None,
            equal_aspect: false,
            series: (0..a.modes.len())
                .map(|m| Series {
                    label: format!("mode {} ({:.1} rad/s)", m + 1, a.modes[m].natural_frequency),
                    color: MODE_COLORS[m % MODE_COLORS.len()],
                    dash: "",
                    points: budgets
                        .iter()
                        .zip(&frontier)
                        .map(|(b, z)| (*b, z[m]))
                        .collect(),
                })
                .collect(),
        }
    }

    /// The damping each base mode reaches over a posture scan ([`crate::analysis::scan`]),
    /// against the posture coordinate `coordinate` gives (labelled `x_label`).
    pub fn damping_scan<const N: usize, const P: usize>(
        scan: &[Achievability<N, P>],
        x_label: &str,
        coordinate: impl Fn(&nalgebra::SVector<f64, N>) -> f64,
    ) -> Self {
        let modes = scan.first().map_or(0, |a| a.modes.len());
        Self {
            title: "achievable base damping over the postures".into(),
            x_label: x_label.into(),
            y_label: "damping ratio ζ".into(),
            x_range: None,
            equal_aspect: false,
            series: (0..modes)
                .map(|m| Series {
                    label: format!("mode {}", m + 1),
                    color: MODE_COLORS[m % MODE_COLORS.len()],
                    dash: "",
                    points: scan
                        .iter()
                        .map(|a| (coordinate(&a.posture), a.damping()[m].0))
                        .collect(),
                })
                .collect(),
        }
    }
}

const W: f64 = 760.0;
const H: f64 = 260.0;
const ML: f64 = 80.0;
const MR: f64 = 20.0;
const MT: f64 = 30.0;
const MB: f64 = 45.0;

/// Render panels stacked vertically as one SVG document.
pub fn svg(panels: &[Panel]) -> String {
    let mut s = String::new();
    let total = H * panels.len() as f64;
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{total}" viewBox="0 0 {W} {total}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    for (k, p) in panels.iter().enumerate() {
        panel(&mut s, p, k as f64 * H);
    }
    s.push_str("</svg>\n");
    s
}

/// At most about six round ticks in `[lo, hi]`, counted by index so that a span near the
/// floating-point resolution of its ends cannot loop (the caller widens such spans).
fn nice_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = hi - lo;
    if !(span > 0.0 && span.is_finite()) {
        return Vec::new();
    }
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= 6.0)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil();
    (0..8)
        .map(|k| (first + k as f64) * step)
        .take_while(|t| *t <= hi + 1e-9 * step)
        .map(|t| if t.abs() < 1e-12 * step { 0.0 } else { t })
        .collect()
}

/// `(lo, hi)` widened to a span the axis can show: at least 1e-9 of the ends' magnitude
/// (and of 1), centred where it was.
pub(crate) fn usable_range(lo: f64, hi: f64) -> (f64, f64) {
    let min_span = 1e-9 * lo.abs().max(hi.abs()).max(1.0);
    if hi - lo >= min_span {
        (lo, hi)
    } else {
        let c = 0.5 * (lo + hi);
        (c - min_span, c + min_span)
    }
}

/// Horizontal grid lines at the nice ticks of `[y0, y1]`, each labelled left of a plot area
/// `left` from the edge and `width` wide; `sy` maps a value to its pixel row.
pub(crate) fn y_grid(
    s: &mut String,
    (y0, y1): (f64, f64),
    sy: impl Fn(f64) -> f64,
    left: f64,
    width: f64,
) {
    for t in nice_ticks(y0, y1) {
        let _ = writeln!(
            s,
            r##"<line x1="{left}" y1="{0}" x2="{1}" y2="{0}" stroke="#ddd"/><text x="{2}" y="{3}" text-anchor="end">{4}</text>"##,
            sy(t),
            left + width,
            left - 6.0,
            sy(t) + 4.0,
            fmt_tick(t)
        );
    }
}

fn panel(s: &mut String, p: &Panel, top: f64) {
    let pts = |se: &Series| -> Vec<(f64, f64)> {
        se.points
            .iter()
            .copied()
            .filter(|(x, y)| {
                x.is_finite() && y.is_finite() && p.x_range.is_none_or(|(a, b)| *x >= a && *x <= b)
            })
            .collect()
    };
    let all: Vec<(f64, f64)> = p.series.iter().flat_map(pts).collect();
    if all.is_empty() {
        return;
    }
    let (mut x0, mut x1) = p.x_range.unwrap_or_else(|| {
        all.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (x, _)| {
                (a.min(*x), b.max(*x))
            })
    });
    let (mut y0, mut y1) = all
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (_, y)| {
            (a.min(*y), b.max(*y))
        });
    if y1 - y0 < 1e-15 {
        y0 -= 1.0;
        y1 += 1.0;
    }
    (x0, x1) = usable_range(x0, x1);
    (y0, y1) = usable_range(y0, y1);
    let pad = 0.05 * (y1 - y0);
    y0 -= pad;
    y1 += pad;
    let (pw, ph) = (W - ML - MR, H - MT - MB);
    if p.equal_aspect {
        // Widen the range of the axis that needs it so that one unit is as long on both.
        let scale = ((x1 - x0) / pw).max((y1 - y0) / ph);
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        (x0, x1) = (cx - 0.5 * scale * pw, cx + 0.5 * scale * pw);
        (y0, y1) = (cy - 0.5 * scale * ph, cy + 0.5 * scale * ph);
    }
    let sx = |x: f64| ML + (x - x0) / (x1 - x0) * pw;
    let sy = |y: f64| top + MT + (1.0 - (y - y0) / (y1 - y0)) * ph;
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" font-size="14" font-weight="bold">{}</text>"#,
        ML,
        top + 18.0,
        p.title
    );
    let _ = writeln!(
        s,
        r##"<rect x="{ML}" y="{}" width="{pw}" height="{ph}" fill="none" stroke="#444"/>"##,
        top + MT
    );
    for t in nice_ticks(x0, x1) {
        let _ = writeln!(
            s,
            r##"<line x1="{0}" y1="{1}" x2="{0}" y2="{2}" stroke="#ddd"/><text x="{0}" y="{3}" text-anchor="middle">{4}</text>"##,
            sx(t),
            top + MT,
            top + MT + ph,
            top + MT + ph + 16.0,
            fmt_tick(t)
        );
    }
    y_grid(s, (y0, y1), sy, ML, pw);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
        ML + pw / 2.0,
        top + H - 8.0,
        p.x_label
    );
    let _ = writeln!(
        s,
        r#"<text x="16" y="{0}" text-anchor="middle" transform="rotate(-90 16 {0})">{1}</text>"#,
        top + MT + ph / 2.0,
        p.y_label
    );
    // The legend's box, drawn after the curves so that it never hides behind them, with a
    // translucent white background so that it never hides a curve entirely.
    let mut legend = String::new();
    for (k, se) in p.series.iter().enumerate() {
        let path: Vec<String> = pts(se)
            .iter()
            .map(|(x, y)| format!("{:.2},{:.2}", sx(*x), sy(*y)))
            .collect();
        let _ = writeln!(
            s,
            r#"<polyline fill="none" stroke="{}" stroke-width="1.4" stroke-dasharray="{}" points="{}"/>"#,
            se.color,
            se.dash,
            path.join(" ")
        );
        let ly = top + MT + 14.0 + 16.0 * k as f64;
        let _ = writeln!(
            legend,
            r#"<line x1="{0}" y1="{1}" x2="{2}" y2="{1}" stroke="{3}" stroke-width="2" stroke-dasharray="{4}"/><text x="{5}" y="{6}">{7}</text>"#,
            ML + pw - 170.0,
            ly,
            ML + pw - 145.0,
            se.color,
            se.dash,
            ML + pw - 140.0,
            ly + 4.0,
            se.label
        );
    }
    if !p.series.is_empty() {
        let _ = writeln!(
            s,
            r##"<rect x="{}" y="{}" width="165" height="{}" fill="white" fill-opacity="0.85" stroke="#999"/>"##,
            ML + pw - 175.0,
            top + MT + 4.0,
            16.0 * p.series.len() as f64 + 4.0
        );
    }
    s.push_str(&legend);
}

fn fmt_tick(t: f64) -> String {
    let a = t.abs();
    if a != 0.0 && !(1e-3..1e4).contains(&a) {
        format!("{t:.1e}")
    } else {
        format!("{}", (t * 1e6).round() / 1e6)
    }
}
