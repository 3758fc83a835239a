//! A plant and a study in a TOML file, run without writing Rust: the robust comparison of
//! the base-damping controllers across the file's scenarios and seeds, the recommendation,
//! and the per-run CSV, summaries, box plots and heat maps.
//!
//! `cargo run --release --example design -- examples/plants/table1.toml [--out DIR]`
//! (`examples/plants/` has the Table 1 plant, a 3-link arm on a heave + roll platform and
//! a UR5-class arm on a 6-DOF deck; `docs/studies.md` describes the format).

mod common;
#[path = "common/study.rs"]
mod study_output;

use basedamp::config::Design;
use basedamp::study::StudyOptions;
use clap::Parser;
use std::error::Error;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Compare the base-damping controllers on the plant and study a TOML file describes.
#[derive(Parser)]
#[command(name = "design")]
struct Cli {
    /// The plant and study (TOML).
    #[arg(value_name = "PLANT.toml")]
    file: PathBuf,
    /// Output folder [default: out/design/<file name>].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Worker threads (0: one per core); the results do not depend on it.
    #[arg(long, value_name = "N", default_value_t = 0)]
    threads: usize,
}

/// The achievability table (the damping the arm can add per base mode, issue 23 item 1):
/// built by another part of the crate; until it lands, this hook says so.
fn achievability(_design: &Design) -> Option<String> {
    None
}

/// The tuned gains per controller family (issue 23 item 4): until the tuning lands, the
/// comparison runs the gains written in the file, and this hook says so.
fn tuned_gains(_design: &Design) -> Option<String> {
    None
}

fn run(file: &Path, out: &Path, threads: usize) -> Result<(), Box<dyn Error>> {
    let design = Design::load(file)?;
    println!("{}: {}", file.display(), design.describe());
    println!("scenarios: {}", study_output::describe(&design.space));
    match achievability(&design) {
        Some(table) => println!("{table}"),
        None => println!(
            "achievability: not available yet (the achievability analysis, issue 23 item 1, \
             will print its table here)"
        ),
    }
    match tuned_gains(&design) {
        Some(table) => println!("{table}"),
        None => println!(
            "tuned gains: not available yet (issue 23 item 4); the controllers run with the \
             gains in the file"
        ),
    }
    let options = StudyOptions {
        threads,
        ..StudyOptions::default()
    };
    let started = std::time::Instant::now();
    let results = study_output::run_with_progress(&design.space, design.experiment(), &options)?;
    println!(
        "{} runs ({} diverged), took {:.1} s",
        results.len(),
        results.diverged(),
        started.elapsed().as_secs_f64()
    );
    let written =
        study_output::write_outputs(out, &results.csv(), &|p, b| common::write_atomically(p, b))?;
    let (table, best) = study_output::comparison(&written)?;
    println!(
        "robust comparison across the scenarios, ranked by {}:",
        written.ranking
    );
    print!("{table}");
    let relative = written.ranking.ends_with("/ undamped");
    match best {
        Some((b, p95)) if !relative || p95 < 1.0 => println!(
            "recommendation: {b} (the lowest 95th percentile of {}, {p95:.3}, among the \
             controllers that never diverged)",
            written.ranking
        ),
        Some((b, p95)) => println!(
            "recommendation: keep the undamped controller: the best damping controller, {b}, \
             has a 95th percentile of {p95:.3} times the undamped base motion"
        ),
        None => println!(
            "recommendation: keep the undamped controller: every damping controller diverged \
             in some scenario, or has no values"
        ),
    }
    println!("wrote {} files to {}/", written.files.len(), out.display());
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let out = cli.out.clone().unwrap_or_else(|| {
        let stem = cli
            .file
            .file_stem()
            .map_or("plant".into(), |s| s.to_string_lossy().into_owned());
        PathBuf::from("out/design").join(stem)
    });
    if let Err(e) = common::writable(&out) {
        eprintln!("design: --out {}: {}", out.display(), common::causes(&e));
        return ExitCode::from(2);
    }
    match run(&cli.file, &out, cli.threads) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("design: {}", common::causes(&*e));
            ExitCode::from(2)
        }
    }
}
