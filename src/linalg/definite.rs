//! Symmetric (semi)definiteness: the check that weights, stiffnesses and inertias must pass.

use nalgebra::{DMatrix, Dim, Matrix, Storage};
use std::fmt;

/// Which definiteness [`symmetric_definite`] asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Definiteness {
    /// Every eigenvalue `> 0`.
    Positive,
    /// Every eigenvalue `≥ 0`, allowing rounding-level negative ones (`≥ −1e-12 · max|aᵢⱼ|`).
    Semidefinite,
}

/// Why a matrix failed [`symmetric_definite`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum DefinitenessError {
    /// The matrix is not square.
    NotSquare {
        /// Its (rows, columns).
        shape: (usize, usize),
    },
    /// An entry is NaN or infinite.
    NotFinite {
        /// Row of the first offending entry (column-major scan).
        row: usize,
        /// Its column.
        col: usize,
        /// The entry.
        value: f64,
    },
    /// `max |aᵢⱼ − aⱼᵢ|` exceeds `1e-12 · max |aᵢⱼ|`.
    NotSymmetric {
        /// The largest `|aᵢⱼ − aⱼᵢ|`.
        asymmetry: f64,
    },
    /// The smallest eigenvalue is too small for the definiteness asked.
    NotDefinite {
        /// The smallest eigenvalue.
        min_eigenvalue: f64,
    },
}

impl fmt::Display for DefinitenessError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotSquare { shape } => write!(f, "the matrix is not square: {shape:?}"),
            Self::NotFinite { row, col, value } => {
                write!(f, "entry ({row}, {col}) = {value} is not finite")
            }
            Self::NotSymmetric { asymmetry } => {
                write!(f, "not symmetric (max |a_ij - a_ji| = {asymmetry:e})")
            }
            Self::NotDefinite { min_eigenvalue } => write!(
                f,
                "not positive (semi)definite (smallest eigenvalue {min_eigenvalue:e})"
            ),
        }
    }
}

impl std::error::Error for DefinitenessError {}

/// Check that `a` is square, finite, symmetric (to `1e-12` of its largest entry) and positive
/// definite or semidefinite (`kind`); on success return its smallest eigenvalue (of the
/// symmetric part). An empty matrix passes with `+∞`.
///
/// Allocates (a symmetric eigendecomposition on dynamic storage): meant for validation at
/// construction, not for hot paths.
pub fn symmetric_definite<R: Dim, C: Dim, S: Storage<f64, R, C>>(
    a: &Matrix<f64, R, C, S>,
    kind: Definiteness,
) -> Result<f64, DefinitenessError> {
    let (n, m) = a.shape();
    if n != m {
        return Err(DefinitenessError::NotSquare { shape: (n, m) });
    }
    for c in 0..n {
        for r in 0..n {
            let value = a[(r, c)];
            if !value.is_finite() {
                return Err(DefinitenessError::NotFinite {
                    row: r,
                    col: c,
                    value,
                });
            }
        }
    }
    if n == 0 {
        return Ok(f64::INFINITY);
    }
    let d = DMatrix::from_fn(n, n, |r, c| a[(r, c)]);
    let scale = d.amax().max(f64::MIN_POSITIVE);
    let asymmetry = (&d - d.transpose()).amax();
    if asymmetry > 1e-12 * scale {
        return Err(DefinitenessError::NotSymmetric { asymmetry });
    }
    let min_eigenvalue = super::symmetric_eigen(&super::symmetrize(&d)).0.min();
    let ok = match kind {
        Definiteness::Positive => min_eigenvalue > 0.0,
        Definiteness::Semidefinite => min_eigenvalue >= -1e-12 * scale,
    };
    if ok {
        Ok(min_eigenvalue)
    } else {
        Err(DefinitenessError::NotDefinite { min_eigenvalue })
    }
}
