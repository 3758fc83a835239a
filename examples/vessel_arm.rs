//! A UR5 on a supply vessel's deck holding its tool at a world point while the vessel moves
//! in a sea state: the tool's world-frame error without motion compensation, with it, and
//! with it and deck-motion prediction over the MRU's and the actuators' latency.
//!
//! `cargo run --release --example vessel_arm [-- --urdf DIR] [--hs M] [--tp S] [--out DIR] …`
//! or `… -- --plant examples/plants/vessel_ur5.toml` (the same case from a file).
//!
//! With `--urdf DIR` (or `BASEDAMP_URDF_DIR`) the arm is `DIR/ur5_robot.urdf` (a UR5
//! description, chain to `ee_link`, its joint limits read from it); by default it is the
//! built-in UR5-class URDF of `ship_arm`. The arm's pedestal stands 2 m aft of and 2 m
//! above the vessel's centre of motion; the deck heaves, rolls and pitches
//! in a JONSWAP sea through parametric RAOs. Writes `vessel_arm.csv` and `vessel_arm.svg`
//! to `out/vessel_arm`.

mod common;

use basedamp::config::VesselDesign;
use basedamp::control::PredictorOptions;
use basedamp::experiments::output::{Panel, Series, svg};
use basedamp::experiments::vessel::{
    REACH_SETTLE, REACH_TOLERANCE, Reach, SeaDeck, ToolScore, VesselCase, supply_vessel_rao,
};
use basedamp::model::JointLimits;
use basedamp::model::spatial::SpatialArm;
use basedamp::model::spatial::urdf::parse_arm_with_limits;
use basedamp::model::{Accelerations, rigid_forward_dynamics};
use clap::Parser;
use std::error::Error;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const BUILTIN_URDF: &str = include_str!("common/ur5_class.urdf");

/// A UR5 on a supply vessel's deck holding its tool at a world point in a sea state.
#[derive(Parser)]
#[command(name = "vessel_arm")]
struct Cli {
    /// Folder holding ur5_robot.urdf (a UR5 description, chain to ee_link) [default:
    /// $BASEDAMP_URDF_DIR, else the built-in UR5-class URDF].
    #[arg(long, value_name = "DIR")]
    urdf: Option<PathBuf>,
    /// Significant wave height (m).
    #[arg(long, default_value_t = 1.5, value_parser = common::finite)]
    hs: f64,
    /// Peak period (s).
    #[arg(long, default_value_t = 9.0, value_parser = common::finite)]
    tp: f64,
    /// Wave heading (degrees; 180 = head seas).
    #[arg(long, default_value_t = 180.0, value_parser = common::finite)]
    heading: f64,
    /// Total latency, MRU and actuators half each (ms).
    #[arg(long, default_value_t = 20.0, value_parser = common::finite)]
    latency: f64,
    /// Length of each run (s).
    #[arg(long, default_value_t = 40.0, value_parser = common::finite)]
    duration: f64,
    /// Scale of the MRU's noise and bias drift (0 for an ideal MRU).
    #[arg(long, default_value_t = 1.0, value_parser = common::finite)]
    mru_noise: f64,
    /// Seed of the sea state.
    #[arg(long, default_value_t = 3)]
    seed: u64,
    /// Output folder for the CSV and SVG files (created, and checked writable before the
    /// runs).
    #[arg(long, value_name = "DIR", default_value = "out/vessel_arm")]
    out: PathBuf,
    /// A vessel file (TOML, e.g. examples/plants/vessel_ur5.toml): the arm, pedestal, RAOs,
    /// sea state, latency, MRU and run length from it instead of the options.
    #[arg(long, value_name = "FILE", conflicts_with_all = [
        "urdf", "hs", "tp", "heading", "latency", "duration", "mru_noise", "seed"
    ])]
    plant: Option<PathBuf>,
}

/// The case, its deck, and what to call them in the report.
struct Setup {
    case: VesselCase,
    sea: SeaDeck,
    source: String,
    /// `(Hs (m), Tp (s), heading (deg))`.
    sea_state: (f64, f64, f64),
}

/// The case from `--plant FILE`, or from the options and the arm of `urdf`.
fn setup(cli: &Cli, urdf: Option<&(PathBuf, String)>) -> Result<Setup, Box<dyn Error>> {
    if let Some(file) = &cli.plant {
        let d = VesselDesign::load(file)
            .map_err(|e| format!("--plant {}: {}", file.display(), common::causes(&e)))?;
        return Ok(Setup {
            case: d.case,
            sea: d.sea,
            source: file.display().to_string(),
            sea_state: d.sea_state,
        });
    }
    let (arm, limits, source) = arm(urdf)?;
    let sea_state = (cli.hs, cli.tp, cli.heading);
    Ok(Setup {
        case: VesselCase::ur5(arm, limits, cli.latency * 1e-3, cli.duration, cli.mru_noise)?,
        sea: SeaDeck::jonswap(&supply_vessel_rao(), sea_state, 200, cli.seed)?,
        source: source.to_string(),
        sea_state,
    })
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Err(e) = common::writable(&cli.out) {
        eprintln!(
            "vessel_arm: --out {}: {}",
            cli.out.display(),
            common::causes(&e)
        );
        return ExitCode::from(2);
    }
    let dir = cli
        .urdf
        .clone()
        .or_else(|| std::env::var_os("BASEDAMP_URDF_DIR").map(PathBuf::from));
    let description = match &dir {
        Some(dir) => {
            let file = dir.join("ur5_robot.urdf");
            match std::fs::read_to_string(&file).map_err(common::at(&file)) {
                Ok(text) => Some((file, text)),
                Err(e) => {
                    eprintln!(
                        "vessel_arm: --urdf {}: {}",
                        dir.display(),
                        common::causes(&e)
                    );
                    return ExitCode::from(2);
                }
            }
        }
        None => None,
    };
    match run(&cli, description.as_ref()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("vessel_arm: {}", common::causes(&*e));
            ExitCode::FAILURE
        }
    }
}

/// The arm and its limits from `urdf` (its path and text) or the built-in URDF.
fn arm(
    urdf: Option<&(PathBuf, String)>,
) -> Result<(SpatialArm<6>, [JointLimits; 6], &'static str), Box<dyn Error>> {
    Ok(match urdf {
        Some((file, text)) => {
            let (arm, limits) = parse_arm_with_limits::<6>(text, "ee_link")
                .map_err(|e| format!("{}: {}", file.display(), common::causes(&e)))?;
            (arm, limits, "UR5 URDF")
        }
        None => {
            let (arm, limits) = parse_arm_with_limits::<6>(BUILTIN_URDF, "tool")?;
            (arm, limits, "built-in UR5-class URDF")
        }
    })
}

fn run(cli: &Cli, urdf: Option<&(PathBuf, String)>) -> Result<(), Box<dyn Error>> {
    let setup = setup(cli, urdf)?;
    let (plain, sea) = (&setup.case, &setup.sea);
    let predicted = plain
        .clone()
        .with_prediction(Some(PredictorOptions::default()));
    let out = &cli.out;
    let mut rows: Vec<[f64; 7]> = Vec::new();
    let started = std::time::Instant::now();
    let reach = plain.reach(sea)?;
    let without = plain.run_within(sea, Some(&reach), |s, locked| {
        let target = plain.target().translation.vector;
        rows.push([
            s.t,
            (locked - target).norm(),
            (s.tool.translation.vector - target).norm(),
            0.0,
            s.state.xb[2],
            s.state.xb[3],
            s.state.xb[4],
        ]);
    })?;
    let mut k = 0;
    // The mount wrench (in the mount frame) of the run with prediction: peak and rms.
    let (mut f_peak, mut t_peak, mut f_sq, mut t_sq) = (0.0f64, 0.0f64, 0.0, 0.0);
    let with = predicted.run_within(sea, Some(&reach), |s, _| {
        rows[k][3] = (s.tool.translation.vector - predicted.target().translation.vector).norm();
        k += 1;
        let model = &predicted.model;
        let acc = Accelerations {
            qdd: rigid_forward_dynamics(model, &s.state, &s.deck_acceleration, &s.tau),
            xbdd: s.deck_acceleration,
        };
        let w = model.mount_wrench(&s.state, &acc);
        let (f, t) = (w.force.norm(), w.torque.norm());
        (f_peak, t_peak) = (f_peak.max(f), t_peak.max(t));
        (f_sq, t_sq) = (f_sq + f * f, t_sq + t * t);
    })?;
    let n = rows.len().max(1) as f64;
    println!(
        "mount wrench (mount frame), with prediction: |force| peak {f_peak:.1} N, rms {:.1} N; \
         |torque| peak {t_peak:.1} N m, rms {:.1} N m",
        (f_sq / n).sqrt(),
        (t_sq / n).sqrt()
    );
    let elapsed = started.elapsed();
    report(&setup, &without, &with);
    report_reach(&reach, &without, &with);
    write_outputs(out, &rows)?;
    println!(
        "wrote CSV and SVG to {}/ ({:.0} ms for both {} s runs)",
        out.display(),
        elapsed.as_secs_f64() * 1e3,
        plain.deck_loop.timing.duration
    );
    Ok(())
}

fn report(setup: &Setup, plain: &ToolScore, pred: &ToolScore) {
    let case = &setup.case;
    let (hs, tp, heading) = setup.sea_state;
    let latency = case.latency() * 1e3;
    println!(
        "UR5 ({}) on a supply vessel's deck, pedestal {:?} m from the centre of motion; \
         JONSWAP Hs {hs} m Tp {tp} s, heading {heading}°; {latency} ms total latency; \
         scored from {} s",
        setup.source,
        case.pedestal().as_slice(),
        case.score_from
    );
    println!(
        "{:<44} {:>10} {:>10} {:>8}",
        "world-frame tool error", "rms (mm)", "peak (mm)", "of exc."
    );
    let line = |name: &str, rms: f64, peak: f64| {
        println!(
            "{name:<44} {:>10.2} {:>10.2} {:>7.2}%",
            rms * 1e3,
            peak * 1e3,
            100.0 * rms / plain.excursion_rms
        )
    };
    line(
        "without compensation (joints locked)",
        plain.excursion_rms,
        plain.excursion_peak,
    );
    line("compensation", plain.error_rms, plain.error_peak);
    line(
        "compensation with prediction",
        pred.error_rms,
        pred.error_peak,
    );
    if let Some(p) = pred.prediction {
        println!(
            "deck prediction over {latency} ms, rms error: heave {:.2} mm (held {:.2}), roll \
             {:.3} mrad (held {:.3}), pitch {:.3} mrad (held {:.3})",
            p.predicted[2] * 1e3,
            p.held[2] * 1e3,
            p.predicted[3] * 1e3,
            p.held[3] * 1e3,
            p.predicted[4] * 1e3,
            p.held[4] * 1e3
        );
    }
    println!("joint demands against the UR5's limits (peak / limit), with prediction:");
    let limits = &case.compensation.limits;
    for i in 0..6 {
        println!(
            "  joint {}: speed {:.2} of {:.2} rad/s, torque {:.2} of {:.0} N m",
            i + 1,
            pred.speed_demand[i] * limits[i].velocity,
            limits[i].velocity,
            pred.torque_demand[i] * limits[i].effort,
            limits[i].effort
        );
    }
    println!(
        "commands clipped by a limit: {:.2}% of samples",
        100.0 * pred.limited
    );
}

/// The deck's excursion at the mount, how often the target was out of the arm's reach,
/// and the errors within reach.
fn report_reach(reach: &Reach, plain: &ToolScore, pred: &ToolScore) {
    let (r, p) = (reach.mount_rms, reach.mount_peak);
    println!(
        "mount excursion (x, y, z): rms ({:.0}, {:.0}, {:.0}) mm, peak ({:.0}, {:.0}, {:.0}) mm",
        r.x * 1e3,
        r.y * 1e3,
        r.z * 1e3,
        p.x * 1e3,
        p.y * 1e3,
        p.z * 1e3
    );
    println!(
        "target out of reach (ideal compensation misses it by > {} mm, or did within {} s): \
         {:.1}% of scored samples",
        REACH_TOLERANCE * 1e3,
        REACH_SETTLE,
        100.0 * reach.out_of_reach
    );
    for (name, s) in [
        ("compensation", plain),
        ("compensation with prediction", pred),
    ] {
        if let Some(w) = s.within_reach {
            println!(
                "within reach, {name}: tool error rms {:.2} mm of excursion {:.1} mm ({:.2}%); \
                 a limit clipped {:.2}% of these samples",
                w.error_rms * 1e3,
                w.excursion_rms * 1e3,
                100.0 * w.relative_error(),
                100.0 * w.limited
            );
        }
    }
}

fn write_outputs(out: &Path, rows: &[[f64; 7]]) -> Result<(), Box<dyn Error>> {
    let mut csv = String::from(
        "t (s),excursion (m),error compensated (m),error with prediction (m),heave (m),roll (rad),pitch (rad)\n",
    );
    for r in rows {
        let cells: Vec<String> = r.iter().map(|v| format!("{v:.6e}")).collect();
        let _ = writeln!(csv, "{}", cells.join(","));
    }
    let file = out.join("vessel_arm.csv");
    std::fs::write(&file, csv).map_err(common::at(&file))?;
    let series = |label: &str, color: &'static str, dash: &'static str, col: usize| Series {
        label: label.into(),
        color,
        dash,
        points: rows.iter().map(|r| (r[0], 1e3 * r[col])).collect(),
    };
    let panel = |title: &str, y: &str, series: Vec<Series>| Panel {
        title: title.into(),
        x_label: "t (s)".into(),
        y_label: y.into(),
        x_range: None,
        equal_aspect: false,
        series,
    };
    let figure = svg(&[
        panel(
            "tool excursion without compensation",
            "|p − p_target| (mm)",
            vec![series("joints locked", "#1f5fbf", "6 3", 1)],
        ),
        panel(
            "world-frame tool error with compensation",
            "|p − p_target| (mm)",
            vec![
                series("without prediction", "#1f5fbf", "6 3", 2),
                series("with prediction", "#c0392b", "", 3),
            ],
        ),
        panel(
            "deck heave",
            "heave (mm)",
            vec![series("heave", "#333333", "", 4)],
        ),
    ]);
    let file = out.join("vessel_arm.svg");
    std::fs::write(&file, figure).map_err(common::at(&file))?;
    Ok(())
}
