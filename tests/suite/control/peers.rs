//! The peers of the paper's controller: linear analysis, input shaping, full-state LQR,
//! world-frame tip tracking (issue 15).

use crate::common::counting;
use counting::allocations_in;

#[test]
fn controller_steps_allocate_nothing_after_the_first() {
    use basedamp::control::{
        Controller, DampedLeastSquares, FullStateLqr, FullStateWeights, Measurement, Pd,
        Stabilizer, WorldTipTracking,
    };
    use basedamp::reference::StepPulse;
    use basedamp::reference::Trajectory;
    use basedamp::reference::{Reference, ShapedTrajectory, Shaper, ShaperKind};
    let plant = SeedPaper::default().closed_form().unwrap();
    let s = State {
        q: Vector2::new(0.3, 0.4),
        xb: SVector::<f64, 1>::new(0.01),
        qd: Vector2::new(0.5, 0.3),
        xbd: SVector::<f64, 1>::new(0.1),
    };
    let m = Measurement::exact(&s);
    let r = Reference::hold(Vector2::new(0.5, 0.5));
    let mut lqr = FullStateLqr::new(&plant, FullStateWeights::new(8.0, 1e8, 1e5).unwrap())
        .unwrap()
        .with_motion_budget(f64::INFINITY)
        .unwrap();
    let mut world = WorldTipTracking::new(
        plant,
        Pd::from_poles(8.0, 1.0),
        Stabilizer::damping(0.3).unwrap(),
        DampedLeastSquares::default(),
    )
    .unwrap();
    lqr.control(0.0, &m, &r).unwrap();
    world.control(0.0, &m, &r).unwrap();
    let n = allocations_in(|| {
        for k in 1..4 {
            lqr.control(k as f64 * 1e-3, &m, &r).unwrap();
            world.control(k as f64 * 1e-3, &m, &r).unwrap();
        }
    });
    assert_eq!(n, 0);
    let shaped = ShapedTrajectory::new(
        StepPulse::paper(SVector::<f64, 2>::zeros()),
        Shaper::design(ShaperKind::Zvd, 15.0, 0.02).unwrap(),
        SVector::zeros(),
    );
    assert_eq!(
        allocations_in(|| {
            std::hint::black_box(shaped.at(0.3));
        }),
        0
    );
}

use basedamp::analysis::{base_modes, fast_subsystem_modes, linearize, modes_of};
use basedamp::model::{BaseManipulator, SeedPaper, State};
use nalgebra::{DMatrix, Matrix3, SVector, Vector2, Vector3};

const G: f64 = 9.81;

/// Independent point-mass formulas for the Table 1 arm on its vertical base (y up, angles
/// from the x axis): `M(q)` of `[q1, q2, y_b]`.
fn table1_mass(p: &SeedPaper, q: &Vector2<f64>) -> Matrix3<f64> {
    let (m1, m2, a1, a2) = (p.m1, p.m2, p.a1, p.a2);
    let c2 = q[1].cos();
    let m11 = m1 * a1 * a1 + m2 * (a1 * a1 + a2 * a2 + 2.0 * a1 * a2 * c2);
    let m12 = m2 * (a2 * a2 + a1 * a2 * c2);
    let m22 = m2 * a2 * a2;
    let r1 = (m1 + m2) * a1 * q[0].cos() + m2 * a2 * (q[0] + q[1]).cos();
    let r2 = m2 * a2 * (q[0] + q[1]).cos();
    let mbb = p.mb + m1 + m2;
    Matrix3::new(m11, m12, r1, m12, m22, r2, r1, r2, mbb)
}

#[test]
fn linearization_hanging_at_rest_matches_the_analytic_one() {
    let p = SeedPaper::default();
    for plant in [
        Box::new(p.closed_form().unwrap()) as Box<dyn BaseManipulator<2, 1>>,
        Box::new(p.build().unwrap()),
    ] {
        let q = SeedPaper::hanging();
        let x = State::at_rest(q, SVector::zeros());
        let lin = linearize(&*plant, &x, &Vector2::zeros(), &SVector::zeros()).unwrap();
        let m_inv = table1_mass(&p, &q).try_inverse().unwrap();
        // Gravity stiffness dG/dq at the hanging posture, and the spring on the base.
        let k = Matrix3::new(
            G * ((p.m1 + p.m2) * p.a1 + p.m2 * p.a2),
            G * p.m2 * p.a2,
            0.0,
            G * p.m2 * p.a2,
            G * p.m2 * p.a2,
            0.0,
            0.0,
            0.0,
            p.kb,
        );
        let c = Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, p.base_damping());
        let stiff = -m_inv * k;
        let damp = -m_inv * c;
        for i in 0..3 {
            for j in 0..3 {
                let id = if i == j { 1.0 } else { 0.0 };
                assert_eq!(lin.a[(i, j)], 0.0);
                assert_eq!(lin.a[(i, 3 + j)], id);
                let tol = 1e-7 * stiff.norm();
                assert!(
                    (lin.a[(3 + i, j)] - stiff[(i, j)]).abs() < tol,
                    "A[{},{}]",
                    3 + i,
                    j
                );
                assert!(
                    (lin.a[(3 + i, 3 + j)] - damp[(i, j)]).abs() < 1e-7,
                    "A[{},{}]",
                    3 + i,
                    3 + j
                );
                if j < 2 {
                    assert!((lin.b[(3 + i, j)] - m_inv[(i, j)]).abs() < 1e-6 * m_inv.norm());
                }
            }
            assert!((lin.e[(3 + i, 0)] - m_inv[(i, 2)]).abs() < 1e-6 * m_inv.norm());
        }
        // Hanging, M_rb = 0: the base row is decoupled from the joints.
        assert!(lin.a[(5, 0)].abs() < 1e-6 && lin.a[(5, 1)].abs() < 1e-6);
        // Base stiffness block: −K_b/(M_b+m1+m2).
        let w2 = p.kb / (p.mb + p.m1 + p.m2);
        assert!((lin.a[(5, 2)] + w2).abs() < 1e-6 * w2);
    }
}

#[test]
fn linearization_structure_at_a_moving_state() {
    // Horizontal arm, moving: the kinematic rows are exact, the input block is M⁻¹ (so
    // symmetric positive definite in its square part) and the mass blocks are independent
    // of x_b for the translational base (zero x_b columns except the spring's).
    let p = SeedPaper::default();
    let plant = p.closed_form().unwrap();
    let q = Vector2::new(0.3, -0.7);
    let x = State {
        q,
        xb: SVector::<f64, 1>::new(0.01),
        qd: Vector2::new(1.5, -2.0),
        xbd: SVector::<f64, 1>::new(0.2),
    };
    let tau = Vector2::new(0.4, -0.1);
    let lin = linearize(&plant, &x, &tau, &SVector::zeros()).unwrap();
    let m_inv = table1_mass(&p, &q).try_inverse().unwrap();
    let bt = Matrix3::from_fn(|i, j| {
        if j < 2 {
            lin.b[(3 + i, j)]
        } else {
            lin.e[(3 + i, 0)]
        }
    });
    assert!((bt - m_inv).norm() < 1e-7 * m_inv.norm(), "{bt} vs {m_inv}");
    // ∂q̈/∂x_b = −M⁻¹ e_3 K_b: the spring is the only x_b dependence.
    let col = lin.a.column(2).rows(3, 3).into_owned();
    let expect = -m_inv.column(2) * p.kb;
    assert!((Vector3::from_iterator(col.iter().copied()) - expect).norm() < 1e-6 * expect.norm());
    // The damping column: C_b only (no velocity-product term in ẋ_b for a translation).
    let col = lin.a.column(5).rows(3, 3).into_owned();
    let expect = -m_inv.column(2) * p.base_damping();
    assert!((Vector3::from_iterator(col.iter().copied()) - expect).norm() < 1e-6);
    // Errors name a bad input.
    let mut bad = x;
    bad.qd[1] = f64::NAN;
    assert!(linearize(&plant, &bad, &tau, &SVector::zeros()).is_err());
}

#[test]
fn table1_base_mode_is_15_rad_per_s_with_2_percent_damping() {
    let p = SeedPaper::default();
    let plant = p.closed_form().unwrap();
    let w = (p.kb / (p.mb + p.m1 + p.m2)).sqrt();
    assert!((w - 15.046).abs() < 1e-3);
    for q in [
        SeedPaper::hanging(),
        Vector2::new(0.0, 0.0),
        Vector2::new(1.0, 1.0),
    ] {
        for modes in [
            base_modes(&plant, &q, &SVector::zeros()).unwrap(),
            fast_subsystem_modes(&plant, &q).unwrap(),
        ] {
            assert_eq!(modes.len(), 1);
            assert!((modes[0].natural_frequency - w).abs() < 1e-6 * w);
            assert!((modes[0].damping_ratio - 0.02).abs() < 1e-8);
            let mn = modes[0].shape[0] * modes[0].shape[0] * (p.mb + p.m1 + p.m2);
            assert!((mn - 1.0).abs() < 1e-12);
        }
    }
}

#[test]
fn two_dof_modes_match_the_closed_form() {
    // Two equal masses, three equal springs in a chain: ω² = k/m and 3k/m, shapes (1,1)
    // and (1,−1); proportional damping C = αK gives ζ = αω/2.
    let (m, k, alpha) = (2.0, 50.0, 0.01);
    let mm = DMatrix::from_row_slice(2, 2, &[m, 0.0, 0.0, m]);
    let kk = DMatrix::from_row_slice(2, 2, &[2.0 * k, -k, -k, 2.0 * k]);
    let cc = &kk * alpha;
    let modes = modes_of(&mm, &kk, &cc).unwrap();
    for (mode, (w2, sign)) in modes.iter().zip([(k / m, 1.0), (3.0 * k / m, -1.0)]) {
        let w: f64 = w2.sqrt();
        assert!((mode.natural_frequency - w).abs() < 1e-10 * w);
        assert!((mode.damping_ratio - alpha * w / 2.0).abs() < 1e-10);
        assert!((mode.shape[0] * sign - mode.shape[1]).abs() < 1e-10);
    }
}

mod shaping {
    use basedamp::analysis::fast_subsystem_modes;
    use basedamp::control::{CompositeController, Pd, Stabilizer};
    use basedamp::model::{SeedPaper, State};
    use basedamp::reference::StepPulse;
    use basedamp::reference::Trajectory;
    use basedamp::reference::{ShapedTrajectory, Shaper, ShaperKind};
    use basedamp::sim::{CarriedTrigRk4, LoopOptions, Sample, Testbed, simulate};
    use nalgebra::{SVector, Vector2};

    /// Closed-form unit-step response of `ẍ + 2ζωẋ + ω²x = ω²u`.
    fn step_response(omega: f64, zeta: f64, t: f64) -> f64 {
        if t < 0.0 {
            return 0.0;
        }
        let wd = omega * (1.0 - zeta * zeta).sqrt();
        1.0 - (-zeta * omega * t).exp() * ((wd * t).cos() + zeta * omega / wd * (wd * t).sin())
    }

    /// The largest `|x − 1|` after the shaper's last impulse, over two periods, relative to
    /// the decay envelope.
    fn residual_after(s: &Shaper, omega: f64, zeta: f64) -> f64 {
        let td = 2.0 * std::f64::consts::PI / omega;
        (0..2000)
            .map(|i| s.delay() + 2.0 * td * i as f64 / 2000.0)
            .map(|t| {
                let x: f64 = s
                    .amplitudes()
                    .iter()
                    .zip(s.times())
                    .map(|(a, ti)| a * step_response(omega, zeta, t - ti))
                    .sum();
                (x - 1.0).abs() / (-zeta * omega * t).exp()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn zv_and_zvd_leave_no_residual_vibration() {
        for (omega, zeta) in [(15.0, 0.0), (15.046, 0.02), (3.0, 0.3)] {
            for kind in [ShaperKind::Zv, ShaperKind::Zvd] {
                let s = Shaper::design(kind, omega, zeta).unwrap();
                assert!((s.amplitudes().iter().sum::<f64>() - 1.0).abs() < 1e-15);
                assert!(
                    residual_after(&s, omega, zeta) < 1e-12,
                    "{kind:?} {omega} {zeta}"
                );
                assert!(s.residual(omega, zeta) < 1e-14);
            }
            // Unshaped, the same measure is at least 1 (the test can see vibration).
            let td = 2.0 * std::f64::consts::PI / omega;
            let unshaped = (0..2000)
                .map(|i| 2.0 * td * i as f64 / 2000.0)
                .map(|t| (step_response(omega, zeta, t) - 1.0).abs() / (-zeta * omega * t).exp())
                .fold(0.0, f64::max);
            assert!(unshaped >= 0.999, "{unshaped}");
        }
    }

    #[test]
    fn known_amplitudes_and_times() {
        // ζ = 0: ZV [½, ½] at [0, π/ω]; ZVD [¼, ½, ¼] at [0, π/ω, 2π/ω].
        let w = 10.0;
        let zv = Shaper::design(ShaperKind::Zv, w, 0.0).unwrap();
        assert_eq!(zv.amplitudes(), &[0.5, 0.5]);
        assert!((zv.delay() - std::f64::consts::PI / w).abs() < 1e-15);
        let zvd = Shaper::design(ShaperKind::Zvd, w, 0.0).unwrap();
        assert_eq!(zvd.amplitudes(), &[0.25, 0.5, 0.25]);
        assert!((zvd.delay() - 2.0 * std::f64::consts::PI / w).abs() < 1e-15);
        let ei = Shaper::design(ShaperKind::Ei { tolerance: 0.05 }, w, 0.0).unwrap();
        let expect = [1.05 / 4.0, 0.95 / 2.0, 1.05 / 4.0];
        for (a, e) in ei.amplitudes().iter().zip(expect) {
            assert!((a - e).abs() < 1e-15);
        }
        // ζ = 0.1: K = exp(−0.1π/√0.99).
        let z: f64 = 0.1;
        let k = (-z * std::f64::consts::PI / (1.0 - z * z).sqrt()).exp();
        let zv = Shaper::design(ShaperKind::Zv, w, z).unwrap();
        assert!((zv.amplitudes()[1] - k / (1.0 + k)).abs() < 1e-15);
        assert!((zv.delay() - std::f64::consts::PI / (w * (1.0 - z * z).sqrt())).abs() < 1e-15);
        // Bad arguments are typed errors naming them.
        let e = Shaper::design(ShaperKind::Zv, -1.0, 0.0).unwrap_err();
        assert!(e.name.contains("omega"));
        assert!(Shaper::design(ShaperKind::Zv, 1.0, 1.0).is_err());
        assert!(
            Shaper::design(
                ShaperKind::Ei {
                    tolerance: f64::NAN
                },
                1.0,
                0.0
            )
            .is_err()
        );
    }

    #[test]
    fn ei_leaves_its_tolerance_and_is_insensitive() {
        for zeta in [0.0, 0.02, 0.1] {
            let w = 15.0;
            let ei = Shaper::design(ShaperKind::Ei { tolerance: 0.05 }, w, zeta).unwrap();
            assert!((ei.amplitudes().iter().sum::<f64>() - 1.0).abs() < 1e-15);
            assert!((residual_after(&ei, w, zeta) - 0.05).abs() < 1e-3, "{zeta}");
            assert!((ei.residual(w, zeta) - 0.05).abs() < 1e-12);
        }
        // Undamped: within ±18% of the design frequency EI stays at or below V = 5%, where
        // ZV already leaves more than 30%.
        let (ei, zv) = (
            Shaper::design(ShaperKind::Ei { tolerance: 0.05 }, 15.0, 0.0).unwrap(),
            Shaper::design(ShaperKind::Zv, 15.0, 0.0).unwrap(),
        );
        for f in [0.82, 0.9, 1.0, 1.1, 1.18] {
            assert!(ei.residual(15.0 * f, 0.0) <= 0.05 + 1e-12, "{f}");
        }
        assert!(zv.residual(15.0 * 0.8, 0.0) > 0.3);
    }

    #[test]
    fn shaped_trajectory_is_the_weighted_sum() {
        let s = Shaper::design(ShaperKind::Zvd, 15.0, 0.02).unwrap();
        let step = StepPulse::paper(SVector::<f64, 2>::zeros());
        let shaped = ShapedTrajectory::new(step, s, SVector::zeros());
        let a = s.amplitudes();
        assert!((shaped.at(0.01).q[0] - a[0]).abs() < 1e-15);
        assert!((shaped.at(s.times()[1] + 1e-3).q[1] - (a[0] + a[1])).abs() < 1e-15);
        assert!((shaped.at(s.delay() + 1e-3).q[0] - 1.0).abs() < 1e-15);
        // After the switch at 1 s back down, again in stages.
        assert!((shaped.at(1.0 + 1e-3).q[0] - (1.0 - a[0])).abs() < 1e-15);
        assert_eq!(shaped.switch_times(3.0), vec![0.0, 1.0, 2.0, 3.0]);
    }

    /// RMS over every switch's window `[s + 0.75, s + 1.0]` of `x_b` minus the window's
    /// mean (the residual base vibration after each pulse).
    pub fn residual_vibration<D>(run: &[Sample<2, 1, D>], switches: &[f64]) -> f64 {
        let (mut sum, mut n) = (0.0, 0usize);
        for s in switches {
            let w: Vec<f64> = run
                .iter()
                .filter(|x| x.t >= s + 0.75 - 1e-9 && x.t <= s + 1.0 - 1e-9)
                .map(|x| x.state.xb[0])
                .collect();
            if w.is_empty() {
                continue;
            }
            let mean = w.iter().sum::<f64>() / w.len() as f64;
            sum += w.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>();
            n += w.len();
        }
        (sum / n as f64).sqrt()
    }

    #[test]
    fn zvd_cuts_the_steps_residual_base_vibration() {
        let plant = SeedPaper::default().closed_form().unwrap();
        let step = StepPulse::paper(SVector::<f64, 2>::zeros());
        let modes = fast_subsystem_modes(&plant, &Vector2::new(1.0, 1.0)).unwrap();
        let (w, z) = (modes[0].natural_frequency, modes[0].damping_ratio);
        let testbed = Testbed::ideal(LoopOptions {
            duration: 6.0,
            ..LoopOptions::default()
        });
        let x0 = State::at_rest(Vector2::zeros(), SVector::zeros());
        let run = |traj: &dyn Trajectory<2>| {
            let mut ctrl =
                CompositeController::new(&plant, Pd::from_poles(8.0, 1.0), Stabilizer::off());
            simulate(
                &plant,
                &mut CarriedTrigRk4::new(),
                &mut ctrl,
                traj,
                x0,
                &testbed,
            )
            .unwrap()
        };
        let switches = step.switch_times(5.0);
        let plain = residual_vibration(&run(&step), &switches);
        for kind in [
            ShaperKind::Zv,
            ShaperKind::Zvd,
            ShaperKind::Ei { tolerance: 0.05 },
        ] {
            let shaper = Shaper::design(kind, w, z).unwrap();
            let shaped = ShapedTrajectory::new(step, shaper, SVector::zeros());
            let r = residual_vibration(&run(&shaped), &switches);
            let cut = 1.0 - r / plain;
            eprintln!(
                "{kind:?}: delay {:.4} s, residual {r:.3e} m vs unshaped {plain:.3e} m: {:.1}% lower",
                shaper.delay(),
                100.0 * cut
            );
            if kind == ShaperKind::Zvd {
                assert!(cut >= 0.9, "ZVD cut {cut}");
            }
        }
    }

    /// The shaped reference's acceleration is the derivative of its velocity, and its
    /// velocity that of its position (central differences on the smooth minimum-jerk
    /// sweep), for every shaper: each channel is weighted by the same amplitudes.
    #[test]
    fn shaped_rates_are_the_derivatives_of_the_shaped_position() {
        use basedamp::reference::JointSweep;
        let sweep = JointSweep {
            start: SVector::<f64, 2>::new(0.2, -0.4),
            sweep: 1.3,
            duration: 1.5,
        };
        let (omega, zeta) = (4.0, 0.05);
        for kind in [
            ShaperKind::Zv,
            ShaperKind::Zvd,
            ShaperKind::Ei { tolerance: 0.05 },
        ] {
            let s = Shaper::design(kind, omega, zeta).unwrap();
            let shaped = ShapedTrajectory::new(sweep, s, sweep.start);
            let h = 1e-5;
            let end = sweep.duration + s.delay() + 0.2;
            let (mut worst_qd, mut worst_qdd, mut peak_qdd) = (0.0f64, 0.0f64, 0.0f64);
            for k in 0..400 {
                let t = -0.1 + end * k as f64 / 400.0;
                let r = shaped.at(t);
                let (ahead, behind) = (shaped.at(t + h), shaped.at(t - h));
                let qd_fd = (ahead.q - behind.q) / (2.0 * h);
                let qdd_fd = (ahead.qd - behind.qd) / (2.0 * h);
                worst_qd = worst_qd.max((r.qd - qd_fd).amax());
                worst_qdd = worst_qdd.max((r.qdd - qdd_fd).amax());
                peak_qdd = peak_qdd.max(r.qdd.amax());
            }
            // The sweep's acceleration peaks at 10/√3 · sweep/duration² (the test moves).
            assert!(peak_qdd > 1.0, "{kind:?}: peak q̈ {peak_qdd}");
            assert!(worst_qd < 1e-6, "{kind:?}: q̇ vs dq/dt {worst_qd:e}");
            assert!(
                worst_qdd < 1e-5 * peak_qdd,
                "{kind:?}: q̈ vs dq̇/dt {worst_qdd:e}"
            );
        }
    }
}

mod lqr {
    use super::shaping::residual_vibration;
    use basedamp::control::{
        CompositeController, Controller, FullStateLqr, FullStateWeights, Pd, Stabilizer,
    };
    use basedamp::experiments::metrics::{base_peak, normalized_base_rms, rms};
    use basedamp::model::{SeedPaper, State};
    use basedamp::reference::StepPulse;
    use basedamp::reference::Trajectory;
    use basedamp::sim::{CarriedTrigRk4, LoopOptions, Sample, Testbed, simulate};
    use nalgebra::{SVector, Vector2};

    #[test]
    fn without_base_weight_it_is_the_pd_and_leaves_the_base_alone() {
        let plant = SeedPaper::default().closed_form().unwrap();
        let c = FullStateLqr::new(&plant, FullStateWeights::new(8.0, 0.0, 0.0).unwrap())
            .unwrap()
            .with_motion_budget(f64::INFINITY)
            .unwrap();
        let g = c.gain_at(&Vector2::new(0.3, 0.4)).unwrap();
        for i in 0..2 {
            for j in 0..2 {
                let id = if i == j { 1.0 } else { 0.0 };
                assert!((g.k_q[(i, j)] - 64.0 * id).abs() < 1e-6, "{}", g.k_q);
                assert!((g.k_qd[(i, j)] - 16.0 * id).abs() < 1e-6, "{}", g.k_qd);
            }
        }
        assert!(g.k_eta.norm() < 1e-6 && g.k_etad.norm() < 1e-6);
        // With a base weight the base gains are not zero, and the closed loop is stable.
        let c = FullStateLqr::new(&plant, FullStateWeights::new(8.0, 1e6, 0.0).unwrap())
            .unwrap()
            .with_motion_budget(f64::INFINITY)
            .unwrap();
        let q = Vector2::new(0.3, 0.4);
        let g = c.gain_at(&q).unwrap();
        assert!(g.k_eta.norm() > 1.0);
        let (a, b) = c.linear_model(&q).unwrap();
        let k = nalgebra::DMatrix::from_fn(2, 6, |i, j| match j {
            0 | 1 => g.k_q[(i, j)],
            2 | 3 => g.k_qd[(i, j - 2)],
            4 => g.k_eta[(i, 0)],
            _ => g.k_etad[(i, 0)],
        });
        let cl = a - b * k;
        assert!(cl.complex_eigenvalues().iter().all(|l| l.re < -1e-3));
    }

    #[test]
    fn where_the_base_input_vanishes_it_still_has_a_gain_if_the_base_is_damped() {
        // Arm straight up along the base's (vertical) motion: M_rb = 0, H̄^a = 0.
        let up = Vector2::new(std::f64::consts::FRAC_PI_2, 0.0);
        let w = FullStateWeights::new(8.0, 1e6, 10.0).unwrap();
        let damped = SeedPaper::default().closed_form().unwrap();
        let g = FullStateLqr::new(&damped, w)
            .unwrap()
            .with_motion_budget(f64::INFINITY)
            .unwrap()
            .gain_at(&up)
            .unwrap();
        assert!((g.k_q[(0, 0)] - 64.0).abs() < 1e-5);
        assert!(g.k_eta.norm() < 1e-6);
        let undamped = SeedPaper {
            damping_ratio: 0.0,
            ..SeedPaper::default()
        }
        .closed_form()
        .unwrap();
        assert!(
            FullStateLqr::new(&undamped, w)
                .unwrap()
                .gain_at(&up)
                .is_err()
        );
        assert!(FullStateWeights::new(8.0, -1.0, 0.0).is_err());
    }

    fn run<C: Controller<2, 1>>(
        mut c: C,
        traj: &dyn Trajectory<2>,
    ) -> Vec<Sample<2, 1, C::Diagnostics>> {
        let plant = SeedPaper::default().closed_form().unwrap();
        let testbed = Testbed::ideal(LoopOptions {
            duration: 6.0,
            ..LoopOptions::default()
        });
        let x0 = State::at_rest(Vector2::zeros(), SVector::zeros());
        simulate(
            &plant,
            &mut CarriedTrigRk4::new(),
            &mut c,
            traj,
            x0,
            &testbed,
        )
        .unwrap()
    }

    #[test]
    fn on_the_step_it_damps_the_base_more_than_the_stabilizer() {
        let plant = SeedPaper::default().closed_form().unwrap();
        let step = StepPulse::paper(SVector::<f64, 2>::zeros());
        let switches = step.switch_times(5.0);
        let pd = || Pd::from_poles(8.0, 1.0);
        let off = run(
            CompositeController::new(&plant, pd(), Stabilizer::off()),
            &step,
        );
        let stab = run(
            CompositeController::new(
                &plant,
                pd(),
                Stabilizer::paper(basedamp::control::FastGain::Damping { zeta: 0.3 }).unwrap(),
            ),
            &step,
        );
        let peak = base_peak(&off, 0);
        let link2 = |r: &[Sample<2, 1, basedamp::control::ControlOutput<2, 1>>]| {
            rms(r.iter().map(|s| s.error()[1]))
        };
        let report = |name: &str, r: &[Sample<2, 1, basedamp::control::ControlOutput<2, 1>>]| {
            let n = normalized_base_rms(r, 0, peak);
            eprintln!(
                "{name}: normalized base rms {n:.4} ({:.1}% lower), residual {:.3e} m, link-2 rms error {:.4} rad",
                100.0 * (1.0 - n / normalized_base_rms(&off, 0, peak)),
                residual_vibration(r, &switches),
                link2(r)
            );
            n
        };
        report("stabilizer off", &off);
        let n_stab = report("stabilizer ζ=0.3", &stab);
        // A sweep for the record; the assertion is on the heaviest base weights.
        let mut last = (0.0, 0.0);
        for (base, rate) in [(1e6, 0.0), (1e7, 1e4), (1e8, 1e5)] {
            let w = FullStateWeights::new(8.0, base, rate).unwrap();
            let lqr = run(
                FullStateLqr::new(&plant, w)
                    .unwrap()
                    .with_motion_budget(f64::INFINITY)
                    .unwrap(),
                &step,
            );
            let n = report(&format!("LQR base weight {base:e} rate {rate:e}"), &lqr);
            last = (n, link2(&lqr));
        }
        // At no larger link-2 error, at most 0.6× the stabilizer's normalized base rms.
        assert!(
            last.1 <= link2(&stab),
            "link-2 {} vs {}",
            last.1,
            link2(&stab)
        );
        assert!(
            last.0 < 0.6 * n_stab,
            "LQR {} vs stabilizer {n_stab}",
            last.0
        );
    }
}

mod world {
    use basedamp::control::{
        CompositeController, Controller, DampedLeastSquares, Pd, Stabilizer, WorldTipTracking,
        tip_jacobian,
    };
    use basedamp::experiments::metrics::normalized_tip_error;
    use basedamp::model::{SeedPaper, State, TipKinematics};
    use basedamp::reference::JointSweep;
    use basedamp::reference::Reference;
    use basedamp::sim::{CarriedTrigRk4, LoopOptions, Sample, Testbed, simulate};
    use nalgebra::{Matrix2, SVector, Vector2};

    #[test]
    fn variable_damping_and_jacobian() {
        let d = DampedLeastSquares::default();
        // Far from singular: no damping; at a singularity: λ_max².
        assert_eq!(d.damping_squared(&Matrix2::new(0.04, 0.0, 0.0, 0.01)), 0.0);
        let l2 = d.damping_squared(&Matrix2::new(0.04, 0.0, 0.0, 0.0));
        assert!((l2 - d.lambda_max * d.lambda_max).abs() < 1e-18);
        // Halfway in σ²: half of λ_max².
        let s2 = 0.5 * d.sigma0 * d.sigma0;
        let l2 = d.damping_squared(&Matrix2::new(0.09, 0.0, 0.0, s2));
        assert!((l2 - 0.5 * d.lambda_max * d.lambda_max).abs() < 1e-15);
        // Jacobian of the two-link arm against the textbook one.
        let p = SeedPaper::default();
        let plant = p.closed_form().unwrap();
        let q = Vector2::new(0.4, 0.9);
        let j = tip_jacobian(&plant, &q, &SVector::<f64, 1>::new(0.01));
        let (s1, c1, s12, c12) = (
            q[0].sin(),
            q[0].cos(),
            (q[0] + q[1]).sin(),
            (q[0] + q[1]).cos(),
        );
        let expect = Matrix2::new(
            -p.a1 * s1 - p.a2 * s12,
            -p.a2 * s12,
            p.a1 * c1 + p.a2 * c12,
            p.a2 * c12,
        );
        assert!((j - expect).norm() < 1e-15);
        // A zero σ₀ is refused by the controller that would use it, naming it.
        let e = WorldTipTracking::new(
            p.closed_form().unwrap(),
            Pd::from_poles(8.0, 1.0),
            Stabilizer::off(),
            DampedLeastSquares { sigma0: 0.0, ..d },
        )
        .unwrap_err();
        assert!(e.name.contains("sigma0"), "{e}");
    }

    #[test]
    fn the_world_reference_puts_the_tip_on_the_desired_point() {
        let plant = SeedPaper::default().closed_form().unwrap();
        let c = WorldTipTracking::new(
            plant,
            Pd::from_poles(8.0, 1.0),
            Stabilizer::off(),
            DampedLeastSquares::default(),
        )
        .unwrap();
        let r = Reference::hold(Vector2::new(0.3, 1.2));
        let xb = SVector::<f64, 1>::new(-0.004);
        let w = c.world_reference(&r, &xb, &SVector::zeros(), &r.q).unwrap();
        let want = plant.tip(&State::at_rest(r.q, SVector::zeros())).position;
        let got = plant.tip(&State::at_rest(w.q, xb)).position;
        assert!((got - want).norm() < 1e-9, "{}", (got - want).norm());
        assert!((w.q - r.q).norm() > 1e-3);
    }

    /// The world reference at a base moving at `v` through `xb`: where the base moves more
    /// than the correction budget counters, `‖q_r − q_d‖∞` is the budget; within it or not,
    /// the rate reference is the position reference's time derivative (central differences
    /// of converged solves along the base's motion).
    #[test]
    fn the_correction_budget_bounds_the_reference_and_keeps_its_rate_its_derivative() {
        let plant = SeedPaper::default().closed_form().unwrap();
        let dls = DampedLeastSquares {
            iterations: 60,
            ..DampedLeastSquares::default()
        };
        let c =
            WorldTipTracking::new(plant, Pd::from_poles(8.0, 1.0), Stabilizer::off(), dls).unwrap();
        let budget = 0.3;
        let bounded = c.clone().with_correction_budget(budget).unwrap();
        let r = Reference::hold(Vector2::new(0.3, 1.2));
        let v = SVector::<f64, 1>::new(0.7);
        let d = 1e-5;
        for (x, binds) in [(0.01, false), (0.09, true)] {
            let at = |c: &WorldTipTracking<_, _, 2, 1>, x: f64| {
                c.world_reference(&r, &SVector::<f64, 1>::from_element(x), &v, &r.q)
                    .unwrap()
            };
            let full = at(&c, x);
            let w = at(&bounded, x);
            let peak = (w.q - r.q).amax();
            assert_eq!(
                binds,
                (full.q - r.q).amax() > budget,
                "{}",
                (full.q - r.q).amax()
            );
            if binds {
                assert!((peak - budget).abs() < 1e-12, "{peak}");
                // The direction of the correction is kept.
                let (a, b) = (w.q - r.q, full.q - r.q);
                assert!((a.normalize() - b.normalize()).norm() < 1e-12);
            } else {
                assert_eq!(w, full);
            }
            let rate = (at(&bounded, x + v[0] * d).q - at(&bounded, x - v[0] * d).q) / (2.0 * d);
            assert!(
                (rate - w.qd).norm() < 1e-6 * w.qd.norm(),
                "{rate} vs {}",
                w.qd
            );
        }
        assert!(c.with_correction_budget(-1.0).is_err());
    }

    #[test]
    fn on_the_circle_the_world_tip_error_is_at_most_0_6_of_joint_space() {
        let plant = SeedPaper::default().closed_form().unwrap();
        let traj = JointSweep {
            start: Vector2::zeros(),
            sweep: std::f64::consts::TAU,
            duration: 3.0,
        };
        let testbed = Testbed::ideal(LoopOptions {
            duration: 4.0,
            ..LoopOptions::default()
        });
        let x0 = State::at_rest(Vector2::zeros(), SVector::zeros());
        let run = |c: &mut dyn Controller<2, 1, Diagnostics = basedamp::control::ControlOutput<2, 1>>| -> Vec<Sample<2, 1, basedamp::control::ControlOutput<2, 1>>> {
            simulate(&plant, &mut CarriedTrigRk4::new(), c, &traj, x0, &testbed).unwrap()
        };
        let radius = 0.3;
        let joint = normalized_tip_error(
            &run(&mut CompositeController::new(
                &plant,
                Pd::from_poles(8.0, 1.0),
                Stabilizer::off(),
            )),
            radius,
        );
        let mut w = WorldTipTracking::new(
            plant,
            Pd::from_poles(8.0, 1.0),
            Stabilizer::off(),
            DampedLeastSquares::default(),
        )
        .unwrap();
        let wr = run(&mut w);
        // The elbow bends to pull the tip in where the base pushes it past full reach.
        let q2 = wr.iter().map(|s| s.state.q[1].abs()).fold(0.0, f64::max);
        eprintln!("world frame: largest elbow bend {q2:.3} rad");
        assert!(q2 > 0.05);
        let world = normalized_tip_error(&wr, radius);
        eprintln!(
            "circle tip error / radius: joint space {joint:.3e}, world frame {world:.3e} ({:.3}×)",
            world / joint
        );
        assert!(world <= 0.6 * joint, "{world} vs {joint}");
    }
}

/// With the step's two postures scheduled beforehand, every LQR step allocates nothing,
/// the steps at the switches included; and the scheduled gains are the on-the-spot ones.
#[test]
fn a_scheduled_lqr_allocates_nothing_at_the_switches() {
    use basedamp::control::{Controller, FullStateLqr, FullStateWeights, Measurement};
    use basedamp::reference::StepPulse;
    use basedamp::reference::Trajectory;
    let plant = SeedPaper::default().closed_form().unwrap();
    let weights = FullStateWeights::new(8.0, 1e8, 1e5).unwrap();
    let traj = StepPulse::paper(SVector::<f64, 2>::zeros());
    let postures = [traj.at(0.0).q, traj.at(1.5).q];
    let mut lqr = FullStateLqr::new(&plant, weights)
        .unwrap()
        .with_schedule(&postures)
        .unwrap();
    let mut plain = FullStateLqr::new(&plant, weights).unwrap();
    let s = State {
        q: Vector2::new(0.3, 0.4),
        xb: SVector::<f64, 1>::new(0.01),
        qd: Vector2::new(0.5, 0.3),
        xbd: SVector::<f64, 1>::new(0.1),
    };
    let m = Measurement::exact(&s);
    let mut outputs = Vec::with_capacity(4000);
    let n = allocations_in(|| {
        for k in 0..4000 {
            let t = k as f64 * 1e-3;
            outputs.push(lqr.control(t, &m, &traj.at(t)).unwrap().tau);
        }
    });
    assert_eq!(n, 0, "{n} allocations over 4 s of steps (3 switches)");
    for (k, tau) in outputs.iter().enumerate().step_by(250) {
        let t = k as f64 * 1e-3;
        assert_eq!(
            *tau,
            plain.control(t, &m, &traj.at(t)).unwrap().tau,
            "t = {t}"
        );
    }
}

/// The damping the LQR reports is the base mode's decay a run measures: the logarithmic
/// decrement of the base's free vibration under the law (small amplitude, so the linear
/// model holds; a 10 kHz loop, so the hold's delay does not move it), against the least
/// damping ratio of the closed-loop eigenvalues.
#[test]
fn the_lqrs_reported_damping_is_the_decay_of_the_base_in_a_run() {
    use basedamp::control::{FullStateLqr, FullStateWeights};
    use basedamp::reference::Reference;
    use basedamp::sim::{LoopOptions, Rk4Stepper, Testbed, simulate};
    let plant = SeedPaper::default().closed_form().unwrap();
    let q = Vector2::new(0.5, 0.5);
    // A base weight whose damping is light enough to ring for several periods.
    let lqr = |base: f64| {
        FullStateLqr::new(&plant, FullStateWeights::new(8.0, base, 0.0).unwrap())
            .unwrap()
            .with_motion_budget(f64::INFINITY)
            .unwrap()
    };
    let (base, zeta) = [1e2, 1e3, 1e4, 1e5, 1e6]
        .into_iter()
        .map(|w| (w, lqr(w).achieved_damping(&q).unwrap()))
        .find(|&(_, z)| (0.04..0.25).contains(&z))
        .expect("a base weight with a lightly damped base mode");
    let testbed = Testbed::<2, 1>::ideal(LoopOptions {
        sample_rate: 1e4,
        plant_step: 1e-4,
        duration: 3.0,
    });
    let start = State::at_rest(q, SVector::<f64, 1>::new(1e-4));
    let run = simulate(
        &plant,
        &mut Rk4Stepper,
        &mut lqr(base),
        &Reference::hold(q),
        start,
        &testbed,
    )
    .unwrap();
    let xb: Vec<f64> = run.iter().map(|s| s.state.xb[0]).collect();
    let peaks: Vec<f64> = (1..xb.len() - 1)
        .filter(|&k| xb[k] > xb[k - 1] && xb[k] >= xb[k + 1] && xb[k] > 0.0)
        .map(|k| xb[k])
        .collect();
    assert!(peaks.len() >= 4, "{} peaks", peaks.len());
    let cycles = (peaks.len() - 1).min(4);
    let delta = (peaks[0] / peaks[cycles]).ln() / cycles as f64;
    let measured = delta / (4.0 * std::f64::consts::PI.powi(2) + delta * delta).sqrt();
    assert!(
        (measured / zeta - 1.0).abs() < 0.05,
        "reported ζ {zeta:.4}, the run's decrement gives {measured:.4} (base weight {base:e})"
    );
}
