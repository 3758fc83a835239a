//! The tuner against a 200-point grid search on Table 1 (issue 23, "what must hold").

use crate::support::table1_step_study;
use basedamp::study::{Axis, Outcome, PlanarPlant, StepStudy};
use basedamp::tune::{
    Budgets, Evaluation, Objective, Scenarios, Tunable, TunableKind, TuneOptions, frontier_csv,
    grid, pareto, tune,
};
use std::collections::BTreeSet;

/// The run: 3 s on Table 1's test bed. The base's period is 0.42 s (15 rad/s with the arm
/// on it) and the sea's peak period 1 s, so a run holds seven base periods and three of the
/// sea's; metrics from 0.5 s, past the first step's transient (the base's own decay
/// 1/(ζ₀ω) = 3.3 s is what damping shortens, so the undamped run is still ringing), with the
/// pulse's switch at 2 s inside them: tracking it is part of the cost.
const DURATION: f64 = 3.0;

/// The plant step: 0.5 ms, ωh = 0.008 on the base mode; against 0.1 ms the undamped and
/// the stabilized metrics move by under 0.1% (far inside the 1% of the comparison, which
/// uses the same step on both sides anyway), at a fifth of the cost.
const PLANT_STEP: f64 = 5e-4;

pub(super) fn study() -> StepStudy<PlanarPlant<2, 1>, 2, 1> {
    let mut s = table1_step_study(DURATION);
    s.testbed.timing.plant_step = PLANT_STEP;
    s.settle = 0.5;
    s
}

/// Two sea states (Hs 0.02 and 0.1 m, the `--sea` scale) times `seeds` seeds.
pub(super) fn scenarios(seeds: usize, base_seed: u64) -> Scenarios {
    Scenarios {
        axes: vec![Axis::numbers("hs", &[0.02, 0.1]).unwrap()],
        seeds,
        base_seed,
    }
}

fn least(e: &[Evaluation]) -> &Evaluation {
    e.iter().min_by(|a, b| a.cost.total_cmp(&b.cost)).unwrap()
}

#[test]
fn tuned_stabilizer_and_lqr_match_a_200_point_grid_and_hold_on_100_new_seeds() {
    let study = study();
    let tuning = scenarios(3, 11);
    let budgets = Budgets::default();
    let objective = Objective::new(&study, &tuning, budgets, 0).unwrap();
    // 50 seeds per sea state outside the tuning set: 100 runs per family.
    let fresh_set = scenarios(50, 90_001);
    let fresh = Objective::new(&study, &fresh_set, budgets, 0).unwrap();
    let seeds = |o: &Objective<'_, PlanarPlant<2, 1>, 2, 1>| -> BTreeSet<u64> {
        (0..o.space().runs())
            .map(|r| o.space().scenario(r).seed)
            .collect()
    };
    assert_eq!(seeds(&fresh).len(), 50);
    assert!(seeds(&fresh).is_disjoint(&seeds(&objective)));
    let families = Tunable::for_plant(study.truth(), &study.plant.posture).unwrap();
    for t in families
        .iter()
        .filter(|t| matches!(t.kind(), TunableKind::Stabilizer | TunableKind::Lqr))
    {
        let g = grid(&objective, t, &[20, 10]).unwrap();
        assert_eq!(g.len(), 200);
        let grid_best = least(&g).clone();
        let tuned = tune(&objective, t, &TuneOptions::default()).unwrap();
        let best = &tuned.best;
        eprintln!(
            "{}: grid best {} cost {:.5}; tuned {} cost {:.5} (base {:.4}, joint {:.4}, tip \
             {:.4}, torque {:.4}) in {} evaluations, {} iterations, converged {}",
            t.name(),
            t.describe(&grid_best.gains),
            grid_best.cost,
            t.describe(&best.gains),
            best.cost,
            best.base_ratio,
            best.joint_ratio,
            best.tip_ratio,
            best.torque_ratio,
            tuned.evaluations.len(),
            tuned.iterations,
            tuned.converged
        );
        // The same function on both sides: the grid's corners are the tuner's scan's
        // corners, bit for bit, and the tuned point evaluates again to itself.
        for corner in [&g[0], &g[9], &g[190], &g[199]] {
            let same = tuned.evaluations.iter().find(|e| e.gains == corner.gains);
            assert_eq!(same, Some(corner), "{}", t.name());
        }
        // A gain is reported at a bound exactly when it lies within 0.1% (of the log
        // range) of one.
        for (g, v) in t.gains().iter().zip(&best.gains) {
            let near = [g.low, g.high]
                .iter()
                .any(|b| (v / b).ln().abs() <= 1e-3 * (g.high / g.low).ln());
            assert_eq!(tuned.at_bounds().contains(&g.name), near, "{}", g.name);
        }
        let again = objective.evaluate(tuned.family(), &best.gains).unwrap();
        assert_eq!(&again, best);
        // Match or beat the grid's best point, within 1%, and keep the budgets: the
        // grid's best is feasible (a damping controller within 1.5× the tracking exists).
        assert!(grid_best.feasible(&budgets), "{grid_best:?}");
        assert!(best.feasible(&budgets), "{best:?}");
        assert!(
            best.cost <= 1.01 * grid_best.cost,
            "{}: tuned {} against the grid's {}",
            t.name(),
            best.cost,
            grid_best.cost
        );
        // It damps: well below the undamped base motion.
        assert!(best.base_ratio < 0.9, "{best:?}");
        // 100 seeds outside the tuning set: no divergence.
        let runs = fresh.runs(tuned.family()).unwrap();
        assert_eq!(runs.len(), 100);
        let diverged = runs
            .iter()
            .filter(|o| matches!(o, Outcome::Diverged { .. }))
            .count();
        assert_eq!(diverged, 0, "{}", t.name());
        let out_of_set = fresh.evaluate(tuned.family(), &best.gains).unwrap();
        eprintln!(
            "{} on 100 new seeds: base {:.4}, joint {:.4}, tip {:.4}, torque {:.4}",
            t.name(),
            out_of_set.base_ratio,
            out_of_set.joint_ratio,
            out_of_set.tip_ratio,
            out_of_set.torque_ratio
        );
        // The Pareto frontier of all the points evaluated, checked by brute force.
        let mut all = g.clone();
        all.extend(tuned.evaluations.iter().cloned());
        super::frontier::check_front(&all, &pareto(&all));
        let csv = frontier_csv(std::slice::from_ref(&tuned));
        assert_eq!(csv.lines().count(), tuned.evaluations.len() + 1);
        assert!(csv.lines().skip(1).any(|l| l.ends_with(",1")));
    }
}
