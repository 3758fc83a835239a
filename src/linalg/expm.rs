//! The matrix exponential and the zero-order-hold discretization built on it.

use super::{MatrixError, check_finite, check_square_finite};
use nalgebra::DMatrix;

/// Padé degrees and the 1-norm bounds up to which each is accurate to double precision
/// without scaling (Higham 2005, Table 2.3).
const DEGREES: [(usize, f64); 5] = [
    (3, 1.495585217958292e-2),
    (5, 2.539_398_330_063_23e-1),
    (7, 9.504178996162932e-1),
    (9, 2.097847961257068e0),
    (13, 5.371920351148152e0),
];

/// `e^A` by scaling and squaring with a diagonal Padé approximant (Higham 2005): the lowest
/// degree of 3, 5, 7, 9, 13 whose bound covers `‖A‖₁`, else degree 13 on `A / 2^s` and `s`
/// squarings.
///
/// Errors: `A` not square or not finite; [`MatrixError::Overflow`] when `e^A` exceeds the
/// range of `f64`.
pub fn expm(a: &DMatrix<f64>) -> Result<DMatrix<f64>, MatrixError> {
    check_square_finite("A", a)?;
    let n = a.nrows();
    let norm = a.column_iter().map(|c| c.abs().sum()).fold(0.0, f64::max);
    if !norm.is_finite() {
        // Beyond f64 already (the squaring count would be unbounded).
        return Err(MatrixError::Overflow { what: "expm" });
    }
    let (degree, squarings) = match DEGREES.iter().find(|(_, theta)| norm <= *theta) {
        Some(&(m, _)) => (m, 0),
        None => {
            let (m, theta) = DEGREES[DEGREES.len() - 1];
            (m, (norm / theta).log2().ceil().max(0.0) as i32)
        }
    };
    let scaled = a * 2f64.powi(-squarings);
    let c = pade_coefficients(degree);
    // U = A Σ_odd c_j A^(j−1), V = Σ_even c_j A^j, from the even powers.
    let a2 = &scaled * &scaled;
    let mut power = DMatrix::<f64>::identity(n, n);
    let mut u = DMatrix::<f64>::zeros(n, n);
    let mut v = DMatrix::<f64>::zeros(n, n);
    for k in 0..=degree / 2 {
        v += &power * c[2 * k];
        if 2 * k < degree {
            u += &power * c[2 * k + 1];
        }
        if k < degree / 2 {
            power = &power * &a2;
        }
    }
    let u = &scaled * u;
    let mut e = (&v - &u)
        .lu()
        .solve(&(&v + &u))
        .ok_or(MatrixError::Overflow { what: "expm" })?;
    for _ in 0..squarings {
        e = &e * &e;
    }
    if e.iter().all(|x| x.is_finite()) {
        Ok(e)
    } else {
        Err(MatrixError::Overflow { what: "expm" })
    }
}

/// The coefficients of the `[m/m]` Padé approximant of `eˣ`, numerator `Σ c_j x^j`:
/// `c_j = (2m − j)! m! / ((2m)! j! (m − j)!)`, by their ratio recurrence.
fn pade_coefficients(m: usize) -> Vec<f64> {
    let mut c = vec![1.0; m + 1];
    for j in 0..m {
        c[j + 1] = c[j] * (m - j) as f64 / (((2 * m - j) * (j + 1)) as f64);
    }
    c
}

/// The zero-order-hold discretization of `ẋ = A x + B u` over a sample time `t`:
/// `Φ = e^{At}`, `Γ = ∫₀ᵗ e^{As} ds B`, from one exponential of the augmented matrix
/// `[A B; 0 0] t` (Van Loan 1978), which needs no inverse of `A`. Returns `(Φ, Γ)`.
///
/// Errors: `A` not square, `B` with the wrong row count, non-finite entries or `t`, or
/// [`MatrixError::Overflow`].
pub fn zoh(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    t: f64,
) -> Result<(DMatrix<f64>, DMatrix<f64>), MatrixError> {
    check_square_finite("A", a)?;
    let n = a.nrows();
    let m = b.ncols();
    if b.nrows() != n {
        return Err(MatrixError::DimensionMismatch {
            what: "B",
            expected: (n, m),
            found: b.shape(),
        });
    }
    check_finite("B", b)?;
    if !t.is_finite() {
        return Err(MatrixError::NotFinite {
            what: "t",
            row: 0,
            col: 0,
            value: t,
        });
    }
    let mut aug = DMatrix::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * t));
    aug.view_mut((0, n), (n, m)).copy_from(&(b * t));
    let e = expm(&aug)?;
    Ok((
        e.view((0, 0), (n, n)).into_owned(),
        e.view((0, n), (n, m)).into_owned(),
    ))
}
