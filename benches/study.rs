//! A 1000-run study of the step experiment on Table 1's test bed under a sea state (timed
//! harness: one study is too long for criterion's repetitions): one thread against two in
//! the same process, the per-run cost in the study against the same runs alone, and the
//! peak memory of a 10⁴-run study. The runs are short (0.1 s, 64 sea components) so that
//! `cargo bench` stays reasonable; a run's memory does not depend on its length (nothing
//! of its samples is kept: tested in `tests/suite/study/metrics.rs`).
//!
//! `cargo bench --bench study` prints the ratios; the figures go in BENCHMARKS.md.

#[path = "support/mod.rs"]
mod support;

use basedamp::study::{Axis, Experiment, Outcome, ScenarioSpace, StudyOptions, run_study};
use std::hint::black_box;
use std::time::Instant;

fn space(seeds: usize) -> ScenarioSpace {
    ScenarioSpace::new(
        vec![
            Axis::labels("controller", &["undamped", "stabilizer"]).unwrap(),
            Axis::numbers("hs", &[0.01, 0.02, 0.05, 0.1, 0.2]).unwrap(),
        ],
        seeds,
        1,
    )
    .unwrap()
}

/// The peak resident memory of this process (kB), from /proc.
fn peak_rss_kb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn timed_study(study: &dyn Experiment, space: &ScenarioSpace, threads: usize) -> (f64, String) {
    let options = StudyOptions {
        threads,
        ..StudyOptions::default()
    };
    let t = Instant::now();
    let r = run_study(space, study, &options, &|| {}).unwrap();
    (t.elapsed().as_secs_f64(), r.csv())
}

fn main() {
    // `cargo bench -- <filter>` and `cargo test --benches` pass arguments: a test run only
    // checks that the harness starts.
    if std::env::args().any(|a| a == "--test" || a == "--list") {
        return;
    }
    let study = support::table1_step_study(0.1);
    let space = space(100);
    assert_eq!(space.runs(), 1000);
    // Warm up (page in the code, the allocator).
    let _ = timed_study(&study, &self::space(2), 2);

    // The same runs alone, one after the other on this thread, without the study.
    let singles: Vec<usize> = (0..space.runs()).step_by(10).collect();
    let t = Instant::now();
    let alone: Vec<Outcome> = singles
        .iter()
        .map(|&r| black_box(study.run(&space.scenario(r)).unwrap()))
        .collect();
    let single = t.elapsed().as_secs_f64() / singles.len() as f64;

    let (one, csv_one) = timed_study(&study, &space, 1);
    let (two, csv_two) = timed_study(&study, &space, 2);
    assert_eq!(csv_one, csv_two, "the same results on 1 and 2 threads");
    // The study's runs are the runs alone.
    let options = StudyOptions {
        threads: 1,
        ..StudyOptions::default()
    };
    let r = run_study(&space, &study, &options, &|| {}).unwrap();
    for (i, &run) in singles.iter().enumerate() {
        let (index, outcome) = r.outcomes().nth(run).unwrap();
        assert_eq!((index, outcome), (run, &alone[i]));
    }
    println!("study/1000_runs_1_thread      {one:8.3} s");
    println!(
        "study/1000_runs_2_threads     {two:8.3} s   speed-up {:.2}x",
        one / two
    );
    println!(
        "study/per_run_in_study        {:8.3} ms  single run {:.3} ms   ratio {:.3}",
        1e3 * one / 1000.0,
        1e3 * single,
        one / 1000.0 / single
    );

    // Peak memory of a 10⁴-run study (runs of two samples: the results are what grows).
    let before = peak_rss_kb();
    let mut study = support::table1_step_study(0.002);
    study.settle = 0.0;
    let big = self::space(1000);
    let options = StudyOptions {
        threads: 2,
        ..StudyOptions::default()
    };
    let r = run_study(&big, &study, &options, &|| {}).unwrap();
    let csv = r.csv();
    let after = peak_rss_kb();
    match (before, after) {
        (Some(b), Some(a)) => println!(
            "study/10000_runs_peak_rss     {:8.1} MB (before the study {:.1} MB; per-run CSV {:.2} MB)",
            a / 1024.0,
            b / 1024.0,
            csv.len() as f64 / 1e6
        ),
        _ => println!("study/10000_runs_peak_rss     (no /proc on this system)"),
    }
}
