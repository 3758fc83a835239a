//! First-order Takagi–Sugeno–Kang systems over `I` inputs with `M` membership functions per
//! input: product t-norm, weighted-average defuzzification, linear consequents.

use super::grid::GridConsequents;
use super::membership::{integer_bell_power, small_integer};
use super::power::{pairwise, pow_abs_grid_flagged};
use super::rule::{Linear, Sums, dominant};
use super::{FuzzyError, MembershipFn};
use wide::f64x2;

/// One rule: `IF x₁ is A₁ AND … THEN y = f_k(x)`, with antecedent indices resolved at
/// construction (`None` is MATLAB's 0, "don't care").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rule<const I: usize> {
    /// The membership function index per input.
    pub antecedent: [Option<usize>; I],
    /// The consequent index.
    pub consequent: usize,
    /// Rule weight in `(0, 1]`, multiplying the firing strength.
    pub weight: f64,
}

/// One input variable: a name, a range and `M` labelled membership functions.
#[derive(Debug, Clone, PartialEq)]
pub struct Input<const M: usize> {
    /// Variable name.
    pub name: String,
    /// Range `[min, max]` (informative; evaluation is not clipped to it).
    pub range: [f64; 2],
    /// Membership function labels, e.g. `LN SN ZE SP LP`.
    pub labels: [String; M],
    /// The membership functions.
    pub mfs: [MembershipFn; M],
}

/// A first-order TSK fuzzy system: a validated definition (inputs, rules, consequents)
/// and the evaluator compiled from it.
///
/// Evaluation ([`Tsk::eval`]) allocates nothing. When every firing strength is zero (an
/// input far outside the partition, where bells underflow or a triangle's support ends)
/// the output is the consequent of the rule whose firing strength is largest in log terms
/// (the limit the weighted average tends to), and where all are exactly zero in log terms
/// too, the midpoint of the output range (MATLAB's convention). It is finite for finite
/// inputs (unless a consequent `p·x + r` overflows), and always NaN when some input is NaN
/// or infinite (a failed sensor must
/// not read as a plausible command); [`Tsk::checked_eval`] returns an error instead.
///
/// ```
/// use basedamp::fuzzy::Tsk;
/// // The paper's layout: 2 inputs, 5 bells each (LN SN ZE SP LP), 25 rules.
/// let mut fis = Tsk::<2, 5>::grid([[-1.0, 1.0], [-2.0, 2.0]]).unwrap();
/// fis.update_consequents(|k, c| if k == 12 { c.constant = 3.0 }).unwrap(); // the ZE-ZE rule
/// let y = fis.eval(&[0.0, 0.0]);
/// assert!(y > 0.0 && y < 3.0);
/// assert!(fis.eval(&[f64::NAN, 0.0]).is_nan());
/// ```
///
/// A system of no inputs (`I = 0`) does not compile, whichever constructor builds it:
///
/// ```compile_fail
/// use basedamp::fuzzy::Tsk;
/// let fis = Tsk::<0, 5>::grid([]);
/// ```
///
/// ```compile_fail
/// use basedamp::fuzzy::Tsk;
/// let fis = Tsk::<0, 2>::from_fis("[System]\nNumInputs=0\n");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Tsk<const I: usize, const M: usize> {
    /// System name.
    pub name: String,
    def: Definition<I, M>,
    compiled: Compiled<I, M>,
}

/// What a [`Tsk`] is, checked by [`Tsk::new`]: everything but the evaluator's layouts.
#[derive(Debug, Clone, PartialEq)]
struct Definition<const I: usize, const M: usize> {
    inputs: [Input<M>; I],
    output_name: String,
    output_range: [f64; 2],
    consequent_labels: Vec<String>,
    consequents: Vec<Linear<I>>,
    rules: Vec<Rule<I>>,
}

/// The evaluator's layouts of a [`Definition`], built only by [`Compiled::of`] so that they
/// cannot drift from it.
#[derive(Debug, Clone, PartialEq)]
struct Compiled<const I: usize, const M: usize> {
    /// When the rules are the canonical full grid of two inputs (rule `i·M + j` has
    /// antecedent `(i, j)`, consequent `i·M + j`, weight 1), the consequents laid out for
    /// the separated weighted sums.
    grid: Option<GridConsequents<M>>,
    /// The bells' parameters laid out for the batched evaluation, when every function is a
    /// bell.
    bells: Option<BellGrid<I, M>>,
}

impl<const I: usize, const M: usize> Compiled<I, M> {
    fn of(def: &Definition<I, M>) -> Self {
        let is_grid = I == 2
            && def.rules.len() == M * M
            && def.consequents.len() == M * M
            && def.rules.iter().enumerate().all(|(r, rule)| {
                rule.weight == 1.0
                    && rule.consequent == r
                    && rule.antecedent[0] == Some(r / M)
                    && rule.antecedent[1] == Some(r % M)
            });
        Self {
            grid: is_grid.then(|| GridConsequents::of(&def.consequents)),
            bells: BellGrid::of(&def.inputs),
        }
    }
}

impl<const I: usize, const M: usize> Definition<I, M> {
    /// The checks documented on [`Tsk::new`].
    fn validate(&self) -> Result<(), FuzzyError> {
        for (i, input) in self.inputs.iter().enumerate() {
            for mf in &input.mfs {
                mf.validated()?;
            }
            check_range(&format!("input {}", i + 1), input.range)?;
        }
        check_range("output", self.output_range)?;
        if self.rules.is_empty() || self.consequents.is_empty() {
            return Err(FuzzyError::NoRules {
                rules: self.rules.len(),
                consequents: self.consequents.len(),
            });
        }
        if self.consequent_labels.len() != self.consequents.len() {
            return Err(FuzzyError::LabelCount {
                labels: self.consequent_labels.len(),
                consequents: self.consequents.len(),
            });
        }
        check_consequents(&self.consequents)?;
        for (r, rule) in self.rules.iter().enumerate() {
            for (i, m) in rule.antecedent.iter().enumerate() {
                if let Some(m) = *m
                    && m >= M
                {
                    return Err(FuzzyError::RuleAntecedent {
                        rule: r + 1,
                        input: i + 1,
                        function: m + 1,
                        available: M,
                    });
                }
            }
            if rule.consequent >= self.consequents.len() {
                return Err(FuzzyError::RuleConsequent {
                    rule: r + 1,
                    consequent: rule.consequent + 1,
                    available: self.consequents.len(),
                });
            }
            if !(rule.weight > 0.0 && rule.weight <= 1.0) {
                return Err(FuzzyError::RuleWeight {
                    rule: r + 1,
                    weight: rule.weight,
                });
            }
        }
        Ok(())
    }
}

/// A variable's range is finite with `min ≤ max`.
fn check_range(variable: &str, range: [f64; 2]) -> Result<(), FuzzyError> {
    if range[0].is_finite() && range[1].is_finite() && range[0] <= range[1] {
        Ok(())
    } else {
        Err(FuzzyError::InvalidRange {
            variable: variable.to_string(),
            range,
        })
    }
}

/// Every bell's parameters as the batched evaluation uses them, input by input, and
/// whether some slope is not a small integer (then the powers go through
/// the table-driven power).
#[derive(Debug, Clone, PartialEq)]
struct BellGrid<const I: usize, const M: usize> {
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
    fn arguments(&self, x: &[f64; I]) -> [[f64; M]; I] {
        std::array::from_fn(|i| std::array::from_fn(|m| (x[i] - self.c[i][m]) * self.inv_a[i][m]))
    }

    /// `μ = 1/(1 + p)` at the arguments `t`, `p = |t|^(2b)` by
    /// the table-driven power for fractional slopes, by repeated
    /// multiplication for small integers.
    #[inline(always)]
    fn grades(&self, t: &[[f64; M]; I]) -> [[f64; M]; I] {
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
    fn grades_and_slopes(&self, t: &[[f64; M]; I]) -> ([[f64; M]; I], [[f64; M]; I]) {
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
    fn of(inputs: &[Input<M>; I]) -> Option<Self> {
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

/// The five labels of the paper (section 4.1), used for `M = 5`.
pub const PAPER_LABELS: [&str; 5] = ["LN", "SN", "ZE", "SP", "LP"];

impl<const I: usize, const M: usize> Tsk<I, M> {
    /// Build and validate a system. Errors: an antecedent index `≥ M`, a consequent index out
    /// of range, a rule weight outside `(0, 1]` or non-finite, non-finite consequents, no
    /// rules, a range that is not finite with `min ≤ max`, or an invalid membership
    /// function.
    pub fn new(
        name: impl Into<String>,
        inputs: [Input<M>; I],
        output_name: impl Into<String>,
        output_range: [f64; 2],
        consequent_labels: Vec<String>,
        consequents: Vec<Linear<I>>,
        rules: Vec<Rule<I>>,
    ) -> Result<Self, FuzzyError> {
        let def = Definition {
            inputs,
            output_name: output_name.into(),
            output_range,
            consequent_labels,
            consequents,
            rules,
        };
        Self::from_definition(name.into(), def)
    }

    /// The one place a system is made: validate, then compile.
    fn from_definition(name: String, def: Definition<I, M>) -> Result<Self, FuzzyError> {
        // Every constructor comes here: a system of no inputs is refused at compile time
        // (its `.fis` file would say `NumInputs=0`, which no reader accepts).
        const { assert!(I > 0, "a Tsk needs at least one input (I > 0)") }
        def.validate()?;
        Ok(Self {
            name,
            compiled: Compiled::of(&def),
            def,
        })
    }

    /// Change the definition through `f`, keeping the system as it was when the result
    /// does not validate; the evaluator is rebuilt from the new definition.
    fn redefine(&mut self, f: impl FnOnce(&mut Definition<I, M>)) -> Result<(), FuzzyError> {
        let mut def = self.def.clone();
        f(&mut def);
        def.validate()?;
        self.compiled = Compiled::of(&def);
        self.def = def;
        Ok(())
    }

    /// MATLAB `genfis1`'s grid partition: per input `M` bells with centres evenly spaced over
    /// its range, `a = range / (2(M − 1))`, `b = 2`; one rule per combination (the last input
    /// varying fastest, as MATLAB orders them) with a zero consequent each. Errors for
    /// `M < 2` or an empty or non-finite range.
    pub fn grid(ranges: [[f64; 2]; I]) -> Result<Self, FuzzyError> {
        if M < 2 {
            return Err(FuzzyError::GridTooSmall { functions: M });
        }
        for (i, [lo, hi]) in ranges.iter().copied().enumerate() {
            if !(lo.is_finite() && hi.is_finite() && hi > lo) {
                return Err(FuzzyError::InvalidRange {
                    variable: format!("input {}", i + 1),
                    range: [lo, hi],
                });
            }
        }
        let mut inputs: [Input<M>; I] = std::array::from_fn(|i| {
            let [lo, hi] = ranges[i];
            let a = (hi - lo) / (2.0 * (M - 1) as f64);
            Input {
                name: format!("input{}", i + 1),
                range: [lo, hi],
                labels: std::array::from_fn(|m| {
                    if M == 5 {
                        PAPER_LABELS[m].to_string()
                    } else {
                        format!("in{}mf{}", i + 1, m + 1)
                    }
                }),
                mfs: std::array::from_fn(|m| MembershipFn::Bell {
                    a,
                    b: 2.0,
                    c: lo + (hi - lo) * m as f64 / (M - 1) as f64,
                }),
            }
        });
        for input in &mut inputs {
            for mf in &mut input.mfs {
                *mf = mf.validated()?;
            }
        }
        let n_rules = M.pow(I as u32);
        let rules = (0..n_rules)
            .map(|r| {
                let mut antecedent = [None; I];
                let mut rest = r;
                for i in (0..I).rev() {
                    antecedent[i] = Some(rest % M);
                    rest /= M;
                }
                Rule {
                    antecedent,
                    consequent: r,
                    weight: 1.0,
                }
            })
            .collect();
        let labels = (0..n_rules).map(|r| format!("out1mf{}", r + 1)).collect();
        Self::new(
            "anfis",
            inputs,
            "output",
            [0.0, 0.0],
            labels,
            vec![Linear::ZERO; n_rules],
            rules,
        )
    }

    /// The inputs.
    #[must_use]
    pub fn inputs(&self) -> &[Input<M>; I] {
        &self.def.inputs
    }

    /// The rules.
    #[must_use]
    pub fn rules(&self) -> &[Rule<I>] {
        &self.def.rules
    }

    /// The consequents.
    #[must_use]
    pub fn consequents(&self) -> &[Linear<I>] {
        &self.def.consequents
    }

    /// Change the consequents through `f(index, consequent)`. Errors, leaving the system
    /// as it was, if a changed consequent is not finite.
    ///
    /// ```
    /// use basedamp::fuzzy::Tsk;
    /// let mut fis = Tsk::<2, 5>::grid([[-1.0, 1.0], [-1.0, 1.0]]).unwrap();
    /// fis.update_consequents(|k, c| c.constant = k as f64).unwrap();
    /// assert_eq!(fis.consequents()[24].constant, 24.0);
    /// assert!(fis.update_consequents(|_, c| c.coeffs[0] = f64::NAN).is_err());
    /// assert_eq!(fis.consequents()[24].coeffs, [0.0, 0.0]);
    /// ```
    pub fn update_consequents(
        &mut self,
        mut f: impl FnMut(usize, &mut Linear<I>),
    ) -> Result<(), FuzzyError> {
        self.redefine(|def| {
            for (k, c) in def.consequents.iter_mut().enumerate() {
                f(k, c);
            }
        })
    }

    /// The consequent labels.
    #[must_use]
    pub fn consequent_labels(&self) -> &[String] {
        &self.def.consequent_labels
    }

    /// The output variable's name and range.
    #[must_use]
    pub fn output(&self) -> (&str, [f64; 2]) {
        (&self.def.output_name, self.def.output_range)
    }

    /// Set the output range (written to `.fis` files; used by the zero-firing fallback).
    /// Errors, leaving the range as it was, unless it is finite with `min ≤ max`.
    pub fn set_output_range(&mut self, range: [f64; 2]) -> Result<(), FuzzyError> {
        self.redefine(|def| def.output_range = range)
    }

    /// Rename the inputs and the output (as a CSV header names them). The names are not
    /// checked here; [`to_fis`](Self::to_fis) refuses those a `.fis` file cannot hold.
    pub fn set_names(&mut self, inputs: [String; I], output: String) {
        for (input, name) in self.def.inputs.iter_mut().zip(inputs) {
            input.name = name;
        }
        self.def.output_name = output;
    }

    /// Replace one membership function (validated). Errors for an input or function index
    /// out of range.
    pub fn set_membership(
        &mut self,
        input: usize,
        mf: usize,
        f: MembershipFn,
    ) -> Result<(), FuzzyError> {
        for (what, index, available) in [("inputs", input, I), ("membership functions", mf, M)] {
            if index >= available {
                return Err(FuzzyError::Layout {
                    what: format!("{what} (index {index} asked for)"),
                    found: available,
                    expected: index + 1,
                });
            }
        }
        let f = f.validated()?;
        self.redefine(|def| def.inputs[input].mfs[mf] = f)
    }

    /// Change every membership function in place through `f(input, index, function)`
    /// (the caller keeps them valid: an invalid result is refused, the system unchanged).
    pub(crate) fn update_memberships(
        &mut self,
        mut f: impl FnMut(usize, usize, &mut MembershipFn),
    ) -> Result<(), FuzzyError> {
        self.redefine(|def| {
            for (i, input) in def.inputs.iter_mut().enumerate() {
                for (m, mf) in input.mfs.iter_mut().enumerate() {
                    f(i, m, mf);
                }
            }
        })
    }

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
    /// ([`MembershipFn::slope`]); bells are computed in one batch as in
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

    /// Each membership function's degree and slope on its own ([`MembershipFn::slope`]).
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
    /// membership function on its own ([`MembershipFn::slope`]) and the weighted sums rule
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

/// A TSK system's consequents are finite.
fn check_consequents<const I: usize>(consequents: &[Linear<I>]) -> Result<(), FuzzyError> {
    match consequents
        .iter()
        .position(|c| !(c.constant.is_finite() && c.coeffs.iter().all(|v| v.is_finite())))
    {
        Some(k) => Err(FuzzyError::NonFiniteConsequent { consequent: k + 1 }),
        None => Ok(()),
    }
}
