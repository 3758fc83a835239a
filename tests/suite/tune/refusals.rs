//! Bad input to the tuner: typed errors naming the argument and the value, before any run.

use super::grid::{scenarios, study};
use basedamp::study::{Axis, StudyError};
use basedamp::tune::{Budgets, Gain, Objective, Tunable, TuneError, TuneOptions, grid, tune};

#[test]
fn empty_or_non_finite_gain_ranges_are_refused_with_the_gain_and_the_range() {
    for (low, high, reason) in [
        (0.5, 0.5, "empty"),
        (0.5, 0.1, "empty"),
        (f64::NAN, 1.0, "finite"),
        (0.1, f64::INFINITY, "finite"),
        (0.0, 1.0, "positive"),
        (-1.0, 1.0, "positive"),
    ] {
        let e = Gain::new("zeta", low, high).unwrap_err();
        let TuneError::GainRange {
            gain, reason: r, ..
        } = &e
        else {
            panic!("{e:?}");
        };
        assert_eq!(gain, "zeta");
        assert!(r.contains(reason), "{low} {high}: {r}");
        let text = e.to_string();
        assert!(
            text.contains("zeta") && text.contains(&format!("{low}")),
            "{text}"
        );
    }
    assert!(Gain::new("zeta", 0.1, 0.2).is_ok());
}

#[test]
fn zero_scenarios_and_the_tuners_own_axes_are_refused() {
    let s = study();
    let none = Objective::new(&s, &scenarios(0, 1), Budgets::default(), 1);
    assert!(matches!(none, Err(TuneError::NoScenarios)));
    for axis in ["controller", "zeta", "lqr_base"] {
        let mut set = scenarios(1, 1);
        set.axes.push(if axis == "controller" {
            Axis::labels(axis, &["undamped"]).unwrap()
        } else {
            Axis::numbers(axis, &[0.1]).unwrap()
        });
        match Objective::new(&s, &set, Budgets::default(), 1) {
            Err(TuneError::Study(StudyError::Axis { axis: a, .. })) => assert_eq!(a, axis),
            other => panic!("{axis}: {:?}", other.err()),
        }
    }
}

#[test]
fn bad_budgets_options_and_grid_shapes_are_refused() {
    let s = study();
    for budgets in [
        Budgets {
            joint_error: 0.0,
            ..Budgets::default()
        },
        Budgets {
            tip_error: f64::NAN,
            ..Budgets::default()
        },
        Budgets {
            peak_torque: -1.0,
            ..Budgets::default()
        },
    ] {
        let e = Objective::new(&s, &scenarios(1, 1), budgets, 1)
            .err()
            .unwrap();
        assert!(
            matches!(&e, TuneError::Parameter(p) if p.name.starts_with("Budgets::")),
            "{e:?}"
        );
    }
    // A tiny objective (one scenario of 0.6 s) for the shapes and options.
    let mut short = study();
    short.testbed.timing.duration = 0.6;
    let set = basedamp::tune::Scenarios {
        axes: vec![],
        ..scenarios(1, 1)
    };
    let objective = Objective::new(&short, &set, Budgets::default(), 1).unwrap();
    let t = Tunable::add_on(Gain::new("zeta", 0.05, 0.5).unwrap());
    for shape in [vec![], vec![3, 3], vec![0]] {
        let e = grid(&objective, &t, &shape).unwrap_err();
        assert!(matches!(e, TuneError::GridShape { gains: 1, .. }), "{e:?}");
    }
    assert_eq!(grid(&objective, &t, &[3]).unwrap().len(), 3);
    let bad = TuneOptions {
        start_points: 1,
        ..TuneOptions::default()
    };
    let e = tune(&objective, &t, &bad).unwrap_err();
    assert!(
        matches!(&e, TuneError::Parameter(p) if p.name == "TuneOptions::start_points"),
        "{e:?}"
    );
}
