//! Train a first-order TSK system by ANFIS on a CSV of rows `x1,...,xI,y`.
//!
//! ```sh
//! cargo run --release --example train_fuzzy -- DATA.csv --mfs 5 --epochs 50 --out FILE.fis \
//!     [--check CHECK.csv] [--step 0.01] [--decrease 0.9] [--increase 1.1] [--goal 0]
//! ```
//!
//! The initial system is MATLAB genfis1's grid partition over the data's range; one line is
//! printed per epoch, and a progress bar with the time left goes to standard error when
//! it is a terminal. The best system is written as `.fis`, its variables named by the
//! CSV's header when it has one, through a temporary file beside the target renamed over
//! it (a symbolic link is written through; a device, FIFO, socket or folder at `--out` is
//! refused before training). The data are read line by line and held once, as numbers.
//! Supports 1 to 4 inputs and 2 to 9 membership functions per input; a system whose
//! training would hold more than `--max-memory` is refused before training.

// By path, so that the tests that include this file as a module find it too.
#[path = "common/mod.rs"]
mod common;

use basedamp::fuzzy::anfis::{
    AnfisOptions, Dataset, EpochObserver, EpochReport, MAX_EPOCHS, Pass, Progress, csv_columns,
    train,
};
use basedamp::fuzzy::{FuzzyError, Tsk};
use basedamp::integrate::Flow;
use clap::error::ErrorKind;
use clap::{CommandFactory, Parser};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::fs::File;
use std::io::{BufReader, Write};
use std::path::Path;
use std::process::ExitCode;
use std::time::Duration;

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

/// A memory limit in MiB: a whole number from 1 to the most MiB a `u64` of bytes counts.
fn mebibytes(v: &str) -> Result<u64, String> {
    const MOST: u64 = u64::MAX >> 20;
    v.parse::<u64>()
        .ok()
        .filter(|n| (1..=MOST).contains(n))
        .ok_or_else(|| format!("expected a whole number of MiB from 1 to {MOST}"))
}

/// A path that is not empty (`--out ''` names no file).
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
pub struct Args {
    /// Training data: CSV rows x1,...,xI,y, in the variables' own units (a header row
    /// names the variables).
    #[arg(value_name = "DATA.csv")]
    pub data: String,
    /// Checking data, the same columns: the best system is the one of least checking error
    /// [default: none: the training error].
    #[arg(long, value_name = "CHECK.csv")]
    pub check: Option<String>,
    /// Where the trained system goes, as .fis: replaced whole once training is done (a
    /// symbolic link is written through); checked before training, and refused if it is a
    /// folder, device, FIFO or socket.
    #[arg(long, value_name = "FILE.fis", default_value = "trained.fis", value_parser = file)]
    pub out: String,
    /// Membership functions per input (count, 2 to 9).
    #[arg(long, value_name = "N", default_value_t = 5, value_parser = mfs)]
    pub mfs: usize,
    /// Training epochs (count, 1 to 1000000).
    #[arg(long, value_name = "N", default_value_t = 50, value_parser = epochs)]
    pub epochs: usize,
    /// Initial step size of the gradient pass (in the premise parameters' units).
    #[arg(long, value_name = "S", value_parser = number,
        default_value_t = AnfisOptions::default().initial_step)]
    pub step: f64,
    /// Factor on the step after two oscillations of the error (dimensionless, in (0, 1]).
    #[arg(long, value_name = "F", value_parser = number,
        default_value_t = AnfisOptions::default().step_decrease)]
    pub decrease: f64,
    /// Factor on the step after four decreases of the error (dimensionless, at least 1).
    #[arg(long, value_name = "F", value_parser = number,
        default_value_t = AnfisOptions::default().step_increase)]
    pub increase: f64,
    /// Training stops once the training RMSE is at most this (the output's unit).
    #[arg(long, value_name = "E", value_parser = number,
        default_value_t = AnfisOptions::default().error_goal)]
    pub goal: f64,
    /// The most memory training may hold (MiB); a larger problem is refused before training.
    #[arg(long, value_name = "MIB", value_parser = mebibytes,
        default_value_t = AnfisOptions::default().max_bytes >> 20)]
    pub max_memory: u64,
}

impl Args {
    /// The training options the command line gives.
    pub fn options(&self) -> AnfisOptions {
        AnfisOptions {
            epochs: self.epochs,
            error_goal: self.goal,
            initial_step: self.step,
            step_decrease: self.decrease,
            step_increase: self.increase,
            max_bytes: self.max_memory << 20,
        }
    }
}

/// Parse and check the command line (`args` without the program name): the arguments, or
/// clap's help or refusal (exit 2 naming the option).
pub fn parse_args(args: &[String]) -> Result<Args, clap::Error> {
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

/// Epoch lines on standard output; progress on a bar on standard error (hidden when that
/// is not a terminal), in rows of all passes of all epochs, with the time left.
struct Report<'a> {
    out: &'a mut dyn Write,
    bar: ProgressBar,
    /// Rows one epoch goes through: least squares, error (training and checking), gradient.
    per_epoch: u64,
    training: u64,
    /// In the error pass: whether on the checking rows, and the rows done.
    error: Option<(bool, u64)>,
}

impl<'a> Report<'a> {
    fn new(
        out: &'a mut dyn Write,
        target: ProgressDrawTarget,
        epochs: usize,
        training: usize,
        checking: usize,
    ) -> Self {
        let (training, checking) = (training as u64, checking as u64);
        let per_epoch = 3 * training + checking;
        let bar =
            ProgressBar::with_draw_target(Some(per_epoch.saturating_mul(epochs as u64)), target);
        bar.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:30}] {percent:>3}% {msg}, {eta} left",
            )
            .expect("a valid template")
            .progress_chars("=> "),
        );
        // Redrawn on a timer, so that a pass that is slow between rows still shows time
        // passing.
        bar.enable_steady_tick(Duration::from_millis(250));
        Self {
            out,
            bar,
            per_epoch,
            training,
            error: None,
        }
    }
}

impl EpochObserver for Report<'_> {
    fn observe(&mut self, r: &EpochReport) -> Flow {
        // Above the bar, not through it.
        self.bar.suspend(|| {
            let _ = match r.checking_rmse {
                Some(c) => writeln!(self.out, "{} {:.6e} {:.6e}", r.epoch, r.training_rmse, c),
                None => writeln!(self.out, "{} {:.6e}", r.epoch, r.training_rmse),
            };
        });
        self.bar.set_position(self.per_epoch * r.epoch as u64);
        Flow::Continue
    }

    fn progress(&mut self, p: &Progress) {
        let (t, done) = (self.training, p.done as u64);
        let checking = self.per_epoch - 3 * t;
        // The error pass runs over the training rows, then over the checking rows: a count
        // that starts again (or another total) is the checking data's.
        let on_checking = p.pass == Pass::Error
            && match self.error {
                Some((checking, last)) => checking || done <= last || p.total as u64 != t,
                None => p.total as u64 != t,
            };
        self.error = (p.pass == Pass::Error).then_some((on_checking, done));
        let (before, pass) = match p.pass {
            Pass::LeastSquares => (0, "least squares"),
            Pass::Error if on_checking => (2 * t, "checking error"),
            Pass::Error => (t, "error"),
            Pass::Gradient => (2 * t + checking, "gradient"),
        };
        let epoch = p.epoch.saturating_sub(1) as u64;
        self.bar
            .set_position(self.per_epoch * epoch + before + done);
        self.bar.set_message(format!("epoch {} {pass}", p.epoch));
    }
}

impl Drop for Report<'_> {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}

fn run<const I: usize, const M: usize>(
    a: &Args,
    bar: ProgressDrawTarget,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<(), String> {
    let data = load::<I>(&a.data)?;
    let check = a.check.as_deref().map(load::<I>).transpose()?;
    let initial = Tsk::<I, M>::grid(data.ranges()).map_err(|e| format!("{}: {e}", a.data))?;
    let checking = check.as_ref().map_or(0, Dataset::len);
    let observer = Report::new(out, bar, a.epochs, data.len(), checking);
    let result =
        train(&initial, &data, check.as_ref(), &a.options(), observer).map_err(|e| match e {
            FuzzyError::MemoryLimit { .. } => format!("{e} (--max-memory, in MiB)"),
            e => e.to_string(),
        })?;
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
    common::write_atomically(Path::new(&a.out), text.as_bytes())
        .map_err(|e| format!("--out {}: {e}", a.out))?;
    let _ = writeln!(
        err,
        "best epoch {} ({:?}); wrote {}",
        result.best_epoch, result.termination, a.out
    );
    Ok(())
}

/// The number of columns of the first numeric row, as the reader splits it.
fn columns(path: &str) -> Result<usize, String> {
    let file = File::open(path).map_err(|e| format!("{path}: {e}"))?;
    csv_columns(BufReader::new(file))
        .map_err(|e| format!("{path}: {e}"))?
        .ok_or_else(|| format!("{path}: no numeric rows"))
}

macro_rules! dispatch {
    ($a:expr, $rest:tt, $inputs:expr; $($i:literal),*) => {
        match $inputs {
            $( $i => match $a.mfs {
                2 => run::<$i, 2> $rest, 3 => run::<$i, 3> $rest, 4 => run::<$i, 4> $rest,
                5 => run::<$i, 5> $rest, 6 => run::<$i, 6> $rest, 7 => run::<$i, 7> $rest,
                8 => run::<$i, 8> $rest, 9 => run::<$i, 9> $rest,
                m => Err(format!("--mfs {m}: supported 2 to 9")),
            }, )*
            n => Err(format!("{}: {n} input columns: supported 1 to 4", $a.data)),
        }
    };
}

/// The command, without its progress bar: `args` without the program name; the exit
/// status (0 success, 1 error, 2 usage: a refused option, or an `--out` that cannot be
/// written).
pub fn cli(args: &[String], out: &mut dyn Write, err: &mut dyn Write) -> u8 {
    command(args, ProgressDrawTarget::hidden(), out, err)
}

/// [`cli`], the progress bar drawn on `bar` (standard error when run as the program).
fn command(
    args: &[String],
    bar: ProgressDrawTarget,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> u8 {
    let a = match parse_args(args) {
        Ok(a) => a,
        Err(e) => return common::usage(&e, out, err),
    };
    // Before any work: a file can be written where --out points (nothing is left there).
    if let Err(e) = common::check_output_file(Path::new(&a.out)) {
        let _ = writeln!(err, "train_fuzzy: --out {}: {e}", a.out);
        return 2;
    }
    let result = columns(&a.data).and_then(|n| {
        let inputs = n.saturating_sub(1);
        dispatch!(&a, (&a, bar, out, err), inputs; 1, 2, 3, 4)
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
    let (mut out, mut err) = (std::io::stdout(), std::io::stderr());
    // Hidden by indicatif when standard error is not a terminal.
    let bar = ProgressDrawTarget::stderr();
    ExitCode::from(command(&args, bar, &mut out, &mut err))
}
