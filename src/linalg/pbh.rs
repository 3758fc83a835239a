//! Popov–Belevitch–Hautus (PBH) rank tests: how well each mode of `A` in a region of the
//! complex plane is reached by `B` (stabilizability) or seen by `C` (detectability, the dual
//! test on `(Aᵀ, Cᵀ)`).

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
    let norm_a = a.norm();
    let s = if norm_a > 0.0 { norm_a } else { 1.0 };
    let b_factor = if b_scale > 0.0 && b_scale.is_finite() {
        s / b_scale
    } else {
        0.0
    };
    let mut worst: Option<(Complex<f64>, f64)> = None;
    for lambda in a.complex_eigenvalues().iter().copied() {
        if !in_region(lambda) {
            continue;
        }
        let pbh = DMatrix::<Complex<f64>>::from_fn(n, n + m, |i, j| {
            if j < n {
                let d = if i == j {
                    lambda
                } else {
                    Complex::new(0.0, 0.0)
                };
                Complex::new(a[(i, j)], 0.0) - d
            } else {
                Complex::new(b[(i, j - n)] * b_factor, 0.0)
            }
        });
        let margin = pbh.singular_values().min() / s;
        if worst.is_none_or(|(_, w)| margin < w) {
            worst = Some((lambda, margin));
        }
    }
    worst
}

/// `‖B‖_F`, the scale of a structural PBH test.
pub(crate) fn structural_scale(b: &DMatrix<f64>) -> f64 {
    b.norm()
}
