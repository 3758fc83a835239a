//! The weighted sums of the canonical two-input grid (rule `i·M + j` has antecedent
//! `(i, j)`, consequent `i·M + j`, weight 1), separated and run on packed pairs.
//!
//! On the grid the firing strengths factor, `w_ij = μ₁ᵢ μ₂ⱼ`, so
//! `Σ w f = Σᵢ μ₁ᵢ (Σⱼ μ₂ⱼ fᵢⱼ)` and `Σ w = (Σ μ₁)(Σ μ₂)`. The inner sums run over the
//! first input's labels two at a time, in two-lane SIMD registers ([`wide::f64x2`]):
//! written lane by lane the compiler paired them the other way round, across `j`, with
//! a shuffle per load, which was slower (BENCHMARKS.md).

use super::rule::{Linear, Sums};
use wide::f64x2;

/// The consequents' coefficients laid out for [`sums`](Self::sums): for each label `j`
/// of the second input and each pair `k` of labels `(2k, 2k + 1)` of the first, the
/// `[r, p₁, p₂]` of rules `(2k, j)` and `(2k + 1, j)` lane by lane. For an odd `M` the
/// last pair's second lane is zero (a rule that never fires: its `μ₁` lane is zero too).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct GridConsequents<const M: usize> {
    cols: Vec<[[f64; 2]; 3]>,
}

impl<const M: usize> GridConsequents<M> {
    /// Pairs of first-input labels.
    const PAIRS: usize = M.div_ceil(2);

    /// The layout of `consequents`, `M × M` of them in rule order (`i·M + j`), of a
    /// two-input system.
    pub(crate) fn of<const I: usize>(consequents: &[Linear<I>]) -> Self {
        debug_assert!(I == 2 && consequents.len() == M * M);
        let mut cols = vec![[[0.0; 2]; 3]; M * Self::PAIRS];
        for (r, c) in consequents.iter().enumerate() {
            let (i, j) = (r / M, r % M);
            let col = &mut cols[j * Self::PAIRS + i / 2];
            let lane = i % 2;
            (col[0][lane], col[1][lane], col[2][lane]) = (c.constant, c.coeffs[0], c.coeffs[1]);
        }
        Self { cols }
    }

    /// The columns for `j = 0, …, M − 1`, a slice of known length (so that the loops below
    /// unroll without bounds checks).
    #[inline(always)]
    fn columns(&self) -> &[[[f64; 2]; 3]] {
        &self.cols[..M * Self::PAIRS]
    }

    /// `(Σ w, Σ w f)` at `x` from the memberships `mu`.
    #[inline]
    pub(crate) fn sums<const I: usize>(&self, x: &[f64; I], mu: &[[f64; M]; I]) -> (f64, f64) {
        let cols = self.columns();
        let (x1, x2) = (f64x2::splat(x[0]), f64x2::splat(x[1]));
        // a_k = Σⱼ μ₂ⱼ f_(k, j), two first-input labels per lane pair.
        let mut a = [f64x2::ZERO; M];
        for j in 0..M {
            let w = f64x2::splat(mu[1][j]);
            for k in 0..Self::PAIRS {
                let [r, p1, p2] = cols[j * Self::PAIRS + k].map(f64x2::new);
                a[k] += w * (r + p1 * x1 + p2 * x2);
            }
        }
        let mut swf = f64x2::ZERO;
        for k in 0..Self::PAIRS {
            swf += lane_pair(&mu[0], k) * a[k];
        }
        (total(&mu[0]) * total(&mu[1]), swf.reduce_add())
    }

    /// [`Sums`] at `x` from the memberships `mu` and their slopes `dmu`: besides `a_k`,
    /// `b_k = Σⱼ μ₂ⱼ' f_(k, j)` and `pₗ,k = Σⱼ μ₂ⱼ ∂f_(k, j)/∂xₗ`, so that
    /// `∂(Σ w f)/∂x₁ = Σ (μ₁' a + μ₁ p₁)` and `∂(Σ w f)/∂x₂ = Σ μ₁ (b + p₂)`.
    #[inline]
    pub(crate) fn sums_with_gradient<const I: usize>(
        &self,
        x: &[f64; I],
        mu: &[[f64; M]; I],
        dmu: &[[f64; M]; I],
    ) -> Sums<I> {
        let cols = self.columns();
        let (x1, x2) = (f64x2::splat(x[0]), f64x2::splat(x[1]));
        let [mut a, mut b, mut p1s, mut p2s] = [[f64x2::ZERO; M]; 4];
        for j in 0..M {
            let (w, dw) = (f64x2::splat(mu[1][j]), f64x2::splat(dmu[1][j]));
            for k in 0..Self::PAIRS {
                let [r, p1, p2] = cols[j * Self::PAIRS + k].map(f64x2::new);
                let f = r + p1 * x1 + p2 * x2;
                a[k] += w * f;
                b[k] += dw * f;
                p1s[k] += w * p1;
                p2s[k] += w * p2;
            }
        }
        let [mut swf, mut d1, mut d2] = [f64x2::ZERO; 3];
        for k in 0..Self::PAIRS {
            let (m, dm) = (lane_pair(&mu[0], k), lane_pair(&dmu[0], k));
            swf += m * a[k];
            d1 += dm * a[k] + m * p1s[k];
            d2 += m * (b[k] + p2s[k]);
        }
        let (s1, s2) = (total(&mu[0]), total(&mu[1]));
        let mut s = Sums {
            sw: s1 * s2,
            swf: swf.reduce_add(),
            ..Sums::default()
        };
        (s.dsw[0], s.dsw[1]) = (total(&dmu[0]) * s2, s1 * total(&dmu[1]));
        (s.dswf[0], s.dswf[1]) = (d1.reduce_add(), d2.reduce_add());
        s
    }
}

/// Labels `2k` and `2k + 1` of `row` as one pair, zero past the end.
#[inline(always)]
fn lane_pair<const M: usize>(row: &[f64; M], k: usize) -> f64x2 {
    f64x2::new([row[2 * k], if 2 * k + 1 < M { row[2 * k + 1] } else { 0.0 }])
}

/// `Σ row`, pairwise (short dependency chains).
#[inline(always)]
fn total<const M: usize>(row: &[f64; M]) -> f64 {
    let mut s = f64x2::ZERO;
    for k in 0..M.div_ceil(2) {
        s += lane_pair(row, k);
    }
    s.reduce_add()
}
