//! The peers of issue 15, second part: the discrete full-state LQR, the 3-link variant of
//! the Table 1 arm, and reaction-null-space control on it.

use crate::common::counting;
use counting::allocations_in;

mod discrete_lqr {
    use basedamp::control::{
        CompositeController, Controller, FullStateGain, FullStateLqr, FullStateWeights, Pd,
        Stabilizer,
    };
    use basedamp::experiments::metrics::{base_peak, normalized_base_rms};
    use basedamp::model::{SeedPaper, State};
    use basedamp::reference::StepPulse;
    use basedamp::sim::{CarriedTrigRk4, LoopOptions, Sample, Testbed, simulate};
    use nalgebra::{DMatrix, SVector, Vector2};

    fn flat(g: &FullStateGain<2, 1>) -> DMatrix<f64> {
        DMatrix::from_fn(2, 6, |i, j| match j {
            0 | 1 => g.k_q[(i, j)],
            2 | 3 => g.k_qd[(i, j - 2)],
            4 => g.k_eta[(i, 0)],
            _ => g.k_etad[(i, 0)],
        })
    }

    #[test]
    fn its_gain_tends_to_the_continuous_one_and_its_loop_is_schur_stable() {
        let plant = SeedPaper::default().closed_form().unwrap();
        let w = FullStateWeights::new(8.0, 1e7, 1e4).unwrap();
        let q = Vector2::new(0.3, 0.4);
        let kc = flat(
            &FullStateLqr::new(&plant, w)
                .unwrap()
                .with_motion_budget(f64::INFINITY)
                .unwrap()
                .gain_at(&q)
                .unwrap(),
        );
        let mut last = f64::INFINITY;
        for t in [1e-2, 1e-3, 1e-4] {
            let c = FullStateLqr::discrete(&plant, w, t)
                .unwrap()
                .with_motion_budget(f64::INFINITY)
                .unwrap();
            assert_eq!(c.sample_time(), Some(t));
            let kd = flat(&c.gain_at(&q).unwrap());
            let rel = (&kd - &kc).norm() / kc.norm();
            eprintln!("T = {t:e}: |K_d − K_c|/|K_c| = {rel:.3e}");
            // First order in T: each tenfold shorter sample brings it closer.
            assert!(rel < last * 0.2, "{rel} after {last}");
            last = rel;
            let (phi, gamma) = c.discrete_model(&q, t).unwrap();
            let radius = (phi - gamma * &kd)
                .complex_eigenvalues()
                .iter()
                .map(|l| l.norm())
                .fold(0.0, f64::max);
            assert!(radius < 1.0, "spectral radius {radius}");
        }
        assert!(last < 2e-3, "{last}");
        assert!(FullStateLqr::discrete(&plant, w, 0.0).is_err());
        assert!(FullStateLqr::discrete(&plant, w, f64::NAN).is_err());
    }

    fn run<C: Controller<2, 1>>(mut c: C) -> Vec<Sample<2, 1, C::Diagnostics>> {
        let plant = SeedPaper::default().closed_form().unwrap();
        let testbed = Testbed::ideal(LoopOptions {
            duration: 6.0,
            ..LoopOptions::default()
        });
        let x0 = State::at_rest(Vector2::zeros(), SVector::zeros());
        let step = StepPulse::paper(SVector::<f64, 2>::zeros());
        // By `Default`: a unit struct here, a stateful stepper on newer trees.
        #[allow(clippy::default_constructed_unit_structs)]
        let mut stepper = CarriedTrigRk4::default();
        simulate(&plant, &mut stepper, &mut c, &step, x0, &testbed).unwrap()
    }

    #[test]
    fn on_the_step_it_damps_like_the_continuous_one() {
        let plant = SeedPaper::default().closed_form().unwrap();
        let off = run(CompositeController::new(
            &plant,
            Pd::from_poles(8.0, 1.0),
            Stabilizer::off(),
        ));
        let peak = base_peak(&off, 0);
        let w = FullStateWeights::new(8.0, 1e8, 1e5).unwrap();
        let cont = normalized_base_rms(
            &run(FullStateLqr::new(&plant, w)
                .unwrap()
                .with_motion_budget(f64::INFINITY)
                .unwrap()),
            0,
            peak,
        );
        let disc = normalized_base_rms(
            &run(FullStateLqr::discrete(&plant, w, 1e-3)
                .unwrap()
                .with_motion_budget(f64::INFINITY)
                .unwrap()),
            0,
            peak,
        );
        let none = normalized_base_rms(&off, 0, peak);
        eprintln!("normalized base rms: off {none:.4}, CARE {cont:.4}, DARE {disc:.4}");
        assert!(cont < 0.6 * none);
        assert!((disc - cont).abs() < 0.05 * cont, "{disc} vs {cont}");
    }
}

#[test]
fn controller_steps_allocate_nothing_after_the_first() {
    use basedamp::control::{Controller, FullStateLqr, FullStateWeights, Measurement};
    use basedamp::model::{SeedPaper, State};
    use basedamp::reference::Reference;
    use nalgebra::{SVector, Vector2};
    let plant = SeedPaper::default().closed_form().unwrap();
    let s = State {
        q: Vector2::new(0.3, 0.4),
        xb: SVector::<f64, 1>::new(0.01),
        qd: Vector2::new(0.5, 0.3),
        xbd: SVector::<f64, 1>::new(0.1),
    };
    let m = Measurement::exact(&s);
    let r = Reference::hold(Vector2::new(0.5, 0.5));
    let w = FullStateWeights::new(8.0, 1e8, 1e5).unwrap();
    let mut dlqr = FullStateLqr::discrete(&plant, w, 1e-3)
        .unwrap()
        .with_motion_budget(f64::INFINITY)
        .unwrap();
    dlqr.control(0.0, &m, &r).unwrap();
    let n = allocations_in(|| {
        for k in 1..4 {
            dlqr.control(k as f64 * 1e-3, &m, &r).unwrap();
        }
    });
    assert_eq!(n, 0);
}

mod redundant_arm {
    use basedamp::model::{BaseManipulator, State};
    use basedamp::presets::RedundantArm;
    use nalgebra::{SVector, Vector2, Vector3};

    #[test]
    fn the_three_link_arm_is_table1_plus_a_link() {
        let arm = RedundantArm::default();
        let plant = arm.build().unwrap();
        assert!((arm.reach() - 0.40).abs() < 1e-15);
        let tip = plant.tip(&State::at_rest(Vector3::zeros(), SVector::zeros()));
        assert!((tip.position - Vector2::new(0.40, 0.0)).norm() < 1e-15);
        // M_bb is the base plus the whole arm; the base rests at zero hanging.
        let m = plant.mass_blocks(&Vector3::new(0.3, 0.2, 0.1), &SVector::zeros());
        assert!((m.m_bb[(0, 0)] - (3.027 + 0.3872 + 0.1194 + 0.05)).abs() < 1e-12);
        // Horizontal arm: the shoulder holds every mass at its lever.
        let g = plant
            .bias(&State::at_rest(Vector3::zeros(), SVector::zeros()))
            .arm
            .gravity;
        let want = 9.81 * (0.3872 * 0.155 + 0.1194 * 0.30 + 0.05 * 0.40);
        assert!((g[0] - want).abs() < 1e-12, "{} vs {want}", g[0]);
        assert!((g[2] - 9.81 * 0.05 * 0.10).abs() < 1e-12);
        // The 30 cm circle: every point on it has a self-motion with a vertical COM range.
        for k in 0..8 {
            let a = k as f64 * std::f64::consts::FRAC_PI_4;
            let p = 0.3 * Vector2::new(a.cos(), a.sin());
            let (q, (lo, hi)) = arm.mid_range_posture(p, 1.0).unwrap();
            let got = plant.tip(&State::at_rest(q, SVector::zeros())).position;
            assert!((got - p).norm() < 1e-12, "{}", (got - p).norm());
            assert!(hi - lo > 0.02, "COM range {} m at angle {a}", hi - lo);
        }
        assert!(arm.mid_range_posture(Vector2::new(0.5, 0.0), 1.0).is_err());
    }
}

mod rns {
    use basedamp::control::{
        Controller, NullSpaceDamping, ReactionNullSpace, RnsOptions, tip_jacobian,
    };
    use basedamp::experiments::metrics::{normalized_tip_error, rms};
    use basedamp::experiments::{HoldExperiment, HoldMetrics};
    use basedamp::model::State;
    use basedamp::presets::RedundantArm;
    use basedamp::reference::JointSweep;
    use basedamp::sim::{LoopOptions, Rk4Stepper, Sample, Testbed, simulate};
    use nalgebra::{SVector, Vector2, Vector3};

    #[test]
    fn the_pole_placement_gains_give_the_asked_poles() {
        let d = NullSpaceDamping {
            base_zeta: 0.4,
            base_omega: Some(15.0),
            return_omega: 3.0,
            return_zeta: 0.8,
        };
        let (m, c, k) = (3.58, 2.1, 800.0);
        let [k1, k2, k3, k4] = d.gains(m, c, k);
        // The closed loop of module docs, as a first-order system on (η, η̇, σ, σ̇).
        let a = nalgebra::Matrix4::new(
            0.0,
            1.0,
            0.0,
            0.0,
            -k / m + k1 / m,
            -c / m + k2 / m,
            k3 / m,
            k4 / m,
            0.0,
            0.0,
            0.0,
            1.0,
            -k1,
            -k2,
            -k3,
            -k4,
        );
        let mut got: Vec<f64> = a.complex_eigenvalues().iter().map(|l| l.norm()).collect();
        got.sort_by(f64::total_cmp);
        for (g, w) in got.iter().zip([3.0, 3.0, 15.0, 15.0]) {
            assert!((g - w).abs() < 1e-6 * w, "{got:?}");
        }
        let re: f64 = a.complex_eigenvalues().iter().map(|l| l.re).sum();
        assert!((re + (2.0 * 0.4 * 15.0 + 2.0 * 0.8 * 3.0)).abs() < 1e-8);
    }

    #[test]
    fn the_generalized_jacobian_predicts_the_world_tip_acceleration() {
        let plant = RedundantArm::default().build().unwrap();
        let c = ReactionNullSpace::new(plant.clone(), RnsOptions::default()).unwrap();
        let s = State::at_rest(Vector3::new(0.2, 0.9, -0.6), SVector::<f64, 1>::new(0.003));
        let js = c.generalized_jacobian(&s);
        let j = tip_jacobian(&plant, &s.q, &s.xb);
        // Differs from J by the base's reaction, in y only.
        assert!((js.row(0) - j.row(0)).norm() < 1e-15);
        assert!((js.row(1) - j.row(1)).norm() > 1e-3);
        assert!(
            ReactionNullSpace::new(
                plant,
                RnsOptions {
                    task_omega: 0.0,
                    ..RnsOptions::default()
                }
            )
            .is_err()
        );
    }

    fn hold(
        base_start: f64,
        options: RnsOptions,
    ) -> (
        HoldMetrics,
        Vec<Sample<3, 1, basedamp::control::RnsOutput<3>>>,
    ) {
        let h = HoldExperiment::new(RedundantArm::default(), base_start).unwrap();
        let plant = h.arm.build().unwrap();
        let mut c = ReactionNullSpace::new(plant.clone(), options).unwrap();
        let testbed = Testbed::ideal(LoopOptions {
            duration: 4.0,
            ..LoopOptions::default()
        });
        let run = h.run(&plant, Rk4Stepper, &mut c, &testbed).unwrap();
        (h.metrics(&run), run)
    }

    #[test]
    fn on_the_hold_it_damps_the_base_and_keeps_the_tip() {
        for sign in [1.0, -1.0] {
            let x0 = 5e-3 * sign;
            let (off, _) = hold(x0, RnsOptions::default().without_base_damping());
            let (on, run) = hold(x0, RnsOptions::default());
            let cut = 1.0 - on.base_rms / off.base_rms;
            let q_spread = run
                .iter()
                .map(|s| (s.state.q - run[0].state.q).amax())
                .fold(0.0, f64::max);
            eprintln!(
                "x_b(0) = {x0:+.3}: base rms {:.3e} → {:.3e} m ({:.1}% lower); amplitude after 1 s {:.3} → {:.3}; tip max {:.2e} → {:.2e} m; peak τ {:.3} → {:.3} N m ({:.2}×); rms τ {:.3} → {:.3}; joint excursion {q_spread:.3} rad",
                off.base_rms,
                on.base_rms,
                100.0 * cut,
                off.amplitude_after_1s,
                on.amplitude_after_1s,
                off.tip_error_max,
                on.tip_error_max,
                off.peak_torque,
                on.peak_torque,
                on.peak_torque / off.peak_torque,
                off.rms_torque,
                on.rms_torque,
            );
            assert!(cut >= 0.55, "cut {cut}");
            assert!(on.amplitude_after_1s < 0.1, "{}", on.amplitude_after_1s);
            assert!(on.tip_error_max < 1e-4, "{}", on.tip_error_max);
            assert!(on.peak_torque <= 1.5 * off.peak_torque);
            // The self-motion came back: the arm's centre of mass ends where it started
            // (relative to the base), at rest.
            let plant = RedundantArm::default().build().unwrap();
            let last = run.last().unwrap();
            let com = |s: &Sample<3, 1, basedamp::control::RnsOutput<3>>| {
                let p = plant.com_positions(&s.state.q, &SVector::zeros());
                let m = [0.3872, 0.1194, 0.05];
                (0..3).map(|i| m[i] * p[i].y).sum::<f64>() / m.iter().sum::<f64>()
            };
            let back = (com(last) - com(&run[0])).abs();
            eprintln!("  COM height, end − start: {back:.2e} m");
            assert!(
                back < 1e-3 && last.state.qd.amax() < 0.02,
                "{back} m, {}",
                last.state.qd
            );
        }
    }

    #[test]
    fn without_the_return_terms_the_arm_drifts_along_its_self_motion() {
        // The same base pair with the return pair almost at rest: the law is then nearly
        // damping alone, and the arm's centre of mass is left where the spring's impulse
        // put it.
        let com_drift = |return_omega: f64| {
            let options = RnsOptions {
                null_space: basedamp::control::NullSpaceLaw::Damping(NullSpaceDamping {
                    return_omega,
                    ..NullSpaceDamping::default()
                }),
                ..RnsOptions::default()
            };
            let (_, run) = hold(5e-3, options);
            let plant = RedundantArm::default().build().unwrap();
            let com = |s: &Sample<3, 1, basedamp::control::RnsOutput<3>>| {
                let p = plant.com_positions(&s.state.q, &SVector::zeros());
                let m = [0.3872, 0.1194, 0.05];
                (0..3).map(|i| m[i] * p[i].y).sum::<f64>() / m.iter().sum::<f64>()
            };
            (com(run.last().unwrap()) - com(&run[0])).abs()
        };
        let (with, almost_without) = (com_drift(3.0), com_drift(0.05));
        eprintln!(
            "COM end − start: return pair 3 rad/s {with:.2e} m, 0.05 rad/s {almost_without:.2e} m"
        );
        assert!(almost_without > 5.0 * with, "{almost_without} vs {with}");
    }

    #[test]
    fn on_the_circle_the_world_tip_is_within_1e_3_of_the_radius() {
        let arm = RedundantArm::default();
        let plant = arm.build().unwrap();
        let (start, _) = arm.mid_range_posture(Vector2::new(0.3, 0.0), 1.0).unwrap();
        let traj = JointSweep {
            start,
            sweep: std::f64::consts::TAU,
            duration: 3.0,
        };
        let testbed = Testbed::ideal(LoopOptions {
            duration: 4.0,
            ..LoopOptions::default()
        });
        let x0 = State::at_rest(start, SVector::zeros());
        let run = |o: RnsOptions| {
            let mut c = ReactionNullSpace::new(plant.clone(), o).unwrap();
            simulate(&plant, &mut Rk4Stepper, &mut c, &traj, x0, &testbed).unwrap()
        };
        let off = run(RnsOptions::default().without_base_damping());
        let on = run(RnsOptions::default());
        let b = |r: &[Sample<3, 1, basedamp::control::RnsOutput<3>>]| {
            rms(r.iter().map(|s| s.state.xb[0]))
        };
        let (e_off, e_on) = (
            normalized_tip_error(&off, 0.3),
            normalized_tip_error(&on, 0.3),
        );
        eprintln!(
            "3-link circle: tip error/radius {e_off:.3e} (no base damping) → {e_on:.3e} (RNS); base rms {:.3e} → {:.3e} m",
            b(&off),
            b(&on)
        );
        assert!(e_on <= 1e-3);
        assert!(b(&on) <= 1.1 * b(&off));
    }

    #[test]
    fn its_step_allocates_nothing_after_the_first() {
        let plant = RedundantArm::default().build().unwrap();
        let mut c = ReactionNullSpace::new(plant.clone(), RnsOptions::default()).unwrap();
        let mut posture =
            ReactionNullSpace::new(plant, RnsOptions::default().without_base_damping()).unwrap();
        let s = State {
            q: Vector3::new(0.3, 0.8, -0.5),
            xb: SVector::<f64, 1>::new(0.004),
            qd: Vector3::new(0.1, -0.2, 0.3),
            xbd: SVector::<f64, 1>::new(0.05),
        };
        let m = basedamp::control::Measurement::exact(&s);
        let r = basedamp::reference::Reference::hold(Vector3::new(0.3, 0.8, -0.5));
        c.control(0.0, &m, &r).unwrap();
        posture.control(0.0, &m, &r).unwrap();
        let n = super::allocations_in(|| {
            for k in 1..4 {
                c.control(k as f64 * 1e-3, &m, &r).unwrap();
                posture.control(k as f64 * 1e-3, &m, &r).unwrap();
            }
        });
        assert_eq!(n, 0);
    }

    /// Holding the posture (no base damping), the null-space command for a posture error `δ`
    /// at rest is `−ω² P δ` (`P = I − J*ᵀ(J*J*ᵀ + λ²I)⁻¹J*`): the posture stiffness is the
    /// square of the posture bandwidth, so it grows fourfold when ω doubles.
    #[test]
    fn the_null_space_posture_stiffness_is_the_bandwidth_squared() {
        use basedamp::control::Measurement;
        use basedamp::reference::Reference;
        use nalgebra::{Matrix2, Matrix3};
        let plant = RedundantArm::default().build().unwrap();
        let q_ref = Vector3::new(-1.2, 0.7, 0.4);
        let delta = Vector3::new(0.03, -0.02, 0.05);
        let s = State::at_rest(q_ref + delta, SVector::<f64, 1>::new(0.002));
        let command = |omega: f64| {
            let options = RnsOptions {
                posture_omega: omega,
                ..RnsOptions::default()
            }
            .without_base_damping();
            let mut c = ReactionNullSpace::new(plant.clone(), options).unwrap();
            let out = c
                .control(0.0, &Measurement::exact(&s), &Reference::hold(q_ref))
                .unwrap();
            let js = c.generalized_jacobian(&s);
            let jjt = js * js.transpose();
            let l2 = options.dls.damping_squared(&jjt);
            let inv = (jjt + Matrix2::identity() * l2).try_inverse().unwrap();
            let p = Matrix3::identity() - js.transpose() * inv * js;
            (out.diagnostics.u_null, p * delta)
        };
        // ω ≠ 2, so that ω² and 2ω differ.
        let (u3, pd) = command(3.0);
        assert!(pd.norm() > 1e-3 * delta.norm(), "δ has a null-space part");
        assert!(
            (u3 + pd * 9.0).norm() < 1e-9 * u3.norm(),
            "{u3} vs {}",
            -pd * 9.0
        );
        let (u6, _) = command(6.0);
        assert!(
            (u6 - u3 * 4.0).norm() < 1e-9 * u6.norm(),
            "{u6} vs 4 × {u3}"
        );
    }
}

mod rns_any_n {
    use basedamp::control::{ReactionNullSpace, RnsOptions};
    use basedamp::experiments::metrics::rms;
    use basedamp::model::{BaseOrigin, Link, PlanarArmOnBase, SeedPaper, State};
    use basedamp::presets::RedundantArm;
    use basedamp::reference::Reference;
    use basedamp::sim::{LoopOptions, Rk4Stepper, Testbed, simulate};
    use nalgebra::{SVector, Vector2, Vector4};

    #[test]
    fn it_refuses_an_arm_with_no_null_space() {
        let plant = SeedPaper::default().closed_form().unwrap();
        let e = ReactionNullSpace::new(plant, RnsOptions::default()).unwrap_err();
        assert_eq!(e.name, "ReactionNullSpace joints N");
        assert_eq!(e.value, 2.0);
    }

    #[test]
    fn a_four_link_arm_damps_its_base_too() {
        let p = SeedPaper::default();
        let three = RedundantArm::default().build().unwrap();
        let links = [
            Link::point_mass(p.a1, p.m1),
            Link::point_mass(p.a2, p.m2),
            Link::point_mass(0.06, 0.03),
            Link::point_mass(0.04, 0.02),
        ];
        let plant = PlanarArmOnBase::new(links, *three.base(), Vector2::new(0.0, -p.g))
            .unwrap()
            .with_origin(BaseOrigin::StaticEquilibrium {
                q: Vector4::new(-std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0),
            })
            .unwrap();
        let posture = Vector4::new(0.5, -0.9, -0.5, 0.4);
        let x0 = State::at_rest(posture, SVector::<f64, 1>::new(5e-3));
        let testbed = Testbed::ideal(LoopOptions {
            duration: 4.0,
            ..LoopOptions::default()
        });
        let run = |o: RnsOptions| {
            let mut c = ReactionNullSpace::new(plant.clone(), o).unwrap();
            simulate(
                &plant,
                &mut Rk4Stepper,
                &mut c,
                &Reference::hold(posture),
                x0,
                &testbed,
            )
            .unwrap()
        };
        let off = run(RnsOptions::default().without_base_damping());
        let on = run(RnsOptions::default());
        let base = |r: &[basedamp::sim::Sample<4, 1, basedamp::control::RnsOutput<4>>]| {
            rms(r.iter().map(|s| s.state.xb[0]))
        };
        let tip_end = |r: &[basedamp::sim::Sample<4, 1, basedamp::control::RnsOutput<4>>]| {
            let s = r.last().unwrap();
            (s.tip - s.tip_d).norm()
        };
        eprintln!(
            "4-link hold: base rms {:.3e} → {:.3e} m, final tip error {:.2e} → {:.2e} m",
            base(&off),
            base(&on),
            tip_end(&off),
            tip_end(&on)
        );
        assert!(base(&on) < 0.5 * base(&off));
        assert!(tip_end(&on) < 1e-5);
    }
}
