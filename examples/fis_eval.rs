//! Evaluate a MATLAB `.fis` Sugeno system.
//!
//! ```sh
//! cargo run --release --example fis_eval -- FILE.fis x1 x2 ...   # one output
//! cargo run --release --example fis_eval -- FILE.fis < inputs.txt  # one output per row
//! ```
//!
//! Supports 1 to 4 inputs with 2 to 9 membership functions each (the same number per input).

use basedamp::fuzzy::{Tsk, fis};
use std::io::{BufRead, Write};
use std::process::ExitCode;

fn run<const I: usize, const M: usize>(text: &str, args: &[String]) -> Result<(), String> {
    let sys = Tsk::<I, M>::from_fis(text).map_err(|e| e.to_string())?;
    let parse = |fields: &[&str], line: usize| -> Result<[f64; I], String> {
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
        Ok(x)
    };
    if !args.is_empty() {
        let fields: Vec<&str> = args.iter().map(String::as_str).collect();
        println!("{}", sys.eval(&parse(&fields, 0)?));
        return Ok(());
    }
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    for (k, line) in std::io::stdin().lock().lines().enumerate() {
        let line = line.map_err(|e| e.to_string())?;
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.is_empty() {
            continue;
        }
        writeln!(out, "{}", sys.eval(&parse(&fields, k + 1)?)).map_err(|e| e.to_string())?;
    }
    Ok(())
}

macro_rules! dispatch {
    ($inputs:expr, $mfs:expr, $text:expr, $args:expr; $($i:literal),*; $($m:literal),*) => {
        dispatch!(@outer $inputs, $mfs, $text, $args; [$($i),*]; [$($m),*])
    };
    (@outer $inputs:expr, $mfs:expr, $text:expr, $args:expr; [$($i:literal),*]; $ms:tt) => {
        match $inputs {
            $( $i => dispatch!(@inner $i, $mfs, $text, $args; $ms), )*
            n => Err(format!("{n} inputs: this tool supports 1 to 4")),
        }
    };
    (@inner $i:literal, $mfs:expr, $text:expr, $args:expr; [$($m:literal),*]) => {
        match $mfs {
            $( $m => run::<$i, $m>($text, $args), )*
            n => Err(format!("{n} membership functions per input: this tool supports 2 to 9")),
        }
    };
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first() else {
        eprintln!(
            "usage: fis_eval FILE.fis [x1 x2 ...]  (without inputs: rows from standard input)"
        );
        return ExitCode::from(2);
    };
    let result = std::fs::read_to_string(path)
        .map_err(|e| format!("{path}: {e}"))
        .and_then(|text| {
            let file = fis::parse(&text).map_err(|e| format!("{path}: {e}"))?;
            let mfs = file.inputs.first().map_or(0, |v| v.mfs.len());
            if file.inputs.iter().any(|v| v.mfs.len() != mfs) {
                return Err(
                    "inputs with different numbers of membership functions are not supported"
                        .into(),
                );
            }
            dispatch!(file.inputs.len(), mfs, &text, &args[1..]; 1, 2, 3, 4; 2, 3, 4, 5, 6, 7, 8, 9)
        });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fis_eval: {e}");
            ExitCode::FAILURE
        }
    }
}
