//! The families issue 23 item 4 asks for besides the stabilizer and the LQR — each input
//! shaper type, world-frame tip tracking, reaction-null-space control — tuned on equal terms
//! (the same objective, tracking bandwidth and budgets): the tuned point matches or beats a
//! small grid over the same gains and scenarios, and holds on seeds outside the tuning set.

use super::grid::{scenarios, study};
use basedamp::presets::{DeckArm, RedundantArm};
use basedamp::study::{Outcome, PlanarPlant, PlantFamily, StepStudy, StudyError};
use basedamp::tune::{
    Budgets, Evaluation, Objective, Tunable, TunableKind, TuneError, TuneOptions, Tuned, grid, tune,
};
use nalgebra::{SVector, Vector2};

/// Tune `t` on `objective`; the tuned cost within 1% of the best of a `points` grid over
/// the same ranges (through the same objective), and no divergence on `fresh`'s seeds.
fn tuned_against_grid<F: PlantFamily<N, P>, const N: usize, const P: usize>(
    objective: &Objective<'_, F, N, P>,
    fresh: &Objective<'_, F, N, P>,
    t: &Tunable,
    points: &[usize],
) -> Tuned
where
    F::Plant: Sync,
{
    let g = grid(objective, t, points).unwrap();
    let grid_best: &Evaluation = g.iter().min_by(|a, b| a.cost.total_cmp(&b.cost)).unwrap();
    let tuned = tune(objective, t, &TuneOptions::default()).unwrap();
    let best = &tuned.best;
    eprintln!(
        "{}: grid best {} cost {:.5}; tuned {} cost {:.5} (base {:.4}, joint {:.4}, tip {:.4}, \
         torque {:.4}, least ζ {:?}) in {} evaluations",
        t.name(),
        t.describe(&grid_best.gains),
        grid_best.cost,
        t.describe(&best.gains),
        best.cost,
        best.base_ratio,
        best.joint_ratio,
        best.tip_ratio,
        best.torque_ratio,
        best.achieved_damping,
        tuned.evaluations.len()
    );
    assert!(
        best.cost <= 1.01 * grid_best.cost,
        "{}: tuned {} against the grid's {}",
        t.name(),
        best.cost,
        grid_best.cost
    );
    let runs = fresh.runs(tuned.family()).unwrap();
    let diverged = runs
        .iter()
        .filter(|o| matches!(o, Outcome::Diverged { .. }))
        .count();
    assert_eq!(diverged, 0, "{} on seeds outside the tuning set", t.name());
    tuned
}

/// Guards the shaper types and the world-frame tip tracking as tunable families on Table 1
/// (its test bed, two sea states): each matches a 4×3 grid, holds on 10 new seeds; a shaper
/// has no base damping, which is an absent achieved damping and no divergence (it used to
/// be taken for one), while the world-frame family's stabilizer reports its damping.
#[test]
fn shapers_and_world_tip_tracking_match_a_grid_on_table1_and_hold_on_new_seeds() {
    let study = study();
    let objective = Objective::new(&study, &scenarios(1, 11), Budgets::default(), 0).unwrap();
    let fresh = Objective::new(&study, &scenarios(5, 90_001), Budgets::default(), 0).unwrap();
    let families = Tunable::for_plant(study.truth(), &study.plant.posture).unwrap();
    let mut seen = 0;
    for t in &families {
        match t.kind() {
            TunableKind::Shaper(_) => {
                let tuned = tuned_against_grid(&objective, &fresh, t, &[4, 3]);
                assert_eq!(tuned.best.diverged, 0, "{}", t.name());
                assert!(
                    tuned
                        .evaluations
                        .iter()
                        .all(|e| e.achieved_damping.is_none()),
                    "{}",
                    t.name()
                );
                assert!(tuned.best.cost < 10.0, "{}: {:?}", t.name(), tuned.best);
                seen += 1;
            }
            TunableKind::WorldTip => {
                let tuned = tuned_against_grid(&objective, &fresh, t, &[4, 3]);
                assert!(tuned.best.achieved_damping.is_some_and(|z| z > 0.0));
                seen += 1;
            }
            TunableKind::NullSpace => {
                // Table 1's arm has two links: no null space for a planar tip.
                let e = t.check_on(&study).unwrap_err();
                assert!(
                    format!("{e:?}").contains("ReactionNullSpace joints N"),
                    "{e:?}"
                );
            }
            _ => {}
        }
    }
    assert_eq!(seen, 4);
}

/// The redundant Table 1 arm (three links) on Table 1's base, at a bent mid-range posture
/// with the tip 0.3 m out, on the same test bed and seas as `grid::study`.
fn redundant_study() -> StepStudy<PlanarPlant<3, 1>, 3, 1> {
    let arm = RedundantArm::default();
    let plant = arm.build().unwrap();
    let (posture, _) = arm.mid_range_posture(Vector2::new(0.3, 0.0), 1.0).unwrap();
    let table1 = study();
    let mut s = StepStudy::new(PlanarPlant {
        links: *plant.links(),
        base: *plant.base(),
        gravity: plant.gravity(),
        posture,
    })
    .unwrap();
    // Table 1's test bed (`support::table1_step_study`), for three joints.
    let t = &table1.testbed;
    s.testbed.timing = t.timing;
    s.testbed.actuators.lag = SVector::repeat(t.actuators.lag[0]);
    s.testbed.actuators.delay = t.actuators.delay;
    s.testbed.sensors = t.sensors;
    s.base_rate = table1.base_rate;
    s.settle = table1.settle;
    s.amplitude = SVector::repeat(0.1);
    s.sea = table1.sea.clone();
    s
}

/// Guards the reaction null space as a tunable family: on the redundant arm its tuned gains
/// match a 4×3 grid and hold on 10 new seeds, and it reports its damping; on a plant whose
/// base rotates (the heave + roll platform) it is refused before any run, naming why.
#[test]
fn reaction_null_space_matches_a_grid_on_the_redundant_arm_and_is_refused_on_a_rolling_base() {
    let study = redundant_study();
    let objective = Objective::new(&study, &scenarios(1, 11), Budgets::default(), 0).unwrap();
    let fresh = Objective::new(&study, &scenarios(5, 90_001), Budgets::default(), 0).unwrap();
    let families = Tunable::for_plant(study.truth(), &study.plant.posture).unwrap();
    let t = families
        .iter()
        .find(|t| t.kind() == TunableKind::NullSpace)
        .unwrap();
    t.check_on(&study).unwrap();
    let tuned = tuned_against_grid(&objective, &fresh, t, &[4, 3]);
    assert!(tuned.best.achieved_damping.is_some_and(|z| z > 0.0));
    assert!(tuned.best.base_ratio < 1.0, "{:?}", tuned.best);

    let deck = crate::common::platform();
    let rolling = StepStudy::new(PlanarPlant {
        links: *deck.links(),
        base: *deck.base(),
        gravity: deck.gravity(),
        posture: DeckArm::start(),
    })
    .unwrap();
    let e = t.check_on(&rolling).unwrap_err();
    assert!(
        matches!(
            &e,
            TuneError::Study(StudyError::Unsupported { reason, .. }) if reason.contains("translating")
        ),
        "{e:?}"
    );
}
