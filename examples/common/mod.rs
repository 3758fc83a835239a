//! Command-line options shared by the experiment examples.
#![allow(dead_code)]

use basedamp::control::{FastGain, Stabilizer};
use basedamp::experiments::{BaseRate, ExperimentError, JointFriction, PaperExperiment, Structure};
use basedamp::integrate::IntegrationError;
use basedamp::presets::Rocking;
use basedamp::sim::observe::Columns;
use basedamp::sim::{Excitation, LoopOptions, Sensors, SimulationError, Spectrum};
use clap::error::ErrorKind;
use clap::{Args, CommandFactory, FromArgMatches, Parser, ValueEnum};
use nalgebra::SVector;
use std::path::{Path, PathBuf};

/// An error and its causes, outermost first: `the simulation failed: the controller gave no
/// command at t = 0 s: the base rate ẋ_b is not measured: …`.
pub fn causes(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(inner) = source {
        text.push_str(": ");
        text.push_str(&inner.to_string());
        source = inner.source();
    }
    text
}

/// A finite number (NaN and infinities are refused here; signs and ranges are the
/// library's to check, so that its message names the field).
pub fn finite(v: &str) -> Result<f64, String> {
    v.trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| format!("'{v}' is not a finite number"))
}

/// `A,B` as two finite numbers.
fn two_numbers(v: &str) -> Result<(f64, f64), String> {
    let (a, b) = v
        .split_once(',')
        .ok_or_else(|| format!("'{v}' is not two numbers A,B"))?;
    Ok((finite(a)?, finite(b)?))
}

/// How the stabilizer's fast gain is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum StabilizerKind {
    /// Active damping at the base's own frequencies.
    Damping,
    /// Pole placement at --omega.
    Pole,
    /// No stabilizer.
    Off,
}

/// The controller structure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum StructureKind {
    /// The composite controller (the paper's).
    Composite,
    /// The stabilizer added on to the tracking command.
    Addon,
}

/// Where the stabilizer's base rate comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum RateSource {
    /// A rate sensor (noise 15x the displacement sensor's, in m/s).
    Measured,
    /// The filtered difference of the base displacement sensor (cutoff --rate-cutoff).
    Difference,
    /// A steady-state Kalman filter on the base model, the arm's reaction as known input.
    Kalman,
}

/// The damping ratio of `--stabilizer damping` and `pole` when `--zeta` is not given
/// (`PaperExperiment::default()`'s).
const ZETA: f64 = 0.3;
/// The cutoff of `--rate difference` when `--rate-cutoff` is not given (the test-bed
/// preset's).
const RATE_CUTOFF: f64 = 60.0;
/// The process noise of `--rate kalman` when `--process-noise` is not given.
const PROCESS_NOISE: f64 = 0.5;

/// The options of the experiment examples (step_experiment, circle_experiment). Defaults
/// reproduce the paper's setting; options left out keep the `--testbed` preset's values
/// when it is given, and the others override it.
#[derive(Args, Debug, Clone)]
pub struct ExperimentArgs {
    /// Controller sample rate, zero-order hold (Hz).
    #[arg(long, value_name = "HZ", value_parser = finite, help_heading = "Loop",
        default_value_t = LoopOptions::default().sample_rate)]
    pub sample_rate: f64,
    /// Largest RK4 plant step (s).
    #[arg(long, value_name = "S", value_parser = finite, help_heading = "Loop",
        default_value_t = LoopOptions::default().plant_step)]
    pub plant_step: f64,

    /// Fast gain of the stabilizer.
    #[arg(long, value_name = "KIND", value_enum, help_heading = "Controller",
        default_value_t = StabilizerKind::Damping)]
    pub stabilizer: StabilizerKind,
    /// Fast damping ratio (dimensionless) [default: 0.3]; not with --stabilizer off.
    #[arg(long, value_name = "Z", value_parser = finite, help_heading = "Controller")]
    pub zeta: Option<f64>,
    /// Fast natural frequency (rad/s) [default: the base's own]; only with --stabilizer pole.
    #[arg(long, value_name = "W", value_parser = finite, help_heading = "Controller")]
    pub omega: Option<f64>,
    /// Bandwidth of the law the fuzzy controllers learn (rad/s).
    #[arg(long, value_name = "W", value_parser = finite, help_heading = "Controller",
        default_value_t = PaperExperiment::default().design.slow_omega)]
    pub slow_omega: f64,
    /// Feed back the paper's ζ₂ = ε ξ̇ instead of the rate relative to the slow manifold
    /// (no unit; default off); not with --stabilizer off.
    #[arg(long, help_heading = "Controller")]
    pub paper_rate: bool,
    /// Controller structure.
    #[arg(long, value_name = "KIND", value_enum, help_heading = "Controller",
        default_value_t = StructureKind::Composite)]
    pub structure: StructureKind,
    /// Payload mismatch: the controller believes m2 is (1+F) m2 (fraction).
    #[arg(long, value_name = "F", value_parser = finite, help_heading = "Controller",
        default_value_t = PaperExperiment::default().plant.payload)]
    pub mismatch: f64,
    /// Base rate for the stabilizer [default: measured; --testbed: difference].
    #[arg(long, value_name = "SOURCE", value_enum, help_heading = "Controller")]
    pub rate: Option<RateSource>,
    /// Cutoff of the filtered difference (rad/s) [default: 60]; only with --rate
    /// difference, or --testbed without --rate.
    #[arg(long, value_name = "W", value_parser = finite, help_heading = "Controller")]
    pub rate_cutoff: Option<f64>,
    /// Unknown base acceleration of the Kalman filter (m/s²) [default: 0.5]; only with
    /// --rate kalman.
    #[arg(long, value_name = "A", value_parser = finite, help_heading = "Controller")]
    pub process_noise: Option<f64>,

    /// Encoder resolution (rad per count) [default: none; --testbed: 2π/4096].
    #[arg(long, value_name = "RES", value_parser = finite, help_heading = "Sensors")]
    pub encoder: Option<f64>,
    /// Joint-angle noise, standard deviation (rad).
    #[arg(long, value_name = "SIGMA", value_parser = finite, help_heading = "Sensors",
        default_value_t = Sensors::default().encoder_noise)]
    pub encoder_noise: f64,
    /// Joint-rate noise, standard deviation (rad/s).
    #[arg(long, value_name = "SIGMA", value_parser = finite, help_heading = "Sensors",
        default_value_t = Sensors::default().joint_rate_noise)]
    pub joint_rate_noise: f64,
    /// Joint-rate resolution (rad/s per count): measured rates are rounded to it [default:
    /// none].
    #[arg(long, value_name = "RES", value_parser = finite, help_heading = "Sensors")]
    pub rate_resolution: Option<f64>,
    /// Base displacement sensor noise, standard deviation (m) [default: 0; --testbed:
    /// 0.0001]; a measured rate gets 15x that (m/s).
    #[arg(long, value_name = "SIGMA", value_parser = finite, help_heading = "Sensors")]
    pub noise: Option<f64>,
    /// Base displacement sensor bias (m).
    #[arg(long, value_name = "B", value_parser = finite, help_heading = "Sensors",
        default_value_t = Sensors::default().base_bias)]
    pub base_bias: f64,
    /// Seed of the sensor noise and of --sea (whole number).
    #[arg(long, value_name = "N", help_heading = "Sensors",
        default_value_t = Sensors::default().seed)]
    pub seed: u64,

    /// Torque saturation on every joint (N m) [default: none].
    #[arg(long, value_name = "NM", value_parser = finite, help_heading = "Actuators")]
    pub torque_limit: Option<f64>,
    /// Torque rate limit on every joint (N m/s) [default: none].
    #[arg(long, value_name = "NMS", value_parser = finite, help_heading = "Actuators")]
    pub rate_limit: Option<f64>,
    /// First-order actuator lag on every joint (s) [default: 0; --testbed: 0.01].
    #[arg(long, value_name = "S", value_parser = finite, help_heading = "Actuators")]
    pub lag: Option<f64>,
    /// Transport delay (samples) [default: 0; --testbed: 1].
    #[arg(long, value_name = "N", help_heading = "Actuators")]
    pub delay: Option<usize>,

    /// Joint friction: viscous (N m s/rad) and Coulomb (N m) [default: none; --testbed:
    /// 0.002,0.005].
    #[arg(long, value_name = "FV,FC", value_parser = two_numbers, help_heading = "Truth plant")]
    pub friction: Option<(f64, f64)>,
    /// Unmodelled base rocking at this frequency (Hz), pivot 0.1 m below the shoulder
    /// [default: none].
    #[arg(long, value_name = "HZ", value_parser = finite, help_heading = "Truth plant")]
    pub rocking: Option<f64>,
    /// Sinusoidal base force: amplitude (N) and frequency (Hz) [default: none].
    #[arg(long, value_name = "AMP,HZ", value_parser = two_numbers, help_heading = "Truth plant",
        conflicts_with = "sea")]
    pub sine: Option<(f64, f64)>,
    /// JONSWAP sea-state base force: significant height (m) and peak period (s); gamma
    /// 3.3, 200 N per m of wave, 256 components, --seed [default: none].
    #[arg(long, value_name = "HS,TP", value_parser = two_numbers, help_heading = "Truth plant")]
    pub sea: Option<(f64, f64)>,

    #[command(flatten)]
    pub preset: Preset,
}

/// The test-bed preset, shared by the experiments and `compare`.
#[derive(Args, Debug, Clone, Copy)]
pub struct Preset {
    /// Test-bed preset: 10 ms lag + one-sample delay, joint friction 0.002,0.005, base rate
    /// from the filtered difference of a 0.1 mm-noise displacement sensor, 4096-count
    /// encoders (default off).
    #[arg(long, help_heading = "Presets")]
    pub testbed: bool,
}

/// The command line of an experiment example: its options and the output folder.
#[derive(Parser, Debug)]
#[command(allow_negative_numbers = true)]
struct ExperimentCli {
    #[command(flatten)]
    experiment: ExperimentArgs,
    /// Output folder for the CSV and SVG files (created, and checked writable before the run).
    #[arg(long, value_name = "DIR", help_heading = "Output")]
    out: Option<PathBuf>,
    #[command(flatten)]
    log: LogArgs,
}

/// The CSV columns option, shared by the examples that write runs.
#[derive(Args, Debug, Clone, Copy)]
pub struct LogArgs {
    /// Also write what the controller saw into the CSVs: measured joint angles and rates,
    /// the base displacement and rate it acted on, and that rate's error.
    #[arg(long, help_heading = "Output")]
    pub measurements: bool,
}

impl LogArgs {
    /// The columns the option asks for.
    pub fn columns(&self) -> Columns {
        if self.measurements {
            Columns::TruthAndSeen
        } else {
            Columns::Truth
        }
    }
}

pub struct Cli {
    pub experiment: PaperExperiment,
    pub out: PathBuf,
    pub columns: Columns,
}

/// The command-line flag of a library parameter, for messages: the library names the
/// field (`Actuators::lag (s)`), the user typed the flag.
const FLAGS: &[(&str, &str)] = &[
    ("LoopOptions::sample_rate", "--sample-rate"),
    ("LoopOptions::plant_step", "--plant-step"),
    ("FastGain::Damping::zeta", "--zeta"),
    ("FastGain::PolePlacement::zeta", "--zeta"),
    ("FastGain::PolePlacement::omega", "--omega"),
    ("PaperDesign::slow_omega", "--slow-omega"),
    ("PaperPlant::payload", "--mismatch"),
    ("BaseRate::FilteredDifference", "--rate-cutoff"),
    ("BaseRate::Kalman", "--process-noise"),
    ("JointFriction", "--friction"),
    ("Rocking", "--rocking"),
    ("Actuators::lag", "--lag"),
    ("Actuators::delay", "--delay"),
    ("Actuators::torque_limit", "--torque-limit"),
    ("Actuators::rate_limit", "--rate-limit"),
    ("Sensors::encoder_resolution", "--encoder"),
    ("Sensors::encoder_noise", "--encoder-noise"),
    ("Sensors::joint_rate_noise", "--joint-rate-noise"),
    ("Sensors::rate_resolution", "--rate-resolution"),
    ("Sensors::base_noise", "--noise"),
    ("Sensors::base_rate", "--noise"),
    ("Sensors::base_bias", "--base-bias"),
];

/// The flag behind a refused experiment: the parameter named in the error, or the loop
/// option that makes the run too long.
fn flag_of(e: &ExperimentError) -> Option<&'static str> {
    let parameter = match e {
        ExperimentError::Parameter(p) => Some(p),
        ExperimentError::Simulation(SimulationError::Parameter(p)) => Some(p),
        ExperimentError::Simulation(SimulationError::TooManySamples { .. }) => {
            return Some("--sample-rate");
        }
        ExperimentError::Simulation(SimulationError::Integration(
            IntegrationError::TooManySteps { .. },
        )) => return Some("--plant-step"),
        _ => None,
    }?;
    FLAGS
        .iter()
        .find(|(field, _)| parameter.name.starts_with(field))
        .map(|(_, flag)| *flag)
}

/// A refusal: clap's kind of error (both exit 2) and the message, which names the option.
type Refusal = (ErrorKind, String);

fn invalid(flag: &str, e: &dyn std::error::Error) -> Refusal {
    (
        ErrorKind::ValueValidation,
        format!("invalid value for '{flag}': {}", causes(e)),
    )
}

fn not_applicable(what: String) -> Refusal {
    (ErrorKind::ArgumentConflict, what)
}

impl ExperimentArgs {
    /// The experiment the options describe, checked whole: every refusal names the option,
    /// and comes before any work.
    pub fn experiment(&self) -> Result<PaperExperiment, Refusal> {
        let a = self;
        let pole = a.stabilizer == StabilizerKind::Pole;
        let off = a.stabilizer == StabilizerKind::Off;
        if a.omega.is_some() && !pole {
            return Err(not_applicable(
                "--omega applies only to --stabilizer pole".into(),
            ));
        }
        for (given, flag) in [(a.zeta.is_some(), "--zeta"), (a.paper_rate, "--paper-rate")] {
            if given && off {
                return Err(not_applicable(format!(
                    "{flag} does not apply to --stabilizer off"
                )));
            }
        }
        if a.process_noise.is_some() && a.rate != Some(RateSource::Kalman) {
            return Err(not_applicable(
                "--process-noise applies only to --rate kalman".into(),
            ));
        }
        let difference = match a.rate {
            Some(r) => r == RateSource::Difference,
            None => a.preset.testbed,
        };
        if a.rate_cutoff.is_some() && !difference {
            return Err(not_applicable(
                "--rate-cutoff applies only to --rate difference (or --testbed's)".into(),
            ));
        }

        // The preset first, so that the options given override it.
        let mut e = PaperExperiment::default();
        if a.preset.testbed {
            e = e.with_testbed();
        }
        e.bench.timing.sample_rate = a.sample_rate;
        e.bench.timing.plant_step = a.plant_step;
        e.design.slow_omega = a.slow_omega;
        e.plant.payload = a.mismatch;
        e.design.structure = match a.structure {
            StructureKind::Composite => Structure::Composite,
            StructureKind::Addon => Structure::AddOn,
        };
        if let Some(r) = a.encoder {
            e.bench.sensors.encoder_resolution = Some(r);
        }
        e.bench.sensors.encoder_noise = a.encoder_noise;
        e.bench.sensors.joint_rate_noise = a.joint_rate_noise;
        if let Some(r) = a.rate_resolution {
            e.bench.sensors.rate_resolution = Some(r);
        }
        e.bench.sensors.base_bias = a.base_bias;
        e.bench.sensors.seed = a.seed;
        if let Some(t) = a.torque_limit {
            e.bench.actuators.torque_limit = SVector::repeat(t);
        }
        if let Some(r) = a.rate_limit {
            e.bench.actuators.rate_limit = SVector::repeat(r);
        }
        if let Some(l) = a.lag {
            e.bench.actuators.lag = SVector::repeat(l);
        }
        if let Some(d) = a.delay {
            e.bench.actuators.delay = d;
        }
        if let Some((viscous, coulomb)) = a.friction {
            e.plant.friction = Some(JointFriction {
                viscous,
                coulomb,
                sharpness: 100.0,
            });
        }
        if let Some(frequency) = a.rocking {
            e.plant.rocking = Some(Rocking {
                frequency,
                ..Rocking::default()
            });
        }
        if let Some(s) = a.noise {
            e.bench.sensors.base_noise = s;
            if e.bench.sensors.base_rate.is_some() {
                e.bench.sensors.base_rate = Some(15.0 * s);
            }
        }
        match a.rate {
            None => {}
            Some(RateSource::Measured) => {
                e.design.base_rate = BaseRate::Measured;
                e.bench.sensors.base_rate = Some(15.0 * e.bench.sensors.base_noise);
            }
            Some(RateSource::Difference) => {
                e.bench.sensors.base_rate = None;
            }
            Some(RateSource::Kalman) => {
                e.design.base_rate = BaseRate::Kalman {
                    process_noise: a.process_noise.unwrap_or(PROCESS_NOISE),
                };
                e.bench.sensors.base_rate = None;
            }
        }
        if difference {
            e.design.base_rate = BaseRate::FilteredDifference {
                cutoff: a.rate_cutoff.unwrap_or(RATE_CUTOFF),
            };
        }
        e.bench.excitation = match (a.sine, a.sea) {
            (Some((amp, hz)), _) => Excitation::sinusoid(SVector::repeat(amp), hz, 0.0)
                .map_err(|err| invalid("--sine", &err))?,
            (None, Some((hs, tp))) => Excitation::random(
                &Spectrum::Jonswap { hs, tp, gamma: 3.3 },
                SVector::repeat(200.0),
                256,
                a.seed,
            )
            .map_err(|err| invalid("--sea", &err))?,
            (None, None) => Excitation::None,
        };
        let zeta = a.zeta.unwrap_or(ZETA);
        let gain = match a.stabilizer {
            StabilizerKind::Damping => FastGain::Damping { zeta },
            StabilizerKind::Pole => {
                let base_omega = (e.plant.table1.kb
                    / (e.plant.table1.mb + e.plant.table1.m1 + e.plant.table1.m2))
                    .sqrt();
                FastGain::PolePlacement {
                    omega: a.omega.unwrap_or(base_omega),
                    zeta,
                }
            }
            StabilizerKind::Off => FastGain::Off,
        };
        // The paper's law (the experiments' configuration) with the rate chosen; its
        // constructor checks the gain, named by the option that set it.
        e.design.stabilizer = Stabilizer::paper(gain)
            .map_err(|err| {
                let flag = if err.name.ends_with("omega") {
                    "--omega"
                } else {
                    "--zeta"
                };
                invalid(flag, &err)
            })?
            .with_relative_rate(!a.paper_rate);
        // The excitation's own refusals (above the plant step's Nyquist rate) name the
        // option that set it.
        let excitation_flag = if a.sine.is_some() { "--sine" } else { "--sea" };
        e.validate().map_err(|err| match flag_of(&err) {
            Some(flag) => invalid(flag, &err),
            None if causes(&err).contains("Excitation") => invalid(excitation_flag, &err),
            None => (ErrorKind::ValueValidation, causes(&err)),
        })?;
        Ok(e)
    }
}

/// The command of experiment `name` (`step_experiment`, about `title`), its `--out`
/// defaulting to `out/<name>`.
fn command(name: &str, title: &str) -> clap::Command {
    // Without its `string` feature clap holds `&'static str`: the few bytes are leaked,
    // once per process (a few times in the tests).
    let leak = |s: String| -> &'static str { s.leak() };
    ExperimentCli::command()
        .name(leak(format!("{name}_experiment")))
        .about(leak(format!("{title} of the paper")))
        .mut_arg("out", |a| a.default_value(leak(format!("out/{name}"))))
}

/// Parse and check the experiment's command line (`args` without the program name): the
/// options, or clap's error, which exits 2 for a refusal (`--help` is an error of kind
/// `DisplayHelp`, exit 0).
pub fn parse_args(
    name: &str,
    title: &str,
    args: impl IntoIterator<Item = String>,
) -> Result<Cli, clap::Error> {
    let mut cmd = command(name, title);
    let program = cmd.get_name().to_string();
    let matches = cmd.try_get_matches_from_mut(std::iter::once(program).chain(args))?;
    let cli = ExperimentCli::from_arg_matches(&matches).map_err(|e| e.with_cmd(&cmd))?;
    let experiment = cli
        .experiment
        .experiment()
        .map_err(|(kind, message)| cmd.error(kind, message))?;
    let out = cli.out.unwrap_or_else(|| PathBuf::from("out").join(name));
    Ok(Cli {
        experiment,
        out,
        columns: cli.log.columns(),
    })
}

/// Clap's help (exit 0) or refusal (exit 2) written to the stream it belongs on, for the
/// commands that take their streams as arguments (fis_eval, train_fuzzy); its exit status.
pub fn usage(e: &clap::Error, out: &mut dyn std::io::Write, err: &mut dyn std::io::Write) -> u8 {
    let text = e.render().to_string();
    let _ = if e.use_stderr() {
        err.write_all(text.as_bytes())
    } else {
        out.write_all(text.as_bytes())
    };
    u8::try_from(e.exit_code()).unwrap_or(2)
}

/// An I/O error and the path it concerns (`io::Error` does not name it).
#[derive(Debug)]
pub struct AtPath {
    pub path: PathBuf,
    pub source: std::io::Error,
}

impl std::fmt::Display for AtPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.path.display())
    }
}

impl std::error::Error for AtPath {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.source)
    }
}

/// `map_err(at(path))`: the error names `path`.
pub fn at(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> AtPath + '_ {
    move |source| AtPath {
        path: path.to_path_buf(),
        source,
    }
}

/// The file that writing `path` replaces: `path`, or the end of its chain of symbolic
/// links (a relative link read from the link's folder).
fn link_target(path: &Path) -> std::io::Result<PathBuf> {
    let mut p = path.to_path_buf();
    // Linux's own limit on links followed.
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&p)?;
                p = match p.parent() {
                    Some(dir) if link.is_relative() => dir.join(link),
                    _ => link,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(std::io::Error::other("too many levels of symbolic links"))
}

/// The existing file at `target`, if any; an error if it is not a regular file (a folder,
/// a device, a FIFO, a socket), which a rename would replace or a write would not reach.
fn existing_file(target: &Path) -> std::io::Result<Option<std::fs::Metadata>> {
    let m = match std::fs::metadata(target) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e),
    };
    if m.is_file() {
        return Ok(Some(m));
    }
    let what = if m.is_dir() {
        "a folder"
    } else {
        special_kind(&m.file_type())
    };
    Err(std::io::Error::other(format!(
        "{what}, not a regular file: refused"
    )))
}

/// The target's check, saying where a symbolic link led.
fn check_target(path: &Path, target: &Path) -> std::io::Result<Option<std::fs::Metadata>> {
    existing_file(target).map_err(|e| {
        let what = if target == path {
            format!("is {e}")
        } else {
            format!("links to {}, {e}", target.display())
        };
        std::io::Error::new(e.kind(), what)
    })
}

#[cfg(unix)]
fn special_kind(t: &std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_fifo() {
        "a FIFO"
    } else if t.is_socket() {
        "a socket"
    } else {
        "a special file"
    }
}

#[cfg(not(unix))]
fn special_kind(_: &std::fs::FileType) -> &'static str {
    "a special file"
}

/// A new, empty temporary file beside `target` (same folder, so that a rename replaces
/// `target` in one step), and its path.
fn temporary_beside(target: &Path) -> std::io::Result<(std::fs::File, PathBuf)> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static COUNT: AtomicUsize = AtomicUsize::new(0);
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = target
        .file_name()
        .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    loop {
        let n = COUNT.fetch_add(1, Ordering::Relaxed);
        let path = dir.join(format!(".{name}.{}.{n}.tmp", std::process::id()));
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
        {
            Ok(f) => return Ok((f, path)),
            // Left by another process of the same id, or a race: try the next number.
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && n < 1 << 20 => {}
            Err(e) => return Err(e),
        }
    }
}

/// Check, before any work, that [`write_atomically`] can write `path`: a regular file or
/// nothing there (through symbolic links), in a folder where a file can be created (a
/// temporary one is created and removed). Errors say what is there (a folder, a device,
/// a FIFO, a socket) or why the folder refuses; the caller names `path`.
pub fn check_output_file(path: &Path) -> std::io::Result<()> {
    let target = link_target(path)?;
    check_target(path, &target)?;
    let (file, temporary) = temporary_beside(&target)?;
    drop(file);
    std::fs::remove_file(temporary)
}

/// Write `bytes` to `path` whole or not at all: to a temporary file beside the target,
/// flushed and synced to disk, then renamed over it, so that a reader sees the old file or
/// the new one and a failure (a full disk) leaves the old one. A symbolic link is written
/// through (the link stays, its target is replaced, keeping its permissions); a folder,
/// a device, a FIFO or a socket at `path` is refused, never replaced.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let target = link_target(path)?;
    let old = check_target(path, &target)?;
    let (mut file, temporary) = temporary_beside(&target)?;
    let written = file
        .write_all(bytes)
        .and_then(|()| file.flush())
        .and_then(|()| file.sync_all())
        .and_then(|()| match &old {
            Some(m) => std::fs::set_permissions(&temporary, m.permissions()),
            None => Ok(()),
        })
        // Again just before the rename: what is there may have changed since the check.
        .and_then(|()| check_target(path, &target).map(drop))
        .and_then(|()| std::fs::rename(&temporary, &target));
    if written.is_err() {
        let _ = std::fs::remove_file(&temporary);
        return written;
    }
    // The rename itself reaches the disk with the folder's entry (best effort: not every
    // system opens folders).
    if let Some(dir) = target.parent().filter(|d| !d.as_os_str().is_empty())
        && let Ok(d) = std::fs::File::open(dir)
    {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Create `dir` and check that a file can be written in it, before any work is done.
pub fn writable(dir: &std::path::Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let probe = dir.join(".basedamp-write-test");
    std::fs::write(&probe, b"")?;
    std::fs::remove_file(probe)
}

/// The whole of an experiment example: parse the options, run both simulations, print the
/// metrics table, and write both runs as CSV and the figures `figures(report)` as SVG.
pub fn run(
    name: &str,
    title: &str,
    experiment: impl Fn(
        &PaperExperiment,
    )
        -> Result<basedamp::experiments::Report, basedamp::experiments::ExperimentError>,
    figures: impl Fn(
        &basedamp::experiments::Report,
    ) -> Vec<(&'static str, Vec<basedamp::experiments::output::Panel>)>,
) -> std::process::ExitCode {
    use basedamp::experiments::output::{svg, write_csv};
    use std::process::ExitCode;
    let program = format!("{name}_experiment");
    let cli = match parse_args(name, title, std::env::args().skip(1)) {
        Ok(c) => c,
        // Help (exit 0) or a refusal (exit 2), printed as clap prints them.
        Err(e) => e.exit(),
    };
    if let Err(e) = writable(&cli.out) {
        eprintln!("{program}: --out {}: {}", cli.out.display(), causes(&e));
        return ExitCode::from(2);
    }
    let started = std::time::Instant::now();
    let report = match experiment(&cli.experiment) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("{program}: {}", causes(&e));
            return ExitCode::FAILURE;
        }
    };
    let elapsed = started.elapsed();
    println!(
        "{title}, Table 1 plant, {:?} structure, {:?}\ntruth plant: {}",
        cli.experiment.design.structure,
        cli.experiment.design.stabilizer.gain(),
        cli.experiment.truth_description()
    );
    print!("{}", report.table());
    let columns = cli.columns;
    let written = std::fs::create_dir_all(&cli.out)
        .and_then(|_| {
            let file = |run| cli.out.join(format!("{run}_stabilizer.csv"));
            write_csv(&file("without"), &report.without, columns)?;
            write_csv(&file("with"), &report.with, columns)?;
            // A truth plant with more base DOF than the model: all of them, in files of
            // their own (the metrics and the files above read its translation).
            match &report.truth {
                Some(t) => {
                    write_csv(&file("truth_without"), &t.without, columns)?;
                    write_csv(&file("truth_with"), &t.with, columns)
                }
                None => Ok(()),
            }
        })
        .and_then(|_| {
            figures(&report)
                .iter()
                .try_for_each(|(file, panels)| std::fs::write(cli.out.join(file), svg(panels)))
        });
    if let Err(e) = written {
        eprintln!("{program}: writing {}: {e}", cli.out.display());
        return ExitCode::FAILURE;
    }
    println!(
        "wrote CSV and SVG figures to {}/ ({:.0} ms for training and both runs)",
        cli.out.display(),
        elapsed.as_secs_f64() * 1e3
    );
    ExitCode::SUCCESS
}

/// A time series of one run.
pub fn series(
    label: &str,
    color: &'static str,
    dash: &'static str,
    run: &[basedamp::experiments::PaperSample],
    f: impl Fn(&basedamp::experiments::PaperSample) -> (f64, f64),
) -> basedamp::experiments::output::Series {
    basedamp::experiments::output::Series::of_run(label, color, dash, run, f)
}

/// A panel of one quantity over time, without (dashed blue) and with (red) the stabilizer.
pub fn pair(
    title: &str,
    y_label: &str,
    x_range: Option<(f64, f64)>,
    report: &basedamp::experiments::Report,
    f: impl Fn(&basedamp::experiments::PaperSample) -> f64 + Copy,
) -> basedamp::experiments::output::Panel {
    basedamp::experiments::output::Panel::without_with(
        title,
        y_label,
        x_range,
        &report.without,
        &report.with,
        f,
    )
}
