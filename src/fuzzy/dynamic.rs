//! First-order TSK systems sized at run time: any MATLAB Sugeno `.fis` file of the supported
//! kind (product AND, weighted average, AND-connected rules, linear or constant outputs)
//! with any number of inputs, each with its own number of membership functions. The
//! const-generic [`Tsk`](super::Tsk) is the fast path for regular layouts, and reads files
//! through this type.

use super::fis::{FisFile, FisMembership, err, membership, system_value};
use super::rule::dominant;
use super::{FuzzyError, MembershipFn};

/// One input variable of a [`DynTsk`]: a name, a range and its membership functions.
#[derive(Debug, Clone, PartialEq)]
pub struct DynInput {
    /// Variable name.
    pub name: String,
    /// Range `[min, max]` (informative; evaluation is not clipped to it).
    pub range: [f64; 2],
    /// Membership function labels.
    pub labels: Vec<String>,
    /// The membership functions.
    pub mfs: Vec<MembershipFn>,
}

/// One rule of a [`DynTsk`]: the function index per input (`None`: don't care), the
/// consequent index (0-based) and the weight in `(0, 1]`.
#[derive(Debug, Clone, PartialEq)]
pub struct DynRule {
    /// The membership function index per input.
    pub antecedent: Vec<Option<usize>>,
    /// The consequent index.
    pub consequent: usize,
    /// Rule weight.
    pub weight: f64,
}

/// A first-order TSK system whose sizes are known at run time only (see the module docs).
///
/// Evaluation ([`DynTsk::eval`]) follows MATLAB's `evalfis` for these systems: rule firing
/// strength `w = weight · Π μ`, output `Σ w f(x) / Σ w`; where no rule fires, the same
/// fallback as [`Tsk`](super::Tsk) (the dominant rule in log terms, else the midpoint of
/// the output range). It allocates nothing.
///
/// ```
/// use basedamp::fuzzy::DynTsk;
/// let text = "[System]\nNumInputs=2\n[Input1]\nRange=[0 1]\nMF1='a':'trimf',[-1 0 1]\n\
///     MF2='b':'trimf',[0 1 2]\n[Input2]\nRange=[0 1]\nMF1='c':'gaussmf',[0.5 0.5]\n\
///     [Output1]\nMF1='lo':'constant',[0]\nMF2='hi':'linear',[1 1 0]\n\
///     [Rules]\n1 1, 1 (1) : 1\n2 1, 2 (1) : 1\n";
/// let sys = DynTsk::from_fis(text).unwrap();
/// assert_eq!(sys.inputs()[0].mfs.len(), 2);
/// assert_eq!(sys.inputs()[1].mfs.len(), 1);
/// // At x₁ = 0.25: w = (0.75, 0.25) μ_c, f = (0, 0.25 + x₂).
/// let y = sys.eval(&[0.25, 0.5]).unwrap();
/// assert!((y - 0.25 * 0.75).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DynTsk {
    /// System name.
    pub name: String,
    inputs: Vec<DynInput>,
    output_name: String,
    output_range: [f64; 2],
    consequent_labels: Vec<String>,
    /// `[p₁ … p_n r]` per consequent.
    consequents: Vec<Vec<f64>>,
    rules: Vec<DynRule>,
}

impl DynTsk {
    /// Read a `.fis` file's text ([`fis::parse`](super::fis::parse), then
    /// [`from_fis_file`](Self::from_fis_file)).
    pub fn from_fis(text: &str) -> Result<Self, FuzzyError> {
        Self::from_fis_file(&super::fis::parse(text)?)
    }

    /// Convert a parsed file: a Sugeno system with product AND and weighted-average
    /// defuzzification, at least one input, one output of linear or constant functions,
    /// AND-connected rules without negation. Errors name the line or the setting.
    pub fn from_fis_file(file: &FisFile) -> Result<Self, FuzzyError> {
        for (key, want, supported) in [
            ("Type", "sugeno", "'sugeno' systems"),
            ("AndMethod", "prod", "'prod'"),
            ("DefuzzMethod", "wtaver", "'wtaver'"),
        ] {
            let v = system_value(file, key).unwrap_or(want);
            if v != want {
                return Err(FuzzyError::Unsupported {
                    key,
                    value: v.to_string(),
                    supported,
                });
            }
        }
        let n = file.inputs.len();
        for (what, found) in [("inputs", n.min(1)), ("outputs", file.outputs.len())] {
            if found != 1 {
                return Err(FuzzyError::Layout {
                    what: what.into(),
                    found,
                    expected: 1,
                });
            }
        }
        let mut inputs = Vec::with_capacity(n);
        for v in &file.inputs {
            let mfs = v
                .mfs
                .iter()
                .map(|mf| membership(mf.line, &mf.kind, &mf.params))
                .collect::<Result<Vec<_>, _>>()?;
            inputs.push(DynInput {
                name: v.name.clone(),
                range: v.range,
                labels: v.mfs.iter().map(|m| m.label.clone()).collect(),
                mfs,
            });
        }
        let out = &file.outputs[0];
        let mut consequents = Vec::with_capacity(out.mfs.len());
        for FisMembership {
            label,
            kind,
            params: p,
            line,
        } in &out.mfs
        {
            consequents.push(match (kind.as_str(), p.len()) {
                ("linear", k) if k == n + 1 => p.clone(),
                ("constant", 1) => {
                    let mut c = vec![0.0; n + 1];
                    c[n] = p[0];
                    c
                }
                _ => {
                    return Err(err(
                        *line,
                        format!(
                            "a 'linear' output with {} parameters or a 'constant' one",
                            n + 1
                        ),
                        format!("'{label}' '{kind}' with {}", p.len()),
                    ));
                }
            });
        }
        if file.rules.is_empty() || consequents.is_empty() {
            return Err(FuzzyError::NoRules {
                rules: file.rules.len(),
                consequents: consequents.len(),
            });
        }
        let mut rules = Vec::with_capacity(file.rules.len());
        for (k, r) in file.rules.iter().enumerate() {
            if r.antecedent.len() != n || r.consequent.len() != 1 {
                return Err(err(
                    r.line,
                    format!("{n} antecedent indices and 1 consequent"),
                    format!("{} and {}", r.antecedent.len(), r.consequent.len()),
                ));
            }
            if r.connection != 1 {
                return Err(err(r.line, "connection 1 (AND)", r.connection.to_string()));
            }
            let mut antecedent = Vec::with_capacity(n);
            for (i, &a) in r.antecedent.iter().enumerate() {
                let count = inputs[i].mfs.len();
                antecedent.push(match a {
                    0 => None,
                    a if a > 0 && (a as usize) <= count => Some(a as usize - 1),
                    a => {
                        return Err(err(
                            r.line,
                            format!(
                                "an index 0..={count} for input {} (negation is not supported)",
                                i + 1
                            ),
                            a.to_string(),
                        ));
                    }
                });
            }
            let c = r.consequent[0];
            if c < 1 || c as usize > consequents.len() {
                return Err(err(
                    r.line,
                    format!("a consequent index 1..={}", consequents.len()),
                    c.to_string(),
                ));
            }
            if !(r.weight > 0.0 && r.weight <= 1.0) {
                return Err(FuzzyError::RuleWeight {
                    rule: k + 1,
                    weight: r.weight,
                });
            }
            rules.push(DynRule {
                antecedent,
                consequent: c as usize - 1,
                weight: r.weight,
            });
        }
        Ok(Self {
            name: system_value(file, "Name").unwrap_or("fis").to_string(),
            inputs,
            output_name: out.name.clone(),
            output_range: out.range,
            consequent_labels: out.mfs.iter().map(|m| m.label.clone()).collect(),
            consequents,
            rules,
        })
    }

    /// The inputs.
    #[must_use]
    pub fn inputs(&self) -> &[DynInput] {
        &self.inputs
    }

    /// The rules.
    #[must_use]
    pub fn rules(&self) -> &[DynRule] {
        &self.rules
    }

    /// The consequents, each `[p₁ … p_n r]` for `f(x) = Σ pᵢ xᵢ + r`.
    #[must_use]
    pub fn consequents(&self) -> &[Vec<f64>] {
        &self.consequents
    }

    /// The consequent labels.
    #[must_use]
    pub fn consequent_labels(&self) -> &[String] {
        &self.consequent_labels
    }

    /// The output variable's name and range.
    #[must_use]
    pub fn output(&self) -> (&str, [f64; 2]) {
        (&self.output_name, self.output_range)
    }

    /// Whether every input has the same number of membership functions (the layout of a
    /// [`Tsk`](super::Tsk)).
    #[must_use]
    pub fn is_regular(&self) -> bool {
        let m = self.inputs[0].mfs.len();
        self.inputs.iter().all(|i| i.mfs.len() == m)
    }

    /// The output at `x`, always finite. Errors: `x` not one value per input
    /// ([`FuzzyError::Layout`]), an input NaN or infinite ([`FuzzyError::NonFiniteInput`]),
    /// a consequent that overflowed ([`FuzzyError::OutputOverflow`]).
    pub fn eval(&self, x: &[f64]) -> Result<f64, FuzzyError> {
        if x.len() != self.inputs.len() {
            return Err(FuzzyError::Layout {
                what: "inputs (values given)".into(),
                found: x.len(),
                expected: self.inputs.len(),
            });
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(FuzzyError::NonFiniteInput {
                input: i + 1,
                value: x[i],
            });
        }
        let (mut sw, mut swf) = (0.0, 0.0);
        for rule in &self.rules {
            let w = self.firing(rule, x);
            sw += w;
            swf += w * self.consequent(rule.consequent, x);
        }
        let y = if sw > 0.0 && swf.is_finite() {
            swf / sw
        } else {
            let logs = self.rules.iter().map(|rule| {
                let lw = self
                    .terms(rule, x)
                    .map(|(mf, v)| mf.log_eval(v))
                    .sum::<f64>();
                (rule.weight.ln() + lw, rule.consequent)
            });
            match dominant(logs) {
                Some(k) => self.consequent(k, x),
                None => 0.5 * (self.output_range[0] + self.output_range[1]),
            }
        };
        if y.is_finite() {
            Ok(y)
        } else {
            Err(FuzzyError::OutputOverflow { value: y })
        }
    }

    /// Whether any rule fires at `x` (a firing strength above zero): where none does, the
    /// output is the dominant rule's consequent ([`DynTsk::eval`]), which MATLAB's `evalfis`
    /// replaces by the middle of the output range. False for `x` of the wrong length.
    pub fn fires(&self, x: &[f64]) -> bool {
        x.len() == self.inputs.len() && self.rules.iter().any(|r| self.firing(r, x) > 0.0)
    }

    /// The rule's firing strength at `x`: its weight times its memberships.
    fn firing(&self, rule: &DynRule, x: &[f64]) -> f64 {
        self.terms(rule, x)
            .fold(rule.weight, |w, (mf, v)| w * mf.eval(v))
    }

    /// The rule's membership functions with their inputs (don't-cares left out).
    fn terms<'a>(
        &'a self,
        rule: &'a DynRule,
        x: &'a [f64],
    ) -> impl Iterator<Item = (&'a MembershipFn, f64)> + 'a {
        (rule.antecedent.iter().enumerate())
            .filter_map(move |(i, m)| m.map(|m| (&self.inputs[i].mfs[m], x[i])))
    }

    /// `f_k(x) = Σ pᵢ xᵢ + r`.
    fn consequent(&self, k: usize, x: &[f64]) -> f64 {
        let c = &self.consequents[k];
        let n = x.len();
        x.iter().zip(&c[..n]).fold(c[n], |f, (v, p)| f + p * v)
    }
}
