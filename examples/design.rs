//! A plant and a study in a TOML file, run without writing Rust: the achievability table
//! at the plant's posture, the gains of each base-damping family tuned over the file's
//! scenarios (`[tune]`), the robust comparison of the file's and the tuned controllers
//! across the scenarios and seeds, the recommendation, and the per-run CSV, summaries, box
//! plots, heat maps, the achievability plot, the tuning's evaluations and its Pareto
//! frontiers.
//!
//! `cargo run --release --example design -- examples/plants/table1.toml [--out DIR]`
//! (`examples/plants/` has the Table 1 plant, a 3-link arm on a heave + roll platform and
//! a UR5-class arm on a 6-DOF deck; `docs/studies.md` describes the format).

mod common;
#[path = "common/study.rs"]
mod study_output;

use basedamp::analysis::{JointLimits, achievability};
use basedamp::config::{Design, Plant, Tuning};
use basedamp::control::DEFAULT_MOTION_BUDGET;
use basedamp::experiments::output::{Panel, svg};
use basedamp::study::{
    Axis, ControllerSpec, Levels, PlantFamily, ScenarioSpace, StepStudy, StudyOptions,
};
use basedamp::tune::{Objective, Scenarios, Tunable, frontier_csv, frontier_svg, tune};
use clap::Parser;
use nalgebra::SVector;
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

/// The tuning set: the study's axes but the controller and its gains, times the `[tune]`
/// seeds.
fn scenarios(space: &ScenarioSpace, tuning: &Tuning) -> Scenarios {
    Scenarios {
        axes: space
            .axes()
            .iter()
            .filter(|a| !["controller", "zeta", "lqr_base"].contains(&a.name.as_str()))
            .cloned()
            .collect(),
        seeds: tuning.seeds,
        base_seed: tuning.base_seed,
    }
}

/// The achievability table at the plant's posture, the tuned gains per family, their
/// Pareto frontiers (`achievability.svg`, `tuning.csv`, `pareto.svg`); then the tuned
/// controllers join the study's, and the comparison's space (the file's, its controller
/// axis extended by them) is returned.
fn tune_and_extend<F: PlantFamily<N, P>, const N: usize, const P: usize>(
    study: &mut StepStudy<F, N, P>,
    space: &ScenarioSpace,
    tuning: &Tuning,
    out: &Path,
    threads: usize,
    written: &mut Vec<PathBuf>,
) -> Result<ScenarioSpace, Box<dyn Error>>
where
    F::Plant: Sync,
{
    let mut put = |name: &str, text: &str| -> Result<(), Box<dyn Error>> {
        let path = out.join(name);
        common::write_atomically(&path, text.as_bytes()).map_err(common::at(&path))?;
        written.push(path);
        Ok(())
    };
    let set = scenarios(space, tuning);
    let tuned = {
        let objective = Objective::new(study, &set, tuning.budgets, threads)?;
        println!(
            "tuning set: {} scenarios ({} seeds per grid point from base seed {}), budgets (ratios \
             to the undamped run): joint error {}, tip error {}, peak torque {}",
            objective.space().runs(),
            set.seeds,
            set.base_seed,
            tuning.budgets.joint_error,
            tuning.budgets.tip_error,
            tuning.budgets.peak_torque
        );
        // The base excursion to counter: the undamped runs' largest rms, as an amplitude.
        let excursion = SVector::<f64, P>::from_fn(|i, _| {
            std::f64::consts::SQRT_2
                * objective
                    .undamped()
                    .iter()
                    .map(|m| m[i])
                    .fold(0.0, f64::max)
        });
        let limits = JointLimits {
            torque: study.testbed.actuators.torque_limit,
            rate: SVector::repeat(f64::INFINITY),
            motion: SVector::repeat(DEFAULT_MOTION_BUDGET),
        };
        let posture = study.plant.posture();
        let a = achievability(study.truth(), &posture, &excursion, &limits)?;
        let x: Vec<String> = excursion.iter().map(|v| format!("{v:.3e}")).collect();
        println!(
            "achievability: the base excursion [{}] (√2 × the undamped runs' largest rms), the \
             file's torque limit, the stabilizer's joint-motion budget {DEFAULT_MOTION_BUDGET} rad",
            x.join(", ")
        );
        print!("{a}");
        let budgets: Vec<f64> = (1..=40).map(|k| 0.005 * k as f64).collect();
        put(
            "achievability.svg",
            &svg(&[Panel::damping_frontier(&a, &budgets)]),
        )?;
        let mut tuned = Vec::new();
        for t in Tunable::for_plant(study.truth(), &posture)? {
            if !tuning.families.contains(&t.kind()) {
                continue;
            }
            // A family that cannot act on this plant is named, with the reason, and left out.
            match t.check_on(study) {
                Ok(()) => tuned.push(tune(&objective, &t, &tuning.options)?),
                Err(e) => println!("{}: not tuned: {}", t.name(), common::causes(&e)),
            }
        }
        tuned
    };
    println!(
        "tuned gains per family (Nelder–Mead on the log of the gains over the tuning set; every \
         family tracks at {} rad/s; ratios to the undamped run, mean over the scenarios, peak \
         torque the worst; the least damping ratio achieved over the runs, and the runs whose \
         request exceeded it):",
        study.tracking_omega
    );
    println!(
        "{:<11} {:<58} {:>7} {:>9} {:>8} {:>11} {:>8} {:>6} {:>5} {:>8}",
        "family",
        "gains",
        "base",
        "joint err",
        "tip err",
        "peak torque",
        "least ζ",
        "warned",
        "evals",
        "feasible"
    );
    for t in &tuned {
        let b = &t.best;
        println!(
            "{:<11} {:<58} {:>7.4} {:>9.4} {:>8.4} {:>11.4} {:>8} {:>6} {:>5} {:>8}",
            t.tunable.name(),
            t.tunable.describe(&b.gains),
            b.base_ratio,
            b.joint_ratio,
            b.tip_ratio,
            b.torque_ratio,
            b.achieved_damping
                .map_or("—".to_string(), |z| format!("{z:.4}")),
            b.unachievable,
            t.evaluations.len(),
            if b.feasible(&tuning.budgets) {
                "yes"
            } else {
                "no"
            }
        );
        let bounds = t.at_bounds();
        if !bounds.is_empty() {
            println!(
                "  {}: {} at an end of its range (the range stopped the search there)",
                t.tunable.name(),
                bounds.join(", ")
            );
        }
    }
    put("tuning.csv", &frontier_csv(&tuned))?;
    put("pareto.svg", &frontier_svg(&tuned))?;
    // The comparison: the file's controllers and the tuned ones, on the file's scenarios.
    let mut names: Vec<String> = match space.axis("controller").map(|i| &space.axes()[i].levels) {
        Some(Levels::Labels(l)) => l.clone(),
        _ => study.controllers.iter().map(|c| c.name.clone()).collect(),
    };
    for t in &tuned {
        // A family that cannot keep the budgets is not offered (nor recommended).
        if !t.best.feasible(&tuning.budgets) {
            println!(
                "{}: no gains in its ranges keep the budgets; left out of the comparison",
                t.tunable.name()
            );
            continue;
        }
        let name = format!("{}_tuned", t.tunable.name());
        study.controllers.push(ControllerSpec {
            name: name.clone(),
            family: t.family(),
        });
        names.push(name);
    }
    let labels: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut axes = vec![Axis::labels("controller", &labels)?];
    axes.extend(
        space
            .axes()
            .iter()
            .filter(|a| a.name != "controller")
            .cloned(),
    );
    Ok(ScenarioSpace::new(axes, space.seeds(), space.base_seed())?)
}

fn run(file: &Path, out: &Path, threads: usize) -> Result<(), Box<dyn Error>> {
    let mut design = Design::load(file)?;
    println!("{}: {}", file.display(), design.describe());
    println!("scenarios: {}", study_output::describe(&design.space));
    let mut tuning_files = Vec::new();
    let (space, tuning) = (&design.space, &design.tuning);
    let files = &mut tuning_files;
    let space = match &mut design.plant {
        Plant::TwoLinksOneDof(s) => {
            tune_and_extend(s.as_mut(), space, tuning, out, threads, files)?
        }
        Plant::ThreeLinksTwoDof(s) => {
            tune_and_extend(s.as_mut(), space, tuning, out, threads, files)?
        }
        Plant::SixJointsSixDof(s) => {
            tune_and_extend(s.as_mut(), space, tuning, out, threads, files)?
        }
    };
    println!(
        "robust comparison with the tuned gains: {}",
        study_output::describe(&space)
    );
    let options = StudyOptions {
        threads,
        ..StudyOptions::default()
    };
    let started = std::time::Instant::now();
    let results = study_output::run_with_progress(&space, design.experiment(), &options)?;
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
    println!(
        "wrote {} files to {}/",
        written.files.len() + tuning_files.len(),
        out.display()
    );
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
