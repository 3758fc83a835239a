//! MATLAB Fuzzy Logic Toolbox `.fis` files of Sugeno systems: a reader that reports the
//! line and what it expected, and a writer with 17 significant digits (write-then-read is
//! exact).

use super::tsk::{Input, Linear, Rule, Tsk};
use super::{FuzzyError, MembershipFn};
use std::fmt::Write as _;

/// A `.fis` file as parsed, before its structure is checked against a [`Tsk`] layout.
#[derive(Debug, Clone, PartialEq)]
pub struct FisFile {
    /// `[System]` entries (key, value as written, quotes removed), in file order.
    pub system: Vec<(String, String)>,
    /// `[InputN]` variables.
    pub inputs: Vec<FisVariable>,
    /// `[OutputN]` variables.
    pub outputs: Vec<FisVariable>,
    /// `[Rules]`.
    pub rules: Vec<FisRule>,
}

/// One variable: name, range, and its membership functions as (name, type, parameters).
#[derive(Debug, Clone, PartialEq)]
pub struct FisVariable {
    /// Variable name.
    pub name: String,
    /// Range.
    pub range: [f64; 2],
    /// The membership functions (or output consequents).
    pub mfs: Vec<FisMembership>,
    /// The line of the section header (for error messages).
    pub line: usize,
}

/// One `MFn='label':'type',[params]` line.
#[derive(Debug, Clone, PartialEq)]
pub struct FisMembership {
    /// Label.
    pub label: String,
    /// Type (`gbellmf`, `linear`, …).
    pub kind: String,
    /// Parameters as written.
    pub params: Vec<f64>,
    /// The line it came from.
    pub line: usize,
}

/// One rule line: `i₁ i₂ …, o (w) : c`.
#[derive(Debug, Clone, PartialEq)]
pub struct FisRule {
    /// Antecedent indices (1-based; 0 don't care; negative NOT).
    pub antecedent: Vec<i64>,
    /// Consequent indices, one per output.
    pub consequent: Vec<i64>,
    /// Weight.
    pub weight: f64,
    /// Connection: 1 AND, 2 OR.
    pub connection: i64,
    /// The line it came from.
    pub line: usize,
}

fn err(line: usize, expected: impl Into<String>, found: impl Into<String>) -> FuzzyError {
    FuzzyError::Parse {
        line,
        expected: expected.into(),
        found: found.into(),
    }
}

fn unquote(s: &str) -> &str {
    let s = s.trim();
    s.strip_prefix('\'')
        .and_then(|t| t.strip_suffix('\''))
        .unwrap_or(s)
}

fn number(line: usize, s: &str) -> Result<f64, FuzzyError> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| err(line, "a number", s.trim()))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(err(line, "a finite number", s.trim()))
    }
}

fn vector(line: usize, s: &str) -> Result<Vec<f64>, FuzzyError> {
    let t = s.trim();
    let inner = t
        .strip_prefix('[')
        .and_then(|u| u.strip_suffix(']'))
        .ok_or_else(|| err(line, "a vector [v1 v2 ...]", t))?;
    inner
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|p| !p.is_empty())
        .map(|p| number(line, p))
        .collect()
}

fn integer(line: usize, s: &str) -> Result<i64, FuzzyError> {
    s.trim()
        .parse()
        .map_err(|_| err(line, "an integer", s.trim()))
}

/// `'label':'type',[params]`.
fn membership_line(line: usize, value: &str) -> Result<FisMembership, FuzzyError> {
    let (label, rest) = value
        .split_once(':')
        .ok_or_else(|| err(line, "'label':'type',[params]", value))?;
    let (kind, params) = rest
        .split_once(',')
        .ok_or_else(|| err(line, "'type',[params] after the label", rest))?;
    Ok(FisMembership {
        label: unquote(label).to_string(),
        kind: unquote(kind).to_string(),
        params: vector(line, params)?,
        line,
    })
}

/// `1 1, 1 (1) : 1`.
fn rule_line(line: usize, text: &str) -> Result<FisRule, FuzzyError> {
    let (ante, rest) = text
        .split_once(',')
        .ok_or_else(|| err(line, "a rule 'i1 i2 ..., o (w) : c'", text))?;
    let antecedent = ante
        .split_whitespace()
        .map(|t| integer(line, t))
        .collect::<Result<Vec<_>, _>>()?;
    let (cons, rest) = rest
        .split_once('(')
        .ok_or_else(|| err(line, "'(weight)' after the consequent", rest))?;
    let consequent = cons
        .split_whitespace()
        .map(|t| integer(line, t))
        .collect::<Result<Vec<_>, _>>()?;
    let (w, rest) = rest
        .split_once(')')
        .ok_or_else(|| err(line, "')' closing the weight", rest))?;
    let weight = number(line, w)?;
    let conn = rest
        .trim()
        .strip_prefix(':')
        .ok_or_else(|| err(line, "': connection' after the weight", rest.trim()))?;
    Ok(FisRule {
        antecedent,
        consequent,
        weight,
        connection: integer(line, conn)?,
        line,
    })
}

enum Section {
    None,
    System,
    Input(usize),
    Output(usize),
    Rules,
}

/// Parse a `.fis` file's text. Errors name the line and what was expected; never panics.
pub fn parse(text: &str) -> Result<FisFile, FuzzyError> {
    let mut file = FisFile {
        system: Vec::new(),
        inputs: Vec::new(),
        outputs: Vec::new(),
        rules: Vec::new(),
    };
    let mut section = Section::None;
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let t = raw.trim();
        if t.is_empty() || t.starts_with('%') || t.starts_with('#') {
            continue;
        }
        if let Some(name) = t.strip_prefix('[').and_then(|u| u.strip_suffix(']')) {
            section = if name == "System" {
                Section::System
            } else if name == "Rules" {
                Section::Rules
            } else if let Some(n) = name.strip_prefix("Input") {
                let n: usize = n.parse().map_err(|_| err(line, "a section [InputN]", t))?;
                if n != file.inputs.len() + 1 {
                    return Err(err(line, format!("[Input{}]", file.inputs.len() + 1), t));
                }
                file.inputs.push(FisVariable {
                    name: String::new(),
                    range: [0.0, 1.0],
                    mfs: Vec::new(),
                    line,
                });
                Section::Input(n - 1)
            } else if let Some(n) = name.strip_prefix("Output") {
                let n: usize = n.parse().map_err(|_| err(line, "a section [OutputN]", t))?;
                if n != file.outputs.len() + 1 {
                    return Err(err(line, format!("[Output{}]", file.outputs.len() + 1), t));
                }
                file.outputs.push(FisVariable {
                    name: String::new(),
                    range: [0.0, 1.0],
                    mfs: Vec::new(),
                    line,
                });
                Section::Output(n - 1)
            } else {
                return Err(err(line, "[System], [InputN], [OutputN] or [Rules]", t));
            };
            continue;
        }
        match section {
            Section::None => return Err(err(line, "a section header such as [System]", t)),
            Section::Rules => file.rules.push(rule_line(line, t)?),
            Section::System | Section::Input(_) | Section::Output(_) => {
                let (key, value) = t.split_once('=').ok_or_else(|| err(line, "key=value", t))?;
                let (key, value) = (key.trim(), value.trim());
                let var = match section {
                    Section::Input(i) => Some(&mut file.inputs[i]),
                    Section::Output(i) => Some(&mut file.outputs[i]),
                    _ => None,
                };
                match var {
                    None => file
                        .system
                        .push((key.to_string(), unquote(value).to_string())),
                    Some(v) => match key {
                        "Name" => v.name = unquote(value).to_string(),
                        "Range" => {
                            let r = vector(line, value)?;
                            if r.len() != 2 || r[0] > r[1] {
                                return Err(err(line, "Range=[min max] with min <= max", value));
                            }
                            v.range = [r[0], r[1]];
                        }
                        "NumMFs" => {
                            integer(line, value)?;
                        }
                        _ if key.starts_with("MF") => {
                            let n: usize =
                                key[2..].parse().map_err(|_| err(line, "MFn=...", key))?;
                            if n != v.mfs.len() + 1 {
                                return Err(err(line, format!("MF{}", v.mfs.len() + 1), key));
                            }
                            v.mfs.push(membership_line(line, value)?);
                        }
                        _ => return Err(err(line, "Name, Range, NumMFs or MFn", key)),
                    },
                }
            }
        }
    }
    check_counts(&file)?;
    Ok(file)
}

fn system_value<'a>(file: &'a FisFile, key: &str) -> Option<&'a str> {
    file.system
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
}

/// The counts the `[System]` section declares must match what follows.
fn check_counts(file: &FisFile) -> Result<(), FuzzyError> {
    for (key, found) in [
        ("NumInputs", file.inputs.len()),
        ("NumOutputs", file.outputs.len()),
        ("NumRules", file.rules.len()),
    ] {
        if let Some(v) = system_value(file, key) {
            let n: usize = v
                .parse()
                .map_err(|_| err(0, format!("{key} a whole number"), v))?;
            if n != found {
                return Err(FuzzyError::Structure(format!(
                    "{key}={n} but the file has {found}"
                )));
            }
        }
    }
    Ok(())
}

fn membership(line: usize, kind: &str, p: &[f64]) -> Result<MembershipFn, FuzzyError> {
    let want = |n: usize| {
        if p.len() == n {
            Ok(())
        } else {
            Err(err(
                line,
                format!("{n} parameters for {kind}"),
                format!("{}", p.len()),
            ))
        }
    };
    let mf = match kind {
        "gbellmf" => {
            want(3)?;
            MembershipFn::bell(p[0], p[1], p[2])
        }
        "gaussmf" => {
            want(2)?;
            MembershipFn::gaussian(p[0], p[1])
        }
        "trimf" => {
            want(3)?;
            MembershipFn::triangle(p[0], p[1], p[2])
        }
        "trapmf" => {
            want(4)?;
            MembershipFn::trapezoid(p[0], p[1], p[2], p[3])
        }
        other => return Err(err(line, "gbellmf, gaussmf, trimf or trapmf", other)),
    };
    mf.map_err(|e| err(line, "valid membership parameters", e.to_string()))
}

impl<const I: usize, const M: usize> Tsk<I, M> {
    /// Read a `.fis` file's text into a system of this layout (`I` inputs of `M` functions,
    /// one linear or constant output, `prod` AND, `wtaver`, AND-connected rules).
    pub fn from_fis(text: &str) -> Result<Self, FuzzyError> {
        Self::from_fis_file(&parse(text)?)
    }

    /// Convert a parsed file, checking that it fits this layout.
    pub fn from_fis_file(file: &FisFile) -> Result<Self, FuzzyError> {
        let structure = |s: String| FuzzyError::Structure(s);
        let kind = system_value(file, "Type").unwrap_or("sugeno");
        if kind != "sugeno" {
            return Err(structure(format!(
                "Type='{kind}': only Sugeno systems are supported"
            )));
        }
        for (key, want) in [("AndMethod", "prod"), ("DefuzzMethod", "wtaver")] {
            let v = system_value(file, key).unwrap_or(want);
            if v != want {
                return Err(structure(format!(
                    "{key}='{v}': only '{want}' is supported"
                )));
            }
        }
        if file.inputs.len() != I || file.outputs.len() != 1 {
            return Err(structure(format!(
                "the file has {} inputs and {} outputs; this layout needs {I} and 1",
                file.inputs.len(),
                file.outputs.len()
            )));
        }
        let mut inputs = Vec::with_capacity(I);
        for (i, v) in file.inputs.iter().enumerate() {
            if v.mfs.len() != M {
                return Err(structure(format!(
                    "input {} has {} membership functions; this layout needs {M}",
                    i + 1,
                    v.mfs.len()
                )));
            }
            let mut mfs = [MembershipFn::Bell {
                a: 1.0,
                b: 1.0,
                c: 0.0,
            }; M];
            for (m, mf) in v.mfs.iter().enumerate() {
                mfs[m] = membership(mf.line, &mf.kind, &mf.params)?;
            }
            let labels = std::array::from_fn(|m| v.mfs[m].label.clone());
            inputs.push(Input {
                name: v.name.clone(),
                range: v.range,
                labels,
                mfs,
            });
        }
        let inputs: [Input<M>; I] = inputs
            .try_into()
            .map_err(|_| structure("input count".into()))?;
        let out = &file.outputs[0];
        let mut consequents = Vec::with_capacity(out.mfs.len());
        for FisMembership {
            label,
            kind,
            params: p,
            line,
        } in &out.mfs
        {
            let c = match (kind.as_str(), p.len()) {
                ("linear", n) if n == I + 1 => Linear {
                    coeffs: std::array::from_fn(|i| p[i]),
                    constant: p[I],
                },
                ("constant", 1) => Linear {
                    coeffs: [0.0; I],
                    constant: p[0],
                },
                _ => {
                    return Err(err(
                        *line,
                        format!(
                            "a 'linear' output with {} parameters or a 'constant' one",
                            I + 1
                        ),
                        format!("'{label}' '{kind}' with {}", p.len()),
                    ));
                }
            };
            consequents.push(c);
        }
        let mut rules = Vec::with_capacity(file.rules.len());
        for r in &file.rules {
            if r.antecedent.len() != I || r.consequent.len() != 1 {
                return Err(err(
                    r.line,
                    format!("{I} antecedent indices and 1 consequent"),
                    format!("{} and {}", r.antecedent.len(), r.consequent.len()),
                ));
            }
            if r.connection != 1 {
                return Err(err(r.line, "connection 1 (AND)", r.connection.to_string()));
            }
            let mut antecedent = [None; I];
            for (i, &a) in r.antecedent.iter().enumerate() {
                antecedent[i] = match a {
                    0 => None,
                    a if a > 0 && (a as usize) <= M => Some(a as usize - 1),
                    a => {
                        return Err(err(
                            r.line,
                            format!("an index 0..={M} (negation is not supported)"),
                            a.to_string(),
                        ));
                    }
                };
            }
            let c = r.consequent[0];
            if c < 1 || c as usize > consequents.len() {
                return Err(err(
                    r.line,
                    format!("a consequent index 1..={}", consequents.len()),
                    c.to_string(),
                ));
            }
            rules.push(Rule {
                antecedent,
                consequent: c as usize - 1,
                weight: r.weight,
            });
        }
        let labels = out.mfs.iter().map(|m| m.label.clone()).collect();
        let name = system_value(file, "Name").unwrap_or("fis").to_string();
        Self::new(
            name,
            inputs,
            out.name.clone(),
            out.range,
            labels,
            consequents,
            rules,
        )
    }

    /// The system as `.fis` text, every number with 17 significant digits.
    pub fn to_fis(&self) -> String {
        let num = |v: f64| format!("{v:.16e}");
        let vec = |v: &[f64]| v.iter().map(|x| num(*x)).collect::<Vec<_>>().join(" ");
        let mut s = String::new();
        let (out_name, out_range) = self.output();
        // Writing to a String cannot fail.
        let _ = writeln!(
            s,
            "[System]\nName='{}'\nType='sugeno'\nVersion=2.0\nNumInputs={I}\nNumOutputs=1\nNumRules={}",
            self.name,
            self.rules().len()
        );
        let _ = writeln!(
            s,
            "AndMethod='prod'\nOrMethod='probor'\nImpMethod='prod'\nAggMethod='sum'\nDefuzzMethod='wtaver'"
        );
        for (i, input) in self.inputs().iter().enumerate() {
            let _ = writeln!(
                s,
                "\n[Input{}]\nName='{}'\nRange=[{}]\nNumMFs={M}",
                i + 1,
                input.name,
                vec(&input.range)
            );
            for (m, mf) in input.mfs.iter().enumerate() {
                let (p, n) = mf.params();
                let _ = writeln!(
                    s,
                    "MF{}='{}':'{}',[{}]",
                    m + 1,
                    input.labels[m],
                    mf.kind(),
                    vec(&p[..n])
                );
            }
        }
        let _ = writeln!(
            s,
            "\n[Output1]\nName='{out_name}'\nRange=[{}]\nNumMFs={}",
            vec(&out_range),
            self.consequents().len()
        );
        for (k, c) in self.consequents().iter().enumerate() {
            let mut p = c.coeffs.to_vec();
            p.push(c.constant);
            let _ = writeln!(
                s,
                "MF{}='{}':'linear',[{}]",
                k + 1,
                self.consequent_labels()[k],
                vec(&p)
            );
        }
        let _ = writeln!(s, "\n[Rules]");
        for r in self.rules() {
            let ante: Vec<String> = r
                .antecedent
                .iter()
                .map(|a| a.map_or(0, |m| m + 1).to_string())
                .collect();
            let _ = writeln!(
                s,
                "{}, {} ({}) : 1",
                ante.join(" "),
                r.consequent + 1,
                num(r.weight)
            );
        }
        s
    }
}
