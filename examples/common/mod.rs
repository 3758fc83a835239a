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
