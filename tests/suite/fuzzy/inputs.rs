//! Bad inputs to the fuzzy layer (issue 17's table): each gets a typed error that names it,
//! or a documented result; through the public API and the two example commands (included
//! here as modules, and run through their `cli` functions).

use crate::fis_eval;
use crate::train_fuzzy;

use basedamp::control::TrackingController;
use basedamp::fuzzy::anfis::{AnfisOptions, Dataset, train};
use basedamp::fuzzy::{FuzzyError, FuzzyTracking, Linear, Rule, Tsk, fis};
use basedamp::integrate::Flow;
use basedamp::reference::Reference;
use nalgebra::Vector2;
use std::path::{Path, PathBuf};

fn fixture_path(name: &str) -> PathBuf {
    [env!("CARGO_MANIFEST_DIR"), "tests", "fixtures", name]
        .iter()
        .collect()
}

fn fixture(name: &str) -> String {
    std::fs::read_to_string(fixture_path(name)).unwrap()
}

/// A scratch directory of this test binary's own.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("basedamp-fuzzy-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `fis_eval ARGS` with `stdin`: (status, stdout, stderr).
fn fis_eval(args: &[&str], stdin: &str) -> (u8, String, String) {
    let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    let (mut out, mut err) = (Vec::new(), Vec::new());
    let code = fis_eval::cli(&args, &mut stdin.as_bytes(), &mut out, &mut err);
    (
        code,
        String::from_utf8(out).unwrap(),
        String::from_utf8(err).unwrap(),
    )
}

/// `train_fuzzy ARGS`: (status, stdout, stderr).
fn train_fuzzy(args: &[&str]) -> (u8, String, String) {
    let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    let (mut out, mut err) = (Vec::new(), Vec::new());
    let code = train_fuzzy::cli(&args, &mut out, &mut err);
    (
        code,
        String::from_utf8(out).unwrap(),
        String::from_utf8(err).unwrap(),
    )
}

/// Systems on each evaluation path: the separated grid (integer and fractional slopes),
/// rule by rule (mixed functions, a don't-care antecedent, a constant output), 3 inputs.
fn systems() -> (Tsk<2, 5>, Tsk<2, 3>, Tsk<3, 2>) {
    let mut grid = Tsk::<2, 5>::grid([[-1.0, 1.0], [-2.0, 2.0]]).unwrap();
    grid.update_consequents(|k, c| c.constant = 1.0 + k as f64)
        .unwrap();
    (
        grid,
        Tsk::<2, 3>::from_fis(&fixture("mixed.fis")).unwrap(),
        Tsk::<3, 2>::from_fis(&fixture("three_inputs.fis")).unwrap(),
    )
}

#[test]
fn nan_or_infinite_inputs_give_nan_not_a_plausible_output() {
    let (grid, mixed, three) = systems();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for x in [[bad, 0.3], [0.3, bad], [bad, bad]] {
            // Today's behaviour was 0 (the output range's midpoint) or a rule's constant.
            assert!(grid.eval(&x).is_nan(), "grid at {x:?}: {}", grid.eval(&x));
            assert!(
                mixed.eval(&x).is_nan(),
                "mixed at {x:?}: {}",
                mixed.eval(&x)
            );
            let (y, g) = grid.eval_with_gradient(&x);
            assert!(
                y.is_nan() && g.iter().all(|v| v.is_nan()),
                "{x:?}: {y} {g:?}"
            );
            let (y, g) = mixed.eval_with_gradient(&x);
            assert!(
                y.is_nan() && g.iter().all(|v| v.is_nan()),
                "{x:?}: {y} {g:?}"
            );
            assert!(mixed.eval_rule_by_rule(&x).0.is_nan());
        }
        assert!(three.eval(&[0.5, bad, 1.0]).is_nan());
        assert_eq!(
            mixed.checked_eval(&[0.1, bad]).unwrap_err().to_string(),
            format!("input 2 is {bad}: inputs must be finite")
        );
        assert!(matches!(
            three.checked_eval(&[bad, 0.0, 1.0]),
            Err(FuzzyError::NonFiniteInput { input: 1, value }) if value.to_bits() == bad.to_bits()
        ));
    }
    // Finite inputs, however far out, stay finite (the dominant rule).
    assert!(grid.eval(&[1e300, -1e300]).is_finite());
    assert_eq!(grid.checked_eval(&[0.2, 0.1]), Ok(grid.eval(&[0.2, 0.1])));
    // The tracking controller passes the NaN on: its torque cannot look valid.
    let fuzzy = FuzzyTracking {
        joints: [grid.clone(), grid],
        feedforward: true,
    };
    let r = Reference::hold(Vector2::new(0.1, 0.2));
    let u = fuzzy.slow_control(&Vector2::new(f64::NAN, 0.0), &Vector2::zeros(), &r);
    assert!(u[0].is_nan() && u[1].is_finite(), "{u}");
}

#[test]
fn fis_eval_says_where_no_rule_fires() {
    let path = fixture_path("two_by_two.fis");
    let sys = basedamp::fuzzy::DynTsk::from_fis(&fixture("two_by_two.fis")).unwrap();
    // Inside the input ranges some rule fires; far outside every membership underflows.
    assert!(sys.fires(&[0.5, 3.0]));
    assert!(!sys.fires(&[1e200, -1e200]));
    let (code, _, err) = fis_eval(&[path.to_str().unwrap(), "0.5", "3"], "");
    assert_eq!(code, 0);
    assert!(!err.contains("no rule fires"), "{err}");
    let (code, out, err) = fis_eval(&[path.to_str().unwrap()], "0.5 3\n1e200 -1e200\n");
    assert_eq!(code, 0, "{err}");
    // Both rows evaluated; the warning names the second, and the output there is finite.
    let rows: Vec<f64> = out.lines().map(|l| l.parse().unwrap()).collect();
    assert!(rows.len() == 2 && rows[1].is_finite(), "{out}");
    assert!(
        err.contains("line 2: no rule fires") && !err.contains("line 1"),
        "{err}"
    );
}

#[test]
fn fis_eval_refuses_nan_and_infinite_inputs() {
    let path = fixture_path("two_by_two.fis");
    let path = path.to_str().unwrap();
    let (code, out, _) = fis_eval(&[path, "0.5", "3"], "");
    assert_eq!(code, 0);
    let want = Tsk::<2, 2>::from_fis(&fixture("two_by_two.fis"))
        .unwrap()
        .eval(&[0.5, 3.0]);
    assert_eq!(out.trim().parse::<f64>().unwrap(), want);
    for bad in ["NaN", "inf", "-inf"] {
        let (code, out, err) = fis_eval(&[path, bad, "3"], "");
        assert_eq!(code, 1, "{bad}: {out}");
        assert!(out.is_empty());
        assert!(
            err.contains("arguments: input 1 is") && err.contains("must be finite"),
            "{err}"
        );
    }
    // From standard input: the rows before the bad one are evaluated, then the error names
    // the line.
    let (code, out, err) = fis_eval(&[path], "0 1\n\n1 NaN\n2 2\n");
    assert_eq!((code, out.lines().count()), (1, 1), "{out}");
    assert!(err.contains("line 3: input 2 is NaN"), "{err}");
    // Inputs with 3, 2 and 4 functions: the run-time sized system.
    let uneven = fixture_path("uneven.fis");
    let (code, out, err) = fis_eval(&[uneven.to_str().unwrap()], "0.2 1.1 3\n-0.7 0.3 8.5\n");
    assert_eq!(code, 0, "{err}");
    let sys = basedamp::fuzzy::DynTsk::from_fis(&fixture("uneven.fis")).unwrap();
    let got: Vec<f64> = out.lines().map(|l| l.parse().unwrap()).collect();
    assert_eq!(
        got,
        [
            sys.eval(&[0.2, 1.1, 3.0]).unwrap(),
            sys.eval(&[-0.7, 0.3, 8.5]).unwrap()
        ]
    );
    let (code, _, err) = fis_eval(&[uneven.to_str().unwrap(), "0", "inf", "1"], "");
    assert_eq!(code, 1);
    assert!(err.contains("input 2 is inf"), "{err}");
    // Three inputs.
    let three = fixture_path("three_inputs.fis");
    let (code, out, _) = fis_eval(&[three.to_str().unwrap()], "0.2 0.1 3\n");
    assert_eq!(code, 0);
    let sys = Tsk::<3, 2>::from_fis(&fixture("three_inputs.fis")).unwrap();
    assert_eq!(
        out.trim().parse::<f64>().unwrap(),
        sys.eval(&[0.2, 0.1, 3.0])
    );
}

#[test]
fn declared_function_counts_must_match() {
    let good = fixture("two_by_two.fis");
    let bad = good.replacen("NumMFs=2", "NumMFs=7", 2);
    // The first input's count is named: the section, the declared and the found count.
    let e = fis::parse(&bad).unwrap_err();
    assert_eq!(
        e,
        FuzzyError::CountMismatch {
            key: "[Input1] NumMFs".into(),
            declared: 7,
            found: 2
        }
    );
    assert_eq!(e.to_string(), "[Input1] NumMFs=7 but the file has 2");
    let bad = good.replace("NumMFs=4", "NumMFs=3");
    assert!(
        fis::parse(&bad)
            .unwrap_err()
            .to_string()
            .contains("[Output1] NumMFs=3")
    );
    let bad = good.replace("NumRules=4", "NumRules=5");
    assert!(matches!(
        fis::parse(&bad),
        Err(FuzzyError::CountMismatch {
            declared: 5,
            found: 4,
            ..
        })
    ));
    // A count that is not a whole number names its line.
    let bad = good.replacen("NumMFs=2", "NumMFs=-2", 1);
    let line = 1 + good.lines().position(|l| l == "NumMFs=2").unwrap();
    assert!(matches!(fis::parse(&bad), Err(FuzzyError::Parse { line: l, .. }) if l == line));
}

#[test]
fn a_byte_order_mark_is_accepted_and_bad_bytes_name_their_line() {
    let good = fixture("two_by_two.fis");
    let with_bom = format!("\u{feff}{good}");
    let want = Tsk::<2, 2>::from_fis(&good).unwrap();
    assert_eq!(Tsk::<2, 2>::from_fis(&with_bom).unwrap(), want);
    assert_eq!(
        Tsk::<2, 2>::from_fis_bytes(with_bom.as_bytes()).unwrap(),
        want
    );
    // A Latin-1 'é' in the second input's name (line 23).
    let line = 1 + good.lines().position(|l| l == "Name='speed'").unwrap();
    let mut bytes = good.replace("Name='speed'", "Name='vitesse'").into_bytes();
    let at = bytes.windows(7).position(|w| w == b"vitesse").unwrap();
    bytes[at + 1] = 0xe9;
    match fis::parse_bytes(&bytes) {
        Err(FuzzyError::Parse {
            line: l,
            expected,
            found,
        }) => {
            assert_eq!((l, expected.as_str()), (line, "UTF-8 text"));
            assert!(found.contains("0xe9"), "{found}");
        }
        other => panic!("{other:?}"),
    }
    // fis_eval reads bytes: the message names the line.
    let dir = scratch("bytes");
    let path = dir.join("latin1.fis");
    std::fs::write(&path, &bytes).unwrap();
    let (code, _, err) = fis_eval(&[path.to_str().unwrap(), "0", "0"], "");
    assert_eq!(code, 1);
    assert!(
        err.contains(&format!("line {line}: expected UTF-8 text")),
        "{err}"
    );
    let path = dir.join("bom.fis");
    std::fs::write(&path, with_bom).unwrap();
    assert_eq!(fis_eval(&[path.to_str().unwrap(), "0", "0"], "").0, 0);
}

#[test]
fn names_that_would_not_read_back_are_refused() {
    let mut sys = Tsk::<2, 2>::from_fis(&fixture("two_by_two.fis")).unwrap();
    let good = sys.clone();
    sys.name = "two\nlines".into();
    let e = sys.to_fis().unwrap_err();
    assert!(
        matches!(&e, FuzzyError::UnwritableName { owner, name, .. } if owner == "the system" && name == "two\nlines"),
        "{e:?}"
    );
    sys.name = good.name.clone();
    sys.set_names(["a\r".into(), "b".into()], "c".into());
    assert!(sys.to_fis().unwrap_err().to_string().contains("input 1"));
    sys.set_names(["a".into(), "b".into()], "out\tput".into());
    assert!(sys.to_fis().unwrap_err().to_string().contains("the output"));
    // What is accepted reads back: quotes, '=', ':' and spaces in variable names.
    sys.set_names(["it's x".into(), " = [b] ".into()], "y: out".into());
    let back = Tsk::<2, 2>::from_fis(&sys.to_fis().unwrap()).unwrap();
    assert_eq!(back, sys);
}

#[test]
fn structure_errors_are_typed() {
    let (_, mixed, _) = systems();
    let rule = |antecedent, consequent, weight| Rule {
        antecedent,
        consequent,
        weight,
    };
    let build = |rules: Vec<Rule<2>>, consequents: Vec<Linear<2>>| {
        let n = consequents.len();
        Tsk::new(
            "t",
            mixed.inputs().clone(),
            "y",
            [-1.0, 1.0],
            (0..n).map(|k| format!("c{k}")).collect(),
            consequents,
            rules,
        )
    };
    let one = vec![Linear::ZERO];
    assert_eq!(
        build(vec![rule([Some(3), None], 0, 1.0)], one.clone()).unwrap_err(),
        FuzzyError::RuleAntecedent {
            rule: 1,
            input: 1,
            function: 4,
            available: 3
        }
    );
    assert_eq!(
        build(
            vec![rule([None, None], 0, 1.0), rule([None, None], 1, 1.0)],
            one.clone()
        )
        .unwrap_err(),
        FuzzyError::RuleConsequent {
            rule: 2,
            consequent: 2,
            available: 1
        }
    );
    assert!(matches!(
        build(vec![rule([None, None], 0, f64::NAN)], one.clone()),
        Err(FuzzyError::RuleWeight { rule: 1, weight }) if weight.is_nan()
    ));
    assert_eq!(
        build(Vec::new(), one).unwrap_err(),
        FuzzyError::NoRules {
            rules: 0,
            consequents: 1
        }
    );
    assert_eq!(
        Tsk::<2, 1>::grid([[0.0, 1.0]; 2]).unwrap_err(),
        FuzzyError::GridTooSmall { functions: 1 }
    );
    assert_eq!(
        Tsk::<2, 3>::grid([[0.0, 1.0], [1.0, 1.0]]).unwrap_err(),
        FuzzyError::InvalidRange {
            variable: "input 2".into(),
            range: [1.0, 1.0]
        }
    );
    let mut sys = mixed.clone();
    assert!(matches!(
        sys.set_output_range([f64::NAN, 1.0]),
        Err(FuzzyError::InvalidRange { .. })
    ));
    assert!(sys.set_membership(2, 0, sys.inputs()[0].mfs[0]).is_err());
    assert_eq!(sys, mixed);
    let fuzzy_type = fixture("two_by_two.fis").replace("Type='sugeno'", "Type='mamdani'");
    assert_eq!(
        Tsk::<2, 2>::from_fis(&fuzzy_type).unwrap_err(),
        FuzzyError::Unsupported {
            key: "Type",
            value: "mamdani".into(),
            supported: "'sugeno' systems"
        }
    );
}

#[test]
fn invalid_anfis_options_have_their_own_error() {
    let data = Dataset::new(
        (0..60).map(|k| [k as f64 / 60.0, (k % 7) as f64]).collect(),
        (0..60).map(|k| (k as f64).sin()).collect(),
    )
    .unwrap();
    let initial = Tsk::<2, 2>::grid(data.ranges()).unwrap();
    let base = AnfisOptions::default();
    for (options, name) in [
        (AnfisOptions { epochs: 0, ..base }, "AnfisOptions::epochs"),
        (
            AnfisOptions {
                epochs: usize::MAX,
                ..base
            },
            "AnfisOptions::epochs",
        ),
        (
            AnfisOptions {
                initial_step: f64::NAN,
                ..base
            },
            "AnfisOptions::initial_step",
        ),
        (
            AnfisOptions {
                step_decrease: 5.0,
                ..base
            },
            "AnfisOptions::step_decrease",
        ),
        (
            AnfisOptions {
                step_increase: 0.1,
                ..base
            },
            "AnfisOptions::step_increase",
        ),
        (
            AnfisOptions {
                error_goal: f64::NAN,
                ..base
            },
            "AnfisOptions::error_goal",
        ),
    ] {
        match train(&initial, &data, None, &options, |_: &_| Flow::Continue) {
            Err(FuzzyError::InvalidOption(p)) => assert_eq!(p.name, name),
            other => panic!("{name}: {other:?}"),
        }
    }
}

/// A CSV `x1,x2,y` of `n` rows of a smooth surface, with a header.
fn write_csv(path: &Path, n: usize) {
    let mut s = String::from("angle,rate,torque\n");
    for k in 0..n {
        let (a, b) = ((k % 17) as f64 / 8.0 - 1.0, (k % 13) as f64 / 6.0 - 1.0);
        s += &format!("{a},{b},{}\n", (2.0 * a).tanh() + 0.5 * b);
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn train_fuzzy_refuses_bad_options_naming_them() {
    let dir = scratch("options");
    let data = dir.join("data.csv");
    write_csv(&data, 300);
    let d = data.to_str().unwrap();
    let out = dir.join("never.fis");
    let o = out.to_str().unwrap();
    for (args, message) in [
        (
            vec!["--epochs", "0"],
            "invalid value '0' for '--epochs <N>': expected a whole number from 1 to 1000000",
        ),
        (
            vec!["--epochs", "-3"],
            "invalid value '-3' for '--epochs <N>': expected a whole number",
        ),
        (
            vec!["--epochs", "NaN"],
            "invalid value 'NaN' for '--epochs <N>': expected a whole number",
        ),
        (
            vec!["--epochs", "2.9"],
            "invalid value '2.9' for '--epochs <N>': expected a whole number",
        ),
        (
            vec!["--epochs", "1e30"],
            "invalid value '1e30' for '--epochs <N>': expected a whole number",
        ),
        (
            vec!["--mfs", "2.7"],
            "invalid value '2.7' for '--mfs <N>': expected a whole number from 2 to 9",
        ),
        (
            vec!["--mfs", "12"],
            "invalid value '12' for '--mfs <N>': expected a whole number from 2 to 9",
        ),
        (
            vec!["--decrease", "5", "--increase", "0.1"],
            "invalid value '5' for '--decrease': must be in (0, 1]",
        ),
        (
            vec!["--increase", "0.1"],
            "invalid value '0.1' for '--increase': must be finite and at least 1",
        ),
        (
            vec!["--step", "-1"],
            "invalid value '-1' for '--step': must be positive and finite",
        ),
        (
            vec!["--goal", "x"],
            "invalid value 'x' for '--goal <E>': expected a number",
        ),
        (vec!["--epochs"], "a value is required for '--epochs <N>'"),
        (vec!["other.csv"], "unexpected argument 'other.csv' found"),
        (vec!["--bogus"], "unexpected argument '--bogus' found"),
    ] {
        let mut all = vec![d, "--out", o];
        all.extend(&args);
        let (code, stdout, stderr) = train_fuzzy(&all);
        // Usage errors, clap's status.
        assert_eq!(code, 2, "{args:?}");
        assert!(stdout.is_empty(), "{args:?} trained: {stdout}");
        assert!(stderr.contains(message), "{args:?}: {stderr}");
        assert!(
            !stderr.contains("data:") && !stderr.contains("AnfisOptions {"),
            "{stderr}"
        );
    }
    assert!(!out.exists());
}

#[test]
fn train_fuzzy_finds_an_unwritable_out_before_training() {
    let dir = scratch("out");
    let data = dir.join("data.csv");
    write_csv(&data, 300);
    // A missing folder, a folder, an empty path (which would write `.partial` here).
    for out in [
        dir.join("missing").join("x.fis"),
        dir.clone(),
        PathBuf::new(),
    ] {
        let (code, stdout, stderr) = train_fuzzy(&[
            data.to_str().unwrap(),
            "--epochs",
            "3",
            "--mfs",
            "2",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 2, "{out:?}");
        assert!(stdout.is_empty(), "trained before failing: {stdout}");
        assert!(stderr.contains("--out"), "{stderr}");
    }
    assert!(!Path::new(".partial").exists());
}

#[test]
fn train_fuzzy_keeps_the_column_names_and_reads_back_what_it_writes() {
    let dir = scratch("names");
    let data = dir.join("data.csv");
    write_csv(&data, 400);
    let out = dir.join("trained.fis");
    let (code, stdout, stderr) = train_fuzzy(&[
        data.to_str().unwrap(),
        "--epochs",
        "4",
        "--mfs",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(stdout.lines().count(), 4);
    assert!(!dir.join("trained.fis.partial").exists());
    let text = std::fs::read_to_string(&out).unwrap();
    let sys = Tsk::<2, 3>::from_fis(&text).unwrap();
    let names: Vec<&str> = sys.inputs().iter().map(|i| i.name.as_str()).collect();
    assert_eq!((names, sys.output().0), (vec!["angle", "rate"], "torque"));
    // The same training through the library gives the same system.
    let set = Dataset::<2>::from_csv(&std::fs::read_to_string(&data).unwrap()).unwrap();
    let mut direct = train(
        &Tsk::<2, 3>::grid(set.ranges()).unwrap(),
        &set,
        None,
        &AnfisOptions {
            epochs: 4,
            ..Default::default()
        },
        |_: &_| Flow::Continue,
    )
    .unwrap()
    .system;
    let mut trained = sys.clone();
    trained.name = direct.name.clone();
    direct.set_names(["angle".into(), "rate".into()], "torque".into());
    direct.set_output_range(sys.output().1).unwrap();
    assert_eq!(trained, direct);
}

#[test]
fn csv_header_byte_order_mark_and_bad_bytes() {
    let d = Dataset::<2>::from_csv("\u{feff}e,de,u\n1,2,3\n4 5 6\n").unwrap();
    assert_eq!(d.names().unwrap(), ["e", "de", "u"]);
    assert_eq!(d.inputs(), [[1.0, 2.0], [4.0, 5.0]]);
    assert!(Dataset::<2>::from_csv("1,2,3\n").unwrap().names().is_none());
    assert!(matches!(
        Dataset::<2>::from_csv("e,u\n1,2,3\n"),
        Err(FuzzyError::Data { row: 1, .. })
    ));
    assert!(matches!(
        Dataset::<2>::from_reader(&b"1,2,3\n4,5\xff,6\n"[..]),
        Err(FuzzyError::Data { row: 2, .. })
    ));
}

/// Counts the progress calls of a long epoch.
struct Counting<'a>(&'a mut Vec<basedamp::fuzzy::anfis::Progress>);

impl basedamp::fuzzy::anfis::EpochObserver for Counting<'_> {
    fn observe(&mut self, _: &basedamp::fuzzy::anfis::EpochReport) -> Flow {
        Flow::Continue
    }
    fn progress(&mut self, p: &basedamp::fuzzy::anfis::Progress) {
        self.0.push(*p);
    }
}

#[test]
fn long_epochs_report_progress() {
    use basedamp::fuzzy::anfis::{PROGRESS_ROWS, Pass, rmse};
    // More rows than one QR takes (4096).
    let n = 4 * PROGRESS_ROWS + 1000;
    let x: Vec<[f64; 1]> = (0..n).map(|k| [k as f64 / n as f64 * 4.0 - 2.0]).collect();
    let y: Vec<f64> = x.iter().map(|[v]| v.sin()).collect();
    let data = Dataset::new(x, y).unwrap();
    let initial = Tsk::<1, 3>::grid(data.ranges()).unwrap();
    let options = AnfisOptions {
        epochs: 2,
        ..Default::default()
    };
    let mut seen = Vec::new();
    let t = train(&initial, &data, None, &options, Counting(&mut seen)).unwrap();
    // Each of the three passes, each epoch, at every multiple of PROGRESS_ROWS rows.
    assert_eq!(seen.len(), 2 * 3 * 4, "{seen:?}");
    for (k, p) in seen.iter().enumerate() {
        let done = (1 + k % 4) * PROGRESS_ROWS;
        assert_eq!((p.done, p.total, p.epoch), (done, n, 1 + k / 12));
    }
    assert_eq!(
        seen[..12].iter().map(|p| p.pass).collect::<Vec<_>>(),
        [
            [Pass::LeastSquares; 4],
            [Pass::Error; 4],
            [Pass::Gradient; 4]
        ]
        .concat()
    );
    // Fitted block by block (more rows than one QR takes; the blocks against one QR are
    // checked in the library's unit tests): three bells follow the sine, whose rms is 0.75.
    assert!(rmse(&t.system, &data) < 0.05, "{}", rmse(&t.system, &data));
}

/// Issue 24 row 3: progress comes every `PROGRESS_ROWS` rows of every pass, however small
/// the data set (it came every 65 536 rows: nothing for minutes on a large system).
#[test]
fn progress_comes_within_the_first_thousand_rows_of_each_pass() {
    use basedamp::fuzzy::anfis::{PROGRESS_ROWS, Pass};
    const { assert!(PROGRESS_ROWS <= 1024) };
    let n = 3000;
    let x: Vec<[f64; 2]> = (0..n)
        .map(|k| [(k % 37) as f64 / 18.0 - 1.0, (k % 23) as f64 / 11.0 - 1.0])
        .collect();
    let y: Vec<f64> = x.iter().map(|[a, b]| a.sin() + b).collect();
    let data = Dataset::new(x, y).unwrap();
    let check = Dataset::new(
        data.inputs()[..1500].to_vec(),
        data.targets()[..1500].to_vec(),
    )
    .unwrap();
    let initial = Tsk::<2, 3>::grid(data.ranges()).unwrap();
    let mut seen = Vec::new();
    let options = AnfisOptions {
        epochs: 1,
        ..Default::default()
    };
    train(&initial, &data, Some(&check), &options, Counting(&mut seen)).unwrap();
    let passes: Vec<(Pass, usize, usize)> =
        seen.iter().map(|p| (p.pass, p.done, p.total)).collect();
    let every = |pass, total: usize| {
        (1..=total / PROGRESS_ROWS).map(move |k| (pass, k * PROGRESS_ROWS, total))
    };
    let want: Vec<_> = every(Pass::LeastSquares, n)
        .chain(every(Pass::Error, n))
        .chain(every(Pass::Error, 1500))
        .chain(every(Pass::Gradient, n))
        .collect();
    assert_eq!(passes, want);
}

/// Issue 24 row 2: the memory training would hold is estimated before anything is
/// allocated, and a problem over `AnfisOptions::max_bytes` is refused with the numbers;
/// the estimate bounds what training really allocates.
#[test]
fn training_that_would_not_fit_in_memory_is_refused_before_it_allocates() {
    use crate::common::counting::peak_bytes_in;
    use basedamp::fuzzy::anfis::{DEFAULT_MAX_BYTES, training_bytes};
    // 4 inputs × 9 functions: 6561 rules, 32 805 parameters; 40 000 rows, whose regressor
    // alone is the 10 497 600 000 bytes whose allocation aborted the process.
    let rows = 40_000;
    let x: Vec<[f64; 4]> = (0..rows)
        .map(|k| std::array::from_fn(|i| ((k * (i + 3)) % 101) as f64 / 50.0 - 1.0))
        .collect();
    let y = x.iter().map(|v| v.iter().sum()).collect();
    let data = Dataset::new(x, y).unwrap();
    let big = Tsk::<4, 9>::grid(data.ranges()).unwrap();
    let needed = training_bytes(&big, rows);
    assert!(needed >= 10_497_600_000, "{needed}");
    let mut result = None;
    let peak = peak_bytes_in(|| {
        result = Some(train(
            &big,
            &data,
            None,
            &AnfisOptions::default(),
            |_: &_| Flow::Continue,
        ));
    });
    let e = result.unwrap().unwrap_err();
    assert_eq!(
        e,
        FuzzyError::MemoryLimit {
            needed,
            limit: DEFAULT_MAX_BYTES,
            parameters: 32_805,
            rows
        }
    );
    let text = e.to_string();
    assert!(
        text.contains(&needed.to_string())
            && text.contains("max_bytes = 2147483648")
            && text.contains("32805 consequent parameters"),
        "{text}"
    );
    assert!(peak < 1 << 20, "allocated {peak} bytes before refusing");

    // A small problem under a limit of exactly its estimate trains, and holds no more than
    // the estimate; one byte less is refused. One QR (1000 rows) and block by block (9000).
    for rows in [1000, 9000] {
        let x: Vec<[f64; 2]> = (0..rows)
            .map(|k| [(k % 37) as f64 / 18.0 - 1.0, (k % 23) as f64 / 11.0 - 1.0])
            .collect();
        let y = x.iter().map(|[a, b]| (a * b).tanh()).collect();
        let data = Dataset::new(x, y).unwrap();
        let initial = Tsk::<2, 5>::grid(data.ranges()).unwrap();
        let needed = training_bytes(&initial, rows);
        let at = |max_bytes| AnfisOptions {
            epochs: 2,
            max_bytes,
            ..Default::default()
        };
        let mut result = None;
        let peak = peak_bytes_in(|| {
            result = Some(train(&initial, &data, None, &at(needed), |_: &_| {
                Flow::Continue
            }));
        });
        result.unwrap().unwrap();
        assert!(
            peak as u64 <= needed,
            "{rows} rows: held {peak}, estimated {needed}"
        );
        assert!(matches!(
            train(&initial, &data, None, &at(needed - 1), |_: &_| {
                Flow::Continue
            }),
            Err(FuzzyError::MemoryLimit { .. })
        ));
    }
}

#[test]
fn train_fuzzy_refuses_a_system_too_large_for_memory_before_training() {
    let dir = scratch("memory");
    let data = dir.join("four.csv");
    let mut s = String::new();
    for k in 0..40_000usize {
        let x: [f64; 4] = std::array::from_fn(|i| ((k * (i + 3)) % 101) as f64 / 50.0 - 1.0);
        s += &format!(
            "{},{},{},{},{}\n",
            x[0],
            x[1],
            x[2],
            x[3],
            x.iter().sum::<f64>()
        );
    }
    std::fs::write(&data, s).unwrap();
    let out = dir.join("never.fis");
    let (code, stdout, stderr) = train_fuzzy(&[
        data.to_str().unwrap(),
        "--mfs",
        "9",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stdout.is_empty(), "trained: {stdout}");
    assert!(
        stderr.contains("training would hold") && stderr.contains("--max-memory"),
        "{stderr}"
    );
    assert!(!out.exists());
    // The limit is the user's to raise, and refused when it is not a number of MiB.
    let (code, _, stderr) = train_fuzzy(&[data.to_str().unwrap(), "--max-memory", "0"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("'--max-memory <MIB>'"), "{stderr}");
}

/// Issue 24 row 1: `--out` is written through a temporary file renamed over a regular
/// file only; a link is written through, anything else is refused before training.
#[cfg(unix)]
#[test]
fn train_fuzzy_writes_through_links_and_refuses_special_files() {
    use std::os::unix::fs::FileTypeExt;
    let dir = scratch("special");
    let data = dir.join("data.csv");
    write_csv(&data, 300);
    let d = data.to_str().unwrap().to_string();
    let run = move |out: &Path| {
        let out = out.to_str().unwrap().to_string();
        let d = d.clone();
        // On a thread: a FIFO opened for writing would block until a reader comes.
        let (send, receive) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let _ = send.send(train_fuzzy(&[
                &d, "--epochs", "2", "--mfs", "2", "--out", &out,
            ]));
        });
        receive
            .recv_timeout(std::time::Duration::from_secs(60))
            .expect("train_fuzzy blocked")
    };
    let leftovers = |dir: &Path| {
        std::fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .count()
    };

    // A link (relative) to a file: the link stays, the file gets the system.
    let target = dir.join("real.fis");
    std::fs::write(&target, "old").unwrap();
    let link = dir.join("link.fis");
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink("real.fis", &link).unwrap();
    let (code, stdout, stderr) = run(&link);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(stdout.lines().count(), 2);
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    let text = std::fs::read_to_string(&target).unwrap();
    assert!(Tsk::<2, 2>::from_fis(&text).is_ok(), "{text}");
    // A dangling link: its target is created.
    let dangling = dir.join("dangling.fis");
    let _ = std::fs::remove_file(&dangling);
    let _ = std::fs::remove_file(dir.join("new.fis"));
    std::os::unix::fs::symlink(dir.join("new.fis"), &dangling).unwrap();
    assert_eq!(run(&dangling).0, 0);
    assert!(
        std::fs::symlink_metadata(&dangling)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(dir.join("new.fis").is_file());

    // A FIFO: refused, without blocking, and still a FIFO (it was replaced by a file).
    let fifo = dir.join("pipe.fis");
    let _ = std::fs::remove_file(&fifo);
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        let (code, stdout, stderr) = run(&fifo);
        assert_eq!(code, 2, "{stderr}");
        assert!(stdout.is_empty(), "trained: {stdout}");
        assert!(
            stderr.contains(&format!("--out {}: is a FIFO", fifo.display())),
            "{stderr}"
        );
        assert!(
            std::fs::symlink_metadata(&fifo)
                .unwrap()
                .file_type()
                .is_fifo()
        );
        // Through a link, the message says where it led.
        let to_fifo = dir.join("to_pipe.fis");
        let _ = std::fs::remove_file(&to_fifo);
        std::os::unix::fs::symlink(&fifo, &to_fifo).unwrap();
        let (code, _, stderr) = run(&to_fifo);
        assert_eq!(code, 2);
        assert!(
            stderr.contains("links to") && stderr.contains("a FIFO"),
            "{stderr}"
        );
    }

    // A device (today it was replaced by a regular file, as root): refused, left alone.
    let full = Path::new("/dev/full");
    let is_device =
        |p: &Path| std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_char_device());
    if is_device(full) {
        let (code, stdout, stderr) = run(full);
        assert_eq!(code, 2, "{stderr}");
        assert!(stdout.is_empty());
        assert!(
            stderr.contains("/dev/full: is a character device"),
            "{stderr}"
        );
        assert!(is_device(full), "/dev/full is no longer a device");
    }

    // A folder: refused.
    let (code, _, stderr) = run(&dir);
    assert_eq!(code, 2);
    assert!(stderr.contains("is a folder"), "{stderr}");
    assert_eq!(leftovers(&dir), 0);
}

/// The shared writer: whole or nothing, permissions kept, nothing left beside it.
#[cfg(unix)]
#[test]
fn write_atomically_replaces_regular_files_only() {
    use crate::cli::{check_output_file, write_atomically};
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("atomic");
    let file = dir.join("a.txt");
    std::fs::write(&file, "old").unwrap();
    std::fs::set_permissions(&file, std::fs::Permissions::from_mode(0o600)).unwrap();
    check_output_file(&file).unwrap();
    write_atomically(&file, b"new").unwrap();
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "new");
    let mode = std::fs::metadata(&file).unwrap().permissions().mode();
    assert_eq!(mode & 0o777, 0o600);
    // A chain of two links.
    let (one, two) = (dir.join("one"), dir.join("two"));
    for l in [&one, &two] {
        let _ = std::fs::remove_file(l);
    }
    std::os::unix::fs::symlink("a.txt", &one).unwrap();
    std::os::unix::fs::symlink("one", &two).unwrap();
    write_atomically(&two, b"through").unwrap();
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "through");
    assert!(
        std::fs::symlink_metadata(&one)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    // A folder, a missing folder.
    assert!(write_atomically(&dir, b"x").is_err());
    assert!(check_output_file(&dir.join("no").join("x")).is_err());
    assert!(write_atomically(&dir.join("no").join("x"), b"x").is_err());
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
}

/// Issue 24 row 16: RFC 4180 quotes are taken off (they were kept in the `.fis` names), and
/// an empty field is named by row and column (it was "2 columns").
#[test]
fn csv_quotes_and_empty_fields() {
    use basedamp::fuzzy::anfis::csv_columns;
    let d = Dataset::<2>::from_csv("\"x1\",\"x2\",\"y\"\n1,2,3\n\"4\",5,\"6\"\n").unwrap();
    assert_eq!(d.names().unwrap(), ["x1", "x2", "y"]);
    assert_eq!(d.inputs(), [[1.0, 2.0], [4.0, 5.0]]);
    assert_eq!(d.targets(), [3.0, 6.0]);
    // Commas, spaces and doubled quotes inside quotes; whitespace around separators.
    let d =
        Dataset::<2>::from_csv("\"a, b\" , \"say \"\"hi\"\"\",\" y \"\n1 , 2 ,3\n4 5 6\n").unwrap();
    assert_eq!(d.names().unwrap(), ["a, b", "say \"hi\"", " y "]);
    assert_eq!(d.len(), 2);
    for (text, row, column) in [
        ("1,,3\n", 1, 2),
        ("x,y,z\n1,2,3\n1,,3\n", 3, 2),
        (",1,2\n", 1, 1),
        ("1,2,3,\n", 1, 4),
        ("1,2,\"\"\n", 1, 3),
        ("a,,y\n", 1, 2),
    ] {
        let e = Dataset::<2>::from_csv(text).unwrap_err();
        assert_eq!(e, FuzzyError::EmptyField { row, column }, "{text:?}");
        assert!(
            e.to_string()
                .contains(&format!("row {row}, column {column} is empty")),
            "{e}"
        );
    }
    for (text, what) in [
        ("\"x1,x2,y\n", "not closed"),
        ("\"x1\"a,x2,y\n", "after the closing quote"),
    ] {
        match Dataset::<2>::from_csv(text) {
            Err(FuzzyError::Data { row: 1, reason }) => assert!(reason.contains(what), "{reason}"),
            other => panic!("{text:?}: {other:?}"),
        }
    }
    assert_eq!(csv_columns(&b"\"a\",\"b\"\n\"1\",\"2\"\n"[..]), Ok(Some(2)));
    assert_eq!(csv_columns(&b"a,b\n"[..]), Ok(None));
    assert_eq!(
        csv_columns(&b"a,b\n1,,2\n"[..]),
        Err(FuzzyError::EmptyField { row: 2, column: 2 })
    );

    // Through train_fuzzy: the names in the .fis have no quotes; the empty field is named.
    let dir = scratch("quotes");
    let data = dir.join("quoted.csv");
    let mut s = String::from("\"angle\",\"rate\",\"torque\"\n");
    for k in 0..200 {
        let (a, b) = ((k % 17) as f64 / 8.0 - 1.0, (k % 13) as f64 / 6.0 - 1.0);
        s += &format!("{a},{b},{}\n", a + b);
    }
    std::fs::write(&data, &s).unwrap();
    let out = dir.join("quoted.fis");
    let (code, _, stderr) = train_fuzzy(&[
        data.to_str().unwrap(),
        "--epochs",
        "1",
        "--mfs",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let sys = Tsk::<2, 2>::from_fis(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let names: Vec<&str> = sys.inputs().iter().map(|i| i.name.as_str()).collect();
    assert_eq!((names, sys.output().0), (vec!["angle", "rate"], "torque"));
    std::fs::write(&data, s.replacen("\n-1,", "\n,", 1)).unwrap();
    let (code, _, stderr) = train_fuzzy(&[data.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(stderr.contains("row 2, column 1 is empty"), "{stderr}");
}
