//! The discrete algebraic Riccati equation `X = AᵀXA − AᵀXB(R + BᵀXB)⁻¹BᵀXA + Q` and the
//! discrete LQR gain `K = (R + BᵀXB)⁻¹BᵀXA`.
//!
//! Method: the stabilizing solution spans the stable deflating subspace `[I; X]` of the
//! symplectic pencil `M − λL`, `M = [A 0; −Q I]`, `L = [I G; 0 Aᵀ]` (`G = BR⁻¹Bᵀ`): on it
//! `M [I; X] = L [I; X] A_cl`. The Cayley transform `(M + L)⁻¹(M − L)` (or its reciprocal,
//! whichever inverse is better conditioned) maps the inside of the unit circle to the left
//! half-plane, so the matrix sign function gives that subspace as for the CARE, with no
//! eigenvalue ordering and no need for `A` to be invertible. Hewer's iteration (Newton's
//! method for the DARE, each step a discrete Lyapunov equation) then restores full accuracy.

use super::lyapunov::dlyap;
use super::riccati::{
    Domain, Problem, RESIDUAL_TOL, RiccatiError, check_modes, prepare, refine, stable_graph,
    verify_solution,
};
use super::sign::matrix_sign;
use super::{eigenvalues, singular_values, symmetrize};
use nalgebra::DMatrix;

/// Solve the DARE for its stabilizing solution `X` (symmetric positive semidefinite, with
/// `A − BK` Schur stable, `K = (R + BᵀXB)⁻¹BᵀXA`).
///
/// Requires `Q` symmetric and `R` symmetric positive definite. For `Q ⪰ 0`, a
/// stabilizing solution exists exactly when `(A, B)` is stabilizable (every mode with
/// `|λ| ≥ 1` reachable) and no mode on the unit circle is unseen by `Q^½`; both are checked
/// first (PBH tests as in [`care`](fn@super::care)). An unstable mode that `Q` does not see is
/// allowed (the stabilizing solution mirrors it to `1/λ̄`). The result is verified: relative
/// residual ≤ `1e-10`, `X ⪰ 0`, closed-loop spectral radius `< 1`. An indefinite
/// symmetric `Q` is accepted as by [`care`](fn@super::care).
///
/// For a steady-state Kalman filter of `x⁺ = Φx + w`, `y = Hx + v` (`E wwᵀ = Q`,
/// `E vvᵀ = R`), the a-priori error covariance is `dare(Φᵀ, Hᵀ, Q, R)`.
///
/// Errors as [`care`](fn@super::care) (the spectral condition replaced by the spectral radius).
pub fn dare(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, RiccatiError> {
    let p = prepare(a, b, q, r)?;
    check_modes(Domain::Discrete, a, &p, None)?;
    let x0 = initial_solution(a, q, &p)?;
    let (x, residual) = refine(
        x0,
        |x| relative_residual(a, b, q, r, x),
        |x| {
            // Hewer: X⁺ = A_clᵀ X⁺ A_cl + Q + KᵀRK for the gain of the current X.
            let k = gain(a, b, r, x)?;
            let acl = a - b * &k;
            dlyap(&acl, &(q + k.transpose() * r * &k))
                .ok()
                .map(|x| symmetrize(&x))
        },
    );
    verify_solution(&x, residual, RESIDUAL_TOL, &p)?;
    let k = gain(a, b, r, &x).ok_or(RiccatiError::NoStabilizingSolution)?;
    let radius = eigenvalues(&(a - b * k))
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max);
    if radius.is_nan() || radius >= 1.0 {
        return Err(RiccatiError::VerificationFailed {
            what: "closed-loop spectral radius",
            value: radius,
            limit: 1.0,
        });
    }
    Ok(x)
}

/// The discrete LQR gain `K = (R + BᵀXB)⁻¹BᵀXA` with `X` from [`dare`]: `u_k = −K x_k`
/// minimizes `Σ x_kᵀQx_k + u_kᵀRu_k` for `x_{k+1} = A x_k + B u_k`. Returns `(K, X)`;
/// errors as [`dare`].
pub fn dlqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), RiccatiError> {
    let x = dare(a, b, q, r)?;
    let k = gain(a, b, r, &x).ok_or(RiccatiError::NoStabilizingSolution)?;
    Ok((k, x))
}

/// The DARE residual `AᵀXA − AᵀXB(R + BᵀXB)⁻¹BᵀXA + Q − X` (NaN entries when
/// `R + BᵀXB` is singular).
#[must_use]
pub fn dare_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> DMatrix<f64> {
    let (ax, correction) = terms(a, b, r, x);
    ax - correction + q - x
}

/// `AᵀXA` and `AᵀXB(R + BᵀXB)⁻¹BᵀXA` (NaN-filled when `R + BᵀXB` is singular).
fn terms(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let axa = a.transpose() * x * a;
    let n = a.nrows();
    let correction = match gain(a, b, r, x) {
        Some(k) => a.transpose() * x * b * k,
        None => DMatrix::from_element(n, n, f64::NAN),
    };
    (axa, correction)
}

/// `(R + BᵀXB)⁻¹BᵀXA`; `None` when `R + BᵀXB` is not positive definite.
fn gain(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    if b.ncols() == 0 {
        return Some(DMatrix::zeros(0, a.nrows()));
    }
    let s = symmetrize(&(r + b.transpose() * x * b));
    Some(s.cholesky()?.solve(&(b.transpose() * x * a)))
}

/// `‖AᵀXA − AᵀXB(R + BᵀXB)⁻¹BᵀXA + Q − X‖_F` relative to the sum of its terms' norms.
fn relative_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> f64 {
    let (axa, correction) = terms(a, b, r, x);
    let res = &axa - &correction + q - x;
    let scale = axa.norm() + correction.norm() + q.norm() + x.norm();
    if scale > 0.0 {
        res.norm() / scale
    } else {
        res.norm()
    }
}

/// The stable deflating subspace of the symplectic pencil through a Cayley transform and
/// the matrix sign function.
fn initial_solution(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
    p: &Problem,
) -> Result<DMatrix<f64>, RiccatiError> {
    let n = a.nrows();
    let mut m = DMatrix::zeros(2 * n, 2 * n);
    m.view_mut((0, 0), (n, n)).copy_from(a);
    m.view_mut((n, 0), (n, n)).copy_from(&(-q));
    m.view_mut((n, n), (n, n)).fill_with_identity();
    let mut l = DMatrix::zeros(2 * n, 2 * n);
    l.view_mut((0, 0), (n, n)).fill_with_identity();
    l.view_mut((0, n), (n, n)).copy_from(&p.g);
    l.view_mut((n, n), (n, n)).copy_from(&a.transpose());
    // M x = λ L x  ⇒  (M + L)⁻¹(M − L) x = (λ − 1)/(λ + 1) x and (M − L)⁻¹(M + L) x =
    // (λ + 1)/(λ − 1) x: both send |λ| < 1 to the left half-plane. Invert the better
    // conditioned of M ± L (singular only for a pencil eigenvalue at λ = ∓1).
    let plus = &m + &l;
    let minus = &m - &l;
    let z = if reciprocal_condition(&plus) >= reciprocal_condition(&minus) {
        plus.lu().solve(&minus)
    } else {
        minus.lu().solve(&plus)
    }
    .ok_or(RiccatiError::NoStabilizingSolution)?;
    let w = matrix_sign(&z).map_err(|_| RiccatiError::NoStabilizingSolution)?;
    stable_graph(&w).ok_or(RiccatiError::NoStabilizingSolution)
}

fn reciprocal_condition(m: &DMatrix<f64>) -> f64 {
    let s = singular_values(m);
    let max = s.max();
    if max > 0.0 { s.min() / max } else { 0.0 }
}
