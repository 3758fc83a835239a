//! The examples' command lines, through their binaries: `--help` exits 0 and lists every
//! option; an unknown option exits 2 and names it (issue 22, item 8).

use std::path::PathBuf;
use std::process::Command;

/// Every example and the options its `--help` must list.
const EXAMPLES: &[(&str, &[&str])] = &[
    ("step_experiment", EXPERIMENT),
    ("circle_experiment", EXPERIMENT),
    ("compare", &["--testbed", "--out"]),
    ("sensitivity", &[]),
    ("deck_arm", &["--out"]),
    ("ship_arm", &["--urdf", "--out"]),
    (
        "vessel_arm",
        &[
            "--urdf",
            "--hs",
            "--tp",
            "--heading",
            "--latency",
            "--duration",
            "--mru-noise",
            "--seed",
            "--out",
        ],
    ),
    ("fis_eval", &["<FILE.fis>", "[X]..."]),
    ("study", &["run", "merge"]),
    ("design", &["<PLANT.toml>", "--out", "--threads"]),
    (
        "train_fuzzy",
        &[
            "<DATA.csv>",
            "--check",
            "--out",
            "--mfs",
            "--epochs",
            "--step",
            "--decrease",
            "--increase",
            "--goal",
            "--max-memory",
        ],
    ),
];

/// The step and circle experiments' options (the command-line fuzz draws from them too).
pub(crate) const EXPERIMENT: &[&str] = &[
    "--sample-rate",
    "--plant-step",
    "--stabilizer",
    "--zeta",
    "--omega",
    "--slow-omega",
    "--paper-rate",
    "--structure",
    "--mismatch",
    "--rate",
    "--rate-cutoff",
    "--process-noise",
    "--encoder",
    "--encoder-noise",
    "--joint-rate-noise",
    "--rate-resolution",
    "--noise",
    "--base-bias",
    "--seed",
    "--torque-limit",
    "--rate-limit",
    "--lag",
    "--delay",
    "--friction",
    "--rocking",
    "--sine",
    "--sea",
    "--testbed",
    "--out",
    "--measurements",
];

/// The examples of this test's own profile: `cargo test` builds them beside the test
/// binary, which lives in `target/<profile>/deps/`.
fn examples_dir() -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    Some(exe.parent()?.parent()?.join("examples"))
}

fn run(example: &str, args: &[&str]) -> Option<(i32, String, String)> {
    let bin = examples_dir()?.join(format!("{example}{}", std::env::consts::EXE_SUFFIX));
    if !bin.exists() {
        eprintln!("skipped: {} is not built", bin.display());
        return None;
    }
    let out = Command::new(&bin).args(args).output().unwrap();
    Some((
        out.status.code().expect("exited, not killed"),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    ))
}

#[test]
fn help_exits_0_and_lists_every_option() {
    for (example, options) in EXAMPLES {
        let Some((code, stdout, stderr)) = run(example, &["--help"]) else {
            continue;
        };
        assert_eq!(code, 0, "{example}: {stderr}");
        assert!(stdout.contains("Usage:"), "{example}: {stdout}");
        // Whole words, so that `--rate-cutoff` does not stand for `--rate`.
        for option in *options {
            assert!(
                stdout
                    .split_whitespace()
                    .any(|w| w.trim_end_matches(',') == *option),
                "{example}: {option} missing\n{stdout}"
            );
        }
    }
}

#[test]
fn an_unknown_option_exits_2_naming_it() {
    for (example, _) in EXAMPLES {
        let Some((code, stdout, stderr)) = run(example, &["--bogus"]) else {
            continue;
        };
        assert_eq!(code, 2, "{example}: {stdout}{stderr}");
        assert!(stderr.contains("--bogus"), "{example}: {stderr}");
        assert!(stdout.is_empty(), "{example} ran: {stdout}");
    }
}

/// Issue 24: refusals that name the option and come before any work (the study would
/// take seconds and print its table).
#[test]
fn bad_values_exit_2_naming_the_option_before_any_work() {
    let cases: &[(&str, &[&str], &str)] = &[
        ("step_experiment", &["--zeta", "-1"], "--zeta"),
        (
            "circle_experiment",
            &["--stabilizer", "pole", "--omega", "0"],
            "--omega",
        ),
        ("step_experiment", &["--omega", "3"], "--omega"),
        (
            "step_experiment",
            &["--torque-limit", "NaN"],
            "--torque-limit",
        ),
        ("step_experiment", &["--out", "/dev/null/x"], "/dev/null/x"),
        (
            "step_experiment",
            &["--joint-rate-noise", "-1"],
            "--joint-rate-noise",
        ),
        (
            "step_experiment",
            &["--rate-resolution", "0"],
            "--rate-resolution",
        ),
        ("compare", &["--out", "/dev/null/x"], "/dev/null/x"),
        ("deck_arm", &["--out", "/dev/null/x"], "/dev/null/x"),
        ("ship_arm", &["--out", "/dev/null/x"], "/dev/null/x"),
        (
            "ship_arm",
            &["--urdf", "/nonexistent-basedamp"],
            "/nonexistent-basedamp/ur5_robot.urdf",
        ),
        ("train_fuzzy", &["data.csv", "--out", ""], "--out"),
        ("fis_eval", &["a.fis", "--bogus"], "--bogus"),
        ("study", &["run", "--shard", "5/4"], "5/4"),
        ("study", &["run", "--controllers", "undamped,pid"], "'pid'"),
        ("study", &["run", "--hs", "0.1,-1"], "hs"),
        ("study", &["run", "--duration", "3e5"], "plant steps"),
        (
            "design",
            &["/nonexistent-basedamp.toml"],
            "/nonexistent-basedamp.toml",
        ),
    ];
    for (example, args, needle) in cases {
        let Some((code, stdout, stderr)) = run(example, args) else {
            continue;
        };
        assert_eq!(code, 2, "{example} {args:?}: {stdout}{stderr}");
        assert!(stderr.contains(needle), "{example} {args:?}: {stderr}");
        assert!(!stderr.contains("Os {"), "{example} {args:?}: {stderr}");
        assert!(stdout.is_empty(), "{example} {args:?} ran: {stdout}");
    }
    if let Some((_, _, stderr)) = run("ship_arm", &["--urdf", "/nonexistent-basedamp"]) {
        assert!(
            stderr.contains("No such file"),
            "not a not-found error: {stderr}"
        );
    }
}

/// Issue 24, the logs: `--measurements` adds what the controller saw to the CSVs, a rocking
/// truth plant's every base DOF is written (its rocking angle moves), and `compare` writes
/// each of its runs.
#[test]
fn the_csvs_hold_what_the_controller_saw_and_every_truth_dof() {
    let dir = std::env::temp_dir().join(format!("basedamp-logs-{}", std::process::id()));
    let out = dir.join("step");
    let args = [
        "--rocking",
        "3",
        "--testbed",
        "--measurements",
        "--out",
        out.to_str().unwrap(),
    ];
    let Some((code, stdout, stderr)) = run("step_experiment", &args) else {
        return;
    };
    assert_eq!(code, 0, "{stdout}{stderr}");
    let read = |file: &str| std::fs::read_to_string(out.join(file)).unwrap();
    let header = |text: &str| text.lines().next().unwrap().to_string();
    let with = read("with_stabilizer.csv");
    for column in [
        "q_m1 (rad)",
        "qd_m2 (rad/s)",
        "x_b_c1 (m|rad)",
        "xd_b_err1 (m/s|rad/s)",
    ] {
        assert!(
            header(&with).contains(column),
            "{column}: {}",
            header(&with)
        );
    }
    let truth = read("truth_with_stabilizer.csv");
    let names: Vec<String> = header(&truth).split(',').map(str::to_string).collect();
    let rocking = names.iter().position(|h| h == "x_b2 (m|rad)").unwrap();
    let peak = truth
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .nth(rocking)
                .unwrap()
                .parse::<f64>()
                .unwrap()
                .abs()
        })
        .fold(0.0, f64::max);
    assert!(peak > 1e-3, "rocking peak {peak} rad");
    // The controller models the translation only: it sees no rocking (empty cells).
    let seen = names.iter().position(|h| h == "x_b_c2 (m|rad)").unwrap();
    assert!(
        truth
            .lines()
            .skip(1)
            .all(|l| l.split(',').nth(seen) == Some(""))
    );

    let out = dir.join("compare");
    let Some((code, stdout, stderr)) = run("compare", &["--out", out.to_str().unwrap()]) else {
        return;
    };
    assert_eq!(code, 0, "{stdout}{stderr}");
    let runs: Vec<String> = std::fs::read_dir(out.join("runs"))
        .unwrap()
        .map(|f| f.unwrap().file_name().into_string().unwrap())
        .collect();
    for experiment in [
        "step--",
        "circle--",
        "circle3--",
        "hold+5mm--",
        "hold-5mm--",
    ] {
        assert!(
            runs.iter().any(|f| f.starts_with(experiment)),
            "{experiment}: {runs:?}"
        );
    }
    assert!(
        runs.contains(&"step--composite-stabilizer-zeta-0.3.csv".to_string()),
        "{runs:?}"
    );
    let none = std::fs::read_to_string(out.join("runs/step--no-damping.csv")).unwrap();
    assert_eq!(none.lines().count(), 1 + 10_001);
    assert!(header(&none).contains("xd_b_c1"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `design PLANT.toml` prints the achievability table, the tuned gains per family, the
/// comparison with the tuned controllers and the recommendation, each with numbers, and
/// writes the tuning's CSV and plots (Table 1's file, cut to 0.6 s runs and a short search).
#[test]
fn design_prints_achievability_tuned_gains_and_the_comparison_with_numbers() {
    let plants = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/plants");
    let text = std::fs::read_to_string(format!("{plants}/table1.toml")).unwrap();
    let mut cut = String::new();
    for line in text.lines() {
        let line = match line.split_whitespace().next() {
            Some("duration") => "duration = 0.6",
            Some("settle") => "settle = 0.2",
            Some("seeds") => "seeds = 1",
            Some("start_points") => "start_points = 2",
            Some("max_iterations") => "max_iterations = 3",
            Some("families") => "families = [\"stabilizer\", \"lqr\"]",
            _ => line,
        };
        cut.push_str(line);
        cut.push('\n');
    }
    let dir = std::env::temp_dir().join(format!("basedamp-design-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("table1.toml");
    std::fs::write(&file, cut).unwrap();
    let out = dir.join("out");
    let args = [file.to_str().unwrap(), "--out", out.to_str().unwrap()];
    let Some((code, stdout, stderr)) = run("design", &args) else {
        return;
    };
    assert_eq!(code, 0, "{stdout}{stderr}");
    let after = |header: &str| -> Vec<&str> {
        let at = stdout
            .find(header)
            .unwrap_or_else(|| panic!("no '{header}': {stdout}"));
        stdout[at..].lines().skip(1).collect()
    };
    let numbers = |line: &str| {
        line.split([' ', ',', '='])
            .filter(|w| w.parse::<f64>().is_ok_and(f64::is_finite))
            .count()
    };
    // The achievability table: one base mode, with its frequency, damping, authority.
    let mode = after("achievable base damping at q = [0.40, 0.60] rad")[1];
    assert!(mode.starts_with("1 ") && numbers(mode) >= 6, "{mode}");
    // The tuned gains: both families, with their gains and ratios.
    let rows = after("tuned gains per family");
    for family in ["stabilizer ", "lqr "] {
        let row = rows.iter().find(|l| l.starts_with(family)).unwrap();
        assert!(numbers(row) >= 7, "{row}");
    }
    // The comparison holds the tuned controllers, and a recommendation follows.
    let table = after("robust comparison across the scenarios");
    for name in ["stabilizer_tuned", "lqr_tuned"] {
        let row = table.iter().find(|l| l.starts_with(name)).unwrap();
        assert!(numbers(row) >= 5, "{row}");
    }
    assert!(stdout.contains("recommendation: "), "{stdout}");
    for f in ["achievability.svg", "tuning.csv", "pareto.svg", "runs.csv"] {
        assert!(std::fs::metadata(out.join(f)).unwrap().len() > 0, "{f}");
    }
    let csv = std::fs::read_to_string(out.join("tuning.csv")).unwrap();
    assert!(csv.starts_with("family,gains,cost,base_ratio"));
    let _ = std::fs::remove_dir_all(&dir);
}
