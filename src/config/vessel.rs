//! The `vessel_arm` case in a file (issue 25 item 5): the arm (`[plant]`, as the design
//! files give a URDF arm), and a `[vessel]` section for the deck's motion — the pedestal's
//! lever arm, the RAOs (parametric, or a table file), the sea state and its heading — with
//! the loop's latency and MRU. [`VesselDesign::parse`] builds the same [`VesselCase`] and
//! [`SeaDeck`] the example builds from its options. Every table refuses unknown keys; every
//! error names the key and its line.

use super::ConfigError;
use super::build::Lines;
use super::schema::{Num, Plant};
use crate::experiments::vessel::{SeaDeck, VesselCase, supply_vessel_rao};
use crate::sim::Spectrum;
use crate::sim::seakeeping::{ParametricRao, RaoTable, Resonance, SeaState};
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

/// A vessel file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    plant: Plant,
    vessel: Vessel,
    #[serde(default, rename = "loop")]
    timing: Timing,
}

/// The `[vessel]` section.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Vessel {
    /// The pedestal's lever arm from the centre of motion [x fwd, y port, z up] (m).
    pedestal: Spanned<Vec<f64>>,
    /// The total latency, half in the MRU and half in the actuators (s).
    latency: Num,
    /// Scale of the case's MRU noise and bias drift (0: an ideal MRU).
    mru_noise: Option<Num>,
    rao: Rao,
    sea: Sea,
}

/// `[vessel.rao]`: a table file, or the parametric resonances (each defaulting to the
/// supply vessel's).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Rao {
    table: Option<Spanned<String>>,
    heave: Option<Spanned<Mode>>,
    roll: Option<Spanned<Mode>>,
    pitch: Option<Spanned<Mode>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Mode {
    period: Num,
    damping_ratio: Num,
}

/// `[vessel.sea]`: a JONSWAP sea from a heading.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Sea {
    hs: Num,
    tp: Num,
    gamma: Option<Num>,
    /// Degrees the waves travel towards in the vessel's axes, in [0, 360); 180 = head seas.
    heading: Num,
    components: Option<Spanned<i64>>,
    seed: Option<Spanned<i64>>,
}

/// `[loop]`: the run's length and the plant step (the control rate is the case's 1 kHz).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct Timing {
    duration: Option<Num>,
    plant_step: Option<Num>,
}

/// A vessel file's case and deck motion.
#[derive(Debug, Clone)]
pub struct VesselDesign {
    /// The case, without prediction (add it with [`VesselCase::with_prediction`]).
    pub case: VesselCase,
    /// The deck's motion.
    pub sea: SeaDeck,
    /// The sea state's `(Hs (m), Tp (s), heading (deg))`, for reports.
    pub sea_state: (f64, f64, f64),
}

impl VesselDesign {
    /// Read a file (a URDF or RAO table path in it is relative to the file's folder).
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::parse(&text, path.parent().unwrap_or(Path::new(".")))
    }

    /// Read a file's text; `dir` is the folder its paths are relative to.
    pub fn parse(text: &str, dir: &Path) -> Result<Self, ConfigError> {
        let file: File = toml::from_str(text).map_err(|e| ConfigError::Syntax {
            line: e.span().map_or(0, |s| Lines(text).at(s.start)),
            message: e.message().to_string(),
        })?;
        let l = Lines(text);
        let (case, rao_line) = case(&file, &l, dir)?;
        let v = &file.vessel;
        let spectrum = Spectrum::Jonswap {
            hs: l.positive("vessel.sea.hs", &v.sea.hs)?,
            tp: l.positive("vessel.sea.tp", &v.sea.tp)?,
            gamma: match &v.sea.gamma {
                Some(g) => l.positive("vessel.sea.gamma", g)?,
                None => 3.3,
            },
        };
        let heading = *v.sea.heading.get_ref();
        let sea = SeaState {
            spectrum,
            heading,
            components: match &v.sea.components {
                Some(c) => l.whole("vessel.sea.components", c, 1)?,
                None => 200,
            },
            seed: match &v.sea.seed {
                Some(c) => l.whole("vessel.sea.seed", c, 0)? as u64,
                None => 3,
            },
        };
        sea.validate()
            .map_err(|e| l.case("vessel.sea", &v.sea.hs, e))?;
        let deck = match &v.rao.table {
            Some(path)
                if v.rao.heave.is_some() || v.rao.roll.is_some() || v.rao.pitch.is_some() =>
            {
                return Err(l.invalid(
                    "vessel.rao.table",
                    path,
                    "a table or the parametric modes (heave, roll, pitch), not both",
                ));
            }
            Some(path) => {
                let table = RaoTable::read(dir.join(path.get_ref()))
                    .map_err(|e| l.case("vessel.rao.table", path, e))?;
                SeaDeck::new(&table, &sea)
            }
            None => SeaDeck::new(&parametric(&v.rao, &l)?, &sea),
        }
        .map_err(|e| l.case("vessel.rao", &rao_line, e))?;
        let (hs, tp) = (*v.sea.hs.get_ref(), *v.sea.tp.get_ref());
        Ok(Self {
            case,
            sea: deck,
            sea_state: (hs, tp, heading),
        })
    }
}

/// The parametric RAO: each mode given, or the supply vessel's.
fn parametric(rao: &Rao, l: &Lines<'_>) -> Result<ParametricRao, ConfigError> {
    let default = supply_vessel_rao();
    let mode = |key: &str, m: &Option<Spanned<Mode>>, d: Resonance| match m {
        Some(m) => Ok(Resonance {
            natural_period: l.positive(&format!("vessel.rao.{key}.period"), &m.get_ref().period)?,
            damping_ratio: l.positive(
                &format!("vessel.rao.{key}.damping_ratio"),
                &m.get_ref().damping_ratio,
            )?,
        }),
        None => Ok(d),
    };
    Ok(ParametricRao {
        heave: mode("heave", &rao.heave, default.heave)?,
        roll: mode("roll", &rao.roll, default.roll)?,
        pitch: mode("pitch", &rao.pitch, default.pitch)?,
    })
}

/// The arm, its posture and pedestal, the loop: the case (and the span of `[vessel.rao]`'s
/// first key, for the RAO's errors).
fn case(file: &File, l: &Lines<'_>, dir: &Path) -> Result<(VesselCase, Spanned<()>), ConfigError> {
    let p = &file.plant;
    if p.kind.get_ref() != "urdf" || !p.links.get_ref().is_empty() || p.gravity.is_some() {
        return Err(l.invalid(
            "plant",
            &p.kind,
            "a vessel case's plant is kind = \"urdf\" with [plant.urdf] and a posture (no \
             links, gravity 9.81)",
        ));
    }
    let urdf = p.urdf.as_ref().ok_or_else(|| {
        l.invalid(
            "plant.urdf",
            &p.kind,
            "a urdf plant needs [plant.urdf] path and end_link",
        )
    })?;
    let path = dir.join(urdf.path.get_ref());
    let text = std::fs::read_to_string(&path).map_err(|source| ConfigError::Io {
        path: path.display().to_string(),
        source,
    })?;
    let (arm, limits) =
        crate::model::spatial::urdf::parse_arm_with_limits::<6>(&text, urdf.end_link.get_ref())
            .map_err(|source| ConfigError::Urdf {
                line: l.of(&urdf.path),
                source,
            })?;
    let posture = l.vector::<6>("plant.posture", &p.posture)?;
    let v = &file.vessel;
    let latency = l.non_negative("vessel.latency", &v.latency)?;
    let noise = match &v.mru_noise {
        Some(n) => l.non_negative("vessel.mru_noise", n)?,
        None => 1.0,
    };
    let duration = match &file.timing.duration {
        Some(d) => l.positive("loop.duration", d)?,
        None => 40.0,
    };
    let pedestal = l.vector::<3>("vessel.pedestal", &v.pedestal)?;
    let mut case = VesselCase::ur5(arm, limits, latency, duration, noise)
        .and_then(|c| c.with_pedestal(pedestal))
        .map_err(|e| l.case("plant", &p.kind, e))?;
    case.posture = posture;
    if let Some(h) = &file.timing.plant_step {
        case.deck_loop.timing.plant_step = l.positive("loop.plant_step", h)?;
    }
    case.deck_loop
        .timing
        .plan()
        .map_err(|e| l.case("loop", &v.latency, e))?;
    let rao_line = [&v.rao.heave, &v.rao.roll, &v.rao.pitch]
        .into_iter()
        .flatten()
        .map(|m| Spanned::new(m.span(), ()))
        .chain(v.rao.table.iter().map(|t| Spanned::new(t.span(), ())))
        .next()
        .unwrap_or_else(|| Spanned::new(v.pedestal.span(), ()));
    Ok((case, rao_line))
}
