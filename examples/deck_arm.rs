//! A 3-link arm on a ship's deck that heaves and rolls, excited by a sea state, under the
//! paper's composite controller with a Kalman estimate of the deck's motion. Written to be
//! copied: every step a user's own study needs is here, in order.
//!
//! 1. the plant: the arm's links and the deck's two spring–damper DOF (heave, then roll
//!    about a pivot below the deck);
//! 2. the controller: a PD tracking law, the boundary-layer stabilizer, the composite
//!    controller on the controller's own model, fed by a steady-state Kalman filter of the
//!    deck from a noisy heave-and-roll sensor (no rate sensor);
//! 3. the loop: a JONSWAP sea-state force on both DOF, actuators with a lag, and the run
//!    with and without the stabilizer;
//! 4. the measures and the output (CSV and SVG).
//!
//! `cargo run --release --example deck_arm [-- --out DIR]` (default `out/deck_arm`).

mod common;

use basedamp::control::{
    CompositeController, ControlOutput, Estimated, KalmanOptions, Pd, Stabilizer, SteadyStateKalman,
};
use basedamp::experiments::metrics::{reduction, rms};
use basedamp::experiments::output::{Panel, svg, write_csv};
use basedamp::model::State;
use basedamp::presets::DeckArm;
use basedamp::reference::StepPulse;
use basedamp::sim::observe::Columns;
use basedamp::sim::{
    Actuators, Excitation, LoopOptions, Rk4Stepper, Sample, Sensors, Spectrum, Testbed, simulate,
};
use nalgebra::{SVector, Vector3};
use std::error::Error;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;

const DURATION: f64 = 12.0;

/// A 3-link arm on a ship's deck that heaves and rolls, excited by a sea state, under the
/// paper's composite controller with a Kalman estimate of the deck's motion; with and
/// without the stabilizer.
#[derive(Parser)]
#[command(name = "deck_arm")]
struct Cli {
    /// Output folder for the CSV and SVG files (created, and checked writable before the
    /// runs).
    #[arg(long, value_name = "DIR", default_value = "out/deck_arm")]
    out: PathBuf,
    #[command(flatten)]
    log: common::LogArgs,
}

fn main() -> ExitCode {
    let Cli { out, log } = Cli::parse();
    if let Err(e) = common::writable(&out) {
        eprintln!("deck_arm: --out {}: {}", out.display(), common::causes(&e));
        return ExitCode::from(2);
    }
    match run(&out, log.columns()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("deck_arm: {}", common::causes(&*e));
            ExitCode::FAILURE
        }
    }
}

fn run(out: &std::path::Path, columns: Columns) -> Result<(), Box<dyn Error>> {
    // 1. The truth plant, and the controller's model (here the same structure; give the
    //    model other parameters to study a mismatch).
    let truth = DeckArm::default().build()?;
    let model = DeckArm::default().build()?;

    // 3. The loop: 1 kHz control, a short-period sea state (peak near the deck's modes) on
    //    heave (2 kN per metre of wave) and roll (300 N m per metre), 5 ms actuator lag, a
    //    heave-and-roll sensor with 0.2 mm and 0.2 mrad of noise and no rate sensor.
    let sea = Spectrum::Jonswap {
        hs: 0.02,
        tp: 0.6,
        gamma: 3.3,
    };
    let testbed = Testbed {
        timing: LoopOptions {
            duration: DURATION,
            ..LoopOptions::default()
        },
        excitation: Excitation::random(&sea, SVector::<f64, 2>::new(2000.0, 300.0), 256, 42)?,
        actuators: Actuators {
            lag: SVector::repeat(0.005),
            ..Actuators::default()
        },
        sensors: Sensors {
            base_noise: 2e-4,
            base_rate: None,
            ..Sensors::default()
        },
    };
    let reference = StepPulse {
        amplitude: Vector3::new(0.4, -0.3, 0.3),
        offset: DeckArm::start(),
        half_period: 2.0,
    };
    let x0 = State::at_rest(DeckArm::start(), SVector::zeros());

    // 2. The controller, built anew for each run: PD at 6 rad/s, the stabilizer adding
    //    damping ratio 0.3 to both deck modes, fed by the Kalman filter.
    let kalman = KalmanOptions {
        sample_time: 1e-3,
        measurement_noise: 2e-4,
        process_noise: 2.0,
    };
    let run = |stabilizer: Stabilizer<3, 2>| -> Result<Vec<Sample<3, 2, ControlOutput<3, 2>>>, Box<dyn Error>> {
        let composite = CompositeController::new(&model, Pd::from_poles(6.0, 1.0), stabilizer);
        let estimator = SteadyStateKalman::new(&model, &DeckArm::start(), &kalman)?;
        let mut controller = Estimated::new(composite, estimator);
        Ok(simulate(
            &truth,
            &mut Rk4Stepper,
            &mut controller,
            &reference,
            x0,
            &testbed,
        )?)
    };
    let without = run(Stabilizer::off())?;
    let with = run(Stabilizer::damping(0.3)?)?;

    // 4. The measures: base motion over the run, joint tracking after the first second.
    let base = |r: &[Sample<3, 2, ControlOutput<3, 2>>], dof: usize| {
        rms(r.iter().map(|s| s.state.xb[dof]))
    };
    let joint = |r: &[Sample<3, 2, ControlOutput<3, 2>>], j: usize| {
        rms(r.iter().filter(|s| s.t >= 1.0).map(|s| s.error()[j]))
    };
    println!("3-link arm on a heaving and rolling deck, JONSWAP Hs 2 cm Tp 0.6 s, Kalman estimate");
    println!(
        "{:<34} {:>11} {:>11} {:>8}",
        "measure", "without", "with", "reduct."
    );
    let line = |name: &str, a: f64, b: f64| {
        println!("{name:<34} {a:>11.3e} {b:>11.3e} {:>7.1}%", reduction(a, b))
    };
    line("heave rms (m)", base(&without, 0), base(&with, 0));
    line("roll rms (rad)", base(&without, 1), base(&with, 1));
    for j in 0..3 {
        line(
            &format!("joint {} rms error (rad)", j + 1),
            joint(&without, j),
            joint(&with, j),
        );
    }
    let tip =
        |r: &[Sample<3, 2, ControlOutput<3, 2>>]| rms(r.iter().map(|s| (s.tip - s.tip_d).norm()));
    line("tip rms error, world frame (m)", tip(&without), tip(&with));

    let file = out.join("without_stabilizer.csv");
    write_csv(&file, &without, columns).map_err(common::at(&file))?;
    let file = out.join("with_stabilizer.csv");
    write_csv(&file, &with, columns).map_err(common::at(&file))?;
    let figure = svg(&[
        Panel::without_with("deck heave", "x_b1 (mm)", None, &without, &with, |s| {
            1e3 * s.state.xb[0]
        }),
        Panel::without_with("deck roll", "x_b2 (mrad)", None, &without, &with, |s| {
            1e3 * s.state.xb[1]
        }),
        Panel::without_with("joint 2 error", "e2 (rad)", None, &without, &with, |s| {
            s.error()[1]
        }),
    ]);
    let file = out.join("deck.svg");
    std::fs::write(&file, figure).map_err(common::at(&file))?;
    println!("wrote CSV and SVG to {}/", out.display());
    Ok(())
}
