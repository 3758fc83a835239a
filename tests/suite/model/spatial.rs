//! The spatial chain: the planar model as its special case (term by term), and independent
//! checks on random 3-D chains on 6-DOF bases: M symmetric positive definite, ABA against
//! CRBA + solve, RNEA inverting ABA, the Euler–Lagrange equations and Ṁ − 2C skew-symmetry
//! from finite differences, energy conservation to fourth order under RK4.

use crate::common;

use basedamp::integrate::{Flow, integrate};
use basedamp::model::spatial::{
    Joint, JointFriction, RigidBody, SpatialArm, SpatialArmOnBase, SpatialBase, SpatialError,
    SpatialLink,
};
use basedamp::model::{
    Accelerations, BaseJoint, BaseManipulator, BaseOrigin, Link, PlanarArmOnBase, PlanarBase, State,
};
use basedamp::sim::DrivenPlant;
use common::*;
use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, SMatrix, SVector, Translation3, UnitQuaternion, Vector2,
    Vector3,
};
use proptest::prelude::*;

/// A deterministic stream of numbers in [0, 1) (a 64-bit LCG), for random models.
struct Stream(u64);

impl Stream {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    fn vec3(&mut self, lo: f64, hi: f64) -> Vector3<f64> {
        Vector3::new(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
    }
    fn rotation(&mut self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_euler_angles(
            self.range(-3.0, 3.0),
            self.range(-1.5, 1.5),
            self.range(-3.0, 3.0),
        )
    }
    fn pose(&mut self, reach: f64) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(self.vec3(-reach, reach)),
            self.rotation(),
        )
    }
    /// A physical inertia tensor: random principal moments obeying the triangle
    /// inequality, in random axes.
    fn inertia(&mut self, scale: f64) -> Matrix3<f64> {
        let a = self.range(0.5, 1.0) * scale;
        let b = self.range(0.5, 1.0) * scale;
        let c = self.range((a - b).abs(), a + b);
        let r = self.rotation().to_rotation_matrix().into_inner();
        r * Matrix3::from_diagonal(&Vector3::new(a, b, c)) * r.transpose()
    }
    fn body(&mut self, mass_scale: f64) -> RigidBody {
        let mass = self.range(0.5, 2.0) * mass_scale;
        RigidBody {
            mass,
            com: self.vec3(-0.3, 0.3),
            inertia: self.inertia(0.05 * mass),
        }
    }
}

/// A random 3-D chain: revolute and prismatic joints on random axes and placements, general
/// inertias, friction; a 6-DOF base (translations and rotations on random axes).
pub(crate) fn random_model<const N: usize, const P: usize>(
    seed: u64,
    damped: bool,
    friction: bool,
) -> SpatialArmOnBase<N, P> {
    let mut r = Stream(seed);
    let links: [SpatialLink; N] = std::array::from_fn(|i| {
        let placement = r.pose(0.4);
        let axis = r.vec3(-1.0, 1.0) + Vector3::new(0.0, 0.0, 0.1);
        let joint = if i % 3 == 2 {
            Joint::prismatic(placement, axis)
        } else {
            Joint::revolute(placement, axis)
        };
        SpatialLink {
            joint,
            body: r.body(1.0),
            friction: if friction {
                JointFriction {
                    viscous: r.range(0.0, 0.5),
                    coulomb: r.range(0.0, 0.5),
                    sharpness: r.range(1.0, 20.0),
                }
            } else {
                JointFriction::NONE
            },
        }
    });
    // Base DOF near a deck's (translations, then rotations, about tilted coordinate axes):
    // random, but not so close to dependent that M is ill-conditioned.
    let joints: [Joint; P] = std::array::from_fn(|j| {
        let placement = Isometry3::from_parts(
            Translation3::from(r.vec3(-0.2, 0.2)),
            UnitQuaternion::from_scaled_axis(r.vec3(-0.3, 0.3)),
        );
        let axis = Vector3::ith(j % 3, 1.0) + r.vec3(-0.2, 0.2);
        if j < P.div_ceil(2) {
            Joint::prismatic(placement, axis)
        } else {
            Joint::revolute(placement, axis)
        }
    });
    let base = SpatialBase {
        joints,
        body: r.body(20.0),
        stiffness: spd::<P>(900.0, 40.0),
        damping: if damped {
            spd::<P>(2.0, 0.1)
        } else {
            SMatrix::zeros()
        },
        mount: r.pose(0.3),
    };
    let mut arm = SpatialArm::new(links);
    arm.root = r.body(0.5);
    arm.tip = r.pose(0.2);
    SpatialArmOnBase::new(arm, base, Vector3::new(0.3, -0.5, -9.81)).expect("valid random model")
}

/// Random planar parameters and the same chain built both ways. The base DOF are
/// translations, the last one optionally a rotation with the base body's centre of mass on
/// its pivot: then the planar model's constant `M_b` and own weight are the base body's.
#[allow(clippy::type_complexity)]
pub(super) fn planar_pair<const N: usize, const P: usize>(
    seed: u64,
    last_rotation: bool,
    origin_at_equilibrium: bool,
) -> (PlanarArmOnBase<N, P>, SpatialArmOnBase<N, P>) {
    let mut r = Stream(seed);
    let links: [Link; N] = std::array::from_fn(|_| {
        let length = r.range(0.2, 1.0);
        Link {
            length,
            mass: r.range(0.5, 3.0),
            com: r.range(-0.2, 1.0) * length,
            inertia: r.range(0.0, 0.3),
            viscous: r.range(0.0, 1.0),
            coulomb: r.range(0.0, 1.0),
            sharpness: r.range(1.0, 50.0),
        }
    });
    let gravity = Vector2::new(r.range(-2.0, 2.0), r.range(-10.0, -5.0));
    let base_mass = r.range(2.0, 10.0);
    let base_izz = r.range(0.1, 2.0);
    let pivot = Vector2::new(r.range(-0.5, 0.5), r.range(-0.5, 0.5));
    let mount = Vector2::new(r.range(-0.3, 0.3), r.range(-0.3, 0.3));
    let mut planar_joints = [BaseJoint::Translation {
        direction: Vector2::x(),
    }; P];
    let mut dirs = [Vector2::zeros(); P];
    let a0 = r.range(-3.0, 3.0);
    for j in 0..P {
        if last_rotation && j + 1 == P {
            planar_joints[j] = BaseJoint::Rotation { pivot };
        } else {
            // Directions well apart (a near-parallel pair makes M_b ill-conditioned).
            let a = a0 + j as f64 * std::f64::consts::FRAC_PI_2 + r.range(-0.5, 0.5);
            dirs[j] = Vector2::new(a.cos(), a.sin());
            planar_joints[j] = BaseJoint::Translation {
                direction: dirs[j] * r.range(0.5, 2.0),
            };
        }
    }
    let rot = |j: usize| last_rotation && j + 1 == P;
    let inertia = SMatrix::<f64, P, P>::from_fn(|a, b| match (rot(a), rot(b)) {
        (true, true) => base_izz,
        (false, false) => base_mass * dirs[a].dot(&dirs[b]),
        _ => 0.0,
    });
    let own_weight = SVector::<f64, P>::from_fn(|j, _| {
        if rot(j) {
            0.0
        } else {
            -base_mass * gravity.dot(&dirs[j])
        }
    });
    let stiffness = spd::<P>(r.range(200.0, 2000.0), r.range(0.0, 30.0));
    let damping = spd::<P>(r.range(0.5, 5.0), r.range(0.0, 0.02));
    let planar = PlanarArmOnBase::new(
        links,
        PlanarBase {
            joints: planar_joints,
            inertia,
            damping,
            stiffness,
            own_weight,
            mount,
        },
        gravity,
    )
    .unwrap();

    let z = Vector3::z();
    let at = |x: f64, y: f64| Isometry3::translation(x, y, 0.0);
    let base_joints: [Joint; P] = std::array::from_fn(|j| {
        if rot(j) {
            Joint::revolute(at(pivot.x, pivot.y), z)
        } else {
            Joint::prismatic(
                Isometry3::identity(),
                Vector3::new(dirs[j].x, dirs[j].y, 0.0),
            )
        }
    });
    // The frame after a planar rotation is shifted back from its pivot.
    let back = if last_rotation {
        pivot
    } else {
        Vector2::zeros()
    };
    let spatial_links: [SpatialLink; N] = std::array::from_fn(|i| {
        let l = &links[i];
        let placement = if i == 0 {
            Isometry3::identity()
        } else {
            at(links[i - 1].length, 0.0)
        };
        // Out-of-plane inertia (products included) must not matter with parallel z axes.
        let ic = l.inertia * Matrix3::new(0.8, 0.05, 0.1, 0.05, 0.7, -0.1, 0.1, -0.1, 1.0);
        SpatialLink {
            joint: Joint::revolute(placement, z),
            body: RigidBody {
                mass: l.mass,
                com: Vector3::new(l.com, 0.0, 0.0),
                inertia: ic,
            },
            friction: JointFriction {
                viscous: l.viscous,
                coulomb: l.coulomb,
                sharpness: l.sharpness,
            },
        }
    });
    // The tip at the last link's end, as the planar model puts it.
    let mut spatial_arm = SpatialArm::new(spatial_links);
    spatial_arm.tip = at(links[N - 1].length, 0.0);
    let spatial = SpatialArmOnBase::new(
        spatial_arm,
        SpatialBase {
            joints: base_joints,
            body: RigidBody {
                mass: base_mass,
                com: Vector3::zeros(),
                inertia: Matrix3::from_diagonal(&Vector3::new(0.7, 0.6, 1.0)) * base_izz,
            },
            stiffness,
            damping,
            mount: at(mount.x - back.x, mount.y - back.y),
        },
        Vector3::new(gravity.x, gravity.y, 0.0),
    )
    .unwrap();
    if origin_at_equilibrium {
        let q = SVector::from_fn(|i, _| 0.3 * i as f64 - 0.2);
        (
            planar
                .with_origin(BaseOrigin::StaticEquilibrium { q })
                .unwrap(),
            spatial
                .with_origin(BaseOrigin::StaticEquilibrium { q })
                .unwrap(),
        )
    } else {
        (planar, spatial)
    }
}

fn close<const R: usize, const C: usize>(
    what: &str,
    a: &SMatrix<f64, R, C>,
    b: &SMatrix<f64, R, C>,
    tol: f64,
) -> Result<(), TestCaseError> {
    let scale = 1.0 + a.amax().max(b.amax());
    prop_assert!(
        (a - b).amax() <= tol * scale,
        "{what}: {a} vs {b} (difference {})",
        (a - b).amax()
    );
    Ok(())
}

fn planar_equals_spatial<const N: usize, const P: usize>(
    seed: u64,
    raw: &[f64],
    last_rotation: bool,
    equilibrium: bool,
) -> Result<(), TestCaseError> {
    let (pl, sp) = planar_pair::<N, P>(seed, last_rotation, equilibrium);
    let s: State<N, P> = state_from(raw);
    let tol = 1e-12;
    close(
        "spring rest",
        pl.spring_base().rest(),
        sp.spring_base().rest(),
        tol,
    )?;
    let (mp, ms) = (pl.mass_blocks(&s.q, &s.xb), sp.mass_blocks(&s.q, &s.xb));
    close("M_r", &mp.m_r, &ms.m_r, tol)?;
    close("M_rb", &mp.m_rb, &ms.m_rb, tol)?;
    close("M_bb", &mp.m_bb, &ms.m_bb, tol)?;
    let (bp, bs) = (pl.bias(&s), sp.bias(&s));
    close("coriolis", &bp.arm.coriolis, &bs.arm.coriolis, tol)?;
    close("arm coupling", &bp.arm.coupling, &bs.arm.coupling, tol)?;
    close("arm gravity", &bp.arm.gravity, &bs.arm.gravity, tol)?;
    close("friction", &bp.arm.friction, &bs.arm.friction, tol)?;
    close("base coupling", &bp.base.coupling, &bs.base.coupling, tol)?;
    close("base damping", &bp.base.damping, &bs.base.damping, tol)?;
    close(
        "base stiffness",
        &bp.base.stiffness,
        &bs.base.stiffness,
        tol,
    )?;
    close("base gravity", &bp.base.gravity, &bs.base.gravity, tol)?;
    let (tp, ts) = (pl.terms(&s), sp.terms(&s));
    close("terms arm", &tp.arm, &ts.arm, tol)?;
    close("terms base", &tp.base.total(), &ts.base.total(), tol)?;
    close("terms M_r", &tp.mass.m_r, &ts.mass.m_r, tol)?;
    // Potential energies agree up to a constant (the base body's height at x_b = 0).
    let zero = State::<N, P>::zeros();
    let dvp = pl.potential_energy(&s.q, &s.xb) - pl.potential_energy(&zero.q, &zero.xb);
    let dvs = sp.potential_energy(&s.q, &s.xb) - sp.potential_energy(&zero.q, &zero.xb);
    prop_assert!(
        (dvp - dvs).abs() <= tol * (1.0 + dvp.abs()),
        "{dvp} vs {dvs}"
    );
    prop_assert!(
        (pl.kinetic_energy(&s) - sp.kinetic_energy(&s)).abs()
            <= tol * (1.0 + pl.kinetic_energy(&s))
    );
    prop_assert_eq!(pl.base_translational(), sp.base_translational());
    close(
        "compliance",
        &pl.base_compliance(),
        &sp.base_compliance(),
        tol,
    )?;
    let tau = SVector::<f64, N>::from_fn(|i, _| raw[i] * 3.0 - 1.0);
    let fd = SVector::<f64, P>::from_fn(|i, _| raw[N + i] * 20.0);
    let (ap, asp) = (
        pl.forward_dynamics(&s, &tau, &fd),
        sp.forward_dynamics(&s, &tau, &fd),
    );
    close("qdd", &ap.qdd, &asp.qdd, 1e-10)?;
    close("xbdd", &ap.xbdd, &asp.xbdd, 1e-10)?;
    Ok(())
}

/// ABA against CRBA + solve, and RNEA inverting ABA.
fn aba_crba_rnea<const N: usize, const P: usize>(
    seed: u64,
    raw: &[f64],
) -> Result<(), TestCaseError> {
    let m = random_model::<N, P>(seed, true, true);
    let s: State<N, P> = state_from(raw);
    let tau = SVector::<f64, N>::from_fn(|i, _| raw[i] * 3.0 - 1.0);
    let fd = SVector::<f64, P>::from_fn(|i, _| raw[N + i] * 20.0);
    let aba = m.forward_dynamics(&s, &tau, &fd);
    let crba = m.forward_dynamics_blocks(&s, &tau, &fd);
    close("ABA vs CRBA qdd", &aba.qdd, &crba.qdd, 1e-10)?;
    close("ABA vs CRBA xbdd", &aba.xbdd, &crba.xbdd, 1e-10)?;
    let (tau_back, fd_back) = m.inverse_dynamics(&s, &aba);
    close("RNEA tau", &tau_back, &tau, 1e-10)?;
    close("RNEA f_d", &fd_back, &fd, 1e-10)?;
    // And M Ẍ + bias from the split terms reproduces the inputs.
    let b = m.bias(&s);
    let (la, lb) = m.mass_blocks(&s.q, &s.xb).mul(&aba.qdd, &aba.xbdd);
    // Relative to the sizes of the terms that cancel.
    // Relative to the sizes of the terms that cancel, |M| |a| + |bias| + |input|.
    let acc = DVector::from_iterator(N + P, aba.qdd.iter().chain(aba.xbdd.iter()).copied());
    let products = full_mass(&m, &s).abs() * acc.abs();
    let scale = 1.0 + products.amax() + b.arm.total().amax() + b.base.total().amax() + fd.amax();
    let res = (la + b.arm.total() - tau)
        .amax()
        .max((lb + b.base.total() - fd).amax());
    prop_assert!(
        res < 1e-12 * scale,
        "M a + bias − input = {res} at scale {scale}"
    );
    // terms() equals mass_blocks() and bias() combined.
    let t = m.terms(&s);
    close("terms arm", &t.arm, &b.arm.total(), 1e-12)?;
    close("terms base", &t.base.total(), &b.base.total(), 1e-12)?;
    // Zero accelerations: RNEA gives the bias itself.
    let zero = Accelerations {
        qdd: SVector::zeros(),
        xbdd: SVector::zeros(),
    };
    let (ta, tb) = m.inverse_dynamics(&s, &zero);
    close("RNEA(0) arm", &ta, &b.arm.total(), 1e-12)?;
    close("RNEA(0) base", &tb, &b.base.total(), 1e-12)?;
    Ok(())
}

/// M symmetric positive definite; Euler–Lagrange velocity terms from finite differences of
/// M; gravity plus spring against the gradient of the potential; Ṁ − 2C skew-symmetric;
/// kinetic energy against finite differences of the tip and body motion is covered by the
/// planar equivalence. Friction off (it is not a Lagrangian term).
fn identities<const N: usize, const P: usize>(seed: u64, raw: &[f64]) -> Result<(), TestCaseError> {
    const FD: f64 = 1e-6;
    let m = random_model::<N, P>(seed, true, false);
    let s: State<N, P> = state_from(raw);
    let d = N + P;
    let full = full_mass(&m, &s);
    prop_assert!((&full - full.transpose()).amax() < 1e-12 * full.amax());
    let eig = full.clone().symmetric_eigenvalues();
    prop_assert!(eig.min() > 0.0, "eigenvalues {eig}");

    let (x, v) = flat(&s);
    let vv = DVector::from_column_slice(&v);
    let shifted = |t: f64, dir: &[f64]| -> State<N, P> {
        let y: Vec<f64> = x.iter().zip(dir).map(|(a, b)| a + t * b).collect();
        unflat(&y, &v)
    };
    let mdot = (full_mass(&m, &shifted(FD, &v)) - full_mass(&m, &shifted(-FD, &v))) / (2.0 * FD);
    let mut c_fd = &mdot * &vv;
    let mut grad_v = DVector::zeros(d);
    for k in 0..d {
        let mut dir = vec![0.0; d];
        dir[k] = 1.0;
        let (plus, minus) = (shifted(FD, &dir), shifted(-FD, &dir));
        let dm = (full_mass(&m, &plus) - full_mass(&m, &minus)) / (2.0 * FD);
        c_fd[k] -= 0.5 * vv.dot(&(&dm * &vv));
        grad_v[k] = (m.potential_energy(&plus.q, &plus.xb)
            - m.potential_energy(&minus.q, &minus.xb))
            / (2.0 * FD);
    }
    let c_model = DVector::from_vec(velocity_terms(&m, &s));
    let scale = 1.0 + c_fd.amax();
    prop_assert!(
        (&c_model - &c_fd).amax() < 1e-5 * scale,
        "c {c_model} vs {c_fd}"
    );
    let b = m.bias(&s);
    let g_model = DVector::from_iterator(
        d,
        b.arm
            .gravity
            .iter()
            .copied()
            .chain((b.base.gravity + b.base.stiffness).iter().copied()),
    );
    prop_assert!(
        (&g_model - &grad_v).amax() < 1e-5 * (1.0 + grad_v.amax()),
        "g {g_model} vs {grad_v}"
    );
    // The base-at-rest part V(q, q̇) is the velocity term of the state with ẋ_b = 0.
    let rest = State {
        xbd: SVector::zeros(),
        ..s
    };
    let v_rest = velocity_terms(&m, &rest);
    for i in 0..N {
        prop_assert!((b.arm.coriolis[i] - v_rest[i]).abs() < 1e-12 * scale);
    }
    let mut c_mat = DMatrix::zeros(d, d);
    for j in 0..d {
        let mut plus = v.clone();
        let mut minus: Vec<f64> = v.iter().map(|a| -a).collect();
        plus[j] += 1.0;
        minus[j] += 1.0;
        let cp = velocity_terms(&m, &unflat::<N, P>(&x, &plus));
        let cm = velocity_terms(&m, &unflat::<N, P>(&x, &minus));
        for k in 0..d {
            c_mat[(k, j)] = 0.25 * (cp[k] - cm[k]);
        }
    }
    prop_assert!((&c_mat * &vv - &c_model).amax() < 1e-9 * scale);
    let skew = &mdot - 2.0 * &c_mat;
    prop_assert!((&skew + skew.transpose()).amax() < 1e-5 * (1.0 + mdot.amax()));
    // The tip velocity against the finite-difference tip motion.
    let tip = m.tip(&s);
    let vt = (m.tip(&shifted(FD, &v)).pose.translation.vector
        - m.tip(&shifted(-FD, &v)).pose.translation.vector)
        / (2.0 * FD);
    prop_assert!((tip.velocity - vt).amax() < 1e-6 * (1.0 + vt.amax()));
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn planar_is_a_special_case_3_1(seed in any::<u64>(), raw in states(8), eq in any::<bool>()) {
        planar_equals_spatial::<3, 1>(seed, &raw, false, eq)?;
        planar_equals_spatial::<3, 1>(seed, &raw, true, eq)?;
    }
    #[test]
    fn planar_is_a_special_case_2_2(seed in any::<u64>(), raw in states(8), eq in any::<bool>()) {
        planar_equals_spatial::<2, 2>(seed, &raw, false, eq)?;
        planar_equals_spatial::<2, 2>(seed, &raw, true, eq)?;
    }
    #[test]
    fn planar_is_a_special_case_5_3(seed in any::<u64>(), raw in states(16), eq in any::<bool>()) {
        planar_equals_spatial::<5, 3>(seed, &raw, true, eq)?;
    }
    #[test]
    fn aba_equals_crba_and_rnea_inverts_it_6_6(seed in any::<u64>(), raw in states(24)) {
        aba_crba_rnea::<6, 6>(seed, &raw)?;
    }
    #[test]
    fn aba_equals_crba_and_rnea_inverts_it_2_3(seed in any::<u64>(), raw in states(10)) {
        aba_crba_rnea::<2, 3>(seed, &raw)?;
    }
    #[test]
    fn lagrangian_identities_4_6(seed in any::<u64>(), raw in states(20)) {
        identities::<4, 6>(seed, &raw)?;
    }
    #[test]
    fn lagrangian_identities_3_2(seed in any::<u64>(), raw in states(10)) {
        identities::<3, 2>(seed, &raw)?;
    }
}

fn drift<const N: usize, const P: usize>(
    m: &SpatialArmOnBase<N, P>,
    s0: State<N, P>,
    h: f64,
) -> f64 {
    let e0 = m.total_energy(&s0);
    let mut worst: f64 = 0.0;
    let sys = DrivenPlant::unexcited(m, SVector::zeros());
    integrate(&sys, 0.0, s0, 2.0, h, |_t, s: &State<N, P>| {
        worst = worst.max((m.total_energy(s) - e0).abs());
        Flow::Continue
    })
    .unwrap();
    worst
}

#[test]
fn undamped_spatial_chain_conserves_energy_to_fourth_order() {
    let m = random_model::<4, 6>(7, false, false);
    let s0 = State {
        q: SVector::from_column_slice(&[0.4, -0.7, 0.05, 1.1]),
        xb: SVector::from_column_slice(&[0.01, -0.02, 0.03, 0.02, -0.01, 0.05]),
        qd: SVector::from_column_slice(&[1.0, -1.5, 0.3, 2.0]),
        xbd: SVector::from_column_slice(&[0.1, 0.0, -0.1, 0.2, 0.1, -0.3]),
    };
    let hs = [2e-3, 1e-3, 5e-4];
    let d: Vec<f64> = hs.iter().map(|&h| drift(&m, s0, h)).collect();
    let order = log_log_slope(&hs, &d);
    println!(
        "energy {} J, drift {d:?}, fitted order {order:.3}",
        m.total_energy(&s0)
    );
    // Halving h must cut the drift by about 2⁴ = 16 (or more, see tests/suite/model/energy.rs).
    assert!(
        (3.7..5.3).contains(&order),
        "fitted energy-drift order {order}"
    );
    assert!(d[2] < 1e-6 * m.total_energy(&s0).abs(), "drift {d:?}");
}

#[test]
fn invalid_models_are_rejected_with_the_joint_or_body_named() {
    let good = random_model::<2, 2>(3, true, true);
    let (arm, base) = (*good.arm(), *good.base());
    let g = Vector3::new(0.0, 0.0, -9.81);
    let mut bad = arm;
    bad.links[1].joint.axis = Vector3::zeros();
    assert_eq!(
        SpatialArmOnBase::new(bad, base, g).unwrap_err(),
        SpatialError::ZeroAxis {
            joint: basedamp::model::spatial::JointId::Arm(1)
        }
    );
    let mut bad = arm;
    bad.links[0].body.mass = -1.0;
    assert!(matches!(
        SpatialArmOnBase::new(bad, base, g).unwrap_err(),
        SpatialError::Model(basedamp::model::ModelError::NotPositive { index: 0, .. })
    ));
    let mut bad = arm;
    bad.links[1].body.inertia = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 3.0));
    assert!(matches!(
        SpatialArmOnBase::new(bad, base, g).unwrap_err(),
        SpatialError::InertiaNotPhysical {
            body: basedamp::model::spatial::BodyId::Link(1),
            ..
        }
    ));
    let mut bad = arm;
    bad.links[1].body.inertia[(0, 1)] = 0.5;
    assert!(matches!(
        SpatialArmOnBase::new(bad, base, g).unwrap_err(),
        SpatialError::InertiaNotSymmetric { .. }
    ));
    let mut bad_base = base;
    bad_base.stiffness[(0, 0)] = -1.0;
    assert!(matches!(
        SpatialArmOnBase::new(arm, bad_base, g).unwrap_err(),
        SpatialError::Model(basedamp::model::ModelError::NotPositiveDefinite { .. })
    ));
    let mut bad_base = base;
    bad_base.joints[1].placement.translation.vector.x = f64::NAN;
    assert!(matches!(
        SpatialArmOnBase::new(arm, bad_base, g).unwrap_err(),
        SpatialError::Model(basedamp::model::ModelError::NotFinite { index: 1, .. })
    ));
    assert!(SpatialArmOnBase::new(arm, base, Vector3::new(0.0, f64::INFINITY, 0.0)).is_err());
    // A point mass on its own revolute axis at the end of the chain moves nothing.
    let mut bad = arm;
    bad.links[1].body = RigidBody::point_mass(1.0, Vector3::zeros());
    bad.links[1].joint = Joint::revolute(Isometry3::identity(), Vector3::z());
    assert_eq!(
        SpatialArmOnBase::new(bad, base, g).unwrap_err(),
        SpatialError::SingularMassMatrix
    );
    // A non-finite state gives NaN accelerations, not a panic.
    let mut s = State::<2, 2>::zeros();
    s.q[0] = f64::NAN;
    let a = good.forward_dynamics(&s, &SVector::zeros(), &SVector::zeros());
    assert!(a.qdd.iter().all(|v| v.is_nan()));
}

fn planar_aba_equals_blocks<const N: usize, const P: usize>(
    raw: &[f64],
    seed: u64,
    friction: bool,
) -> Result<(), TestCaseError> {
    let mixed = mixed_model::<N, P>();
    let mut links = *mixed.links();
    if friction {
        let mut r = Stream(seed);
        for l in links.iter_mut() {
            *l = l.with_friction(r.range(0.0, 1.0), r.range(0.0, 1.0), r.range(1.0, 30.0));
        }
    }
    let m = PlanarArmOnBase::new(links, *mixed.base(), mixed.gravity())
        .unwrap()
        .with_origin(BaseOrigin::StaticEquilibrium {
            q: SVector::repeat(0.3),
        })
        .unwrap();
    let s: State<N, P> = state_from(raw);
    let tau = SVector::<f64, N>::from_fn(|i, _| raw[i] * 3.0 - 1.0);
    let fd = SVector::<f64, P>::from_fn(|i, _| raw[N + i] * 20.0);
    let aba = m.forward_dynamics(&s, &tau, &fd);
    let blocks = m.forward_dynamics_blocks(&s, &tau, &fd);
    close("planar ABA qdd", &aba.qdd, &blocks.qdd, 1e-10)?;
    close("planar ABA xbdd", &aba.xbdd, &blocks.xbdd, 1e-10)?;
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn planar_aba_equals_block_elimination(raw in states(40), seed in any::<u64>(), friction in any::<bool>()) {
        planar_aba_equals_blocks::<1, 1>(&raw, seed, friction)?;
        planar_aba_equals_blocks::<2, 1>(&raw, seed, friction)?;
        planar_aba_equals_blocks::<3, 2>(&raw, seed, friction)?;
        planar_aba_equals_blocks::<6, 3>(&raw, seed, friction)?;
        planar_aba_equals_blocks::<16, 1>(&raw, seed, friction)?;
    }
}

#[test]
fn planar_aba_gives_nan_at_a_non_finite_state() {
    let m = mixed_model::<3, 2>();
    let mut s = State::<3, 2>::zeros();
    s.qd[1] = f64::INFINITY;
    let a = m.forward_dynamics(&s, &SVector::zeros(), &SVector::zeros());
    assert!(
        a.qdd.iter().chain(a.xbdd.iter()).all(|v| v.is_nan()),
        "{a:?}"
    );
}
