//! The chain description (joints, bodies, friction, the base) and its validation.

use super::SpatialError;
use super::algebra::{M3, V3, rotate_inertia};
use crate::model::ModelError;
use crate::model::validate::{finite, non_negative, positive};
use nalgebra::{Isometry3, Matrix3, Vector3};

/// How a joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis (rad).
    Revolute,
    /// Translation along the axis (m).
    Prismatic,
}

/// One joint: a fixed placement from the frame before it, then motion about or along an
/// axis of the placed frame.
///
/// The frame after the joint is `before · placement · motion(q)`, with `motion` a rotation
/// by `q` about `axis` or a translation by `q · axis`; at `q = 0` it is `before · placement`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Joint {
    /// The joint frame at zero in the frame before it (the parent body's frame).
    pub placement: Isometry3<f64>,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// The axis in the joint frame; any non-zero length (normalized at construction).
    pub axis: Vector3<f64>,
}

impl Joint {
    /// A revolute joint about `axis` of the frame `placement`.
    pub fn revolute(placement: Isometry3<f64>, axis: Vector3<f64>) -> Self {
        Self {
            placement,
            kind: JointKind::Revolute,
            axis,
        }
    }

    /// A prismatic joint along `axis` of the frame `placement`.
    pub fn prismatic(placement: Isometry3<f64>, axis: Vector3<f64>) -> Self {
        Self {
            placement,
            kind: JointKind::Prismatic,
            axis,
        }
    }
}

/// The inertia of a rigid body in its own frame (the frame after its joint).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBody {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in body-frame axes (kg m²): symmetric,
    /// positive semidefinite, each principal moment at most the sum of the other two.
    pub inertia: Matrix3<f64>,
}

impl RigidBody {
    /// No body at all (mass zero): allowed only for the arm's root.
    pub const NONE: RigidBody = RigidBody {
        mass: 0.0,
        com: Vector3::new(0.0, 0.0, 0.0),
        inertia: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// A point mass at `com`.
    pub fn point_mass(mass: f64, com: Vector3<f64>) -> Self {
        Self {
            mass,
            com,
            inertia: Matrix3::zeros(),
        }
    }

    /// This body and `other`, rigidly joined; `other` is given in a frame whose pose in
    /// this body's frame is `pose`. A fixed joint between two links merges them this way.
    pub fn merged(&self, other: &RigidBody, pose: &Isometry3<f64>) -> RigidBody {
        let m = self.mass + other.mass;
        if m == 0.0 {
            return RigidBody::NONE;
        }
        let rot = pose.rotation.to_rotation_matrix().into_inner();
        let c2 = pose * nalgebra::Point3::from(other.com);
        let c = (self.com * self.mass + c2.coords * other.mass) / m;
        // Parallel-axis shift of each body's inertia to the joint centre of mass.
        let shift = |mass: f64, d: V3| -> M3 {
            (M3::identity() * d.norm_squared() - d * d.transpose()) * mass
        };
        let inertia = self.inertia
            + shift(self.mass, self.com - c)
            + rotate_inertia(&rot, &other.inertia)
            + shift(other.mass, c2.coords - c);
        RigidBody {
            mass: m,
            com: c,
            inertia,
        }
    }
}

/// Joint friction, as the planar [`Link`](crate::model::Link)'s (eq. 2):
/// `F_v q̇ + coulomb · tanh(sharpness · q̇)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointFriction {
    /// Viscous coefficient `F_v` (N m s/rad or N s/m).
    pub viscous: f64,
    /// Dynamic (Coulomb-like) friction level (N m or N).
    pub coulomb: f64,
    /// Sharpness of the smooth dynamic friction (s/rad or s/m).
    pub sharpness: f64,
}

impl JointFriction {
    /// No friction (sharpness 100, unused).
    pub const NONE: JointFriction = JointFriction {
        viscous: 0.0,
        coulomb: 0.0,
        sharpness: 100.0,
    };

    #[inline]
    pub(crate) fn force(&self, rate: f64) -> f64 {
        let coulomb = if self.coulomb == 0.0 {
            0.0
        } else {
            self.coulomb * (self.sharpness * rate).tanh()
        };
        self.viscous * rate + coulomb
    }
}

impl Default for JointFriction {
    fn default() -> Self {
        Self::NONE
    }
}

/// One link of the arm: its joint, its body, the joint's friction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialLink {
    /// The joint that drives the link, placed in the previous link's frame (the first
    /// link's in the arm's root frame).
    pub joint: Joint,
    /// The link's inertia in the frame after its joint.
    pub body: RigidBody,
    /// The joint's friction.
    pub friction: JointFriction,
}

/// A serial arm of `N` joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialArm<const N: usize> {
    /// The links from the root outwards.
    pub links: [SpatialLink; N],
    /// Mass rigidly fixed to the arm's root frame (a URDF's base link); it rides on the base
    /// body. [`RigidBody::NONE`] for none.
    pub root: RigidBody,
    /// The tip frame in the last link's frame.
    pub tip: Isometry3<f64>,
}

impl<const N: usize> SpatialArm<N> {
    /// An arm of these links, with no root mass and the tip at the last joint's frame.
    pub fn new(links: [SpatialLink; N]) -> Self {
        Self {
            links,
            root: RigidBody::NONE,
            tip: Isometry3::identity(),
        }
    }
}

/// The oscillatory base of eq. (1): `P` DOF in a chain, the last carrying the base body, on
/// springs `K_b` and dampers `C_b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialBase<const P: usize> {
    /// The base DOF in chain order, each placed in the frame of the one before (the first in
    /// the world frame).
    pub joints: [Joint; P],
    /// The base body, in the frame after the last base DOF.
    pub body: RigidBody,
    /// Stiffness `K_b` (symmetric positive definite).
    pub stiffness: nalgebra::SMatrix<f64, P, P>,
    /// Damping `C_b` (symmetric positive semidefinite).
    pub damping: nalgebra::SMatrix<f64, P, P>,
    /// The arm's root frame in the frame after the last base DOF.
    pub mount: Isometry3<f64>,
}

impl SpatialBase<6> {
    /// A deck (a ship's, a platform's) with 6 DOF: translations along x, y, z, then
    /// rotations about x, y, z, each in the frame of the one before and all at the origin at
    /// zero; the body rides on the last. The arm's root sits at `mount` on it.
    pub fn six_dof(
        body: RigidBody,
        stiffness: nalgebra::SMatrix<f64, 6, 6>,
        damping: nalgebra::SMatrix<f64, 6, 6>,
        mount: Isometry3<f64>,
    ) -> Self {
        let id = Isometry3::identity();
        let joints = std::array::from_fn(|j| {
            let axis = Vector3::ith(j % 3, 1.0);
            if j < 3 {
                Joint::prismatic(id, axis)
            } else {
                Joint::revolute(id, axis)
            }
        });
        Self {
            joints,
            body,
            stiffness,
            damping,
            mount,
        }
    }
}

/// Which joint an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointId {
    /// Base DOF `j` (0-based).
    Base(usize),
    /// Arm joint `i` (0-based).
    Arm(usize),
}

/// Which body an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyId {
    /// The base body.
    Base,
    /// The mass fixed to the arm's root.
    ArmRoot,
    /// Arm link `i` (0-based).
    Link(usize),
}

impl std::fmt::Display for JointId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            JointId::Base(j) => write!(f, "base DOF {j}"),
            JointId::Arm(i) => write!(f, "arm joint {i}"),
        }
    }
}

impl std::fmt::Display for BodyId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BodyId::Base => write!(f, "base body"),
            BodyId::ArmRoot => write!(f, "arm root body"),
            BodyId::Link(i) => write!(f, "arm link {i}"),
        }
    }
}

fn index_of(id: JointId) -> usize {
    match id {
        JointId::Base(j) | JointId::Arm(j) => j,
    }
}

pub(crate) fn check_pose(
    what: &'static str,
    index: usize,
    pose: &Isometry3<f64>,
) -> Result<(), ModelError> {
    let q = pose.rotation.coords;
    for v in pose.translation.vector.iter().chain(q.iter()) {
        finite(what, index, *v)?;
    }
    Ok(())
}

/// Check a joint and return its unit axis.
pub(crate) fn check_joint(id: JointId, joint: &Joint) -> Result<V3, SpatialError> {
    let (placement, axis) = match id {
        JointId::Base(_) => ("base joint placement", "base joint axis"),
        JointId::Arm(_) => ("arm joint placement", "arm joint axis"),
    };
    check_pose(placement, index_of(id), &joint.placement)?;
    for v in joint.axis.iter() {
        finite(axis, index_of(id), *v)?;
    }
    let norm = joint.axis.norm();
    if norm == 0.0 {
        return Err(SpatialError::ZeroAxis { joint: id });
    }
    Ok(joint.axis / norm)
}

/// Check a body: mass positive (non-negative if `may_be_empty`), finite centre of mass, and
/// a physical inertia tensor.
pub(crate) fn check_body(
    id: BodyId,
    body: &RigidBody,
    may_be_empty: bool,
) -> Result<(), SpatialError> {
    let (mass, com, inertia, index) = match id {
        BodyId::Base => (
            "base body mass",
            "base body centre of mass",
            "base body inertia",
            0,
        ),
        BodyId::ArmRoot => (
            "arm root mass",
            "arm root centre of mass",
            "arm root inertia",
            0,
        ),
        BodyId::Link(i) => (
            "arm link mass",
            "arm link centre of mass",
            "arm link inertia",
            i,
        ),
    };
    if may_be_empty {
        non_negative(mass, index, body.mass)?;
    } else {
        positive(mass, index, body.mass)?;
    }
    for v in body.com.iter() {
        finite(com, index, *v)?;
    }
    for (k, v) in body.inertia.iter().enumerate() {
        finite(inertia, k, *v)?;
    }
    let i = &body.inertia;
    let scale = i.amax().max(f64::MIN_POSITIVE);
    let asymmetry = (i - i.transpose()).amax();
    if asymmetry > 1e-12 * scale {
        return Err(SpatialError::InertiaNotSymmetric {
            body: id,
            asymmetry,
        });
    }
    let eig = i.symmetric_eigenvalues();
    let tol = 1e-12 * scale;
    let min = eig.min();
    if min < -tol {
        return Err(SpatialError::InertiaNotPositive {
            body: id,
            min_eigenvalue: min,
        });
    }
    // Principal moments of a real mass distribution obey the triangle inequality.
    let excess = (0..3)
        .map(|k| eig[k] - eig[(k + 1) % 3] - eig[(k + 2) % 3])
        .fold(f64::NEG_INFINITY, f64::max);
    if excess > tol {
        return Err(SpatialError::InertiaNotPhysical { body: id, excess });
    }
    Ok(())
}

pub(crate) fn check_friction(index: usize, f: &JointFriction) -> Result<(), ModelError> {
    non_negative("joint viscous friction", index, f.viscous)?;
    non_negative("joint dynamic friction", index, f.coulomb)?;
    positive("joint friction sharpness", index, f.sharpness)?;
    Ok(())
}
