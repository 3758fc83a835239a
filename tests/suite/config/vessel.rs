//! The vessel case in a file (issue 25 item 5): the shipped file builds the example's
//! built-in case and gives the same run bit for bit; every refusal names the key and its
//! line.

use super::line_of;
use basedamp::config::{ConfigError, VesselDesign};
use basedamp::experiments::vessel::{SeaDeck, VesselCase, supply_vessel_rao};
use basedamp::model::spatial::urdf::parse_arm_with_limits;
use std::path::Path;

const PLANTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/plants");

/// The shipped file with its runs cut to `duration`.
fn file(duration: f64) -> String {
    let text = std::fs::read_to_string(Path::new(PLANTS).join("vessel_ur5.toml")).unwrap();
    text.replace("duration = 40.0", &format!("duration = {duration:?}"))
}

fn refusal(text: &str) -> ConfigError {
    match VesselDesign::parse(text, Path::new(PLANTS)) {
        Ok(_) => panic!("accepted"),
        Err(e) => e,
    }
}

#[test]
fn the_shipped_vessel_file_gives_the_built_in_case_bit_for_bit() {
    let design = VesselDesign::parse(&file(3.0), Path::new(PLANTS)).unwrap();
    let urdf = std::fs::read_to_string(Path::new(PLANTS).join("ur5_class.urdf")).unwrap();
    let (arm, limits) = parse_arm_with_limits::<6>(&urdf, "tool").unwrap();
    let built_in = VesselCase::ur5(arm, limits, 0.02, 3.0, 1.0).unwrap();
    let sea = SeaDeck::jonswap(&supply_vessel_rao(), (1.5, 9.0, 180.0), 200, 3).unwrap();
    assert_eq!(design.sea_state, (1.5, 9.0, 180.0));
    assert_eq!(design.case.posture, built_in.posture);
    assert_eq!(design.case.pedestal(), built_in.pedestal());
    assert_eq!(design.case.deck_loop, built_in.deck_loop);
    let samples = |case: &VesselCase, sea: &SeaDeck| {
        let case = case.clone().with_prediction(Some(Default::default()));
        let mut out = Vec::new();
        let score = case.run(sea, |s, locked| out.push((*s, *locked))).unwrap();
        (out, score)
    };
    let (a, sa) = samples(&design.case, &design.sea);
    let (b, sb) = samples(&built_in, &sea);
    assert_eq!(a.len(), 3001);
    assert!(a == b, "the runs differ");
    assert_eq!(sa, sb);
}

#[test]
fn vessel_file_refusals_name_the_key_and_line() {
    let base = file(3.0);
    // Unknown keys, in any table.
    for (from, to, bad) in [
        (
            "latency = 0.02",
            "latency = 0.02\nlatencyy = 0.1",
            "latencyy",
        ),
        ("seed = 3", "seed = 3\nswell = 1.0", "swell"),
        (
            "plant_step = 0.001",
            "plant_step = 0.001\nsample_rate = 500.0",
            "sample_rate",
        ),
        (
            "heave = { period = 6.0, damping_ratio = 0.4 }",
            "heave = { period = 6.0, damping = 0.4 }",
            "heave = {",
        ),
    ] {
        let text = base.replace(from, to);
        match refusal(&text) {
            ConfigError::Syntax { line, message } => {
                assert_eq!(line, line_of(&text, bad), "{message}");
            }
            e => panic!("{to}: {e:?}"),
        }
    }
    // Values out of their domain.
    for (from, to, key, at) in [
        ("hs = 1.5", "hs = -1.5", "vessel.sea.hs", "hs ="),
        ("tp = 9.0", "tp = nan", "vessel.sea.tp", "tp ="),
        (
            "latency = 0.02",
            "latency = -0.02",
            "vessel.latency",
            "latency =",
        ),
        (
            "pedestal = [-2.0, 0.0, 2.0]",
            "pedestal = [-2.0, 0.0]",
            "vessel.pedestal",
            "pedestal",
        ),
        (
            "roll = { period = 10.0, damping_ratio = 0.15 }",
            "roll = { period = 10.0, damping_ratio = 0.0 }",
            "vessel.rao.roll.damping_ratio",
            "roll =",
        ),
        (
            "components = 200",
            "components = 0",
            "vessel.sea.components",
            "components",
        ),
        (
            "duration = 3.0",
            "duration = 0.0",
            "loop.duration",
            "duration",
        ),
        (
            "posture = [0.0, 0.643",
            "posture = [0.643",
            "plant.posture",
            "posture",
        ),
        (
            "[vessel.rao]",
            "[vessel.rao]\ntable = \"raos.csv\"",
            "vessel.rao.table",
            "table",
        ),
    ] {
        let text = base.replace(from, to);
        assert_ne!(text, base, "{from}");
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
    // The library's refusals, chained: a heading out of range, a missing RAO table.
    let text = base.replace("heading = 180.0", "heading = 400.0");
    match refusal(&text) {
        e @ ConfigError::Case { .. } => {
            assert!(e.to_string().contains("vessel.sea"), "{e}");
            let cause = std::error::Error::source(&e).unwrap().to_string();
            assert!(cause.contains("heading"), "{cause}");
        }
        e => panic!("{e:?}"),
    }
    let text = base
        .replace("heave = { period = 6.0, damping_ratio = 0.4 }\n", "")
        .replace("roll = { period = 10.0, damping_ratio = 0.15 }\n", "")
        .replace(
            "pitch = { period = 5.0, damping_ratio = 0.6 }\n",
            "table = \"missing.csv\"\n",
        );
    match refusal(&text) {
        ConfigError::Case { key, line, source } => {
            assert_eq!(
                (key.as_str(), line),
                ("vessel.rao.table", line_of(&text, "table"))
            );
            assert!(source.to_string().contains("missing.csv"), "{source}");
        }
        e => panic!("{e:?}"),
    }
}
