//! The pieces of a TSK rule base shared by its evaluators and its training: the linear
//! consequent, the weighted sums of an output, and the dominant rule where none fires.

/// A linear consequent `f(x) = Σ pᵢ xᵢ + r` (MATLAB `linear [p₁ … p_I r]`; a `constant`
/// output is the case `p = 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linear<const I: usize> {
    /// Input coefficients `p`.
    pub coeffs: [f64; I],
    /// Constant term `r`.
    pub constant: f64,
}

impl<const I: usize> Linear<I> {
    /// The zero consequent.
    pub const ZERO: Self = Self {
        coeffs: [0.0; I],
        constant: 0.0,
    };

    /// `f(x)`.
    #[inline]
    #[must_use]
    pub fn eval(&self, x: &[f64; I]) -> f64 {
        let mut f = self.constant;
        for i in 0..I {
            f += self.coeffs[i] * x[i];
        }
        f
    }
}

/// The consequent of the first candidate `(ln w, consequent)` with the largest `ln w`, `None`
/// when every one is `−∞` (or NaN).
pub(crate) fn dominant(candidates: impl Iterator<Item = (f64, usize)>) -> Option<usize> {
    let mut best = (f64::NEG_INFINITY, None);
    for (lw, k) in candidates {
        if lw > best.0 {
            best = (lw, Some(k));
        }
    }
    best.1
}

/// The weighted sums of a TSK output and their gradients: `Σ w`, `Σ w f`, `∂(Σ w)/∂x`,
/// `∂(Σ w f)/∂x`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Sums<const I: usize> {
    pub(crate) sw: f64,
    pub(crate) swf: f64,
    pub(crate) dsw: [f64; I],
    pub(crate) dswf: [f64; I],
}

impl<const I: usize> Default for Sums<I> {
    fn default() -> Self {
        Self {
            sw: 0.0,
            swf: 0.0,
            dsw: [0.0; I],
            dswf: [0.0; I],
        }
    }
}
