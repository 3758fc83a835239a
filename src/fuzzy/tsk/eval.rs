//! Evaluation of a TSK system: membership degrees, firing strengths, the weighted
//! average and its gradient, and the fallback where no rule fires.

use super::{Rule, Tsk};
use crate::fuzzy::FuzzyError;
use crate::fuzzy::rule::{Sums, dominant};

impl<const I: usize, const M: usize> Tsk<I, M> {
    /// Membership degrees of every function at `x`. When every function is a bell and some
    /// slope is not a small integer, the powers are computed together by a table-driven
    /// power, two at a time in packed instructions.
    #[inline]
    #[must_use]
    pub fn memberships(&self, x: &[f64; I]) -> [[f64; M]; I] {
        let Some(g) = &self.compiled.bells else {
            return self.plain_memberships(x);
        };
        g.grades(&g.arguments(x))
    }

    /// Each membership function evaluated on its own ([`MembershipFn::eval`]).
    fn plain_memberships(&self, x: &[f64; I]) -> [[f64; M]; I] {
        std::array::from_fn(|i| std::array::from_fn(|m| self.def.inputs[i].mfs[m].eval(x[i])))
    }

    /// The membership degrees at `x` and their derivatives `dμ/dx`
    /// ([`MembershipFn::slope`](crate::fuzzy::MembershipFn::slope)); bells are computed in one batch as in
    /// [`memberships`](Self::memberships), through `|t|^(2b−1)`, which gives the slope
    /// without a division (the degrees agree with `memberships` to rounding).
    #[inline]
    #[must_use]
    pub fn memberships_and_slopes(&self, x: &[f64; I]) -> ([[f64; M]; I], [[f64; M]; I]) {
        let Some(g) = &self.compiled.bells else {
            return self.plain_memberships_and_slopes(x);
        };
        g.grades_and_slopes(&g.arguments(x))
    }

    /// Each membership function's degree and slope on its own ([`MembershipFn::slope`](crate::fuzzy::MembershipFn::slope)).
    fn plain_memberships_and_slopes(&self, x: &[f64; I]) -> ([[f64; M]; I], [[f64; M]; I]) {
        let both: [[(f64, f64); M]; I] =
            std::array::from_fn(|i| std::array::from_fn(|m| self.def.inputs[i].mfs[m].slope(x[i])));
        (
            both.map(|row| row.map(|v| v.0)),
            both.map(|row| row.map(|v| v.1)),
        )
    }

    /// The firing strength of rule `r` from precomputed memberships.
    #[inline]
    #[must_use]
    pub fn firing(&self, rule: &Rule<I>, mu: &[[f64; M]; I]) -> f64 {
        let mut w = rule.weight;
        for i in 0..I {
            if let Some(m) = rule.antecedent[i] {
                w *= mu[i][m];
            }
        }
        w
    }

    /// The system output at `x`: NaN when some input is NaN or infinite (see [`Tsk`]).
    #[inline]
    #[must_use]
    pub fn eval(&self, x: &[f64; I]) -> f64 {
        self.eval_from(x, &self.memberships(x))
    }

    /// The system output at `x`, always finite: [`FuzzyError::NonFiniteInput`] names the
    /// first input that is NaN or infinite, [`FuzzyError::OutputOverflow`] reports a
    /// consequent that overflowed.
    ///
    /// ```
    /// use basedamp::fuzzy::{FuzzyError, Tsk};
    /// let fis = Tsk::<2, 3>::grid([[-1.0, 1.0], [-1.0, 1.0]]).unwrap();
    /// assert_eq!(fis.checked_eval(&[0.2, 0.1]), Ok(fis.eval(&[0.2, 0.1])));
    /// assert!(matches!(
    ///     fis.checked_eval(&[0.2, f64::INFINITY]),
    ///     Err(FuzzyError::NonFiniteInput { input: 2, .. })
    /// ));
    /// ```
    pub fn checked_eval(&self, x: &[f64; I]) -> Result<f64, FuzzyError> {
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(FuzzyError::NonFiniteInput {
                input: i + 1,
                value: x[i],
            });
        }
        let y = self.eval(x);
        if y.is_finite() {
            Ok(y)
        } else {
            Err(FuzzyError::OutputOverflow { value: y })
        }
    }

    /// The output at `x` and its gradient `∂y/∂x`, from
    /// [`memberships_and_slopes`](Self::memberships_and_slopes); where every firing
    /// strength is zero, the gradient of the fallback consequent. The output agrees with
    /// [`eval`](Self::eval) to rounding (its bell powers are formed as `|t|^(2b−1)·|t|`).
    /// NaN, value and gradient, when some input is NaN or infinite. Allocates nothing.
    ///
    /// ```
    /// use basedamp::fuzzy::Tsk;
    /// let mut fis = Tsk::<2, 5>::grid([[-1.0, 1.0], [-1.0, 1.0]]).unwrap();
    /// fis.update_consequents(|k, c| {
    ///     c.coeffs = [0.5, -0.2];
    ///     c.constant = k as f64 / 25.0;
    /// })
    /// .unwrap();
    /// let (x, h) = ([0.3, -0.4], 1e-6);
    /// let (y, g) = fis.eval_with_gradient(&x);
    /// let fd = (fis.eval(&[x[0] + h, x[1]]) - fis.eval(&[x[0] - h, x[1]])) / (2.0 * h);
    /// assert!((y - fis.eval(&x)).abs() < 1e-15 && (g[0] - fd).abs() < 1e-7);
    /// ```
    #[inline]
    #[must_use]
    pub fn eval_with_gradient(&self, x: &[f64; I]) -> (f64, [f64; I]) {
        let (mu, dmu) = self.memberships_and_slopes(x);
        let sums = match &self.compiled.grid {
            Some(grid) => grid.sums_with_gradient(x, &mu, &dmu),
            None => self.rule_sums_with_gradient(x, &mu, &dmu),
        };
        self.output_and_gradient(x, sums)
    }

    /// The output and gradient computed the plain way, as the definition reads: every
    /// membership function on its own ([`MembershipFn::slope`](crate::fuzzy::MembershipFn::slope)) and the weighted sums rule
    /// by rule, with the same zero-firing fallback. The reference the compiled evaluation
    /// ([`eval`](Self::eval), [`eval_with_gradient`](Self::eval_with_gradient)) is tested
    /// against; slower.
    #[must_use]
    pub fn eval_rule_by_rule(&self, x: &[f64; I]) -> (f64, [f64; I]) {
        let (mu, dmu) = self.plain_memberships_and_slopes(x);
        self.output_and_gradient(x, self.rule_sums_with_gradient(x, &mu, &dmu))
    }

    /// `y = Σ w f / Σ w` and its gradient from the sums, or the fallback.
    #[inline]
    fn output_and_gradient(&self, x: &[f64; I], sums: Sums<I>) -> (f64, [f64; I]) {
        let Sums { sw, swf, dsw, dswf } = sums;
        if sw > 0.0 && swf.is_finite() {
            let y = swf / sw;
            let inv = 1.0 / sw;
            (y, std::array::from_fn(|k| (dswf[k] - y * dsw[k]) * inv))
        } else {
            self.fallback(x)
        }
    }

    /// [`Sums`] rule by rule: `∂w/∂xₖ` is the rule's product with `μₖ` replaced by its slope.
    #[inline]
    fn rule_sums_with_gradient(
        &self,
        x: &[f64; I],
        mu: &[[f64; M]; I],
        dmu: &[[f64; M]; I],
    ) -> Sums<I> {
        let mut s = Sums::default();
        for rule in &self.def.rules {
            let w = self.firing(rule, mu);
            let c = &self.def.consequents[rule.consequent];
            let f = c.eval(x);
            s.sw += w;
            s.swf += w * f;
            for k in 0..I {
                let Some(mk) = rule.antecedent[k] else {
                    s.dswf[k] += w * c.coeffs[k];
                    continue;
                };
                let mut dw = rule.weight * dmu[k][mk];
                for i in (0..I).filter(|&i| i != k) {
                    if let Some(m) = rule.antecedent[i] {
                        dw *= mu[i][m];
                    }
                }
                s.dsw[k] += dw;
                s.dswf[k] += dw * f + w * c.coeffs[k];
            }
        }
        s
    }

    /// The output at `x` from its membership degrees.
    #[inline]
    fn eval_from(&self, x: &[f64; I], mu: &[[f64; M]; I]) -> f64 {
        let (sw, swf) = match &self.compiled.grid {
            Some(grid) => grid.sums(x, mu),
            None => self.rule_sums(x, mu),
        };
        if sw > 0.0 && swf.is_finite() {
            swf / sw
        } else {
            self.fallback(x).0
        }
    }

    /// `(Σ w_r, Σ w_r f_r(x))` rule by rule.
    #[inline]
    fn rule_sums(&self, x: &[f64; I], mu: &[[f64; M]; I]) -> (f64, f64) {
        let (mut sw, mut swf) = (0.0, 0.0);
        for rule in &self.def.rules {
            let w = self.firing(rule, mu);
            sw += w;
            swf += w * self.def.consequents[rule.consequent].eval(x);
        }
        (sw, swf)
    }

    /// The output where the weighted average is not usable, documented on [`Tsk`]: NaN for
    /// a non-finite input (every such input lands here: a bell or a bounded support gives
    /// it the degree 0 or NaN, and a consequent `p·x` with it is infinite or NaN), else the
    /// dominant rule's consequent or the output range's midpoint.
    /// The gradient is the chosen consequent's (0 at the midpoint, NaN with the NaN).
    fn fallback(&self, x: &[f64; I]) -> (f64, [f64; I]) {
        if !x.iter().all(|v| v.is_finite()) {
            return (f64::NAN, [f64::NAN; I]);
        }
        match self.dominant_rule(x) {
            Some(k) => (
                self.def.consequents[k].eval(x),
                self.def.consequents[k].coeffs,
            ),
            None => (self.output_midpoint(), [0.0; I]),
        }
    }

    /// The midpoint of the output range: the output where no rule fires even in log terms.
    fn output_midpoint(&self) -> f64 {
        0.5 * (self.def.output_range[0] + self.def.output_range[1])
    }

    /// The consequent of the rule whose firing strength is largest in log terms, `None`
    /// where every rule's is `−∞`.
    fn dominant_rule(&self, x: &[f64; I]) -> Option<usize> {
        dominant(self.def.rules.iter().map(|rule| {
            let mut lw = rule.weight.ln();
            for i in 0..I {
                if let Some(m) = rule.antecedent[i] {
                    lw += self.def.inputs[i].mfs[m].log_eval(x[i]);
                }
            }
            (lw, rule.consequent)
        }))
    }
}
