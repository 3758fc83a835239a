//! The paper's controller beside the ones a control engineer would pick instead, on the
//! same plant, in the same run, on the same measures (issue 15): the step (2-link), the
//! circle (2-link and the 3-link variant), and the hold of the redundant arm.
//!
//! `cargo run --release --example compare [-- --testbed] [--out DIR]` (a few seconds;
//! `-- --help` lists the options).
//! Prints one table, writes each run's CSV into `DIR/runs/` (`runs_testbed/`) and
//! `pareto.svg` (or `pareto_testbed.svg`): the step's base
//! reduction against the tracking error on all joints, each family swept over its tuning.
//! Every controller tracks at the same bandwidth (8 rad/s, critically damped: the joints'
//! PD, and reaction-null-space control's tip task) rather than with the trained fuzzy
//! controllers, so that the families differ only in how they treat the base.

mod common;

use basedamp::analysis::fast_subsystem_modes;
use basedamp::control::{
    Acceleration, AddOnController, CompositeController, Controller, DampedLeastSquares, Erased,
    Estimated, FastGain, FilteredDifference, FullStateLqr, FullStateWeights, Measurement, Pd,
    ReactionNullSpace, RnsOptions, Stabilizer, WorldTipTracking,
};
use basedamp::experiments::metrics::{
    base_peak, normalized_base_rms, normalized_tip_error, overshoot, rms, steady_state_error,
};
use basedamp::experiments::output::{Panel, Series, svg, write_csv};
use basedamp::experiments::{BaseRate, HoldExperiment, PaperExperiment};
use basedamp::model::{BaseOrigin, PlanarArmOnBase, SeedPaper, State, TipKinematics};
use basedamp::presets::RedundantArm;
use basedamp::reference::Trajectory;
use basedamp::reference::{JointSweep, StepPulse};
use basedamp::reference::{Reference, ShapedTrajectory, Shaper, ShaperKind};
use basedamp::sim::observe::Columns;
use basedamp::sim::{Actuators, CarriedTrigRk4, Rk4Stepper, Sample, Testbed, simulate};
use clap::Parser;
use nalgebra::{SVector, Vector2};
use std::error::Error;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

type Res<T> = Result<T, Box<dyn Error>>;

/// The loop: the ideal one or the test-bed preset's actuators, sensors, friction and
/// base-rate source.
struct Setting {
    e: PaperExperiment,
}

impl Setting {
    fn testbed<const N: usize>(&self, duration: f64) -> Testbed<N, 1> {
        let a = &self.e.bench.actuators;
        Testbed {
            timing: self.e.bench.timing.loop_options(duration),
            excitation: self.e.bench.excitation.clone(),
            actuators: Actuators {
                lag: SVector::repeat(a.lag[0]),
                delay: a.delay,
                torque_limit: SVector::repeat(a.torque_limit[0]),
                rate_limit: SVector::repeat(a.rate_limit[0]),
            },
            sensors: self.e.bench.sensors,
        }
    }

    /// `c` fed by the setting's base-rate source.
    fn wrap<'a, const N: usize>(
        &self,
        c: &'a mut dyn Controller<N, 1, Diagnostics = Acceleration<N>>,
    ) -> Res<Box<dyn Controller<N, 1, Diagnostics = Acceleration<N>> + 'a>> {
        Ok(match self.e.design.base_rate {
            BaseRate::Measured => Box::new(c),
            BaseRate::FilteredDifference { cutoff } => {
                Box::new(Estimated::new(c, FilteredDifference::new(cutoff)?))
            }
            BaseRate::Kalman { .. } => return Err("compare: the Kalman rate is not wired".into()),
        })
    }

    fn run2(
        &self,
        c: &mut dyn Controller<2, 1, Diagnostics = Acceleration<2>>,
        traj: &dyn Trajectory<2>,
        duration: f64,
    ) -> Res<Vec<Sample<2, 1, Acceleration<2>>>> {
        // Both experiments start from the horizontal arm at rest (the step's first pulse
        // then moves it, as in the paper).
        let x0 = State::at_rest(Vector2::zeros(), SVector::zeros());
        let testbed = self.testbed::<2>(duration);
        let mut c = self.wrap(c)?;
        Ok(if self.e.plant.friction.is_some() {
            let truth = self.truth_with_friction()?;
            simulate(&truth, &mut Rk4Stepper, &mut *c, traj, x0, &testbed)?
        } else {
            let truth = self.e.build_plant()?;
            // By `Default`: a unit struct here, a stateful stepper on newer trees.
            #[allow(clippy::default_constructed_unit_structs)]
            let mut stepper = CarriedTrigRk4::default();
            simulate(&truth, &mut stepper, &mut *c, traj, x0, &testbed)?
        })
    }

    /// Table 1's plant with the preset's joint friction, as the general chain (built here
    /// from the public model API, so that it does not depend on how `PaperExperiment`
    /// builds its own truth plant).
    fn truth_with_friction(&self) -> Res<PlanarArmOnBase<2, 1>> {
        let f = self
            .e
            .plant
            .friction
            .ok_or("no joint friction configured")?;
        let general = self.e.plant.table1.build()?;
        let links = (*general.links()).map(|l| l.with_friction(f.viscous, f.coulomb, f.sharpness));
        Ok(
            PlanarArmOnBase::new(links, *general.base(), general.gravity())?.with_origin(
                BaseOrigin::StaticEquilibrium {
                    q: SeedPaper::hanging(),
                },
            )?,
        )
    }

    fn arm3(&self) -> Res<PlanarArmOnBase<3, 1>> {
        let arm = RedundantArm::default();
        Ok(match self.e.plant.friction {
            Some(f) => arm.build_with_friction(f.viscous, f.coulomb, f.sharpness)?,
            None => arm.build()?,
        })
    }

    fn run3(
        &self,
        c: &mut dyn Controller<3, 1, Diagnostics = Acceleration<3>>,
        traj: &dyn Trajectory<3>,
        x0: State<3, 1>,
        duration: f64,
    ) -> Res<Vec<Sample<3, 1, Acceleration<3>>>> {
        let truth = self.arm3()?;
        let testbed = self.testbed::<3>(duration);
        let mut c = self.wrap(c)?;
        Ok(simulate(
            &truth,
            &mut Rk4Stepper,
            &mut *c,
            traj,
            x0,
            &testbed,
        )?)
    }

    /// Rough in-run cost of one step (ns): the best of 5 repetitions of 2000 calls at a
    /// representative sample of the controller's own run.
    fn step_ns<const N: usize>(
        &self,
        c: &mut dyn Controller<N, 1, Diagnostics = Acceleration<N>>,
        at: &Sample<N, 1, Acceleration<N>>,
        reference: &Reference<N>,
    ) -> Res<f64> {
        let mut c = self.wrap(c)?;
        let m = Measurement::exact(&at.state);
        c.control(at.t, &m, reference)?;
        let mut best = f64::INFINITY;
        for rep in 0..5 {
            let start = Instant::now();
            for k in 0..2000 {
                let t = at.t + (rep * 2000 + k + 1) as f64 * 1e-3;
                std::hint::black_box(c.control(t, &m, reference)?);
            }
            best = best.min(start.elapsed().as_nanos() as f64 / 2000.0);
        }
        Ok(best)
    }
}

/// One row of the table; NaN where a measure does not apply.
struct Row {
    experiment: &'static str,
    name: String,
    base_reduction: f64,
    residual_75: f64,
    residual_50: f64,
    link2_ss: f64,
    link1_overshoot: f64,
    tip: f64,
    peak_tau: f64,
    rms_tau: f64,
    ns: f64,
}

/// RMS over every switch's window `[s + from, s + 1]` of `x_b` minus the window's mean.
fn residual<const N: usize>(
    run: &[Sample<N, 1, Acceleration<N>>],
    switches: &[f64],
    from: f64,
) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for s in switches {
        let w: Vec<f64> = run
            .iter()
            .filter(|x| x.t >= s + from - 1e-9 && x.t <= s + 1.0 - 1e-9)
            .map(|x| x.state.xb[0])
            .collect();
        if w.is_empty() {
            continue;
        }
        let mean = w.iter().sum::<f64>() / w.len() as f64;
        sum += w.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>();
        n += w.len();
    }
    (sum / n.max(1) as f64).sqrt()
}

/// Write a run as `dir/EXPERIMENT--NAME.csv` (the name in ASCII words joined by `-`), what
/// the controller saw included.
fn save<const N: usize>(
    dir: &Path,
    experiment: &str,
    name: &str,
    run: &[Sample<N, 1, Acceleration<N>>],
) -> Res<()> {
    let slug = name
        .replace('ζ', "zeta")
        .split(|c: char| !(c.is_ascii_alphanumeric() || c == '.'))
        .filter(|w| !w.is_empty())
        .collect::<Vec<_>>()
        .join("-");
    std::fs::create_dir_all(dir).map_err(common::at(dir))?;
    let file = dir.join(format!("{experiment}--{slug}.csv"));
    write_csv(&file, run, Columns::TruthAndSeen).map_err(common::at(&file))?;
    Ok(())
}

fn torques<const N: usize>(run: &[Sample<N, 1, Acceleration<N>>]) -> (f64, f64) {
    (
        run.iter().map(|s| s.tau.amax()).fold(0.0, f64::max),
        rms(run.iter().map(|s| s.tau.norm())),
    )
}

/// The RMS joint error (the norm over all joints) against the unshaped step over the run
/// (a shaper's delay counts).
fn joints_vs_step(run: &[Sample<2, 1, Acceleration<2>>], step: &StepPulse<2>) -> f64 {
    rms(run.iter().map(|s| (step.at(s.t).q - s.state.q).norm()))
}

/// The RMS world-frame tip error against where the unshaped step puts the tip on a base at
/// rest (m).
fn tip_vs_step<M: TipKinematics<2, 1>>(
    model: &M,
    run: &[Sample<2, 1, Acceleration<2>>],
    step: &StepPulse<2>,
) -> f64 {
    rms(run.iter().map(|s| {
        let want = model.tip(&State::at_rest(step.at(s.t).q, SVector::zeros()));
        (s.tip.xy() - want.position).norm()
    }))
}

/// The common tracking bandwidth (rad/s): the joints' PD and the tip task of
/// reaction-null-space control, all critically damped.
const BANDWIDTH: f64 = 8.0;

const STEP_T: f64 = 10.0;

/// The paper's controller beside the ones a control engineer would pick instead, on the
/// same plant, in the same run: one table, and the Pareto front of the step as SVG.
#[derive(Parser)]
#[command(name = "compare")]
struct Cli {
    #[command(flatten)]
    preset: common::Preset,
    /// Output folder for pareto.svg (pareto_testbed.svg with --testbed) and each run's CSV
    /// (in runs/ or runs_testbed/, what the controller saw included); created, and checked writable before
    /// the run.
    #[arg(long, value_name = "DIR", default_value = "out/compare")]
    out: PathBuf,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // An unwritable folder is found before the few seconds of runs.
    if let Err(e) = common::writable(&cli.out) {
        eprintln!(
            "compare: --out {}: {}",
            cli.out.display(),
            common::causes(&e)
        );
        return ExitCode::from(2);
    }
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("compare: {}", common::causes(&*e));
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Res<()> {
    let Cli { preset, out } = cli;
    let testbed = preset.testbed;
    let runs = out.join(if testbed { "runs_testbed" } else { "runs" });
    let mut e = PaperExperiment::default();
    if testbed {
        e = e.with_testbed();
    }
    e.validate()?;
    let setting = Setting { e };
    let cpu = Instant::now();
    let model = setting.e.build_model()?;
    let pd = || Pd::from_poles(BANDWIDTH, 1.0);
    // The paper's law with the relative rate, as configured before the safe default
    // (issue 23): the committed comparison keeps its numbers.
    let stab = |z: f64| -> Result<Stabilizer<2, 1>, basedamp::error::ParameterError> {
        Ok(Stabilizer::paper(FastGain::Damping { zeta: z })?.with_relative_rate(true))
    };
    let stab_03 = stab(0.3)?;
    let dt = 1.0 / setting.e.bench.timing.sample_rate;
    let mut rows: Vec<Row> = Vec::new();
    let radius = setting.e.plant.table1.a1 + setting.e.plant.table1.a2;

    // ---- step (2-link) ----
    let step = StepPulse::paper(SVector::<f64, 2>::zeros());
    let switches = step.switch_times(STEP_T);
    let modes = fast_subsystem_modes(&model, &Vector2::new(1.0, 1.0))?;
    let (w, z) = (modes[0].natural_frequency, modes[0].damping_ratio);
    let zvd = Shaper::design(ShaperKind::Zvd, w, z)?;
    println!(
        "base mode at the pulse's posture (joints held): ω_n {w:.2} rad/s, ζ {z:.4}; the shapers are designed for it"
    );
    let shaped = |kind: ShaperKind| -> Res<ShapedTrajectory<StepPulse<2>, 2>> {
        Ok(ShapedTrajectory::new(
            step,
            Shaper::design(kind, w, z)?,
            SVector::zeros(),
        ))
    };
    let zvd_traj = ShapedTrajectory::new(step, zvd, SVector::zeros());
    let lqr_w = FullStateWeights::new(BANDWIDTH, 1e8, 1e5)?;
    type Make<'a> =
        Box<dyn Fn() -> Res<Box<dyn Controller<2, 1, Diagnostics = Acceleration<2>> + 'a>> + 'a>;
    let m = &model;
    // The paper's composite controller with stabilizer `st`, made anew for each run.
    let composite = move |st: Stabilizer<2, 1>| -> Make {
        Box::new(move || Ok(Box::new(Erased(CompositeController::new(m, pd(), st)))))
    };
    let step_set: Vec<(&str, Make, &dyn Trajectory<2>)> = vec![
        ("no damping", composite(Stabilizer::off()), &step),
        ("composite, stabilizer ζ 0.3", composite(stab_03), &step),
        (
            "add-on, stabilizer ζ 0.3",
            Box::new(move || Ok(Box::new(Erased(AddOnController::new(m, pd(), stab_03))))),
            &step,
        ),
        ("ZVD shaper alone", composite(Stabilizer::off()), &zvd_traj),
        (
            "ZVD shaper + stabilizer ζ 0.3",
            composite(stab_03),
            &zvd_traj,
        ),
        (
            "full-state LQR (CARE)",
            Box::new(move || {
                Ok(Box::new(Erased(
                    FullStateLqr::new(m, lqr_w)?.with_motion_budget(f64::INFINITY)?,
                )))
            }),
            &step,
        ),
        (
            "full-state LQR (DARE, at the sample rate)",
            Box::new(move || {
                Ok(Box::new(Erased(
                    FullStateLqr::discrete(m, lqr_w, dt)?.with_motion_budget(f64::INFINITY)?,
                )))
            }),
            &step,
        ),
    ];
    let mut step_runs = Vec::new();
    for (name, make, traj) in &step_set {
        let run = setting.run2(&mut *make()?, *traj, STEP_T)?;
        save(&runs, "step", name, &run)?;
        let at = run[1500];
        let ns = setting.step_ns(&mut *make()?, &at, &traj.at(at.t))?;
        step_runs.push((*name, run, ns));
    }
    let peak = base_peak(&step_runs[0].1, 0);
    let none_rms = normalized_base_rms(&step_runs[0].1, 0, peak);
    for (name, run, ns) in &step_runs {
        let (pk, rt) = torques(run);
        rows.push(Row {
            experiment: "step",
            name: name.to_string(),
            base_reduction: 100.0 * (1.0 - normalized_base_rms(run, 0, peak) / none_rms),
            residual_75: residual(run, &switches, 0.75),
            residual_50: residual(run, &switches, 0.5),
            link2_ss: steady_state_error(run, 1, (5.0, 8.0), &switches, 0.5),
            link1_overshoot: overshoot(run, 0, &switches),
            tip: normalized_tip_error(run, radius),
            peak_tau: pk,
            rms_tau: rt,
            ns: *ns,
        });
    }
    let zvd_cut = 1.0 - rows[3].residual_75 / rows[0].residual_75;

    // ---- circle (2-link) ----
    let sweep = JointSweep {
        start: Vector2::zeros(),
        sweep: std::f64::consts::TAU,
        duration: 3.0,
    };
    let circle_set: Vec<(&str, Make)> = vec![
        (
            "joint space, no damping",
            Box::new(move || {
                Ok(Box::new(Erased(CompositeController::new(
                    m,
                    pd(),
                    Stabilizer::off(),
                ))))
            }),
        ),
        (
            "joint space, stabilizer ζ 0.3",
            Box::new(move || Ok(Box::new(Erased(CompositeController::new(m, pd(), stab_03))))),
        ),
        (
            "world-frame tip tracking (DLS)",
            Box::new(move || {
                Ok(Box::new(Erased(WorldTipTracking::new(
                    m,
                    pd(),
                    Stabilizer::off(),
                    DampedLeastSquares::default(),
                )?)))
            }),
        ),
    ];
    let mut circle_base = 0.0;
    let mut circle_tips = Vec::new();
    for (k, (name, make)) in circle_set.iter().enumerate() {
        let run = setting.run2(&mut *make()?, &sweep, 4.0)?;
        save(&runs, "circle", name, &run)?;
        let at = run[1500];
        let ns = setting.step_ns(&mut *make()?, &at, &sweep.at(at.t))?;
        let b = rms(run.iter().map(|s| s.state.xb[0]));
        if k == 0 {
            circle_base = b;
        }
        let (pk, rt) = torques(&run);
        let tip = normalized_tip_error(&run, radius);
        circle_tips.push(tip);
        rows.push(Row {
            experiment: "circle 2-link",
            name: name.to_string(),
            base_reduction: 100.0 * (1.0 - b / circle_base),
            residual_75: f64::NAN,
            residual_50: f64::NAN,
            link2_ss: f64::NAN,
            link1_overshoot: f64::NAN,
            tip,
            peak_tau: pk,
            rms_tau: rt,
            ns,
        });
    }

    // ---- circle (3-link) and hold ----
    let arm = RedundantArm::default();
    let model3 = arm.build()?;
    let m3 = &model3;
    // The 3-link circle has the 2-link one's radius, from a bent, mid-range posture.
    let (start3, _) = arm.mid_range_posture(Vector2::new(radius, 0.0), 1.0)?;
    let sweep3 = JointSweep {
        start: start3,
        sweep: std::f64::consts::TAU,
        duration: 3.0,
    };
    type Make3<'a> =
        Box<dyn Fn() -> Res<Box<dyn Controller<3, 1, Diagnostics = Acceleration<3>> + 'a>> + 'a>;
    // The tip task at the common bandwidth (its default, 30 rad/s, holds the tip tighter).
    let rns_options = || RnsOptions {
        task_omega: BANDWIDTH,
        ..RnsOptions::default()
    };
    let rns_set: Vec<(&str, Make3)> = vec![
        (
            "world frame, no base damping (posture null space)",
            Box::new(move || {
                Ok(Box::new(Erased(ReactionNullSpace::new(
                    m3,
                    rns_options().without_base_damping(),
                )?)))
            }),
        ),
        (
            "reaction null space",
            Box::new(move || Ok(Box::new(Erased(ReactionNullSpace::new(m3, rns_options())?)))),
        ),
    ];
    let mut circle3 = Vec::new();
    let mut base3 = 0.0;
    for (k, (name, make)) in rns_set.iter().enumerate() {
        let x0 = State::at_rest(start3, SVector::zeros());
        let run = setting.run3(&mut *make()?, &sweep3, x0, 4.0)?;
        save(&runs, "circle3", name, &run)?;
        let at = run[1500];
        let ns = setting.step_ns(&mut *make()?, &at, &sweep3.at(at.t))?;
        let b = rms(run.iter().map(|s| s.state.xb[0]));
        if k == 0 {
            base3 = b;
        }
        let (pk, rt) = torques(&run);
        let tip = normalized_tip_error(&run, radius);
        circle3.push((tip, b));
        rows.push(Row {
            experiment: "circle 3-link",
            name: name.to_string(),
            base_reduction: 100.0 * (1.0 - b / base3),
            residual_75: f64::NAN,
            residual_50: f64::NAN,
            link2_ss: f64::NAN,
            link1_overshoot: f64::NAN,
            tip,
            peak_tau: pk,
            rms_tau: rt,
            ns,
        });
    }
    let mut holds = Vec::new();
    for sign in [1.0, -1.0] {
        let h = HoldExperiment::new(arm, 5e-3 * sign)?;
        let x0 = h.initial_state()?;
        let mut base_off = 0.0;
        for (k, (name, make)) in rns_set.iter().enumerate() {
            let run = setting.run3(&mut *make()?, &h.reference(), x0, 4.0)?;
            let hold = if sign > 0.0 { "hold+5mm" } else { "hold-5mm" };
            save(&runs, hold, name, &run)?;
            let metrics = h.metrics(&run);
            let at = run[500];
            let ns = setting.step_ns(&mut *make()?, &at, &h.reference())?;
            if k == 0 {
                base_off = metrics.base_rms;
            }
            holds.push((sign, k, metrics));
            rows.push(Row {
                experiment: if sign > 0.0 {
                    "hold +5 mm"
                } else {
                    "hold −5 mm"
                },
                name: name.to_string(),
                base_reduction: 100.0 * (1.0 - metrics.base_rms / base_off),
                residual_75: f64::NAN,
                residual_50: f64::NAN,
                link2_ss: f64::NAN,
                link1_overshoot: f64::NAN,
                tip: metrics.tip_error_max / radius,
                peak_tau: metrics.peak_torque,
                rms_tau: metrics.rms_torque,
                ns,
            });
        }
    }

    // ---- the table ----
    let loop_name = if testbed {
        "test-bed preset (10 ms lag + 1-sample delay, joint friction, base rate from the filtered difference of a 0.1 mm sensor, 4096-count encoders)"
    } else {
        "ideal loop (1 kHz, exact measurements)"
    };
    println!(
        "compare: {loop_name}; every controller tracks at {BANDWIDTH} rad/s, ζ 1 (the joints' PD; reaction null space: its tip task)"
    );
    println!(
        "{:<14} {:<44} {:>8} {:>10} {:>10} {:>10} {:>7} {:>9} {:>7} {:>7} {:>7}",
        "experiment",
        "controller",
        "base red",
        "resid .75-1",
        "resid .5-1",
        "link-2 ess",
        "l1 os %",
        "tip /r",
        "τ peak",
        "τ rms",
        "ns/step"
    );
    let f = |v: f64, p: usize| {
        if v.is_nan() {
            "—".to_string()
        } else {
            format!("{v:.p$e}")
        }
    };
    for r in &rows {
        println!(
            "{:<14} {:<44} {:>7.1}% {:>10} {:>10} {:>10} {:>7} {:>9} {:>7.3} {:>7.3} {:>7.0}",
            r.experiment,
            r.name,
            r.base_reduction,
            f(r.residual_75, 2),
            f(r.residual_50, 2),
            f(r.link2_ss, 2),
            if r.link1_overshoot.is_nan() {
                "—".to_string()
            } else {
                format!("{:.1}", r.link1_overshoot)
            },
            f(r.tip, 2),
            r.peak_tau,
            r.rms_tau,
            r.ns
        );
    }
    println!(
        "base red: normalized-rms base reduction against the experiment's first row (step, circle: rms of x_b over the run; hold: rms over 4 s)"
    );
    println!(
        "resid: rms of x_b about its window mean, 0.75–1 s and 0.5–1 s after each switch (m); link-2 ess: 5–8 s, 0.5 s after each switch (rad)"
    );
    println!(
        "tip /r: rms world-frame tip error over the circle's radius (hold: the largest tip error over 0.3 m); τ in N m"
    );
    println!(
        "ns/step: a rough in-run timing (best of 5 × 2000 calls at one sample of the controller's own run, estimator included on the test bed); the criterion benches are the reference"
    );
    println!(
        "ZVD shaper: delay {:.4} s, residual 0.75–1 s after each switch {:.1}% lower than unshaped",
        zvd.delay(),
        100.0 * zvd_cut
    );
    println!(
        "circle, 2-link: world-frame tip error {:.3}× the joint-space controller's",
        circle_tips[2] / circle_tips[0]
    );
    println!(
        "circle, 3-link: RNS tip error {:.2e} of the radius, base rms {:+.1}% against no base damping",
        circle3[1].0,
        100.0 * (circle3[1].1 / circle3[0].1 - 1.0)
    );
    for (sign, k, h) in &holds {
        let off = holds
            .iter()
            .find(|(s, j, _)| s == sign && *j == 0)
            .map_or(f64::NAN, |(_, _, m)| m.peak_torque);
        println!(
            "hold {:+} mm, {}: base amplitude after 1 s {:.1}% of the start, largest tip error {:.2e} m, peak torque {:.2}× the undamped run's",
            5.0 * sign,
            if *k == 1 { "RNS" } else { "no base damping" },
            100.0 * h.amplitude_after_1s,
            h.tip_error_max,
            h.peak_torque / off
        );
    }

    // ---- Pareto sweep on the step ----
    let point = |run: &[Sample<2, 1, Acceleration<2>>]| {
        (
            joints_vs_step(run, &step),
            100.0 * (1.0 - normalized_base_rms(run, 0, peak) / none_rms),
            tip_vs_step(m, run, &step),
        )
    };
    println!(
        "Pareto (step): (x, y) = (rms joint error, all joints, against the unshaped step over 10 s (rad), base reduction (%)); tip: rms world-frame tip error against the unshaped step's (m)"
    );
    // A tuning whose loop diverges is reported and left off the figure.
    let sweep_point =
        |label: String,
         c: &mut dyn Controller<2, 1, Diagnostics = Acceleration<2>>,
         traj: &dyn Trajectory<2>| match setting.run2(c, traj, STEP_T) {
            Ok(run) => {
                let p = point(&run);
                println!("  {label:<36} ({:.4}, {:.1})  tip {:.4}", p.0, p.1, p.2);
                Some((p.0, p.1))
            }
            Err(err) => {
                println!("  {label}: no point ({err})");
                None
            }
        };
    let mut stab_pts = Vec::new();
    for zeta in [0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.7] {
        let mut c = Erased(CompositeController::new(m, pd(), stab(zeta)?));
        stab_pts.extend(sweep_point(format!("stabilizer ζ {zeta}"), &mut c, &step));
    }
    let lqr_weights = [(1e5, 0.0), (1e6, 0.0), (1e7, 1e4), (1e8, 1e5), (1e9, 1e6)];
    let mut lqr_pts = Vec::new();
    let mut dlqr_pts = Vec::new();
    for (base, rate) in lqr_weights {
        let w = FullStateWeights::new(BANDWIDTH, base, rate)?;
        let label = format!("LQR base {base:e}, rate {rate:e}");
        let mut c = Erased(FullStateLqr::new(m, w)?.with_motion_budget(f64::INFINITY)?);
        lqr_pts.extend(sweep_point(format!("{label} (CARE)"), &mut c, &step));
        let mut c = Erased(FullStateLqr::discrete(m, w, dt)?.with_motion_budget(f64::INFINITY)?);
        dlqr_pts.extend(sweep_point(format!("{label} (DARE)"), &mut c, &step));
    }
    let mut shaper_pts = Vec::new();
    for kind in [
        ShaperKind::Zv,
        ShaperKind::Zvd,
        ShaperKind::Ei { tolerance: 0.05 },
    ] {
        let traj = shaped(kind)?;
        let mut c = Erased(CompositeController::new(m, pd(), Stabilizer::off()));
        shaper_pts.extend(sweep_point(format!("shaper {kind:?}"), &mut c, &traj));
    }
    let none_pt = point(&step_runs[0].1);
    println!(
        "  {:<36} ({:.4}, {:.1})  tip {:.4}",
        "no damping", none_pt.0, none_pt.1, none_pt.2
    );
    let dominated = lqr_pts
        .iter()
        .filter(|(e, r)| stab_pts.iter().any(|(se, sr)| se <= e && sr >= r))
        .count();
    println!(
        "  LQR (CARE) points dominated by a stabilizer point: {dominated} of {}",
        lqr_pts.len()
    );
    let series =
        |label: &str, color: &'static str, dash: &'static str, pts: &[(f64, f64)]| Series {
            label: label.to_string(),
            color,
            dash,
            points: pts.to_vec(),
        };
    // A lone point is drawn as a short tick.
    let tick = |(x, y): (f64, f64)| vec![(x - 1e-4, y), (x + 1e-4, y)];
    // The excess over the undamped run's joint error (which the step itself dominates).
    let excess = |pts: &[(f64, f64)]| -> Vec<(f64, f64)> {
        pts.iter().map(|(x, y)| (x - none_pt.0, *y)).collect()
    };
    let all = vec![
        series("no damping", "black", "", &tick((1e-4, 0.0))),
        series("stabilizer, ζ 0.05…0.4", "#1f77b4", "", &excess(&stab_pts)),
        series("full-state LQR (CARE)", "#d62728", "", &excess(&lqr_pts)),
        series(
            "full-state LQR (DARE)",
            "#ff9896",
            "4 3",
            &excess(&dlqr_pts),
        ),
        series("shaper ZV, ZVD, EI", "#2ca02c", "", &excess(&shaper_pts)),
    ];
    let title = |what: &str| {
        format!(
            "step, {}: base reduction against the joints' tracking cost{what}",
            if testbed {
                "test-bed preset"
            } else {
                "ideal loop"
            }
        )
    };
    let panel = |what: &str, x_range| Panel {
        title: title(what),
        x_label:
            "rms joint error (all joints) vs the unshaped step, minus the undamped run's (rad)"
                .into(),
        y_label: "base normalized-rms reduction (%)".into(),
        x_range,
        equal_aspect: false,
        series: all.clone(),
    };
    let panels = [
        panel("", None),
        panel(" (feedback only)", Some((-0.002, 0.12))),
    ];
    std::fs::create_dir_all(&out).map_err(common::at(&out))?;
    let file = out.join(if testbed {
        "pareto_testbed.svg"
    } else {
        "pareto.svg"
    });
    std::fs::write(&file, svg(&panels)).map_err(common::at(&file))?;
    println!("wrote {}", file.display());
    println!(
        "(the whole comparison took {:.1} s)",
        cpu.elapsed().as_secs_f64()
    );
    Ok(())
}
