//! The file's schema: every table denies unknown keys, every value keeps its span.

use serde::Deserialize;
use toml::Spanned;

/// An empty list where a key is left out.
fn empty<T>() -> Spanned<Vec<T>> {
    Spanned::new(0..0, Vec::new())
}

/// A number with its place in the file.
pub type Num = Spanned<f64>;

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct File {
    pub plant: Plant,
    pub base: Base,
    #[serde(default)]
    pub actuators: Actuators,
    #[serde(default)]
    pub sensors: Sensors,
    pub sea: Option<Sea>,
    #[serde(default, rename = "loop")]
    pub timing: Timing,
    #[serde(default)]
    pub experiment: StepExperiment,
    pub controllers: Spanned<Vec<Controller>>,
    pub study: Study,
    /// The tuning's settings (`design`'s tuned gains per family).
    pub tune: Option<Tune>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plant {
    /// "planar" or "urdf".
    pub kind: Spanned<String>,
    /// Gravity's magnitude (m/s²), acting along −y (planar) or −z (spatial).
    pub gravity: Option<Num>,
    /// The start posture (rad), one per joint.
    pub posture: Spanned<Vec<f64>>,
    /// Planar links.
    #[serde(default = "empty")]
    pub links: Spanned<Vec<PlanarLink>>,
    /// A URDF file (relative to the TOML file's folder) and the link the chain ends at.
    pub urdf: Option<Urdf>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanarLink {
    pub length: Num,
    pub mass: Num,
    /// Distance of the centre of mass from the joint (m); default: the link's end.
    pub com: Option<Num>,
    /// Inertia about the centre of mass (kg m²); default 0 (a point mass).
    pub inertia: Option<Num>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Urdf {
    pub path: Spanned<String>,
    pub end_link: Spanned<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Base {
    /// The base DOF: planar "x", "y" (translations) or "rotation"; spatial: the six of a
    /// deck, "surge", "sway", "heave", "roll", "pitch", "yaw", in that order.
    pub dof: Spanned<Vec<String>>,
    /// The base's mass (kg).
    pub mass: Num,
    /// Rotational inertia of each rotation DOF about its axis (kg m²), planar; the body's
    /// principal inertia [ixx, iyy, izz] (kg m²), spatial.
    #[serde(default = "empty")]
    pub inertia: Spanned<Vec<f64>>,
    /// Stiffness per DOF (N/m or N m/rad), or else `frequency_hz`.
    pub stiffness: Option<Spanned<Vec<f64>>>,
    /// Natural frequency per DOF with the arm at its posture (Hz): sizes the stiffness.
    pub frequency_hz: Option<Spanned<Vec<f64>>>,
    /// Damping per DOF (N s/m or N m s/rad), or else `damping_ratio`.
    pub damping: Option<Spanned<Vec<f64>>>,
    /// Damping ratio per DOF with the arm at its posture.
    pub damping_ratio: Option<Spanned<Vec<f64>>>,
    /// Planar rotations' pivot in the base frame (m).
    pub pivot: Option<Spanned<Vec<f64>>>,
    /// Where the arm's root sits on the base (m): [x, y] planar, [x, y, z] spatial.
    pub mount: Option<Spanned<Vec<f64>>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Actuators {
    pub lag: Option<Num>,
    pub delay: Option<Spanned<i64>>,
    pub torque_limit: Option<Num>,
    pub rate_limit: Option<Num>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sensors {
    pub base_noise: Option<Num>,
    pub encoder_noise: Option<Num>,
    /// "measured", "difference" or "kalman".
    pub base_rate: Option<Spanned<String>>,
    pub rate_noise: Option<Num>,
    pub cutoff: Option<Num>,
    pub process_noise: Option<Num>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sea {
    pub hs: Num,
    pub tp: Num,
    pub gamma: Option<Num>,
    pub force_per_metre: Spanned<Vec<f64>>,
    pub components: Option<Spanned<i64>>,
    #[serde(default)]
    pub directions: Vec<Direction>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Direction {
    pub name: Spanned<String>,
    pub weights: Spanned<Vec<f64>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timing {
    pub sample_rate: Option<Num>,
    pub plant_step: Option<Num>,
    pub duration: Option<Num>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepExperiment {
    pub amplitude: Option<Spanned<Vec<f64>>>,
    pub half_period: Option<Num>,
    pub tracking_omega: Option<Num>,
    pub settle: Option<Num>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Controller {
    pub name: Spanned<String>,
    /// "undamped", "stabilizer", "paper", "addon" or "lqr".
    pub family: Spanned<String>,
    pub zeta: Option<Num>,
    pub lqr_base: Option<Num>,
    pub lqr_base_rate: Option<Num>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    pub seeds: Spanned<i64>,
    pub base_seed: Option<Spanned<i64>>,
    #[serde(default)]
    pub axes: Vec<AxisEntry>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisEntry {
    pub name: Spanned<String>,
    pub values: Spanned<Values>,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum Values {
    Numbers(Vec<f64>),
    Labels(Vec<String>),
}

/// `[tune]`: which families to tune, over which seeds, within which budgets.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tune {
    /// By `TunableKind::name`: "stabilizer", "addon", "lqr", "shaper_zv", "shaper_zvd",
    /// "shaper_ei", "world", "rns".
    pub families: Option<Spanned<Vec<String>>>,
    pub seeds: Option<Spanned<i64>>,
    pub base_seed: Option<Spanned<i64>>,
    pub joint_error_budget: Option<Num>,
    pub tip_error_budget: Option<Num>,
    pub peak_torque_budget: Option<Num>,
    pub start_points: Option<Spanned<i64>>,
    pub max_iterations: Option<Spanned<i64>>,
}
