//! The summary statistics against independent computations: Welford's one-pass mean and
//! variance, percentiles from their definition by counting, Student's t quantiles against
//! the tables, and the confidence interval's coverage by simulation.

use basedamp::study::{RunTable, Statistics, student_t_quantile, summarize, summary_csv};

/// A deterministic, skewed sample (a log-normal-like spread).
fn sample(n: usize, seed: u64) -> Vec<f64> {
    let mut x = seed;
    (0..n)
        .map(|_| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = ((x >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
            (3.0 * u).exp() - 0.5
        })
        .collect()
}

#[test]
fn mean_and_deviation_match_welfords_one_pass() {
    for n in [2, 3, 10, 101] {
        let v = sample(n, n as u64);
        let (mut mean, mut m2) = (0.0, 0.0);
        for (k, x) in v.iter().enumerate() {
            let d = x - mean;
            mean += d / (k + 1) as f64;
            m2 += d * (x - mean);
        }
        let st = Statistics::of(&v).unwrap();
        assert!(
            (st.mean - mean).abs() < 1e-12 * mean.abs().max(1.0),
            "n {n}"
        );
        let std = (m2 / (n - 1) as f64).sqrt();
        assert!(
            (st.std - std).abs() < 1e-12 * std,
            "n {n}: {} vs {std}",
            st.std
        );
        assert_eq!(st.n, n);
    }
    let one = Statistics::of(&[2.5]).unwrap();
    assert_eq!((one.mean, one.std, one.ci95), (2.5, 0.0, None));
    assert!(Statistics::of(&[]).is_none());
}

/// The type-7 percentile `p` of `v` by its defining property: with `h = (n − 1) p`, the
/// value lies between the order statistics `⌊h⌋` and `⌈h⌉` found by counting (how many
/// values are below each candidate), at the fraction `h − ⌊h⌋` between them.
fn percentile_by_counting(v: &[f64], p: f64) -> f64 {
    let h = (v.len() - 1) as f64 * p;
    let order = |k: usize| {
        *v.iter()
            .find(|x| {
                let below = v.iter().filter(|y| y < x).count();
                let equal = v.iter().filter(|y| y == x).count();
                below <= k && k < below + equal
            })
            .unwrap()
    };
    let (lo, hi) = (order(h.floor() as usize), order(h.ceil() as usize));
    lo + (h - h.floor()) * (hi - lo)
}

#[test]
fn percentiles_match_their_definition_by_counting() {
    for n in [1, 2, 5, 20, 37] {
        let v = sample(n, 7 + n as u64);
        let st = Statistics::of(&v).unwrap();
        for (k, p) in [0.05, 0.25, 0.5, 0.75, 0.95].iter().enumerate() {
            let want = percentile_by_counting(&v, *p);
            assert!(
                (st.percentiles[k] - want).abs() < 1e-12 * want.abs().max(1.0),
                "n {n} p {p}: {} vs {want}",
                st.percentiles[k]
            );
        }
        assert_eq!(st.min, v.iter().copied().fold(f64::INFINITY, f64::min));
        assert_eq!(st.max, v.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    }
}

#[test]
fn student_t_quantiles_match_the_tables() {
    // t₀.₉₇₅ (two-sided 95%) from the standard tables, and the normal limit.
    for (dof, t) in [
        (1.0, 12.706_204_736),
        (2.0, 4.302_652_730),
        (4.0, 2.776_445_105),
        (9.0, 2.262_157_163),
        (19.0, 2.093_024_054),
        (29.0, 2.045_229_642),
        (1e7, 1.959_964_2),
    ] {
        let got = student_t_quantile(0.975, dof);
        assert!((got - t).abs() < 2e-8 * t, "dof {dof}: {got} vs {t}");
        assert!((student_t_quantile(0.025, dof) + t).abs() < 2e-8 * t);
    }
    // One degree of freedom is the Cauchy distribution: tan(π(p − 1/2)).
    for p in [0.6, 0.9, 0.99] {
        let want = (std::f64::consts::PI * (p - 0.5)).tan();
        assert!((student_t_quantile(p, 1.0) - want).abs() < 1e-9 * want);
    }
    assert!(student_t_quantile(1.0, 3.0).is_nan() && student_t_quantile(0.5, 0.0).is_nan());
}

/// The 95% interval of the mean of 5 normal values covers the true mean 95% of the time.
#[test]
fn the_confidence_interval_covers_the_mean_as_often_as_it_says() {
    let mut x = 12345u64;
    let mut uniform = || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((x >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    let trials = 20_000;
    let mut covered = 0;
    for _ in 0..trials {
        let v: Vec<f64> = (0..5)
            .map(|_| {
                let (u, w) = (uniform(), uniform());
                3.0 + 2.0 * (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * w).cos()
            })
            .collect();
        let (lo, hi) = Statistics::of(&v).unwrap().ci95.unwrap();
        covered += usize::from(lo <= 3.0 && 3.0 <= hi);
    }
    let rate = covered as f64 / trials as f64;
    // Binomial standard error 0.0015: within four of them.
    assert!((rate - 0.95).abs() < 0.006, "coverage {rate}");
}

#[test]
fn the_summary_groups_runs_and_counts_divergences() {
    let csv = "run,seed,controller,status,diverged_at (s),m (1)\n\
               0,11,a,completed,,1\n1,12,a,completed,,3\n2,11,b,diverged,0.5,\n\
               3,12,b,completed,,4\n4,13,a,completed,,\n";
    let table = RunTable::parse(csv).unwrap();
    let rows = summarize(&table, &["controller"]).unwrap();
    assert_eq!(rows.len(), 2);
    let a = &rows[0];
    assert_eq!((a.group[0].as_str(), a.runs, a.diverged), ("a", 3, 0));
    let st = a.statistics.unwrap();
    assert_eq!((st.n, st.mean), (2, 2.0));
    let b = &rows[1];
    assert_eq!((b.runs, b.diverged, b.statistics.unwrap().n), (2, 1, 1));
    let text = summary_csv(&["controller"], &rows);
    let fields = text.lines().next().unwrap().split(',').count();
    assert!(
        text.lines().all(|l| l.split(',').count() == fields),
        "{text}"
    );
    // A paired ratio: b's runs over a's of the same seed.
    let rel = table.relative_to("m (1)", "controller", "a").unwrap();
    let col = rel.column("m (1) / a").unwrap();
    let ratios: Vec<&str> = rel.rows().iter().map(|r| r[col].as_str()).collect();
    assert_eq!(ratios, ["1", "1", "", "1.3333333333333333", ""]);
}
