#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]

pub mod analysis;
pub mod control;
pub mod error;
pub mod experiments;
pub mod fuzzy;
pub mod integrate;
pub mod inverse;
pub mod linalg;
pub mod model;
pub mod perturbation;
pub mod sim;

pub use error::{ControlError, ModelError, ParameterError, SimulationError};
