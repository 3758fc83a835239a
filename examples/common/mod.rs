//! Command-line options shared by the experiment examples.
#![allow(dead_code)]

use basedamp::control::Stabilizer;
use basedamp::experiments::{BaseRate, JointFriction, PaperExperiment, Rocking, Structure};
use basedamp::sim::{Excitation, Spectrum};
use nalgebra::SVector;
use std::path::PathBuf;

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

pub const HELP: &str = "\
options (defaults reproduce the paper's setting; each checked before the run):
 loop
  --sample-rate HZ        controller sample rate, zero-order hold (1000 Hz)
  --plant-step S          largest RK4 plant step (1e-4 s)
 controller
  --stabilizer KIND       damping | pole | off (damping)
  --zeta Z                fast damping ratio (0.3)
  --omega W               fast natural frequency for --stabilizer pole (rad/s; default the base's own)
  --slow-omega W          bandwidth of the law the fuzzy controllers learn (8 rad/s)
  --paper-rate            feed back the paper's zeta_2 = eps*xi_dot instead of the rate
                          relative to the slow manifold
  --structure KIND        composite | addon (composite)
  --mismatch F            controller believes m2 is (1+F) m2 (0)
  --rate SOURCE           base rate for the stabilizer: measured | difference | kalman
                          (measured); difference: filtered difference of the base
                          displacement sensor; kalman: steady-state Kalman filter on the base
                          model (the arm's reaction as known input)
  --rate-cutoff W         cutoff of --rate difference (60 rad/s)
  --process-noise A       unknown base acceleration for --rate kalman (0.5 m/s^2)
 sensors
  --encoder RES           encoder resolution (rad per count; none)
  --encoder-noise SIGMA   joint-angle noise (rad; 0)
  --noise SIGMA           base displacement sensor noise (m; 0); a measured rate gets 15x
                          that (m/s)
  --base-bias B           base displacement sensor bias (m; 0)
  --seed N                noise seed (1)
 actuators
  --torque-limit NM       torque saturation on every joint (N m; none)
  --rate-limit NMS        torque rate limit on every joint (N m/s; none)
  --lag S                 first-order actuator lag on every joint (s; 0)
  --delay N               transport delay (samples; 0)
 truth plant
  --friction FV,FC        joint friction: viscous (N m s/rad) and Coulomb (N m); none
  --rocking HZ            unmodelled base rocking at HZ (pivot 0.1 m below the shoulder)
  --sine AMP,HZ           sinusoidal base force (N, Hz)
  --sea HS,TP             JONSWAP sea-state base force (gamma 3.3, 200 N per m of wave;
                          significant height m, peak period s; 256 components, --seed)
 presets
  --testbed               10 ms lag + one-sample delay, joint friction 0.002,0.005, base rate
                          from the filtered difference of a 0.1 mm-noise displacement
                          sensor, 4096-count encoders
 output
  --out DIR               output folder (out/<experiment>)
  -h, --help              this text";

pub struct Cli {
    pub experiment: PaperExperiment,
    pub out: PathBuf,
}

/// A finite number.
fn number(v: Option<String>, flag: &str) -> Result<f64, String> {
    let v = v.ok_or(format!("{flag} needs a value"))?;
    v.parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or(format!("{flag}: '{v}' is not a finite number"))
}

/// A non-negative whole number.
fn count(v: Option<String>, flag: &str) -> Result<u64, String> {
    let v = v.ok_or(format!("{flag} needs a value"))?;
    v.parse::<u64>()
        .map_err(|_| format!("{flag}: '{v}' is not a non-negative whole number"))
}

/// `A,B` as two finite numbers.
fn pair_of(v: Option<String>, flag: &str) -> Result<(f64, f64), String> {
    let v = v.ok_or(format!("{flag} needs a value A,B"))?;
    let (a, b) = v
        .split_once(',')
        .ok_or(format!("{flag}: '{v}' is not two numbers A,B"))?;
    Ok((
        number(Some(a.trim().into()), flag)?,
        number(Some(b.trim().into()), flag)?,
    ))
}

pub fn parse(name: &str) -> Result<Option<Cli>, String> {
    parse_args(name, std::env::args().skip(1))
}

pub fn parse_args(name: &str, args: impl Iterator<Item = String>) -> Result<Option<Cli>, String> {
    let mut e = PaperExperiment::default();
    let mut out = PathBuf::from("out").join(name);
    let (mut kind, mut zeta, mut omega, mut relative) = ("damping".to_string(), 0.3, None, true);
    let (mut rate, mut cutoff, mut noise) = (None::<String>, 60.0, None::<f64>);
    let mut process_noise = 0.5;
    let (mut sine, mut sea) = (None, None);
    let mut it = args.peekable();
    while let Some(a) = it.next() {
        match a.as_str() {
            "-h" | "--help" => return Ok(None),
            "--sample-rate" => e.timing.sample_rate = number(it.next(), &a)?,
            "--plant-step" => e.timing.plant_step = number(it.next(), &a)?,
            "--stabilizer" => kind = it.next().ok_or("--stabilizer needs a value")?,
            "--zeta" => zeta = number(it.next(), &a)?,
            "--omega" => omega = Some(number(it.next(), &a)?),
            "--slow-omega" => e.slow_omega = number(it.next(), &a)?,
            "--paper-rate" => relative = false,
            "--structure" => {
                e.structure = match it.next().as_deref() {
                    Some("composite") => Structure::Composite,
                    Some("addon") => Structure::AddOn,
                    other => return Err(format!("--structure: composite or addon, not {other:?}")),
                }
            }
            "--mismatch" => e.payload = number(it.next(), &a)?,
            "--rate" => rate = Some(it.next().ok_or("--rate needs a value")?),
            "--rate-cutoff" => cutoff = number(it.next(), &a)?,
            "--process-noise" => process_noise = number(it.next(), &a)?,
            "--encoder" => e.sensors.encoder_resolution = Some(number(it.next(), &a)?),
            "--encoder-noise" => e.sensors.encoder_noise = number(it.next(), &a)?,
            "--noise" => noise = Some(number(it.next(), &a)?),
            "--base-bias" => e.sensors.base_bias = number(it.next(), &a)?,
            "--seed" => e.sensors.seed = count(it.next(), &a)?,
            "--torque-limit" => e.actuators.torque_limit = SVector::repeat(number(it.next(), &a)?),
            "--rate-limit" => e.actuators.rate_limit = SVector::repeat(number(it.next(), &a)?),
            "--lag" => e.actuators.lag = SVector::repeat(number(it.next(), &a)?),
            "--delay" => {
                e.actuators.delay = usize::try_from(count(it.next(), &a)?)
                    .map_err(|_| "--delay: too large".to_string())?
            }
            "--friction" => {
                let (viscous, coulomb) = pair_of(it.next(), &a)?;
                e.friction = Some(JointFriction {
                    viscous,
                    coulomb,
                    sharpness: 100.0,
                });
            }
            "--rocking" => {
                e.rocking = Some(Rocking {
                    frequency: number(it.next(), &a)?,
                    ..Rocking::default()
                })
            }
            "--sine" => sine = Some(pair_of(it.next(), &a)?),
            "--sea" => sea = Some(pair_of(it.next(), &a)?),
            "--testbed" => e = e.with_testbed(),
            "--out" => out = PathBuf::from(it.next().ok_or("--out needs a folder")?),
            other => return Err(format!("unknown option {other}")),
        }
    }
    if let Some(s) = noise {
        e.sensors.base_noise = s;
        if e.sensors.base_rate.is_some() {
            e.sensors.base_rate = Some(15.0 * s);
        }
    }
    match rate.as_deref() {
        None => {}
        Some("measured") => {
            e.base_rate = BaseRate::Measured;
            e.sensors.base_rate = Some(15.0 * e.sensors.base_noise);
        }
        Some("difference") => {
            e.base_rate = BaseRate::FilteredDifference { cutoff };
            e.sensors.base_rate = None;
        }
        Some("kalman") => {
            e.base_rate = BaseRate::Kalman { process_noise };
            e.sensors.base_rate = None;
        }
        Some(k) => return Err(format!("--rate: measured, difference or kalman, not '{k}'")),
    }
    if let BaseRate::FilteredDifference { .. } = e.base_rate {
        e.base_rate = BaseRate::FilteredDifference { cutoff };
    }
    let seed = e.sensors.seed;
    e.excitation = match (sine, sea) {
        (Some(_), Some(_)) => return Err("--sine and --sea: give one excitation".into()),
        (Some((amp, hz)), None) => {
            Excitation::sinusoid(SVector::repeat(amp), hz, 0.0).map_err(|e| causes(&e))?
        }
        (None, Some((hs, tp))) => Excitation::random(
            &Spectrum::Jonswap { hs, tp, gamma: 3.3 },
            SVector::repeat(200.0),
            256,
            seed,
        )
        .map_err(|e| causes(&e))?,
        (None, None) => Excitation::None,
    };
    let base_omega = (e.plant.kb / (e.plant.mb + e.plant.m1 + e.plant.m2)).sqrt();
    let gain = match kind.as_str() {
        "damping" => Stabilizer::damping(zeta),
        "pole" => Stabilizer::pole_placement(omega.unwrap_or(base_omega), zeta),
        "off" => Stabilizer::off(),
        k => return Err(format!("--stabilizer: damping, pole or off, not '{k}'")),
    };
    e.stabilizer = Stabilizer {
        relative_rate: relative,
        ..gain
    };
    e.validate().map_err(|e| causes(&e))?;
    Ok(Some(Cli { experiment: e, out }))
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
    let cli = match parse(name) {
        Ok(Some(c)) => c,
        Ok(None) => {
            println!("{program}: the paper's {title}\n{HELP}");
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("{program}: {e}\n{HELP}");
            return ExitCode::from(2);
        }
    };
    if let Err(e) = writable(&cli.out) {
        eprintln!("{program}: --out {}: {e}", cli.out.display());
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
        cli.experiment.structure,
        cli.experiment.stabilizer.gain,
        cli.experiment.truth_description()
    );
    print!("{}", report.table());
    let written = std::fs::create_dir_all(&cli.out)
        .and_then(|_| write_csv(&cli.out.join("without_stabilizer.csv"), &report.without))
        .and_then(|_| write_csv(&cli.out.join("with_stabilizer.csv"), &report.with))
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
    run: &[basedamp::sim::Sample<2, 1>],
    f: impl Fn(&basedamp::sim::Sample<2, 1>) -> (f64, f64),
) -> basedamp::experiments::output::Series {
    basedamp::experiments::output::Series::of_run(label, color, dash, run, f)
}

/// A panel of one quantity over time, without (dashed blue) and with (red) the stabilizer.
pub fn pair(
    title: &str,
    y_label: &str,
    x_range: Option<(f64, f64)>,
    report: &basedamp::experiments::Report,
    f: impl Fn(&basedamp::sim::Sample<2, 1>) -> f64 + Copy,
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
