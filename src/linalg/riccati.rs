//! What the CARE and DARE solvers share: the error type, the checks of `(A, B, Q, R)`, the
//! PBH conditions for a stabilizing solution, the solution from a stable invariant subspace,
//! Newton refinement and the verification of the result.

use super::definite::{Definiteness, DefinitenessError, symmetric_definite};
use super::pbh::{RANK_TOL, structural_scale, weakest_mode};
use super::{first_non_finite, symmetric_eigen, symmetrize};
use nalgebra::{Complex, DMatrix};
use std::fmt;

/// Why a Riccati solve failed.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum RiccatiError {
    /// Matrix sizes do not fit together.
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// Expected (rows, columns).
        expected: (usize, usize),
        /// Found (rows, columns).
        found: (usize, usize),
    },
    /// `R` is not symmetric positive definite, or `Q` is not symmetric.
    BadWeight {
        /// Which weight.
        what: &'static str,
    },
    /// The Hamiltonian (or symplectic pencil) has eigenvalues on the stability boundary, or
    /// its stable subspace is not the graph of a matrix: there is no stabilizing solution.
    NoStabilizingSolution,
    /// The system has no states (`A` is 0×0): there is nothing to solve.
    Empty,
    /// An entry of an argument is NaN or infinite.
    NotFinite {
        /// Which argument (`"A"`, `"B"`, `"Q"` or `"R"`).
        what: &'static str,
        /// Row of the first offending entry (column-major scan).
        row: usize,
        /// Its column.
        col: usize,
        /// The entry.
        value: f64,
    },
    /// A mode of `A` that is not asymptotically stable (`Re λ ≥ 0`, or `|λ| ≥ 1` for the
    /// DARE) cannot be reached by `B`: `(A, B)` is not stabilizable, so no gain stabilizes
    /// the closed loop.
    NotStabilizable {
        /// Real part of the mode's eigenvalue.
        re: f64,
        /// Imaginary part.
        im: f64,
        /// Its PBH margin `σ_min([A − λI, B̂]) / ‖A‖` (see the solvers' docs).
        margin: f64,
    },
    /// A mode of `A` on the stability boundary (the imaginary axis, or the unit circle for
    /// the DARE) that the state weight does not see (`Q^½ v = 0`): the Hamiltonian has an
    /// eigenvalue on the boundary and there is no stabilizing solution.
    NotDetectable {
        /// Real part of the mode's eigenvalue.
        re: f64,
        /// Imaginary part.
        im: f64,
        /// Its PBH margin `σ_min([A − λI; Ĉ]) / ‖A‖`.
        margin: f64,
    },
    /// The computed solution failed its verification (the data is too ill-conditioned for
    /// the solution to be trusted).
    VerificationFailed {
        /// What was checked: `"relative residual"`, `"smallest eigenvalue of X / ‖X‖"`,
        /// `"closed-loop spectral abscissa"` or `"closed-loop spectral radius"`.
        what: &'static str,
        /// The value found.
        value: f64,
        /// The bound it had to meet.
        limit: f64,
    },
}

impl fmt::Display for RiccatiError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::DimensionMismatch {
                what,
                expected,
                found,
            } => write!(f, "{what} should be {expected:?}, found {found:?}"),
            Self::BadWeight { what } => {
                write!(f, "{what} must be symmetric (and positive definite for R)")
            }
            Self::NoStabilizingSolution => write!(
                f,
                "the Riccati equation has no stabilizing solution (a mode is not stabilizable or not detectable)"
            ),
            Self::Empty => write!(f, "the system has no states (A is 0×0)"),
            Self::NotFinite {
                what,
                row,
                col,
                value,
            } => write!(f, "{what}[({row}, {col})] = {value} is not finite"),
            Self::NotStabilizable { re, im, margin } => write!(
                f,
                "(A, B) is not stabilizable: the mode λ = {re} + {im}i is not reachable from B (PBH margin {margin:e})"
            ),
            Self::NotDetectable { re, im, margin } => write!(
                f,
                "the mode λ = {re} + {im}i on the stability boundary is not seen by Q (PBH margin {margin:e}): no stabilizing solution"
            ),
            Self::VerificationFailed { what, value, limit } => write!(
                f,
                "the Riccati solution failed verification: {what} = {value:e} (limit {limit:e})"
            ),
        }
    }
}

impl std::error::Error for RiccatiError {}

/// Relative residual a verified DARE solution meets (its terms' norms, rounding ~1e-15), and
/// the relative size of a negative eigenvalue of `X` that counts as rounding.
pub(crate) const RESIDUAL_TOL: f64 = 1e-10;

/// Safety factor of [`care_residual_limit`] over the rounding bound `(2n + 5) u` (what
/// rounding the exact solution to `f64` and evaluating its residual can reach).
const CARE_RESIDUAL_FACTOR: f64 = 4.0;

/// The componentwise relative residual a verified CARE solution of `n` states meets:
/// `4 (2n + 5) u` (`u = 2⁻⁵³`), about 9.3e-15 at `n = 8` and 2.0e-14 at `n = 20`.
///
/// Derivation (the residual `R(X) = AᵀX + XA − XGX + Q` against
/// `S = |Aᵀ||X| + |X||A| + |X||G||X| + |Q|`, see `care::relative_residual`): rounding the
/// exact solution, `X̂ = X + E` with `|E| ≤ u|X|`, leaves the exact residual
/// `A_clᵀE + EA_cl − EGE`, `|A_cl| ≤ |A| + |G||X|`, so at most `2u S`; evaluating it in
/// floating point adds at most `γ_2n S` for the products and `3u S` for the sums. Hence
/// `‖R‖_F ≤ (2n + 5) u ‖S‖_F` to first order, whatever the conditioning: a limit on this
/// ratio never refuses a solution as good as the exact one rounded, unlike a fixed limit
/// on the residual against the terms' norms, where cancellation in `AᵀX` or `XGX` can put
/// the rounded exact solution far above it. The factor 4 leaves room for the Newton
/// iterate, whose last Lyapunov solve is backward stable but not exactly the rounded
/// solution (over the crate's tests and 3000 random lightly damped plants its ratio stayed
/// below half the bound). What such a residual guarantees about `X` is the conditioning's
/// part: to first order `‖ΔX‖_F ≤ ‖R‖_F / sep(A_clᵀ, −A_cl)`.
pub(crate) fn care_residual_limit(n: usize) -> f64 {
    CARE_RESIDUAL_FACTOR * (2 * n + 5) as f64 * (f64::EPSILON / 2.0)
}

/// Which Riccati equation: where the stable region and its boundary lie.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Domain {
    /// CARE: stable means `Re λ < 0`.
    Continuous,
    /// DARE: stable means `|λ| < 1`.
    Discrete,
}

impl Domain {
    /// Not asymptotically stable, to rounding (`tol` relative to the eigenvalue scale).
    fn unstable(self, l: Complex<f64>, scale: f64) -> bool {
        match self {
            Self::Continuous => l.re >= -RANK_TOL * scale,
            Self::Discrete => l.norm() >= 1.0 - RANK_TOL * scale.max(1.0),
        }
    }

    /// On the stability boundary, to rounding.
    fn on_boundary(self, l: Complex<f64>, scale: f64) -> bool {
        match self {
            Self::Continuous => l.re.abs() <= RANK_TOL * scale,
            Self::Discrete => (l.norm() - 1.0).abs() <= RANK_TOL * scale.max(1.0),
        }
    }
}

/// The checked data of a Riccati problem.
pub(crate) struct Problem {
    /// `G = B R⁻¹ Bᵀ`.
    pub g: DMatrix<f64>,
    /// `B R^-½` (with `R = L Lᵀ`, `B L⁻ᵀ`).
    pub b_r: DMatrix<f64>,
    /// `Q^½` (symmetric; of the positive part of `Q` when `Q` is indefinite).
    pub q_half: DMatrix<f64>,
    /// Whether `Q ⪰ 0`, the usual LQR cost. An indefinite symmetric `Q` is accepted (the
    /// stabilizing solution is still well defined when the Hamiltonian has no eigenvalue on
    /// the boundary), but then neither the detectability test nor `X ⪰ 0` applies.
    pub q_psd: bool,
}

fn check_shape(
    what: &'static str,
    m: &DMatrix<f64>,
    expected: (usize, usize),
) -> Result<(), RiccatiError> {
    if m.shape() == expected {
        Ok(())
    } else {
        Err(RiccatiError::DimensionMismatch {
            what,
            expected,
            found: m.shape(),
        })
    }
}

/// Shapes, finiteness, `Q ⪰ 0`, `R ≻ 0`; then `G`, `B R^-½`, `Q^½`.
pub(crate) fn prepare(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<Problem, RiccatiError> {
    let n = a.nrows();
    let m = b.ncols();
    check_shape("A", a, (n, n))?;
    check_shape("B", b, (n, m))?;
    check_shape("Q", q, (n, n))?;
    check_shape("R", r, (m, m))?;
    if n == 0 {
        return Err(RiccatiError::Empty);
    }
    for (what, mat) in [("A", a), ("B", b), ("Q", q), ("R", r)] {
        if let Some((row, col, value)) = first_non_finite(mat) {
            return Err(RiccatiError::NotFinite {
                what,
                row,
                col,
                value,
            });
        }
    }
    // Q symmetric; its definiteness decides which checks apply (see `Problem::q_psd`).
    let q_psd = match symmetric_definite(q, Definiteness::Semidefinite) {
        Ok(_) => true,
        Err(DefinitenessError::NotDefinite { .. }) => false,
        Err(_) => return Err(RiccatiError::BadWeight { what: "Q" }),
    };
    let (g, b_r) = if m == 0 {
        (DMatrix::zeros(n, n), DMatrix::zeros(n, 0))
    } else {
        symmetric_definite(r, Definiteness::Positive)
            .map_err(|_| RiccatiError::BadWeight { what: "R" })?;
        let chol = symmetrize(r)
            .cholesky()
            .ok_or(RiccatiError::BadWeight { what: "R" })?;
        // B R^-½ = (L⁻¹ Bᵀ)ᵀ.
        let b_r = chol
            .l()
            .solve_lower_triangular(&b.transpose())
            .ok_or(RiccatiError::BadWeight { what: "R" })?
            .transpose();
        (symmetrize(&(&b_r * b_r.transpose())), b_r)
    };
    let (values, vectors) = symmetric_eigen(&symmetrize(q));
    let root = values.map(|l| l.max(0.0).sqrt());
    let q_half = symmetrize(&(&vectors * DMatrix::from_diagonal(&root) * vectors.transpose()));
    Ok(Problem {
        g,
        b_r,
        q_half,
        q_psd,
    })
}

/// The PBH conditions for a stabilizing solution: every mode that is not asymptotically
/// stable reachable from `B R^-½`, and no mode on the boundary unseen by `Q^½`.
/// `b_scale` is the size of `B R^-½` that counts as full authority (`None`: structural,
/// `‖B R^-½‖_F`).
pub(crate) fn check_modes(
    domain: Domain,
    a: &DMatrix<f64>,
    p: &Problem,
    b_scale: Option<f64>,
) -> Result<(), RiccatiError> {
    let scale = a.norm();
    let b_scale = b_scale.unwrap_or_else(|| structural_scale(&p.b_r));
    if let Some((l, margin)) = weakest_mode(a, &p.b_r, b_scale, |l| domain.unstable(l, scale))
        && margin <= RANK_TOL
    {
        return Err(RiccatiError::NotStabilizable {
            re: l.re,
            im: l.im,
            margin,
        });
    }
    if !p.q_psd {
        return Ok(());
    }
    let at = a.transpose();
    let c_scale = structural_scale(&p.q_half);
    if let Some((l, margin)) =
        weakest_mode(&at, &p.q_half, c_scale, |l| domain.on_boundary(l, scale))
        && margin <= RANK_TOL
    {
        return Err(RiccatiError::NotDetectable {
            re: l.re,
            im: l.im,
            margin,
        });
    }
    Ok(())
}

/// `X` with `[I; X]` spanning the `−1` eigenspace of the sign `w` (2n×2n) of a matrix whose
/// stable invariant subspace is the graph of the stabilizing solution:
/// `(W + I) [I; X] = 0`, solved in the least-squares sense as
/// `[W₁₂; W₂₂ + I] X = −[W₁₁ + I; W₂₁]`.
pub(crate) fn stable_graph(w: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = w.nrows() / 2;
    let ident = DMatrix::<f64>::identity(n, n);
    let mut lhs = DMatrix::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n))
        .copy_from(&w.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n))
        .copy_from(&(w.view((n, n), (n, n)) + &ident));
    let mut rhs = DMatrix::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&(-(w.view((0, 0), (n, n)) + &ident)));
    rhs.view_mut((n, 0), (n, n))
        .copy_from(&(-w.view((n, 0), (n, n))));
    // Scaled to unit size (the same factor on both sides leaves X unchanged), so that the
    // SVD cannot overflow and its rank cut-off is relative.
    let s = lhs.amax();
    if !(s.is_finite() && s > 0.0) {
        return None;
    }
    let x = (lhs / s).svd(true, true).solve(&(rhs / s), 1e-14).ok()?;
    x.iter().all(|v| v.is_finite()).then(|| symmetrize(&x))
}

/// Newton refinement from `x`: `step` maps an iterate to the next, `residual` gives the
/// relative residual; keeps the best iterate, stops when a step no longer improves it.
pub(crate) fn refine(
    mut x: DMatrix<f64>,
    residual: impl Fn(&DMatrix<f64>) -> f64,
    step: impl Fn(&DMatrix<f64>) -> Option<DMatrix<f64>>,
) -> (DMatrix<f64>, f64) {
    let mut best = residual(&x);
    for _ in 0..8 {
        if best <= 1e-15 {
            break;
        }
        let Some(next) = step(&x) else { break };
        let r = residual(&next);
        if r < best {
            best = r;
            x = next;
        } else {
            break;
        }
    }
    (x, best)
}

/// The checks of a solution common to both equations: the relative residual against
/// `limit` and, for `Q ⪰ 0`, `X ⪰ 0`.
pub(crate) fn verify_solution(
    x: &DMatrix<f64>,
    relative_residual: f64,
    limit: f64,
    p: &Problem,
) -> Result<(), RiccatiError> {
    if relative_residual.is_nan() || relative_residual > limit {
        return Err(RiccatiError::VerificationFailed {
            what: "relative residual",
            value: relative_residual,
            limit,
        });
    }
    if !p.q_psd {
        return Ok(());
    }
    let eig = symmetric_eigen(x).0;
    let size = eig.amax();
    let min = if size > 0.0 { eig.min() / size } else { 0.0 };
    let limit = -RESIDUAL_TOL;
    if min < limit {
        return Err(RiccatiError::VerificationFailed {
            what: "smallest eigenvalue of X / ‖X‖",
            value: min,
            limit,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A solution is accepted up to the residual tolerance, not beyond it, and never with
    /// a NaN residual.
    #[test]
    fn verification_holds_the_residual_to_its_tolerance() {
        let one = DMatrix::from_element(1, 1, 1.0);
        let p = Problem {
            g: one.clone(),
            b_r: one.clone(),
            q_half: one.clone(),
            q_psd: false,
        };
        assert!(verify_solution(&one, RESIDUAL_TOL, RESIDUAL_TOL, &p).is_ok());
        for r in [2.0 * RESIDUAL_TOL, 1.0, f64::INFINITY, f64::NAN] {
            assert!(
                matches!(
                    verify_solution(&one, r, RESIDUAL_TOL, &p),
                    Err(RiccatiError::VerificationFailed { .. })
                ),
                "residual {r}"
            );
        }
    }

    /// With `Q ⪰ 0`, `X` must be positive semidefinite to `1e-10` of its size (its
    /// largest eigenvalue magnitude); without, its sign is not looked at.
    #[test]
    fn verification_holds_x_semidefinite_relative_to_its_size() {
        let diag =
            |a: f64, b: f64| DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![a, b]));
        let problem = |q_psd| Problem {
            g: DMatrix::identity(2, 2),
            b_r: DMatrix::identity(2, 2),
            q_half: DMatrix::identity(2, 2),
            q_psd,
        };
        let (psd, any) = (problem(true), problem(false));
        for x in [
            diag(1.0, 0.0),
            diag(0.0, 0.0),
            diag(1.0, -RESIDUAL_TOL),
            diag(1e12, -1.0),
        ] {
            assert!(verify_solution(&x, 0.0, RESIDUAL_TOL, &psd).is_ok(), "{x}");
        }
        for x in [diag(1.0, -0.5), diag(4.0, -4e-9), diag(1e12, -1e3)] {
            assert!(
                matches!(
                    verify_solution(&x, 0.0, RESIDUAL_TOL, &psd),
                    Err(RiccatiError::VerificationFailed {
                        what: "smallest eigenvalue of X / ‖X‖",
                        ..
                    })
                ),
                "{x}"
            );
            assert!(verify_solution(&x, 0.0, RESIDUAL_TOL, &any).is_ok(), "{x}");
        }
    }
}
