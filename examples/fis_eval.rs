//! Evaluate a MATLAB `.fis` Sugeno system.
//!
//! ```sh
//! cargo run --release --example fis_eval -- FILE.fis x1 x2 ...   # one output
//! cargo run --release --example fis_eval -- FILE.fis < inputs.txt  # one output per row
//! ```
//!
//! Any Sugeno system of the kind `DynTsk` reads (any number of inputs, each with its own
//! number of membership functions); regular layouts of 1 to 4 inputs with 2 to 9
//! functions each take the const-generic `Tsk`.
//! An input that is not a finite number (NaN, inf) is an error, exit status 1: a failed
//! sensor value must not pass for a plausible output.

// By path, so that the tests that include this file as a module find it too.
#[path = "common/mod.rs"]
mod common;

use basedamp::fuzzy::{DynTsk, FuzzyError, Tsk, fis};
use clap::error::ErrorKind;
use clap::{CommandFactory, Parser};
use std::io::{BufRead, Write};
use std::process::ExitCode;

/// Evaluate `eval` at the inputs given as arguments, or else at each row of `input`;
/// where no rule of `sys` fires, say so on `err`.
fn evaluate(
    sys: &DynTsk,
    eval: &dyn Fn(&[f64]) -> Result<f64, FuzzyError>,
    args: &[String],
    input: &mut dyn BufRead,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<(), String> {
    let inputs = sys.inputs().len();
    let mut value = |fields: &[&str], line: usize| -> Result<f64, String> {
        let place = if line == 0 {
            "arguments".to_string()
        } else {
            format!("line {line}")
        };
        if fields.len() != inputs {
            return Err(format!(
                "{place}: {} values for a system of {inputs} inputs",
                fields.len()
            ));
        }
        let x = fields
            .iter()
            .map(|f| {
                f.parse()
                    .map_err(|_| format!("{place}: '{f}' is not a number"))
            })
            .collect::<Result<Vec<f64>, _>>()?;
        let y = eval(&x).map_err(|e| format!("{place}: {e}"))?;
        if !sys.fires(&x) {
            let _ = writeln!(
                err,
                "fis_eval: {place}: no rule fires (every firing strength is 0); the output is \
                 the consequent of the rule strongest in log terms, where MATLAB's evalfis \
                 gives the middle of the output range"
            );
        }
        Ok(y)
    };
    let io = |e: std::io::Error| e.to_string();
    if !args.is_empty() {
        let fields: Vec<&str> = args.iter().map(String::as_str).collect();
        return writeln!(out, "{}", value(&fields, 0)?).map_err(io);
    }
    for (k, line) in input.lines().enumerate() {
        let line = line.map_err(|e| format!("line {}: {e}", k + 1))?;
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.is_empty() {
            continue;
        }
        writeln!(out, "{}", value(&fields, k + 1)?).map_err(io)?;
    }
    Ok(())
}

/// The const-generic fast path, for a regular layout.
fn run<const I: usize, const M: usize>(
    sys: &DynTsk,
    args: &[String],
    input: &mut dyn BufRead,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<(), String> {
    let fast = Tsk::<I, M>::from_dyn(sys).map_err(|e| e.to_string())?;
    let eval = |x: &[f64]| match <[f64; I]>::try_from(x) {
        Ok(x) => fast.checked_eval(&x),
        Err(_) => Err(FuzzyError::Layout {
            what: "inputs (values given)".into(),
            found: x.len(),
            expected: I,
        }),
    };
    evaluate(sys, &eval, args, input, out, err)
}

macro_rules! dispatch {
    ($inputs:expr, $mfs:expr, $rest:tt; $($i:literal),*; $($m:literal),*) => {
        dispatch!(@outer $inputs, $mfs, $rest; [$($i),*]; [$($m),*])
    };
    (@outer $inputs:expr, $mfs:expr, $rest:tt; [$($i:literal),*]; $ms:tt) => {
        match $inputs {
            $( $i => dispatch!(@inner $i, $mfs, $rest; $ms), )*
            _ => unreachable!("dispatched only for 1 to 4 inputs"),
        }
    };
    (@inner $i:literal, $mfs:expr, $rest:tt; [$($m:literal),*]) => {
        match $mfs {
            $( $m => run::<$i, $m> $rest, )*
            _ => unreachable!("dispatched only for 2 to 9 functions"),
        }
    };
}

/// Evaluate a MATLAB .fis Sugeno system at the inputs given, or at each row of inputs on
/// standard input. An input that is not a finite number is an error (exit 1).
#[derive(Parser)]
#[command(name = "fis_eval")]
struct Cli {
    /// The Sugeno system (a MATLAB .fis file).
    #[arg(value_name = "FILE.fis")]
    file: String,
    /// One value per input of the system, in the system's own units [default: none: rows
    /// of inputs from standard input, whitespace-separated].
    // Hyphens allowed: `-0.5` and `-inf` are inputs (the latter refused as not finite).
    #[arg(value_name = "X", allow_hyphen_values = true)]
    inputs: Vec<String>,
}

/// The command: `args` without the program name, rows of inputs from `input`; the exit
/// status (0 success, 1 error, 2 usage).
pub fn cli(
    args: &[String],
    input: &mut dyn BufRead,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> u8 {
    let cli = match Cli::try_parse_from(
        std::iter::once("fis_eval").chain(args.iter().map(String::as_str)),
    ) {
        Ok(c) => c,
        Err(e) => return common::usage(&e, out, err),
    };
    // Hyphen values let `-inf` through to be refused as an input, but no number starts
    // with `--`: that is an option this command does not have.
    if let Some(flag) = cli.inputs.iter().find(|x| x.starts_with("--")) {
        let e = Cli::command().error(
            ErrorKind::UnknownArgument,
            format!("unexpected argument '{flag}' found"),
        );
        return common::usage(&e, out, err);
    }
    let (path, args) = (&cli.file, &cli.inputs);
    let result = std::fs::read(path)
        .map_err(|e| format!("{path}: {e}"))
        .and_then(|bytes| {
            let file = fis::parse_bytes(&bytes).map_err(|e| format!("{path}: {e}"))?;
            let sys = DynTsk::from_fis_file(&file).map_err(|e| format!("{path}: {e}"))?;
            let (n, m) = (sys.inputs().len(), sys.inputs()[0].mfs.len());
            let rest = &args[..];
            if sys.is_regular() && (1..=4).contains(&n) && (2..=9).contains(&m) {
                dispatch!(n, m, (&sys, rest, input, out, err); 1, 2, 3, 4; 2, 3, 4, 5, 6, 7, 8, 9)
            } else {
                evaluate(&sys, &|x| sys.eval(x), rest, input, out, err)
            }
            .map_err(|e| format!("{path}: {e}"))
        });
    match result {
        Ok(()) => 0,
        Err(e) => {
            let _ = writeln!(err, "fis_eval: {e}");
            1
        }
    }
}

#[allow(dead_code)] // the tests include this file as a module and call `cli`
fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let code = cli(
        &args,
        &mut std::io::stdin().lock(),
        &mut std::io::stdout(),
        &mut std::io::stderr(),
    );
    ExitCode::from(code)
}
