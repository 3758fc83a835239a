mod baseline;
#[cfg(feature = "urdf")]
mod compensation;
mod do_no_harm;
mod peers;
mod peers_rns;
mod stabilizer;
