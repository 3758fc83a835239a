//! A fuzz campaign that stays: the `.fis` reader and the CSV reader of `train_fuzzy`
//! (`Dataset::from_csv`) on random and mutated input never panic, and what they accept is
//! usable: a system that evaluates to finite values and writes a file that reads back
//! equal, a data set of finite rows; and the examples' command lines (`train_fuzzy`,
//! `fis_eval`, the experiments') on random option lists never panic and never run on a
//! refused value.

use basedamp::fuzzy::anfis::Dataset;
use basedamp::fuzzy::{DynTsk, FuzzyError, Tsk, fis};
use proptest::prelude::*;

fn fixture(name: &str) -> String {
    let p = format!("{}/tests/fixtures/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{p}: {e}"))
}

/// `text` with `len` characters at `pos` replaced by `insert`.
fn mutate(text: &str, pos: usize, len: usize, insert: &str) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    let p = pos.min(chars.len());
    let end = (p + len).min(chars.len());
    chars.splice(p..end, insert.chars());
    chars.into_iter().collect()
}

/// If `text` reads as `Tsk<I, M>`: finite outputs at finite inputs (inside and far outside
/// the ranges) and an exact write-then-read.
fn accepted_is_usable<const I: usize, const M: usize>(text: &str) -> Result<(), TestCaseError> {
    let Ok(sys) = Tsk::<I, M>::from_fis(text) else {
        return Ok(());
    };
    for x in [
        [0.5; I],
        [-3.0; I],
        [1e6; I],
        std::array::from_fn(|i| i as f64 * 2.5),
    ] {
        match sys.checked_eval(&x) {
            Ok(y) => prop_assert!(y.is_finite() && y == sys.eval(&x), "{x:?} -> {y}"),
            // Only a consequent near the largest doubles can overflow.
            Err(e) => prop_assert!(
                matches!(e, FuzzyError::OutputOverflow { .. })
                    && sys.consequents().iter().any(|c| c
                        .coeffs
                        .iter()
                        .chain([&c.constant])
                        .any(|v| v.abs() > 1e290)),
                "{x:?}: {e}"
            ),
        }
    }
    let written = sys.to_fis();
    prop_assert!(written.is_ok(), "{:?}", written);
    prop_assert_eq!(Tsk::<I, M>::from_fis(&written.unwrap()), Ok(sys));
    Ok(())
}

/// The fixtures themselves are accepted (the properties below are not vacuous).
#[test]
fn fixtures_are_usable() {
    let accepted = |r: Result<(), TestCaseError>| r.is_ok();
    assert!(accepted(accepted_is_usable::<2, 2>(&fixture(
        "two_by_two.fis"
    ))));
    assert!(Tsk::<2, 3>::from_fis(&fixture("mixed.fis")).is_ok());
    assert!(accepted(accepted_is_usable::<2, 3>(&fixture("mixed.fis"))));
    assert!(accepted(accepted_is_usable::<3, 2>(&fixture(
        "three_inputs.fis"
    ))));
}

const MUTATION: &str = "[\\[\\]=',:() 0-9a-zA-Z.\\-\\n%\u{feff}]{0,8}";

proptest! {
    #![proptest_config(ProptestConfig::with_cases(crate::common::fuzz_cases(400)))]

    #[test]
    fn fis_reader_on_random_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        let _ = fis::parse_bytes(&bytes);
        accepted_is_usable::<2, 2>(&String::from_utf8_lossy(&bytes))?;
    }

    #[test]
    fn fis_reader_on_random_text(text in "\\PC{0,300}") {
        let _ = fis::parse(&text);
        accepted_is_usable::<2, 2>(&text)?;
    }

    #[test]
    fn fis_reader_on_mutated_fixtures(
        which in 0usize..3,
        edits in proptest::collection::vec((0usize..1400, 0usize..6, MUTATION), 1..4),
    ) {
        let name = ["two_by_two.fis", "mixed.fis", "three_inputs.fis"][which];
        let mut text = fixture(name);
        for (pos, len, insert) in &edits {
            text = mutate(&text, *pos, *len, insert);
        }
        match which {
            0 => accepted_is_usable::<2, 2>(&text)?,
            1 => accepted_is_usable::<2, 3>(&text)?,
            _ => accepted_is_usable::<3, 2>(&text)?,
        }
    }

    #[test]
    fn run_time_sized_reader_on_mutated_fixtures(
        edits in proptest::collection::vec((0usize..1500, 0usize..6, MUTATION), 1..4),
    ) {
        let mut text = fixture("uneven.fis");
        for (pos, len, insert) in &edits {
            text = mutate(&text, *pos, *len, insert);
        }
        if let Ok(sys) = DynTsk::from_fis(&text) {
            let n = sys.inputs().len();
            for x in [vec![0.5; n], vec![-3.0; n], vec![1e6; n]] {
                match sys.eval(&x) {
                    Ok(y) => prop_assert!(y.is_finite()),
                    Err(e) => prop_assert!(matches!(e, FuzzyError::OutputOverflow { .. }), "{e}"),
                }
            }
        }
    }

    #[test]
    fn csv_reader_on_random_text(text in "[0-9eE.,+\\- \\n\\tNnaIif\u{feff}x\"]{0,200}") {
        if let Ok(d) = Dataset::<2>::from_csv(&text) {
            prop_assert!(d.inputs().iter().flatten().chain(d.targets()).all(|v| v.is_finite()));
            prop_assert_eq!(d.inputs().len(), d.targets().len());
            prop_assert!(d.names().is_none_or(|n| n.len() == 3));
        }
    }

    #[test]
    fn csv_reader_on_mutated_data(
        rows in proptest::collection::vec((-1e3f64..1e3, -1e3f64..1e3, -1e3f64..1e3), 1..20),
        pos in 0usize..400,
        len in 0usize..4,
        insert in "[0-9eE.,+\\- \\nNaIinf\"]{0,5}",
    ) {
        let mut text = String::from("a,b,y\n");
        for (a, b, y) in &rows {
            text += &format!("{a},{b},{y}\n");
        }
        let clean = Dataset::<2>::from_csv(&text).unwrap();
        prop_assert_eq!(clean.len(), rows.len());
        let text = mutate(&text, pos, len, &insert);
        match Dataset::<2>::from_csv(&text) {
            Ok(d) => prop_assert!(
                d.inputs().iter().flatten().chain(d.targets()).all(|v| v.is_finite())
            ),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}

/// The examples' command lines: random option lists never panic; each is either accepted,
/// with every value within what the command takes, or refused by clap with status 0
/// (`--help`) or 2, before any work.
mod command_lines {
    use crate::{cli, fis_eval, train_fuzzy};
    use proptest::prelude::*;

    /// Values that options take, or are refused: numbers in and out of range, words,
    /// things that look like options.
    const VALUES: &[&str] = &[
        "0",
        "1",
        "2",
        "3",
        "5",
        "9",
        "10",
        "-1",
        "0.5",
        "-0.5",
        "1.5",
        "1e30",
        "1e-300",
        "99999999999999999999",
        "17592186044415",
        "17592186044416",
        "NaN",
        "inf",
        "-inf",
        "",
        " ",
        "x",
        "1,2",
        "0.1,2",
        "-1,3",
        "1,",
        ",",
        "--",
        "-",
        "damping",
        "pole",
        "off",
        "composite",
        "addon",
        "measured",
        "difference",
        "kalman",
        "-h",
    ];

    /// `flags` and `VALUES` mixed with arbitrary short strings.
    fn tokens(flags: Vec<&'static str>) -> impl Strategy<Value = Vec<String>> {
        let token = prop_oneof![
            4 => proptest::sample::select(flags.clone()).prop_map(str::to_string),
            4 => proptest::sample::select(VALUES).prop_map(str::to_string),
            1 => "\\PC{0,6}",
            1 => (proptest::sample::select(flags), proptest::sample::select(VALUES))
                .prop_map(|(f, v)| format!("{f}={v}")),
        ];
        proptest::collection::vec(token, 0..8)
    }

    const TRAIN_FLAGS: &[&str] = &[
        "--check",
        "--out",
        "--mfs",
        "--epochs",
        "--step",
        "--decrease",
        "--increase",
        "--goal",
        "--max-memory",
        "--help",
        "-h",
        "--version",
        "--bogus",
        "data.csv",
    ];

    /// The experiments' options (as their `--help` test lists them), help and an unknown one.
    fn experiment_flags() -> Vec<&'static str> {
        let extra = ["--help", "--bogus"];
        crate::examples::EXPERIMENT
            .iter()
            .copied()
            .chain(extra)
            .collect()
    }

    /// A refusal's status and where it went: help on stdout (0), an error on stderr (2).
    fn refused(e: &clap::Error) -> Result<(), TestCaseError> {
        let code = e.exit_code();
        prop_assert!(code == 0 || code == 2, "status {code}: {e}");
        prop_assert_eq!(code == 2, e.use_stderr());
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(crate::common::fuzz_cases(1000)))]

        #[test]
        fn train_fuzzy_options(args in tokens(TRAIN_FLAGS.to_vec())) {
            match train_fuzzy::parse_args(&args) {
                Ok(a) => {
                    prop_assert!(a.options().validate().is_ok(), "{args:?}");
                    prop_assert!((2..=9).contains(&a.mfs) && !a.out.is_empty(), "{args:?}");
                    // The limit in bytes is the MiB given, not wrapped around.
                    prop_assert_eq!(a.options().max_bytes >> 20, a.max_memory, "{:?}", args);
                    prop_assert!(a.max_memory >= 1, "{args:?}");
                }
                Err(e) => {
                    refused(&e)?;
                    // The command stops there: nothing trained, nothing written.
                    let (mut out, mut err) = (Vec::new(), Vec::new());
                    let code = train_fuzzy::cli(&args, &mut out, &mut err);
                    prop_assert_eq!(i32::from(code), e.exit_code());
                    let out = String::from_utf8_lossy(&out);
                    prop_assert!(code == 0 || out.is_empty(), "{args:?}: {out}");
                    prop_assert!(!String::from_utf8_lossy(&err).contains("best epoch"));
                }
            }
        }

        #[test]
        fn fis_eval_options(
            file in proptest::sample::select(&["two_by_two.fis", "missing.fis", "--help"][..]),
            args in tokens(vec!["--help", "-h", "--bogus", "--", "0.5", "-3", "1e6"]),
        ) {
            let path = format!("{}/tests/fixtures/{file}", env!("CARGO_MANIFEST_DIR"));
            let file = if file.starts_with("--") { file.to_string() } else { path };
            let all: Vec<String> = std::iter::once(file).chain(args.iter().cloned()).collect();
            let (mut out, mut err) = (Vec::new(), Vec::new());
            let code = fis_eval::cli(&all, &mut &b""[..], &mut out, &mut err);
            let (out, err) = (String::from_utf8_lossy(&out), String::from_utf8_lossy(&err));
            prop_assert!(code <= 2, "{all:?}: {code}");
            if code == 2 {
                // A refusal: nothing evaluated.
                prop_assert!(out.is_empty() && err.contains("error:"), "{all:?}: {out} {err}");
            }
            if code == 0 && !out.contains("Usage") {
                // Evaluated: finite numbers (none for no rows on standard input).
                for line in out.lines() {
                    let y: Result<f64, _> = line.parse();
                    prop_assert!(y.is_ok_and(f64::is_finite), "{all:?}: {out}");
                }
            }
        }

        #[test]
        fn step_experiment_options(args in tokens(experiment_flags())) {
            match cli::parse_args("step", "Step-pulse experiment", args.clone()) {
                Ok(c) => prop_assert!(c.experiment.validate().is_ok(), "{args:?}"),
                Err(e) => refused(&e)?,
            }
        }
    }
}
