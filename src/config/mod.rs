//! A plant and a study over it in a TOML file (feature `config`): planar links or a URDF
//! arm, the base (its DOF, mass, stiffness or frequencies, damping or damping ratios,
//! mount), the actuators, the sensors, the sea state, the loop, the step experiment, the
//! controllers, the study's axes and seeds, and the tuning's settings (`[tune]`,
//! [`Tuning`]). [`Design::parse`] reads it into a
//! [`StepStudy`] at compile-time sizes: the file's links and base DOF dispatch to one of
//! the [`SUPPORTED`] combinations (another is a [`ConfigError::Unsupported`] naming it).
//!
//! A vessel file (with the feature `urdf`) holds the `vessel_arm` case instead: the same
//! `[plant]`, and a `[vessel]` section for the deck's motion (`VesselDesign`; its format is
//! in `docs/vessel.md`).
//!
//! Every table refuses unknown keys; every error names the key and its line
//! ([`ConfigError`]). The example files are in `examples/plants/`; the format is in
//! `docs/studies.md`.

mod build;
mod schema;
mod tuning;
#[cfg(feature = "urdf")]
mod vessel;

pub use tuning::Tuning;
#[cfg(feature = "urdf")]
pub use vessel::VesselDesign;

use crate::study::{Experiment, ScenarioSpace, StepStudy, StudyError};
use crate::study::{PlanarPlant, SpatialPlant};
use std::fmt;
use std::path::Path;

/// The combinations of plant kind, links `N` and base DOF `P` a file may describe, each
/// compiled for its sizes: Table 1's two links on a vertical base, three links on a
/// heaving and rolling platform, a six-joint URDF arm on a 6-DOF deck.
pub const SUPPORTED: &[(&str, usize, usize)] =
    &[("planar", 2, 1), ("planar", 3, 2), ("urdf", 6, 6)];

/// Why a file could not be read: each variant names the key and its line.
#[derive(Debug)]
#[non_exhaustive]
pub enum ConfigError {
    /// The file cannot be read.
    Io {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// Not TOML, an unknown key, a missing key or a value of the wrong type (the TOML
    /// reader's message names the key).
    Syntax {
        /// The line (1-based).
        line: usize,
        /// The reader's message.
        message: String,
    },
    /// A value out of its domain.
    Invalid {
        /// The key, as a path (`base.stiffness`).
        key: String,
        /// The line (1-based).
        line: usize,
        /// What it must be.
        reason: String,
    },
    /// The plant kind, links and base DOF are not one of [`SUPPORTED`].
    Unsupported {
        /// The plant kind.
        kind: String,
        /// The links (joints).
        links: usize,
        /// The base DOF.
        dof: usize,
        /// The line of `plant.kind`.
        line: usize,
    },
    /// The plant, the study or its axes are refused by the library.
    Study {
        /// The key the refusal is about.
        key: String,
        /// Its line.
        line: usize,
        /// The library's error.
        source: StudyError,
    },
    /// A vessel file's value refused by the library (the case, its sea state, its RAO
    /// table).
    Case {
        /// The key the refusal is about.
        key: String,
        /// Its line.
        line: usize,
        /// The library's error.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// The URDF file could not be imported.
    #[cfg(feature = "urdf")]
    Urdf {
        /// Its line (`plant.urdf.path`).
        line: usize,
        /// The importer's error.
        source: crate::model::spatial::urdf::UrdfError,
    },
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Io { path, .. } => write!(f, "{path}"),
            Self::Syntax { line, message } => write!(f, "line {line}: {message}"),
            Self::Invalid { key, line, reason } => write!(f, "line {line}: {key}: {reason}"),
            Self::Unsupported {
                kind,
                links,
                dof,
                line,
            } => write!(
                f,
                "line {line}: plant.kind: a {kind} plant of {links} links on {dof} base DOF is \
                 not supported; supported (kind, links, DOF): {SUPPORTED:?}"
            ),
            Self::Study { key, line, .. } | Self::Case { key, line, .. } => {
                write!(f, "line {line}: {key}")
            }
            #[cfg(feature = "urdf")]
            Self::Urdf { line, .. } => write!(f, "line {line}: plant.urdf.path"),
        }
    }
}

impl std::error::Error for ConfigError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Io { source, .. } => Some(source),
            Self::Study { source, .. } => Some(source),
            Self::Case { source, .. } => Some(source.as_ref()),
            #[cfg(feature = "urdf")]
            Self::Urdf { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// The study a file describes, at its compile-time sizes.
pub enum Plant {
    /// Two planar links on one base DOF (Table 1's shape).
    TwoLinksOneDof(Box<StepStudy<PlanarPlant<2, 1>, 2, 1>>),
    /// Three planar links on two base DOF (heave and roll).
    ThreeLinksTwoDof(Box<StepStudy<PlanarPlant<3, 2>, 3, 2>>),
    /// A six-joint URDF arm on a 6-DOF deck.
    SixJointsSixDof(Box<StepStudy<SpatialPlant<6, 6>, 6, 6>>),
}

/// A file's plant and study, checked whole.
pub struct Design {
    /// The experiment on the plant.
    pub plant: Plant,
    /// The scenario space.
    pub space: ScenarioSpace,
    /// The file's `[tune]` settings (the defaults where it has none).
    pub tuning: Tuning,
}

impl Design {
    /// Read a file (a URDF path in it is relative to the file's folder).
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::parse(&text, path.parent().unwrap_or(Path::new(".")))
    }

    /// Read a file's text; `dir` is the folder URDF paths are relative to. Every key is
    /// checked, and the study's axes against the experiment, before anything runs.
    pub fn parse(text: &str, dir: &Path) -> Result<Self, ConfigError> {
        build::design(text, dir)
    }

    /// The experiment, whatever its sizes.
    pub fn experiment(&self) -> &dyn Experiment {
        match &self.plant {
            Plant::TwoLinksOneDof(s) => s.as_ref(),
            Plant::ThreeLinksTwoDof(s) => s.as_ref(),
            Plant::SixJointsSixDof(s) => s.as_ref(),
        }
    }

    /// `"planar, 2 links, 1 base DOF"` and the like.
    pub fn describe(&self) -> &'static str {
        match &self.plant {
            Plant::TwoLinksOneDof(_) => "planar arm, 2 links, 1 base DOF",
            Plant::ThreeLinksTwoDof(_) => "planar arm, 3 links, 2 base DOF",
            Plant::SixJointsSixDof(_) => "URDF arm, 6 joints, 6-DOF deck",
        }
    }
}
