//! Command-line options shared by the experiment examples.
#![allow(dead_code)]

use basedamp::control::Stabilizer;
use basedamp::experiments::{PaperExperiment, Structure};
use std::path::PathBuf;

pub const HELP: &str = "\
options (defaults reproduce the paper's setting):
  --sample-rate HZ        controller sample rate, zero-order hold (1000)
  --plant-step S          RK4 plant step (1e-4)
  --stabilizer KIND       damping | pole | off (damping)
  --zeta Z                fast damping ratio (0.3)
  --omega W               fast natural frequency for --stabilizer pole (rad/s; default the base's own)
  --slow-omega W          bandwidth of the law the fuzzy controllers learn (8 rad/s)
  --paper-rate            feed back the paper's zeta_2 = eps*xi_dot instead of the rate
                          relative to the slow manifold
  --structure KIND        composite | addon (composite)
  --mismatch F            controller believes m2 is (1+F) m2 (0)
  --encoder RES           encoder resolution, rad per count (none)
  --noise SIGMA           base displacement sensor noise, m (0); rate noise is 15x that in m/s
  --seed N                noise seed (1)
  --torque-limit NM       actuator torque limit (none)
  --out DIR               output folder (out/<experiment>)
  -h, --help              this text";

pub struct Cli {
    pub experiment: PaperExperiment,
    pub out: PathBuf,
}

pub fn parse(name: &str) -> Result<Option<Cli>, String> {
    let mut e = PaperExperiment::default();
    let mut out = PathBuf::from("out").join(name);
    let (mut kind, mut zeta, mut omega, mut relative) = ("damping".to_string(), 0.3, None, true);
    let mut it = std::env::args().skip(1);
    let num = |v: Option<String>, f: &str| -> Result<f64, String> {
        let v = v.ok_or(format!("{f} needs a value"))?;
        v.parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or(format!("{f}: '{v}' is not a number"))
    };
    while let Some(a) = it.next() {
        match a.as_str() {
            "-h" | "--help" => return Ok(None),
            "--sample-rate" => e.loop_options.sample_rate = num(it.next(), &a)?,
            "--plant-step" => e.loop_options.plant_step = num(it.next(), &a)?,
            "--stabilizer" => kind = it.next().ok_or("--stabilizer needs a value")?,
            "--zeta" => zeta = num(it.next(), &a)?,
            "--omega" => omega = Some(num(it.next(), &a)?),
            "--slow-omega" => e.slow_omega = num(it.next(), &a)?,
            "--paper-rate" => relative = false,
            "--structure" => {
                e.structure = match it.next().as_deref() {
                    Some("composite") => Structure::Composite,
                    Some("addon") => Structure::AddOn,
                    other => return Err(format!("--structure: composite or addon, not {other:?}")),
                }
            }
            "--mismatch" => e.payload = num(it.next(), &a)?,
            "--encoder" => e.loop_options.encoder_resolution = Some(num(it.next(), &a)?),
            "--noise" => {
                let s = num(it.next(), &a)?;
                e.loop_options.base_noise = s;
                e.loop_options.base_rate_noise = 15.0 * s;
            }
            "--seed" => e.loop_options.noise_seed = num(it.next(), &a)? as u64,
            "--torque-limit" => e.loop_options.torque_limit = Some(num(it.next(), &a)?),
            "--out" => out = PathBuf::from(it.next().ok_or("--out needs a folder")?),
            other => return Err(format!("unknown option {other}")),
        }
    }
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
    Ok(Some(Cli { experiment: e, out }))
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
    let started = std::time::Instant::now();
    let report = match experiment(&cli.experiment) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("{program}: {e}");
            return ExitCode::FAILURE;
        }
    };
    let elapsed = started.elapsed();
    println!(
        "{title}, Table 1 plant, {:?} structure, {:?}",
        cli.experiment.structure, cli.experiment.stabilizer.gain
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
    run: &[basedamp::experiments::Sample<2, 1>],
    f: impl Fn(&basedamp::experiments::Sample<2, 1>) -> (f64, f64),
) -> basedamp::experiments::output::Series {
    basedamp::experiments::output::Series {
        label: label.into(),
        color,
        dash,
        points: run.iter().map(f).collect(),
    }
}

/// A panel of one quantity over time, without (dashed blue) and with (red) the stabilizer.
pub fn pair(
    title: &str,
    y_label: &str,
    x_range: Option<(f64, f64)>,
    report: &basedamp::experiments::Report,
    f: impl Fn(&basedamp::experiments::Sample<2, 1>) -> f64 + Copy,
) -> basedamp::experiments::output::Panel {
    basedamp::experiments::output::Panel {
        title: title.into(),
        x_label: "t (s)".into(),
        y_label: y_label.into(),
        x_range,
        equal_aspect: false,
        series: vec![
            series(
                "without stabilizer",
                "#1f5fbf",
                "6 3",
                &report.without,
                move |x| (x.t, f(x)),
            ),
            series("with stabilizer", "#c0392b", "", &report.with, move |x| {
                (x.t, f(x))
            }),
        ],
    }
}
