mod baseline;
mod peers;
mod peers_rns;
mod stabilizer;
