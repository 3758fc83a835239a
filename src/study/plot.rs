//! SVG plots of a study: box plots per group, a heat map over two parameters. Plain SVG
//! text, the axes drawn as [`crate::experiments::output`] draws its charts.

use super::Statistics;
use crate::experiments::output::{usable_range, y_grid};
use std::fmt::Write as _;

const W: f64 = 760.0;
const H: f64 = 360.0;
const ML: f64 = 90.0;
const MR: f64 = 20.0;
const MT: f64 = 36.0;
const MB: f64 = 60.0;

/// Text safe inside SVG.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn header(s: &mut String, height: f64, title: &str) {
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{height}" viewBox="0 0 {W} {height}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{ML}" y="20" font-size="14" font-weight="bold">{}</text>"#,
        escape(title)
    );
}

/// Box plots of one metric, a box per group (a controller): the box from the 25th to the
/// 75th percentile with the median across it, whiskers to the 5th and 95th percentiles,
/// the extremes as dots, the mean as a diamond; the label carries the group's runs and
/// divergences. Groups without statistics (every run diverged) get their label alone.
pub fn box_plot(
    title: &str,
    y_label: &str,
    groups: &[(String, Option<Statistics>, usize)],
) -> String {
    let mut s = String::new();
    header(&mut s, H, title);
    let stats: Vec<&Statistics> = groups.iter().filter_map(|g| g.1.as_ref()).collect();
    let lo = stats.iter().map(|st| st.min).fold(f64::INFINITY, f64::min);
    let hi = stats
        .iter()
        .map(|st| st.max)
        .fold(f64::NEG_INFINITY, f64::max);
    let (pw, ph) = (W - ML - MR, H - MT - MB);
    let _ = writeln!(
        s,
        r##"<rect x="{ML}" y="{MT}" width="{pw}" height="{ph}" fill="none" stroke="#444"/>"##
    );
    let (y0, y1) = if lo.is_finite() {
        usable_range(lo, hi)
    } else {
        (0.0, 1.0)
    };
    let pad = 0.05 * (y1 - y0);
    let (y0, y1) = (y0 - pad, y1 + pad);
    let sy = |y: f64| MT + (1.0 - (y - y0) / (y1 - y0)) * ph;
    y_grid(&mut s, (y0, y1), sy, ML, pw);
    let _ = writeln!(
        s,
        r#"<text x="16" y="{0}" text-anchor="middle" transform="rotate(-90 16 {0})">{1}</text>"#,
        MT + ph / 2.0,
        escape(y_label)
    );
    let slot = pw / groups.len().max(1) as f64;
    for (k, (label, st, diverged)) in groups.iter().enumerate() {
        let cx = ML + slot * (k as f64 + 0.5);
        let half = (0.3 * slot).min(40.0);
        if let Some(st) = st {
            let [p5, p25, p50, p75, p95] = st.percentiles.map(sy);
            let _ = writeln!(
                s,
                r##"<line x1="{cx}" y1="{p95}" x2="{cx}" y2="{p75}" stroke="#333"/><line x1="{cx}" y1="{p25}" x2="{cx}" y2="{p5}" stroke="#333"/><line x1="{0}" y1="{p95}" x2="{1}" y2="{p95}" stroke="#333"/><line x1="{0}" y1="{p5}" x2="{1}" y2="{p5}" stroke="#333"/>"##,
                cx - half / 2.0,
                cx + half / 2.0
            );
            let _ = writeln!(
                s,
                r##"<rect x="{}" y="{p75}" width="{}" height="{}" fill="#9ecae1" stroke="#1f5fbf"/><line x1="{}" y1="{p50}" x2="{}" y2="{p50}" stroke="#c0392b" stroke-width="2"/>"##,
                cx - half,
                2.0 * half,
                (p25 - p75).max(0.5),
                cx - half,
                cx + half
            );
            for v in [st.min, st.max] {
                let _ = writeln!(
                    s,
                    r##"<circle cx="{cx}" cy="{}" r="2" fill="#333"/>"##,
                    sy(v)
                );
            }
            let m = sy(st.mean);
            let _ = writeln!(
                s,
                r##"<path d="M{cx},{} l4,4 l-4,4 l-4,-4 z" fill="#333"/>"##,
                m - 4.0
            );
        }
        let n = st.map_or(0, |st| st.n);
        let _ = writeln!(
            s,
            r#"<text x="{cx}" y="{}" text-anchor="middle">{}</text><text x="{cx}" y="{}" text-anchor="middle" font-size="10">n={n}, diverged {diverged}</text>"#,
            MT + ph + 16.0,
            escape(label),
            MT + ph + 30.0
        );
    }
    s.push_str("</svg>\n");
    s
}

/// A colour on a blue–yellow scale for `u` in `[0, 1]`.
fn colour(u: f64) -> String {
    let u = u.clamp(0.0, 1.0);
    let stops = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let x = u * (stops.len() - 1) as f64;
    let i = (x.floor() as usize).min(stops.len() - 2);
    let f = x - i as f64;
    let mix = |a: f64, b: f64| (a + f * (b - a)).round() as u8;
    let (a, b) = (stops[i], stops[i + 1]);
    format!(
        "#{:02x}{:02x}{:02x}",
        mix(a.0, b.0),
        mix(a.1, b.1),
        mix(a.2, b.2)
    )
}

/// A heat map of one value (a metric's mean) over two parameters: `x` levels across,
/// `y` levels up, `values[iy][ix]` (`None` for a cell without a value, drawn grey), each
/// cell labelled with its value, and the colour scale's ends.
pub fn heat_map(
    title: &str,
    (x_name, x_levels): (&str, &[String]),
    (y_name, y_levels): (&str, &[String]),
    values: &[Vec<Option<f64>>],
) -> String {
    let mut s = String::new();
    header(&mut s, H, title);
    let finite = values
        .iter()
        .flatten()
        .flatten()
        .copied()
        .filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let (pw, ph) = (W - ML - MR - 80.0, H - MT - MB);
    let (nx, ny) = (x_levels.len().max(1), y_levels.len().max(1));
    let (cw, chh) = (pw / nx as f64, ph / ny as f64);
    for (iy, row) in values.iter().enumerate().take(ny) {
        for (ix, v) in row.iter().enumerate().take(nx) {
            let x = ML + cw * ix as f64;
            let y = MT + ph - chh * (iy as f64 + 1.0);
            let (fill, text) = match v {
                Some(v) if v.is_finite() => {
                    let u = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
                    (colour(u), format!("{v:.3e}"))
                }
                _ => ("#bbbbbb".to_string(), "—".to_string()),
            };
            let _ = writeln!(
                s,
                r##"<rect x="{x}" y="{y}" width="{cw}" height="{chh}" fill="{fill}" stroke="white"/><text x="{}" y="{}" text-anchor="middle" font-size="11" fill="#000" stroke="white" stroke-width="0.3">{text}</text>"##,
                x + cw / 2.0,
                y + chh / 2.0 + 4.0
            );
        }
    }
    for (ix, l) in x_levels.iter().enumerate() {
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
            ML + cw * (ix as f64 + 0.5),
            MT + ph + 16.0,
            escape(l)
        );
    }
    for (iy, l) in y_levels.iter().enumerate() {
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" text-anchor="end">{}</text>"#,
            ML - 6.0,
            MT + ph - chh * (iy as f64 + 0.5) + 4.0,
            escape(l)
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="16" y="{0}" text-anchor="middle" transform="rotate(-90 16 {0})">{1}</text>"#,
        MT + ph / 2.0,
        escape(y_name)
    );
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
        ML + pw / 2.0,
        H - 14.0,
        escape(x_name)
    );
    // The scale: its ends.
    let sx = ML + pw + 20.0;
    for k in 0..10 {
        let _ = writeln!(
            s,
            r#"<rect x="{sx}" y="{}" width="20" height="{}" fill="{}"/>"#,
            MT + ph * (1.0 - (k + 1) as f64 / 10.0),
            ph / 10.0,
            colour((k as f64 + 0.5) / 10.0)
        );
    }
    if lo.is_finite() {
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}">{hi:.2e}</text><text x="{0}" y="{}">{lo:.2e}</text>"#,
            sx,
            MT - 4.0,
            MT + ph + 14.0
        );
    }
    s.push_str("</svg>\n");
    s
}
