//! Train a first-order TSK system by ANFIS on a CSV of rows `x1,...,xI,y`.
//!
//! ```sh
//! cargo run --release --example train_fuzzy -- DATA.csv --mfs 5 --epochs 50 --out FILE.fis \
//!     [--check CHECK.csv] [--step 0.01] [--decrease 0.9] [--increase 1.1] [--goal 0]
//! ```
//!
//! The initial system is MATLAB genfis1's grid partition over the data's range; one line is
//! printed per epoch and the best system is written as `.fis`. Supports 1 to 4 inputs and
//! 2 to 9 membership functions per input.

use basedamp::fuzzy::Tsk;
use basedamp::fuzzy::anfis::{AnfisOptions, Dataset, EpochReport, train};
use basedamp::integrate::Flow;
use std::process::ExitCode;

struct Args {
    data: String,
    check: Option<String>,
    out: String,
    mfs: usize,
    options: AnfisOptions,
}

fn parse_args() -> Result<Args, String> {
    let mut it = std::env::args().skip(1);
    let mut a = Args {
        data: String::new(),
        check: None,
        out: "trained.fis".into(),
        mfs: 5,
        options: AnfisOptions {
            epochs: 50,
            ..Default::default()
        },
    };
    let num = |v: Option<String>, flag: &str| -> Result<f64, String> {
        v.ok_or(format!("{flag} needs a value"))?
            .parse()
            .map_err(|_| format!("{flag} needs a number"))
    };
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--mfs" => a.mfs = num(it.next(), "--mfs")? as usize,
            "--epochs" => a.options.epochs = num(it.next(), "--epochs")? as usize,
            "--step" => a.options.initial_step = num(it.next(), "--step")?,
            "--decrease" => a.options.step_decrease = num(it.next(), "--decrease")?,
            "--increase" => a.options.step_increase = num(it.next(), "--increase")?,
            "--goal" => a.options.error_goal = num(it.next(), "--goal")?,
            "--out" => a.out = it.next().ok_or("--out needs a path")?,
            "--check" => a.check = Some(it.next().ok_or("--check needs a path")?),
            "-h" | "--help" => return Err(String::new()),
            f if f.starts_with("--") => return Err(format!("unknown option {f}")),
            f => a.data = f.to_string(),
        }
    }
    if a.data.is_empty() {
        return Err("no data file given".into());
    }
    Ok(a)
}

fn load<const I: usize>(path: &str) -> Result<Dataset<I>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    Dataset::from_csv(&text).map_err(|e| format!("{path}: {e}"))
}

fn run<const I: usize, const M: usize>(a: &Args) -> Result<(), String> {
    let data = load::<I>(&a.data)?;
    let check = a.check.as_deref().map(load::<I>).transpose()?;
    let ranges = data.ranges();
    let initial = Tsk::<I, M>::grid(ranges).map_err(|e| e.to_string())?;
    let result = train(
        &initial,
        &data,
        check.as_ref(),
        &a.options,
        |r: &EpochReport| {
            match r.checking_rmse {
                Some(c) => println!("{} {:.6e} {:.6e}", r.epoch, r.training_rmse, c),
                None => println!("{} {:.6e}", r.epoch, r.training_rmse),
            }
            Flow::Continue
        },
    )
    .map_err(|e| e.to_string())?;
    let mut best = result.system;
    let (lo, hi) = data
        .targets()
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), y| {
            (l.min(*y), h.max(*y))
        });
    best.set_output_range([lo, hi]);
    std::fs::write(&a.out, best.to_fis()).map_err(|e| format!("{}: {e}", a.out))?;
    eprintln!(
        "best epoch {} ({:?}); wrote {}",
        result.best_epoch, result.termination, a.out
    );
    Ok(())
}

fn columns(path: &str) -> Result<usize, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    text.lines()
        .map(|l| {
            l.split(|c: char| c == ',' || c.is_whitespace())
                .filter(|f| !f.is_empty())
                .collect::<Vec<_>>()
        })
        .find(|f| !f.is_empty() && f.iter().all(|v| v.parse::<f64>().is_ok()))
        .map(|f| f.len())
        .ok_or(format!("{path}: no numeric rows"))
}

macro_rules! dispatch {
    ($a:expr, $inputs:expr; $($i:literal),*) => {
        match $inputs {
            $( $i => match $a.mfs {
                2 => run::<$i, 2>($a), 3 => run::<$i, 3>($a), 4 => run::<$i, 4>($a), 5 => run::<$i, 5>($a),
                6 => run::<$i, 6>($a), 7 => run::<$i, 7>($a), 8 => run::<$i, 8>($a), 9 => run::<$i, 9>($a),
                m => Err(format!("--mfs {m}: supported 2 to 9")),
            }, )*
            n => Err(format!("{n} input columns: supported 1 to 4")),
        }
    };
}

fn main() -> ExitCode {
    let result = parse_args().and_then(|a| {
        let inputs = columns(&a.data)?.saturating_sub(1);
        dispatch!(&a, inputs; 1, 2, 3, 4)
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.is_empty() => {
            println!(
                "usage: train_fuzzy DATA.csv [--mfs 5] [--epochs 50] [--out FILE.fis] [--check CHECK.csv] [--step 0.01] [--decrease 0.9] [--increase 1.1] [--goal 0]"
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("train_fuzzy: {e}");
            ExitCode::FAILURE
        }
    }
}
