//! Popov–Belevitch–Hautus (PBH) rank tests: how well each mode of `A` in a region of the
//! complex plane is reached by `B` (stabilizability) or seen by `C` (detectability, the dual
//! test on `(Aᵀ, Cᵀ)`).

use super::eigenvalues;
use nalgebra::{Complex, DMatrix};

/// Relative PBH margin below which a mode counts as unreachable (or unseen): rounding in the
/// eigenvalues and the SVD stays orders of magnitude below it, a physical coupling far above.
pub(crate) const RANK_TOL: f64 = 1e-10;

/// The mode `λ` of `a` with `in_region(λ)` that `b` reaches least, and its margin
/// `σ_min([A − λI, B̂]) / s` with `s = ‖A‖_F` (1 if `A = 0`) and `B̂ = B · s / b_scale`: the
/// margin is relative, and `b_scale` says what size of `B` counts as full authority (pass
/// `‖B‖_F` for a purely structural test, or a physical scale when `B` can vanish to
/// rounding at a singular configuration). `None` when no mode lies in the region.
pub(crate) fn weakest_mode(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    b_scale: f64,
    in_region: impl Fn(Complex<f64>) -> bool,
) -> Option<(Complex<f64>, f64)> {
    let n = a.nrows();
    let m = b.ncols();
    // Work on A / max|aᵢⱼ| so that no norm, eigenvalue or SVD can overflow; the margin is
    // relative, so the scale cancels: [A − λI, B̂] / a_max = [A_u − λ_u I, B s_u / b_scale].
    let a_max = a.amax();
    let a_max = if a_max > 0.0 { a_max } else { 1.0 };
    let a_u = a / a_max;
    let s_u = if a.amax() > 0.0 { a_u.norm() } else { 1.0 };
    let b_u = if b_scale > 0.0 && b_scale.is_finite() {
        b * (s_u / b_scale)
    } else {
        DMatrix::zeros(n, m)
    };
    let mut worst: Option<(Complex<f64>, f64)> = None;
    for lambda_u in eigenvalues(&a_u) {
        if !in_region(lambda_u * a_max) {
            continue;
        }
        let pbh = DMatrix::<Complex<f64>>::from_fn(n, n + m, |i, j| {
            if j < n {
                let d = if i == j {
                    lambda_u
                } else {
                    Complex::new(0.0, 0.0)
                };
                Complex::new(a_u[(i, j)], 0.0) - d
            } else {
                Complex::new(b_u[(i, j - n)], 0.0)
            }
        });
        // The B columns can still be large (a weak A against a strong B): scale once more.
        let unit = pbh.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let margin = if unit.is_finite() && unit > 0.0 {
            (pbh / Complex::new(unit, 0.0)).singular_values().min() * unit / s_u
        } else if unit == 0.0 {
            0.0
        } else {
            f64::NAN
        };
        if worst.is_none_or(|(_, w)| margin < w) {
            worst = Some((lambda_u * a_max, margin));
        }
    }
    worst
}

/// `‖B‖_F`, the scale of a structural PBH test (computed on `B / max|bᵢⱼ|`, so finite
/// whenever `B` is, short of `f64::MAX`-sized entries).
pub(crate) fn structural_scale(b: &DMatrix<f64>) -> f64 {
    let b_max = b.amax();
    if b_max > 0.0 {
        (b / b_max).norm() * b_max
    } else {
        0.0
    }
}
