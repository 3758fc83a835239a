//! The step-pulse experiment of the paper (Figs. 8–11): the Table 1 plant under the
//! composite controller (ANFIS-trained fuzzy tracking plus the boundary-layer stabilizer),
//! with and without the stabilizer. Writes CSV time series and SVG plots to `out/step/`
//! and prints the paper's metrics beside the paper's own figures.
//!
//! `cargo run --release --example step_experiment -- --help` lists the options.

mod common;

use basedamp::experiments::Sample;
use basedamp::experiments::output::{Panel, Series, svg, write_csv};
use std::process::ExitCode;
use std::time::Instant;

fn series(
    label: &str,
    color: &'static str,
    dash: &'static str,
    s: &[Sample<2, 1>],
    f: impl Fn(&Sample<2, 1>) -> f64,
) -> Series {
    Series {
        label: label.into(),
        color,
        dash,
        points: s.iter().map(|x| (x.t, f(x))).collect(),
    }
}

fn pair(
    title: &str,
    y: &str,
    range: Option<(f64, f64)>,
    without: &[Sample<2, 1>],
    with: &[Sample<2, 1>],
    f: impl Fn(&Sample<2, 1>) -> f64 + Copy,
) -> Panel {
    Panel {
        title: title.into(),
        x_label: "t (s)".into(),
        y_label: y.into(),
        x_range: range,
        equal_aspect: false,
        series: vec![
            series("without stabilizer", "#1f5fbf", "6 3", without, f),
            series("with stabilizer", "#c0392b", "", with, f),
        ],
    }
}

fn main() -> ExitCode {
    let cli = match common::parse("step") {
        Ok(Some(c)) => c,
        Ok(None) => {
            println!(
                "step_experiment: the paper's step-pulse experiment\n{}",
                common::HELP
            );
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("step_experiment: {e}\n{}", common::HELP);
            return ExitCode::from(2);
        }
    };
    let started = Instant::now();
    let report = match cli.experiment.step() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("step_experiment: {e}");
            return ExitCode::FAILURE;
        }
    };
    let elapsed = started.elapsed();
    println!(
        "Step-pulse experiment, Table 1 plant, {:?} structure, {:?}",
        cli.experiment.structure, cli.experiment.stabilizer.gain
    );
    print!("{}", report.table());
    let (w, s) = (&report.without, &report.with);
    let figures = [
        (
            "fig9_link1_error.svg",
            vec![
                pair(
                    "Fig. 9: link 1 tracking error",
                    "e1 (rad)",
                    None,
                    w,
                    s,
                    |x| x.error()[0],
                ),
                pair(
                    "Fig. 9(b): link 1, 0–3 s",
                    "e1 (rad)",
                    Some((0.0, 3.0)),
                    w,
                    s,
                    |x| x.error()[0],
                ),
            ],
        ),
        (
            "fig10_link2_error.svg",
            vec![
                pair(
                    "Fig. 10: link 2 tracking error",
                    "e2 (rad)",
                    None,
                    w,
                    s,
                    |x| x.error()[1],
                ),
                pair(
                    "Fig. 10(b): link 2, 5–8 s",
                    "e2 (rad)",
                    Some((5.0, 8.0)),
                    w,
                    s,
                    |x| x.error()[1],
                ),
            ],
        ),
        (
            "fig11_base.svg",
            [
                (None, "(a) 0–10 s"),
                (Some((6.0, 6.25)), "(b) 6–6.25 s"),
                (Some((7.0, 7.25)), "(c) 7–7.25 s"),
                (Some((8.0, 8.25)), "(d) 8–8.25 s"),
                (Some((6.25, 7.0)), "(e) 6.25–7 s"),
            ]
            .iter()
            .map(|(r, t)| {
                pair(
                    &format!("Fig. 11{t}: base displacement"),
                    "x_b (mm)",
                    *r,
                    w,
                    s,
                    |x| 1e3 * x.state.xb[0],
                )
            })
            .collect(),
        ),
        (
            "fig8_reference.svg",
            vec![Panel {
                title: "Fig. 8: desired step pulse".into(),
                x_label: "t (s)".into(),
                y_label: "q_d (rad)".into(),
                x_range: None,
                equal_aspect: false,
                series: vec![
                    series("link 1", "#1f5fbf", "", s, |x| x.q_d[0]),
                    series("link 2", "#c0392b", "6 3", s, |x| x.q_d[1]),
                ],
            }],
        ),
    ];
    let written = std::fs::create_dir_all(&cli.out)
        .and_then(|_| write_csv(&cli.out.join("without_stabilizer.csv"), w))
        .and_then(|_| write_csv(&cli.out.join("with_stabilizer.csv"), s))
        .and_then(|_| {
            figures
                .iter()
                .try_for_each(|(name, panels)| std::fs::write(cli.out.join(name), svg(panels)))
        });
    if let Err(e) = written {
        eprintln!("step_experiment: writing {}: {e}", cli.out.display());
        return ExitCode::FAILURE;
    }
    println!(
        "wrote CSV and SVG figures to {}/ ({:.0} ms for training and both runs)",
        cli.out.display(),
        elapsed.as_secs_f64() * 1e3
    );
    ExitCode::SUCCESS
}
