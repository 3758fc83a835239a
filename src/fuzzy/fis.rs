//! MATLAB Fuzzy Logic Toolbox `.fis` files of Sugeno systems: a reader that reports the
//! line and what it expected, and a writer with 17 significant digits (write-then-read is
//! exact; names a file cannot hold are refused, not written).
//!
//! The reader takes UTF-8 with or without a byte-order mark ([`parse_bytes`] names the
//! line of the first byte that is not UTF-8).

use super::{FuzzyError, MembershipFn};

/// A `.fis` file as parsed, before its structure is checked against a
/// [`Tsk`](super::Tsk) layout.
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
    /// The `NumMFs` it declares, if any (checked against `mfs` by [`parse`]).
    pub num_mfs: Option<usize>,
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

pub(super) fn err(
    line: usize,
    expected: impl Into<String>,
    found: impl Into<String>,
) -> FuzzyError {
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

/// The text of a `.fis` file's bytes: an error naming the line of the first byte that is not
/// UTF-8.
pub(crate) fn decode(bytes: &[u8]) -> Result<&str, FuzzyError> {
    std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        let line = 1 + bytes[..at].iter().filter(|&&b| b == b'\n').count();
        let bad: Vec<String> = bytes[at..]
            .iter()
            .take(e.error_len().unwrap_or(bytes.len() - at).max(1))
            .map(|b| format!("0x{b:02x}"))
            .collect();
        err(line, "UTF-8 text", format!("the byte(s) {}", bad.join(" ")))
    })
}

/// Parse a `.fis` file's bytes: [`parse`] once they are UTF-8 text, else an error naming the
/// line of the first byte that is not.
///
/// ```
/// use basedamp::fuzzy::{FuzzyError, fis};
/// let e = fis::parse_bytes(b"[System]\nName='caf\xe9'\n").unwrap_err();
/// assert!(matches!(e, FuzzyError::Parse { line: 2, .. }));
/// ```
pub fn parse_bytes(bytes: &[u8]) -> Result<FisFile, FuzzyError> {
    parse(decode(bytes)?)
}

/// Parse a `.fis` file's text (a leading byte-order mark is skipped). Errors name the line
/// and what was expected, or the declared count that does not match; never panics.
pub fn parse(text: &str) -> Result<FisFile, FuzzyError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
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
                    num_mfs: None,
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
                    num_mfs: None,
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
                    None => {
                        if COUNT_KEYS.contains(&key) {
                            whole(line, key, value)?;
                        }
                        file.system
                            .push((key.to_string(), unquote(value).to_string()))
                    }
                    Some(v) => match key {
                        "Name" => v.name = unquote(value).to_string(),
                        "Range" => {
                            let r = vector(line, value)?;
                            if r.len() != 2 || r[0] > r[1] {
                                return Err(err(line, "Range=[min max] with min <= max", value));
                            }
                            v.range = [r[0], r[1]];
                        }
                        "NumMFs" => v.num_mfs = Some(whole(line, key, value)?),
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

pub(super) fn system_value<'a>(file: &'a FisFile, key: &str) -> Option<&'a str> {
    file.system
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
}

/// The `[System]` entries that declare counts.
const COUNT_KEYS: [&str; 3] = ["NumInputs", "NumOutputs", "NumRules"];

/// A count (`NumMFs=5`): a whole number.
fn whole(line: usize, key: &str, value: &str) -> Result<usize, FuzzyError> {
    unquote(value)
        .parse()
        .map_err(|_| err(line, format!("{key}= a whole number"), value))
}

/// The counts the `[System]` section and each variable declare must match what follows.
fn check_counts(file: &FisFile) -> Result<(), FuzzyError> {
    let mismatch = |key: String, declared: usize, found: usize| {
        if declared == found {
            Ok(())
        } else {
            Err(FuzzyError::CountMismatch {
                key,
                declared,
                found,
            })
        }
    };
    for (key, found) in
        COUNT_KEYS
            .into_iter()
            .zip([file.inputs.len(), file.outputs.len(), file.rules.len()])
    {
        if let Some(n) = system_value(file, key).and_then(|v| v.parse().ok()) {
            mismatch(format!("[System] {key}"), n, found)?;
        }
    }
    let variables = (file.inputs.iter().enumerate().map(|(i, v)| ("Input", i, v))).chain(
        file.outputs
            .iter()
            .enumerate()
            .map(|(i, v)| ("Output", i, v)),
    );
    for (section, i, v) in variables {
        if let Some(n) = v.num_mfs {
            mismatch(format!("[{section}{}] NumMFs", i + 1), n, v.mfs.len())?;
        }
    }
    Ok(())
}

pub(super) fn membership(line: usize, kind: &str, p: &[f64]) -> Result<MembershipFn, FuzzyError> {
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
