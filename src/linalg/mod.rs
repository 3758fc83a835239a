//! The crate's general dense linear algebra, one algorithm per file: the LDLᵀ of small
//! fixed-size blocks, symmetric definiteness checks, the principal square root and the
//! symmetric eigenvalues of small fixed-size matrices, the matrix sign function, Lyapunov
//! equations, controllability/observability (PBH) tests, the continuous and discrete
//! algebraic Riccati equations with their LQR gains, and the matrix exponential with the
//! zero-order-hold discretization built on it.
//!
//! The fixed-size routines (`ldlt`, [`sqrtm_positive`], [`symmetric_eigenvalues`]) serve the
//! hot paths and allocate nothing; the `DMatrix` routines serve design-time computations
//! (gains, discretizations) and validate their arguments, returning typed errors.

mod care;
mod dare;
mod definite;
mod expm;
mod ldlt;
mod lyapunov;
pub(crate) mod pbh;
mod riccati;
mod sign;
mod sqrtm;
mod symeig;

pub use care::{care, care_residual, lqr};

/// What the stabilizer's LQR design needs beyond the public CARE.
pub(crate) mod care_internal {
    pub(crate) use super::care::{care_with_authority, gain as care_gain};
}
pub use dare::{dare, dare_residual, dlqr};
pub use definite::{Definiteness, DefinitenessError, symmetric_definite};
pub use expm::{expm, zoh};
pub use ldlt::{Ldlt, ldlt};
pub use lyapunov::{dlyap, lyap};
pub use riccati::RiccatiError;
pub use sign::matrix_sign;
pub use sqrtm::sqrtm_positive;
pub use symeig::symmetric_eigenvalues;

use nalgebra::DMatrix;
use std::fmt;

/// Why a general matrix computation ([`expm`], [`zoh`], [`lyap`], [`dlyap`],
/// [`matrix_sign`]) was refused.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum MatrixError {
    /// A matrix that must be square is not.
    NotSquare {
        /// Which argument.
        what: &'static str,
        /// Its (rows, columns).
        shape: (usize, usize),
    },
    /// Matrix sizes do not fit together.
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// Expected (rows, columns).
        expected: (usize, usize),
        /// Found (rows, columns).
        found: (usize, usize),
    },
    /// An entry (or a scalar argument, then at `(0, 0)`) is NaN or infinite.
    NotFinite {
        /// Which argument.
        what: &'static str,
        /// Row of the first offending entry.
        row: usize,
        /// Column of the first offending entry.
        col: usize,
        /// The entry.
        value: f64,
    },
    /// The equation has no unique solution (a singular operator: for `lyap`, eigenvalues
    /// `λᵢ + λⱼ = 0`; for `dlyap`, `λᵢ λⱼ = 1`; for `matrix_sign`, an eigenvalue on the
    /// imaginary axis), or the iteration did not converge.
    Singular {
        /// What was being solved.
        what: &'static str,
    },
    /// The result overflows `f64` (for `expm`, a matrix whose exponential is beyond
    /// `f64::MAX`).
    Overflow {
        /// What was being computed.
        what: &'static str,
    },
}

impl fmt::Display for MatrixError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotSquare { what, shape } => write!(f, "{what} must be square, found {shape:?}"),
            Self::DimensionMismatch {
                what,
                expected,
                found,
            } => write!(f, "{what} should be {expected:?}, found {found:?}"),
            Self::NotFinite {
                what,
                row,
                col,
                value,
            } => write!(f, "{what}[({row}, {col})] = {value} is not finite"),
            Self::Singular { what } => write!(f, "{what} has no unique solution"),
            Self::Overflow { what } => write!(f, "{what} overflows f64"),
        }
    }
}

impl std::error::Error for MatrixError {}

/// The first non-finite entry of `m` as `(row, col, value)`.
pub(crate) fn first_non_finite(m: &DMatrix<f64>) -> Option<(usize, usize, f64)> {
    (0..m.ncols())
        .flat_map(|c| (0..m.nrows()).map(move |r| (r, c)))
        .map(|(r, c)| (r, c, m[(r, c)]))
        .find(|(_, _, v)| !v.is_finite())
}

/// `m` is square and finite, else the error naming it.
pub(crate) fn check_square_finite(what: &'static str, m: &DMatrix<f64>) -> Result<(), MatrixError> {
    if !m.is_square() {
        return Err(MatrixError::NotSquare {
            what,
            shape: m.shape(),
        });
    }
    check_finite(what, m)
}

/// `m` is finite, else the error naming it.
pub(crate) fn check_finite(what: &'static str, m: &DMatrix<f64>) -> Result<(), MatrixError> {
    match first_non_finite(m) {
        Some((row, col, value)) => Err(MatrixError::NotFinite {
            what,
            row,
            col,
            value,
        }),
        None => Ok(()),
    }
}

/// `(m + mᵀ) / 2`, halved first so that it cannot overflow.
pub(crate) fn symmetrize(m: &DMatrix<f64>) -> DMatrix<f64> {
    m * 0.5 + m.transpose() * 0.5
}

/// `m / s` with `s = max |mᵢⱼ|` (1 for a zero matrix). nalgebra's decompositions form sums
/// of squares unscaled and panic on the NaN an overflow leaves (`"Singular value was NaN"`),
/// or iterate without bound; on a matrix scaled to unit size they cannot overflow.
fn unit_scaled(m: &DMatrix<f64>) -> (DMatrix<f64>, f64) {
    let s = m.amax();
    let s = if s > 0.0 { s } else { 1.0 };
    (m / s, s)
}

/// The eigenvalues of `m`, overflow-safe and bounded in time; NaN for a non-finite `m`
/// (never passed to nalgebra) and for one whose QR iteration does not converge within
/// [`SCHUR_ITERATIONS`] sweeps (nalgebra's own `complex_eigenvalues` iterates without bound,
/// and a rare matrix never converges).
pub(crate) fn eigenvalues(m: &DMatrix<f64>) -> Vec<nalgebra::Complex<f64>> {
    let nan = || vec![nalgebra::Complex::new(f64::NAN, f64::NAN); m.nrows()];
    if first_non_finite(m).is_some() {
        return nan();
    }
    let (u, s) = unit_scaled(m);
    match nalgebra::linalg::Schur::try_new(u, f64::EPSILON, SCHUR_ITERATIONS) {
        Some(schur) => schur.complex_eigenvalues().iter().map(|l| l * s).collect(),
        None => nan(),
    }
}

/// The bound on the QR sweeps of [`eigenvalues`]: converging matrices of the sizes the crate
/// meets take tens.
pub(crate) const SCHUR_ITERATIONS: usize = 10_000;

/// The symmetric eigendecomposition of the finite symmetric `m` (its lower triangle),
/// overflow-safe: `(eigenvalues, eigenvectors)`; NaN eigenvalues for a non-finite `m`.
pub(crate) fn symmetric_eigen(m: &DMatrix<f64>) -> (nalgebra::DVector<f64>, DMatrix<f64>) {
    let n = m.nrows();
    if first_non_finite(m).is_some() {
        return (
            nalgebra::DVector::from_element(n, f64::NAN),
            DMatrix::identity(n, n),
        );
    }
    let (u, s) = unit_scaled(m);
    let e = u.symmetric_eigen();
    (e.eigenvalues * s, e.eigenvectors)
}

/// The singular values of `m`, overflow-safe; NaN for a non-finite `m`.
pub(crate) fn singular_values(m: &DMatrix<f64>) -> nalgebra::DVector<f64> {
    let k = m.nrows().min(m.ncols());
    if first_non_finite(m).is_some() {
        return nalgebra::DVector::from_element(k, f64::NAN);
    }
    let (u, s) = unit_scaled(m);
    u.singular_values() * s
}

/// `a` and `b` hold the same numbers bit for bit (what a cache keyed on a vector compares:
/// no tolerance, and NaN equal to itself).
pub(crate) fn same_bits<const N: usize>(
    a: &nalgebra::SVector<f64, N>,
    b: &nalgebra::SVector<f64, N>,
) -> bool {
    a.iter()
        .zip(b.iter())
        .all(|(u, v)| u.to_bits() == v.to_bits())
}
