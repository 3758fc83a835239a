//! Train a first-order TSK system by ANFIS on a CSV of rows `x1,...,xI,y`.
//!
//! ```sh
//! cargo run --release --example train_fuzzy -- DATA.csv --mfs 5 --epochs 50 --out FILE.fis \
//!     [--check CHECK.csv] [--step 0.01] [--decrease 0.9] [--increase 1.1] [--goal 0]
//! ```
//!
//! The initial system is MATLAB genfis1's grid partition over the data's range; one line is
//! printed per epoch (progress within long epochs goes to standard error) and the best
//! system is written as `.fis`, its variables named by the CSV's header when it has one.
//! The data are read line by line and held once, as numbers. Supports 1 to 4 inputs and 2
//! to 9 membership functions per input.

// By path, so that the tests that include this file as a module find it too.
#[path = "common/mod.rs"]
mod common;

use basedamp::fuzzy::anfis::{
    AnfisOptions, Dataset, EpochObserver, EpochReport, MAX_EPOCHS, Pass, Progress, train,
};
use basedamp::fuzzy::{FuzzyError, Tsk};
use basedamp::integrate::Flow;
use clap::error::ErrorKind;
use clap::{CommandFactory, Parser};
use std::fs::File;
use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// `v` as a whole number in `range`.
fn whole(v: &str, range: std::ops::RangeInclusive<usize>) -> Result<usize, String> {
    v.parse::<usize>()
        .ok()
        .filter(|n| range.contains(n))
        .ok_or_else(|| {
            format!(
                "expected a whole number from {} to {}",
                range.start(),
                range.end()
            )
        })
}

fn mfs(v: &str) -> Result<usize, String> {
    whole(v, 2..=9)
}

fn epochs(v: &str) -> Result<usize, String> {
    whole(v, 1..=MAX_EPOCHS)
}

fn number(v: &str) -> Result<f64, String> {
    v.parse::<f64>().map_err(|_| "expected a number".into())
}

/// A path that is not empty (`--out ''` would write `.partial` in the working folder).
fn file(v: &str) -> Result<String, String> {
    if v.is_empty() {
        return Err("an empty path".into());
    }
    Ok(v.into())
}

/// Train a first-order TSK system by ANFIS on a CSV of rows x1,...,xI,y (1 to 4 inputs),
/// from MATLAB genfis1's grid partition over the data's range; prints one line per epoch
/// and writes the best system as .fis.
#[derive(Parser)]
#[command(name = "train_fuzzy", allow_negative_numbers = true)]
struct Args {
    /// Training data: CSV rows x1,...,xI,y, in the variables' own units (a header row
    /// names the variables).
    #[arg(value_name = "DATA.csv")]
    data: String,
    /// Checking data, the same columns: the best system is the one of least checking error
    /// [default: none: the training error].
    #[arg(long, value_name = "CHECK.csv")]
    check: Option<String>,
    /// Where the trained system goes, as .fis (created before training, so that an
    /// unwritable path is found first).
    #[arg(long, value_name = "FILE.fis", default_value = "trained.fis", value_parser = file)]
    out: String,
    /// Membership functions per input (count, 2 to 9).
    #[arg(long, value_name = "N", default_value_t = 5, value_parser = mfs)]
    mfs: usize,
    /// Training epochs (count, 1 to 1000000).
    #[arg(long, value_name = "N", default_value_t = 50, value_parser = epochs)]
    epochs: usize,
    /// Initial step size of the gradient pass (in the premise parameters' units).
    #[arg(long, value_name = "S", value_parser = number,
        default_value_t = AnfisOptions::default().initial_step)]
    step: f64,
    /// Factor on the step after two oscillations of the error (dimensionless, in (0, 1]).
    #[arg(long, value_name = "F", value_parser = number,
        default_value_t = AnfisOptions::default().step_decrease)]
    decrease: f64,
    /// Factor on the step after four decreases of the error (dimensionless, at least 1).
    #[arg(long, value_name = "F", value_parser = number,
        default_value_t = AnfisOptions::default().step_increase)]
    increase: f64,
    /// Training stops once the training RMSE is at most this (the output's unit).
    #[arg(long, value_name = "E", value_parser = number,
        default_value_t = AnfisOptions::default().error_goal)]
    goal: f64,
}

impl Args {
    fn options(&self) -> AnfisOptions {
        AnfisOptions {
            epochs: self.epochs,
            error_goal: self.goal,
            initial_step: self.step,
            step_decrease: self.decrease,
            step_increase: self.increase,
        }
    }
}

/// Parse and check the command line (`args` without the program name): the arguments, or
/// clap's help or refusal (exit 2 naming the option).
fn parse_args(args: &[String]) -> Result<Args, clap::Error> {
    let program = std::iter::once("train_fuzzy");
    let a = Args::try_parse_from(program.chain(args.iter().map(String::as_str)))?;
    a.options()
        .validate()
        .map_err(|e| Args::command().error(ErrorKind::ValueValidation, option_message(e)))?;
    Ok(a)
}

/// An invalid option, named as the command line names it.
fn option_message(e: FuzzyError) -> String {
    let FuzzyError::InvalidOption(p) = &e else {
        return e.to_string();
    };
    let flag = match p.name {
        "AnfisOptions::initial_step" => "--step",
        "AnfisOptions::step_decrease" => "--decrease",
        "AnfisOptions::step_increase" => "--increase",
        "AnfisOptions::error_goal" => "--goal",
        _ => "--epochs",
    };
    format!(
        "invalid value '{}' for '{flag}': must be {}",
        p.value, p.expected
    )
}

fn load<const I: usize>(path: &str) -> Result<Dataset<I>, String> {
    let file = File::open(path).map_err(|e| format!("{path}: {e}"))?;
    Dataset::from_reader(BufReader::new(file)).map_err(|e| format!("{path}: {e}"))
}

/// Epoch lines on standard output, progress within epochs on standard error (at most one
/// line a second).
struct Report<'a> {
    out: &'a mut dyn Write,
    err: &'a mut dyn Write,
    last: Instant,
}

impl EpochObserver for Report<'_> {
    fn observe(&mut self, r: &EpochReport) -> Flow {
        let _ = match r.checking_rmse {
            Some(c) => writeln!(self.out, "{} {:.6e} {:.6e}", r.epoch, r.training_rmse, c),
            None => writeln!(self.out, "{} {:.6e}", r.epoch, r.training_rmse),
        };
        Flow::Continue
    }

    fn progress(&mut self, p: &Progress) {
        if self.last.elapsed() < Duration::from_secs(1) {
            return;
        }
        self.last = Instant::now();
        let pass = match p.pass {
            Pass::LeastSquares => "least squares",
            Pass::Error => "error",
            Pass::Gradient => "gradient",
        };
        let _ = writeln!(
            self.err,
            "epoch {}: {pass} {}% ({} of {} rows)",
            p.epoch,
            100 * p.done / p.total.max(1),
            p.done,
            p.total
        );
    }
}

/// Where the result goes: `OUT.partial`, created before training (so that an unwritable
/// `--out` is found before the work), renamed to `OUT` once written.
struct Output {
    path: PathBuf,
    partial: PathBuf,
    file: Option<File>,
}

impl Output {
    fn create(out: &str) -> Result<Self, String> {
        let path = PathBuf::from(out);
        if path.is_dir() {
            return Err(format!("--out {out}: is a directory"));
        }
        let partial = PathBuf::from(format!("{out}.partial"));
        let file = File::create(&partial).map_err(|e| format!("--out {out}: {e}"))?;
        Ok(Self {
            path,
            partial,
            file: Some(file),
        })
    }

    fn write(mut self, text: &str) -> Result<(), String> {
        let name = self.path.display().to_string();
        let mut file = self.file.take().ok_or("written twice")?;
        file.write_all(text.as_bytes())
            .and_then(|()| file.sync_all())
            .and_then(|()| std::fs::rename(&self.partial, &self.path))
            .map_err(|e| format!("--out {name}: {e}"))
    }
}

impl Drop for Output {
    fn drop(&mut self) {
        // Unwritten (a failure after creating it): no file left behind. After the rename
        // there is nothing to remove.
        let _ = std::fs::remove_file(&self.partial);
    }
}

fn run<const I: usize, const M: usize>(
    a: &Args,
    output: Output,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<(), String> {
    let data = load::<I>(&a.data)?;
    let check = a.check.as_deref().map(load::<I>).transpose()?;
    let initial = Tsk::<I, M>::grid(data.ranges()).map_err(|e| format!("{}: {e}", a.data))?;
    let observer = Report {
        out,
        err: &mut *err,
        last: Instant::now(),
    };
    let result = train(&initial, &data, check.as_ref(), &a.options(), observer)
        .map_err(|e| e.to_string())?;
    let mut best = result.system;
    let (lo, hi) = data
        .targets()
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), y| {
            (l.min(*y), h.max(*y))
        });
    best.set_output_range([lo, hi]).map_err(|e| e.to_string())?;
    if let Some(names) = data.names() {
        best.set_names(std::array::from_fn(|i| names[i].clone()), names[I].clone());
    }
    let text = best.to_fis().map_err(|e| e.to_string())?;
    // What is written reads back as the system trained.
    match Tsk::<I, M>::from_fis(&text) {
        Ok(back) if back == best => {}
        Ok(_) => return Err("the .fis text does not read back equal (a bug)".into()),
        Err(e) => return Err(format!("the .fis text does not read back: {e} (a bug)")),
    }
    output.write(&text)?;
    let _ = writeln!(
        err,
        "best epoch {} ({:?}); wrote {}",
        result.best_epoch, result.termination, a.out
    );
    Ok(())
}

/// The number of columns of the first numeric row.
fn columns(path: &str) -> Result<usize, String> {
    let file = File::open(path).map_err(|e| format!("{path}: {e}"))?;
    for line in BufReader::new(file).split(b'\n') {
        let line = line.map_err(|e| format!("{path}: {e}"))?;
        let text = String::from_utf8_lossy(&line);
        let fields: Vec<&str> = text
            .trim_start_matches('\u{feff}')
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|f| !f.is_empty())
            .collect();
        if !fields.is_empty() && fields.iter().all(|v| v.parse::<f64>().is_ok()) {
            return Ok(fields.len());
        }
    }
    Err(format!("{path}: no numeric rows"))
}

macro_rules! dispatch {
    ($a:expr, $o:expr, $out:expr, $err:expr, $inputs:expr; $($i:literal),*) => {
        match $inputs {
            $( $i => match $a.mfs {
                2 => run::<$i, 2>($a, $o, $out, $err), 3 => run::<$i, 3>($a, $o, $out, $err),
                4 => run::<$i, 4>($a, $o, $out, $err), 5 => run::<$i, 5>($a, $o, $out, $err),
                6 => run::<$i, 6>($a, $o, $out, $err), 7 => run::<$i, 7>($a, $o, $out, $err),
                8 => run::<$i, 8>($a, $o, $out, $err), 9 => run::<$i, 9>($a, $o, $out, $err),
                m => Err(format!("--mfs {m}: supported 2 to 9")),
            }, )*
            n => Err(format!("{}: {n} input columns: supported 1 to 4", $a.data)),
        }
    };
}

/// The command: `args` without the program name; the exit status (0 success, 1 error,
/// 2 usage: a refused option, or an `--out` that cannot be written).
pub fn cli(args: &[String], out: &mut dyn Write, err: &mut dyn Write) -> u8 {
    let a = match parse_args(args) {
        Ok(a) => a,
        Err(e) => return common::usage(&e, out, err),
    };
    // Before any work: the output file is created (and removed again on failure).
    let output = match Output::create(&a.out) {
        Ok(o) => o,
        Err(e) => {
            let _ = writeln!(err, "train_fuzzy: {e}");
            return 2;
        }
    };
    let result = columns(&a.data).and_then(|n| {
        let inputs = n.saturating_sub(1);
        dispatch!(&a, output, out, err, inputs; 1, 2, 3, 4)
    });
    match result {
        Ok(()) => 0,
        Err(e) => {
            let _ = writeln!(err, "train_fuzzy: {e}");
            1
        }
    }
}

#[allow(dead_code)] // the tests include this file as a module and call `cli`
fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    ExitCode::from(cli(&args, &mut std::io::stdout(), &mut std::io::stderr()))
}
