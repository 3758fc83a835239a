//! The integration tests, in one binary (one link instead of one per file), a module per
//! layer of the crate as `src/` has them; `common` holds the shared helpers and the counting
//! allocator (it counts per thread, so parallel tests do not see each other's allocations).
// The example commands included here each include examples/common (their shared clap
// helpers) as their own module.
#![allow(clippy::duplicate_mod)]

#[path = "../../examples/common/mod.rs"]
mod cli;
mod common;
#[cfg(feature = "config")]
mod config;
#[path = "../../examples/fis_eval.rs"]
mod fis_eval;
#[path = "../../benches/support/mod.rs"]
mod support;
#[path = "../../examples/train_fuzzy.rs"]
mod train_fuzzy;

mod analysis;
mod control;
mod docs;
mod examples;
mod experiments;
mod fuzzy;
mod integrate;
mod inverse;
mod layering;
mod linalg;
mod model;
mod perturbation;
mod reference;
mod robustness;
mod sim;
#[cfg(feature = "study")]
mod study;
#[cfg(feature = "tune")]
mod tune;
