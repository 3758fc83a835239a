//! The two-time-scale decomposition (eqs. 13–26) and the stabilizer's fast poles (eq. 28).

use crate::common;

use basedamp::control::{FastGain, LqrWeights, Stabilizer};
use basedamp::inverse::FeedbackLinearization;
use basedamp::model::{BaseJoint, BaseManipulator, PlanarArmOnBase, PlanarBase, SeedPaper, State};
use basedamp::perturbation::{SlowFast, TimeScale};
use common::*;
use nalgebra::{DMatrix, SVector, Vector1, Vector2};

/// A (3,2) chain on a base that translates in x and y (both DOF translational).
fn xy_model() -> PlanarArmOnBase<3, 2> {
    let m = mixed_model::<3, 2>();
    let base = PlanarBase {
        joints: [
            BaseJoint::Translation {
                direction: Vector2::new(1.0, 0.0),
            },
            BaseJoint::Translation {
                direction: Vector2::new(0.3, 1.0),
            },
        ],
        ..*m.base()
    };
    PlanarArmOnBase::new(*m.links(), base, m.gravity()).unwrap()
}

/// The decomposition at posture `q`, at rest, with zero slow control.
fn at_rest<M: BaseManipulator<N, P>, const N: usize, const P: usize>(
    m: &M,
    q: &SVector<f64, N>,
) -> SlowFast<N, P> {
    SlowFast::new(m, q, &SVector::zeros(), &SVector::zeros()).unwrap()
}

/// Damping ratios of the eigenvalues of a matrix.
fn damping_ratios(a: &DMatrix<f64>) -> Vec<f64> {
    a.complex_eigenvalues()
        .iter()
        .map(|l| -l.re / l.norm())
        .collect()
}

fn closed_loop_fast<const N: usize, const P: usize>(
    sf: &SlowFast<N, P>,
    st: &Stabilizer<N, P>,
) -> DMatrix<f64> {
    // Columns of the closed-loop matrix from the (linear) stabilizer law applied to unit states.
    let (a, b) = sf.fast_system();
    let mut acl = a.clone();
    for j in 0..2 * P {
        let eta = SVector::<f64, P>::from_fn(|i, _| if i == j { 1.0 } else { 0.0 });
        let eta_d = SVector::<f64, P>::from_fn(|i, _| if i + P == j { 1.0 } else { 0.0 });
        let u = st.command(sf, &eta, &eta_d);
        let bu = &b * DMatrix::from_column_slice(N, 1, u.as_slice());
        for i in 0..2 * P {
            acl[(i, j)] += bu[(i, 0)];
        }
    }
    acl
}

#[test]
fn time_scale_is_the_lowest_base_frequency() {
    let p = SeedPaper::default();
    let plant = p.build().unwrap();
    let ts = TimeScale::of(&plant, &Vector2::new(0.3, 0.4)).unwrap();
    assert!((ts.kappa() - p.kb / (p.mb + p.m1 + p.m2)).abs() < 1e-12);
    assert!((ts.epsilon() - ts.kappa().powf(-0.5)).abs() < 1e-15);
    // P = 3: κ is an eigenvalue of K^cl = M_bb⁻¹ K_b and the smallest in modulus.
    let m = mixed_model::<6, 3>();
    let q = SVector::<f64, 6>::repeat(0.3);
    let ts = TimeScale::of(&m, &q).unwrap();
    let mb = m.mass_blocks(&q, &SVector::zeros());
    let kcl = mb.m_bb.try_inverse().unwrap() * m.base_stiffness();
    let eig = DMatrix::from_column_slice(3, 3, kcl.as_slice()).complex_eigenvalues();
    let min = eig.iter().map(|l| l.norm()).fold(f64::INFINITY, f64::min);
    assert!((ts.kappa() - min).abs() < 1e-9 * min);
    assert!(eig.iter().all(|l| l.im.abs() < 1e-9 * l.re));
}

#[test]
fn slow_manifold_is_the_quasi_static_base_position() {
    // On the slow manifold at rest rate, the linearized base (eq. 12) does not accelerate
    // under u = ū: the base is in quasi-static balance with the arm's reaction.
    fn check<M: BaseManipulator<N, P>, const N: usize, const P: usize>(
        m: &M,
        q: SVector<f64, N>,
        qd: SVector<f64, N>,
    ) {
        let u_bar = SVector::<f64, N>::from_fn(|i, _| 2.0 - i as f64);
        let sf = SlowFast::new(m, &q, &qd, &u_bar).unwrap();
        let s = State {
            q,
            xb: sf.slow_manifold,
            qd,
            xbd: SVector::zeros(),
        };
        let fl = FeedbackLinearization::new(&m.mass_blocks(&s.q, &s.xb), &m.bias(&s)).unwrap();
        let a = fl.base_acceleration(&u_bar);
        assert!(
            a.amax() < 1e-10,
            "base acceleration on the slow manifold {a}"
        );
        // And the fast subsystem's open-loop poles are ±i√eig(K^cl).
        let (af, _) = sf.fast_system();
        for l in af.complex_eigenvalues().iter() {
            assert!(l.re.abs() < 1e-9 * l.norm());
        }
    }
    check(
        &SeedPaper::default().build().unwrap(),
        Vector2::new(0.3, 0.9),
        Vector2::new(1.0, -2.0),
    );
    check(
        &xy_model(),
        SVector::<f64, 3>::new(0.2, -0.5, 1.0),
        SVector::<f64, 3>::new(0.5, 0.3, -1.0),
    );
}

#[test]
fn stretched_fast_system_is_the_physical_one_in_sigma_time() {
    let plant = SeedPaper::default().build().unwrap();
    let q = Vector2::new(0.3, 0.9);
    let sf = at_rest(&plant, &q);
    let ts = TimeScale::of(&plant, &q).unwrap();
    let (a, _) = sf.fast_system();
    let (a_s, _) = sf.fast_system_stretched(&ts);
    // d/dσ = ε d/dt: eigenvalues scale by ε.
    let l = a
        .complex_eigenvalues()
        .iter()
        .map(|l| l.im.abs())
        .fold(0.0, f64::max);
    let ls = a_s
        .complex_eigenvalues()
        .iter()
        .map(|l| l.im.abs())
        .fold(0.0, f64::max);
    assert!((ls - l * ts.epsilon()).abs() < 1e-12);
    assert!((ls - 1.0).abs() < 1e-12, "K̃^cl = 1 for P = 1");
}

#[test]
fn controllability_detects_lost_authority() {
    let plant = SeedPaper::default().build().unwrap();
    let c = at_rest(&plant, &Vector2::new(0.3, 0.5)).controllability();
    assert!(c.controllable && c.sigma_min_ha > 1e-3);
    // Arm hanging straight down: joint motion is horizontal, it cannot push a vertical base.
    let c = at_rest(&plant, &SeedPaper::hanging()).controllability();
    assert!(!c.controllable && c.sigma_min_ha < 1e-12, "{c:?}");
    // N < P: one joint cannot steer two base DOF.
    let m = mixed_model::<1, 2>();
    let c = at_rest(&m, &SVector::<f64, 1>::new(0.4)).controllability();
    assert!(c.sigma_min_ha == 0.0);
}

#[test]
fn pole_placement_puts_the_fast_poles_where_asked() {
    let (omega, zeta) = (30.0, 0.7);
    let plant = SeedPaper::default().build().unwrap();
    let sf = at_rest(&plant, &Vector2::new(0.3, 0.5));
    let st = Stabilizer::<2, 1>::paper(FastGain::PolePlacement { omega, zeta })
        .and_then(|s| s.with_regularization(0.0))
        .unwrap();
    check_poles(&closed_loop_fast(&sf, &st), omega, zeta);
    let m = xy_model();
    let q = SVector::<f64, 3>::new(0.2, -0.5, 1.0);
    let sf = at_rest(&m, &q);
    let st = Stabilizer::<3, 2>::paper(FastGain::PolePlacement { omega, zeta })
        .and_then(|s| s.with_regularization(0.0))
        .unwrap();
    check_poles(&closed_loop_fast(&sf, &st), omega, zeta);
}

fn check_poles(acl: &DMatrix<f64>, omega: f64, zeta: f64) {
    for l in acl.complex_eigenvalues().iter() {
        assert!((l.norm() - omega).abs() < 1e-6 * omega, "pole {l}");
        assert!((-l.re / l.norm() - zeta).abs() < 1e-6, "pole {l}");
    }
}

#[test]
fn stabilizer_command_stays_bounded_where_authority_is_lost() {
    let plant = SeedPaper::default().build().unwrap();
    let st = Stabilizer::<2, 1>::paper(FastGain::PolePlacement {
        omega: 15.0,
        zeta: 0.7,
    })
    .unwrap();
    let eta = Vector1::new(0.01);
    let eta_d = Vector1::new(0.2);
    let mut worst: f64 = 0.0;
    // Sweep through the singular (hanging) posture.
    for k in -50..=50 {
        let q = Vector2::new(-std::f64::consts::FRAC_PI_2 + k as f64 * 1e-4, 0.0);
        let sf = at_rest(&plant, &q);
        let v = (sf.k_cl * eta - eta * 225.0 - eta_d * 21.0).amax();
        let u = st.command(&sf, &eta, &eta_d);
        assert!(u.iter().all(|x| x.is_finite()));
        assert!(u.norm() <= v / (2.0 * st.regularization() * sf.authority_scale()) * (1.0 + 1e-12));
        worst = worst.max(u.norm());
    }
    assert!(worst.is_finite());
    // And an explicit bound is honoured.
    let st = st.with_max_command(50.0).unwrap();
    let sf = at_rest(&plant, &Vector2::new(-1.5, 0.0));
    assert!(st.command(&sf, &eta, &eta_d).amax() <= 50.0 + 1e-12);
}

#[test]
fn default_lqr_weights_give_a_well_damped_fast_mode() {
    let plant = SeedPaper::default().build().unwrap();
    let sf = at_rest(&plant, &Vector2::new(0.3, 0.5));
    let st = Stabilizer::paper(
        Stabilizer::lqr(&sf, &LqrWeights::damping(&sf, 0.7))
            .unwrap()
            .gain(),
    )
    .unwrap();
    let acl = closed_loop_fast(&sf, &st);
    let z = damping_ratios(&acl);
    println!("P = 1 damping ratios {z:?}");
    assert!(z.iter().all(|z| (z - 0.7).abs() < 1e-6));
    // The frequency is kept: |λ| = √K^cl.
    for l in acl.complex_eigenvalues().iter() {
        assert!((l.norm() - sf.k_cl[0].sqrt()).abs() < 1e-6 * l.norm());
    }
    let m = xy_model();
    let q = SVector::<f64, 3>::new(0.2, -0.5, 1.0);
    let sf = at_rest(&m, &q);
    let st = Stabilizer::paper(
        Stabilizer::lqr(&sf, &LqrWeights::damping(&sf, 0.7))
            .unwrap()
            .gain(),
    )
    .unwrap();
    let z = damping_ratios(&closed_loop_fast(&sf, &st));
    println!("(3,2) damping ratios {z:?}");
    assert!(z.iter().all(|z| *z > 0.5 && *z < 0.9));
    let m = mixed_model::<6, 3>();
    let q = SVector::<f64, 6>::repeat(0.4);
    let sf = at_rest(&m, &q);
    let st = Stabilizer::paper(
        Stabilizer::lqr(&sf, &LqrWeights::damping(&sf, 0.7))
            .unwrap()
            .gain(),
    )
    .unwrap();
    let z = damping_ratios(&closed_loop_fast(&sf, &st));
    println!("(6,3) damping ratios {z:?}");
    assert!(z.iter().all(|z| *z > 0.5 && *z < 0.9));
}

#[test]
fn damping_gain_keeps_frequencies_and_sets_the_damping_ratio() {
    let m = mixed_model::<6, 3>();
    let q = SVector::<f64, 6>::repeat(0.4);
    let sf = at_rest(&m, &q);
    let st = Stabilizer::<6, 3>::paper(FastGain::Damping { zeta: 0.7 })
        .and_then(|s| s.with_regularization(0.0))
        .unwrap();
    let acl = closed_loop_fast(&sf, &st);
    let open = DMatrix::from_column_slice(3, 3, sf.k_cl.as_slice()).complex_eigenvalues();
    let mut freqs: Vec<f64> = open.iter().map(|l| l.re.sqrt()).collect();
    freqs.sort_by(f64::total_cmp);
    let mut got: Vec<f64> = acl.complex_eigenvalues().iter().map(|l| l.norm()).collect();
    got.sort_by(f64::total_cmp);
    for (i, w) in got.iter().enumerate() {
        assert!((w - freqs[i / 2]).abs() < 1e-8 * w, "{got:?} vs {freqs:?}");
    }
    assert!(damping_ratios(&acl).iter().all(|z| (z - 0.7).abs() < 1e-8));
}

/// A base stiffness that is not positive definite has no time scale (a mutant that
/// accepted one survived the mutation shard).
#[test]
fn a_stiffness_that_is_not_positive_definite_has_no_time_scale() {
    use nalgebra::Matrix1;
    assert!(TimeScale::from_blocks(&Matrix1::new(1.0), &Matrix1::new(-1.0)).is_err());
    assert!(TimeScale::from_blocks(&Matrix1::new(1.0), &Matrix1::new(0.0)).is_err());
    assert!(TimeScale::from_blocks(&Matrix1::new(-1.0), &Matrix1::new(1.0)).is_err());
    assert!(
        TimeScale::from_blocks(&Matrix1::new(2.0), &Matrix1::new(8.0))
            .is_ok_and(|t| (t.kappa() - 4.0).abs() < 1e-12)
    );
}
