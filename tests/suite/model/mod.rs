mod allocations;
mod appendix;
mod dynamics;
mod energy;
mod input;
mod spatial;
#[cfg(feature = "urdf")]
mod urdf;
#[cfg(feature = "urdf")]
mod urdf_fuzz;
