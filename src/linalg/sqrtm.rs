//! The principal square root of a small fixed-size matrix with real positive eigenvalues.

use nalgebra::SMatrix;

/// The principal square root of `a`, a matrix with real positive eigenvalues (such as the
/// fast stiffness `K^cl = M_bb⁻¹ K_b`, similar to the symmetric positive definite
/// `M_bb^-½ K_b M_bb^-½`). Allocates nothing.
///
/// `P = 1` takes the scalar root; `P = 2` the closed form `√A = (A + √det A · I) / √(tr A +
/// 2√det A)` (Cayley–Hamilton: both eigenvalues' roots are positive); larger `P` the
/// Denman–Beavers iteration, started from the trace-scaled matrix so that it converges in a
/// handful of iterations, stopped once an update no longer changes the iterate beyond
/// rounding. For a matrix outside that class the result is not a square root (it may be
/// NaN); callers pass matrices that are in it by construction.
#[must_use]
pub fn sqrtm_positive<const P: usize>(a: &SMatrix<f64, P, P>) -> SMatrix<f64, P, P> {
    if P == 1 {
        return a.map(f64::sqrt);
    }
    if P == 2 {
        let d = (a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)])
            .max(0.0)
            .sqrt();
        let t = (a.trace() + 2.0 * d).sqrt();
        return (a + SMatrix::<f64, P, P>::identity() * d) / t;
    }
    let scale = a.trace() / P as f64;
    let mut y = a / scale;
    let mut z = SMatrix::<f64, P, P>::identity();
    let mut last_change = f64::INFINITY;
    for _ in 0..20 {
        let (Some(y_inv), Some(z_inv)) = (y.try_inverse(), z.try_inverse()) else {
            break;
        };
        let y_next = (y + z_inv) * 0.5;
        z = (z + y_inv) * 0.5;
        let change = (y_next - y).amax();
        y = y_next;
        // Quadratic convergence: stop at rounding level, or when rounding stalls it.
        if change <= 1e-13 * y.amax() || change >= last_change {
            break;
        }
        last_change = change;
    }
    y * scale.sqrt()
}
