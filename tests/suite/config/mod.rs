//! A plant and a study in a TOML file: the shipped files load and a tiny study over each
//! runs; Table 1's file builds Table 1's plant; every refusal names the key and its line.

#[cfg(feature = "urdf")]
mod vessel;

use basedamp::config::{ConfigError, Design, Plant};
use basedamp::model::SeedPaper;
use basedamp::study::{StudyOptions, run_study};
use std::path::Path;

const PLANTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/plants");

/// Table 1's `[tune] families` line.
const FAMILIES: &str = "families = [\"stabilizer\", \"addon\", \"lqr\", \"shaper_zv\", \"shaper_zvd\", \"shaper_ei\", \"world\", \"rns\"]";

/// A shipped file, its study cut to one seed of 0.3 s runs (metrics from 0.1 s).
fn tiny(name: &str) -> String {
    let text = std::fs::read_to_string(Path::new(PLANTS).join(name)).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        let line = if line.starts_with("seeds =") {
            "seeds = 1"
        } else if line.starts_with("duration =") {
            "duration = 0.3"
        } else if line.starts_with("settle =") {
            continue;
        } else {
            line
        };
        out.push_str(line);
        out.push('\n');
        if line == "[experiment]" {
            out.push_str("settle = 0.1\n");
        }
    }
    out
}

fn runs(name: &str) -> usize {
    let design = Design::parse(&tiny(name), Path::new(PLANTS)).unwrap();
    let options = StudyOptions {
        threads: 2,
        ..StudyOptions::default()
    };
    let r = run_study(&design.space, design.experiment(), &options, &|| {}).unwrap();
    assert_eq!(r.len(), design.space.runs());
    assert_eq!(r.diverged(), 0, "{name}");
    r.len()
}

#[test]
fn table1_loads_and_a_tiny_study_over_it_runs() {
    assert_eq!(runs("table1.toml"), 24);
}

#[test]
fn the_three_link_heave_roll_platform_loads_and_a_tiny_study_over_it_runs() {
    assert_eq!(runs("three_link_heave_roll.toml"), 12);
}

#[cfg(feature = "urdf")]
#[test]
fn the_ur5_deck_loads_and_a_tiny_study_over_it_runs() {
    assert_eq!(runs("ur5_deck.toml"), 4);
}

#[test]
fn table1s_file_builds_table1s_plant() {
    let design = Design::parse(&tiny("table1.toml"), Path::new(PLANTS)).unwrap();
    let Plant::TwoLinksOneDof(study) = &design.plant else {
        panic!("two links on one DOF");
    };
    let paper = SeedPaper::default();
    let built = paper.build().unwrap();
    let p = &study.plant;
    assert_eq!(p.links, *built.links());
    let b = &p.base;
    let want = built.base();
    assert_eq!(
        (b.joints, b.inertia, b.stiffness, b.own_weight),
        (want.joints, want.inertia, want.stiffness, want.own_weight)
    );
    // The damping ratio 0.02 on the base carrying the arm's mass: Table 1's C_b.
    assert!((b.damping[(0, 0)] - paper.base_damping()).abs() < 1e-12 * paper.base_damping());
}

/// The line (1-based) of the first line of `text` that starts with `start`.
fn line_of(text: &str, start: &str) -> usize {
    text.lines()
        .position(|l| l.trim_start().starts_with(start))
        .unwrap()
        + 1
}

fn refusal(text: &str) -> ConfigError {
    match Design::parse(text, Path::new(PLANTS)) {
        Ok(_) => panic!("accepted"),
        Err(e) => e,
    }
}

#[test]
fn unknown_keys_are_refused_with_their_line() {
    let text = tiny("table1.toml").replace("lag = 0.01", "lag = 0.01\nlagg = 0.02");
    match refusal(&text) {
        ConfigError::Syntax { line, message } => {
            assert_eq!(line, line_of(&text, "lagg"));
            assert!(message.contains("lagg"), "{message}");
        }
        e => panic!("{e:?}"),
    }
    let text = tiny("table1.toml").replace("mass = 3.027", "mass = \"heavy\"");
    assert!(
        matches!(refusal(&text), ConfigError::Syntax { line, .. } if line == line_of(&text, "mass = \"heavy\""))
    );
}

#[test]
fn values_out_of_range_name_the_key_and_line() {
    let base = tiny("table1.toml");
    for (from, to, key, at) in [
        (
            "mass = 0.1194",
            "mass = -0.1194",
            "plant.links[2].mass",
            "mass = -0.1194",
        ),
        (
            "stiffness = [800.0]",
            "stiffness = [800.0, 1.0]",
            "base.stiffness",
            "stiffness =",
        ),
        ("lag = 0.01", "lag = -1.0", "actuators.lag", "lag ="),
        ("delay = 1", "delay = -1", "actuators.delay", "delay ="),
        ("hs = 0.05", "hs = 0.0", "sea.hs", "hs = 0.0"),
        (
            "base_rate = \"difference\"",
            "base_rate = \"guess\"",
            "sensors.base_rate",
            "base_rate",
        ),
        (
            "family = \"lqr\"",
            "family = \"pid\"",
            "controllers[4].family",
            "family = \"pid\"",
        ),
        (
            "posture = [0.4, 0.6]",
            "posture = [0.4]",
            "plant.posture",
            "posture",
        ),
    ] {
        let text = base.replace(from, to);
        match refusal(&text) {
            ConfigError::Invalid {
                key: k,
                line,
                reason,
            } => {
                assert_eq!((k.as_str(), line), (key, line_of(&text, at)), "{reason}");
            }
            e => panic!("{from} -> {to}: {e:?}"),
        }
    }
}

#[test]
fn unsupported_sizes_and_unknown_axes_are_refused_naming_them() {
    let text = tiny("table1.toml").replace(
        "[base]",
        "[[plant.links]]\nlength = 0.1\nmass = 0.1\n\n[base]",
    );
    match refusal(&text) {
        ConfigError::Unsupported {
            kind,
            links,
            dof,
            line,
        } => {
            assert_eq!((kind.as_str(), links, dof), ("planar", 3, 1));
            assert_eq!(line, line_of(&text, "kind ="));
        }
        e => panic!("{e:?}"),
    }
    let text = tiny("table1.toml").replace("name = \"payload\"", "name = \"wind\"");
    let e = refusal(&text);
    assert!(
        matches!(&e, ConfigError::Study { key, line, .. }
        if key.contains("wind") && *line == line_of(&text, "{ name = \"wind\"")),
        "{e:?}"
    );
    let text = tiny("table1.toml").replace("\"paper\", \"lqr\"]", "\"paper\", \"pid\"]");
    let e = refusal(&text);
    assert!(
        matches!(&e, ConfigError::Study { key, .. } if key.contains("controller")),
        "{e:?}"
    );
    let text = tiny("table1.toml").replace("values = [0.01, 0.05, 0.1]", "values = [0.01, -0.05]");
    let e = refusal(&text);
    assert!(
        matches!(&e, ConfigError::Study { key, .. } if key.contains("hs")),
        "{e:?}"
    );
}

#[test]
fn the_tune_section_is_read_and_its_keys_are_checked_with_their_lines() {
    use basedamp::tune::TunableKind;
    let base = tiny("table1.toml");
    let d = Design::parse(&base, Path::new(PLANTS)).unwrap();
    let t = &d.tuning;
    // The file lists every family, in the order of `TunableKind::ALL`.
    assert_eq!(t.families, TunableKind::ALL);
    // `tiny` sets every `seeds =` to 1, the study's and the tuning's.
    assert_eq!((t.seeds, t.base_seed), (1, 1001));
    assert_eq!(
        (
            t.budgets.joint_error,
            t.budgets.tip_error,
            t.budgets.peak_torque
        ),
        (1.5, 1.5, 2.0)
    );
    assert_eq!((t.options.start_points, t.options.max_iterations), (3, 40));
    // Without the section, the defaults.
    let start = base.find("[tune]").unwrap();
    let without = Design::parse(&base[..start], Path::new(PLANTS)).unwrap();
    assert_eq!(without.tuning, basedamp::config::Tuning::default());
    let text = base.replace("max_iterations = 40", "max_iterations = 40\nmax_iter = 3");
    assert!(
        matches!(refusal(&text), ConfigError::Syntax { line, message }
            if line == line_of(&text, "max_iter =") && message.contains("max_iter")),
    );
    for (from, to, key) in [
        (
            "joint_error_budget = 1.5",
            "joint_error_budget = 0.0",
            "tune.joint_error_budget",
        ),
        (
            "peak_torque_budget = 2.0",
            "peak_torque_budget = -2.0",
            "tune.peak_torque_budget",
        ),
        (
            FAMILIES,
            "families = [\"stabilizer\", \"pid\"]",
            "tune.families",
        ),
        (FAMILIES, "families = [\"lqr\", \"lqr\"]", "tune.families"),
        (FAMILIES, "families = []", "tune.families"),
        ("start_points = 3", "start_points = 1", "tune.start_points"),
        ("base_seed = 1001", "base_seed = -1", "tune.base_seed"),
    ] {
        let text = base.replace(from, to);
        match refusal(&text) {
            ConfigError::Invalid { key: k, line, .. } => {
                assert_eq!((k.as_str(), line), (key, line_of(&text, to)), "{to}");
            }
            e => panic!("{to}: {e:?}"),
        }
    }
    // Zero tuning seeds: the tuning set would have no scenarios.
    let text = format!(
        "{}{}",
        &base[..start],
        base[start..].replacen("seeds = 1", "seeds = 0", 1)
    );
    match refusal(&text) {
        ConfigError::Invalid { key, line, .. } => {
            assert_eq!(
                (key.as_str(), line),
                ("tune.seeds", line_of(&text, "seeds = 0"))
            );
        }
        e => panic!("{e:?}"),
    }
}
