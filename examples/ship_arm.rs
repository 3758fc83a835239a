//! A 6-axis arm on a ship's deck that heaves, rolls and pitches, excited by a JONSWAP sea
//! state, under the paper's composite controller: the spatial chain (imported from a URDF)
//! on a 3-DOF compliant deck, in the test-bed loop, with and without the stabilizer.
//!
//! `cargo run --release --example ship_arm [-- --urdf DIR] [--out DIR]`
//!
//! With `--urdf DIR` the arm is `DIR/ur5_robot.urdf` (a UR5 description, chain to `ee_link`);
//! by default it is a small UR5-class URDF written below (our own numbers). Writes
//! `with_stabilizer.csv`, `without_stabilizer.csv` and `deck.svg` to `out/ship_arm`.

mod common;

use basedamp::control::{CompositeController, ControlOutput, Pd, Stabilizer};
use basedamp::experiments::metrics::{reduction, rms};
use basedamp::experiments::output::{Panel, svg, write_csv};
use basedamp::model::spatial::urdf::parse_arm;
use basedamp::model::spatial::{Joint, RigidBody, SpatialArm, SpatialArmOnBase, SpatialBase};
use basedamp::model::{BaseManipulator, BaseOrigin, State};
use basedamp::reference::StepPulse;
use basedamp::sim::observe::Columns;
use basedamp::sim::{Excitation, LoopOptions, Rk4Stepper, Sample, Spectrum, Testbed, simulate};
use nalgebra::{Isometry3, Matrix3, SVector, Translation3, UnitQuaternion, Vector3};
use std::error::Error;
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Parser;

/// A UR5-class arm: six revolute joints, the UR5's joint layout with round numbers of our
/// own (masses 3.7, 8.4, 2.3, 1.2, 1.2, 0.2 kg).
const BUILTIN_URDF: &str = include_str!("common/ur5_class.urdf");

const DURATION: f64 = 8.0;

/// The arm's posture at the start and the centre of the moves (rad).
fn start() -> SVector<f64, 6> {
    SVector::<f64, 6>::from_column_slice(&[0.3, -1.2, 1.4, -1.0, -1.57, 0.0])
}

/// The deck: heave (along z), then roll (about x) and pitch (about y) at the deck's
/// origin; a 150 kg deck section, its springs sized for 1.6 Hz heave, 1.1 Hz roll and
/// 1.3 Hz pitch with the arm at its start posture, 2% damping each. The arm stands at
/// (0.3, 0.1, 0.05) m, turned 30° about z.
fn ship(arm: SpatialArm<6>) -> Result<SpatialArmOnBase<6, 3>, Box<dyn Error>> {
    let id = Isometry3::identity();
    let deck = RigidBody {
        mass: 150.0,
        com: Vector3::new(0.0, 0.0, -0.2),
        inertia: Matrix3::from_diagonal(&Vector3::new(20.0, 25.0, 40.0)),
    };
    let mount = Isometry3::from_parts(
        Translation3::new(0.3, 0.1, 0.05),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), TAU / 12.0),
    );
    let base = |stiffness, damping| SpatialBase {
        joints: [
            Joint::prismatic(id, Vector3::z()),
            Joint::revolute(id, Vector3::x()),
            Joint::revolute(id, Vector3::y()),
        ],
        body: deck,
        stiffness,
        damping,
        mount,
    };
    let gravity = Vector3::new(0.0, 0.0, -9.81);
    // Size the springs from the inertia the deck carries, the arm's share included.
    let probe = SpatialArmOnBase::new(
        arm,
        base(Matrix3::identity() * 1e4, Matrix3::zeros()),
        gravity,
    )?;
    let m_bb = probe.mass_blocks(&start(), &SVector::zeros()).m_bb;
    let w = Vector3::new(1.6, 1.1, 1.3) * TAU;
    let k = Matrix3::from_fn(|i, j| {
        if i == j {
            w[i] * w[i] * m_bb[(i, i)]
        } else {
            0.0
        }
    });
    let c = Matrix3::from_fn(|i, j| {
        if i == j {
            2.0 * 0.02 * w[i] * m_bb[(i, i)]
        } else {
            0.0
        }
    });
    let plant = SpatialArmOnBase::new(arm, base(k, c), gravity)?;
    Ok(plant.with_origin(BaseOrigin::StaticEquilibrium { q: start() })?)
}

/// A 6-axis arm on a ship's deck that heaves, rolls and pitches, excited by a JONSWAP sea
/// state, under the paper's composite controller; with and without the stabilizer.
#[derive(Parser)]
#[command(name = "ship_arm")]
struct Cli {
    /// Folder holding ur5_robot.urdf (a UR5 description, chain to ee_link) [default: the
    /// built-in UR5-class URDF].
    #[arg(long, value_name = "DIR")]
    urdf: Option<PathBuf>,
    /// Output folder for the CSV and SVG files (created, and checked writable before the
    /// runs).
    #[arg(long, value_name = "DIR", default_value = "out/ship_arm")]
    out: PathBuf,
    #[command(flatten)]
    log: common::LogArgs,
}

fn main() -> ExitCode {
    let Cli { urdf, out, log } = Cli::parse();
    // The command line's paths, before the runs: an unwritable folder, an unreadable URDF.
    if let Err(e) = common::writable(&out) {
        eprintln!("ship_arm: --out {}: {}", out.display(), common::causes(&e));
        return ExitCode::from(2);
    }
    let description = match &urdf {
        Some(dir) => {
            let file = dir.join("ur5_robot.urdf");
            match std::fs::read_to_string(&file).map_err(common::at(&file)) {
                Ok(text) => Some((file, text)),
                Err(e) => {
                    eprintln!("ship_arm: --urdf {}: {}", dir.display(), common::causes(&e));
                    return ExitCode::from(2);
                }
            }
        }
        None => None,
    };
    match run(description.as_ref(), &out, log.columns()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ship_arm: {}", common::causes(&*e));
            ExitCode::FAILURE
        }
    }
}

/// Both runs on the arm of `urdf` (ur5_robot.urdf: its path and text) or the built-in one.
fn run(
    urdf: Option<&(PathBuf, String)>,
    out: &Path,
    columns: Columns,
) -> Result<(), Box<dyn Error>> {
    let (arm, source) = match urdf {
        Some((file, text)) => (
            parse_arm::<6>(text, "ee_link")
                .map_err(|e| format!("{}: {}", file.display(), common::causes(&e)))?,
            "UR5 URDF",
        ),
        None => (
            parse_arm::<6>(BUILTIN_URDF, "tool")?,
            "built-in UR5-class URDF",
        ),
    };
    let truth = ship(arm)?;
    let model = ship(arm)?;

    // A short-period sea state on heave (4 kN per metre of wave), roll and pitch
    // (600 and 800 N m per metre); small moves of the shoulder, elbow and wrist joints.
    let sea = Spectrum::Jonswap {
        hs: 0.03,
        tp: 0.9,
        gamma: 3.3,
    };
    let testbed = Testbed {
        timing: LoopOptions {
            duration: DURATION,
            ..LoopOptions::default()
        },
        excitation: Excitation::random(&sea, Vector3::new(4000.0, 600.0, 800.0), 256, 9)?,
        ..Testbed::default()
    };
    let reference = StepPulse {
        amplitude: SVector::<f64, 6>::from_column_slice(&[0.3, 0.2, -0.3, 0.2, 0.0, 0.0]),
        offset: start(),
        half_period: 2.0,
    };
    let x0 = State::at_rest(start(), SVector::zeros());
    let run = |stabilizer: Stabilizer<6, 3>| -> Result<Vec<Sample<6, 3, ControlOutput<6, 3>>>, Box<dyn Error>> {
        let mut controller = CompositeController::new(&model, Pd::from_poles(6.0, 1.0), stabilizer);
        Ok(simulate(
            &truth,
            &mut Rk4Stepper,
            &mut controller,
            &reference,
            x0,
            &testbed,
        )?)
    };
    let started = std::time::Instant::now();
    let without = run(Stabilizer::off())?;
    let with = run(Stabilizer::damping(0.3)?)?;
    let elapsed = started.elapsed();

    let base = |r: &[Sample<6, 3, ControlOutput<6, 3>>], dof: usize| {
        rms(r.iter().map(|s| s.state.xb[dof]))
    };
    // Joint tracking over the settled part of each 2 s pulse (0.5 s after each switch).
    let settled = |s: &Sample<6, 3, ControlOutput<6, 3>>| s.t % 2.0 >= 0.5;
    let joints = |r: &[Sample<6, 3, ControlOutput<6, 3>>]| {
        rms(r
            .iter()
            .filter(|s| settled(s))
            .flat_map(|s| s.error().iter().copied().collect::<Vec<_>>()))
    };
    let tip = |r: &[Sample<6, 3, ControlOutput<6, 3>>]| {
        rms(r
            .iter()
            .filter(|s| settled(s))
            .map(|s| (s.tip - s.tip_d).norm()))
    };
    println!(
        "6-axis arm ({source}) on a heaving, rolling and pitching deck, JONSWAP Hs 3 cm Tp 0.9 s"
    );
    println!(
        "{:<40} {:>11} {:>11} {:>8}",
        "measure", "without", "with", "reduct."
    );
    let line = |name: &str, a: f64, b: f64| {
        println!("{name:<40} {a:>11.3e} {b:>11.3e} {:>7.1}%", reduction(a, b))
    };
    line("heave rms (m)", base(&without, 0), base(&with, 0));
    line("roll rms (rad)", base(&without, 1), base(&with, 1));
    line("pitch rms (rad)", base(&without, 2), base(&with, 2));
    line(
        "joint rms error, settled (rad)",
        joints(&without),
        joints(&with),
    );
    line(
        "tip rms error, world frame, settled (m)",
        tip(&without),
        tip(&with),
    );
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
        Panel::without_with("deck pitch", "x_b3 (mrad)", None, &without, &with, |s| {
            1e3 * s.state.xb[2]
        }),
    ]);
    let file = out.join("deck.svg");
    std::fs::write(&file, figure).map_err(common::at(&file))?;
    println!(
        "wrote CSV and SVG to {}/ ({:.0} ms for both {DURATION} s runs)",
        out.display(),
        elapsed.as_secs_f64() * 1e3
    );
    Ok(())
}
