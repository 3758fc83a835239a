//! Membership functions, TSK inference against an independent evaluation of the crate's own
//! `.fis` fixtures (tests/fixtures) and, when `BASEDAMP_FIS_DIR` names the folder of the
//! real MATLAB files, against fuzzylite's reference outputs; `.fis` interchange, and ANFIS
//! training against MATLAB's reference behaviour.
//!
//! ```sh
//! BASEDAMP_FIS_DIR=../shared/data/fis cargo test --release --test fuzzy
//! ```

/// The benches' baselines; `naive_eval` (one `powf` per bell) is the reference here.
use crate::support;

use basedamp::control::{Pd, TrackingController};
use basedamp::fuzzy::anfis::{AnfisOptions, Dataset, Termination, rmse, train};
use basedamp::fuzzy::{DynTsk, FuzzyError, Linear, MembershipFn, Tsk, fis};
use basedamp::integrate::Flow;
use basedamp::reference::Reference;
use nalgebra::Vector2;
use std::path::PathBuf;

/// The environment variable naming the folder of the real MATLAB `.fis` files and
/// fuzzylite's reference outputs (`../shared/data/fis` in the project's workspace; they are
/// not part of the crate). The cross-checks against them skip, saying so, without it.
const FIS_DIR: &str = "BASEDAMP_FIS_DIR";

/// A real reference file from `$BASEDAMP_FIS_DIR`, or `None` (with a note) when the
/// variable is not set.
fn reference(name: &str) -> Option<String> {
    let Some(dir) = std::env::var_os(FIS_DIR) else {
        println!("skipped: set {FIS_DIR} to the folder of the MATLAB .fis reference files");
        return None;
    };
    // A relative folder is taken from the crate's root, wherever the test runs from.
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join(dir)
        .join(name);
    Some(std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display())))
}

/// A fixture the project wrote itself (tests/fixtures).
fn fixture(name: &str) -> String {
    let p: PathBuf = [env!("CARGO_MANIFEST_DIR"), "tests", "fixtures", name]
        .iter()
        .collect();
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// fuzzylite's `.fld`: a header, then `x1 x2 y` rows.
fn fld(text: &str) -> Vec<[f64; 3]> {
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|t| t.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}

/// The 1-based line of the first line of `text` that contains `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    1 + text.lines().position(|l| l.contains(needle)).unwrap()
}

/// A `.fis` system evaluated from the parsed file the plain way MATLAB defines it (each
/// function by its formula with `powf`, product AND, weighted average), independently of
/// `Tsk`: the reference for the fixtures.
fn matlab_eval(file: &fis::FisFile, x: &[f64]) -> f64 {
    let mu = |i: usize, m: usize| {
        let f = &file.inputs[i].mfs[m];
        let (p, v) = (&f.params, x[i]);
        match f.kind.as_str() {
            "gbellmf" => 1.0 / (1.0 + ((v - p[2]) / p[0]).abs().powf(2.0 * p[1])),
            "gaussmf" => (-(v - p[1]).powi(2) / (2.0 * p[0] * p[0])).exp(),
            "trimf" => ((v - p[0]) / (p[1] - p[0]))
                .min((p[2] - v) / (p[2] - p[1]))
                .max(0.0),
            "trapmf" => ((v - p[0]) / (p[1] - p[0]))
                .min(1.0)
                .min((p[3] - v) / (p[3] - p[2]))
                .max(0.0),
            k => panic!("{k}"),
        }
    };
    let (mut sw, mut swf) = (0.0, 0.0);
    for r in &file.rules {
        let mut w = r.weight;
        for (i, &a) in r.antecedent.iter().enumerate() {
            if a > 0 {
                w *= mu(i, a as usize - 1);
            }
        }
        let out = &file.outputs[0].mfs[r.consequent[0] as usize - 1];
        let f = match out.kind.as_str() {
            "constant" => out.params[0],
            _ => x.iter().zip(&out.params).map(|(v, p)| v * p).sum::<f64>() + out.params[x.len()],
        };
        sw += w;
        swf += w * f;
    }
    swf / sw
}

/// The fixture `name` read as `Tsk<I, M>` evaluates as [`matlab_eval`] at 500 points of
/// the box `[lo, hi]`.
fn check_fixture<const I: usize, const M: usize>(
    name: &str,
    lo: [f64; I],
    hi: [f64; I],
) -> Tsk<I, M> {
    let mut seed = 0xf1c5_u64;
    let text = fixture(name);
    let file = fis::parse(&text).unwrap();
    let sys = Tsk::<I, M>::from_fis(&text).unwrap();
    for _ in 0..500 {
        let x: [f64; I] = std::array::from_fn(|i| lo[i] + (hi[i] - lo[i]) * uniform(&mut seed));
        let (y, want) = (sys.eval(&x), matlab_eval(&file, &x));
        assert!(
            (y - want).abs() <= 1e-12 * want.abs().max(1.0),
            "{name} at {x:?}: {y} vs {want}"
        );
    }
    sys
}

#[test]
fn fixtures_evaluate_as_matlab_defines_them() {
    check_fixture::<2, 2>("two_by_two.fis", [-3.0, -1.0], [4.0, 11.0]);
    let mixed = check_fixture::<2, 3>("mixed.fis", [-1.8, -1.8], [1.8, 1.8]);
    assert_eq!(mixed.rules()[1].antecedent, [Some(1), None]);
    assert_eq!(mixed.rules()[4].weight, 0.75);
    assert_eq!(mixed.consequents()[3].coeffs, [0.0, 0.0]);
    check_fixture::<3, 2>("three_inputs.fis", [0.0, -1.0, 0.0], [1.0, 1.0, 4.0]);
}

#[test]
fn systems_sized_at_run_time_evaluate_as_matlab_defines_them() {
    // 3, 2 and 4 functions on the three inputs: no `Tsk` layout fits.
    let text = fixture("uneven.fis");
    let file = fis::parse(&text).unwrap();
    let sys = DynTsk::from_fis(&text).unwrap();
    assert!(!sys.is_regular());
    assert_eq!(
        sys.inputs().iter().map(|i| i.mfs.len()).collect::<Vec<_>>(),
        [3, 2, 4]
    );
    assert!(matches!(
        Tsk::<3, 3>::from_fis(&text),
        Err(FuzzyError::Layout {
            found: 2,
            expected: 3,
            ..
        })
    ));
    let mut seed = 0xd1a_u64;
    for _ in 0..2000 {
        let x = [
            -1.5 + 3.0 * uniform(&mut seed),
            -0.5 + 3.0 * uniform(&mut seed),
            -1.0 + 12.0 * uniform(&mut seed),
        ];
        let (y, want) = (sys.eval(&x).unwrap(), matlab_eval(&file, &x));
        assert!(
            (y - want).abs() <= 1e-12 * want.abs().max(1.0),
            "{x:?}: {y} vs {want}"
        );
    }
    assert!(matches!(
        sys.eval(&[0.0, f64::NAN, 1.0]),
        Err(FuzzyError::NonFiniteInput { input: 2, .. })
    ));
    assert!(matches!(
        sys.eval(&[0.0, 1.0]),
        Err(FuzzyError::Layout {
            found: 2,
            expected: 3,
            ..
        })
    ));
    // On regular layouts it is the const-generic system, value for value, also where no
    // rule fires (the same fallback).
    let text = fixture("two_by_two.fis");
    let (dynamic, fixed) = (
        DynTsk::from_fis(&text).unwrap(),
        Tsk::<2, 2>::from_fis(&text).unwrap(),
    );
    assert!(dynamic.is_regular());
    assert_eq!(Tsk::<2, 2>::from_dyn(&dynamic).unwrap(), fixed);
    for x in [[0.3, 4.0], [-2.5, 11.0], [1e80, -1e80], [-1e200, 3e150]] {
        let (a, b) = (dynamic.eval(&x).unwrap(), fixed.eval(&x));
        assert!(
            (a - b).abs() <= 1e-12 * b.abs().max(1.0),
            "{x:?}: {a} vs {b}"
        );
    }
}

#[test]
fn bell_derivatives_match_finite_differences_including_the_centre() {
    let h = 1e-6;
    for (a, b, c) in [(0.7, 2.0, 0.3), (-1.3, 1.37, -0.5), (2.0, 0.8, 1.0)] {
        let f = |a: f64, b: f64, c: f64, x: f64| MembershipFn::bell(a, b, c).unwrap().eval(x);
        for x in [c, c + 0.1, c - 0.9, c + 2.5] {
            let (mu, d, n) = MembershipFn::bell(a, b, c).unwrap().gradient(x);
            assert_eq!(n, 3);
            assert!((mu - f(a, b, c, x)).abs() < 1e-15);
            let fd = [
                (f(a + h, b, c, x) - f(a - h, b, c, x)) / (2.0 * h),
                (f(a, b + h, c, x) - f(a, b - h, c, x)) / (2.0 * h),
                (f(a, b, c + h, x) - f(a, b, c - h, x)) / (2.0 * h),
            ];
            for k in 0..3 {
                // At x = c the c-derivative is a cusp for b < 1/2 only; here b > 1/2.
                assert!(d[k].is_finite(), "NaN derivative at x = c");
                assert!(
                    (d[k] - fd[k]).abs() < 1e-6,
                    "param {k} at x = {x}: {} vs {}",
                    d[k],
                    fd[k]
                );
            }
        }
    }
}

#[test]
fn gaussian_derivatives_match_finite_differences() {
    let h = 1e-6;
    let f = |s: f64, c: f64, x: f64| MembershipFn::gaussian(s, c).unwrap().eval(x);
    for x in [-1.0, 0.2, 0.5, 3.0] {
        let (_, d, n) = MembershipFn::gaussian(0.6, 0.2).unwrap().gradient(x);
        assert_eq!(n, 2);
        assert!((d[0] - (f(0.6 + h, 0.2, x) - f(0.6 - h, 0.2, x)) / (2.0 * h)).abs() < 1e-7);
        assert!((d[1] - (f(0.6, 0.2 + h, x) - f(0.6, 0.2 - h, x)) / (2.0 * h)).abs() < 1e-7);
    }
}

#[test]
fn membership_values_and_invalid_parameters() {
    let tri = MembershipFn::triangle(0.0, 1.0, 3.0).unwrap();
    assert_eq!(
        (tri.eval(0.5), tri.eval(1.0), tri.eval(2.0), tri.eval(4.0)),
        (0.5, 1.0, 0.5, 0.0)
    );
    let trap = MembershipFn::trapezoid(0.0, 1.0, 2.0, 4.0).unwrap();
    assert_eq!(
        (
            trap.eval(0.5),
            trap.eval(1.5),
            trap.eval(3.0),
            trap.eval(-1.0)
        ),
        (0.5, 1.0, 0.5, 0.0)
    );
    let g = MembershipFn::gaussian(2.0, 1.0).unwrap();
    assert!((g.eval(3.0) - (-0.5f64).exp()).abs() < 1e-15);
    let bell = MembershipFn::bell(2.0, 3.0, 1.0).unwrap();
    assert_eq!(bell.eval(3.0), 0.5);
    for r in [
        MembershipFn::bell(0.0, 2.0, 0.0),
        MembershipFn::bell(1.0, 0.0, 0.0),
        MembershipFn::bell(1.0, -1.0, 0.0),
        MembershipFn::bell(f64::NAN, 2.0, 0.0),
        MembershipFn::gaussian(0.0, 1.0),
        MembershipFn::triangle(1.0, 0.0, 2.0),
        MembershipFn::trapezoid(0.0, 2.0, 1.0, 3.0),
    ] {
        assert!(
            matches!(r, Err(FuzzyError::InvalidMembership { .. })),
            "{r:?}"
        );
    }
}

/// fuzzylite computed its outputs from its own copies of these systems, whose `.fll` files
/// carry every parameter rounded to 3 decimals (fuzzylite's default precision): with the
/// full-precision `.fis` the outputs differ by up to 2e-3 on membrn1, with the rounded ones
/// by 5e-10. So the reference is reproduced from the file with its parameters rounded so.
fn rounded_like_fuzzylite(text: &str) -> fis::FisFile {
    let mut file = fis::parse(text).unwrap();
    let round = |v: &mut f64| *v = (*v * 1e3).round() / 1e3;
    for var in file.inputs.iter_mut().chain(file.outputs.iter_mut()) {
        for mf in &mut var.mfs {
            mf.params.iter_mut().for_each(round);
        }
    }
    file
}

fn check_against_fuzzylite<const M: usize>(
    fis_name: &str,
    fld_name: &str,
    tol: impl Fn(f64) -> f64,
) -> f64 {
    let text = reference(fis_name).unwrap();
    let sys = Tsk::<2, M>::from_fis_file(&rounded_like_fuzzylite(&text)).unwrap();
    let mut worst: f64 = 0.0;
    for [x1, x2, y] in fld(&reference(fld_name).unwrap()) {
        let out = sys.eval(&[x1, x2]);
        let err = (out - y).abs();
        assert!(
            err <= tol(y),
            "{fis_name} at ({x1}, {x2}): {out} vs fuzzylite {y}"
        );
        worst = worst.max(err / y.abs().max(1.0));
    }
    worst
}

#[test]
fn evaluation_reproduces_fuzzylite_on_real_matlab_files() {
    if reference("membrn1.original.fis").is_none() {
        return;
    }
    // membrn1: exact to the 9 printed decimals.
    let w = check_against_fuzzylite::<2>("membrn1.original.fis", "membrn1.fuzzylite.fld", |_| 2e-9);
    println!("membrn1 worst {w:e}");
    // invkine1: steep surface (|u| up to ~233), inputs printed with 9 decimals: 3e-4
    // relative to max(|u|, 1), as the data README states; measured worst 3.3e-4, at 14 of
    // 1024 points above 1e-4.
    let w = check_against_fuzzylite::<7>("invkine1.original.fis", "invkine1.fuzzylite.fld", |y| {
        4e-4 * y.abs().max(1.0)
    });
    println!("invkine1 worst {w:e}");
    // The 3x3 MATLAB 2002 file reads and evaluates.
    let s = Tsk::<2, 3>::from_fis(&reference("invkine1.matlab2002-3x3.fis").unwrap()).unwrap();
    assert!(s.eval(&[8.0, 8.0]).is_finite());
    assert_eq!(s.rules().len(), 9);
}

/// `text` read as `Tsk<I, M>`, written, read again: equal.
fn round_trip<const I: usize, const M: usize>(text: &str) {
    let a = Tsk::<I, M>::from_fis(text).unwrap();
    assert_eq!(Tsk::<I, M>::from_fis(&a.to_fis().unwrap()).unwrap(), a);
}

#[test]
fn write_then_read_is_exact() {
    round_trip::<2, 2>(&fixture("two_by_two.fis"));
    round_trip::<2, 3>(&fixture("mixed.fis"));
    round_trip::<3, 2>(&fixture("three_inputs.fis"));
    round_trip::<2, 5>(&support::trained_fis().to_fis().unwrap());
    round_trip::<2, 7>(&shaped_grid::<7>().to_fis().unwrap());
}

#[test]
fn write_then_read_is_exact_on_real_matlab_files() {
    let Some(membrn1) = reference("membrn1.original.fis") else {
        return;
    };
    round_trip::<2, 2>(&membrn1);
    round_trip::<2, 3>(&reference("invkine1.matlab2002-3x3.fis").unwrap());
    round_trip::<2, 7>(&reference("invkine1.original.fis").unwrap());
}

#[test]
fn malformed_files_name_the_line() {
    let good = fixture("two_by_two.fis");
    let bad = good.replace(
        "MF2='high':'gbellmf',[2.6 2.35 3]",
        "MF2='high':'gbellmf',[2.6 x 3]",
    );
    match fis::parse(&bad) {
        Err(FuzzyError::Parse { line, found, .. }) => {
            assert_eq!(line, line_of(&good, "MF2='high'"));
            assert_eq!(found, "x");
        }
        other => panic!("{other:?}"),
    }
    let bad = good.replace("1 2, 2 (1) : 1", "1 2, 2 (1) 1");
    let want = line_of(&good, "1 2, 2 (1) : 1");
    assert!(
        matches!(fis::parse(&bad), Err(FuzzyError::Parse { line, .. }) if line == want),
        "{:?}",
        fis::parse(&bad)
    );
    // Structure that does not fit the layout is a clear error too.
    let e = Tsk::<2, 5>::from_fis(&good).unwrap_err();
    assert_eq!(
        e,
        FuzzyError::Layout {
            what: "membership functions of input 1".into(),
            found: 2,
            expected: 5
        }
    );
    assert!(e.to_string().contains("membership functions"), "{e}");
    let bad = good.replace("[4.8 2 0.5]", "[0 2 0.5]");
    let want = line_of(&good, "[4.8 2 0.5]");
    assert!(matches!(
        Tsk::<2, 2>::from_fis(&bad),
        Err(FuzzyError::Parse { line, .. }) if line == want
    ));
}

#[test]
fn far_outside_inputs_give_the_dominant_rule_not_nan() {
    let mut sys = Tsk::<2, 5>::grid([[-1.0, 1.0], [-1.0, 1.0]]).unwrap();
    sys.update_consequents(|k, c| c.constant = k as f64)
        .unwrap();
    // Bells: the firing strengths underflow to zero, the result stays a consequent value.
    for x in [[1e80, -1e80], [f64::MAX, f64::MAX], [-f64::MAX, 3e200]] {
        let y = sys.eval(&x);
        assert!(y.is_finite() && (0.0..=24.0).contains(&y), "{x:?} -> {y}");
        // The gradient is the fallback consequent's (constant here): zero, not NaN.
        assert_eq!(sys.eval_with_gradient(&x), (y, [0.0, 0.0]), "{x:?}");
    }
    // Narrow gaussians underflow already at x = 50; the dominant rule is the one with the
    // nearest centres: LP for input 1 (rule index 4·5) and LN for input 2 (+ 0).
    for i in 0..2 {
        for m in 0..5 {
            sys.set_membership(
                i,
                m,
                MembershipFn::gaussian(0.1, -1.0 + 0.5 * m as f64).unwrap(),
            )
            .unwrap();
        }
    }
    assert!((sys.eval(&[0.0, 0.0]) - 12.0).abs() < 1e-12);
    assert_eq!(sys.eval(&[50.0, -50.0]), 20.0);
    assert_eq!(sys.eval(&[-50.0, 40.0]), 4.0);
    // With a linear fallback consequent the gradient is its coefficients.
    sys.update_consequents(|k, c| {
        if k == 20 {
            c.coeffs = [0.5, -2.0]
        }
    })
    .unwrap();
    assert_eq!(
        sys.eval_with_gradient(&[50.0, -50.0]),
        (20.0 + 25.0 + 100.0, [0.5, -2.0])
    );
}

#[test]
fn anfis_matches_matlab_on_the_reference_surface() {
    let data = support::reference_surface();
    let initial = Tsk::<2, 5>::grid([[-1.0, 1.0], [-1.0, 1.0]]).unwrap();
    let t0 = std::time::Instant::now();
    let result = train(
        &initial,
        &data,
        None,
        &AnfisOptions {
            epochs: 50,
            ..Default::default()
        },
        |_: &_| Flow::Continue,
    )
    .unwrap();
    let per_epoch = t0.elapsed().as_secs_f64() / 50.0;
    let errs: Vec<f64> = result.history.iter().map(|r| r.training_rmse).collect();
    println!(
        "rmse per epoch {errs:?}\nsteps {:?}\nbest epoch {} ({per_epoch:.2e} s/epoch)",
        result
            .history
            .iter()
            .map(|r| r.step_size)
            .collect::<Vec<_>>(),
        result.best_epoch
    );
    let best = errs.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(best <= 1.5e-3, "best training rmse {best}");
    assert_eq!(result.termination, Termination::EpochLimit);
    // The returned system is the best epoch's, and evaluates to its recorded error.
    let again = rmse(&result.system, &data);
    assert!((again - best).abs() < 1e-15);
}

#[test]
fn observer_can_stop_and_checking_data_selects() {
    let data = support::reference_surface();
    let check = Dataset::new(
        vec![[0.05, -0.05], [0.5, 0.33]],
        vec![
            1.5 * 0.1f64.tanh() + 0.8 * (-0.05f64).tanh(),
            1.5 * 1f64.tanh() + 0.8 * 0.33f64.tanh(),
        ],
    )
    .unwrap();
    let initial = Tsk::<2, 5>::grid([[-1.0, 1.0], [-1.0, 1.0]]).unwrap();
    let mut seen = 0;
    let r = train(
        &initial,
        &data,
        Some(&check),
        &AnfisOptions {
            epochs: 20,
            ..Default::default()
        },
        |rep: &basedamp::fuzzy::anfis::EpochReport| {
            seen += 1;
            assert!(rep.checking_rmse.is_some());
            if rep.epoch == 5 {
                Flow::Stop
            } else {
                Flow::Continue
            }
        },
    )
    .unwrap();
    assert_eq!(seen, 5);
    assert_eq!(r.termination, Termination::Observer);
    let best = r
        .history
        .iter()
        .map(|h| h.checking_rmse.unwrap())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(r.history[r.best_epoch - 1].checking_rmse.unwrap(), best);
}

#[test]
fn bad_training_data_is_rejected() {
    assert!(matches!(
        Dataset::<2>::from_csv("e,de,u\n1,2,3\n4,5\n"),
        Err(FuzzyError::Data { row: 3, .. })
    ));
    assert!(matches!(
        Dataset::<2>::from_csv("1,2,3\n4,NaN,6\n"),
        Err(FuzzyError::Data { row: 2, .. })
    ));
    assert!(matches!(
        Dataset::<2>::from_csv("1,2,3\nx,y,z\n"),
        Err(FuzzyError::Data { row: 2, .. })
    ));
    let small = Dataset::<2>::from_csv("1,2,3\n4,5,6\n").unwrap();
    let initial = Tsk::<2, 5>::grid([[0.0, 5.0], [0.0, 5.0]]).unwrap();
    let e = train(&initial, &small, None, &AnfisOptions::default(), |_: &_| {
        Flow::Continue
    })
    .unwrap_err();
    assert!(e.to_string().contains("75 consequent parameters"), "{e}");
}

#[test]
fn integer_slope_shortcut_matches_powf() {
    // Slopes 1..=16 take powi; compare with the straightforward powf to 1e-12 relative.
    let mut worst: f64 = 0.0;
    for b in 1..=16 {
        for k in 0..2000 {
            let x = -40.0 + 0.04 * k as f64;
            let mf = MembershipFn::bell(1.7, b as f64, 0.3).unwrap();
            let naive = 1.0 / (1.0 + ((x - 0.3) / 1.7f64).abs().powf(2.0 * b as f64));
            let got = mf.eval(x);
            if naive > 0.0 {
                worst = worst.max(((got - naive) / naive).abs());
            }
        }
    }
    assert!(worst <= 1e-12, "worst relative error {worst:e}");
}

/// `sys` with its rules listed in reverse order: no longer the canonical grid, so it takes
/// the rule-by-rule path.
fn reversed<const M: usize>(sys: &Tsk<2, M>) -> Tsk<2, M> {
    Tsk::<2, M>::new(
        "reversed",
        sys.inputs().clone(),
        "out",
        sys.output().1,
        sys.consequent_labels().to_vec(),
        sys.consequents().to_vec(),
        sys.rules().iter().rev().copied().collect(),
    )
    .unwrap()
}

/// MATLAB's invkine1 (a 7 × 7 grid, the separated path), when the reference files are
/// there.
fn invkine1() -> Option<Tsk<2, 7>> {
    Some(Tsk::<2, 7>::from_fis(&reference("invkine1.original.fis")?).unwrap())
}

/// The separated grid's value and gradient against the rule-by-rule path's (of the rules
/// reversed, and [`Tsk::eval_rule_by_rule`]) at `n` points of `[lo, hi]²`.
fn check_separated<const M: usize>(sys: &Tsk<2, M>, lo: [f64; 2], hi: [f64; 2], n: usize) {
    let rev = reversed(sys);
    let mut seed = 0x9e37_u64 + M as u64;
    for _ in 0..n {
        let x = [0, 1].map(|i| lo[i] + (hi[i] - lo[i]) * uniform(&mut seed));
        let (a, b) = (sys.eval(&x), rev.eval(&x));
        assert!(
            (a - b).abs() <= 1e-12 * a.abs().max(1.0),
            "M = {M}, {x:?}: {a} vs {b}"
        );
        let (ya, ga) = sys.eval_with_gradient(&x);
        // The rule-by-rule path of the reversed rules, and the plain evaluation itself.
        for (yb, gb) in [rev.eval_with_gradient(&x), sys.eval_rule_by_rule(&x)] {
            assert!(
                (ya - yb).abs() <= 1e-12 * ya.abs().max(1.0),
                "M = {M}, {x:?}"
            );
            for k in 0..2 {
                let scale = ga[k].abs().max(ya.abs()).max(1.0);
                assert!(
                    (ga[k] - gb[k]).abs() <= 1e-12 * scale,
                    "M = {M}, ∂y/∂x{k} at {x:?}: {} vs {}",
                    ga[k],
                    gb[k]
                );
            }
        }
    }
}

/// A grid partition with fractional slopes and distinct consequents.
fn shaped_grid<const M: usize>() -> Tsk<2, M> {
    let mut sys = Tsk::<2, M>::grid([[-1.0, 1.0], [-2.0, 2.0]]).unwrap();
    for i in 0..2 {
        for m in 0..M {
            let MembershipFn::Bell { a, c, .. } = sys.inputs()[i].mfs[m] else {
                unreachable!("a grid partition is bells")
            };
            let b = 1.3 + 0.17 * (i * M + m) as f64;
            sys.set_membership(i, m, MembershipFn::bell(a, b, c).unwrap())
                .unwrap();
        }
    }
    sys.update_consequents(|k, c| {
        *c = Linear {
            coeffs: [(k as f64 * 0.7).sin(), (k as f64 * 1.3).cos()],
            constant: k as f64 / 10.0 - 1.0,
        }
    })
    .unwrap();
    sys
}

#[test]
fn separated_grid_sums_equal_the_rule_by_rule_sums() {
    if let Some(sys) = invkine1() {
        check_separated(&sys, [-6.0, 0.0], [17.0, 17.0], 400);
    }
    check_separated(&shaped_grid::<7>(), [-1.5, -2.5], [1.5, 2.5], 400);
    // Even and odd label counts: the packed pairs of the separated sums, with and without
    // a padded last pair.
    check_separated(&shaped_grid::<2>(), [-1.5, -2.5], [1.5, 2.5], 200);
    check_separated(&shaped_grid::<3>(), [-1.5, -2.5], [1.5, 2.5], 200);
    check_separated(&shaped_grid::<4>(), [-1.5, -2.5], [1.5, 2.5], 200);
    check_separated(&shaped_grid::<5>(), [-1.5, -2.5], [1.5, 2.5], 200);
    check_separated(&support::trained_fis(), [-1.2, -1.2], [1.2, 1.2], 200);
}

/// A small xorshift generator: the accuracy sweeps need millions of cases, more than
/// proptest's shrinking machinery is for.
fn uniform(seed: &mut u64) -> f64 {
    *seed ^= *seed << 13;
    *seed ^= *seed >> 7;
    *seed ^= *seed << 17;
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

/// The documented bound of `pow_abs`: relative error at most `2e-15 + 6e-16 |y ln x|`.
fn pow_bound(x: f64, y: f64) -> f64 {
    2e-15 + 6e-16 * (y * x.ln()).abs()
}

#[test]
fn pow_abs_meets_its_error_bound_against_the_platform_pow() {
    let mut seed = 0x9e37_79b9_7f4a_7c15;
    let (mut worst, mut checked) = (0.0f64, 0);
    for k in 0..3_000_000 {
        // Bases over 2^±60 and, every other case, within 10% of 1 where ln x is small.
        let x = if k % 2 == 0 {
            ((uniform(&mut seed) - 0.5) * 120.0).exp2()
        } else {
            1.0 + (uniform(&mut seed) - 0.5) * 0.2
        };
        let y = uniform(&mut seed) * 30.0;
        let reference = x.powf(y);
        if !(1e-300..1e300).contains(&reference) {
            continue;
        }
        let err = (basedamp::fuzzy::kernels::pow_abs(x, y) / reference - 1.0).abs();
        worst = worst.max(err / pow_bound(x, y));
        checked += 1;
    }
    assert!(checked > 2_000_000);
    assert!(worst <= 1.0, "worst error is {worst} times the bound");
    // Below the 1e-12 the fuzzy evaluation promises even at the fast path's |y ln x| = 700.
    assert!(pow_bound(std::f64::consts::E, 700.0) < 4.3e-13);
    println!("worst error: {worst:.3} of the bound");
}

#[test]
fn pow_abs_special_cases_follow_the_platform_pow() {
    use basedamp::fuzzy::kernels::pow_abs;
    let cases = [
        (0.0, 2.5),
        (-0.0, 2.5),
        (0.0, 0.0),
        (f64::INFINITY, 3.1),
        (f64::MIN_POSITIVE / 8.0, 0.3), // subnormal base
        (1e-200, 5.3),                  // underflows past e^-700
        (1e200, 5.3),                   // overflows past e^700
        (1.0, 7.7),
        (2.0, -1.5),
    ];
    for (x, y) in cases {
        let (got, want) = (pow_abs(x, y), x.abs().powf(y));
        assert!(
            got == want || (got / want - 1.0).abs() < pow_bound(x.abs(), y),
            "{x}^{y}: {got} vs {want}"
        );
    }
    assert!(pow_abs(f64::NAN, 2.0).is_nan());
    assert!((pow_abs(-0.5, 3.3) / 0.5f64.powf(3.3) - 1.0).abs() < pow_bound(0.5, 3.3));
}

#[test]
fn trained_bells_evaluate_within_1e_12_of_the_powf_evaluation() {
    // Non-integer slopes take the table-driven power; the reference takes one powf per bell.
    let mut fis = Tsk::<2, 5>::grid([[-1.0, 1.0], [-2.0, 2.0]]).unwrap();
    let mut seed = 7;
    for i in 0..2 {
        for m in 0..5 {
            let MembershipFn::Bell { a, b, c } = fis.inputs()[i].mfs[m] else {
                unreachable!()
            };
            let bell = MembershipFn::bell(
                a * (0.8 + 0.4 * uniform(&mut seed)),
                b + 0.9 * uniform(&mut seed) + 0.05,
                c + 0.1 * (uniform(&mut seed) - 0.5),
            );
            fis.set_membership(i, m, bell.unwrap()).unwrap();
        }
    }
    fis.update_consequents(|k, c| {
        *c = Linear {
            coeffs: [(k as f64 * 0.7).sin(), (k as f64 * 1.3).cos()],
            constant: k as f64 * 0.1 - 1.0,
        }
    })
    .unwrap();
    let mut worst = 0.0f64;
    for _ in 0..20_000 {
        let x = [
            (uniform(&mut seed) - 0.5) * 3.0,
            (uniform(&mut seed) - 0.5) * 6.0,
        ];
        let want = support::naive_eval(&fis, &x);
        worst = worst.max((fis.eval(&x) - want).abs() / want.abs().max(1.0));
    }
    assert!(worst < 1e-12, "worst relative difference {worst:e}");
}

#[test]
fn pow_abs_grid_redoes_only_the_lanes_outside_the_fast_path() {
    use basedamp::fuzzy::kernels::{pow_abs, pow_abs_grid};
    // One row of ordinary lanes, one mixing every fallback case among ordinary ones.
    let x = [
        [0.3, 1.7, 2.5, 0.01, 9.0],
        [0.0, 1e-200, 0.8, f64::INFINITY, -1.3],
    ];
    let y = [[4.2, 4.2, 3.9, 5.1, 2.2], [3.0, 5.3, 4.4, 2.0, 3.3]];
    let p = pow_abs_grid(&x, &y);
    for i in 0..2 {
        for k in 0..5 {
            let want = x[i][k].abs().powf(y[i][k]);
            assert!(
                p[i][k] == want || (p[i][k] / want - 1.0).abs() < pow_bound(x[i][k].abs(), y[i][k]),
                "lane ({i}, {k}): {} vs {want}",
                p[i][k]
            );
            assert_eq!(p[i][k], pow_abs(x[i][k], y[i][k]));
        }
    }
}

#[test]
fn large_and_odd_grids_take_the_same_powers() {
    use basedamp::fuzzy::kernels::{pow_abs, pow_abs_grid};
    // 3 × 45 = 135 elements: more than one block of the kernel, an odd count, and slow
    // lanes (zero, subnormal, infinite, NaN, beyond e^±700) in each block.
    let mut seed = 0x0dd_u64;
    let mut x = [[0.0; 45]; 3];
    let mut y = [[0.0; 45]; 3];
    for i in 0..3 {
        for k in 0..45 {
            x[i][k] = 10f64.powf(6.0 * uniform(&mut seed) - 3.0);
            y[i][k] = 0.2 + 8.0 * uniform(&mut seed);
        }
    }
    let specials = [0.0, 1e-310, f64::INFINITY, f64::NAN, 1e300];
    for (n, v) in specials.iter().enumerate() {
        x[n % 3][7 * n] = *v;
        x[(n + 1) % 3][40 - n] = -v;
    }
    let p = pow_abs_grid(&x, &y);
    for i in 0..3 {
        for k in 0..45 {
            let want = pow_abs(x[i][k], y[i][k]);
            assert!(
                p[i][k].to_bits() == want.to_bits(),
                "({i}, {k}): {} vs {want}",
                p[i][k]
            );
        }
    }
}

/// `∂y/∂x` against central differences at `n` points of `[lo, hi]²` (skipping points
/// within `1e-4` of a piecewise-linear function's corner, where the difference straddles
/// a kink), and the values against `eval`.
fn check_gradient<const M: usize>(sys: &Tsk<2, M>, lo: [f64; 2], hi: [f64; 2], corners: &[f64]) {
    let mut seed = 0x5eed_u64;
    let mut checked = 0;
    for _ in 0..2000 {
        let x = [0, 1].map(|i| lo[i] + (hi[i] - lo[i]) * uniform(&mut seed));
        if x.iter()
            .any(|v| corners.iter().any(|c| (v - c).abs() < 1e-4))
        {
            continue;
        }
        let (y, g) = sys.eval_with_gradient(&x);
        // The value goes through |t|^(2b−1)·|t| rather than |t|^(2b): equal to rounding
        // (the largest difference seen is 4.4e-15).
        let y_eval = sys.eval(&x);
        assert!(
            (y - y_eval).abs() <= 1e-14 * y_eval.abs().max(1.0),
            "value at {x:?}"
        );
        let scale = y.abs().max(1.0);
        for k in 0..2 {
            let h = 1e-6 * x[k].abs().max(1.0);
            let (mut xp, mut xm) = (x, x);
            xp[k] += h;
            xm[k] -= h;
            let fd = (sys.eval(&xp) - sys.eval(&xm)) / (2.0 * h);
            assert!(
                (g[k] - fd).abs() <= 1e-6 * scale.max(g[k].abs()),
                "∂y/∂x{k} at {x:?}: {} vs finite difference {fd}",
                g[k]
            );
        }
        checked += 1;
    }
    assert!(checked > 1500);
}

#[test]
fn tsk_gradient_matches_finite_differences() {
    // Trained (fractional) bells on the separated grid path.
    check_gradient(&support::trained_fis(), [-1.2, -1.2], [1.2, 1.2], &[]);
    // Integer slopes with non-trivial consequents.
    let mut grid = Tsk::<2, 5>::grid([[-1.0, 1.0], [-2.0, 2.0]]).unwrap();
    grid.update_consequents(|k, c| {
        *c = Linear {
            coeffs: [(k as f64 * 0.7).sin(), (k as f64 * 1.3).cos()],
            constant: k as f64 / 10.0 - 1.0,
        }
    })
    .unwrap();
    check_gradient(&grid, [-1.5, -2.5], [1.5, 2.5], &[]);
    // 7 fractional bells an input, as a grid (separated) and with its rules reversed (rule
    // by rule); the real MATLAB file with 7 bells an input when it is there.
    let sys = shaped_grid::<7>();
    check_gradient(&sys, [-1.5, -2.5], [1.5, 2.5], &[]);
    check_gradient(&reversed(&sys), [-1.5, -2.5], [1.5, 2.5], &[]);
    if let Some(sys) = invkine1() {
        check_gradient(&sys, [-6.0, 0.0], [17.0, 17.0], &[]);
        check_gradient(&reversed(&sys), [-6.0, 0.0], [17.0, 17.0], &[]);
    }
    // Gaussians, triangles and trapezoids, a rule weight and a don't-care antecedent.
    let mfs0 = [
        MembershipFn::gaussian(0.4, -0.5).unwrap(),
        MembershipFn::triangle(-1.0, 0.0, 1.0).unwrap(),
        MembershipFn::trapezoid(0.0, 0.5, 0.8, 1.5).unwrap(),
    ];
    let mfs1 = [
        MembershipFn::trapezoid(-2.0, -1.0, -0.5, 0.2).unwrap(),
        MembershipFn::gaussian(0.7, 0.1).unwrap(),
        MembershipFn::bell(0.6, 1.7, 0.9).unwrap(),
    ];
    let input = |name: &str, mfs: [MembershipFn; 3]| basedamp::fuzzy::Input {
        name: name.into(),
        range: [-2.0, 2.0],
        labels: ["a".into(), "b".into(), "c".into()],
        mfs,
    };
    let rules = vec![
        basedamp::fuzzy::Rule {
            antecedent: [Some(0), Some(1)],
            consequent: 0,
            weight: 1.0,
        },
        basedamp::fuzzy::Rule {
            antecedent: [Some(1), None],
            consequent: 1,
            weight: 0.6,
        },
        basedamp::fuzzy::Rule {
            antecedent: [Some(2), Some(0)],
            consequent: 2,
            weight: 1.0,
        },
        basedamp::fuzzy::Rule {
            antecedent: [None, Some(2)],
            consequent: 0,
            weight: 0.9,
        },
    ];
    let consequents = vec![
        Linear {
            coeffs: [1.0, -0.5],
            constant: 0.2,
        },
        Linear {
            coeffs: [-0.3, 0.8],
            constant: -1.0,
        },
        Linear {
            coeffs: [0.0, 2.0],
            constant: 0.5,
        },
    ];
    let mixed = Tsk::new(
        "mixed",
        [input("x1", mfs0), input("x2", mfs1)],
        "y",
        [-3.0, 3.0],
        vec!["f1".into(), "f2".into(), "f3".into()],
        consequents,
        rules,
    )
    .unwrap();
    let corners = [-1.0, 0.0, 1.0, 0.5, 0.8, 1.5, -2.0, -0.5, 0.2];
    check_gradient(&mixed, [-1.8, -1.8], [1.8, 1.8], &corners);
}

#[test]
fn memberships_and_slopes_agree_with_the_per_function_path() {
    let sys = support::trained_fis();
    for k in 0..200 {
        let x = [-1.3 + 0.013 * k as f64, 1.1 - 0.011 * k as f64];
        let (mu, dmu) = sys.memberships_and_slopes(&x);
        // μ from |t|^(2b−1)·|t| against μ from |t|^(2b): within both powers' bounds.
        let plain = sys.memberships(&x);
        for i in 0..2 {
            for m in 0..5 {
                let MembershipFn::Bell { a, b, c } = sys.inputs()[i].mfs[m] else {
                    unreachable!()
                };
                let t = ((x[i] - c) / a).abs();
                let tol = pow_bound(t, 2.0 * b) + pow_bound(t, 2.0 * b - 1.0) + 2.0 * f64::EPSILON;
                let (u, v) = (mu[i][m], plain[i][m]);
                assert!((u - v).abs() <= tol * v, "μ at {x:?}: {u} vs {v}");
            }
        }
        for i in 0..2 {
            for m in 0..5 {
                let (want_mu, want_d) = sys.inputs()[i].mfs[m].slope(x[i]);
                assert!((mu[i][m] - want_mu).abs() <= 1e-14, "μ at {x:?}");
                assert!(
                    (dmu[i][m] - want_d).abs() <= 1e-12 * want_d.abs().max(1.0),
                    "dμ at {x:?}"
                );
            }
        }
    }
    // At a bell's centre the slope is its limit, 0.
    let c = match sys.inputs()[0].mfs[2] {
        MembershipFn::Bell { c, .. } => c,
        _ => unreachable!(),
    };
    assert_eq!(sys.memberships_and_slopes(&[c, 0.3]).1[0][2], 0.0);
}

/// A tracking controller that only has `slow_control`, so it takes the trait's default
/// (differenced) rate.
struct Differenced<T>(T);

impl<T: TrackingController<2>> TrackingController<2> for Differenced<T> {
    fn slow_control(
        &self,
        e: &Vector2<f64>,
        e_dot: &Vector2<f64>,
        r: &Reference<2>,
    ) -> Vector2<f64> {
        self.0.slow_control(e, e_dot, r)
    }
}

#[test]
fn exact_slow_control_rates_match_the_differenced_default() {
    let fuzzy = support::fuzzy_pair();
    let pd = Pd {
        kp: Vector2::new(9.0, 16.0),
        kd: Vector2::new(6.0, 8.0),
    };
    let mut seed = 0xbeef_u64;
    for _ in 0..500 {
        let mut v = || 2.0 * uniform(&mut seed) - 1.0;
        let (e, e_dot) = (Vector2::new(v(), v()), Vector2::new(v(), v()));
        let r = Reference {
            q: Vector2::new(v(), v()),
            qd: Vector2::new(v(), v()),
            qdd: Vector2::new(3.0 * v(), 3.0 * v()),
        };
        let exact = [
            fuzzy.slow_control_with_rate(&e, &e_dot, &r),
            pd.slow_control_with_rate(&e, &e_dot, &r),
        ];
        let differenced = [
            Differenced(&fuzzy).slow_control_with_rate(&e, &e_dot, &r),
            Differenced(&pd).slow_control_with_rate(&e, &e_dot, &r),
        ];
        for ((u, rate), (u_fd, rate_fd)) in exact.iter().zip(&differenced) {
            // ū from the gradient path against slow_control's, equal to rounding.
            assert!(
                (u - u_fd).amax() <= 1e-14 * u_fd.amax().max(1.0),
                "{u} vs {u_fd}"
            );
            // The forward difference is first order in δ = 1e-4 s.
            let tol = 1e-3 * rate.amax().max(1.0);
            assert!(
                (rate - rate_fd).amax() <= tol,
                "{rate} vs {rate_fd} at e = {e}, ė = {e_dot}"
            );
        }
    }
}

/// A consequent update with a non-finite value is refused whole: the consequents and the
/// evaluation (which reads them through its own layout) stay as they were.
#[test]
fn refused_consequent_update_changes_nothing() {
    let mut fis = support::trained_fis();
    let (before, x) = (fis.clone(), [0.2, -0.3]);
    let err = fis
        .update_consequents(|k, c| {
            c.constant += 1.0;
            if k == 7 {
                c.coeffs[1] = f64::INFINITY;
            }
        })
        .unwrap_err();
    assert!(err.to_string().contains("consequent 8"), "{err}");
    assert_eq!(fis, before);
    assert_eq!(fis.eval(&x), before.eval(&x));
    // An accepted update moves every constant, and the evaluation with them.
    fis.update_consequents(|_, c| c.constant += 1.0).unwrap();
    assert!((fis.eval(&x) - (before.eval(&x) + 1.0)).abs() < 1e-12);
}

/// Bells with `b < 1/2` at and next to their centres, where `|t|^(2b−1)` (which the
/// batched slopes are formed from) is infinite or huge: the degrees still match the
/// per-function path, the slope is 0 at the centre and never NaN.
#[test]
fn flat_bells_at_their_centres_keep_their_degrees() {
    let mut fis = Tsk::<2, 5>::grid([[-1.0, 1.0], [-1.0, 1.0]]).unwrap();
    for i in 0..2 {
        for m in 0..5 {
            let c = -1.0 + 0.5 * m as f64;
            let b = [0.3, 0.05, 0.45, 0.02, 0.7][m];
            fis.set_membership(i, m, MembershipFn::bell(0.25, b, c).unwrap())
                .unwrap();
        }
    }
    let tiny = f64::MIN_POSITIVE / 16.0; // a subnormal offset
    for x in [
        [0.0, 0.5],
        [tiny, -tiny],
        [-0.5 + tiny, 1e-300],
        [0.3, -0.7],
    ] {
        let (mu, dmu) = fis.memberships_and_slopes(&x);
        for i in 0..2 {
            for m in 0..5 {
                let mf = fis.inputs()[i].mfs[m];
                let want = mf.eval(x[i]);
                assert!(
                    (mu[i][m] - want).abs() <= 1e-15 * want,
                    "μ at {x:?}: {} vs {want}",
                    mu[i][m]
                );
                assert!(!dmu[i][m].is_nan(), "dμ at {x:?}");
                let MembershipFn::Bell { c, .. } = mf else {
                    unreachable!()
                };
                if x[i] == c {
                    assert_eq!(dmu[i][m], 0.0);
                }
            }
        }
        let (y, _) = fis.eval_with_gradient(&x);
        assert!((y - fis.eval(&x)).abs() <= 1e-14 * y.abs().max(1.0));
    }
}

/// Every change to a system rebuilds its evaluator: after each of a sequence of changes
/// (premise functions, consequents, the output range; ANFIS's premise step is a unit test
/// of `fuzzy::anfis`), the compiled evaluation equals the
/// plain one at points where the weighted average and where the fallback decides.
#[test]
fn the_compiled_evaluator_follows_every_change() {
    let mut sys = shaped_grid::<5>();
    let agree = |sys: &Tsk<2, 5>, what: &str| {
        for x in [[0.3, -0.7], [-1.2, 2.2], [0.05, 0.0], [1e200, -1e200]] {
            let (y, g) = sys.eval_with_gradient(&x);
            let (yr, gr) = sys.eval_rule_by_rule(&x);
            let scale = yr.abs().max(1.0);
            assert!(
                (sys.eval(&x) - yr).abs() <= 1e-12 * scale,
                "{what} at {x:?}"
            );
            assert!((y - yr).abs() <= 1e-12 * scale, "{what} at {x:?}");
            for k in 0..2 {
                assert!(
                    (g[k] - gr[k]).abs() <= 1e-12 * gr[k].abs().max(scale),
                    "{what}"
                );
            }
        }
    };
    agree(&sys, "as built");
    sys.set_membership(0, 2, MembershipFn::bell(0.4, 3.3, 0.1).unwrap())
        .unwrap();
    agree(&sys, "a bell moved");
    sys.set_membership(1, 4, MembershipFn::gaussian(0.5, 1.5).unwrap())
        .unwrap();
    agree(&sys, "a gaussian among the bells");
    sys.update_consequents(|k, c| c.constant += (k as f64).sqrt())
        .unwrap();
    agree(&sys, "new consequents");
    sys.set_output_range([-2.0, 7.0]).unwrap();
    agree(&sys, "a new output range");
}
