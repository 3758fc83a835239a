//! Deck motion of a vessel, for an arm on a deck that moves by itself: from linear
//! seakeeping (a wave spectrum through response amplitude operators) or from a motion
//! reference unit's record. Both are [`SupportMotion`](crate::model::SupportMotion)s (so is
//! any closure of time), for the base models that take a moving support.
//!
//! # Conventions
//!
//! - **Axes and DOF** ([`Dof`]): the vessel's body axes at its centre of motion, x forward,
//!   y to port, z up; surge, sway, heave in m; roll, pitch, yaw in rad about x, y, z.
//! - **Heading** β (degrees, `[0, 360)`): the direction the waves travel towards, in the body
//!   axes: 180° head seas, 90° beam seas from starboard, 0° following seas (DNV, ITTC).
//! - **Waves**: deep water, `k = ω²/g`; the elevation at the centre of motion of one
//!   component is `ζ = a sin(ω t + ε)`, with the random-phase synthesis of
//!   [`Excitation::random`](crate::sim::Excitation::random) (`a = √(2 S(ω) Δω)`).
//! - **RAO** ([`ResponseOperator`]): the complex response `H` per metre of wave amplitude;
//!   the motion is `|H| a sin(ω t + ε + arg H)`, so the phase is the response's lead over
//!   the wave elevation at the centre of motion. The parametric operator
//!   ([`ParametricRao`]) is a second-order resonance per DOF on the quasi-static response:
//!   heave → 1, pitch → `i k cos β`, roll → `−i k sin β` at low frequency.
//!
//! # The RAO table (CSV)
//!
//! One row per DOF, heading and frequency; the header names the columns, in any order, with
//! their units in parentheses:
//!
//! ```text
//! # supply vessel, centre of motion
//! dof, heading (deg), frequency (rad/s), amplitude (deg/m), phase (deg)
//! heave, 180, 0.2, 1.00, 0.0
//! heave, 180, 0.4, 0.98, -2.1
//! pitch, 180, 0.2, 0.23, 90.0
//! ```
//!
//! - `dof`: surge, sway, heave, roll, pitch or yaw (any case).
//! - `heading`: `deg` or `rad`, in `[0°, 360°)`.
//! - `frequency`: `rad/s` or `Hz`, ≥ 0, strictly increasing within each DOF and heading.
//! - `amplitude`: ≥ 0; translations in m/m, rotations in the unit of the header, `deg/m`
//!   or `rad/m`.
//! - `phase`: `deg` or `rad`.
//!
//! Every heading of a DOF lists the same frequencies. Lines starting with `#` and blank
//! lines are skipped. Between frequencies the complex RAO is interpolated linearly (and held
//! beyond the first and last); between headings linearly around the circle (one heading
//! serves all). Each error ([`DataError`]) names the file, the row (its line) and the column.
//!
//! # The MRU record (CSV)
//!
//! A header of `time` and DOF names with units, then one row per sample:
//!
//! ```text
//! time (s), heave (m), roll (deg), pitch (deg)
//! 0.00, 0.012, 0.41, -0.12
//! 0.10, 0.015, 0.44, -0.10
//! ```
//!
//! - `time`: `s` or `ms`, strictly increasing, no step longer than 1.5 times the median
//!   step (a gap: missing samples).
//! - translations: `m`, `cm` or `mm`; rotations: `rad` or `deg`.
//!
//! [`MruRecord::motion`] splines the DOF asked for ([`MruMotion`]: a natural cubic spline,
//! continuous acceleration).

mod csv;
mod deck;
mod dof;
mod error;
mod mru;
mod rao;

pub use deck::{DeckMotion, SeaState};
pub use dof::Dof;
pub use error::{DataError, Problem, SeaError};
pub use mru::{MruMotion, MruRecord};
pub use rao::{GRAVITY, ParametricRao, RaoTable, Resonance, ResponseOperator};
