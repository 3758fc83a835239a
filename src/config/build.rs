//! From the file's schema to a checked study: every value checked with its key and line.

use super::schema::{self, File, Num};
use super::{ConfigError, Design, Plant, SUPPORTED, Tuning};
use crate::model::spatial::{RigidBody, SpatialArm, SpatialArmOnBase, SpatialBase};
use crate::model::{BaseJoint, BaseManipulator, Link, PlanarArmOnBase, PlanarBase};
use crate::study::{
    Axis, BaseRateSource, ControllerFamily, ControllerSpec, Levels, PlanarPlant, PlantFamily,
    ScenarioSpace, SeaState, SpatialPlant, StepStudy, StudyError,
};
use crate::tune::TunableKind;
use nalgebra::{Isometry3, Matrix3, SMatrix, SVector, Translation3, Vector2, Vector3};
use std::f64::consts::TAU;
use std::path::Path;
use toml::Spanned;

/// Where a span starts, as a line.
pub(super) struct Lines<'a>(pub(super) &'a str);

impl Lines<'_> {
    pub(super) fn of<T>(&self, s: &Spanned<T>) -> usize {
        self.at(s.span().start)
    }

    pub(super) fn at(&self, offset: usize) -> usize {
        self.0[..offset.min(self.0.len())].matches('\n').count() + 1
    }

    pub(super) fn invalid<T>(
        &self,
        key: &str,
        s: &Spanned<T>,
        reason: impl Into<String>,
    ) -> ConfigError {
        ConfigError::Invalid {
            key: key.into(),
            line: self.of(s),
            reason: reason.into(),
        }
    }

    /// The library's refusal of a value, at its key and line.
    #[cfg(feature = "urdf")]
    pub(super) fn case<T>(
        &self,
        key: &str,
        s: &Spanned<T>,
        source: impl std::error::Error + Send + Sync + 'static,
    ) -> ConfigError {
        ConfigError::Case {
            key: key.into(),
            line: self.of(s),
            source: Box::new(source),
        }
    }

    fn study<T>(&self, key: &str, s: &Spanned<T>, source: StudyError) -> ConfigError {
        ConfigError::Study {
            key: key.into(),
            line: self.of(s),
            source,
        }
    }

    pub(super) fn positive(&self, key: &str, v: &Num) -> Result<f64, ConfigError> {
        let x = *v.get_ref();
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            Err(self.invalid(key, v, format!("{x} must be positive and finite")))
        }
    }

    pub(super) fn non_negative(&self, key: &str, v: &Num) -> Result<f64, ConfigError> {
        let x = *v.get_ref();
        if x.is_finite() && x >= 0.0 {
            Ok(x)
        } else {
            Err(self.invalid(key, v, format!("{x} must be non-negative and finite")))
        }
    }

    /// A list of `K` finite numbers.
    pub(super) fn vector<const K: usize>(
        &self,
        key: &str,
        v: &Spanned<Vec<f64>>,
    ) -> Result<SVector<f64, K>, ConfigError> {
        let list = v.get_ref();
        if list.len() != K {
            return Err(self.invalid(key, v, format!("{} values given, {K} needed", list.len())));
        }
        if let Some(x) = list.iter().find(|x| !x.is_finite()) {
            return Err(self.invalid(key, v, format!("{x} is not finite")));
        }
        Ok(SVector::from_column_slice(list))
    }

    /// A list of `K` positive numbers.
    fn positives<const K: usize>(
        &self,
        key: &str,
        v: &Spanned<Vec<f64>>,
    ) -> Result<SVector<f64, K>, ConfigError> {
        let x = self.vector::<K>(key, v)?;
        if let Some(bad) = x.iter().find(|x| **x <= 0.0) {
            return Err(self.invalid(key, v, format!("{bad} must be positive")));
        }
        Ok(x)
    }

    pub(super) fn whole(
        &self,
        key: &str,
        v: &Spanned<i64>,
        min: i64,
    ) -> Result<usize, ConfigError> {
        let x = *v.get_ref();
        if x >= min {
            Ok(x as usize)
        } else {
            Err(self.invalid(key, v, format!("{x} must be a whole number ≥ {min}")))
        }
    }
}

pub(super) fn design(text: &str, dir: &Path) -> Result<Design, ConfigError> {
    let file: File = toml::from_str(text).map_err(|e| ConfigError::Syntax {
        line: e.span().map_or(0, |s| Lines(text).at(s.start)),
        message: e.message().to_string(),
    })?;
    let l = Lines(text);
    let kind = file.plant.kind.get_ref().as_str();
    let links = match kind {
        "planar" => file.plant.links.get_ref().len(),
        "urdf" => file.plant.posture.get_ref().len(),
        other => {
            return Err(l.invalid(
                "plant.kind",
                &file.plant.kind,
                format!("'{other}' is not \"planar\" or \"urdf\""),
            ));
        }
    };
    let dof = file.base.dof.get_ref().len();
    let space = space(&file, &l)?;
    let plant = match (kind, links, dof) {
        ("planar", 2, 1) => {
            Plant::TwoLinksOneDof(Box::new(study(&file, &l, planar::<2, 1>(&file, &l)?)?))
        }
        ("planar", 3, 2) => {
            Plant::ThreeLinksTwoDof(Box::new(study(&file, &l, planar::<3, 2>(&file, &l)?)?))
        }
        ("urdf", 6, 6) => {
            Plant::SixJointsSixDof(Box::new(study(&file, &l, spatial(&file, &l, dir)?)?))
        }
        _ => {
            debug_assert!(!SUPPORTED.contains(&(kind, links, dof)));
            return Err(ConfigError::Unsupported {
                kind: kind.into(),
                links,
                dof,
                line: l.of(&file.plant.kind),
            });
        }
    };
    let tuning = tuning(file.tune.as_ref(), &l)?;
    let d = Design {
        plant,
        space,
        tuning,
    };
    d.experiment()
        .check_space(&d.space)
        .map_err(|e| axis_error(&file, &l, e))?;
    Ok(d)
}

/// A study's refusal of an axis, at the axis's line.
fn axis_error(file: &File, l: &Lines<'_>, e: StudyError) -> ConfigError {
    let axis = match &e {
        StudyError::Axis { axis, .. } => Some(axis.clone()),
        StudyError::Run { source, .. } => match source.as_ref() {
            StudyError::Parameter(p) => Some(p.name.to_string()),
            _ => None,
        },
        _ => None,
    };
    let entry = axis.as_ref().and_then(|a| {
        file.study
            .axes
            .iter()
            .find(|x| x.name.get_ref() == a || a.to_lowercase().contains(x.name.get_ref().as_str()))
    });
    match entry {
        Some(x) => l.study(&format!("study.axes '{}'", x.name.get_ref()), &x.name, e),
        None => l.study("study", &file.study.seeds, e),
    }
}

fn space(file: &File, l: &Lines<'_>) -> Result<ScenarioSpace, ConfigError> {
    let axes = file
        .study
        .axes
        .iter()
        .map(|a| {
            let name = a.name.get_ref();
            let axis = match a.values.get_ref() {
                schema::Values::Numbers(v) => Axis::numbers(name, v),
                schema::Values::Labels(v) => {
                    let v: Vec<&str> = v.iter().map(String::as_str).collect();
                    Axis::labels(name, &v)
                }
            };
            axis.map_err(|e| l.study(&format!("study.axes '{name}'"), &a.values, e))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let seeds = l.whole("study.seeds", &file.study.seeds, 1)?;
    let base_seed = match &file.study.base_seed {
        Some(s) => l.whole("study.base_seed", s, 0)? as u64,
        None => 1,
    };
    ScenarioSpace::new(axes, seeds, base_seed).map_err(|e| l.study("study", &file.study.seeds, e))
}

fn gravity(file: &File, l: &Lines<'_>) -> Result<f64, ConfigError> {
    match &file.plant.gravity {
        Some(g) => l.non_negative("plant.gravity", g),
        None => Ok(9.81),
    }
}

/// The stiffness and damping per DOF: given, or sized from frequencies and damping ratios
/// on the inertia `m_bb` the base carries at the posture (the arm's share included).
fn springs<const P: usize>(
    file: &File,
    l: &Lines<'_>,
    m_bb: &SMatrix<f64, P, P>,
) -> Result<(SMatrix<f64, P, P>, SMatrix<f64, P, P>), ConfigError> {
    let b = &file.base;
    let mass = SVector::<f64, P>::from_fn(|i, _| m_bb[(i, i)]);
    let k = match (&b.stiffness, &b.frequency_hz) {
        (Some(k), None) => l.positives::<P>("base.stiffness", k)?,
        (None, Some(f)) => {
            let f = l.positives::<P>("base.frequency_hz", f)?;
            f.zip_map(&mass, |f, m| (TAU * f).powi(2) * m)
        }
        _ => {
            return Err(l.invalid(
                "base",
                &b.dof,
                "give exactly one of stiffness and frequency_hz",
            ));
        }
    };
    let c = match (&b.damping, &b.damping_ratio) {
        (Some(cs), None) => {
            let c = l.vector::<P>("base.damping", cs)?;
            if let Some(bad) = c.iter().find(|c| **c < 0.0) {
                return Err(l.invalid("base.damping", cs, format!("{bad} must be non-negative")));
            }
            c
        }
        (None, Some(zs)) => {
            let z = l.vector::<P>("base.damping_ratio", zs)?;
            if let Some(bad) = z.iter().find(|z| **z < 0.0) {
                return Err(l.invalid(
                    "base.damping_ratio",
                    zs,
                    format!("{bad} must be non-negative"),
                ));
            }
            SVector::from_fn(|i, _| 2.0 * z[i] * (k[i] * mass[i]).sqrt())
        }
        _ => {
            return Err(l.invalid(
                "base",
                &b.dof,
                "give exactly one of damping and damping_ratio",
            ));
        }
    };
    Ok((SMatrix::from_diagonal(&k), SMatrix::from_diagonal(&c)))
}

fn planar<const N: usize, const P: usize>(
    file: &File,
    l: &Lines<'_>,
) -> Result<PlanarPlant<N, P>, ConfigError> {
    let g = gravity(file, l)?;
    let p = &file.plant;
    let mut links = [Link::point_mass(1.0, 1.0); N];
    for (i, (link, spec)) in links.iter_mut().zip(p.links.get_ref()).enumerate() {
        let key = |k: &str| format!("plant.links[{}].{k}", i + 1);
        let length = l.positive(&key("length"), &spec.length)?;
        let mass = l.positive(&key("mass"), &spec.mass)?;
        *link = Link {
            length,
            mass,
            com: match &spec.com {
                Some(c) => l.non_negative(&key("com"), c)?,
                None => length,
            },
            inertia: match &spec.inertia {
                Some(c) => l.non_negative(&key("inertia"), c)?,
                None => 0.0,
            },
            ..Link::point_mass(length, mass)
        };
    }
    let posture = l.vector::<N>("plant.posture", &p.posture)?;
    let b = &file.base;
    let mass = l.positive("base.mass", &b.mass)?;
    let pivot = match &b.pivot {
        Some(v) => l.vector::<2>("base.pivot", v)?,
        None => Vector2::zeros(),
    };
    let mut rotations = b.inertia.get_ref().iter();
    let mut joints = [BaseJoint::Rotation { pivot }; P];
    let mut inertia = SVector::<f64, P>::zeros();
    let mut own_weight = SVector::<f64, P>::zeros();
    for (i, name) in b.dof.get_ref().iter().enumerate() {
        let (joint, m, w) = match name.as_str() {
            "x" => (
                BaseJoint::Translation {
                    direction: Vector2::x(),
                },
                mass,
                0.0,
            ),
            "y" => (
                BaseJoint::Translation {
                    direction: Vector2::y(),
                },
                mass,
                mass * g,
            ),
            "rotation" => {
                let j = rotations
                    .next()
                    .copied()
                    .filter(|j| j.is_finite() && *j > 0.0);
                let j = j.ok_or_else(|| {
                    l.invalid(
                        "base.inertia",
                        &b.inertia,
                        "one positive inertia (kg m²) per rotation DOF",
                    )
                })?;
                (BaseJoint::Rotation { pivot }, j, 0.0)
            }
            other => {
                return Err(l.invalid(
                    "base.dof",
                    &b.dof,
                    format!("'{other}' is not \"x\", \"y\" or \"rotation\""),
                ));
            }
        };
        (joints[i], inertia[i], own_weight[i]) = (joint, m, w);
    }
    let mount = match &b.mount {
        Some(v) => l.vector::<2>("base.mount", v)?,
        None => Vector2::zeros(),
    };
    let gravity = Vector2::new(0.0, -g);
    let base = |stiffness, damping| PlanarBase {
        joints,
        inertia: SMatrix::from_diagonal(&inertia),
        damping,
        stiffness,
        own_weight,
        mount,
    };
    let model_error = |e: crate::model::ModelError| l.study("plant", &p.kind, e.into());
    let probe = PlanarArmOnBase::new(links, base(SMatrix::identity(), SMatrix::zeros()), gravity)
        .map_err(model_error)?;
    let m_bb = probe.mass_blocks(&posture, &SVector::zeros()).m_bb;
    let (k, c) = springs::<P>(file, l, &m_bb)?;
    let plant = PlanarPlant {
        links,
        base: base(k, c),
        gravity,
        posture,
    };
    Ok(plant)
}

#[cfg(feature = "urdf")]
fn arm(file: &File, l: &Lines<'_>, dir: &Path) -> Result<SpatialArm<6>, ConfigError> {
    let urdf = file.plant.urdf.as_ref().ok_or_else(|| {
        l.invalid(
            "plant.urdf",
            &file.plant.kind,
            "a urdf plant needs [plant.urdf] path and end_link",
        )
    })?;
    crate::model::spatial::urdf::read_arm::<6>(
        dir.join(urdf.path.get_ref()),
        urdf.end_link.get_ref(),
    )
    .map_err(|source| ConfigError::Urdf {
        line: l.of(&urdf.path),
        source,
    })
}

#[cfg(not(feature = "urdf"))]
fn arm(file: &File, l: &Lines<'_>, _dir: &Path) -> Result<SpatialArm<6>, ConfigError> {
    Err(l.invalid(
        "plant.kind",
        &file.plant.kind,
        "URDF import needs the crate's feature 'urdf'",
    ))
}

fn spatial(file: &File, l: &Lines<'_>, dir: &Path) -> Result<SpatialPlant<6, 6>, ConfigError> {
    let g = gravity(file, l)?;
    let arm = arm(file, l, dir)?;
    let posture = l.vector::<6>("plant.posture", &file.plant.posture)?;
    let b = &file.base;
    const DECK: [&str; 6] = ["surge", "sway", "heave", "roll", "pitch", "yaw"];
    if b.dof.get_ref().iter().map(String::as_str).ne(DECK) {
        return Err(l.invalid(
            "base.dof",
            &b.dof,
            format!("a deck's DOF are {DECK:?}, in that order"),
        ));
    }
    let mass = l.positive("base.mass", &b.mass)?;
    let principal = l.positives::<3>("base.inertia", &b.inertia)?;
    let mount = match &b.mount {
        Some(v) => l.vector::<3>("base.mount", v)?,
        None => Vector3::zeros(),
    };
    let body = RigidBody {
        mass,
        com: Vector3::zeros(),
        inertia: Matrix3::from_diagonal(&principal),
    };
    let mount = Isometry3::from_parts(Translation3::from(mount), Default::default());
    let gravity = Vector3::new(0.0, 0.0, -g);
    let spatial_error =
        |e: crate::model::spatial::SpatialError| l.study("plant", &file.plant.kind, e.into());
    let probe = SpatialArmOnBase::new(
        arm,
        SpatialBase::six_dof(body, SMatrix::identity(), SMatrix::zeros(), mount),
        gravity,
    )
    .map_err(spatial_error)?;
    let m_bb = probe.mass_blocks(&posture, &SVector::zeros()).m_bb;
    let (k, c) = springs::<6>(file, l, &m_bb)?;
    Ok(SpatialPlant {
        arm,
        base: SpatialBase::six_dof(body, k, c, mount),
        gravity,
        posture,
    })
}

/// The loop, the sea, the experiment and the controllers of the file on `plant`.
fn study<F: PlantFamily<N, P>, const N: usize, const P: usize>(
    file: &File,
    l: &Lines<'_>,
    plant: F,
) -> Result<StepStudy<F, N, P>, ConfigError> {
    let mut s = StepStudy::new(plant).map_err(|e| l.study("plant", &file.plant.kind, e))?;
    let t = &file.timing;
    if let Some(v) = &t.sample_rate {
        s.testbed.timing.sample_rate = l.positive("loop.sample_rate", v)?;
    }
    if let Some(v) = &t.plant_step {
        s.testbed.timing.plant_step = l.positive("loop.plant_step", v)?;
    }
    if let Some(v) = &t.duration {
        s.testbed.timing.duration = l.positive("loop.duration", v)?;
    }
    let a = &file.actuators;
    if let Some(v) = &a.lag {
        s.testbed.actuators.lag = SVector::repeat(l.non_negative("actuators.lag", v)?);
    }
    if let Some(v) = &a.delay {
        s.testbed.actuators.delay = l.whole("actuators.delay", v, 0)?;
    }
    if let Some(v) = &a.torque_limit {
        s.testbed.actuators.torque_limit =
            SVector::repeat(l.positive("actuators.torque_limit", v)?);
    }
    if let Some(v) = &a.rate_limit {
        s.testbed.actuators.rate_limit = SVector::repeat(l.positive("actuators.rate_limit", v)?);
    }
    let se = &file.sensors;
    if let Some(v) = &se.base_noise {
        s.testbed.sensors.base_noise = l.non_negative("sensors.base_noise", v)?;
    }
    if let Some(v) = &se.encoder_noise {
        s.testbed.sensors.encoder_noise = l.non_negative("sensors.encoder_noise", v)?;
    }
    let rate_noise = match &se.rate_noise {
        Some(v) => l.non_negative("sensors.rate_noise", v)?,
        None => 0.0,
    };
    s.base_rate = match se.base_rate.as_ref().map(|r| (r, r.get_ref().as_str())) {
        None | Some((_, "measured")) => {
            s.testbed.sensors.base_rate = Some(rate_noise);
            BaseRateSource::Measured
        }
        Some((_, "difference")) => {
            s.testbed.sensors.base_rate = None;
            BaseRateSource::FilteredDifference(match &se.cutoff {
                Some(c) => l.positive("sensors.cutoff", c)?,
                None => 60.0,
            })
        }
        Some((_, "kalman")) => {
            s.testbed.sensors.base_rate = None;
            BaseRateSource::Kalman(match &se.process_noise {
                Some(c) => l.positive("sensors.process_noise", c)?,
                None => 0.5,
            })
        }
        Some((r, other)) => {
            return Err(l.invalid(
                "sensors.base_rate",
                r,
                format!("'{other}' is not \"measured\", \"difference\" or \"kalman\""),
            ));
        }
    };
    if let Some(sea) = &file.sea {
        s.sea = Some(SeaState {
            hs: l.positive("sea.hs", &sea.hs)?,
            tp: l.positive("sea.tp", &sea.tp)?,
            gamma: match &sea.gamma {
                Some(g) => l.positive("sea.gamma", g)?,
                None => 3.3,
            },
            force_per_metre: l.vector::<P>("sea.force_per_metre", &sea.force_per_metre)?,
            components: match &sea.components {
                Some(c) => l.whole("sea.components", c, 1)?,
                None => 256,
            },
            directions: sea
                .directions
                .iter()
                .map(|d| {
                    Ok((
                        d.name.get_ref().clone(),
                        l.vector::<P>("sea.directions.weights", &d.weights)?,
                    ))
                })
                .collect::<Result<_, ConfigError>>()?,
        });
        // The spectrum's own checks (γ in [1, 10]), at the sea's line.
        let spectrum = crate::sim::Spectrum::Jonswap {
            hs: *sea.hs.get_ref(),
            tp: *sea.tp.get_ref(),
            gamma: s.sea.as_ref().map_or(3.3, |x| x.gamma),
        };
        spectrum
            .validate()
            .map_err(|e| l.study("sea", &sea.hs, e.into()))?;
    }
    let e = &file.experiment;
    if let Some(v) = &e.amplitude {
        s.amplitude = l.vector::<N>("experiment.amplitude", v)?;
    }
    if let Some(v) = &e.half_period {
        s.half_period = l.positive("experiment.half_period", v)?;
    }
    if let Some(v) = &e.tracking_omega {
        s.tracking_omega = l.positive("experiment.tracking_omega", v)?;
    }
    if let Some(v) = &e.settle {
        s.settle = l.non_negative("experiment.settle", v)?;
    }
    s.controllers = controllers(file, l)?;
    s.testbed
        .validate()
        .map_err(|err| l.study("loop", &file.study.seeds, StudyError::Simulation(err)))?;
    Ok(s)
}

fn controllers(file: &File, l: &Lines<'_>) -> Result<Vec<ControllerSpec>, ConfigError> {
    if file.controllers.get_ref().is_empty() {
        return Err(l.invalid("controllers", &file.controllers, "at least one controller"));
    }
    let mut out: Vec<ControllerSpec> = Vec::new();
    for (i, c) in file.controllers.get_ref().iter().enumerate() {
        let key = |k: &str| format!("controllers[{}].{k}", i + 1);
        let zeta = match &c.zeta {
            Some(z) => l.positive(&key("zeta"), z)?,
            None => 0.3,
        };
        let family = match c.family.get_ref().as_str() {
            "undamped" => ControllerFamily::Undamped,
            "stabilizer" => ControllerFamily::Stabilizer {
                zeta,
                relative_rate: true,
            },
            "paper" => ControllerFamily::Stabilizer {
                zeta,
                relative_rate: false,
            },
            "addon" => ControllerFamily::AddOn {
                zeta,
                relative_rate: true,
            },
            "lqr" => ControllerFamily::Lqr {
                base: match &c.lqr_base {
                    Some(v) => l.non_negative(&key("lqr_base"), v)?,
                    None => 1e4,
                },
                base_rate: match &c.lqr_base_rate {
                    Some(v) => l.non_negative(&key("lqr_base_rate"), v)?,
                    None => 1e2,
                },
            },
            other => {
                return Err(l.invalid(
                    &key("family"),
                    &c.family,
                    format!("'{other}' is not one of undamped, stabilizer, paper, addon, lqr"),
                ));
            }
        };
        let name = c.name.get_ref();
        if out.iter().any(|o| &o.name == name) {
            return Err(l.invalid(&key("name"), &c.name, format!("'{name}' is repeated")));
        }
        if let Err(e) = Axis::labels("controller", &[name]) {
            return Err(l.study(&key("name"), &c.name, e));
        }
        out.push(ControllerSpec {
            name: name.clone(),
            family,
        });
    }
    Ok(out)
}

/// Whether the axis holds labels (for the example's messages).
#[allow(dead_code)]
fn is_labels(a: &Axis) -> bool {
    matches!(a.levels, Levels::Labels(_))
}

/// `[tune]` checked, each value with its key and line.
fn tuning(tune: Option<&schema::Tune>, l: &Lines<'_>) -> Result<Tuning, ConfigError> {
    let mut out = Tuning::default();
    let Some(t) = tune else {
        return Ok(out);
    };
    if let Some(f) = &t.families {
        let mut families = Vec::new();
        for name in f.get_ref() {
            let Some(kind) = TunableKind::from_name(name) else {
                let known: Vec<&str> = TunableKind::ALL.iter().map(|k| k.name()).collect();
                return Err(l.invalid(
                    "tune.families",
                    f,
                    format!("'{name}' is not one of {}", known.join(", ")),
                ));
            };
            if families.contains(&kind) {
                return Err(l.invalid("tune.families", f, format!("'{name}' is repeated")));
            }
            families.push(kind);
        }
        if families.is_empty() {
            return Err(l.invalid("tune.families", f, "at least one family"));
        }
        out.families = families;
    }
    if let Some(v) = &t.seeds {
        out.seeds = l.whole("tune.seeds", v, 1)?;
    }
    if let Some(v) = &t.base_seed {
        out.base_seed = l.whole("tune.base_seed", v, 0)? as u64;
    }
    if let Some(v) = &t.joint_error_budget {
        out.budgets.joint_error = l.positive("tune.joint_error_budget", v)?;
    }
    if let Some(v) = &t.tip_error_budget {
        out.budgets.tip_error = l.positive("tune.tip_error_budget", v)?;
    }
    if let Some(v) = &t.peak_torque_budget {
        out.budgets.peak_torque = l.positive("tune.peak_torque_budget", v)?;
    }
    if let Some(v) = &t.start_points {
        out.options.start_points = l.whole("tune.start_points", v, 2)?;
    }
    if let Some(v) = &t.max_iterations {
        out.options.max_iterations = l.whole("tune.max_iterations", v, 0)? as u64;
    }
    Ok(out)
}
