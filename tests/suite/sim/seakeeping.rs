//! Deck motion from seakeeping and from an MRU record: the synthesized motion carries
//! `∫|H|² S dω` per DOF, its rates are derivatives, a table equals the model it tabulates,
//! the spline interpolates and keeps its acceleration continuous, and bad files are typed
//! errors naming the file, row and column.

use basedamp::model::SupportMotion;
use basedamp::sim::Spectrum;
use basedamp::sim::seakeeping::{
    DataError, DeckMotion, Dof, MruRecord, ParametricRao, Problem, RaoTable, Resonance,
    ResponseOperator, SeaError, SeaState,
};
use nalgebra::SVector;

fn vessel() -> ParametricRao {
    ParametricRao {
        heave: Resonance {
            natural_period: 8.0,
            damping_ratio: 0.3,
        },
        roll: Resonance {
            natural_period: 10.0,
            damping_ratio: 0.1,
        },
        pitch: Resonance {
            natural_period: 7.0,
            damping_ratio: 0.25,
        },
    }
}

fn sea(heading: f64) -> SeaState {
    SeaState {
        spectrum: Spectrum::Jonswap {
            hs: 2.0,
            tp: 8.0,
            gamma: 3.3,
        },
        heading,
        components: 512,
        seed: 4,
    }
}

const DOFS: [Dof; 3] = [Dof::Heave, Dof::Roll, Dof::Pitch];

/// The band a moment is integrated over: all frequencies (to 25 rad/s) for the motion
/// itself; the synthesis's band for its rates, whose spectra `ω²|H|²S`, `ω⁴|H|²S` of a
/// rotation decay only as `1/ω³`, `1/ω` (the quasi-static slope `k = ω²/g` grows), so that
/// the band's top decides them.
fn band(order: usize, s: &SeaState) -> (f64, f64) {
    if order == 0 {
        (0.0, 25.0)
    } else {
        s.spectrum.band()
    }
}

/// `∫ ω^(2n) |H|² S dω` over `(w0, w1)` by the midpoint rule (independent of the
/// synthesis's bins and random frequencies).
fn moment(
    rao: &impl ResponseOperator,
    dof: Dof,
    s: &SeaState,
    n: i32,
    (w0, w1): (f64, f64),
) -> f64 {
    let m = 400_000;
    let dw = (w1 - w0) / m as f64;
    (0..m)
        .map(|i| {
            let w = w0 + (i as f64 + 0.5) * dw;
            let h = rao.response(dof, w, s.heading).unwrap().norm_sqr();
            w.powi(2 * n) * h * s.spectrum.density(w) * dw
        })
        .sum()
}

/// Time-averaged squares of position, velocity and acceleration over a long record.
fn variances<M: SupportMotion<3>>(m: &M) -> [SVector<f64, 3>; 3] {
    let (n, dt) = (40_000, 0.1);
    let mut v = [SVector::zeros(); 3];
    for k in 0..n {
        let s = m.at(k as f64 * dt);
        v[0] += s.position.component_mul(&s.position);
        v[1] += s.velocity.component_mul(&s.velocity);
        v[2] += s.acceleration.component_mul(&s.acceleration);
    }
    v.map(|x| x / n as f64)
}

#[test]
fn deck_motion_variance_is_the_rao_squared_times_the_spectrum_per_dof() {
    let rao = vessel();
    // Bow quartering seas: heave, roll and pitch all move.
    let s = sea(150.0);
    let deck = DeckMotion::new(&rao, DOFS, &s).unwrap();
    let var = variances(&deck);
    for (i, dof) in DOFS.into_iter().enumerate() {
        for (order, v) in var.iter().enumerate() {
            let want = moment(&rao, dof, &s, order as i32, band(order, &s));
            let r = v[i] / want;
            eprintln!("{dof} order {order}: variance / ∫ω^(2n)|H|²S dω = {r:.4}");
            assert!(
                (r - 1.0).abs() < 0.05,
                "{dof} order {order}: {} vs {want}",
                v[i]
            );
        }
    }
    // Head seas roll nothing; beam seas pitch nothing.
    let head = variances(&DeckMotion::new(&rao, DOFS, &sea(180.0)).unwrap());
    assert!(head[0][1] < 1e-20 && head[0][2] > 1e-6);
    let beam = variances(&DeckMotion::new(&rao, DOFS, &sea(90.0)).unwrap());
    assert!(beam[0][2] < 1e-20 && beam[0][1] > 1e-6);
}

#[test]
fn deck_rates_are_derivatives_of_the_position_and_streamed_equals_direct() {
    // Read on a stage grid of 1 ms: the times below fall on it and off it.
    let deck = DeckMotion::new(&vessel(), DOFS, &sea(150.0))
        .unwrap()
        .with_stage_grid(1e-3)
        .unwrap();
    let e = 1e-3;
    let times: Vec<f64> = (0..400).map(|k| 0.731 * k as f64).collect();
    // Each DOF's largest rates over the times: the scale of the differences' errors.
    let (mut vmax, mut amax) = (SVector::<f64, 3>::zeros(), SVector::<f64, 3>::zeros());
    for &t in &times {
        let s = deck.at(t);
        vmax = vmax.sup(&s.velocity.abs());
        amax = amax.sup(&s.acceleration.abs());
    }
    for &t in &times {
        let (m, p, c) = (deck.at(t - e), deck.at(t + e), deck.at(t));
        let fd_v = (p.position - m.position) / (2.0 * e);
        let fd_a = (p.velocity - m.velocity) / (2.0 * e);
        // Central differences err by e²/6 times the third derivative: (ω e)²/6 < 4e-6 of
        // the rate at ω ≤ 4.7 rad/s (the sea's band).
        for i in 0..3 {
            assert!(
                (fd_v[i] - c.velocity[i]).abs() < 1e-5 * vmax[i],
                "t = {t}, {i}"
            );
            assert!(
                (fd_a[i] - c.acceleration[i]).abs() < 1e-5 * amax[i],
                "t = {t}, {i}"
            );
        }
        let direct = deck.synthesis().direct(t);
        assert!((direct[0] - c.position).amax() < 1e-12 * 4.0);
        assert!((direct[2] - c.acceleration).amax() < 1e-12 * 40.0);
    }
}

/// The parametric RAO written as a table (the module docs' format, rotations in deg/m).
fn tabulated(rao: &ParametricRao) -> String {
    let mut text = String::from(
        "# the parametric vessel, tabulated\ndof, heading (deg), frequency (rad/s), amplitude (deg/m), phase (deg)\n",
    );
    for dof in DOFS {
        for h in (0..360).step_by(15) {
            for i in 0..=400 {
                let w = 0.0125 * i as f64;
                let r = rao.response(dof, w, h as f64).unwrap();
                let unit = if dof.is_rotation() {
                    180.0 / std::f64::consts::PI
                } else {
                    1.0
                };
                let amp = r.norm() * unit;
                text += &format!(
                    "{dof}, {h}, {w}, {amp:.17e}, {:.17e}\n",
                    r.arg().to_degrees()
                );
            }
        }
    }
    text
}

#[test]
fn a_table_of_the_parametric_rao_gives_its_motion() {
    let rao = vessel();
    let table = RaoTable::parse("vessel.csv", &tabulated(&rao)).unwrap();
    assert_eq!(table.dofs().collect::<Vec<_>>(), DOFS);
    // At the nodes the table is the model; between, within the linear interpolation's error.
    for dof in DOFS {
        let (a, b) = (
            table.response(dof, 0.75, 45.0).unwrap(),
            rao.response(dof, 0.75, 45.0).unwrap(),
        );
        assert!((a - b).norm() < 1e-12 * b.norm().max(1e-3), "{dof}");
        let (a, b) = (
            table.response(dof, 0.781, 152.0).unwrap(),
            rao.response(dof, 0.781, 152.0).unwrap(),
        );
        assert!((a - b).norm() < 0.01 * b.norm(), "{dof}: {a} vs {b}");
    }
    let s = sea(150.0);
    let (from_table, from_model) = (
        variances(&DeckMotion::new(&table, DOFS, &s).unwrap()),
        variances(&DeckMotion::new(&rao, DOFS, &s).unwrap()),
    );
    for i in 0..3 {
        let r = from_table[0][i] / from_model[0][i];
        assert!((r - 1.0).abs() < 0.01, "{:?}: ratio {r}", DOFS[i]);
    }
}

/// A smooth deck motion sampled every `dt` s as an MRU record (heave in mm, roll in deg).
fn record(dt: f64, n: usize) -> String {
    let mut text = String::from("time (s), heave (mm), roll (deg)\n");
    for k in 0..n {
        let t = k as f64 * dt;
        let (h, r) = truth(t);
        text += &format!("{t}, {:.17e}, {:.17e}\n", h * 1e3, r.to_degrees());
    }
    text
}

fn truth(t: f64) -> (f64, f64) {
    (
        0.4 * (0.7 * t).sin() + 0.1 * (1.9 * t + 1.0).sin(),
        0.05 * (0.6 * t + 0.3).sin(),
    )
}

#[test]
fn the_mru_spline_interpolates_and_its_acceleration_is_continuous() {
    let rec = MruRecord::parse("mru.csv", &record(0.1, 601)).unwrap();
    assert_eq!(rec.time_range(), (0.0, 60.0));
    let m = rec.motion([Dof::Heave, Dof::Roll]).unwrap();
    for k in 0..601 {
        let t = k as f64 * 0.1;
        let (h, r) = truth(t);
        let s = m.at(t);
        assert!((s.position[0] - h).abs() < 1e-14 && (s.position[1] - r).abs() < 1e-15);
        // Continuity at the knot: the acceleration either side, 1e-9 s away.
        let (l, u) = (m.at(t - 1e-9), m.at(t + 1e-9));
        assert!((l.acceleration - u.acceleration).amax() < 1e-8, "t = {t}");
        assert!((l.velocity - u.velocity).amax() < 1e-8, "t = {t}");
    }
    // Rates are derivatives of the position (inside an interval).
    for k in 0..300 {
        let t = 0.1 * k as f64 + 0.043;
        let e = 1e-4;
        let (a, b, c) = (m.at(t - e), m.at(t + e), m.at(t));
        assert!(((b.position - a.position) / (2.0 * e) - c.velocity).amax() < 1e-7);
        assert!(((b.velocity - a.velocity) / (2.0 * e) - c.acceleration).amax() < 1e-7);
    }
    // Beyond the record: the tangent line, acceleration zero, continuous with the end.
    let (end, beyond) = (m.at(60.0), m.at(60.5));
    assert!((beyond.position - (end.position + end.velocity * 0.5)).amax() < 1e-12);
    assert!(end.acceleration.amax() < 1e-12 && beyond.acceleration.amax() == 0.0);
}

#[test]
fn the_mru_spline_converges_at_fourth_order_inside_the_record() {
    // Mid-interval errors away from the natural ends (whose zero curvature is not the
    // truth's): halving the sample step divides the position error by ≈ 16 and the
    // acceleration error by ≈ 4.
    let errors = |dt: f64| {
        let n = (60.0 / dt).round() as usize + 1;
        let m = MruRecord::parse("mru.csv", &record(dt, n))
            .unwrap()
            .motion([Dof::Heave])
            .unwrap();
        let (mut ep, mut ea) = (0.0f64, 0.0f64);
        let mut t = 20.0 + dt / 2.0;
        while t < 40.0 {
            let s = m.at(t);
            let exact_a = -0.4 * 0.49 * (0.7 * t).sin() - 0.1 * 3.61 * (1.9 * t + 1.0).sin();
            ep = ep.max((s.position[0] - truth(t).0).abs());
            ea = ea.max((s.acceleration[0] - exact_a).abs());
            t += dt;
        }
        (ep, ea)
    };
    let (p1, a1) = errors(0.2);
    let (p2, a2) = errors(0.1);
    eprintln!(
        "spline orders: position {:.2}, acceleration {:.2}",
        (p1 / p2).log2(),
        (a1 / a2).log2()
    );
    assert!(
        (12.0..20.0).contains(&(p1 / p2)),
        "position order: {p1:e} → {p2:e}"
    );
    assert!(
        (3.0..5.0).contains(&(a1 / a2)),
        "acceleration order: {a1:e} → {a2:e}"
    );
}

#[test]
fn an_mru_file_is_read_with_its_units() {
    let dir = std::env::temp_dir().join(format!("basedamp-mru-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("mru.csv");
    std::fs::write(
        &path,
        "# MRU on the crane pedestal\ntime (ms), pitch (deg), heave (cm)\n0, 1, 10\n100, 2, 20\n200, 3, 30\n",
    )
    .unwrap();
    let rec = MruRecord::read(&path).unwrap();
    let m = rec.motion([Dof::Heave, Dof::Pitch]).unwrap();
    let s = m.at(0.1);
    assert!((s.position[0] - 0.2).abs() < 1e-15);
    assert!((s.position[1] - 2f64.to_radians()).abs() < 1e-15);
    assert!(matches!(
        rec.motion([Dof::Roll]),
        Err(SeaError::MissingChannel { dof: Dof::Roll, .. })
    ));
    let missing = MruRecord::read(dir.join("none.csv")).unwrap_err();
    assert!(matches!(&missing, SeaError::Read { file, .. } if file.ends_with("none.csv")));
    std::fs::remove_dir_all(&dir).unwrap();
}

fn rao_error(body: &str) -> DataError {
    let text =
        format!("dof, heading (deg), frequency (rad/s), amplitude (rad/m), phase (deg)\n{body}");
    RaoTable::parse("rao.csv", &text).unwrap_err()
}

fn at(e: &DataError) -> (&str, usize, &str) {
    (e.file.as_str(), e.row, e.column.as_str())
}

#[test]
fn bad_rao_tables_are_typed_errors_naming_file_row_and_column() {
    let ok = "heave, 180, 0.5, 1.0, 0\nheave, 180, 1.0, 0.9, -5\n";
    assert!(
        RaoTable::parse(
            "rao.csv",
            &format!("dof, heading (deg), frequency (rad/s), amplitude (rad/m), phase (deg)\n{ok}")
        )
        .is_ok()
    );
    // A missing frequency: heading 90 lacks 1.0 (row 5 is where 1.5 stands instead).
    let e = rao_error(&format!(
        "{ok}heave, 90, 0.5, 1.0, 0\nheave, 90, 1.5, 0.9, 0\n"
    ));
    assert_eq!(at(&e), ("rao.csv", 5, "frequency (rad/s)"));
    assert_eq!(
        e.problem,
        Problem::MissingFrequency {
            heading: 90.0,
            frequency: 1.0
        }
    );
    // A heading that ends early lacks the rest.
    let e = rao_error(&format!("{ok}heave, 90, 0.5, 1.0, 0\n"));
    assert_eq!(
        (e.row, &e.problem),
        (
            4,
            &Problem::MissingFrequency {
                heading: 90.0,
                frequency: 1.0
            }
        )
    );
    // Non-monotone frequency.
    let e = rao_error("heave, 180, 0.5, 1.0, 0\nheave, 180, 0.4, 0.9, 0\n");
    assert_eq!(at(&e), ("rao.csv", 3, "frequency (rad/s)"));
    assert_eq!(
        e.problem,
        Problem::NotIncreasing {
            previous: 0.5,
            value: 0.4
        }
    );
    // NaN and negative amplitudes.
    let e = rao_error("heave, 180, 0.5, NaN, 0\n");
    assert_eq!(at(&e), ("rao.csv", 2, "amplitude (rad/m)"));
    assert!(matches!(e.problem, Problem::NotFinite(v) if v.is_nan()));
    let e = rao_error("heave, 180, 0.5, 1.0, 0\nroll, 180, 0.5, -0.1, 0\n");
    assert_eq!(
        (at(&e), e.problem.clone()),
        (("rao.csv", 3, "amplitude (rad/m)"), Problem::Negative(-0.1))
    );
    // Headings out of range.
    for h in ["360", "-10", "400"] {
        let e = rao_error(&format!("pitch, {h}, 0.5, 1.0, 0\n"));
        assert_eq!(at(&e), ("rao.csv", 2, "heading (deg)"));
        assert!(matches!(e.problem, Problem::HeadingOutOfRange(_)));
    }
    // An unknown DOF, a non-number, an unknown unit, an unknown column, a missing one.
    let e = rao_error("bob, 180, 0.5, 1.0, 0\n");
    assert_eq!(
        (at(&e), e.problem.clone()),
        (("rao.csv", 2, "dof"), Problem::UnknownDof("bob".into()))
    );
    let e = rao_error("heave, 180, fast, 1.0, 0\n");
    assert_eq!(at(&e), ("rao.csv", 2, "frequency (rad/s)"));
    let e = RaoTable::parse("r.csv", "dof, heading (grad), frequency (rad/s), amplitude (rad/m), phase (deg)\nheave, 1, 1, 1, 1\n").unwrap_err();
    assert_eq!(
        (at(&e), e.problem.clone()),
        (
            ("r.csv", 1, "heading (grad)"),
            Problem::UnknownUnit("grad".into())
        )
    );
    let e = RaoTable::parse(
        "r.csv",
        "dof, heading (deg), frequency (rad/s), phase (deg)\nheave, 1, 1, 1\n",
    )
    .unwrap_err();
    assert_eq!(
        (at(&e), e.problem.clone()),
        (("r.csv", 1, "amplitude"), Problem::MissingColumn)
    );
    // A short row.
    let e = rao_error("heave, 180, 0.5\n");
    assert_eq!(
        (at(&e), e.problem.clone()),
        (("rao.csv", 2, "amplitude (rad/m)"), Problem::MissingValue)
    );
    // Display names all three.
    let shown = rao_error("heave, 180, 0.5, -1, 0\n").to_string();
    assert!(shown.contains("rao.csv") && shown.contains("row 2") && shown.contains("amplitude"));
}

fn mru_error(text: &str) -> DataError {
    MruRecord::parse("mru.csv", text).unwrap_err()
}

#[test]
fn bad_mru_records_and_sea_states_are_typed_errors() {
    // A gap: 0.3 s missing after 0.2.
    let e = mru_error("time (s), heave (m)\n0, 0\n0.1, 0\n0.2, 0\n0.5, 0\n0.6, 0\n");
    assert_eq!(at(&e), ("mru.csv", 5, "time (s)"));
    assert!(
        matches!(e.problem, Problem::Gap { step, median } if (step - 0.3).abs() < 1e-12 && (median - 0.1).abs() < 1e-12)
    );
    // Unsorted time.
    let e = mru_error("time (s), heave (m)\n0, 0\n0.2, 0\n0.1, 0\n");
    assert_eq!(
        (at(&e), e.problem.clone()),
        (
            ("mru.csv", 4, "time (s)"),
            Problem::NotIncreasing {
                previous: 0.2,
                value: 0.1
            }
        )
    );
    // Unknown units, a missing unit, an unknown column.
    let e = mru_error("time (s), heave (ft)\n0, 0\n0.1, 0\n");
    assert_eq!(
        (at(&e), e.problem.clone()),
        (
            ("mru.csv", 1, "heave (ft)"),
            Problem::UnknownUnit("ft".into())
        )
    );
    let e = mru_error("time (s), roll (m)\n0, 0\n0.1, 0\n");
    assert_eq!(e.problem, Problem::UnknownUnit("m".into()));
    let e = mru_error("time, roll (deg)\n0, 0\n0.1, 0\n");
    assert_eq!(
        (at(&e), e.problem.clone()),
        (("mru.csv", 1, "time"), Problem::UnknownUnit(String::new()))
    );
    let e = mru_error("time (s), wobble (m)\n0, 0\n0.1, 0\n");
    assert_eq!(at(&e), ("mru.csv", 1, "wobble (m)"));
    let e = mru_error("time (s), heave (m), heave (mm)\n0, 0, 0\n0.1, 0, 0\n");
    assert_eq!(
        (at(&e), e.problem.clone()),
        (("mru.csv", 1, "heave (mm)"), Problem::DuplicateColumn)
    );
    // A NaN sample, too few rows.
    let e = mru_error("time (s), heave (m)\n0, 0\n0.1, nan\n");
    assert_eq!(at(&e), ("mru.csv", 3, "heave (m)"));
    let e = mru_error("time (s), heave (m)\n0, 0\n");
    assert_eq!(e.problem, Problem::TooFewRows { rows: 1, needed: 2 });
    // Sea states: heading out of range, components; a DOF the RAO lacks.
    for h in [360.0, -1.0, f64::NAN] {
        let e = DeckMotion::new(&vessel(), DOFS, &sea(h)).unwrap_err();
        assert!(matches!(e, SeaError::Parameter(p) if p.name == "SeaState heading (deg)"));
    }
    let e = DeckMotion::new(
        &vessel(),
        DOFS,
        &SeaState {
            components: 0,
            ..sea(0.0)
        },
    )
    .unwrap_err();
    assert!(matches!(e, SeaError::Parameter(p) if p.name == "SeaState components"));
    let e = DeckMotion::new(&vessel(), [Dof::Yaw], &sea(0.0)).unwrap_err();
    assert!(matches!(e, SeaError::MissingDof { dof: Dof::Yaw, .. }));
    let bad = ParametricRao {
        roll: Resonance {
            natural_period: -1.0,
            damping_ratio: 0.1,
        },
        ..vessel()
    };
    let e = DeckMotion::new(&bad, DOFS, &sea(0.0)).unwrap_err();
    assert!(
        matches!(e, SeaError::Parameter(p) if p.name == "ParametricRao roll natural_period (s)")
    );
}
