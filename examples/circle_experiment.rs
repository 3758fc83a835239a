//! The circle experiment of the paper (Fig. 12): joint 1 sweeps 2π in 3 s with joint 2
//! straight, so the tip should draw a 30 cm circle; the tip is measured in the world frame
//! (base motion counts). Runs with and without the stabilizer, writes CSV and SVG to
//! `out/circle/`, and prints the normalized rms tip error beside the paper's.
//!
//! `cargo run --release --example circle_experiment -- --help` lists the options.

mod common;

use basedamp::experiments::output::{Panel, Series, svg, write_csv};
use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    let cli = match common::parse("circle") {
        Ok(Some(c)) => c,
        Ok(None) => {
            println!(
                "circle_experiment: the paper's circle experiment\n{}",
                common::HELP
            );
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("circle_experiment: {e}\n{}", common::HELP);
            return ExitCode::from(2);
        }
    };
    let started = Instant::now();
    let report = match cli.experiment.circle() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("circle_experiment: {e}");
            return ExitCode::FAILURE;
        }
    };
    let elapsed = started.elapsed();
    println!(
        "Circle experiment, Table 1 plant, {:?} structure, {:?}",
        cli.experiment.structure, cli.experiment.stabilizer.gain
    );
    print!("{}", report.table());
    let (w, s) = (&report.without, &report.with);
    let path = |label: &str,
                color: &'static str,
                dash: &'static str,
                run: &[basedamp::experiments::Sample<2, 1>],
                desired: bool| Series {
        label: label.into(),
        color,
        dash,
        points: run
            .iter()
            .map(|x| {
                if desired {
                    (x.tip_d.x, x.tip_d.y)
                } else {
                    (x.tip.x, x.tip.y)
                }
            })
            .collect(),
    };
    let error = |label: &str,
                 color: &'static str,
                 dash: &'static str,
                 run: &[basedamp::experiments::Sample<2, 1>]| Series {
        label: label.into(),
        color,
        dash,
        points: run
            .iter()
            .map(|x| (x.t, 1e3 * (x.tip - x.tip_d).norm()))
            .collect(),
    };
    let panels = [
        Panel {
            title: "Fig. 12: tip path".into(),
            x_label: "x (m)".into(),
            y_label: "y (m)".into(),
            x_range: None,
            equal_aspect: true,
            series: vec![
                path("desired", "#000000", "", s, true),
                path("with stabilizer", "#c0392b", "6 3", s, false),
                path("without stabilizer", "#1f5fbf", "2 2", w, false),
            ],
        },
        Panel {
            title: "tip error (world frame)".into(),
            x_label: "t (s)".into(),
            y_label: "|tip − desired| (mm)".into(),
            x_range: None,
            equal_aspect: false,
            series: vec![
                error("without stabilizer", "#1f5fbf", "6 3", w),
                error("with stabilizer", "#c0392b", "", s),
            ],
        },
    ];
    let written = std::fs::create_dir_all(&cli.out)
        .and_then(|_| write_csv(&cli.out.join("without_stabilizer.csv"), w))
        .and_then(|_| write_csv(&cli.out.join("with_stabilizer.csv"), s))
        .and_then(|_| std::fs::write(cli.out.join("fig12_tip_path.svg"), svg(&panels)));
    if let Err(e) = written {
        eprintln!("circle_experiment: writing {}: {e}", cli.out.display());
        return ExitCode::FAILURE;
    }
    println!(
        "wrote CSV and SVG figures to {}/ ({:.0} ms for training and both runs)",
        cli.out.display(),
        elapsed.as_secs_f64() * 1e3
    );
    ExitCode::SUCCESS
}
