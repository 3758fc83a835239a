//! The fuzz campaign on URDF import (as `fuzzy::fuzz` does for the `.fis` and CSV
//! readers): mutated descriptions (byte flips, truncations, deleted or duplicated
//! elements, numbers replaced by NaN, infinities, huge, tiny or negative values) of the
//! small arm of `model::urdf` (and the UR5 when `BASEDAMP_URDF_DIR` names its folder)
//! give an error or an arm, never a panic or a hang; an arm they give builds a model or
//! a typed error, and its dynamics run.

use super::urdf::{URDF, deck};
use basedamp::model::spatial::SpatialArmOnBase;
use basedamp::model::spatial::urdf::parse_arm;
use basedamp::model::{BaseManipulator, State};
use nalgebra::{SVector, Vector3};
use proptest::prelude::*;
use proptest::sample::Index;
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// One edit of a description.
#[derive(Debug, Clone)]
enum Edit {
    /// Byte `at` set to `byte` (the result read as UTF-8, lossily).
    Flip { at: Index, byte: u8 },
    /// Cut after `at` bytes.
    Truncate { at: Index },
    /// The `k`-th `<link>` or `<joint>` element removed.
    Delete { k: Index },
    /// The `k`-th `<link>` or `<joint>` element written twice.
    Duplicate { k: Index },
    /// The `k`-th number in an attribute replaced by `by`.
    Number { k: Index, by: &'static str },
}

const NUMBERS: [&str; 12] = [
    "NaN", "nan", "inf", "-inf", "1e308", "-1e308", "1e400", "1e-320", "-5", "-0", "0", "1e150",
];

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<Index>(), any::<u8>()).prop_map(|(at, byte)| Edit::Flip { at, byte }),
        any::<Index>().prop_map(|at| Edit::Truncate { at }),
        any::<Index>().prop_map(|k| Edit::Delete { k }),
        any::<Index>().prop_map(|k| Edit::Duplicate { k }),
        (any::<Index>(), proptest::sample::select(&NUMBERS[..]))
            .prop_map(|(k, by)| Edit::Number { k, by }),
    ]
}

/// The byte ranges of the `<link>` and `<joint>` elements (self-closing or not).
fn elements(text: &str) -> Vec<(usize, usize)> {
    let mut found = Vec::new();
    for (tag, close) in [("<link", "</link>"), ("<joint", "</joint>")] {
        let mut from = 0;
        while let Some(p) = text[from..].find(tag) {
            let start = from + p;
            let Some(gt) = text[start..].find('>') else {
                break;
            };
            let end = if text[..start + gt].ends_with('/') {
                start + gt + 1
            } else {
                match text[start..].find(close) {
                    Some(c) => start + c + close.len(),
                    None => break,
                }
            };
            found.push((start, end));
            from = start + tag.len();
        }
    }
    found
}

/// The byte ranges of the numbers inside attribute values.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut found = Vec::new();
    let mut in_value = false;
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        if b == b'"' {
            in_value = !in_value;
            i += 1;
        } else if in_value && (b.is_ascii_digit() || b == b'-' || b == b'.') {
            let start = i;
            while i < bytes.len() && matches!(bytes[i], b'0'..=b'9' | b'-' | b'.' | b'e' | b'+') {
                i += 1;
            }
            found.push((start, i));
        } else {
            i += 1;
        }
    }
    found
}

fn apply(text: &str, e: &Edit) -> String {
    match e {
        Edit::Flip { at, byte } => {
            let mut bytes = text.as_bytes().to_vec();
            if !bytes.is_empty() {
                let i = at.index(bytes.len());
                bytes[i] = *byte;
            }
            String::from_utf8_lossy(&bytes).into_owned()
        }
        Edit::Truncate { at } => {
            let bytes = &text.as_bytes()[..at.index(text.len() + 1)];
            String::from_utf8_lossy(bytes).into_owned()
        }
        Edit::Delete { k } | Edit::Duplicate { k } => {
            let found = elements(text);
            if found.is_empty() {
                return text.to_string();
            }
            let (start, end) = found[k.index(found.len())];
            if matches!(e, Edit::Delete { .. }) {
                format!("{}{}", &text[..start], &text[end..])
            } else {
                format!("{}{}", &text[..end], &text[start..])
            }
        }
        Edit::Number { k, by } => {
            let found = numbers(text);
            if found.is_empty() {
                return text.to_string();
            }
            let (start, end) = found[k.index(found.len())];
            format!("{}{by}{}", &text[..start], &text[end..])
        }
    }
}

/// What a description gave.
#[derive(Debug, PartialEq)]
enum Outcome {
    Refused,
    ArmRefusedByModel,
    Model,
}

/// Import `text` to `end` as an arm of `N` joints, mount it on the deck and run its
/// dynamics, on a thread: a panic or a case slower than `limit` fails.
fn bounded<const N: usize>(text: String, end: &'static str) -> Result<Outcome, String> {
    let (tx, rx) = mpsc::channel();
    let start = Instant::now();
    let worker = std::thread::spawn(move || {
        let outcome = match parse_arm::<N>(&text, end) {
            Err(e) => {
                // A message, and a chain of causes that ends.
                assert!(!e.to_string().is_empty());
                let mut cause: Option<&dyn std::error::Error> = Some(&e);
                for _ in 0..8 {
                    cause = cause.and_then(|c| c.source());
                }
                assert!(cause.is_none(), "{e:?}");
                Outcome::Refused
            }
            Ok(arm) => {
                // What the import accepts is finite.
                for l in &arm.links {
                    assert!(l.body.mass.is_finite() && l.body.mass > 0.0, "{arm:?}");
                    assert!(l.joint.axis.iter().all(|v| v.is_finite()), "{arm:?}");
                }
                assert!(arm.root.mass.is_finite(), "{arm:?}");
                match SpatialArmOnBase::new(arm, deck(), Vector3::new(0.0, 0.0, -9.81)) {
                    Err(_) => Outcome::ArmRefusedByModel,
                    Ok(m) => {
                        let s = State::<N, 6> {
                            q: SVector::repeat(0.3),
                            xb: SVector::repeat(0.01),
                            qd: SVector::repeat(0.2),
                            xbd: SVector::repeat(0.05),
                        };
                        let _ = m.forward_dynamics(&s, &SVector::zeros(), &SVector::zeros());
                        Outcome::Model
                    }
                }
            }
        };
        let _ = tx.send(outcome);
    });
    let limit = Duration::from_secs(1);
    match rx.recv_timeout(limit) {
        Ok(outcome) => {
            let _ = worker.join();
            Ok(outcome)
        }
        Err(mpsc::RecvTimeoutError::Timeout) => {
            Err(format!("no answer after {:?} (a hang)", start.elapsed()))
        }
        Err(mpsc::RecvTimeoutError::Disconnected) => {
            Err(format!("panicked: {:?}", worker.join().err()))
        }
    }
}

fn ur5() -> Option<String> {
    let dir = std::env::var("BASEDAMP_URDF_DIR").ok()?;
    let path = std::path::Path::new(&dir).join("ur5_robot.urdf");
    Some(std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())))
}

/// The unedited descriptions give models, and the edits reach what they aim at (the
/// properties below are not vacuous).
#[test]
fn the_seeds_give_models_and_the_edits_bite() {
    assert_eq!(bounded::<3>(URDF.to_string(), "tcp"), Ok(Outcome::Model));
    assert_eq!(elements(URDF).len(), 15);
    assert!(numbers(URDF).len() > 60);
    // An element written twice is refused (a duplicate name), and so is a number made NaN.
    let (start, end) = elements(URDF)[3];
    let twice = format!("{}{}", &URDF[..end], &URDF[start..]);
    assert_eq!(bounded::<3>(twice, "tcp"), Ok(Outcome::Refused));
    let (start, end) = numbers(URDF)[10];
    let nan = format!("{}NaN{}", &URDF[..start], &URDF[end..]);
    assert_eq!(bounded::<3>(nan, "tcp"), Ok(Outcome::Refused));
    if let Some(text) = ur5() {
        assert_eq!(bounded::<6>(text.clone(), "ee_link"), Ok(Outcome::Model));
        assert!(elements(&text).len() > 10 && numbers(&text).len() > 50);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(crate::common::fuzz_cases(1000)))]

    #[test]
    fn mutated_small_description(edits in proptest::collection::vec(edit(), 1..4)) {
        let mut text = URDF.to_string();
        for e in &edits {
            text = apply(&text, e);
        }
        let outcome = bounded::<3>(text.clone(), "tcp");
        prop_assert!(outcome.is_ok(), "{:?} on {:?}:\n{}", outcome, edits, text);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(crate::common::fuzz_cases(200)))]

    #[test]
    fn mutated_ur5_when_the_folder_is_given(edits in proptest::collection::vec(edit(), 1..4)) {
        let Some(mut text) = ur5() else {
            return Ok(());
        };
        for e in &edits {
            text = apply(&text, e);
        }
        let outcome = bounded::<6>(text.clone(), "ee_link");
        prop_assert!(outcome.is_ok(), "{:?} on {:?}", outcome, edits);
    }
}
