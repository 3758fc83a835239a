mod allocations;
mod appendix;
mod dynamics;
mod energy;
mod input;
pub(crate) mod spatial;
mod support;
mod tip;
#[cfg(feature = "urdf")]
mod urdf;
#[cfg(feature = "urdf")]
mod urdf_fuzz;
