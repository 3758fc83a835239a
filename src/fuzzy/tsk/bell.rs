//! The bells of a system packed for the batched evaluation (eq. 27, every input's
//! functions at once).

use super::Input;
use crate::fuzzy::MembershipFn;
use crate::fuzzy::membership::{integer_bell_power, small_integer};
use crate::fuzzy::power::{pairwise, pow_abs_grid_flagged};
use wide::f64x2;

/// Every bell's parameters as the batched evaluation uses them, input by input, and
/// whether some slope is not a small integer (then the powers go through
/// the table-driven power).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct BellGrid<const I: usize, const M: usize> {
    c: [[f64; M]; I],
    /// `1/a`: the arguments are a product, not a division, per bell.
    inv_a: [[f64; M]; I],
    two_b: [[f64; M]; I],
    /// `2b − 1`: the power computed, `|t|^(2b−1)`, gives both `|t|^(2b)` (one product
    /// more) and the slope without a division.
    two_b_m1: [[f64; M]; I],
    /// `−2b/a`, the slope's factor.
    slope_scale: [[f64; M]; I],
    fractional: bool,
}

impl<const I: usize, const M: usize> BellGrid<I, M> {
    /// The bells' arguments `(x − c)/a`, as `(x − c)·(1/a)`.
    #[inline]
    pub(super) fn arguments(&self, x: &[f64; I]) -> [[f64; M]; I] {
        std::array::from_fn(|i| std::array::from_fn(|m| (x[i] - self.c[i][m]) * self.inv_a[i][m]))
    }

    /// `μ = 1/(1 + p)` at the arguments `t`, `p = |t|^(2b)` by
    /// the table-driven power for fractional slopes, by repeated
    /// multiplication for small integers.
    #[inline(always)]
    pub(super) fn grades(&self, t: &[[f64; M]; I]) -> [[f64; M]; I] {
        let grade = |p: [[f64; M]; I]| -> [[f64; M]; I] {
            std::array::from_fn(|i| std::array::from_fn(|m| 1.0 / (1.0 + p[i][m])))
        };
        if self.fractional {
            grade(pow_abs_grid_flagged(t, &self.two_b).0)
        } else {
            grade(std::array::from_fn(|i| {
                std::array::from_fn(|m| integer_bell_power(t[i][m], 0.5 * self.two_b[i][m]))
            }))
        }
    }

    /// `μ` and `dμ/dx` from `q = |t|^(2b−1)` (by the table-driven power
    /// for fractional slopes, by repeated multiplication for small integers), which gives
    /// both `p = q |t|` and `dμ/dx = −(2b/a) μ² q sign t` without a division but `μ`'s;
    /// `μ` agrees with [`grades`](Self::grades) to rounding.
    #[inline(always)]
    pub(super) fn grades_and_slopes(&self, t: &[[f64; M]; I]) -> ([[f64; M]; I], [[f64; M]; I]) {
        let q = if self.fractional {
            let (q, slow) = pow_abs_grid_flagged(t, &self.two_b_m1);
            if slow {
                // Only the powers' slow path can give an infinite `q` (a zero or
                // subnormal `t` with `b < 1/2`), where `p` is tiny but `q |t|` is not.
                return self.grades_and_slopes_from(t, &q, &pow_abs_grid_flagged(t, &self.two_b).0);
            }
            q
        } else {
            std::array::from_fn(|i| {
                std::array::from_fn(|m| t[i][m].abs().powi(self.two_b_m1[i][m] as i32))
            })
        };
        let p = std::array::from_fn(|i| std::array::from_fn(|m| q[i][m] * t[i][m].abs()));
        self.grades_and_slopes_from(t, &q, &p)
    }

    /// The pass of [`grades_and_slopes`](Self::grades_and_slopes) over the bells: the
    /// slope is 0 at the centre and where `p` overflowed (`μ = 0`), selected rather than
    /// branched on, so that the bells go through packed instructions together.
    #[inline(always)]
    fn grades_and_slopes_from(
        &self,
        t: &[[f64; M]; I],
        q: &[[f64; M]; I],
        p: &[[f64; M]; I],
    ) -> ([[f64; M]; I], [[f64; M]; I]) {
        let (mut mu, mut slope) = ([[0.0; M]; I], [[0.0; M]; I]);
        let inputs = [t, q, p, &self.slope_scale].map(|a| a.as_flattened());
        let outs = [mu.as_flattened_mut(), slope.as_flattened_mut()];
        let sign = f64x2::splat(-0.0);
        // A pad of t = 0 is a bell at its centre: harmless.
        pairwise(inputs, [0.0; 4], outs, |[t, q, p, scale]| {
            let [t, q, p, scale] = [t, q, p, scale].map(f64x2::new);
            let u = f64x2::ONE / (f64x2::ONE + p);
            // −(2b/a) μ² q sign t: `q` takes `t`'s sign by its sign bit.
            let s = scale * (u * u) * ((q & !sign) | (t & sign));
            let keep = t.simd_ne(f64x2::ZERO) & p.is_finite();
            [u.to_array(), keep.select(s, f64x2::ZERO).to_array()]
        });
        (mu, slope)
    }

    /// `None` unless every function is a bell.
    pub(super) fn of(inputs: &[Input<M>; I]) -> Option<Self> {
        let mut g = Self {
            c: [[0.0; M]; I],
            inv_a: [[0.0; M]; I],
            two_b: [[0.0; M]; I],
            two_b_m1: [[0.0; M]; I],
            slope_scale: [[0.0; M]; I],
            fractional: false,
        };
        for (i, input) in inputs.iter().enumerate() {
            for (m, mf) in input.mfs.iter().enumerate() {
                let MembershipFn::Bell { a, b, c } = *mf else {
                    return None;
                };
                (g.c[i][m], g.inv_a[i][m], g.slope_scale[i][m]) = (c, 1.0 / a, -2.0 * b / a);
                (g.two_b[i][m], g.two_b_m1[i][m]) = (2.0 * b, 2.0 * b - 1.0);
                g.fractional |= !small_integer(b);
            }
        }
        Some(g)
    }
}
