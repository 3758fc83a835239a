mod allocations;
mod appendix;
mod dynamics;
mod energy;
mod input;
mod spatial;
mod urdf;
