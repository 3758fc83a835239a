//! A study's per-run CSV is the same bytes on 1 thread, on 2 threads, and from 4 shards
//! merged; what is refused is refused before any run, naming the input.

use basedamp::study::{
    Axis, Experiment, Limits, Outcome, RunTable, Scenario, ScenarioSpace, Shard, StudyError,
    StudyOptions, merge_csv, run_study,
};
use std::sync::atomic::{AtomicUsize, Ordering};

pub use crate::support::{table1_plant as table1, table1_step_study as step_study};

pub fn space(seeds: usize) -> ScenarioSpace {
    ScenarioSpace::new(
        vec![
            Axis::labels("controller", &["undamped", "stabilizer", "lqr"]).unwrap(),
            Axis::numbers("hs", &[0.02, 0.1]).unwrap(),
        ],
        seeds,
        7,
    )
    .unwrap()
}

fn csv_with(study: &dyn Experiment, space: &ScenarioSpace, threads: usize, shard: Shard) -> String {
    let options = StudyOptions {
        threads,
        shard,
        ..StudyOptions::default()
    };
    run_study(space, study, &options, &|| {}).unwrap().csv()
}

#[test]
fn one_thread_two_threads_and_four_shards_merged_give_the_same_csv() {
    let study = step_study(0.4);
    let space = space(3);
    let one = csv_with(&study, &space, 1, Shard::default());
    let two = csv_with(&study, &space, 2, Shard::default());
    assert_eq!(one, two);
    let shards: Vec<String> = (1..=4)
        .map(|k| csv_with(&study, &space, 2, Shard::new(k, 4).unwrap()))
        .collect();
    // Out of order, as a job array may finish them.
    let order = [&shards[2], &shards[0], &shards[3], &shards[1]];
    let merged = merge_csv(&order.map(|s| s.as_str())).unwrap();
    assert_eq!(merged, one);
    let table = RunTable::parse(&one).unwrap();
    assert_eq!(table.rows().len(), 18);
    // The runs differ (the seeds and levels reach them) and none diverged here.
    let m = table.column("base_rms_1 (m or rad)").unwrap();
    let values: Vec<f64> = table.rows().iter().map(|r| r[m].parse().unwrap()).collect();
    assert!(values.iter().all(|v| v.is_finite() && *v > 0.0));
    let distinct = values
        .iter()
        .enumerate()
        .filter(|(i, v)| values[..*i].iter().all(|w| w != *v))
        .count();
    assert_eq!(distinct, values.len(), "{values:?}");
    // Common random numbers: the same seed index gives the same seed at every grid point.
    let seed = table.column("seed").unwrap();
    assert_eq!(table.rows()[0][seed], table.rows()[3][seed]);
    assert_ne!(table.rows()[0][seed], table.rows()[1][seed]);
}

#[test]
fn the_shards_partition_the_runs() {
    for runs in [0, 1, 7, 18, 1001] {
        for n in [1, 2, 4, 7] {
            let mut next = 0;
            for k in 1..=n {
                let r = Shard::new(k, n).unwrap().range(runs);
                assert_eq!(r.start, next);
                next = r.end;
            }
            assert_eq!(next, runs);
        }
    }
    assert_eq!(Shard::parse("3/4").unwrap(), Shard::new(3, 4).unwrap());
    for bad in ["0/4", "5/4", "a/b", "4", "1/0", "-1/2"] {
        assert!(
            matches!(Shard::parse(bad), Err(StudyError::Shard { ref given }) if given == bad),
            "{bad}"
        );
    }
}

#[test]
fn a_merge_with_a_shard_missing_twice_or_of_another_study_is_refused() {
    let study = step_study(0.05);
    let space = space(1);
    let shards: Vec<String> = (1..=3)
        .map(|k| csv_with(&study, &space, 1, Shard::new(k, 3).unwrap()))
        .collect();
    let err = merge_csv(&[&shards[0], &shards[2]]).unwrap_err();
    assert!(err.to_string().contains("run 2 is missing"), "{err}");
    let err = merge_csv(&[&shards[0], &shards[1], &shards[1], &shards[2]]).unwrap_err();
    assert!(err.to_string().contains("appears twice"), "{err}");
    let other = shards[1].replacen("hs", "tp", 1);
    let err = merge_csv(&[&shards[0], &other, &shards[2]]).unwrap_err();
    assert!(err.to_string().contains("another header"), "{err}");
}

fn refusal(study: &dyn Experiment, space: &ScenarioSpace, limits: Limits) -> StudyError {
    let ran = AtomicUsize::new(0);
    let options = StudyOptions {
        limits,
        ..StudyOptions::default()
    };
    let err = run_study(space, study, &options, &|| {
        ran.fetch_add(1, Ordering::Relaxed);
    })
    .unwrap_err();
    assert_eq!(ran.load(Ordering::Relaxed), 0, "refused before any run");
    err
}

#[test]
fn studies_too_large_or_too_long_are_refused_before_any_run() {
    let study = step_study(0.1);
    // 10⁴ runs' results in 1 MB: too large.
    let big = ScenarioSpace::new(
        vec![Axis::numbers("hs", &[0.01, 0.02, 0.05, 0.1]).unwrap()],
        2500,
        1,
    )
    .unwrap();
    let limits = Limits {
        memory_bytes: 1e6,
        ..Limits::default()
    };
    assert!(matches!(
        refusal(&study, &big, limits),
        StudyError::TooLarge { runs: 10_000, .. }
    ));
    // A run of 2·10⁵ s at 10 kHz: 2·10⁹ plant steps, above 10⁹.
    let long = step_study(2e5);
    let err = refusal(&long, &space(1), Limits::default());
    assert!(
        matches!(err, StudyError::RunTooLong { run: 0, steps, .. } if steps >= 1e9),
        "{err:?}"
    );
}

#[test]
fn unknown_axes_and_values_out_of_range_are_refused_naming_them() {
    let study = step_study(0.1);
    let wind = ScenarioSpace::new(vec![Axis::numbers("wind", &[1.0]).unwrap()], 1, 1).unwrap();
    let err = refusal(&study, &wind, Limits::default());
    assert!(
        matches!(err, StudyError::Axis { ref axis, .. } if axis == "wind"),
        "{err}"
    );
    let lag = ScenarioSpace::new(vec![Axis::numbers("lag", &[0.0, -0.01]).unwrap()], 2, 1).unwrap();
    let err = refusal(&study, &lag, Limits::default());
    let text = basedamp_causes(&err);
    assert!(
        text.contains("run 2") && text.contains("Actuators::lag"),
        "{text}"
    );
    let ghost =
        ScenarioSpace::new(vec![Axis::labels("controller", &["pid"]).unwrap()], 1, 1).unwrap();
    let err = refusal(&study, &ghost, Limits::default());
    assert!(err.to_string().contains("'pid'"), "{err}");
    let delay = ScenarioSpace::new(vec![Axis::numbers("delay", &[1.5]).unwrap()], 1, 1).unwrap();
    assert!(
        refusal(&study, &delay, Limits::default())
            .to_string()
            .contains("whole number")
    );
    // Malformed axes and spaces.
    assert!(Axis::numbers("hs", &[]).is_err());
    assert!(Axis::numbers("hs", &[f64::NAN]).is_err());
    assert!(Axis::labels("controller", &["a,b"]).is_err());
    assert!(Axis::labels("controller", &["a", "a"]).is_err());
    let twice = vec![
        Axis::numbers("hs", &[1.0]).unwrap(),
        Axis::numbers("hs", &[2.0]).unwrap(),
    ];
    assert!(ScenarioSpace::new(twice, 1, 1).is_err());
    assert!(ScenarioSpace::new(vec![], 0, 1).is_err());
    let huge = vec![Axis::numbers("hs", &[1.0; 1 << 16]).unwrap(); 1]
        .into_iter()
        .chain((0..4).map(|i| Axis::numbers(&format!("a{i}"), &[1.0; 1 << 16]).unwrap()))
        .collect();
    assert!(matches!(
        ScenarioSpace::new(huge, 1, 1),
        Err(StudyError::TooManyRuns)
    ));
}

fn basedamp_causes(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut src = e.source();
    while let Some(inner) = src {
        s += ": ";
        s += &inner.to_string();
        src = inner.source();
    }
    s
}

/// An experiment whose runs diverge on odd seed indices: the runner's bookkeeping alone.
struct Toy;

impl Experiment for Toy {
    fn metrics(&self) -> Vec<String> {
        vec!["x (1)".into(), "y (1)".into()]
    }
    fn check_space(&self, _: &ScenarioSpace) -> Result<(), StudyError> {
        Ok(())
    }
    fn plant_steps(&self, _: &Scenario<'_>) -> Result<f64, StudyError> {
        Ok(1.0)
    }
    fn run(&self, s: &Scenario<'_>) -> Result<Outcome, StudyError> {
        let a = s.number("a").unwrap();
        Ok(if s.seed_index % 2 == 1 {
            Outcome::Diverged { time: a }
        } else {
            Outcome::Completed(vec![Some(a * s.seed_index as f64), None])
        })
    }
}

#[test]
fn divergences_and_undefined_metrics_are_written_as_such() {
    let space = ScenarioSpace::new(vec![Axis::numbers("a", &[0.5, 2.0]).unwrap()], 3, 9).unwrap();
    let r = run_study(&space, &Toy, &StudyOptions::default(), &|| {}).unwrap();
    assert_eq!((r.len(), r.diverged()), (6, 2));
    let csv = r.csv();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "run,seed,a,status,diverged_at (s),x (1),y (1)");
    assert!(lines[1].ends_with(",0.5,completed,,0,"), "{}", lines[1]);
    assert!(lines[2].ends_with(",0.5,diverged,0.5,,"), "{}", lines[2]);
    assert!(lines[6].ends_with(",2,completed,,4,"), "{}", lines[6]);
}
