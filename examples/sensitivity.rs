//! Which of the paper's claims survive an imperfect test bed? One row per imperfection of
//! the loop (each alone, then the whole `--testbed` preset), for both controller
//! structures: the link-2 steady-state error without → with the stabilizer, the base's
//! steady-state and normalized-rms reductions, the link-1 overshoot without → with, and
//! the circle's world-frame tip error without → with.
//!
//! `cargo run --release --example sensitivity` (about 2 s). The fuzzy tracking controllers
//! are trained once and shared by every row.

mod common;

use basedamp::experiments::{BaseRate, ExperimentError, JointFriction, PaperExperiment, Structure};
use basedamp::fuzzy::FuzzyTracking;
use basedamp::presets::Rocking;
use basedamp::sim::{Excitation, Spectrum};
use clap::Parser;
use nalgebra::SVector;
use std::process::ExitCode;

/// One imperfection: its label and how it changes the ideal setting.
type Setting = (&'static str, fn(PaperExperiment) -> PaperExperiment);

fn settings() -> Vec<Setting> {
    vec![
        ("ideal", |e| e),
        ("actuator lag 10 ms + 1-sample delay", |mut e| {
            e.bench.actuators.lag = SVector::repeat(0.01);
            e.bench.actuators.delay = 1;
            e
        }),
        ("actuator lag 20 ms + 1-sample delay", |mut e| {
            e.bench.actuators.lag = SVector::repeat(0.02);
            e.bench.actuators.delay = 1;
            e
        }),
        ("joint friction 0.002 N m s + 0.005 N m", |mut e| {
            e.plant.friction = Some(JointFriction {
                viscous: 0.002,
                coulomb: 0.005,
                sharpness: 100.0,
            });
            e
        }),
        ("payload mismatch +20% on m2", |mut e| {
            e.plant.payload = 0.2;
            e
        }),
        ("unmodelled base rocking, 4 Hz", |mut e| {
            e.plant.rocking = Some(Rocking::default());
            e
        }),
        ("rate: filtered difference, 0.1 mm sensor", |mut e| {
            e.bench.sensors.base_noise = 1e-4;
            e.bench.sensors.base_rate = None;
            e.design.base_rate = BaseRate::FilteredDifference { cutoff: 60.0 };
            e
        }),
        ("rate: Kalman filter, 0.1 mm sensor", |mut e| {
            e.bench.sensors.base_noise = 1e-4;
            e.bench.sensors.base_rate = None;
            e.design.base_rate = BaseRate::Kalman { process_noise: 0.5 };
            e
        }),
        ("encoders, 4096 counts per turn", |mut e| {
            e.bench.sensors.encoder_resolution = Some(std::f64::consts::TAU / 4096.0);
            e
        }),
        ("sea-state base force (JONSWAP)", |mut e| {
            let sea = Spectrum::Jonswap {
                hs: 0.01,
                tp: 1.5,
                gamma: 3.3,
            };
            e.bench.excitation =
                Excitation::random(&sea, SVector::repeat(200.0), 256, 11).expect("valid spectrum");
            e
        }),
        ("test-bed preset (--testbed)", PaperExperiment::with_testbed),
    ]
}

struct Row {
    link2: (f64, f64),
    base_ss: f64,
    base_rms: f64,
    overshoot: (f64, f64),
    tip: (f64, f64),
}

fn row(e: &PaperExperiment, tracking: &FuzzyTracking<2, 5>) -> Result<Row, ExperimentError> {
    let step = e.step_with(tracking)?;
    let circle = e.circle_with(tracking)?;
    let pair = |r: &basedamp::experiments::MetricRow| (r.without, r.with);
    Ok(Row {
        link2: pair(&step.rows[0]),
        base_ss: step.rows[1].reduction(),
        base_rms: step.rows[2].reduction(),
        overshoot: pair(&step.rows[3]),
        tip: pair(&circle.rows[0]),
    })
}

/// Which of the paper's claims survive an imperfect test bed: one row per imperfection of
/// the loop (each alone, then the whole --testbed preset), for both controller structures.
/// No options: every setting is in the table (about 2 s).
#[derive(Parser)]
#[command(name = "sensitivity")]
struct Cli {}

fn main() -> ExitCode {
    // Only --help; anything else is refused before the study runs.
    Cli::parse();
    let ideal = PaperExperiment::default();
    let tracking = match ideal.fuzzy_tracking() {
        Ok(t) => t,
        Err(e) => {
            eprintln!("sensitivity: {}", common::causes(&e));
            return ExitCode::FAILURE;
        }
    };
    println!(
        "{:<9} {:<42} {:>21} {:>7} {:>7} {:>7} {:>15} {:>19}",
        "structure",
        "imperfection",
        "link-2 e_ss (rad)",
        "reduct.",
        "base ss",
        "base rms",
        "link-1 o.s. (%)",
        "circle tip (/r)"
    );
    for structure in [Structure::Composite, Structure::AddOn] {
        for (label, apply) in settings() {
            let mut e = ideal.clone();
            e.design.structure = structure;
            let e = apply(e);
            match row(&e, &tracking) {
                Ok(r) => println!(
                    "{:<9} {:<42} {:>9.3e} → {:>9.3e} {:>6.1}% {:>6.1}% {:>7.1}% {:>6.2} → {:>6.2} {:>8.2e} → {:>8.2e}",
                    format!("{structure:?}"),
                    label,
                    r.link2.0,
                    r.link2.1,
                    100.0 * (1.0 - r.link2.1 / r.link2.0),
                    r.base_ss,
                    r.base_rms,
                    r.overshoot.0,
                    r.overshoot.1,
                    r.tip.0,
                    r.tip.1
                ),
                Err(err) => {
                    eprintln!("sensitivity: {label}: {}", common::causes(&err));
                    return ExitCode::FAILURE;
                }
            }
        }
    }
    ExitCode::SUCCESS
}
