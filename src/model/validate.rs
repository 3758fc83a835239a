//! Parameter checks shared by the model constructors.

use crate::error::ModelError;
use nalgebra::SMatrix;

pub(crate) fn finite(what: &'static str, index: usize, v: f64) -> Result<f64, ModelError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ModelError::NotFinite { what, index })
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

/// Check that `a` is finite, symmetric and positive definite (`strict`) or semidefinite.
pub(crate) fn symmetric_definite<const P: usize>(
    what: &'static str,
    a: &SMatrix<f64, P, P>,
    strict: bool,
) -> Result<(), ModelError> {
    for (index, v) in a.iter().enumerate() {
        finite(what, index, *v)?;
    }
    let scale = a.amax().max(f64::MIN_POSITIVE);
    let asymmetry = (a - a.transpose()).amax();
    if asymmetry > 1e-12 * scale {
        return Err(ModelError::NotSymmetric { what, asymmetry });
    }
    // Dynamic storage here: eigenvalues of a generic const size need bounds that stable
    // Rust cannot state, and construction is not a hot path.
    let min_eigenvalue = nalgebra::DMatrix::from_iterator(P, P, a.iter().copied())
        .symmetric_eigenvalues()
        .min();
    // Semidefinite allows rounding-level negative eigenvalues.
    let ok = if strict {
        min_eigenvalue > 0.0
    } else {
        min_eigenvalue >= -1e-12 * scale
    };
    if ok {
        Ok(())
    } else {
        Err(ModelError::NotPositiveDefinite {
            what,
            min_eigenvalue,
        })
    }
}
