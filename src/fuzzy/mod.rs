//! The fuzzy tracking controller of section 4.1: first-order TSK systems with bell
//! membership functions (eq. 27), ANFIS hybrid learning, MATLAB `.fis` interchange, and
//! the decomposed parallel controller (one system per joint from `(eᵢ, ėᵢ)` to `ūᵢ`).
//!
//! [`Tsk`] is sized at compile time (the fast path); [`DynTsk`] reads and evaluates
//! systems of any layout, inputs with different numbers of functions included.
//!
//! The bells' powers `|(x − c)/a|^(2b)` take a table-driven power with a tested relative
//! error below `2e-15 + 6e-16 |2b ln|t||` (integer slopes take exact `powi`).

pub mod anfis;
mod controller;
mod dynamic;
pub mod fis;
mod grid;
mod interchange;
mod membership;
mod power;
mod rule;
mod tsk;

pub use controller::FuzzyTracking;
pub use dynamic::{DynInput, DynRule, DynTsk};
pub use membership::MembershipFn;
pub use rule::Linear;
pub use tsk::{Input, Rule, Tsk};

/// The power kernels behind the bells, for the accuracy tests and the benchmarks; not part
/// of the supported API.
#[doc(hidden)]
pub mod kernels {
    pub use super::power::{pow_abs, pow_abs_grid};
}

use crate::error::ParameterError;
use std::fmt;

/// What went wrong building, reading, evaluating or training a fuzzy system.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum FuzzyError {
    /// Invalid membership function parameters.
    InvalidMembership {
        /// The function type (`gbellmf`, …).
        kind: &'static str,
        /// What is wrong.
        reason: &'static str,
    },
    /// A system without rules or without consequents.
    NoRules {
        /// How many rules were given.
        rules: usize,
        /// How many consequents were given.
        consequents: usize,
    },
    /// The consequent labels do not match the consequents one to one.
    LabelCount {
        /// Labels given.
        labels: usize,
        /// Consequents given.
        consequents: usize,
    },
    /// A rule names a membership function its input does not have (indices 1-based).
    RuleAntecedent {
        /// The rule.
        rule: usize,
        /// The input.
        input: usize,
        /// The function named.
        function: usize,
        /// How many the input has.
        available: usize,
    },
    /// A rule names a consequent that does not exist (indices 1-based).
    RuleConsequent {
        /// The rule.
        rule: usize,
        /// The consequent named.
        consequent: usize,
        /// How many there are.
        available: usize,
    },
    /// A rule weight outside `(0, 1]` (or NaN).
    RuleWeight {
        /// The rule (1-based).
        rule: usize,
        /// Its weight.
        weight: f64,
    },
    /// A consequent with a NaN or infinite coefficient.
    NonFiniteConsequent {
        /// The consequent (1-based).
        consequent: usize,
    },
    /// A variable's range that is not finite with `min ≤ max` (`min < max` for a grid
    /// partition).
    InvalidRange {
        /// `"input 2"`, `"output"`.
        variable: String,
        /// The range given.
        range: [f64; 2],
    },
    /// A grid partition asked for fewer than 2 functions per input.
    GridTooSmall {
        /// The functions per input asked for.
        functions: usize,
    },
    /// A `.fis` file's declared count does not match what it contains.
    CountMismatch {
        /// `"[System] NumInputs"`, `"[Input1] NumMFs"`, …
        key: String,
        /// The count declared.
        declared: usize,
        /// The count found.
        found: usize,
    },
    /// A `.fis` setting this crate does not implement.
    Unsupported {
        /// The key (`Type`, `AndMethod`, …).
        key: &'static str,
        /// Its value.
        value: String,
        /// What is supported.
        supported: &'static str,
    },
    /// A system or file whose size does not fit the requested layout `Tsk<I, M>`.
    Layout {
        /// What was counted (`"inputs"`, `"membership functions of input 2"`, …).
        what: String,
        /// How many there are.
        found: usize,
        /// How many the layout needs.
        expected: usize,
    },
    /// A name or label that a `.fis` file cannot hold (it would not read back).
    UnwritableName {
        /// Whose name (`"system"`, `"input 1"`, `"input 1 function 3"`, …).
        owner: String,
        /// The name.
        name: String,
        /// Why.
        reason: &'static str,
    },
    /// An input to a system's evaluation that is NaN or infinite.
    NonFiniteInput {
        /// The input (1-based).
        input: usize,
        /// Its value.
        value: f64,
    },
    /// A system's output that is not finite at finite inputs: a consequent `p·x + r`
    /// overflowed (coefficients or inputs near the largest doubles).
    OutputOverflow {
        /// The output.
        value: f64,
    },
    /// Invalid training options ([`anfis::AnfisOptions`]).
    InvalidOption(ParameterError),
    /// A `.fis` file could not be read.
    Parse {
        /// 1-based line number (0 when the problem is not on one line).
        line: usize,
        /// What the reader expected.
        expected: String,
        /// What it found.
        found: String,
    },
    /// A row of training data that cannot be used.
    Data {
        /// 1-based row (line) number.
        row: usize,
        /// What is wrong.
        reason: String,
    },
    /// A field of training data that is empty (`1,,3`, a trailing comma, `""`).
    EmptyField {
        /// 1-based row (line) number.
        row: usize,
        /// 1-based column.
        column: usize,
    },
    /// Inputs and targets of different lengths.
    LengthMismatch {
        /// Input rows.
        inputs: usize,
        /// Targets.
        targets: usize,
    },
    /// Fewer training patterns than consequent parameters: the least squares is
    /// underdetermined.
    TooFewPatterns {
        /// Patterns given.
        patterns: usize,
        /// Consequent parameters to fit.
        parameters: usize,
    },
    /// Checking data was given, but empty.
    EmptyCheckingData,
    /// Training ended without completing an epoch.
    NoEpoch,
    /// Training would hold more memory than [`anfis::AnfisOptions::max_bytes`] allows
    /// (estimated by [`anfis::training_bytes`] before anything is allocated).
    MemoryLimit {
        /// Bytes training would hold.
        needed: u64,
        /// The limit, `AnfisOptions::max_bytes`.
        limit: u64,
        /// Consequent parameters (rules × (inputs + 1)) of the least squares.
        parameters: usize,
        /// Training patterns.
        rows: usize,
    },
    /// The consequents' least squares could not be solved.
    LeastSquares {
        /// Why (overflow of data too large, an SVD that did not converge).
        reason: &'static str,
    },
}

impl From<ParameterError> for FuzzyError {
    fn from(e: ParameterError) -> Self {
        Self::InvalidOption(e)
    }
}

/// Bytes in a gibibyte, for messages.
const GIB: f64 = (1u64 << 30) as f64;

impl fmt::Display for FuzzyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidMembership { kind, reason } => write!(f, "invalid {kind}: {reason}"),
            Self::NoRules { rules, consequents } => write!(
                f,
                "a fuzzy system needs at least one rule and one consequent, got {rules} rules \
                 and {consequents} consequents"
            ),
            Self::LabelCount {
                labels,
                consequents,
            } => write!(
                f,
                "{labels} consequent labels for {consequents} consequents"
            ),
            Self::RuleAntecedent {
                rule,
                input,
                function,
                available,
            } => write!(
                f,
                "rule {rule} names membership function {function} of input {input}, which has \
                 {available}"
            ),
            Self::RuleConsequent {
                rule,
                consequent,
                available,
            } => write!(
                f,
                "rule {rule} names consequent {consequent} of {available}"
            ),
            Self::RuleWeight { rule, weight } => {
                write!(f, "rule {rule} has weight {weight}, outside (0, 1]")
            }
            Self::NonFiniteConsequent { consequent } => {
                write!(f, "consequent {consequent} is not finite")
            }
            Self::InvalidRange { variable, range } => write!(
                f,
                "{variable} has range [{}, {}]: it must be finite and increasing",
                range[0], range[1]
            ),
            Self::GridTooSmall { functions } => write!(
                f,
                "a grid partition needs at least 2 functions per input, got {functions}"
            ),
            Self::CountMismatch {
                key,
                declared,
                found,
            } => write!(f, "{key}={declared} but the file has {found}"),
            Self::Unsupported {
                key,
                value,
                supported,
            } => write!(f, "{key}='{value}' is not supported (only {supported})"),
            Self::Layout {
                what,
                found,
                expected,
            } => write!(
                f,
                "the system has {found} {what}; this layout needs {expected}"
            ),
            Self::UnwritableName {
                owner,
                name,
                reason,
            } => write!(
                f,
                "the name {name:?} of {owner} cannot be written: {reason}"
            ),
            Self::NonFiniteInput { input, value } => {
                write!(f, "input {input} is {value}: inputs must be finite")
            }
            Self::OutputOverflow { value } => {
                write!(f, "the output is {value}: a consequent overflowed")
            }
            Self::InvalidOption(e) => write!(f, "invalid training option: {e}"),
            Self::Parse {
                line,
                expected,
                found,
            } => {
                write!(f, "line {line}: expected {expected}, found '{found}'")
            }
            Self::Data { row, reason } => write!(f, "data row {row}: {reason}"),
            Self::EmptyField { row, column } => {
                write!(f, "data row {row}, column {column} is empty")
            }
            Self::LengthMismatch { inputs, targets } => {
                write!(f, "data: {inputs} input rows but {targets} targets")
            }
            Self::TooFewPatterns {
                patterns,
                parameters,
            } => write!(
                f,
                "data: {patterns} patterns for {parameters} consequent parameters: need at least as many patterns"
            ),
            Self::EmptyCheckingData => write!(f, "data: the checking data is empty"),
            Self::NoEpoch => write!(f, "training ended before its first epoch"),
            Self::MemoryLimit {
                needed,
                limit,
                parameters,
                rows,
            } => write!(
                f,
                "training would hold {needed} bytes ({:.1} GiB) for {parameters} consequent \
                 parameters and {rows} patterns, more than AnfisOptions::max_bytes = {limit} \
                 ({:.1} GiB): use fewer inputs or membership functions, or raise the limit",
                *needed as f64 / GIB,
                *limit as f64 / GIB
            ),
            Self::LeastSquares { reason } => {
                write!(f, "the consequents' least squares failed: {reason}")
            }
        }
    }
}

impl std::error::Error for FuzzyError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::InvalidOption(e) => e.source(),
            _ => None,
        }
    }
}
