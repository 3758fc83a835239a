//! First-order Takagi–Sugeno–Kang systems over `I` inputs with `M` membership functions per
//! input: product t-norm, weighted-average defuzzification, linear consequents.

mod bell;
mod eval;

use super::grid::GridConsequents;
use super::rule::Linear;
use super::{FuzzyError, MembershipFn};
use bell::BellGrid;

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

/// The five labels of the paper (section 4.1), used for `M = 5`.
pub(crate) const PAPER_LABELS: [&str; 5] = ["LN", "SN", "ZE", "SP", "LP"];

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
