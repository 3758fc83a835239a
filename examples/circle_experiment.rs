//! The circle experiment of the paper (Fig. 12): joint 1 sweeps 2π in 3 s with joint 2
//! straight, so the tip should draw a 30 cm circle; the tip is measured in the world frame
//! (base motion counts). Runs with and without the stabilizer, writes CSV and SVG to
//! `out/circle/`, and prints the normalized rms tip error beside the paper's.
//!
//! `cargo run --release --example circle_experiment -- --help` lists the options.

mod common;

use basedamp::experiments::output::Panel;
use basedamp::experiments::{PaperExperiment, Report};
use common::{pair, series};

fn figures(r: &Report) -> Vec<(&'static str, Vec<Panel>)> {
    let path = Panel {
        title: "Fig. 12: tip path".into(),
        x_label: "x (m)".into(),
        y_label: "y (m)".into(),
        x_range: None,
        equal_aspect: true,
        series: vec![
            series("desired", "#000000", "", &r.with, |x| {
                (x.tip_d.x, x.tip_d.y)
            }),
            series("with stabilizer", "#c0392b", "6 3", &r.with, |x| {
                (x.tip.x, x.tip.y)
            }),
            series("without stabilizer", "#1f5fbf", "2 2", &r.without, |x| {
                (x.tip.x, x.tip.y)
            }),
        ],
    };
    let error = pair(
        "tip error (world frame)",
        "|tip − desired| (mm)",
        None,
        r,
        |x| 1e3 * (x.tip - x.tip_d).norm(),
    );
    vec![("fig12_tip_path.svg", vec![path, error])]
}

fn main() -> std::process::ExitCode {
    common::run(
        "circle",
        "Circle experiment",
        PaperExperiment::circle,
        figures,
    )
}
