//! The Riccati solvers and LQR gains, kept at this path for existing callers; they live in
//! [`crate::linalg`] with the rest of the crate's linear algebra.

pub use crate::linalg::{RiccatiError, care, care_residual, dare, dare_residual, dlqr, lqr};
