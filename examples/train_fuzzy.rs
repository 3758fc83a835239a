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

use basedamp::fuzzy::anfis::{
    AnfisOptions, Dataset, EpochObserver, EpochReport, MAX_EPOCHS, Pass, Progress, train,
};
use basedamp::fuzzy::{FuzzyError, Tsk};
use basedamp::integrate::Flow;
use std::fs::File;
use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

const USAGE: &str = "usage: train_fuzzy DATA.csv [--mfs 5] [--epochs 50] [--out FILE.fis] \
    [--check CHECK.csv] [--step 0.01] [--decrease 0.9] [--increase 1.1] [--goal 0]";

struct Args {
    data: String,
    check: Option<String>,
    out: String,
    mfs: usize,
    options: AnfisOptions,
    /// The text given for each numeric option, for messages.
    given: Vec<(&'static str, String)>,
}

/// `flag value` as a whole number in `range`.
fn whole(flag: &str, v: &str, range: std::ops::RangeInclusive<usize>) -> Result<usize, String> {
    v.parse::<usize>()
        .ok()
        .filter(|n| range.contains(n))
        .ok_or_else(|| {
            format!(
                "{flag} {v}: expected a whole number from {} to {}",
                range.start(),
                range.end()
            )
        })
}

fn parse_args(args: &[String]) -> Result<Args, String> {
    let mut it = args.iter();
    let mut a = Args {
        data: String::new(),
        check: None,
        out: "trained.fis".into(),
        mfs: 5,
        options: AnfisOptions {
            epochs: 50,
            ..Default::default()
        },
        given: Vec::new(),
    };
    while let Some(arg) = it.next() {
        let flag = arg.as_str();
        let mut value = || it.next().ok_or(format!("{flag} needs a value"));
        let number = |v: &String| {
            v.parse::<f64>()
                .map_err(|_| format!("{flag} {v}: expected a number"))
        };
        match flag {
            "--mfs" => a.mfs = whole(flag, value()?, 2..=9)?,
            "--epochs" => a.options.epochs = whole(flag, value()?, 1..=MAX_EPOCHS)?,
            "--step" | "--decrease" | "--increase" | "--goal" => {
                let v = value()?;
                let x = number(v)?;
                let (name, field) = match flag {
                    "--step" => ("--step", &mut a.options.initial_step),
                    "--decrease" => ("--decrease", &mut a.options.step_decrease),
                    "--increase" => ("--increase", &mut a.options.step_increase),
                    _ => ("--goal", &mut a.options.error_goal),
                };
                *field = x;
                a.given.push((name, v.clone()));
            }
            "--out" => a.out = value()?.clone(),
            "--check" => a.check = Some(value()?.clone()),
            "-h" | "--help" => return Err(String::new()),
            f if f.starts_with("--") => return Err(format!("unknown option {f}")),
            f if !a.data.is_empty() => {
                return Err(format!(
                    "a second data file '{f}' (the first is '{}'); checking data goes after --check",
                    a.data
                ));
            }
            f => a.data = f.to_string(),
        }
    }
    if a.data.is_empty() {
        return Err("no data file given".into());
    }
    a.options.validate().map_err(|e| option_message(&a, e))?;
    Ok(a)
}

/// An invalid option, named as the command line names it, with the value as given.
fn option_message(a: &Args, e: FuzzyError) -> String {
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
    let given = a.given.iter().rev().find(|(f, _)| *f == flag);
    let value = given.map_or_else(|| p.value.to_string(), |(_, v)| v.clone());
    let default = if given.is_none() {
        " (the default)"
    } else {
        ""
    };
    format!("{flag} {value}{default}: must be {}", p.expected)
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
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<(), String> {
    let output = Output::create(&a.out)?;
    let data = load::<I>(&a.data)?;
    let check = a.check.as_deref().map(load::<I>).transpose()?;
    let initial = Tsk::<I, M>::grid(data.ranges()).map_err(|e| format!("{}: {e}", a.data))?;
    let observer = Report {
        out,
        err: &mut *err,
        last: Instant::now(),
    };
    let result =
        train(&initial, &data, check.as_ref(), &a.options, observer).map_err(|e| e.to_string())?;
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
    ($a:expr, $out:expr, $err:expr, $inputs:expr; $($i:literal),*) => {
        match $inputs {
            $( $i => match $a.mfs {
                2 => run::<$i, 2>($a, $out, $err), 3 => run::<$i, 3>($a, $out, $err),
                4 => run::<$i, 4>($a, $out, $err), 5 => run::<$i, 5>($a, $out, $err),
                6 => run::<$i, 6>($a, $out, $err), 7 => run::<$i, 7>($a, $out, $err),
                8 => run::<$i, 8>($a, $out, $err), 9 => run::<$i, 9>($a, $out, $err),
                m => Err(format!("--mfs {m}: supported 2 to 9")),
            }, )*
            n => Err(format!("{}: {n} input columns: supported 1 to 4", $a.data)),
        }
    };
}

/// The command: `args` without the program name; the exit status.
pub fn cli(args: &[String], out: &mut dyn Write, err: &mut dyn Write) -> u8 {
    let result = parse_args(args).and_then(|a| {
        let inputs = columns(&a.data)?.saturating_sub(1);
        dispatch!(&a, out, err, inputs; 1, 2, 3, 4)
    });
    match result {
        Ok(()) => 0,
        Err(e) if e.is_empty() => {
            let _ = writeln!(out, "{USAGE}");
            0
        }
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
