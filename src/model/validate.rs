//! Parameter checks shared by the model constructors.

use crate::linalg::{Definiteness, DefinitenessError};
use crate::model::ModelError;
use nalgebra::SMatrix;

pub(crate) fn finite(what: &'static str, index: usize, v: f64) -> Result<f64, ModelError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ModelError::NotFinite {
            what,
            index,
            value: v,
        })
    }
}

pub(crate) fn positive(what: &'static str, index: usize, v: f64) -> Result<f64, ModelError> {
    finite(what, index, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(ModelError::NotPositive {
            what,
            index,
            value: v,
        })
    }
}

pub(crate) fn non_negative(what: &'static str, index: usize, v: f64) -> Result<f64, ModelError> {
    finite(what, index, v)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(ModelError::Negative {
            what,
            index,
            value: v,
        })
    }
}

/// Check that `a` is finite, symmetric and positive definite (`strict`) or semidefinite
/// (the linear algebra's check, its errors named for the model).
pub(crate) fn symmetric_definite<const P: usize>(
    what: &'static str,
    a: &SMatrix<f64, P, P>,
    strict: bool,
) -> Result<(), ModelError> {
    let kind = if strict {
        Definiteness::Positive
    } else {
        Definiteness::Semidefinite
    };
    match crate::linalg::symmetric_definite(a, kind) {
        Ok(_) => Ok(()),
        Err(DefinitenessError::NotFinite { row, col, value }) => Err(ModelError::NotFinite {
            what,
            index: row * P + col,
            value,
        }),
        Err(DefinitenessError::NotSymmetric { asymmetry }) => {
            Err(ModelError::NotSymmetric { what, asymmetry })
        }
        Err(DefinitenessError::NotDefinite { min_eigenvalue }) => {
            Err(ModelError::NotPositiveDefinite {
                what,
                min_eigenvalue,
            })
        }
        // A fixed-size square matrix.
        Err(_) => Err(ModelError::NotPositiveDefinite {
            what,
            min_eigenvalue: f64::NAN,
        }),
    }
}
