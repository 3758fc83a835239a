//! Evaluate a MATLAB `.fis` Sugeno system.
//!
//! ```sh
//! cargo run --release --example fis_eval -- FILE.fis x1 x2 ...   # one output
//! cargo run --release --example fis_eval -- FILE.fis < inputs.txt  # one output per row
//! ```
//!
//! Supports 1 to 4 inputs with 2 to 9 membership functions each (the same number per input).
//! An input that is not a finite number (NaN, inf) is an error, exit status 1: a failed
//! sensor value must not pass for a plausible output.

use basedamp::fuzzy::Tsk;
use basedamp::fuzzy::fis::{self, FisFile};
use std::io::{BufRead, Write};
use std::process::ExitCode;

fn run<const I: usize, const M: usize>(
    file: &FisFile,
    args: &[String],
    input: &mut dyn BufRead,
    out: &mut dyn Write,
) -> Result<(), String> {
    let sys = Tsk::<I, M>::from_fis_file(file).map_err(|e| e.to_string())?;
    let eval = |fields: &[&str], line: usize| -> Result<f64, String> {
        let place = if line == 0 {
            "arguments".to_string()
        } else {
            format!("line {line}")
        };
        if fields.len() != I {
            return Err(format!(
                "{place}: {} values for a system of {I} inputs",
                fields.len()
            ));
        }
        let mut x = [0.0; I];
        for (i, f) in fields.iter().enumerate() {
            x[i] = f
                .parse()
                .map_err(|_| format!("{place}: '{f}' is not a number"))?;
        }
        sys.checked_eval(&x).map_err(|e| format!("{place}: {e}"))
    };
    let io = |e: std::io::Error| e.to_string();
    if !args.is_empty() {
        let fields: Vec<&str> = args.iter().map(String::as_str).collect();
        return writeln!(out, "{}", eval(&fields, 0)?).map_err(io);
    }
    for (k, line) in input.lines().enumerate() {
        let line = line.map_err(|e| format!("line {}: {e}", k + 1))?;
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.is_empty() {
            continue;
        }
        writeln!(out, "{}", eval(&fields, k + 1)?).map_err(io)?;
    }
    Ok(())
}

macro_rules! dispatch {
    ($inputs:expr, $mfs:expr, $rest:tt; $($i:literal),*; $($m:literal),*) => {
        dispatch!(@outer $inputs, $mfs, $rest; [$($i),*]; [$($m),*])
    };
    (@outer $inputs:expr, $mfs:expr, $rest:tt; [$($i:literal),*]; $ms:tt) => {
        match $inputs {
            $( $i => dispatch!(@inner $i, $mfs, $rest; $ms), )*
            n => Err(format!("{n} inputs: this tool supports 1 to 4")),
        }
    };
    (@inner $i:literal, $mfs:expr, $rest:tt; [$($m:literal),*]) => {
        match $mfs {
            $( $m => run::<$i, $m> $rest, )*
            n => Err(format!("{n} membership functions per input: this tool supports 2 to 9")),
        }
    };
}

/// The command: `args` without the program name, rows of inputs from `input`; the exit
/// status (0 success, 1 error, 2 usage).
pub fn cli(
    args: &[String],
    input: &mut dyn BufRead,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> u8 {
    let Some(path) = args.first() else {
        let _ = writeln!(
            err,
            "usage: fis_eval FILE.fis [x1 x2 ...]  (without inputs: rows from standard input)"
        );
        return 2;
    };
    let result = std::fs::read(path)
        .map_err(|e| format!("{path}: {e}"))
        .and_then(|bytes| {
            let file = fis::parse_bytes(&bytes).map_err(|e| format!("{path}: {e}"))?;
            let mfs = file.inputs.first().map_or(0, |v| v.mfs.len());
            if let Some((i, v)) = file.inputs.iter().enumerate().find(|(_, v)| v.mfs.len() != mfs) {
                return Err(format!(
                    "{path}: input {} has {} membership functions and input 1 has {mfs}: \
                     different numbers per input are not supported",
                    i + 1,
                    v.mfs.len()
                ));
            }
            dispatch!(file.inputs.len(), mfs, (&file, &args[1..], input, out); 1, 2, 3, 4; 2, 3, 4, 5, 6, 7, 8, 9)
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
