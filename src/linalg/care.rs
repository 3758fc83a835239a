//! The continuous algebraic Riccati equation `AᵀX + XA − XBR⁻¹BᵀX + Q = 0` and the LQR gain
//! `K = R⁻¹BᵀX`.
//!
//! Method: the matrix sign function of the Hamiltonian `Z = [A −G; −Q −Aᵀ]`, `G = BR⁻¹Bᵀ`
//! (its stable invariant subspace is the graph `[I; X]` of the stabilizing solution), then
//! Newton–Kleinman steps (each a Lyapunov equation) that restore full accuracy. It needs no
//! eigenvalue ordering. Sizes are those of a fast subsystem or a small linearization
//! (n ≤ 20), so the dense Kronecker Lyapunov solves are cheap.

use super::lyapunov::lyap;
use super::riccati::{
    Domain, Problem, RiccatiError, check_modes, prepare, refine, stable_graph, verify_solution,
};
use super::sign::matrix_sign;
use super::{eigenvalues, symmetrize};
use nalgebra::DMatrix;

/// Solve the CARE for its stabilizing solution `X` (symmetric positive semidefinite, with
/// `A − BR⁻¹BᵀX` Hurwitz).
///
/// Requires `Q` symmetric and `R` symmetric positive definite. For `Q ⪰ 0` (an LQR cost), a
/// stabilizing solution exists exactly when `(A, B)` is stabilizable and no mode of `A` on
/// the imaginary axis is unseen by `Q^½`; both are checked first (PBH tests on the modes
/// with `Re λ ≥ 0`, with `B R^-½` and `Q^½` scaled to `‖A‖`, margin `1e-10`). An unstable
/// mode that `Q` does not see is allowed: the stabilizing solution then mirrors it, which
/// is the least-cost stabilizing control (`(Q^½, A)` detectable is sufficient, not
/// necessary). The result is verified before it is returned: relative residual ≤ `1e-10`
/// (against the sum of the terms' norms), `X ⪰ 0` to that tolerance, and the closed loop
/// Hurwitz. An indefinite symmetric `Q` is accepted: then only stabilizability is checked
/// beforehand, and `X` need not be positive semidefinite (the residual and the closed loop
/// are still verified).
///
/// Errors: [`RiccatiError::DimensionMismatch`], [`RiccatiError::Empty`] (0×0 `A`),
/// [`RiccatiError::NotFinite`] naming the argument, [`RiccatiError::BadWeight`],
/// [`RiccatiError::NotStabilizable`], [`RiccatiError::NotDetectable`],
/// [`RiccatiError::NoStabilizingSolution`], [`RiccatiError::VerificationFailed`].
pub fn care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, RiccatiError> {
    let p = prepare(a, b, q, r)?;
    check_modes(Domain::Continuous, a, &p, None)?;
    solve_checked(a, q, &p)
}

/// [`care`] with the stabilizability test judged against `b_scale`, the size of `B R^-½`
/// that counts as full authority (where `B` can vanish to rounding at a singular
/// configuration, a structural test would call rounding noise a control input).
pub(crate) fn care_with_authority(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    b_scale: f64,
) -> Result<DMatrix<f64>, RiccatiError> {
    let p = prepare(a, b, q, r)?;
    check_modes(Domain::Continuous, a, &p, Some(b_scale))?;
    solve_checked(a, q, &p)
}

fn solve_checked(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
    p: &Problem,
) -> Result<DMatrix<f64>, RiccatiError> {
    let n = a.nrows();
    let g = &p.g;
    let mut z = DMatrix::zeros(2 * n, 2 * n);
    z.view_mut((0, 0), (n, n)).copy_from(a);
    z.view_mut((0, n), (n, n)).copy_from(&(-g));
    z.view_mut((n, 0), (n, n)).copy_from(&(-q));
    z.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    let w = matrix_sign(&z).map_err(|_| RiccatiError::NoStabilizingSolution)?;
    let x0 = stable_graph(&w).ok_or(RiccatiError::NoStabilizingSolution)?;

    // Newton–Kleinman: (A − G X)ᵀ X⁺ + X⁺ (A − G X) + Q + X G X = 0.
    let (x, residual) = refine(
        x0,
        |x| relative_residual(a, g, q, x),
        |x| {
            let acl = a - g * x;
            lyap(&acl, &(q + x * g * x)).ok().map(|x| symmetrize(&x))
        },
    );
    verify_solution(&x, residual, p)?;
    let abscissa = eigenvalues(&(a - g * &x))
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max);
    // NaN fails too.
    if abscissa.is_nan() || abscissa >= 0.0 {
        return Err(RiccatiError::VerificationFailed {
            what: "closed-loop spectral abscissa",
            value: abscissa,
            limit: 0.0,
        });
    }
    Ok(x)
}

/// `‖AᵀX + XA − XGX + Q‖_F` relative to the sum of its terms' norms.
fn relative_residual(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> f64 {
    let ax = a.transpose() * x;
    let xgx = x * g * x;
    let res = &ax + ax.transpose() - &xgx + q;
    let scale = 2.0 * ax.norm() + xgx.norm() + q.norm();
    if scale > 0.0 {
        res.norm() / scale
    } else {
        res.norm()
    }
}

/// The LQR gain `K = R⁻¹ Bᵀ X` with `X` from [`care`]; `u = −K x` minimizes
/// `∫ xᵀQx + uᵀRu dt`. Returns `(K, X)`; errors as [`care`].
pub fn lqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), RiccatiError> {
    let x = care(a, b, q, r)?;
    Ok((gain(b, r, &x)?, x))
}

/// `K = R⁻¹ Bᵀ X` for an already validated problem.
pub(crate) fn gain(
    b: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> Result<DMatrix<f64>, RiccatiError> {
    if b.ncols() == 0 {
        return Ok(DMatrix::zeros(0, x.nrows()));
    }
    Ok(symmetrize(r)
        .cholesky()
        .ok_or(RiccatiError::BadWeight { what: "R" })?
        .solve(&(b.transpose() * x)))
}

/// The Riccati residual `AᵀX + XA − XBR⁻¹BᵀX + Q` (NaN entries when `R` is singular).
#[must_use]
pub fn care_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> DMatrix<f64> {
    let g = b
        * r.clone()
            .try_inverse()
            .unwrap_or_else(|| r.clone() * f64::NAN)
        * b.transpose();
    a.transpose() * x + x * a - x * g * x + q
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scalar case by hand, `a = g = q = 1` at `x = 2`: the residual
    /// `2·2 − 4 + 1 = 1` against the terms' norms `2·2 + 4 + 1 = 9`; at `x = 0`, `Q` is the
    /// whole residual (relative 1).
    #[test]
    fn relative_residual_is_relative_to_the_sum_of_the_terms() {
        let m = |v| DMatrix::from_element(1, 1, v);
        let (one, zero) = (m(1.0), m(0.0));
        assert_eq!(relative_residual(&one, &one, &one, &m(2.0)), 1.0 / 9.0);
        assert_eq!(relative_residual(&zero, &zero, &m(0.5), &zero), 1.0);
    }
}
