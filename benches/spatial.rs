//! Spatial dynamics: forward dynamics against N (8, 16, 32) for the planar chain (P = 1,
//! articulated-body and block elimination) and the spatial chain on a 6-DOF deck; and the
//! issue's benchmark system, a UR5 on a 6-DOF deck (mass blocks + bias, forward and inverse
//! dynamics), over 100 random states cycled call by call.
//!
//! The UR5 comes from `$BASEDAMP_URDF_DIR/ur5_robot.urdf`; without that variable a built-in
//! UR5-class chain of the same structure (6 revolute joints, axes z y y y z y, similar
//! masses) stands in, and the bench says so.

mod support;

use basedamp::control::{CompositeController, Pd, Stabilizer};
use basedamp::model::spatial::{
    Joint, JointFriction, RigidBody, SpatialArm, SpatialArmOnBase, SpatialBase, SpatialLink,
};
use basedamp::model::{Accelerations, BaseManipulator, State};
use basedamp::reference::Reference;
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Isometry3, Matrix3, SMatrix, SVector, Translation3, UnitQuaternion, Vector3};
use std::hint::black_box;

/// The deck: 500 kg, centre of mass (0.1, −0.2, −0.3) m, inertia
/// diag(100, 150, 200) kg m², the arm at (0.3, 0.1, 0.05) m turned 30° about z.
fn deck() -> SpatialBase<6> {
    let k = SMatrix::<f64, 6, 6>::from_diagonal(&SVector::from_column_slice(&[
        2e5, 2e5, 5e5, 8e5, 8e5, 3e5,
    ]));
    SpatialBase::six_dof(
        RigidBody {
            mass: 500.0,
            com: Vector3::new(0.1, -0.2, -0.3),
            inertia: Matrix3::from_diagonal(&Vector3::new(100.0, 150.0, 200.0)),
        },
        k,
        k * 1e-3,
        Isometry3::from_parts(
            Translation3::new(0.3, 0.1, 0.05),
            UnitQuaternion::from_euler_angles(0.0, 0.0, 30f64.to_radians()),
        ),
    )
}

fn rod(mass: f64, length: f64, axis: usize) -> RigidBody {
    let mut com = Vector3::zeros();
    com[axis] = 0.5 * length;
    let t = mass * length * length / 12.0;
    let mut d = Vector3::repeat(t + 1e-3 * mass);
    d[axis] = 1e-3 * mass;
    RigidBody {
        mass,
        com,
        inertia: Matrix3::from_diagonal(&d),
    }
}

/// A UR5-class arm of our own numbers (not the UR5 file): the same joint structure.
fn builtin_ur5_class() -> SpatialArm<6> {
    let (y, z) = (Vector3::<f64>::y(), Vector3::<f64>::z());
    let at = |px: f64, py: f64, pz: f64| Isometry3::translation(px, py, pz);
    let placements = [
        (at(0.0, 0.0, 0.09), z, rod(3.7, 0.1, 2)),
        (at(0.0, 0.14, 0.0), y, rod(8.4, 0.43, 2)),
        (at(0.0, -0.12, 0.43), y, rod(2.3, 0.39, 2)),
        (at(0.0, 0.0, 0.39), y, rod(1.2, 0.1, 1)),
        (at(0.0, 0.09, 0.0), z, rod(1.2, 0.1, 2)),
        (at(0.0, 0.0, 0.09), y, rod(0.19, 0.08, 1)),
    ];
    let mut arm = SpatialArm::new(std::array::from_fn(|i| {
        let (p, a, body) = placements[i];
        SpatialLink {
            joint: Joint::revolute(p, a),
            body,
            friction: JointFriction::NONE,
        }
    }));
    arm.root = RigidBody {
        mass: 4.0,
        com: Vector3::zeros(),
        inertia: Matrix3::from_diagonal(&Vector3::new(0.0044, 0.0044, 0.0072)),
    };
    arm
}

fn ur5() -> (SpatialArm<6>, &'static str) {
    match std::env::var("BASEDAMP_URDF_DIR") {
        Ok(dir) => {
            let path = std::path::Path::new(&dir).join("ur5_robot.urdf");
            let arm = basedamp::model::spatial::urdf::read_arm(&path, "ee_link")
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            (arm, "ur5_urdf")
        }
        Err(_) => {
            println!("BASEDAMP_URDF_DIR unset: the UR5 rows use a built-in UR5-class chain");
            (builtin_ur5_class(), "ur5_class_builtin")
        }
    }
}

/// A spatial chain of `N` revolute joints cycling through the z, y, x axes.
fn spatial_chain<const N: usize>() -> SpatialArmOnBase<N, 6> {
    let links = std::array::from_fn(|i| {
        let axis = Vector3::ith([2, 1, 0][i % 3], 1.0);
        SpatialLink {
            joint: Joint::revolute(
                Isometry3::from_parts(
                    Translation3::new(0.1, 0.0, 0.05),
                    UnitQuaternion::from_euler_angles(0.1, 0.0, 0.2),
                ),
                axis,
            ),
            body: rod(1.0, 0.2, 0),
            friction: JointFriction::NONE,
        }
    });
    SpatialArmOnBase::new(
        SpatialArm::new(links),
        deck(),
        Vector3::new(0.0, 0.0, -9.81),
    )
    .unwrap()
}

/// 100 random states (a fixed-seed LCG), as the Pinocchio figures were measured on.
fn states<const N: usize, const P: usize>() -> Vec<State<N, P>> {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    (0..100)
        .map(|_| State {
            q: SVector::from_fn(|_, _| 3.0 * next()),
            xb: SVector::from_fn(|_, _| 0.1 * next()),
            qd: SVector::from_fn(|_, _| next()),
            xbd: SVector::from_fn(|_, _| 0.3 * next()),
        })
        .collect()
}

/// Time `f` per call, cycling through the states.
fn per_call<T, S, F: Fn(&S) -> T>(c: &mut Criterion, group: &str, id: &str, xs: &[S], f: F) {
    let mut i = 0;
    c.bench_function(&format!("{group}/{id}"), |b| {
        b.iter(|| {
            i = (i + 1) % xs.len();
            f(black_box(&xs[i]))
        })
    });
}

fn scaling<const N: usize>(c: &mut Criterion) {
    let planar = support::chain::<N, 1>();
    let sp = states::<N, 1>();
    let tau = SVector::<f64, N>::repeat(0.1);
    let f1 = SVector::<f64, 1>::zeros();
    per_call(c, "fd_planar_aba", &N.to_string(), &sp, |s| {
        planar.forward_dynamics(s, &tau, &f1)
    });
    per_call(c, "fd_planar_blocks", &N.to_string(), &sp, |s| {
        planar.forward_dynamics_blocks(s, &tau, &f1)
    });
    let spatial = spatial_chain::<N>();
    let ss = states::<N, 6>();
    let f6 = SVector::<f64, 6>::zeros();
    per_call(c, "fd_spatial_aba", &N.to_string(), &ss, |s| {
        spatial.forward_dynamics(s, &tau, &f6)
    });
}

fn bench_scaling(c: &mut Criterion) {
    scaling::<8>(c);
    scaling::<16>(c);
    scaling::<32>(c);
}

fn bench_ur5(c: &mut Criterion) {
    let (arm, label) = ur5();
    let m = SpatialArmOnBase::new(arm, deck(), Vector3::new(0.0, 0.0, -9.81)).unwrap();
    let xs = states::<6, 6>();
    let tau = SVector::<f64, 6>::repeat(1.0);
    let fd = SVector::<f64, 6>::repeat(10.0);
    let acc = Accelerations {
        qdd: SVector::<f64, 6>::repeat(0.5),
        xbdd: SVector::<f64, 6>::repeat(0.05),
    };
    per_call(c, label, "mass_blocks", &xs, |s| m.mass_blocks(&s.q, &s.xb));
    per_call(c, label, "terms", &xs, |s| m.terms(s));
    per_call(c, label, "bias_split", &xs, |s| m.bias(s));
    per_call(c, label, "forward_dynamics_aba", &xs, |s| {
        m.forward_dynamics(s, &tau, &fd)
    });
    per_call(c, label, "forward_dynamics_blocks", &xs, |s| {
        m.forward_dynamics_blocks(s, &tau, &fd)
    });
    per_call(c, label, "inverse_dynamics", &xs, |s| {
        m.inverse_dynamics(s, &acc)
    });
    // The paper's composite controller on the 12-DOF system: PD slow part, the damping
    // stabilizer on all six deck DOF.
    let ctrl = CompositeController::new(
        &m,
        Pd::from_poles(6.0, 1.0),
        Stabilizer::damping(0.3).unwrap(),
    );
    let r = Reference::hold(SVector::<f64, 6>::repeat(0.3));
    per_call(c, label, "composite_step", &xs, |s| ctrl.step(s, &r));
}

criterion_group!(benches, bench_scaling, bench_ur5);
criterion_main!(benches);
