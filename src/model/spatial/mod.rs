//! A spatial serial arm of `N` revolute or prismatic joints on a base of `P` spring–damper
//! DOF, with the dynamics of eq. (4) in 6-D spatial algebra.
//!
//! The `P` base DOF and the `N` arm joints form one chain of `N + P` joints: base DOF
//! `0..P` (massless, except that the last carries the base body), then the arm, mounted on
//! the base body at a fixed transform. The mass blocks come from the composite-rigid-body
//! algorithm (`crba`), the bias from recursive Newton–Euler (`rnea`, its parts as
//! [`PlanarArmOnBase`](crate::model::PlanarArmOnBase) splits them), and forward dynamics
//! from the articulated-body algorithm (`aba`) in `O(N + P)`. All of it runs on stack
//! arrays in world coordinates and allocates nothing.

mod aba;
mod algebra;
mod chain;
mod crba;
mod mount;
mod rnea;
#[cfg(feature = "urdf")]
pub mod urdf;

pub use mount::MountWrench;

pub use chain::{
    BodyId, Joint, JointFriction, JointId, JointKind, RigidBody, SpatialArm, SpatialBase,
    SpatialLink,
};

use super::spring::{BaseOrigin, SpringBase};
use super::validate::finite;
use super::{
    Accelerations, ArmBias, BaseManipulator, Bias, MassBlocks, State, Terms, TipFrame,
    TipFrameKinematics, TipJacobians,
};
use crate::model::ModelError;
use algebra::{Inertia, M3, V3, V6, join, rotate_inertia, skew};
use nalgebra::{Isometry3, Rotation3, SMatrix, SVector, Translation3, UnitQuaternion, Vector3};
use std::fmt;
use std::ops::{Index, IndexMut};

/// An invalid spatial model.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum SpatialError {
    /// A scalar or matrix parameter is invalid; `what` and `index` name it (the link or DOF
    /// index for per-joint values).
    Model(ModelError),
    /// A joint axis has zero length.
    ZeroAxis {
        /// The joint.
        joint: JointId,
    },
    /// An inertia tensor is not symmetric.
    InertiaNotSymmetric {
        /// The body.
        body: BodyId,
        /// The largest |I_ij − I_ji|.
        asymmetry: f64,
    },
    /// An inertia tensor has a negative principal moment.
    InertiaNotPositive {
        /// The body.
        body: BodyId,
        /// Its smallest principal moment.
        min_eigenvalue: f64,
    },
    /// An inertia tensor no mass distribution has: a principal moment exceeds the sum of the
    /// other two.
    InertiaNotPhysical {
        /// The body.
        body: BodyId,
        /// By how much (kg m²).
        excess: f64,
    },
    /// The mass matrix at the zero posture is not positive definite: some joint moves no
    /// mass (e.g. a revolute axis through a point mass at the end of the chain).
    SingularMassMatrix,
}

impl From<ModelError> for SpatialError {
    fn from(e: ModelError) -> Self {
        SpatialError::Model(e)
    }
}

impl fmt::Display for SpatialError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Model(e) => write!(f, "{e}"),
            Self::ZeroAxis { joint } => write!(f, "{joint} has a zero-length axis"),
            Self::InertiaNotSymmetric { body, asymmetry } => {
                write!(f, "{body}: inertia tensor not symmetric ({asymmetry:e})")
            }
            Self::InertiaNotPositive {
                body,
                min_eigenvalue,
            } => write!(
                f,
                "{body}: inertia tensor has a negative principal moment {min_eigenvalue:e}"
            ),
            Self::InertiaNotPhysical { body, excess } => write!(
                f,
                "{body}: a principal moment exceeds the sum of the other two by {excess:e}"
            ),
            Self::SingularMassMatrix => {
                write!(
                    f,
                    "the mass matrix at the zero posture is not positive definite"
                )
            }
        }
    }
}

impl std::error::Error for SpatialError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Model(e) => e.source(),
            _ => None,
        }
    }
}

/// Per-joint values of the whole chain: base DOF `0..P`, then arm joints `P..P+N`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Split<T, const N: usize, const P: usize> {
    pub base: [T; P],
    pub arm: [T; N],
}

impl<T: Copy, const N: usize, const P: usize> Split<T, N, P> {
    #[inline]
    pub fn splat(v: T) -> Self {
        Self {
            base: [v; P],
            arm: [v; N],
        }
    }
}

impl<const N: usize, const P: usize> Split<f64, N, P> {
    #[inline]
    pub fn from_parts(base: &SVector<f64, P>, arm: &SVector<f64, N>) -> Self {
        Self {
            base: std::array::from_fn(|j| base[j]),
            arm: std::array::from_fn(|i| arm[i]),
        }
    }

    #[inline]
    pub fn parts(&self) -> (SVector<f64, N>, SVector<f64, P>) {
        (
            SVector::from_fn(|i, _| self.arm[i]),
            SVector::from_fn(|j, _| self.base[j]),
        )
    }
}

impl<T, const N: usize, const P: usize> Index<usize> for Split<T, N, P> {
    type Output = T;
    #[inline]
    fn index(&self, k: usize) -> &T {
        if k < P {
            &self.base[k]
        } else {
            &self.arm[k - P]
        }
    }
}

impl<T, const N: usize, const P: usize> IndexMut<usize> for Split<T, N, P> {
    #[inline]
    fn index_mut(&mut self, k: usize) -> &mut T {
        if k < P {
            &mut self.base[k]
        } else {
            &mut self.arm[k - P]
        }
    }
}

/// A joint and the body after it, prepared for the recursions.
#[derive(Debug, Clone, Copy)]
pub(crate) struct JointData {
    /// The placement's rotation `R_p`, and for a revolute joint `R_p [a]×` and `R_p [a]×²`,
    /// so that the joint's whole local rotation `R_p (I + sin q [a]× + (1 − cos q) [a]×²)`
    /// (Rodrigues) costs no matrix product.
    rot: M3,
    rot_k1: M3,
    rot_k2: M3,
    /// Whether `R_p` is the identity (then a prismatic joint needs no rotation at all).
    plain: bool,
    trans: V3,
    prismatic: bool,
    axis: V3,
    mass: f64,
    com: V3,
    ic: M3,
}

impl JointData {
    fn new(joint: &Joint, axis: V3, body: &RigidBody) -> Self {
        let k1 = skew(&axis);
        let rot = joint.placement.rotation.to_rotation_matrix().into_inner();
        Self {
            rot,
            rot_k1: rot * k1,
            rot_k2: rot * k1 * k1,
            plain: rot == M3::identity(),
            trans: joint.placement.translation.vector,
            prismatic: joint.kind == JointKind::Prismatic,
            axis,
            mass: body.mass,
            com: body.com,
            ic: body.inertia,
        }
    }
}

/// The chain at one posture: joint motion vectors, body inertias (world), the base body's
/// and the last link's world pose.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Positions<const N: usize, const P: usize> {
    pub s: Split<V6, N, P>,
    pub body: Split<Inertia, N, P>,
    pub base_rot: M3,
    pub base_trans: V3,
    pub last_rot: M3,
    pub last_trans: V3,
}

/// A spatial arm of `N` joints on a base of `P` spring–damper DOF (eq. 4).
///
/// Generalized coordinates are the base DOF `x_b` (in [`State::xb`]) and the arm joints `q`
/// (in [`State::q`]); the mass blocks and bias split as eq. (4) and the planar model split
/// them. Build with [`new`](Self::new) (checked), choose the spring origin with
/// [`with_origin`](Self::with_origin).
#[derive(Debug, Clone)]
pub struct SpatialArmOnBase<const N: usize, const P: usize> {
    arm: SpatialArm<N>,
    base: SpatialBase<P>,
    gravity: V3,
    joints: Split<JointData, N, P>,
    friction: [JointFriction; N],
    springs: SpringBase<P>,
}

/// The tip frame of a spatial arm and its motion, in world coordinates: the crate's
/// [`TipFrame`], which planar arms report too.
pub type SpatialTip = TipFrame;

impl<const N: usize, const P: usize> SpatialArmOnBase<N, P> {
    /// Build and validate a model, with `x_b = 0` at the unstretched spring.
    ///
    /// Errors ([`SpatialError`], naming the joint or body): a non-finite placement, axis,
    /// mount, tip or gravity; a zero axis; a non-positive mass (the arm root's may be zero);
    /// an inertia tensor that is not symmetric, positive semidefinite and physical; negative
    /// friction or non-positive sharpness; `K_b` not symmetric positive definite, `C_b` not
    /// symmetric positive semidefinite; a mass matrix at the zero posture that is not
    /// positive definite. `N = 0` or `P = 0` does not compile.
    pub fn new(
        arm: SpatialArm<N>,
        base: SpatialBase<P>,
        gravity: Vector3<f64>,
    ) -> Result<Self, SpatialError> {
        const {
            assert!(
                N > 0,
                "SpatialArmOnBase needs at least one arm joint (N > 0)"
            );
            assert!(
                P > 0,
                "SpatialArmOnBase needs at least one base DOF (P > 0)"
            );
        }
        let mut arm = arm;
        let mut base = base;
        for (i, link) in arm.links.iter_mut().enumerate() {
            link.joint.axis = chain::check_joint(JointId::Arm(i), &link.joint)?;
            chain::check_body(BodyId::Link(i), &link.body, false)?;
            chain::check_friction(i, &link.friction)?;
        }
        for (j, joint) in base.joints.iter_mut().enumerate() {
            joint.axis = chain::check_joint(JointId::Base(j), joint)?;
        }
        chain::check_body(BodyId::Base, &base.body, false)?;
        chain::check_body(BodyId::ArmRoot, &arm.root, true)?;
        chain::check_pose("arm mount", 0, &base.mount)?;
        chain::check_pose("arm tip", 0, &arm.tip)?;
        for (k, g) in gravity.iter().enumerate() {
            finite("gravity", k, *g)?;
        }
        let springs = SpringBase::new(&base.stiffness, &base.damping)?;

        // The base body carries the arm's root mass; the first arm joint sits at the mount.
        let carried = base.body.merged(&arm.root, &base.mount);
        let base_joints: [JointData; P] = std::array::from_fn(|j| {
            let body = if j + 1 == P { carried } else { RigidBody::NONE };
            JointData::new(&base.joints[j], base.joints[j].axis, &body)
        });
        let arm_joints: [JointData; N] = std::array::from_fn(|i| {
            let link = &arm.links[i];
            let mut joint = link.joint;
            if i == 0 {
                joint.placement = base.mount * joint.placement;
            }
            JointData::new(&joint, link.joint.axis, &link.body)
        });
        let model = Self {
            friction: std::array::from_fn(|i| arm.links[i].friction),
            arm,
            base,
            gravity,
            joints: Split {
                base: base_joints,
                arm: arm_joints,
            },
            springs,
        };
        // Pivots at rounding level relative to the largest entry mean a joint that moves
        // (almost) no mass: rounding may leave them either side of zero.
        let m0 = model.mass_blocks(&SVector::zeros(), &SVector::zeros());
        let scale = m0.m_r.amax().max(m0.m_bb.amax()).max(m0.m_rb.amax());
        let definite = m0.factor().is_some_and(|f| {
            f.ldl_bb.pivots().min().min(f.ldl_schur.pivots().min()) > 1e-12 * scale
        });
        if !definite {
            return Err(SpatialError::SingularMassMatrix);
        }
        Ok(model)
    }

    /// Choose where `x_b = 0` lies (as for the planar model: at the unstretched spring, or
    /// at the static equilibrium with the arm at rest at a posture, the spring preloaded).
    pub fn with_origin(mut self, origin: BaseOrigin<N>) -> Result<Self, SpatialError> {
        let mut springs = self.springs;
        springs.set_origin(origin, |q| self.gravity_forces(q, &SVector::zeros()).1)?;
        self.springs = springs;
        Ok(self)
    }

    /// The arm (axes normalized).
    pub fn arm(&self) -> &SpatialArm<N> {
        &self.arm
    }

    /// The base (axes normalized).
    pub fn base(&self) -> &SpatialBase<P> {
        &self.base
    }

    /// The gravity vector (m/s²).
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// The posture pass: joint motion vectors and world body inertias.
    #[inline]
    pub(crate) fn positions(&self, q: &SVector<f64, N>, xb: &SVector<f64, P>) -> Positions<N, P> {
        self.posture::<true>(q, xb)
    }

    /// The posture pass of the kinematics alone: joint motion vectors and the poses, the
    /// body inertias left zero.
    #[inline]
    fn kinematics(&self, q: &SVector<f64, N>, xb: &SVector<f64, P>) -> Positions<N, P> {
        self.posture::<false>(q, xb)
    }

    /// The posture pass, with the world body inertias if `BODIES`.
    fn posture<const BODIES: bool>(
        &self,
        q: &SVector<f64, N>,
        xb: &SVector<f64, P>,
    ) -> Positions<N, P> {
        let coords = Split::from_parts(xb, q);
        let mut s = Split::<_, N, P>::splat(V6::zeros());
        let mut body = Split::<_, N, P>::splat(Inertia::ZERO);
        let (mut rot, mut trans) = (M3::identity(), V3::zeros());
        let (mut base_rot, mut base_trans) = (rot, trans);
        for k in 0..N + P {
            let jd = &self.joints[k];
            let t0 = trans + rot * jd.trans;
            if jd.prismatic {
                if !jd.plain {
                    rot *= jd.rot;
                }
                let e = rot * jd.axis;
                s[k] = join(V3::zeros(), e);
                trans = t0 + e * coords[k];
            } else {
                // The axis is fixed by the joint's own rotation: R_p a is the world axis.
                let e = rot * (jd.rot * jd.axis);
                s[k] = join(e, t0.cross(&e));
                let (sin, cos) = coords[k].sin_cos();
                rot *= jd.rot + jd.rot_k1 * sin + jd.rot_k2 * (1.0 - cos);
                trans = t0;
            }
            if BODIES && jd.mass > 0.0 {
                let c = trans + rot * jd.com;
                body[k] = Inertia::from_com(jd.mass, &c, &rotate_inertia(&rot, &jd.ic));
            }
            if k + 1 == P {
                (base_rot, base_trans) = (rot, trans);
            }
        }
        Positions {
            s,
            body,
            base_rot,
            base_trans,
            last_rot: rot,
            last_trans: trans,
        }
    }

    /// Generalized gravity forces `∂V_g/∂X` (arm rows, base rows).
    fn gravity_forces(
        &self,
        q: &SVector<f64, N>,
        xb: &SVector<f64, P>,
    ) -> (SVector<f64, N>, SVector<f64, P>) {
        let pos = self.positions(q, xb);
        rnea::gravity(&pos, &self.gravity).parts()
    }

    fn friction(&self, qd: &SVector<f64, N>) -> SVector<f64, N> {
        SVector::from_fn(|i, _| self.friction[i].force(qd[i]))
    }

    /// Inverse dynamics by recursive Newton–Euler: the joint torques `τ` and base forces
    /// `f_d` that give accelerations `acc` at `state` (eq. 4 read from left to right).
    pub fn inverse_dynamics(
        &self,
        state: &State<N, P>,
        acc: &Accelerations<N, P>,
    ) -> (SVector<f64, N>, SVector<f64, P>) {
        let pos = self.positions(&state.q, &state.xb);
        let vel = rnea::velocities(&pos, &Split::from_parts(&state.xbd, &state.qd));
        let qdd = Split::from_parts(&acc.xbdd, &acc.qdd);
        let (arm, base) = rnea::rnea(&pos, &vel, Some(&qdd), Some(&self.gravity)).parts();
        let (damping, stiffness) = self.springs.forces(&state.xb, &state.xbd);
        (arm + self.friction(&state.qd), base + damping + stiffness)
    }

    /// The tip frame ([`SpatialArm::tip`] on the last link) and its motion at `state`.
    pub fn tip(&self, state: &State<N, P>) -> SpatialTip {
        let pos = self.kinematics(&state.q, &state.xb);
        let vel = rnea::velocities(&pos, &Split::from_parts(&state.xbd, &state.qd));
        let pose = self.tip_pose(&pos);
        let v = vel.v[N + P - 1];
        let w = algebra::top(&v);
        let p = pose.translation.vector;
        SpatialTip {
            pose,
            velocity: algebra::bottom(&v) + w.cross(&p),
            angular_velocity: w,
        }
    }
}

impl<const N: usize, const P: usize> BaseManipulator<N, P> for SpatialArmOnBase<N, P> {
    fn mass_blocks(&self, q: &SVector<f64, N>, xb: &SVector<f64, P>) -> MassBlocks<N, P> {
        crba::mass_blocks(&self.positions(q, xb)).0
    }

    fn bias(&self, s: &State<N, P>) -> Bias<N, P> {
        let pos = self.positions(&s.q, &s.xb);
        let rates = Split::from_parts(&s.xbd, &s.qd);
        let (vel_arm, vel_base) =
            rnea::rnea(&pos, &rnea::velocities(&pos, &rates), None, None).parts();
        // V(q, q̇): the same pass with the base at rest; the rest is the coupling C_b/r.
        let fixed_base = Split {
            base: [0.0; P],
            ..rates
        };
        let (coriolis, _) =
            rnea::rnea(&pos, &rnea::velocities(&pos, &fixed_base), None, None).parts();
        let (g_arm, g_base) = rnea::gravity(&pos, &self.gravity).parts();
        Bias {
            arm: ArmBias {
                coriolis,
                coupling: vel_arm - coriolis,
                gravity: g_arm,
                friction: self.friction(&s.qd),
            },
            base: self.springs.bias(vel_base, g_base, &s.xb, &s.xbd),
        }
    }

    fn terms(&self, s: &State<N, P>) -> Terms<N, P> {
        let pos = self.positions(&s.q, &s.xb);
        let (mass, composite) = crba::mass_blocks(&pos);
        let vel = rnea::velocities(&pos, &Split::from_parts(&s.xbd, &s.qd));
        let (vel_arm, vel_base) = rnea::rnea(&pos, &vel, None, None).parts();
        let (g_arm, g_base) =
            crba::gravity_from_composites(&pos, &composite, &self.gravity).parts();
        Terms {
            mass,
            arm: vel_arm + g_arm + self.friction(&s.qd),
            base: self.springs.bias(vel_base, g_base, &s.xb, &s.xbd),
        }
    }

    /// One posture and velocity pass, then the composites and the inward Newton–Euler pass
    /// over the arm's bodies only, the base's accelerations given.
    fn arm_rows_on_deck(
        &self,
        state: &State<N, P>,
        deck_acceleration: &SVector<f64, P>,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        let pos = self.positions(&state.q, &state.xb);
        let vel = rnea::velocities(&pos, &Split::from_parts(&state.xbd, &state.qd));
        let acc = Split::from_parts(deck_acceleration, &SVector::zeros());
        let h = rnea::arm_rows(&pos, &vel, &acc, &self.gravity);
        (crba::arm_block(&pos), h + self.friction(&state.qd))
    }

    fn spring_base(&self) -> &SpringBase<P> {
        &self.springs
    }

    fn base_translational(&self) -> bool {
        self.base
            .joints
            .iter()
            .all(|j| j.kind == JointKind::Prismatic)
    }

    fn potential_energy(&self, q: &SVector<f64, N>, xb: &SVector<f64, P>) -> f64 {
        let pos = self.positions(q, xb);
        let mut first_moment = V3::zeros();
        for k in 0..N + P {
            first_moment += pos.body[k].h;
        }
        -self.gravity.dot(&first_moment) + self.springs.energy(xb)
    }

    /// Forward dynamics by the articulated-body algorithm, `O(N + P)`. NaN (never a panic)
    /// where an articulated pivot is not positive, which for a valid model only happens at
    /// non-finite states.
    fn forward_dynamics(
        &self,
        state: &State<N, P>,
        tau: &SVector<f64, N>,
        f_d: &SVector<f64, P>,
    ) -> Accelerations<N, P> {
        let pos = self.positions(&state.q, &state.xb);
        let vel = rnea::velocities(&pos, &Split::from_parts(&state.xbd, &state.qd));
        let (damping, stiffness) = self.springs.forces(&state.xb, &state.xbd);
        let forces = Split::from_parts(
            &(f_d - damping - stiffness),
            &(tau - self.friction(&state.qd)),
        );
        let (qdd, xbdd) = aba::accelerations(&pos, &vel, &forces, &self.gravity).parts();
        Accelerations { qdd, xbdd }
    }
}

impl<const N: usize, const P: usize> SpatialArmOnBase<N, P> {
    /// The world tip point at a posture pass.
    fn tip_point(&self, pos: &Positions<N, P>) -> V3 {
        pos.last_trans + pos.last_rot * self.arm.tip.translation.vector
    }

    /// The tip frame's world pose at a posture pass.
    fn tip_pose(&self, pos: &Positions<N, P>) -> Isometry3<f64> {
        let last = Isometry3::from_parts(
            Translation3::from(pos.last_trans),
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(pos.last_rot)),
        );
        last * self.arm.tip
    }
}

/// The twist `[v_tip; ω]` of a joint motion vector `s = [ω; v_O]` at the tip point `p`.
fn twist_at(s: &V6, p: &V3) -> SVector<f64, 6> {
    let w = algebra::top(s);
    let v = algebra::bottom(s) + w.cross(p);
    SVector::<f64, 6>::new(v.x, v.y, v.z, w.x, w.y, w.z)
}

impl<const N: usize, const P: usize> TipFrameKinematics<N, P> for SpatialArmOnBase<N, P> {
    fn tip_frame(&self, state: &State<N, P>) -> TipFrame {
        self.tip(state)
    }

    /// Column `i` is joint `i`'s world motion vector moved to the tip point: one posture
    /// pass, no velocities.
    fn geometric_jacobian(&self, q: &SVector<f64, N>, xb: &SVector<f64, P>) -> SMatrix<f64, 6, N> {
        let pos = self.kinematics(q, xb);
        let p = self.tip_point(&pos);
        let mut j = SMatrix::<f64, 6, N>::zeros();
        for i in 0..N {
            j.set_column(i, &twist_at(&pos.s.arm[i], &p));
        }
        j
    }

    fn base_twist(
        &self,
        q: &SVector<f64, N>,
        xb: &SVector<f64, P>,
        xbd: &SVector<f64, P>,
    ) -> SVector<f64, 6> {
        let pos = self.kinematics(q, xb);
        let p = self.tip_point(&pos);
        (0..P).map(|k| twist_at(&pos.s.base[k], &p) * xbd[k]).sum()
    }

    /// One posture pass: the tip pose, and every arm joint's and base DOF's world motion
    /// vector moved to the tip point.
    fn tip_jacobians(&self, q: &SVector<f64, N>, xb: &SVector<f64, P>) -> TipJacobians<N, P> {
        let pos = self.kinematics(q, xb);
        let pose = self.tip_pose(&pos);
        let p = pose.translation.vector;
        let mut out = TipJacobians::<N, P> {
            pose,
            arm: SMatrix::zeros(),
            base: SMatrix::zeros(),
        };
        for i in 0..N {
            out.arm.set_column(i, &twist_at(&pos.s.arm[i], &p));
        }
        for k in 0..P {
            out.base.set_column(k, &twist_at(&pos.s.base[k], &p));
        }
        out
    }

    /// Exact, from one posture and velocity pass: with no generalized acceleration the last
    /// body's spatial acceleration is `a = Σ_k Ṡ_k Ẋ_k` (the velocity products of
    /// recursive Newton–Euler), so the tip point's acceleration is `a_O + ω̇ × p + ω × v_p`
    /// and the angular part `ω̇`.
    fn tip_bias(&self, state: &State<N, P>) -> SVector<f64, 6> {
        let pos = self.kinematics(&state.q, &state.xb);
        let vel = rnea::velocities(&pos, &Split::from_parts(&state.xbd, &state.qd));
        let a: V6 = (0..N + P).map(|k| vel.c[k]).sum();
        let v = vel.v[N + P - 1];
        let p = self.tip_point(&pos);
        let (w, wd) = (algebra::top(&v), algebra::top(&a));
        let vp = algebra::bottom(&v) + w.cross(&p);
        let ap = algebra::bottom(&a) + wd.cross(&p) + w.cross(&vp);
        SVector::<f64, 6>::new(ap.x, ap.y, ap.z, wd.x, wd.y, wd.z)
    }
}

impl<const N: usize, const P: usize> super::TipPosition<N, P> for SpatialArmOnBase<N, P> {
    fn tip_position(&self, state: &State<N, P>) -> Vector3<f64> {
        self.tip(state).pose.translation.vector
    }
}
