//! Eigenvalues of a small fixed-size symmetric matrix without allocating (nalgebra's
//! `SymmetricEigen` needs dimension bounds that a generic const size cannot state).

use nalgebra::{SMatrix, SVector};

/// The eigenvalues of the symmetric `a` (its lower triangle is read), in ascending order.
/// Allocates nothing.
///
/// `P ≤ 2` in closed form; larger `P` by the cyclic Jacobi method, which converges
/// quadratically and is accurate to rounding relative to `‖a‖` (sizes here are P ≤ 6, a few
/// sweeps). Non-finite entries give non-finite eigenvalues.
#[must_use]
pub fn symmetric_eigenvalues<const P: usize>(a: &SMatrix<f64, P, P>) -> SVector<f64, P> {
    let mut e = SVector::<f64, P>::zeros();
    if P == 1 {
        e[0] = a[(0, 0)];
        return e;
    }
    if P == 2 {
        let (p, q, r) = (a[(0, 0)], a[(1, 0)], a[(1, 1)]);
        let mean = 0.5 * (p + r);
        let radius = (0.5 * (p - r)).hypot(q);
        e[0] = mean - radius;
        e[1] = mean + radius;
        return e;
    }
    let mut m = SMatrix::<f64, P, P>::from_fn(|i, j| if i >= j { a[(i, j)] } else { a[(j, i)] });
    for _sweep in 0..30 {
        let mut off = 0.0;
        for j in 0..P {
            for i in j + 1..P {
                off += m[(i, j)] * m[(i, j)];
            }
        }
        // Off-diagonal mass at rounding level of the diagonal: converged.
        if off.is_nan() || off <= 1e-32 * m.norm_squared() {
            break;
        }
        for p in 0..P {
            for q in p + 1..P {
                let apq = m[(p, q)];
                if apq == 0.0 {
                    continue;
                }
                // The rotation that zeroes m[p, q] (Golub and Van Loan, Alg. 8.5.1).
                let tau = (m[(q, q)] - m[(p, p)]) / (2.0 * apq);
                let t = tau.signum() / (tau.abs() + (1.0 + tau * tau).sqrt());
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = t * c;
                for k in 0..P {
                    let (mkp, mkq) = (m[(k, p)], m[(k, q)]);
                    m[(k, p)] = c * mkp - s * mkq;
                    m[(k, q)] = s * mkp + c * mkq;
                }
                for k in 0..P {
                    let (mpk, mqk) = (m[(p, k)], m[(q, k)]);
                    m[(p, k)] = c * mpk - s * mqk;
                    m[(q, k)] = s * mpk + c * mqk;
                }
            }
        }
    }
    for i in 0..P {
        e[i] = m[(i, i)];
    }
    // Insertion sort: P is tiny and this allocates nothing.
    for i in 1..P {
        let mut j = i;
        while j > 0 && e[j - 1] > e[j] {
            e.swap_rows(j - 1, j);
            j -= 1;
        }
    }
    e
}
