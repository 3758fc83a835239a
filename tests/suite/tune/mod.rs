//! Robust tuning: on Table 1 the tuned stabilizer and LQR match or beat a 200-point grid
//! over the same gains and scenarios, and hold on seeds outside the tuning set; so do the
//! shaper types, world-frame tip tracking and the reaction null space against small grids; the Pareto
//! frontier against a brute-force dominance check; the refusals of bad input.

mod families;
mod frontier;
mod grid;
mod refusals;
