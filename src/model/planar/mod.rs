//! A planar serial chain: `P` base DOF (translations or rotations) followed by `N` revolute
//! links, with the mass matrix by the composite-rigid-body method and the bias by a
//! recursive (Newton–Euler) pass, both in world-frame planar spatial algebra.
//!
//! Planar motion vectors are `[ω, v_O]`, with `v_O` the velocity of the body point that
//! lies at the world origin; a revolute axis through point `a` has motion vector
//! `[1, a_y, −a_x]`, a prismatic axis along unit `e` has `[0, e_x, e_y]`.

mod aba;
mod bias;
mod crba;
mod kinematics;

use super::spring::{BaseOrigin, SpringBase};
use super::validate::{finite, non_negative, positive, symmetric_definite};
use super::{
    Accelerations, ArmBias, BaseManipulator, Bias, MassBlocks, State, Terms, TipKinematics,
};
use crate::model::ModelError;
use nalgebra::{SMatrix, SVector, Vector2, Vector3};

type Vec2 = Vector2<f64>;

/// One rigid link of the arm, with the friction of the joint that drives it (eq. 2).
///
/// A plain parameter record: it is validated when the model is built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    /// Length from this link's joint to the next joint (or the tip) (m).
    pub length: f64,
    /// Mass (kg).
    pub mass: f64,
    /// Distance of the centre of mass from the joint, along the link (m).
    pub com: f64,
    /// Rotational inertia about the centre of mass (kg m²).
    pub inertia: f64,
    /// Viscous friction coefficient `F_v` (N m s/rad).
    pub viscous: f64,
    /// Dynamic friction level: `F_d(q̇) = coulomb · tanh(sharpness · q̇)` (N m).
    pub coulomb: f64,
    /// Sharpness of the smooth dynamic friction (s/rad); larger approaches a sign function.
    pub sharpness: f64,
}

impl Link {
    /// A massless link with a point mass at its far end (the paper's Appendix A links).
    pub fn point_mass(length: f64, mass: f64) -> Self {
        Self {
            length,
            mass,
            com: length,
            inertia: 0.0,
            viscous: 0.0,
            coulomb: 0.0,
            sharpness: 100.0,
        }
    }

    /// A uniform slender rod: centre of mass at mid-length, inertia `m l² / 12`.
    pub fn uniform_rod(length: f64, mass: f64) -> Self {
        Self {
            com: 0.5 * length,
            inertia: mass * length * length / 12.0,
            ..Self::point_mass(length, mass)
        }
    }

    /// The same link with joint friction `F_v q̇ + coulomb · tanh(sharpness · q̇)`.
    pub fn with_friction(self, viscous: f64, coulomb: f64, sharpness: f64) -> Self {
        Self {
            viscous,
            coulomb,
            sharpness,
            ..self
        }
    }

    fn validate(&self, i: usize) -> Result<(), ModelError> {
        positive("link length", i, self.length)?;
        positive("link mass", i, self.mass)?;
        finite("link centre-of-mass distance", i, self.com)?;
        non_negative("link inertia", i, self.inertia)?;
        non_negative("joint viscous friction", i, self.viscous)?;
        non_negative("joint dynamic friction", i, self.coulomb)?;
        positive("joint friction sharpness", i, self.sharpness)?;
        Ok(())
    }

    #[inline]
    fn friction(&self, rate: f64) -> f64 {
        let coulomb = if self.coulomb == 0.0 {
            0.0
        } else {
            self.coulomb * (self.sharpness * rate).tanh()
        };
        self.viscous * rate + coulomb
    }
}

/// One DOF of the base chain, expressed in the frame of the DOF before it (the world
/// frame for the first one, and at `x_b = 0` all frames coincide with the world).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BaseJoint {
    /// A translation along a direction (normalized at construction).
    Translation {
        /// Direction of positive motion; must be non-zero.
        direction: Vector2<f64>,
    },
    /// A rotation (counter-clockwise positive) about a pivot point.
    Rotation {
        /// The pivot, in the preceding frame (m).
        pivot: Vector2<f64>,
    },
}

/// The oscillatory base of eq. (1): `M_b ẍ_b + C_b ẋ_b + K_b x_b = f_d`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarBase<const P: usize> {
    /// The base DOF, in chain order.
    pub joints: [BaseJoint; P],
    /// The base's own generalized inertia `M_b` (symmetric positive definite).
    pub inertia: SMatrix<f64, P, P>,
    /// Damping `C_b` (symmetric positive semidefinite).
    pub damping: SMatrix<f64, P, P>,
    /// Stiffness `K_b` (symmetric positive definite).
    pub stiffness: SMatrix<f64, P, P>,
    /// The generalized gravity force of the base's own mass, `∂V/∂x_b` (constant). For a base
    /// body of mass `m` translating along unit `d` under gravity `g` this is `−m g·d`.
    pub own_weight: SVector<f64, P>,
    /// Where the arm's first joint sits, in the frame after the last base DOF (m).
    pub mount: Vector2<f64>,
}

/// Position and velocity of the arm's tip in the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TipMotion {
    /// Tip position (m).
    pub position: Vector2<f64>,
    /// Tip velocity (m/s).
    pub velocity: Vector2<f64>,
}

/// A planar arm of `N` revolute links on a planar base of `P` spring–damper DOF.
///
/// ```
/// use basedamp::model::{BaseManipulator, SeedPaper, State};
/// use nalgebra::{vector, Vector1};
///
/// let plant = SeedPaper::default().build().unwrap();
/// let s = State::at_rest(vector![0.3, 0.5], Vector1::new(0.0));
/// let m = plant.mass_blocks(&s.q, &s.xb);
/// assert!((m.m_bb[0] - (3.027 + 0.3872 + 0.1194)).abs() < 1e-12);
/// ```
#[derive(Debug, Clone)]
pub struct PlanarArmOnBase<const N: usize, const P: usize> {
    links: [Link; N],
    base: PlanarBase<P>,
    gravity: Vec2,
    springs: SpringBase<P>,
}

impl<const N: usize, const P: usize> PlanarArmOnBase<N, P> {
    /// Build and validate a model. `x_b = 0` is at the unstretched spring; see
    /// [`with_origin`](Self::with_origin) for the other convention.
    ///
    /// Errors: non-positive link mass, length or friction sharpness; negative inertia or
    /// friction; non-finite values; a zero base direction; `M_b` or `K_b` not symmetric
    /// positive definite; `C_b` not symmetric positive semidefinite. `N = 0` or `P = 0`
    /// does not compile.
    pub fn new(
        links: [Link; N],
        mut base: PlanarBase<P>,
        gravity: Vector2<f64>,
    ) -> Result<Self, ModelError> {
        const {
            assert!(N > 0, "PlanarArmOnBase needs at least one link (N > 0)");
            assert!(P > 0, "PlanarArmOnBase needs at least one base DOF (P > 0)");
        }
        for (i, link) in links.iter().enumerate() {
            link.validate(i)?;
        }
        for (j, joint) in base.joints.iter_mut().enumerate() {
            match joint {
                BaseJoint::Translation { direction } => {
                    finite("base direction", j, direction.x)?;
                    finite("base direction", j, direction.y)?;
                    let norm = direction.norm();
                    if norm == 0.0 {
                        return Err(ModelError::ZeroDirection { index: j });
                    }
                    *direction /= norm;
                }
                BaseJoint::Rotation { pivot } => {
                    finite("base pivot", j, pivot.x)?;
                    finite("base pivot", j, pivot.y)?;
                }
            }
        }
        symmetric_definite("base inertia M_b", &base.inertia, true)?;
        let springs = SpringBase::new(&base.stiffness, &base.damping)?;
        for (j, w) in base.own_weight.iter().enumerate() {
            finite("base own weight", j, *w)?;
        }
        finite("arm mount", 0, base.mount.x)?;
        finite("arm mount", 1, base.mount.y)?;
        finite("gravity", 0, gravity.x)?;
        finite("gravity", 1, gravity.y)?;
        Ok(Self {
            links,
            base,
            gravity,
            springs,
        })
    }

    /// Choose where `x_b = 0` lies. Errors if the equilibrium posture is not finite.
    pub fn with_origin(mut self, origin: BaseOrigin<N>) -> Result<Self, ModelError> {
        let mut springs = self.springs;
        springs.set_origin(origin, |q| self.gravity_terms(q, &SVector::zeros()).1)?;
        self.springs = springs;
        Ok(self)
    }

    /// The links.
    pub fn links(&self) -> &[Link; N] {
        &self.links
    }

    /// The base parameters (directions normalized).
    pub fn base(&self) -> &PlanarBase<P> {
        &self.base
    }

    /// The gravity vector (m/s²).
    pub fn gravity(&self) -> Vector2<f64> {
        self.gravity
    }

    /// The static base deflection at rest for posture `q` (the `x_b` with zero net force on
    /// the base rows): zero under [`BaseOrigin::StaticEquilibrium`] at its own posture.
    /// Exact for translational bases, where gravity on the base does not depend on `x_b`.
    pub fn static_deflection(&self, q: &SVector<f64, N>) -> SVector<f64, P> {
        self.springs
            .deflection(&self.gravity_terms(q, &SVector::zeros()).1)
    }

    /// Tip position and velocity in the world frame (base motion included).
    pub fn tip(&self, state: &State<N, P>) -> TipMotion {
        let k = self.kinematics(state);
        TipMotion {
            position: k.tip.o,
            velocity: k.tip.v,
        }
    }

    /// World positions of the joints followed by the tip, for drawing the arm.
    pub fn joint_positions(&self, q: &SVector<f64, N>, xb: &SVector<f64, P>) -> ([Vec2; N], Vec2) {
        let k = self.kinematics(&State::at_rest(*q, *xb));
        (k.pivots, k.tip.o)
    }

    /// World positions of the link centres of mass.
    pub fn com_positions(&self, q: &SVector<f64, N>, xb: &SVector<f64, P>) -> [Vec2; N] {
        self.kinematics(&State::at_rest(*q, *xb)).coms
    }
}

impl<const N: usize, const P: usize> BaseManipulator<N, P> for PlanarArmOnBase<N, P> {
    /// Forward dynamics by the articulated-body algorithm, `O(N)` for the arm (see
    /// [`forward_dynamics_blocks`](BaseManipulator::forward_dynamics_blocks) for the block
    /// elimination). NaN, never a panic, at non-finite states.
    fn forward_dynamics(
        &self,
        state: &State<N, P>,
        tau: &SVector<f64, N>,
        f_d: &SVector<f64, P>,
    ) -> Accelerations<N, P> {
        self.articulated(state, tau, f_d)
    }

    fn mass_blocks(&self, q: &SVector<f64, N>, xb: &SVector<f64, P>) -> MassBlocks<N, P> {
        self.mass_from(&self.kinematics(&State::at_rest(*q, *xb)))
    }

    fn terms(&self, s: &State<N, P>) -> Terms<N, P> {
        let k = self.kinematics(s);
        let (vel_arm, vel_base) = self.velocity_terms(&k);
        let (g_arm, g_base) = self.gravity_terms_at(&k);
        Terms {
            mass: self.mass_from(&k),
            arm: vel_arm + g_arm + self.friction(&s.qd),
            base: self.springs.bias(vel_base, g_base, &s.xb, &s.xbd),
        }
    }

    fn base_translational(&self) -> bool {
        self.base
            .joints
            .iter()
            .all(|j| matches!(j, BaseJoint::Translation { .. }))
    }

    fn bias(&self, s: &State<N, P>) -> Bias<N, P> {
        let k = self.kinematics(s);
        let (vel_arm, vel_base) = self.velocity_terms(&k);
        // V(q, q̇): the same pass with the base at rest; the rest is the coupling C_b/r.
        let fixed_base = State {
            xbd: SVector::zeros(),
            ..*s
        };
        let (coriolis, _) = self.velocity_terms(&self.kinematics(&fixed_base));
        let (g_arm, g_base) = self.gravity_terms_at(&k);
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

    fn spring_base(&self) -> &SpringBase<P> {
        &self.springs
    }

    fn potential_energy(&self, q: &SVector<f64, N>, xb: &SVector<f64, P>) -> f64 {
        let k = self.kinematics(&State::at_rest(*q, *xb));
        let gravity: f64 = self
            .links
            .iter()
            .zip(k.coms.iter())
            .map(|(l, c)| -l.mass * self.gravity.dot(c))
            .sum();
        gravity + self.base.own_weight.dot(xb) + self.springs.energy(xb)
    }
}

impl<const N: usize, const P: usize> super::TipFrameKinematics<N, P> for PlanarArmOnBase<N, P> {
    /// The last link's frame at the tip, in the plane `z = 0`, turning about `z`.
    fn tip_frame(&self, state: &State<N, P>) -> super::TipFrame {
        let f = self.kinematics(state).tip;
        super::TipFrame {
            pose: nalgebra::Isometry3::new(
                Vector3::new(f.o.x, f.o.y, 0.0),
                Vector3::new(0.0, 0.0, f.phi),
            ),
            velocity: Vector3::new(f.v.x, f.v.y, 0.0),
            angular_velocity: Vector3::new(0.0, 0.0, f.omega),
        }
    }
}

impl<const N: usize, const P: usize> super::MountLoad<N, P> for PlanarArmOnBase<N, P> {
    /// The base rows of eq. (4) less the base's own constant `M_b` and weight (the planar
    /// base has no velocity terms of its own), reversed.
    fn mount_force(&self, state: &State<N, P>, acc: &Accelerations<N, P>) -> SVector<f64, P> {
        let t = self.terms(state);
        let arm_inertia = t.mass.m_bb - self.base.inertia;
        -(t.mass.m_rb.transpose() * acc.qdd
            + arm_inertia * acc.xbdd
            + t.base.coupling
            + t.base.gravity
            - self.base.own_weight)
    }
}

impl<const N: usize, const P: usize> TipKinematics<N, P> for PlanarArmOnBase<N, P> {
    fn tip(&self, state: &State<N, P>) -> TipMotion {
        PlanarArmOnBase::tip(self, state)
    }
}
