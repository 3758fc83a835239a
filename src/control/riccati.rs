//! The continuous algebraic Riccati equation `AᵀX + XA − XBR⁻¹BᵀX + Q = 0` for small dense
//! systems, and the LQR gain `K = R⁻¹BᵀX`.
//!
//! Method: the matrix sign function of the Hamiltonian `Z = [A −BR⁻¹Bᵀ; −Q −Aᵀ]` by the
//! scaled Newton iteration `Z ← (Z/c + c Z⁻¹)/2`, `c = |det Z|^(1/2n)` (Roberts 1971, Byers
//! 1987); then `X` from the least-squares system `[W₁₂; W₂₂ + I] X = −[W₁₁ + I; W₂₁]`, and
//! Newton–Kleinman refinement steps (each a Lyapunov equation, solved through its Kronecker
//! form) that restore full accuracy. It needs no eigenvalue ordering and works whenever the
//! CARE has a stabilizing solution ((A, B) stabilizable, (Q^½, A) detectable). Sizes are
//! those of a fast subsystem (2P ≤ 12), so dense O(n⁶) Kronecker solves are cheap.

use nalgebra::DMatrix;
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
    /// The Hamiltonian has eigenvalues on the imaginary axis (no stabilizing solution:
    /// an uncontrollable or undetectable mode on the axis).
    NoStabilizingSolution,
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
        }
    }
}

impl std::error::Error for RiccatiError {}

/// Solve the CARE; returns the stabilizing solution `X` (symmetric positive semidefinite).
pub fn care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, RiccatiError> {
    let n = a.nrows();
    let m = b.ncols();
    check("A", a, (n, n))?;
    check("B", b, (n, m))?;
    check("Q", q, (n, n))?;
    check("R", r, (m, m))?;
    if !is_symmetric(q) {
        return Err(RiccatiError::BadWeight { what: "Q" });
    }
    let r_chol = if is_symmetric(r) {
        r.clone().cholesky()
    } else {
        None
    }
    .ok_or(RiccatiError::BadWeight { what: "R" })?;
    let g = b * r_chol.solve(&b.transpose());

    let mut z = DMatrix::zeros(2 * n, 2 * n);
    z.view_mut((0, 0), (n, n)).copy_from(a);
    z.view_mut((0, n), (n, n)).copy_from(&(-&g));
    z.view_mut((n, 0), (n, n)).copy_from(&(-q));
    z.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    let w = matrix_sign(z).ok_or(RiccatiError::NoStabilizingSolution)?;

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
    let x = lhs
        .svd(true, true)
        .solve(&rhs, 1e-14)
        .map_err(|_| RiccatiError::NoStabilizingSolution)?;
    let mut x = symmetrize(&x);

    // Newton–Kleinman refinement: (A − G X)ᵀ X⁺ + X⁺ (A − G X) = −(Q + X G X).
    for _ in 0..3 {
        let acl = a - &g * &x;
        let rhs = -(q + &x * &g * &x);
        match lyapunov(&acl, &rhs) {
            Some(next) => x = symmetrize(&next),
            None => break,
        }
    }
    if x.iter().all(|v| v.is_finite()) {
        Ok(x)
    } else {
        Err(RiccatiError::NoStabilizingSolution)
    }
}

/// The LQR gain `K = R⁻¹ Bᵀ X` with `X` from [`care`]; `u = −K x` minimizes
/// `∫ xᵀQx + uᵀRu dt`.
pub fn lqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), RiccatiError> {
    let x = care(a, b, q, r)?;
    let k = r
        .clone()
        .cholesky()
        .ok_or(RiccatiError::BadWeight { what: "R" })?
        .solve(&(b.transpose() * &x));
    Ok((k, x))
}

/// The Riccati residual `AᵀX + XA − XBR⁻¹BᵀX + Q`.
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

fn check(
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

fn is_symmetric(m: &DMatrix<f64>) -> bool {
    m.iter().all(|v| v.is_finite())
        && (m - m.transpose()).amax() <= 1e-12 * m.amax().max(f64::MIN_POSITIVE)
}

fn symmetrize(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

/// The matrix sign function by the determinant-scaled Newton iteration; `None` when an
/// iterate is singular (eigenvalues on the imaginary axis) or it fails to converge.
fn matrix_sign(mut z: DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = z.nrows() as f64;
    let mut change = f64::INFINITY;
    for _ in 0..100 {
        let lu = z.clone().lu();
        let det = lu.determinant();
        let inv = lu.try_inverse()?;
        let c = if det.is_finite() && det != 0.0 {
            det.abs().powf(1.0 / n)
        } else {
            1.0
        };
        let next = (&z / c + inv * c) * 0.5;
        change = (&next - &z).norm() / next.norm().max(f64::MIN_POSITIVE);
        z = next;
        if change < 1e-12 {
            return Some(z);
        }
    }
    // Quadratic convergence ends well before 100 iterations unless an eigenvalue sits on
    // (or extremely near) the imaginary axis; a rounding-level stall is refined afterwards.
    (change < 1e-6).then_some(z)
}

/// Solve `Aᵀ X + X A = C` through the Kronecker form `(I ⊗ Aᵀ + Aᵀ ⊗ I) vec X = vec C`.
fn lyapunov(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let at = a.transpose();
    let ident = DMatrix::<f64>::identity(n, n);
    let k = ident.kronecker(&at) + at.kronecker(&ident);
    let vec_c = DMatrix::from_column_slice(n * n, 1, c.as_slice());
    let v = k.lu().solve(&vec_c)?;
    Some(DMatrix::from_column_slice(n, n, v.as_slice()))
}
