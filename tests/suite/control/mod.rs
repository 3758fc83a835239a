mod baseline;
#[cfg(feature = "urdf")]
mod compensation;
mod peers;
mod peers_rns;
mod stabilizer;
