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
    Domain, Problem, RiccatiError, care_residual_limit, check_modes, prepare, refine, stable_graph,
    verify_solution,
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
/// necessary). The result is verified before it is returned: the residual within
/// `4 (2n + 5) u` (`u = 2⁻⁵³`) of `‖|Aᵀ||X| + |X||A| + |X||G||X| + |Q|‖_F`, the bound on what
/// rounding the exact solution and evaluating its residual can leave (so it holds however
/// ill-conditioned the problem; what it guarantees about `X` is then the conditioning's
/// part, `‖ΔX‖_F ≲ ‖R‖_F / sep(A_clᵀ, −A_cl)`), `X ⪰ 0` to `1e-10` of its size, and the
/// closed loop Hurwitz. An indefinite symmetric `Q` is accepted: then only stabilizability is checked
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
    verify_solution(&x, residual, care_residual_limit(n), p)?;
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

/// `‖AᵀX + XA − XGX + Q‖_F` relative to `‖|Aᵀ||X| + |X||A| + |X||G||X| + |Q|‖_F`, the
/// componentwise bound on what rounding contributes to it (see [`care_residual_limit`]).
/// Both are divided by the bound's largest entry first, so that squaring in the norms
/// cannot overflow; an infinite or NaN bound gives an infinite ratio (refused).
fn relative_residual(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> f64 {
    let ax = a.transpose() * x;
    let xgx = x * g * x;
    let res = &ax + ax.transpose() - &xgx + q;
    let (a_abs, g_abs, x_abs) = (a.abs(), g.abs(), x.abs());
    let ax_abs = a_abs.transpose() * &x_abs;
    let bound = &ax_abs + ax_abs.transpose() + &x_abs * g_abs * &x_abs + q.abs();
    let s = bound.amax();
    if !s.is_finite() {
        return f64::INFINITY;
    }
    if s > 0.0 {
        (res / s).norm() / (bound / s).norm()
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

    /// The terms are bounded entry by entry: `A = [1 1; −1 −1]`, `X = I`, `G = 0`,
    /// `Q = [1 0; 0 0]` give the residual `[3 0; 0 −2]` (norm √13) against
    /// `|Aᵀ||X| + |X||A| + |Q| = [3 2; 2 2]` (norm √21), not against the norms of the terms
    /// (`2‖AᵀX‖ + ‖Q‖ = 5`), which cancellation in `AᵀX` makes small.
    #[test]
    fn relative_residual_bounds_the_terms_entrywise() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, -1.0, -1.0]);
        let x = DMatrix::identity(2, 2);
        let q = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]);
        let expected = (13.0f64 / 21.0).sqrt();
        assert!((relative_residual(&a, &DMatrix::zeros(2, 2), &q, &x) - expected).abs() < 1e-15);
    }

    /// The double integrator (`X = [√3 1; 1 √3]`): its exact solution rounded passes the
    /// limit, the same X off by 1e-9 in one entry does not.
    #[test]
    fn the_residual_limit_refuses_a_slightly_wrong_solution() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let g = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 1.0]);
        let q = DMatrix::identity(2, 2);
        let s3 = 3f64.sqrt();
        let x = DMatrix::from_row_slice(2, 2, &[s3, 1.0, 1.0, s3]);
        let limit = care_residual_limit(2);
        assert!(relative_residual(&a, &g, &q, &x) <= limit);
        let mut wrong = x.clone();
        wrong[(1, 1)] *= 1.0 + 1e-9;
        assert!(relative_residual(&a, &g, &q, &wrong) > 100.0 * limit);
        // Overflowing bounds are refused, not divided into.
        let huge = &x * 1e300;
        assert_eq!(relative_residual(&a, &g, &q, &huge), f64::INFINITY);
    }
}
