mod allocations;
mod appendix;
mod dynamics;
mod energy;
mod input;
mod spatial;
mod tip;
#[cfg(feature = "urdf")]
mod urdf;
#[cfg(feature = "urdf")]
mod urdf_fuzz;
