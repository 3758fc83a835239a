//! Do no harm (issue 23): every base-damping controller, with its defaults, on Table 1 and on
//! a 3-link arm on a heaving and rolling 200 kg platform, under JONSWAP sea states from
//! Hs 0.01 to 0.5 (the `--sea` scale of step_experiment), on the ideal loop and the
//! test-bed preset, with and without a torque limit, 20 seeds each: no divergence where the
//! run without base damping completes, and each scenario's base rms (over its 20 seeds, on
//! every base DOF) at most 1.02 times that of the same family without base damping on the
//! same excitations.

use crate::common::platform;
use basedamp::control::{
    Acceleration, AddOnController, CompositeController, Controller, DampedLeastSquares, Erased,
    Estimated, FilteredDifference, FullStateLqr, FullStateWeights, Pd, Stabilizer,
    WorldTipTracking,
};
use basedamp::control::{DampingReport, DampingWarning};
use basedamp::model::{BaseManipulator, SeedPaper, State, TipKinematics};
use basedamp::presets::DeckArm;
use basedamp::reference::StepPulse;
use basedamp::sim::observe::Record;
use basedamp::sim::{
    Actuators, Excitation, LoopOptions, Rk4Stepper, Sensors, Spectrum, Testbed, simulate_with,
};
use nalgebra::{SVector, Vector2, Vector3};
use std::f64::consts::TAU;

/// One scenario of the set.
#[derive(Debug, Clone, Copy)]
pub struct Scenario {
    pub hs: f64,
    pub testbed: bool,
    pub torque_limited: bool,
    pub seed: u64,
}

/// What a family's pair of runs gave: the base rms per DOF without and with base damping
/// (`None` for a run that did not complete), and the damped run's report.
#[derive(Debug, Clone)]
pub struct Pair {
    pub family: &'static str,
    pub without: Option<Vec<f64>>,
    pub with: Option<(Vec<f64>, Option<DampingReport>)>,
}

type Boxed<'a, const N: usize, const P: usize> =
    Box<dyn Controller<N, P, Diagnostics = Acceleration<N>> + 'a>;

/// The seconds a run lasts and the start of the window scored. The window holds a move of
/// the arm (Table 1's pulses switch every second, the platform's arm moves at 2 s) and
/// several periods of every base mode and of the sea: Table 1's base 0.42 s (7 periods),
/// the platform's heave 0.67 s and roll 1 s (4 and 3), the sea's peak 1 s (3). Every run
/// is paired with the run without base damping on the same excitation, so the comparison
/// needs no long-run statistics; the divergences the issue found (Hs 0.2 and 0.5 on
/// Table 1) grow within a few base periods.
const DURATION: f64 = 3.5;
const SCORED_FROM: f64 = 0.5;

fn testbed<const N: usize, const P: usize>(
    s: &Scenario,
    gain: SVector<f64, P>,
    limit: f64,
) -> Testbed<N, P> {
    let excitation = Excitation::random(
        &Spectrum::Jonswap {
            hs: s.hs,
            tp: 1.0,
            gamma: 3.3,
        },
        gain,
        48,
        s.seed,
    )
    .unwrap();
    let mut t = Testbed {
        timing: LoopOptions {
            duration: DURATION,
            plant_step: 1e-3,
            ..LoopOptions::default()
        },
        excitation,
        ..Testbed::default()
    };
    if s.testbed {
        t.actuators = Actuators {
            lag: SVector::repeat(0.01),
            delay: 1,
            ..Actuators::default()
        };
        t.sensors = Sensors {
            base_noise: 1e-4,
            base_rate: None,
            encoder_resolution: Some(TAU / 4096.0),
            seed: s.seed,
            ..Sensors::default()
        };
    }
    if s.torque_limited {
        t.actuators.torque_limit = SVector::repeat(limit);
    }
    t
}

fn base_rms<const N: usize, const P: usize, D>(run: &[basedamp::sim::Sample<N, P, D>]) -> Vec<f64> {
    (0..P)
        .map(|d| {
            basedamp::experiments::metrics::rms(
                run.iter()
                    .filter(|s| s.t >= SCORED_FROM)
                    .map(|s| s.state.xb[d]),
            )
        })
        .collect()
}

/// Run every family with and without its base damping on one plant.
#[allow(clippy::too_many_arguments)]
fn families<M, const N: usize, const P: usize>(
    truth: &M,
    s: &Scenario,
    gain: SVector<f64, P>,
    limit: f64,
    reference: &StepPulse<N>,
    x0: State<N, P>,
) -> Vec<Pair>
where
    M: BaseManipulator<N, P> + TipKinematics<N, P> + Clone,
{
    let bed = testbed::<N, P>(s, gain, limit);
    let run = |c: &mut dyn Controller<N, P, Diagnostics = Acceleration<N>>| {
        let mut c: Boxed<N, P> = if s.testbed {
            Box::new(Estimated::new(c, FilteredDifference::new(60.0).unwrap()))
        } else {
            Box::new(c)
        };
        let mut record = Record::new();
        simulate_with(
            truth,
            &mut Rk4Stepper,
            &mut *c,
            reference,
            x0,
            &bed,
            &mut record,
        )
        .ok()
        .map(|end| (base_rms(&record.into_samples()), end.damping))
    };
    let without = |c: &mut dyn Controller<N, P, Diagnostics = Acceleration<N>>| {
        run(c).map(|(rms, report)| {
            assert!(
                report.is_none(),
                "an undamped run reports damping: {report:?}"
            );
            rms
        })
    };
    let pd = Pd::from_poles(8.0, 1.0);
    let m = truth.clone();
    let composite = |st| Erased(CompositeController::new(m.clone(), pd, st));
    let addon = |st| Erased(AddOnController::new(m.clone(), pd, st));
    let world = |st| {
        Erased(WorldTipTracking::new(m.clone(), pd, st, DampedLeastSquares::default()).unwrap())
    };
    let lqr = |base, rate| {
        Erased(
            FullStateLqr::new(m.clone(), FullStateWeights::new(8.0, base, rate).unwrap()).unwrap(),
        )
    };
    let on = Stabilizer::damping(0.3).unwrap();
    let off = Stabilizer::off();
    vec![
        Pair {
            family: "composite",
            without: without(&mut composite(off)),
            with: run(&mut composite(on)),
        },
        Pair {
            family: "add-on",
            without: without(&mut addon(off)),
            with: run(&mut addon(on)),
        },
        Pair {
            family: "world tip",
            without: without(&mut world(off)),
            with: run(&mut world(on)),
        },
        Pair {
            family: "full-state LQR",
            without: run(&mut lqr(0.0, 0.0)).map(|(rms, _)| rms),
            with: run(&mut lqr(1e8, 1e5)),
        },
    ]
}

/// The Table 1 plant (the paper's step pulse, 200 N per metre of wave, as `--sea`).
pub fn table1(s: &Scenario) -> Vec<Pair> {
    let plant = SeedPaper::default().closed_form().unwrap();
    let reference = StepPulse::paper(SVector::zeros());
    let x0 = State::at_rest(Vector2::zeros(), SVector::zeros());
    families(&plant, s, SVector::repeat(200.0), 1.2, &reference, x0)
}

/// The platform (a step move of the arm, 2 kN per metre of wave on heave, 100 N m on roll:
/// at Hs 0.5 about 6 cm of heave and 0.1 rad of roll).
pub fn deck(s: &Scenario) -> Vec<Pair> {
    let plant = platform();
    let reference = StepPulse {
        amplitude: Vector3::new(0.4, -0.3, 0.3),
        offset: DeckArm::start(),
        half_period: 2.0,
    };
    let x0 = State::at_rest(DeckArm::start(), SVector::zeros());
    families(
        &plant,
        s,
        SVector::<f64, 2>::new(2.0e3, 100.0),
        40.0,
        &reference,
        x0,
    )
}

/// The set's sea states (Hs, m, the `--sea` scale; peak period 1 s).
const SEAS: [f64; 4] = [0.01, 0.05, 0.2, 0.5];
const SEEDS: u64 = 20;

/// One row of the table: a plant, a family, a sea state, a loop, a torque limit, over the
/// seeds.
#[derive(Debug, Clone, Default)]
struct Row {
    /// The largest ratio of a single seed's run.
    worst: f64,
    /// Per base DOF, the sums of squared rms without and with base damping over the seeds.
    pooled: Vec<(f64, f64)>,
    diverged: usize,
    undamped_diverged: usize,
    achieved: f64,
    warned: usize,
    runs: usize,
}

/// The table in docs/damping.md is this test's output (`--nocapture`).
#[test]
fn every_base_damping_controller_does_no_harm_across_the_scenario_set() {
    let mut cases = Vec::new();
    for plant in ["Table 1", "platform"] {
        for hs in SEAS {
            for testbed in [false, true] {
                for torque_limited in [false, true] {
                    cases.push((plant, hs, testbed, torque_limited));
                }
            }
        }
    }
    let work = |&(plant, hs, testbed, torque_limited): &(&'static str, f64, bool, bool)| {
        let mut rows: Vec<(&'static str, Row)> = Vec::new();
        for seed in 0..SEEDS {
            let s = Scenario {
                hs,
                testbed,
                torque_limited,
                seed: 1000 + seed,
            };
            let pairs = if plant == "Table 1" {
                table1(&s)
            } else {
                deck(&s)
            };
            for p in pairs {
                let i = match rows.iter().position(|(f, _)| *f == p.family) {
                    Some(i) => i,
                    None => {
                        rows.push((
                            p.family,
                            Row {
                                worst: 0.0,
                                achieved: f64::INFINITY,
                                ..Row::default()
                            },
                        ));
                        rows.len() - 1
                    }
                };
                let r = &mut rows[i].1;
                r.runs += 1;
                match (&p.without, &p.with) {
                    (None, _) => r.undamped_diverged += 1,
                    (Some(_), None) => r.diverged += 1,
                    (Some(a), Some((b, report))) => {
                        let ratio = a.iter().zip(b).map(|(a, b)| b / a).fold(0.0, f64::max);
                        r.worst = r.worst.max(ratio);
                        r.pooled.resize(a.len(), (0.0, 0.0));
                        for (p, (a, b)) in r.pooled.iter_mut().zip(a.iter().zip(b)) {
                            p.0 += a * a;
                            p.1 += b * b;
                        }
                        let report = report.expect("a base-damping run reports its damping");
                        r.achieved = r.achieved.min(report.achieved);
                        if report.warnings().next().is_some() {
                            r.warned += 1;
                        }
                    }
                }
            }
        }
        rows.into_iter()
            .map(|(f, r)| ((plant, hs, testbed, torque_limited), f, r))
            .collect::<Vec<_>>()
    };
    // Two threads, the scenarios split between them.
    let (a, b) = cases.split_at(cases.len() / 2);
    let results: Vec<_> = std::thread::scope(|sc| {
        let ha = sc.spawn(|| a.iter().flat_map(work).collect::<Vec<_>>());
        let hb = sc.spawn(|| b.iter().flat_map(work).collect::<Vec<_>>());
        let mut r = ha.join().unwrap();
        r.extend(hb.join().unwrap());
        r
    });
    println!(
        "| plant | Hs (m) | loop | torque limit | controller | base rms ratio (scenario) | worst seed | diverged (undamped diverged) | least ζ achieved | runs warned |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let mut failures = Vec::new();
    for ((plant, hs, testbed, limited), family, r) in &results {
        // The scenario's base rms over its seeds, with base damping against without, on the
        // worst base DOF.
        let ratio = r
            .pooled
            .iter()
            .map(|(a, b)| (b / a).sqrt())
            .fold(0.0, f64::max);
        let row = format!(
            "| {plant} | {hs} | {} | {} | {family} | {ratio:.3} | {:.3} | {} ({}) | {:.4} | {} |",
            if *testbed { "test bed" } else { "ideal" },
            if *limited { "yes" } else { "no" },
            r.worst,
            r.diverged,
            r.undamped_diverged,
            r.achieved,
            r.warned
        );
        println!("{row}");
        if r.diverged > 0 || ratio > 1.02 {
            failures.push(row);
        }
    }
    assert!(failures.is_empty(), "harm done:\n{}", failures.join("\n"));
}

/// A request the platform does not allow: ζ = 0.3 asked of a 6 kg arm on a 200 kg platform,
/// where the regularization gives way (issue 23's ζ = 0.0097); the run says so with a typed
/// warning, and a modest request on Table 1 warns of nothing.
#[test]
fn asking_for_more_damping_than_achievable_is_a_typed_warning() {
    let s = Scenario {
        hs: 0.01,
        testbed: false,
        torque_limited: false,
        seed: 7,
    };
    let report = |pairs: Vec<Pair>| {
        pairs
            .into_iter()
            .find(|p| p.family == "composite")
            .and_then(|p| p.with)
            .and_then(|(_, r)| r)
            .expect("the composite run completes and reports")
    };
    let r = report(deck(&s));
    let w: Vec<DampingWarning> = r.warnings().collect();
    assert!(
        w.iter().any(
            |w| matches!(w, DampingWarning::Unachievable { requested, achieved }
            if *requested == 0.3 && *achieved < 0.1)
        ),
        "{r}: {w:?}"
    );
    let plant = SeedPaper::default().closed_form().unwrap();
    let bed = testbed::<2, 1>(&s, SVector::repeat(200.0), 1.2);
    let mut c = CompositeController::new(
        &plant,
        Pd::from_poles(8.0, 1.0),
        Stabilizer::damping(0.1).unwrap(),
    );
    let hold = basedamp::reference::Reference::hold(Vector2::new(0.4, 0.6));
    let end = simulate_with(
        &plant,
        &mut Rk4Stepper,
        &mut c,
        &hold,
        State::at_rest(Vector2::new(0.4, 0.6), SVector::zeros()),
        &bed,
        &mut Record::new(),
    )
    .unwrap();
    let r = end.damping.unwrap();
    assert_eq!(r.warnings().count(), 0, "{r}");
    assert!(
        (r.achieved - 0.1).abs() < 1e-6 && r.requested == Some(0.1),
        "{r}"
    );
}
