//! A base on a support that moves by itself (issue 25, items 1 and 3): the rigid limit
//! against the full plant's own algorithms and as the limit of stiffening springs (order
//! 1/K), the energy balance with the support's work, and the mount's load against the base
//! rows' reaction of the whole chain.

use super::spatial::{planar_pair, random_model};
use crate::common::{log_log_slope, mixed_model, spd, state_from};

use basedamp::model::spatial::{SpatialArmOnBase, SpatialBase};
use basedamp::model::{
    Accelerations, BaseManipulator, DynamicsError, MountLoad, Mounting, PlanarArmOnBase,
    PlanarBase, State, SupportMotion, SupportState, rigid_forward_dynamics, rigid_inverse_dynamics,
};
use basedamp::sim::{PlantStepper, SupportStepper, no_excitation};
use nalgebra::SVector;

/// A deck moving as a sum of one sinusoid per DOF: `a_j sin(ω_j t + φ_j)` (m or rad).
fn deck<const P: usize>(scale: f64) -> impl Fn(f64) -> SupportState<P> + Copy {
    move |t| {
        let (mut s, a) = (SupportState::at_rest(), scale);
        for j in 0..P {
            let (amp, w, phi) = (
                a * (1.0 + 0.3 * j as f64),
                2.0 + 1.7 * j as f64,
                0.4 * j as f64,
            );
            let (sin, cos) = (w * t + phi).sin_cos();
            s.position[j] = amp * sin;
            s.velocity[j] = amp * w * cos;
            s.acceleration[j] = -amp * w * w * sin;
        }
        s
    }
}

fn relative<const R: usize>(a: &SVector<f64, R>, b: &SVector<f64, R>) -> f64 {
    (a - b).amax() / a.amax().max(b.amax())
}

/// States on the deck at `t` from a flat list of numbers.
fn on_deck<const N: usize, const P: usize>(
    raw: &[f64],
    deck: &impl SupportMotion<P>,
    t: f64,
) -> State<N, P> {
    let s = state_from::<N, P>(raw);
    deck.at(t).carrying(&s.q, &s.qd)
}

/// The rigid limit's `q̈` against the full plant's own forward dynamics with the base force
/// that holds `ẍ_b = ẍ_s`, and its inverse against the same: for the planar chain the
/// articulated-body algorithm (independent of the blocks the rigid limit solves).
#[test]
fn rigid_limit_is_the_full_plant_with_the_base_driven_along_the_deck() {
    let planar = mixed_model::<4, 3>();
    let d = deck::<3>(0.05);
    let raw = [
        0.3, -0.7, 1.1, 0.4, 0.2, -0.5, 0.9, 0.6, -1.2, 0.8, -0.3, 0.5, 0.7, -0.9,
    ];
    for t in [0.0, 0.37, 1.3] {
        let s = on_deck::<4, 3>(&raw, &d, t);
        let xsdd = d.at(t).acceleration;
        let tau = SVector::<f64, 4>::new(1.5, -0.4, 0.8, 0.2);
        let qdd = rigid_forward_dynamics(&planar, &s, &xsdd, &tau);
        // The base force that makes the full plant's base follow the deck.
        let (m, b) = (planar.mass_blocks(&s.q, &s.xb), planar.bias(&s));
        let f_d = m.m_rb.transpose() * qdd + m.m_bb * xsdd + b.base.total();
        let full = planar.forward_dynamics(&s, &tau, &f_d);
        assert!(relative(&full.qdd, &qdd) < 1e-10, "{} vs {}", full.qdd, qdd);
        assert!(relative(&full.xbdd, &xsdd) < 1e-10);
        let back = rigid_inverse_dynamics(&planar, &s, &qdd, &xsdd);
        assert!(relative(&back, &tau) < 1e-12, "{back} vs {tau}");
    }
    // The spatial chain: recursive Newton–Euler of the whole chain.
    let spatial = random_model::<5, 6>(7, true, true);
    let d = deck::<6>(0.04);
    let raw: Vec<f64> = (0..22).map(|i| (0.7 * i as f64).sin()).collect();
    for t in [0.0, 0.8] {
        let s = on_deck::<5, 6>(&raw, &d, t);
        let xsdd = d.at(t).acceleration;
        let tau = SVector::<f64, 5>::from_fn(|i, _| 2.0 - 0.7 * i as f64);
        let qdd = rigid_forward_dynamics(&spatial, &s, &xsdd, &tau);
        // The arm rows alone (one inward pass over the arm) against the whole chain's terms.
        let (m_r, h) = spatial.arm_rows_on_deck(&s, &xsdd);
        let t = spatial.terms(&s);
        assert!((m_r - t.mass.m_r).amax() < 1e-12 * t.mass.m_r.amax());
        assert!(relative(&h, &(t.arm + t.mass.m_rb * xsdd)) < 1e-12, "{h}");
        let (rnea_tau, _) = spatial.inverse_dynamics(&s, &Accelerations { qdd, xbdd: xsdd });
        assert!(relative(&rnea_tau, &tau) < 1e-10, "{rnea_tau} vs {tau}");
        let back = rigid_inverse_dynamics(&spatial, &s, &qdd, &xsdd);
        assert!(relative(&back, &tau) < 1e-12);
    }
}

/// The same planar model with stiffness `k K_b` and damping `√k C_b` (the damping ratio
/// held).
fn planar_stiffened<const N: usize, const P: usize>(
    m: &PlanarArmOnBase<N, P>,
    k: f64,
) -> PlanarArmOnBase<N, P> {
    let base = PlanarBase {
        stiffness: m.base().stiffness * k,
        damping: m.base().damping * (40.0 * k.sqrt()),
        ..*m.base()
    };
    PlanarArmOnBase::new(*m.links(), base, m.gravity()).unwrap()
}

fn spatial_stiffened<const N: usize, const P: usize>(
    m: &SpatialArmOnBase<N, P>,
    k: f64,
) -> SpatialArmOnBase<N, P> {
    let base = SpatialBase {
        stiffness: m.base().stiffness * k,
        damping: m.base().damping * (40.0 * k.sqrt()),
        ..*m.base()
    };
    SpatialArmOnBase::new(*m.arm(), base, m.gravity()).unwrap()
}

/// The joint angles and rates at `t_end` from `x0` under held `tau`, the base held by
/// `mounting`.
fn run<M, S, const N: usize, const P: usize>(
    model: &M,
    mounting: Mounting<'_, S>,
    x0: State<N, P>,
    tau: &SVector<f64, N>,
    (h, t_end): (f64, f64),
) -> State<N, P>
where
    M: BaseManipulator<N, P>,
    S: SupportMotion<P>,
{
    let mut x = x0;
    let n = (t_end / h).round() as usize;
    SupportStepper::new(mounting)
        .steps(model, &mut x, 0.0, tau, &no_excitation::<P>, h, n)
        .expect("finite run");
    x
}

/// `|q_compliant − q_rigid|` at the end of a run, over the stiffness scales `ks`.
fn gaps<M, const N: usize, const P: usize>(
    models: &[M],
    deck: &impl SupportMotion<P>,
    x0: State<N, P>,
    tau: &SVector<f64, N>,
) -> Vec<f64>
where
    M: BaseManipulator<N, P>,
{
    let timing = (2e-5, 0.4);
    let rigid = run(&models[0], Mounting::Rigid(deck), x0, tau, timing);
    models
        .iter()
        .map(|m| {
            let c = run(m, Mounting::Springs(deck), x0, tau, timing);
            (c.q - rigid.q).amax().max((c.qd - rigid.qd).amax())
        })
        .collect()
}

/// As the springs stiffen the compliant base follows its deck and the arm's motion tends to
/// the rigid limit's, the difference falling as 1/K (the quasi-static deflection `K⁻¹ f`;
/// the fast transient, damped at a fixed ratio, has died out by the end).
#[test]
fn compliant_base_tends_to_the_rigid_limit_as_one_over_stiffness() {
    let ks = [200.0, 800.0, 3200.0, 12800.0];
    let planar = mixed_model::<3, 2>();
    let d = deck::<2>(0.03);
    let x0 = d
        .at(0.0)
        .carrying(&SVector::from([0.4, -0.6, 0.9]), &SVector::zeros());
    let tau = planar.bias(&x0).arm.gravity;
    let models: Vec<_> = ks.iter().map(|k| planar_stiffened(&planar, *k)).collect();
    let g = gaps(&models, &d, x0, &tau);
    let order = log_log_slope(&ks, &g);
    eprintln!("rigid limit, planar: gaps {g:?} over stiffness scales {ks:?}, order {order:.3}");
    assert!(
        (order + 1.0).abs() < 0.08,
        "planar gaps {g:?}, order {order}"
    );
    assert!(g[3] < 1e-3, "{g:?}");

    let spatial = random_model::<3, 6>(11, true, false);
    let d = deck::<6>(0.02);
    let x0 = d
        .at(0.0)
        .carrying(&SVector::from([0.2, 0.5, -0.1]), &SVector::zeros());
    let tau = spatial.bias(&x0).arm.gravity;
    let models: Vec<_> = ks.iter().map(|k| spatial_stiffened(&spatial, *k)).collect();
    let g = gaps(&models, &d, x0, &tau);
    let order = log_log_slope(&ks, &g);
    eprintln!("rigid limit, spatial: gaps {g:?}, order {order:.3}");
    assert!(
        (order + 1.0).abs() < 0.08,
        "spatial gaps {g:?}, order {order}"
    );
}

/// `E' = T + V_g + ½ (x_b − x_s)ᵀ K_b (x_b − x_s)` (spring at rest at `x_b = x_s`).
fn energy<M: BaseManipulator<N, P>, const N: usize, const P: usize>(
    m: &M,
    x: &State<N, P>,
    s: &SupportState<P>,
) -> f64 {
    let k = m.base_stiffness();
    m.total_energy(x) + 0.5 * s.position.dot(&(k * s.position)) - x.xb.dot(&(k * s.position))
}

/// `(τ − F(q̇))·q̇ − δ̇ᵀ C_b δ̇ − ẋ_sᵀ (K_b δ + C_b δ̇)`, `δ = x_b − x_s`: the torques' work
/// less friction, the dampers' dissipation, and the support's work on the springs and
/// dampers, per second.
fn power<M: BaseManipulator<N, P>, const N: usize, const P: usize>(
    m: &M,
    x: &State<N, P>,
    s: &SupportState<P>,
    tau: &SVector<f64, N>,
) -> f64 {
    let (k, c) = (m.base_stiffness(), m.base_damping());
    let (d, dd) = (x.xb - s.position, x.xbd - s.velocity);
    let friction = m.bias(x).arm.friction;
    (tau - friction).dot(&x.qd) - dd.dot(&(c * dd)) - s.velocity.dot(&(k * d + c * dd))
}

/// `|ΔE' − ∫ power dt|` over a run of step `h` (Simpson's rule on the step points, of the
/// same order as RK4), and `∫ |power| dt`.
fn energy_residual<M: BaseManipulator<N, P>, const N: usize, const P: usize>(
    m: &M,
    deck: &impl SupportMotion<P>,
    x0: State<N, P>,
    tau: &SVector<f64, N>,
    h: f64,
) -> (f64, f64) {
    let n = (1.0 / h).round() as usize;
    assert!(n.is_multiple_of(2));
    let mut stepper = SupportStepper::new(Mounting::Springs(deck));
    let mut x = x0;
    let (mut work, mut scale) = (0.0, 0.0);
    for i in 0..=n {
        let t = i as f64 * h;
        let p = power(m, &x, &deck.at(t), tau);
        let w = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        work += w * h / 3.0 * p;
        scale += w * h / 3.0 * p.abs();
        if i < n {
            stepper
                .steps(m, &mut x, t, tau, &no_excitation::<P>, h, 1)
                .unwrap();
        }
    }
    let de = energy(m, &x, &deck.at(n as f64 * h)) - energy(m, &x0, &deck.at(0.0));
    ((de - work).abs(), scale)
}

fn check_energy_balance<M: BaseManipulator<N, P>, const N: usize, const P: usize>(
    what: &str,
    m: &M,
    deck: &impl SupportMotion<P>,
    q0: SVector<f64, N>,
) {
    let x0 = State {
        qd: SVector::from_fn(|i, _| 0.3 - 0.2 * i as f64),
        ..deck.at(0.0).carrying(&q0, &SVector::zeros())
    };
    let tau = m.bias(&x0).arm.gravity + SVector::repeat(0.5);
    let hs = [4e-3, 2e-3, 1e-3];
    let (res, scale): (Vec<f64>, Vec<f64>) = hs
        .iter()
        .map(|h| energy_residual(m, deck, x0, &tau, *h))
        .unzip();
    let order = log_log_slope(&hs, &res);
    eprintln!(
        "energy balance, {what}: residuals {res:?} at steps {hs:?}, work {scale:?}, order {order:.2}"
    );
    assert!(
        order > 3.6,
        "{what}: residuals {res:?} (scale {scale:?}), order {order}"
    );
    assert!(
        res[2] < 1e-8 * scale[2],
        "{what}: {res:?} against {scale:?}"
    );
}

/// Energy change = the torques' work − friction and damper dissipation + the support's work
/// through the springs and dampers, converging at RK4's order as the step falls (planar
/// with a rotational base DOF and joint friction; spatial on a 6-DOF base).
#[test]
fn energy_balance_holds_with_the_supports_work() {
    let (planar, _) = planar_pair::<3, 2>(5, true, false);
    check_energy_balance(
        "planar",
        &planar,
        &deck::<2>(0.05),
        SVector::from([0.3, -0.4, 0.8]),
    );
    let spatial = random_model::<3, 6>(3, true, true);
    check_energy_balance(
        "spatial",
        &spatial,
        &deck::<6>(0.03),
        SVector::from([0.1, 0.6, -0.4]),
    );
}

/// The whole chain's base-row reaction (RNEA) is linear in the base body's inertia, so the
/// arm's part of it is `2 R(B) − R(2B)` less the springs and dampers: the mount force, with
/// the sign the arm exerts it.
fn rnea_arm_part<const N: usize, const P: usize>(
    m: &SpatialArmOnBase<N, P>,
    s: &State<N, P>,
    acc: &Accelerations<N, P>,
) -> SVector<f64, P> {
    let mut base = *m.base();
    base.body.mass *= 2.0;
    base.body.inertia *= 2.0;
    let doubled = SpatialArmOnBase::new(*m.arm(), base, m.gravity()).unwrap();
    let (_, r1) = m.inverse_dynamics(s, acc);
    let (_, r2) = doubled.inverse_dynamics(s, acc);
    let springs = m.base_damping() * s.xbd + m.base_stiffness() * s.xb;
    2.0 * r1 - r2 - springs
}

#[test]
fn spatial_mount_force_equals_the_whole_chains_base_reaction() {
    for seed in [1, 2, 3] {
        let m = random_model::<6, 6>(seed, true, true);
        let raw: Vec<f64> = (0..24)
            .map(|i| (1.3 * i as f64 + seed as f64).sin())
            .collect();
        let s = state_from::<6, 6>(&raw);
        let acc = Accelerations {
            qdd: SVector::from_fn(|i, _| (0.9 * i as f64).cos()),
            xbdd: SVector::from_fn(|i, _| 0.5 * (0.4 * i as f64).sin()),
        };
        let f = m.mount_force(&s, &acc);
        let reference = -rnea_arm_part(&m, &s, &acc);
        eprintln!(
            "mount force against RNEA, seed {seed}: relative {:.1e}",
            relative(&f, &reference)
        );
        assert!(relative(&f, &reference) < 1e-10, "{f} vs {reference}");
    }
    let m = random_model::<3, 4>(9, false, false);
    let s = state_from::<3, 4>(&[
        0.2, -0.3, 0.5, 0.1, 0.4, -0.2, 0.3, 1.0, -1.0, 0.5, 0.3, -0.6, 0.2, 0.1,
    ]);
    let acc = Accelerations {
        qdd: SVector::from([1.0, -2.0, 0.5]),
        xbdd: SVector::from([0.3, -0.1, 0.2, 0.4]),
    };
    assert!(relative(&m.mount_force(&s, &acc), &-rnea_arm_part(&m, &s, &acc)) < 1e-10);
}

/// On a deck whose axes are the world's at `x_b = 0` (translations along x, y, z, rotations
/// about them at the origin), the base rows are the world force and the moment about the
/// origin: the mount-frame wrench carried to the world equals them.
#[test]
fn spatial_mount_wrench_in_the_mount_frame_is_the_base_reaction() {
    let r = random_model::<4, 6>(21, true, true);
    let mount = r.base().mount;
    let m = SpatialArmOnBase::new(
        *r.arm(),
        SpatialBase::six_dof(
            r.base().body,
            spd::<6>(1e3, 10.0),
            spd::<6>(2.0, 0.1),
            mount,
        ),
        r.gravity(),
    )
    .unwrap();
    let s = State {
        xb: SVector::zeros(),
        ..state_from::<4, 6>(&(0..20).map(|i| (0.6 * i as f64).cos()).collect::<Vec<_>>())
    };
    let acc = Accelerations {
        qdd: SVector::from([0.5, -1.0, 2.0, 0.3]),
        xbdd: SVector::from([0.2, -0.4, 0.1, 0.3, -0.2, 0.5]),
    };
    let w = m.mount_wrench(&s, &acc);
    let rot = mount.rotation.to_rotation_matrix();
    let p = mount.translation.vector;
    let force = rot * w.force;
    let moment = rot * w.torque + p.cross(&force);
    let world = SVector::<f64, 6>::from_iterator(force.iter().chain(moment.iter()).copied());
    let reference = -rnea_arm_part(&m, &s, &acc);
    assert!(
        relative(&world, &reference) < 1e-10,
        "{world} vs {reference}"
    );
    assert!(relative(&m.mount_force(&s, &acc), &reference) < 1e-10);
}

/// The planar chain's mount force (the blocks less the base's own terms) equals the spatial
/// chain's (Newton–Euler on the arm's bodies) for the same planar arm; at rest it is the
/// arm's weight, reversed.
#[test]
fn planar_mount_force_equals_the_spatial_chains_and_the_weight_at_rest() {
    for seed in [4, 8] {
        let (pl, sp) = planar_pair::<3, 2>(seed, true, false);
        let s = state_from::<3, 2>(&[0.4, -0.2, 0.9, 0.3, -0.5, 0.7, 1.1, -0.8, 0.2, 0.6]);
        let acc = Accelerations {
            qdd: SVector::from([0.8, -1.5, 0.4]),
            xbdd: SVector::from([0.3, -0.7]),
        };
        let (a, b) = (pl.mount_force(&s, &acc), sp.mount_force(&s, &acc));
        assert!(relative(&a, &b) < 1e-10, "{a} vs {b}");
    }
    // At rest on a base of two translations, the arm presses on its mount with its weight.
    let (pl, _) = planar_pair::<4, 2>(6, false, false);
    let s = State::at_rest(
        SVector::from([0.3, 1.2, -0.4, 0.7]),
        SVector::from([0.01, -0.02]),
    );
    let f = pl.mount_force(
        &s,
        &Accelerations {
            qdd: SVector::zeros(),
            xbdd: SVector::zeros(),
        },
    );
    let weight = pl.links().iter().map(|l| l.mass).sum::<f64>() * pl.gravity();
    for (j, joint) in pl.base().joints.iter().enumerate() {
        let basedamp::model::BaseJoint::Translation { direction } = joint else {
            unreachable!()
        };
        let expected = weight.dot(direction);
        assert!(
            (f[j] - expected).abs() < 1e-12 * weight.norm(),
            "{} vs {expected}",
            f[j]
        );
    }
}

/// A spatial arm at rest presses on its mount with its weight (root included), and the
/// torque about the mount origin is that one force's moment, so perpendicular to it.
#[test]
fn spatial_mount_wrench_at_rest_is_the_weight_and_its_moment() {
    let m = random_model::<3, 6>(13, true, false);
    let xb = SVector::from([0.01, 0.0, -0.02, 0.05, -0.1, 0.2]);
    let s = State::at_rest(SVector::from([0.3, -0.8, 0.5]), xb);
    let rest = Accelerations {
        qdd: SVector::zeros(),
        xbdd: SVector::zeros(),
    };
    let w = m.mount_wrench(&s, &rest);
    let total = m.arm().root.mass + m.arm().links.iter().map(|l| l.body.mass).sum::<f64>();
    let weight = total * m.gravity().norm();
    assert!(
        (w.force.norm() - weight).abs() < 1e-12 * weight,
        "{} vs {weight}",
        w.force
    );
    let cosine = w.force.dot(&w.torque) / (w.force.norm() * w.torque.norm());
    assert!(cosine.abs() < 1e-12, "{cosine}");
    assert_eq!(w.to_vector().fixed_rows::<3>(0), w.force);
}

#[test]
fn a_non_finite_support_is_named_and_a_nan_deck_stops_the_step() {
    let mut s = SupportState::<3>::at_rest();
    assert!(s.check().is_ok());
    s.velocity[2] = f64::NAN;
    assert!(matches!(
        s.check(),
        Err(DynamicsError::NotFinite {
            what: "support velocity ẋ_s",
            index: 2,
            ..
        })
    ));
    let m = mixed_model::<2, 3>();
    let bad = |t: f64| {
        let mut s = SupportState::<3>::at_rest();
        s.acceleration[1] = if t > 0.05 { f64::NAN } else { 0.0 };
        s
    };
    for mounting in [Mounting::Rigid(&bad), Mounting::Springs(&bad)] {
        let mut x = State::at_rest(SVector::from([0.2, 0.3]), SVector::zeros());
        let r = SupportStepper::new(mounting).steps(
            &m,
            &mut x,
            0.0,
            &SVector::zeros(),
            &no_excitation::<3>,
            0.01,
            20,
        );
        // The springs do not read the support's acceleration: only the rigid deck stops.
        match mounting {
            Mounting::Rigid(_) => assert_eq!(r.map_err(|e| e.step), Err(5)),
            Mounting::Springs(_) => assert!(r.is_ok()),
        }
    }
}

/// The closed form's mount force equals the general chain's for Table 1 (another code path:
/// the chain's blocks against Appendix A's closed-form terms), at states off equilibrium.
#[test]
fn the_closed_forms_mount_force_equals_the_general_chains() {
    let paper = basedamp::model::SeedPaper::default();
    let (closed, chain) = (paper.closed_form().unwrap(), paper.build().unwrap());
    for (q, xb, qd, xbd) in [
        ([0.4, 0.6], 0.01, [0.5, -0.3], 0.1),
        ([-1.2, 2.0], -0.02, [-2.0, 1.5], -0.3),
    ] {
        let s = State {
            q: SVector::from(q),
            xb: SVector::from([xb]),
            qd: SVector::from(qd),
            xbd: SVector::from([xbd]),
        };
        let acc = Accelerations {
            qdd: SVector::from([1.3, -0.7]),
            xbdd: SVector::from([0.9]),
        };
        let (a, b) = (closed.mount_force(&s, &acc), chain.mount_force(&s, &acc));
        assert!(relative(&a, &b) < 1e-12, "{a} vs {b}");
    }
}
