//! The step-pulse experiment of the paper (Figs. 8–11): the Table 1 plant under the
//! composite controller (ANFIS-trained fuzzy tracking plus the boundary-layer stabilizer),
//! with and without the stabilizer. Writes CSV time series and SVG plots to `out/step/`
//! and prints the paper's metrics beside the paper's own figures.
//!
//! `cargo run --release --example step_experiment -- --help` lists the options.

mod common;

use basedamp::experiments::output::Panel;
use basedamp::experiments::{PaperExperiment, Report};
use common::{pair, series};

fn figures(r: &Report) -> Vec<(&'static str, Vec<Panel>)> {
    let zooms = [
        (None, "(a) 0–10 s"),
        (Some((6.0, 6.25)), "(b) 6–6.25 s"),
        (Some((7.0, 7.25)), "(c) 7–7.25 s"),
        (Some((8.0, 8.25)), "(d) 8–8.25 s"),
        (Some((6.25, 7.0)), "(e) 6.25–7 s"),
    ];
    let reference = Panel {
        title: "Fig. 8: desired step pulse".into(),
        x_label: "t (s)".into(),
        y_label: "q_d (rad)".into(),
        x_range: None,
        equal_aspect: false,
        series: vec![
            series("link 1", "#1f5fbf", "", &r.with, |x| (x.t, x.q_d[0])),
            series("link 2", "#c0392b", "6 3", &r.with, |x| (x.t, x.q_d[1])),
        ],
    };
    vec![
        ("fig8_reference.svg", vec![reference]),
        (
            "fig9_link1_error.svg",
            vec![
                pair("Fig. 9: link 1 tracking error", "e1 (rad)", None, r, |x| {
                    x.error()[0]
                }),
                pair(
                    "Fig. 9(b): link 1, 0–3 s",
                    "e1 (rad)",
                    Some((0.0, 3.0)),
                    r,
                    |x| x.error()[0],
                ),
            ],
        ),
        (
            "fig10_link2_error.svg",
            vec![
                pair("Fig. 10: link 2 tracking error", "e2 (rad)", None, r, |x| {
                    x.error()[1]
                }),
                pair(
                    "Fig. 10(b): link 2, 5–8 s",
                    "e2 (rad)",
                    Some((5.0, 8.0)),
                    r,
                    |x| x.error()[1],
                ),
            ],
        ),
        (
            "fig11_base.svg",
            zooms
                .iter()
                .map(|(range, t)| {
                    pair(
                        &format!("Fig. 11{t}: base displacement"),
                        "x_b (mm)",
                        *range,
                        r,
                        |x| 1e3 * x.state.xb[0],
                    )
                })
                .collect(),
        ),
    ]
}

fn main() -> std::process::ExitCode {
    common::run(
        "step",
        "Step-pulse experiment",
        PaperExperiment::step,
        figures,
    )
}
