mod baseline;
#[cfg(feature = "urdf")]
mod compensation;
mod do_no_harm;
mod estimate;
mod lqr;
mod peers;
mod peers_rns;
mod rns_damping;
mod stabilizer;
