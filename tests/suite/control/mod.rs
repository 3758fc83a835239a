mod baseline;
mod do_no_harm;
mod peers;
mod peers_rns;
mod stabilizer;
