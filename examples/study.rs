//! A study of the step experiment on Table 1's test bed under a JONSWAP sea state: a grid
//! over controller, significant wave height and peak period, times Monte Carlo seeds, run
//! in parallel (or as one shard of many), each run's metrics streamed; writes the per-run
//! CSV and, for a whole study, the summaries, box plots and heat maps, and prints the
//! comparison of the controllers.
//!
//! `cargo run --release --example study -- run --seeds 5 --duration 2` (a shard:
//! `run --shard 2/8`, then `merge --out DIR FILES…`; `docs/studies.md` has the scripts for
//! a Slurm job array and GNU parallel). `-- --help` lists the options.

mod common;
#[path = "common/study.rs"]
mod study_output;

use basedamp::model::SeedPaper;
use basedamp::sim::LoopOptions;
use basedamp::study::{
    Axis, BaseRateSource, ControllerFamily, ControllerSpec, Limits, PlanarPlant, ScenarioSpace,
    SeaState, Shard, StepStudy, StudyError, StudyOptions, merge_csv,
};
use clap::{Args, Parser, Subcommand};
use nalgebra::{SVector, Vector1, Vector2};
use std::error::Error;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Studies of the step experiment on Table 1's test bed under a sea state.
#[derive(Parser)]
#[command(name = "study")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the study, or one shard of it.
    Run(RunArgs),
    /// Merge the per-run CSVs of all shards into the whole study's, and write its summaries
    /// and plots.
    Merge {
        /// Output folder (runs.csv, summaries, plots).
        #[arg(long, value_name = "DIR", default_value = "out/study")]
        out: PathBuf,
        /// The shards' CSV files, in any order.
        #[arg(required = true, value_name = "FILE")]
        files: Vec<PathBuf>,
    },
}

#[derive(Args)]
struct RunArgs {
    /// Worker threads (0: one per core); the results do not depend on it.
    #[arg(long, value_name = "N", default_value_t = 0)]
    threads: usize,
    /// Run only shard K of N (1-based), writing runs_shard_K_of_N.csv.
    #[arg(long, value_name = "K/N", value_parser = |s: &str| Shard::parse(s).map_err(|e| e.to_string()))]
    shard: Option<Shard>,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "out/study")]
    out: PathBuf,
    /// Monte Carlo seeds per grid point (whole number).
    #[arg(long, value_name = "N", default_value_t = 5)]
    seeds: usize,
    /// Seed the Monte Carlo seeds are drawn from (whole number).
    #[arg(long, value_name = "N", default_value_t = 1)]
    base_seed: u64,
    /// Length of each run (s).
    #[arg(long, value_name = "S", value_parser = common::finite, default_value_t = 10.0)]
    duration: f64,
    /// Significant wave heights (m), comma-separated.
    #[arg(long, value_name = "HS,…", value_parser = common::finite,
        value_delimiter = ',', default_value = "0.01,0.05,0.1,0.2")]
    hs: Vec<f64>,
    /// Peak periods (s), comma-separated.
    #[arg(long, value_name = "TP,…", value_parser = common::finite,
        value_delimiter = ',', default_value = "1")]
    tp: Vec<f64>,
    /// Controllers, comma-separated, of: undamped, stabilizer (relative rate, ζ 0.3), paper
    /// (the paper's rate, ζ 0.3), addon, lqr.
    #[arg(
        long,
        value_name = "NAME,…",
        value_delimiter = ',',
        default_value = "undamped,stabilizer,paper,lqr"
    )]
    controllers: Vec<String>,
    /// Largest memory for the results (MB); a larger study is refused before it starts.
    #[arg(long, value_name = "MB", value_parser = common::finite, default_value_t = 1024.0)]
    memory_limit: f64,
}

/// The controllers the built-in study knows.
fn controller(name: &str) -> Option<ControllerFamily> {
    Some(match name {
        "undamped" => ControllerFamily::Undamped,
        "stabilizer" => ControllerFamily::Stabilizer {
            zeta: 0.3,
            relative_rate: true,
        },
        "paper" => ControllerFamily::Stabilizer {
            zeta: 0.3,
            relative_rate: false,
        },
        "addon" => ControllerFamily::AddOn {
            zeta: 0.3,
            relative_rate: true,
        },
        "lqr" => ControllerFamily::Lqr {
            base: 1e4,
            base_rate: 1e2,
        },
        _ => return None,
    })
}

/// Table 1's plant on the test bed (10 ms lag, one sample's delay, a 0.1 mm base sensor
/// and its filtered difference at 60 rad/s), a 0.2 rad pulse on both joints about
/// (0.4, 0.6) rad every 2 s, under a JONSWAP sea (γ 3.3, 200 N per metre of wave, 256
/// components).
fn experiment(a: &RunArgs) -> Result<StepStudy<PlanarPlant<2, 1>, 2, 1>, Box<dyn Error>> {
    let p = SeedPaper::default().build()?;
    let mut s = StepStudy::new(PlanarPlant {
        links: *p.links(),
        base: *p.base(),
        gravity: p.gravity(),
        posture: Vector2::new(0.4, 0.6),
    })?;
    s.testbed.timing = LoopOptions {
        duration: a.duration,
        ..LoopOptions::default()
    };
    s.testbed.actuators.lag = SVector::repeat(0.01);
    s.testbed.actuators.delay = 1;
    s.testbed.sensors.base_noise = 1e-4;
    s.testbed.sensors.base_rate = None;
    s.base_rate = BaseRateSource::FilteredDifference(60.0);
    s.sea = Some(SeaState {
        hs: a.hs[0],
        tp: a.tp[0],
        gamma: 3.3,
        force_per_metre: Vector1::new(200.0),
        components: 256,
        directions: vec![],
    });
    s.controllers = a
        .controllers
        .iter()
        .map(|name| {
            let family = controller(name).ok_or_else(|| {
                format!(
                    "--controllers: '{name}' is not one of undamped, stabilizer, paper, addon, lqr"
                )
            })?;
            Ok(ControllerSpec {
                name: name.clone(),
                family,
            })
        })
        .collect::<Result<_, String>>()?;
    Ok(s)
}

fn space(a: &RunArgs) -> Result<ScenarioSpace, StudyError> {
    let names: Vec<&str> = a.controllers.iter().map(String::as_str).collect();
    ScenarioSpace::new(
        vec![
            Axis::labels("controller", &names)?,
            Axis::numbers("hs", &a.hs)?,
            Axis::numbers("tp", &a.tp)?,
        ],
        a.seeds,
        a.base_seed,
    )
}

fn write(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    common::write_atomically(path, bytes)
}

/// The study the options describe, checked whole before any run (a refusal exits 2).
type Prepared = (StepStudy<PlanarPlant<2, 1>, 2, 1>, ScenarioSpace);

fn prepare(a: &RunArgs) -> Result<Prepared, Box<dyn Error>> {
    let experiment = experiment(a)?;
    let space = space(a)?;
    basedamp::study::Experiment::check_space(&experiment, &space)?;
    Ok((experiment, space))
}

fn run(a: &RunArgs, (experiment, space): Prepared) -> Result<(), Box<dyn Error>> {
    let options = StudyOptions {
        threads: a.threads,
        shard: a.shard.unwrap_or_default(),
        limits: Limits {
            memory_bytes: a.memory_limit * 1e6,
            ..Limits::default()
        },
    };
    println!(
        "step experiment on Table 1's test bed under a JONSWAP sea, {}",
        study_output::describe(&space)
    );
    let started = std::time::Instant::now();
    let results = study_output::run_with_progress(&space, &experiment, &options)?;
    let seconds = started.elapsed().as_secs_f64();
    let csv = results.csv();
    println!(
        "{} runs ({} diverged), took {seconds:.1} s",
        results.len(),
        results.diverged()
    );
    if let Some(shard) = a.shard
        && shard != Shard::default()
    {
        let range = shard.range(space.runs());
        let name = format!("runs_shard_{}_of_{}.csv", shard.number(), shard.count());
        let path = a.out.join(name);
        write(&path, csv.as_bytes()).map_err(common::at(&path))?;
        println!(
            "wrote runs {}..{} to {}; merge all shards with `study merge --out DIR FILES…`",
            range.start,
            range.end,
            path.display()
        );
        return Ok(());
    }
    report(&a.out, &csv)
}

/// Write a whole study's outputs and print its comparison.
fn report(out: &Path, csv: &str) -> Result<(), Box<dyn Error>> {
    let written = study_output::write_outputs(out, csv, &write)?;
    let (table, best) = study_output::comparison(&written)?;
    println!("ranked by {}:\n{table}", written.ranking);
    match best {
        Some((b, p95)) => {
            println!("lowest 95th percentile without a divergence: {b} ({p95:.3})")
        }
        None => println!("no controller completed every run"),
    }
    println!("wrote {} files to {}/", written.files.len(), out.display());
    Ok(())
}

fn merge(out: &Path, files: &[PathBuf]) -> Result<(), Box<dyn Error>> {
    let texts = files
        .iter()
        .map(|f| std::fs::read_to_string(f).map_err(common::at(f)))
        .collect::<Result<Vec<_>, _>>()?;
    let refs: Vec<&str> = texts.iter().map(String::as_str).collect();
    let csv = merge_csv(&refs)?;
    report(out, &csv)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let out = match &cli.command {
        Command::Run(a) => &a.out,
        Command::Merge { out, .. } => out,
    };
    if let Err(e) = common::writable(out) {
        eprintln!("study: --out {}: {}", out.display(), common::causes(&e));
        return ExitCode::from(2);
    }
    let done = match &cli.command {
        Command::Run(a) => match prepare(a) {
            Ok(prepared) => run(a, prepared),
            Err(e) => {
                eprintln!("study: {}", common::causes(&*e));
                return ExitCode::from(2);
            }
        },
        Command::Merge { out, files } => merge(out, files),
    };
    match done {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("study: {}", common::causes(&*e));
            ExitCode::FAILURE
        }
    }
}
