//! The achievable base damping (issue 23 item 1), checked by a simulation of the damped
//! fast subsystem driven at resonance: the damping measured from the resonant amplitude is
//! the predicted one, the binding limit is reached and no other is exceeded.

use basedamp::analysis::{Binding, JointLimits, achievability, best_posture, scan};
use basedamp::control::Stabilizer;
use basedamp::inverse::FeedbackLinearization;
use basedamp::model::{BaseManipulator, SeedPaper, State};
use basedamp::perturbation::SlowFast;
use nalgebra::{DMatrix, DVector, SVector, Vector2};

/// The amplitude of the `ω` component of `x(t)` over samples, with a constant and a drift
/// fitted out (least squares on `[1, t, sin ωt, cos ωt]`).
fn amplitude(t: &[f64], x: &[f64], omega: f64) -> f64 {
    let a = DMatrix::from_fn(t.len(), 4, |i, j| match j {
        0 => 1.0,
        1 => t[i],
        2 => (omega * t[i]).sin(),
        _ => (omega * t[i]).cos(),
    });
    let b = DVector::from_column_slice(x);
    let c = (a.transpose() * &a)
        .cholesky()
        .unwrap()
        .solve(&(a.transpose() * b));
    c[2].hypot(c[3])
}

/// The steady response of the linear fast subsystem with the joints free (`q̈ = u_f`) under
/// the damping stabilizer adding `dz`, forced at `omega` along `force` (base-coordinate
/// acceleration): the amplitudes of `η`, and per joint of `u_f`, `q̇`, `q` and the torque
/// `S u_f` (classical RK4, 20 periods, the last 10 scored).
#[allow(clippy::type_complexity)]
fn forced<const N: usize, const P: usize>(
    sf: &SlowFast<N, P>,
    c: &nalgebra::SMatrix<f64, P, P>,
    fl: &FeedbackLinearization<N, P>,
    dz: f64,
    omega: f64,
    force: SVector<f64, P>,
) -> (Vec<f64>, Vec<[f64; 4]>) {
    let stab = Stabilizer::damping(dz)
        .and_then(|s| s.with_regularization(0.0))
        .unwrap();
    // State: η, η̇, q, q̇.
    type X<const N: usize, const P: usize> = (
        SVector<f64, P>,
        SVector<f64, P>,
        SVector<f64, N>,
        SVector<f64, N>,
    );
    let deriv = |t: f64, x: &X<N, P>| -> (X<N, P>, SVector<f64, N>) {
        let u = stab.command(sf, &x.0, &x.1);
        let etadd = -(sf.k_cl * x.0) - c * x.1 + sf.h_a * u + force * (omega * t).cos();
        ((x.1, etadd, x.3, u), u)
    };
    let period = std::f64::consts::TAU / omega;
    let h = period / 400.0;
    // The transient decays as exp(−ζωt): run until it is below 1e-5 of the response
    // (11.5/(ζω)), then score 10 periods.
    let zeta = dz + c.norm() / (2.0 * omega);
    let settle = (11.5 / (zeta * omega) / period).ceil() as usize;
    let steps = (settle + 10) * 400;
    let mut x: X<N, P> = (
        SVector::zeros(),
        SVector::zeros(),
        SVector::zeros(),
        SVector::zeros(),
    );
    let add = |x: &X<N, P>, d: &X<N, P>, s: f64| -> X<N, P> {
        (x.0 + d.0 * s, x.1 + d.1 * s, x.2 + d.2 * s, x.3 + d.3 * s)
    };
    let mut ts = Vec::new();
    let mut rec: Vec<(X<N, P>, SVector<f64, N>)> = Vec::new();
    for k in 0..steps {
        let t = k as f64 * h;
        if k >= settle * 400 {
            ts.push(t);
            rec.push((x, deriv(t, &x).1));
        }
        let (k1, _) = deriv(t, &x);
        let (k2, _) = deriv(t + h / 2.0, &add(&x, &k1, h / 2.0));
        let (k3, _) = deriv(t + h / 2.0, &add(&x, &k2, h / 2.0));
        let (k4, _) = deriv(t + h, &add(&x, &k3, h));
        x = (
            x.0 + (k1.0 + k2.0 * 2.0 + k3.0 * 2.0 + k4.0) * (h / 6.0),
            x.1 + (k1.1 + k2.1 * 2.0 + k3.1 * 2.0 + k4.1) * (h / 6.0),
            x.2 + (k1.2 + k2.2 * 2.0 + k3.2 * 2.0 + k4.2) * (h / 6.0),
            x.3 + (k1.3 + k2.3 * 2.0 + k3.3 * 2.0 + k4.3) * (h / 6.0),
        );
    }
    let base = (0..P)
        .map(|i| {
            amplitude(
                &ts,
                &rec.iter().map(|r| r.0.0[i]).collect::<Vec<_>>(),
                omega,
            )
        })
        .collect();
    let joints = (0..N)
        .map(|j| {
            let of = |f: &dyn Fn(&(X<N, P>, SVector<f64, N>)) -> f64| {
                amplitude(&ts, &rec.iter().map(f).collect::<Vec<_>>(), omega)
            };
            [
                of(&|r| r.1[j]),
                of(&|r| r.0.3[j]),
                of(&|r| r.0.2[j]),
                of(&|r| fl.schur_mul(&r.1)[j]),
            ]
        })
        .collect();
    (base, joints)
}

/// Table 1 at a bent posture: for each limit made the binding one in turn, the resonant
/// response under the predicted largest added damping has the predicted damping ratio and
/// reaches that limit, within 1%, and stays within the others.
#[test]
fn the_predicted_damping_is_met_at_resonance_and_reaches_the_binding_limit() {
    let model = SeedPaper::default().closed_form().unwrap();
    let q = Vector2::new(0.4, 0.6);
    let excursion = SVector::<f64, 1>::new(2e-3);
    let zero = Vector2::zeros();
    let sf = SlowFast::new(&model, &q, &zero, &zero).unwrap();
    let m_bb = model.mass_blocks(&q, &SVector::zeros()).m_bb;
    let c = m_bb.try_inverse().unwrap() * model.base_damping();
    let terms = model.terms(&State::at_rest(q, SVector::zeros()));
    let fl = FeedbackLinearization::from_terms(&terms).unwrap();
    let static_torque = fl.torque(&zero).abs();
    let inf = f64::INFINITY;
    let cases = [
        (JointLimits::uniform(inf, inf, 0.02).unwrap(), "motion"),
        (JointLimits::uniform(inf, 0.3, inf).unwrap(), "rate"),
        (
            JointLimits {
                torque: static_torque + SVector::repeat(0.01),
                ..JointLimits::uniform(inf, inf, inf).unwrap()
            },
            "torque",
        ),
    ];
    for (limits, kind) in cases {
        let a = achievability(&model, &q, &excursion, &limits).unwrap();
        let mode = &a.modes[0];
        let (dz, binding) = mode.added_damping(&limits);
        assert!(dz > 0.01 && dz < 5.0, "{kind}: Δζ = {dz}\n{a}");
        let zeta = mode.own_damping + dz;
        let w = mode.natural_frequency;
        // A force that gives the excursion at resonance if the damping is as predicted.
        let force = SVector::<f64, 1>::new(2.0 * zeta * w * w * excursion[0]);
        let (base, joints) = forced(&sf, &c, &fl, dz, w, force);
        let measured_zeta = force[0] / (2.0 * w * w * base[0]);
        assert!(
            (measured_zeta / zeta - 1.0).abs() < 0.01,
            "{kind}: ζ {measured_zeta} measured, {zeta} predicted"
        );
        // Each joint's demand against its limit (the torque on top of the static one).
        let mut largest: f64 = 0.0;
        for (j, amp) in joints.iter().enumerate() {
            let used = [
                amp[3] / (limits.torque[j] - static_torque[j]),
                amp[1] / limits.rate[j],
                amp[2] / limits.motion[j],
            ];
            for u in used {
                assert!(u <= 1.01, "{kind}: joint {j} uses {used:?} of its limits");
                largest = largest.max(u);
            }
        }
        assert!(
            largest > 0.99,
            "{kind}: the binding limit is used to {largest}"
        );
        let expected = match kind {
            "motion" => matches!(binding, Binding::Motion { .. }),
            "rate" => matches!(binding, Binding::Rate { .. }),
            _ => matches!(binding, Binding::Torque { .. }),
        };
        assert!(expected, "{kind}: bound by {binding}");
        // The frontier grows with the budget while the motion binds, and is linear in it.
        if kind == "motion" {
            let f = a.frontier(0.04)[0] - mode.own_damping;
            assert!((f / dz - 2.0).abs() < 1e-9, "{f} against {dz}");
        }
    }
}

/// Over a scan of the shoulder angle, the arm has no authority on the vertical base where
/// it points straight up (its reaction on the base, `M_rb`, vanishes: Table 1's
/// `[(m₁+m₂)a₁cos q₁ + m₂a₂cos(q₁+q₂), m₂a₂cos(q₁+q₂)]`), and the most where it is
/// horizontal; the participation is that vector's norm over `√M_bb`.
#[test]
fn the_scan_finds_the_horizontal_arm_and_no_authority_pointing_up() {
    let p = SeedPaper::default();
    let model = p.closed_form().unwrap();
    let limits = JointLimits::uniform(f64::INFINITY, f64::INFINITY, 0.05).unwrap();
    let excursion = SVector::<f64, 1>::new(1e-3);
    let postures: Vec<Vector2<f64>> = (0..=18)
        .map(|i| Vector2::new(i as f64 * std::f64::consts::PI / 36.0, 0.0))
        .collect();
    let s = scan(&model, &postures, &excursion, &limits).unwrap();
    let best = best_posture(&s, 0).unwrap();
    assert_eq!(best, 0, "{}", s[best]);
    let up = &s[18].modes[0];
    assert!(up.added_damping(&limits).0 < 1e-6, "{}", s[18]);
    for (q, a) in postures.iter().zip(&s) {
        let r2 = p.m2 * p.a2 * (q[0] + q[1]).cos();
        let r1 = (p.m1 + p.m2) * p.a1 * q[0].cos() + r2;
        let m_bb = p.mb + p.m1 + p.m2;
        let expected = r1.hypot(r2) / m_bb.sqrt();
        assert!(
            (a.modes[0].participation - expected).abs() <= 1e-9 * expected.max(1e-6),
            "{} against {expected}",
            a.modes[0].participation
        );
    }
}

#[test]
fn bad_limits_and_excursions_are_refused_by_name() {
    let model = SeedPaper::default().closed_form().unwrap();
    let q = Vector2::new(0.4, 0.6);
    let e = JointLimits::<2>::uniform(-1.0, 1.0, 1.0).unwrap_err();
    assert!(e.name.contains("torque"), "{e}");
    let e = JointLimits::<2>::uniform(1.0, f64::NAN, 1.0).unwrap_err();
    assert!(e.name.contains("rate"), "{e}");
    let limits = JointLimits::uniform(1.0, 1.0, 1.0).unwrap();
    let e = achievability(&model, &q, &SVector::<f64, 1>::new(0.0), &limits).unwrap_err();
    assert!(e.to_string().contains("excursion"), "{e}");
    let e = achievability(
        &model,
        &Vector2::new(f64::NAN, 0.0),
        &SVector::<f64, 1>::new(1e-3),
        &limits,
    )
    .unwrap_err();
    assert!(e.to_string().contains("posture"), "{e}");
}

/// The table names every mode and its bound; the SVG draws the frontier and the scan with
/// the crate's chart writer, one line per mode; the frontier rises with the budget.
#[test]
fn the_table_and_the_plots_show_every_mode() {
    use basedamp::experiments::output::{Panel, svg};
    let model = SeedPaper::default().closed_form().unwrap();
    let limits = JointLimits::uniform(2.0, 3.0, 0.05).unwrap();
    let excursion = SVector::<f64, 1>::new(2e-3);
    let a = achievability(&model, &Vector2::new(0.4, 0.6), &excursion, &limits).unwrap();
    let table = a.to_string();
    assert!(
        table.contains("bound by") && table.lines().count() == 3,
        "{table}"
    );
    let budgets: Vec<f64> = (1..=20).map(|i| 0.005 * i as f64).collect();
    let f: Vec<f64> = budgets.iter().map(|b| a.frontier(*b)[0]).collect();
    assert!(f.windows(2).all(|w| w[1] >= w[0]) && f[19] > f[0], "{f:?}");
    let postures: Vec<Vector2<f64>> = (0..=12)
        .map(|i| Vector2::new(0.0, -1.2 + 0.2 * i as f64))
        .collect();
    let s = scan(&model, &postures, &excursion, &limits).unwrap();
    let doc = svg(&[
        Panel::damping_frontier(&a, &budgets),
        Panel::damping_scan(&s, "q2 (rad)", |q| q[1]),
    ]);
    assert!(
        doc.starts_with("<svg") && doc.matches("mode 1").count() == 2,
        "{doc}"
    );
}
