//! Energy: conserved by the undamped, unforced plant up to the RK4 error, which falls as h⁴;
//! never increased by damping.

use crate::common;

use basedamp::integrate::{Flow, integrate};
use basedamp::model::{BaseManipulator, PlanarArmOnBase, SeedPaper, State};
use basedamp::sim::DrivenPlant;
use nalgebra::{SVector, Vector1, Vector2};

fn drift<M: BaseManipulator<N, P>, const N: usize, const P: usize>(
    m: &M,
    s0: State<N, P>,
    h: f64,
) -> f64 {
    let e0 = m.total_energy(&s0);
    let mut worst: f64 = 0.0;
    let sys = DrivenPlant::unexcited(m, SVector::zeros());
    integrate(&sys, 0.0, s0, 10.0, h, |_t, s: &State<N, P>| {
        worst = worst.max((m.total_energy(s) - e0).abs());
        Flow::Continue
    })
    .unwrap();
    worst
}

/// RK4's global error is O(h⁴), so the energy error is at least fourth order. On these
/// mostly oscillatory motions it is observed nearer h⁵: for a linear oscillator RK4's energy
/// error per step is O(h⁶) (|R(iωh)|² = 1 − (ωh)⁶/72 + …), so the h⁴ term is small. Accept
/// 4 to 5; anything below 3.7 means a stage is wrong (a first- or second-order method).
fn assert_fourth_order(order: f64) {
    assert!(
        (3.7..5.3).contains(&order),
        "fitted energy-drift order {order}"
    );
}

#[test]
fn undamped_seed_plant_conserves_energy_to_fourth_order() {
    let plant = SeedPaper {
        damping_ratio: 0.0,
        ..SeedPaper::default()
    }
    .build()
    .unwrap();
    let s0 = State {
        q: Vector2::new(0.3, 1.2),
        xb: Vector1::new(0.02),
        qd: Vector2::new(1.0, -2.0),
        xbd: Vector1::new(0.0),
    };
    let hs = [4e-3, 2e-3, 1e-3];
    let d: Vec<f64> = hs.iter().map(|&h| drift(&plant, s0, h)).collect();
    let order = common::log_log_slope(&hs, &d);
    println!("energy drift {d:?}, fitted order {order:.3}");
    // The closed form of Appendix A conserves the same energy along the same motion.
    let closed = SeedPaper {
        damping_ratio: 0.0,
        ..SeedPaper::default()
    }
    .closed_form()
    .unwrap();
    let dc: Vec<f64> = hs.iter().map(|&h| drift(&closed, s0, h)).collect();
    println!("closed form: energy drift {dc:?}");
    assert_fourth_order(common::log_log_slope(&hs, &dc));
    for (a, b) in d.iter().zip(&dc) {
        assert!((a - b).abs() <= 0.01 * a, "drifts {a} and {b} differ");
    }
    assert_fourth_order(order);
    // A tolerance tied to h⁴: |ΔE| ≤ K h⁴ with K = 1e5 J/s⁴, about the constant the coarsest
    // step shows (8e4); the finer steps must then sit well inside it.
    for (h, dh) in hs.iter().zip(&d) {
        let tol = 1e5 * h.powi(4);
        assert!(*dh < tol, "drift {dh} at h = {h} above {tol}");
    }
}

#[test]
fn undamped_mixed_chain_conserves_energy_to_fourth_order() {
    let m = common::mixed_model::<3, 2>();
    let m = PlanarArmOnBase::new(
        *m.links(),
        basedamp::model::PlanarBase {
            damping: nalgebra::SMatrix::zeros(),
            ..*m.base()
        },
        m.gravity(),
    )
    .unwrap();
    let s0 = State {
        q: nalgebra::Vector3::new(0.5, -0.4, 0.9),
        xb: nalgebra::Vector2::new(0.01, -0.02),
        qd: nalgebra::Vector3::new(0.5, 1.0, -1.5),
        xbd: nalgebra::Vector2::new(0.1, 0.0),
    };
    let hs = [2e-3, 1e-3, 5e-4];
    let d: Vec<f64> = hs.iter().map(|&h| drift(&m, s0, h)).collect();
    let order = common::log_log_slope(&hs, &d);
    println!("energy drift {d:?}, fitted order {order:.3}");
    assert_fourth_order(order);
}

#[test]
fn damping_never_adds_energy() {
    let plant = SeedPaper {
        damping_ratio: 0.1,
        ..SeedPaper::default()
    }
    .build()
    .unwrap();
    let s0 = State {
        q: Vector2::new(0.3, 1.2),
        xb: Vector1::new(0.02),
        qd: Vector2::new(1.0, -2.0),
        xbd: Vector1::new(0.3),
    };
    let sys = DrivenPlant::unexcited(&plant, SVector::zeros());
    let mut last = plant.total_energy(&s0);
    let e0 = last;
    let mut worst_rise: f64 = 0.0;
    let end = integrate(&sys, 0.0, s0, 10.0, 1e-3, |_t, s: &State<2, 1>| {
        let e = plant.total_energy(s);
        worst_rise = worst_rise.max(e - last);
        last = e;
        Flow::Continue
    })
    .unwrap();
    // Integration error per step is ~1e-13 J here; allow that, not more.
    assert!(worst_rise < 1e-9, "energy rose by {worst_rise}");
    assert!(plant.total_energy(&end.x) < e0 - 1e-3);
}
