//! The Pareto frontier against the definition, by brute force.

use basedamp::tune::{Evaluation, pareto};

/// Whether `a` dominates `b`: no worse on both ratios and better on one.
fn dominates(a: &Evaluation, b: &Evaluation) -> bool {
    a.joint_ratio <= b.joint_ratio
        && a.base_ratio <= b.base_ratio
        && (a.joint_ratio < b.joint_ratio || a.base_ratio < b.base_ratio)
}

/// `front` is exactly the points of `all` that did not diverge and that none dominates
/// (up to exact duplicates, of which the frontier keeps one).
pub(super) fn check_front(all: &[Evaluation], front: &[Evaluation]) {
    for f in front {
        assert_eq!(f.diverged, 0);
        assert!(all.contains(f));
        assert!(
            !all.iter().any(|e| e.diverged == 0 && dominates(e, f)),
            "{f:?}"
        );
    }
    for e in all.iter().filter(|e| e.diverged == 0) {
        let on = front
            .iter()
            .any(|f| f.joint_ratio == e.joint_ratio && f.base_ratio == e.base_ratio);
        let dominated = all.iter().any(|x| x.diverged == 0 && dominates(x, e));
        assert_eq!(on, !dominated, "{e:?}");
    }
    for w in front.windows(2) {
        assert!(w[0].joint_ratio < w[1].joint_ratio && w[0].base_ratio > w[1].base_ratio);
    }
}

fn point(joint: f64, base: f64, diverged: usize) -> Evaluation {
    Evaluation {
        gains: vec![joint, base],
        cost: base,
        base_ratio: base,
        joint_ratio: joint,
        tip_ratio: 1.0,
        torque_ratio: 1.0,
        diverged,
        achieved_damping: None,
        unachievable: 0,
    }
}

#[test]
fn the_frontier_is_the_set_of_undominated_points() {
    // A deterministic cloud (a linear congruential generator), with ties and divergences.
    let mut x: u64 = 12345;
    let mut next = || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((x >> 33) % 1000) as f64 / 100.0
    };
    let mut all: Vec<Evaluation> = (0..400)
        .map(|i| point(next(), next(), usize::from(i % 17 == 0)))
        .collect();
    all.push(point(0.5, 0.5, 0));
    all.push(point(0.5, 0.5, 0));
    let front = pareto(&all);
    assert!(front.len() >= 3, "{}", front.len());
    check_front(&all, &front);
    assert!(pareto(&[]).is_empty());
    // A diverged point is never on it, however good.
    assert!(pareto(&[point(0.0, 0.0, 1)]).is_empty());
}
