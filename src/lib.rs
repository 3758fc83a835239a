#![doc = include_str!("../README.md")]

pub mod error;
pub mod integrate;
pub mod model;

pub use error::{ModelError, SimulationError};
