//! The consequents' linear least squares (step 1 of an epoch), and the memory it holds.

use super::dataset::Dataset;
use super::premise::premise_vector;
use super::progress::{Pass, Tick, maybe_tick};
use crate::fuzzy::{FuzzyError, Linear, Rule, Tsk};
use nalgebra::{DMatrix, DVector};

/// The bytes [`train`](super::train) holds at its peak to train `initial` on `rows` patterns, beyond the
/// data sets and `initial` itself: the consequents' least squares, as [`train`](super::train) builds it
/// for `p = rules · (I + 1)` parameters (a data set of up to `max(4096, 2 (p + 1))` rows
/// as one regressor of `rows · p` numbers, with its QR, `Q`, `Qᵀ` and the rank-deficient
/// fallback's SVD factors; a larger one block by block, the triangular factor `(p + 1)²`
/// and a block, with the QR's copy and the final SVD's factors), and the system's
/// working copies. An estimate from above of what the allocations add up to (the
/// allocator's own overhead aside); saturates at `u64::MAX`.
///
/// ```
/// use basedamp::fuzzy::Tsk;
/// use basedamp::fuzzy::anfis::training_bytes;
/// // 9 rules of 3 parameters on 1000 rows: well under a megabyte.
/// let sys = Tsk::<2, 3>::grid([[-1.0, 1.0], [-2.0, 2.0]]).unwrap();
/// assert!(training_bytes(&sys, 1000) < 1 << 20);
/// ```
#[must_use]
pub fn training_bytes<const I: usize, const M: usize>(initial: &Tsk<I, M>, rows: usize) -> u64 {
    let p = initial.consequents().len() as u128 * (I as u128 + 1);
    let n = rows as u128;
    let numbers = if rows <= dense_rows(p.try_into().unwrap_or(usize::MAX)) {
        // `A`, its QR (a copy), `Q` and `Qᵀ` while `Qᵀy` is formed, then `R`; or `A`, the
        // QR and `R` with the SVD's bidiagonal copy and its factors.
        (4 * n * p + 2 * p * p).max(3 * n * p + 2 * p * p + p * p)
    } else {
        let q = p + 1;
        let block = dense_rows(p.try_into().unwrap_or(usize::MAX)) as u128;
        // `[R | z]` over a block, its copy for the QR and the new `R`; at the end the
        // stack, `R`'s copy, and the SVD's copy and two factors.
        (2 * (q + block) * q + q * q).max((q + block) * q + 4 * q * q)
    };
    // The system, the best one so far and its replacement; the regressor row, the
    // gradient and the step.
    // A rule, its consequent, its label's `String` and the evaluator's layouts of it.
    let per_rule = size_of::<Rule<I>>() + 2 * size_of::<Linear<I>>() + 64;
    let labels: usize = initial.consequent_labels().iter().map(String::len).sum();
    let system = initial.rules().len() as u128 * per_rule as u128 + labels as u128;
    let vectors = (p + 2 * premise_vector(initial).len() as u128) * 8;
    let bytes = 8 * (numbers + 3 * p) + 3 * system + vectors;
    bytes.try_into().unwrap_or(u64::MAX)
}

/// Up to how many rows the consequents' least squares is one QR of the whole regressor
/// (as it always was for the data sets of the experiments); beyond, it goes block by block.
pub(super) fn dense_rows(n_params: usize) -> usize {
    4096.max(2 * (n_params + 1))
}

/// Row `x`'s regressor `[w̄_r x, w̄_r]` (normalized firing strengths times the inputs and
/// 1, at each rule's consequent) added into `row` (zero where no rule fires).
fn regressor_row<const I: usize, const M: usize>(sys: &Tsk<I, M>, x: &[f64; I], row: &mut [f64]) {
    let mu = sys.memberships(x);
    let sw: f64 = sys.rules().iter().map(|r| sys.firing(r, &mu)).sum();
    if sw <= 0.0 {
        return;
    }
    for rule in sys.rules() {
        let wn = sys.firing(rule, &mu) / sw;
        let base = rule.consequent * (I + 1);
        for i in 0..I {
            row[base + i] += wn * x[i];
        }
        row[base + I] += wn;
    }
}

/// Least-squares consequents for the current premise (a non-finite solution component,
/// which only a degenerate data set gives, is set to 0). Up to `dense` rows, one QR of the
/// whole regressor; beyond, the QR is updated block by block of `dense` rows, keeping only
/// the triangular factor of `[A | y]` (the same solution to rounding, in memory of the
/// parameter count squared rather than the data set's size).
pub(super) fn fit_consequents<const I: usize, const M: usize>(
    sys: &mut Tsk<I, M>,
    data: &Dataset<I>,
    dense: usize,
    tick: &mut Tick<'_>,
) -> Result<(), FuzzyError> {
    let cols = sys.consequents().len() * (I + 1);
    let total = data.len();
    let mut row = vec![0.0; cols];
    let theta = if total <= dense {
        let mut a = DMatrix::<f64>::zeros(total, cols);
        for (k, x) in data.inputs().iter().enumerate() {
            row.fill(0.0);
            regressor_row(sys, x, &mut row);
            for (j, v) in row.iter().enumerate() {
                a[(k, j)] = *v;
            }
            maybe_tick(tick, Pass::LeastSquares, k, total);
        }
        let y = DVector::from_column_slice(data.targets());
        least_squares(a, &y)?
    } else {
        // `[R | z]`, (cols + 1) rows, on top of the next block's `[A_b | y_b]`.
        let mut stack = DMatrix::<f64>::zeros(cols + 1 + dense, cols + 1);
        let mut filled = 0;
        let mut factored = false;
        let rows = data.inputs().iter().zip(data.targets()).enumerate();
        for (k, (x, y)) in rows {
            row.fill(0.0);
            regressor_row(sys, x, &mut row);
            let r = cols + 1 + filled;
            for (j, v) in row.iter().enumerate() {
                stack[(r, j)] = *v;
            }
            stack[(r, cols)] = *y;
            filled += 1;
            if filled == dense || k + 1 == total {
                let used = cols + 1 + filled;
                let top = if factored { 0 } else { cols + 1 };
                let part = stack.rows(top, used - top).clone_owned();
                let r = part.qr().r();
                stack.fill(0.0);
                let n = r.nrows();
                stack.view_mut((0, 0), (n, cols + 1)).copy_from(&r);
                (filled, factored) = (0, true);
            }
            maybe_tick(tick, Pass::LeastSquares, k, total);
        }
        let r = stack.view((0, 0), (cols, cols)).clone_owned();
        let z = stack.view((0, cols), (cols, 1)).clone_owned();
        triangular_least_squares(r, &z)?
    };
    sys.update_consequents(|c, cons| {
        let base = c * (I + 1);
        let value = |j: usize| {
            if theta[base + j].is_finite() {
                theta[base + j]
            } else {
                0.0
            }
        };
        cons.coeffs = std::array::from_fn(value);
        cons.constant = value(I);
    })
}

/// `argmin ‖A θ − y‖` by Householder QR, or a truncated SVD (minimum-norm solution) when
/// `A` is rank deficient.
fn least_squares(a: DMatrix<f64>, y: &DVector<f64>) -> Result<DVector<f64>, FuzzyError> {
    let qr = a.clone().qr();
    let r = qr.r();
    finite_factor(r.as_slice())?;
    let diag = r.diagonal().map(f64::abs);
    if diag.min() > 1e-10 * diag.max() {
        let qty = qr.q().transpose() * y;
        finite_factor(qty.as_slice())?;
        if let Some(theta) = r.solve_upper_triangular(&qty) {
            return Ok(theta);
        }
    }
    truncated_svd_solve(a, y)
}

/// `Ok` if the factors of the consequents' least squares are finite: the regressor is
/// bounded by the inputs, but its column norms overflow for data near `1e154` and beyond,
/// and a NaN would send the SVD below into an endless iteration.
fn finite_factor(factor: &[f64]) -> Result<(), FuzzyError> {
    if factor.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(FuzzyError::LeastSquares {
            reason: "it overflowed: inputs or targets too large (scale the data)",
        })
    }
}

/// The minimum-norm least-squares solution, singular values below `1e-12` of the largest
/// dropped; an error if the SVD does not converge.
fn truncated_svd_solve(a: DMatrix<f64>, y: &DVector<f64>) -> Result<DVector<f64>, FuzzyError> {
    let n = a.ncols();
    // Bounded: nalgebra's own default iterates until convergence.
    let max_iterations = 100 * (a.nrows() + n).max(1);
    let svd =
        a.try_svd(true, true, f64::EPSILON, max_iterations)
            .ok_or(FuzzyError::LeastSquares {
                reason: "its SVD did not converge",
            })?;
    let tol = 1e-12 * svd.singular_values.max();
    Ok(svd.solve(y, tol).unwrap_or_else(|_| DVector::zeros(n)))
}

/// `argmin ‖A θ − y‖` from the triangular factor `R` of `A = QR` and `z = Qᵀy`
/// (`‖Aθ − y‖² = ‖Rθ − z‖² + const`): back substitution, or the truncated SVD of `R`
/// (whose singular values are `A`'s) when it is rank deficient.
fn triangular_least_squares(r: DMatrix<f64>, z: &DMatrix<f64>) -> Result<DVector<f64>, FuzzyError> {
    finite_factor(r.as_slice())?;
    finite_factor(z.as_slice())?;
    let z = DVector::from_column_slice(z.as_slice());
    let diag = r.diagonal().map(f64::abs);
    if diag.min() > 1e-10 * diag.max()
        && let Some(theta) = r.solve_upper_triangular(&z)
    {
        return Ok(theta);
    }
    truncated_svd_solve(r, &z)
}
