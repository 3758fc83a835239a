//! A planar serial chain: `P` base DOF (translations or rotations) followed by `N` revolute
//! links, with the mass matrix by the composite-rigid-body method and the bias by a
//! recursive (Newton–Euler) pass, both in world-frame planar spatial algebra.
//!
//! Planar motion vectors are `[ω, v_O]`, with `v_O` the velocity of the body point that
//! lies at the world origin; a revolute axis through point `a` has motion vector
//! `[1, a_y, −a_x]`, a prismatic axis along unit `e` has `[0, e_x, e_y]`.

use super::spring::{BaseOrigin, Spring};
use super::validate::{finite, non_negative, positive, symmetric_definite};
use super::{
    Accelerations, ArmBias, BaseBias, BaseManipulator, Bias, MassBlocks, State, Terms,
    TipKinematics,
};
use crate::linalg::ldlt;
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
    spring: Spring<P>,
}

/// A joint axis in world coordinates.
#[derive(Debug, Clone, Copy)]
enum Axis {
    Revolute(Vec2),
    Prismatic(Vec2),
}

impl Axis {
    #[inline]
    fn motion(self) -> Vector3<f64> {
        match self {
            Axis::Revolute(a) => Vector3::new(1.0, a.y, -a.x),
            Axis::Prismatic(e) => Vector3::new(0.0, e.x, e.y),
        }
    }

    /// Generalized force of a world wrench (moment `n` about the origin, force `f`).
    #[inline]
    fn project(self, n: f64, f: Vec2) -> f64 {
        match self {
            Axis::Revolute(a) => n - cross(a, f),
            Axis::Prismatic(e) => e.dot(&f),
        }
    }
}

#[inline]
fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// `ẑ × v`.
#[inline]
fn perp(v: Vec2) -> Vec2 {
    Vec2::new(-v.y, v.x)
}

/// A moving frame: origin position, velocity and velocity-product acceleration (the
/// acceleration with all generalized accelerations zero), angle (with its cosine and sine,
/// so that a rotation costs one `sin_cos` however many points are placed) and angular
/// velocity.
#[derive(Debug, Clone, Copy)]
struct Frame {
    o: Vec2,
    v: Vec2,
    a: Vec2,
    phi: f64,
    cos: f64,
    sin: f64,
    omega: f64,
}

impl Frame {
    const WORLD: Frame = Frame {
        o: Vec2::new(0.0, 0.0),
        v: Vec2::new(0.0, 0.0),
        a: Vec2::new(0.0, 0.0),
        phi: 0.0,
        cos: 1.0,
        sin: 0.0,
        omega: 0.0,
    };

    /// Turn the frame by `dphi` at additional rate `domega` about its origin.
    #[inline]
    fn turned(&self, dphi: f64, domega: f64) -> Frame {
        let phi = self.phi + dphi;
        let (sin, cos) = phi.sin_cos();
        Frame {
            phi,
            cos,
            sin,
            omega: self.omega + domega,
            ..*self
        }
    }

    /// A local vector expressed in world axes.
    #[inline]
    fn world_axes(&self, local: Vec2) -> Vec2 {
        Vec2::new(
            self.cos * local.x - self.sin * local.y,
            self.sin * local.x + self.cos * local.y,
        )
    }

    /// Position, velocity and velocity-product acceleration of a point fixed in the frame.
    #[inline]
    fn point(&self, local: Vec2) -> (Vec2, Vec2, Vec2) {
        let r = self.world_axes(local);
        (
            self.o + r,
            self.v + perp(r) * self.omega,
            self.a - r * (self.omega * self.omega),
        )
    }

    #[inline]
    fn shifted(&self, local: Vec2) -> Frame {
        let (o, v, a) = self.point(local);
        Frame { o, v, a, ..*self }
    }
}

/// Everything one kinematic pass gives.
struct Kinematics<const N: usize, const P: usize> {
    base_axes: [Axis; P],
    pivots: [Vec2; N],
    coms: [Vec2; N],
    com_acc: [Vec2; N],
    tip: Frame,
}

/// Composite inertia of a set of bodies about the world origin: mass, first moment, and
/// rotational inertia.
#[derive(Debug, Clone, Copy, Default)]
struct Composite {
    m: f64,
    h: Vec2,
    j: f64,
}

impl Composite {
    /// The planar spatial inertia times a motion vector: the momentum wrench `[n, f]`.
    #[inline]
    fn apply(&self, s: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(
            self.j * s.x - self.h.y * s.y + self.h.x * s.z,
            -self.h.y * s.x + self.m * s.y,
            self.h.x * s.x + self.m * s.z,
        )
    }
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
        symmetric_definite("base stiffness K_b", &base.stiffness, true)?;
        symmetric_definite("base damping C_b", &base.damping, false)?;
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
            spring: Spring::new(&base.stiffness)?,
        })
    }

    /// Choose where `x_b = 0` lies. Errors if the equilibrium posture is not finite.
    pub fn with_origin(mut self, origin: BaseOrigin<N>) -> Result<Self, ModelError> {
        let mut spring = self.spring;
        spring.set_origin(origin, |q| self.gravity_terms(q, &SVector::zeros()).1)?;
        self.spring = spring;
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

    /// The rest position of the base spring, `x_rest`, in the chosen origin convention.
    pub fn spring_rest(&self) -> &SVector<f64, P> {
        &self.spring.rest
    }

    /// The static base deflection at rest for posture `q` (the `x_b` with zero net force on
    /// the base rows): zero under [`BaseOrigin::StaticEquilibrium`] at its own posture.
    /// Exact for translational bases, where gravity on the base does not depend on `x_b`.
    pub fn static_deflection(&self, q: &SVector<f64, N>) -> SVector<f64, P> {
        let g_b = self.gravity_terms(q, &SVector::zeros()).1;
        self.spring.rest - self.spring.ldl.solve(&g_b)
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

    fn kinematics(&self, s: &State<N, P>) -> Kinematics<N, P> {
        let mut f = Frame::WORLD;
        let mut base_axes = [Axis::Prismatic(Vec2::zeros()); P];
        for (j, joint) in self.base.joints.iter().enumerate() {
            let (x, xd) = (s.xb[j], s.xbd[j]);
            match *joint {
                BaseJoint::Translation { direction } => {
                    let e = f.world_axes(direction);
                    base_axes[j] = Axis::Prismatic(e);
                    let (o, v, a) = f.point(direction * x);
                    // Sliding along a rotating axis adds the Coriolis term 2 ω ẑ×(e ẋ).
                    f.o = o;
                    f.v = v + e * xd;
                    f.a = a + perp(e) * (2.0 * f.omega * xd);
                }
                BaseJoint::Rotation { pivot } => {
                    let p = f.shifted(pivot);
                    base_axes[j] = Axis::Revolute(p.o);
                    f = p.turned(x, xd).shifted(-pivot);
                }
            }
        }
        let mut f = f.shifted(self.base.mount);
        let mut pivots = [Vec2::zeros(); N];
        let mut coms = [Vec2::zeros(); N];
        let mut com_acc = [Vec2::zeros(); N];
        for (i, link) in self.links.iter().enumerate() {
            f = f.turned(s.q[i], s.qd[i]);
            pivots[i] = f.o;
            let (c, _, a) = f.point(Vec2::new(link.com, 0.0));
            coms[i] = c;
            com_acc[i] = a;
            f = f.shifted(Vec2::new(link.length, 0.0));
        }
        Kinematics {
            base_axes,
            pivots,
            coms,
            com_acc,
            tip: f,
        }
    }

    /// The mass blocks by the composite-rigid-body method over one kinematic pass.
    fn mass_from(&self, k: &Kinematics<N, P>) -> MassBlocks<N, P> {
        // Composite inertias of links i..N, accumulated from the tip inwards.
        let mut comp = [Composite::default(); N];
        let mut acc = Composite::default();
        for i in (0..N).rev() {
            let l = &self.links[i];
            let c = k.coms[i];
            acc.m += l.mass;
            acc.h += c * l.mass;
            acc.j += l.inertia + l.mass * c.norm_squared();
            comp[i] = acc;
        }
        let arm_s: [Vector3<f64>; N] =
            std::array::from_fn(|i| Axis::Revolute(k.pivots[i]).motion());
        let base_s: [Vector3<f64>; P] = std::array::from_fn(|j| k.base_axes[j].motion());

        let mut m_r = SMatrix::<f64, N, N>::zeros();
        let mut m_rb = SMatrix::<f64, N, P>::zeros();
        for j in 0..N {
            // M_ij = S_iᵀ I_c(j) S_j for i ≤ j: the composite outboard of the later joint.
            let w = comp[j].apply(&arm_s[j]);
            for i in 0..=j {
                m_r[(i, j)] = arm_s[i].dot(&w);
                m_r[(j, i)] = m_r[(i, j)];
            }
            for b in 0..P {
                m_rb[(j, b)] = base_s[b].dot(&w);
            }
        }
        let mut m_bb = self.base.inertia;
        for b in 0..P {
            let w = acc.apply(&base_s[b]);
            for a in 0..P {
                m_bb[(a, b)] += base_s[a].dot(&w);
            }
        }
        MassBlocks { m_r, m_rb, m_bb }
    }

    /// Generalized forces `Jᵀ f` of forces `f[i]` applied at the link centres of mass.
    fn project(
        &self,
        k: &Kinematics<N, P>,
        forces: &[Vec2; N],
    ) -> (SVector<f64, N>, SVector<f64, P>) {
        let mut arm = SVector::<f64, N>::zeros();
        let mut base = SVector::<f64, P>::zeros();
        // Accumulate the wrench of the outboard links about the world origin.
        let (mut n, mut f) = (0.0, Vec2::zeros());
        for i in (0..N).rev() {
            f += forces[i];
            n += cross(k.coms[i], forces[i]);
            arm[i] = Axis::Revolute(k.pivots[i]).project(n, f);
        }
        for (j, axis) in k.base_axes.iter().enumerate() {
            base[j] = axis.project(n, f);
        }
        (arm, base)
    }

    fn friction(&self, qd: &SVector<f64, N>) -> SVector<f64, N> {
        SVector::from_fn(|i, _| self.links[i].friction(qd[i]))
    }

    fn base_terms(
        &self,
        s: &State<N, P>,
        coupling: SVector<f64, P>,
        gravity: SVector<f64, P>,
    ) -> BaseBias<P> {
        BaseBias::on_springs(
            coupling,
            gravity,
            (&self.base.stiffness, &self.base.damping),
            &self.spring.rest,
            (&s.xb, &s.xbd),
        )
    }

    /// Velocity-product (Coriolis and centripetal) generalized forces.
    fn velocity_terms(&self, k: &Kinematics<N, P>) -> (SVector<f64, N>, SVector<f64, P>) {
        let mut forces = [Vec2::zeros(); N];
        for (i, link) in self.links.iter().enumerate() {
            forces[i] = k.com_acc[i] * link.mass;
        }
        self.project(k, &forces)
    }

    fn gravity_terms_at(&self, k: &Kinematics<N, P>) -> (SVector<f64, N>, SVector<f64, P>) {
        let mut forces = [Vec2::zeros(); N];
        for (i, link) in self.links.iter().enumerate() {
            forces[i] = -self.gravity * link.mass;
        }
        let (arm, base) = self.project(k, &forces);
        (arm, base + self.base.own_weight)
    }

    /// Gravity generalized forces `∂V_g/∂X` (arm rows, base rows).
    fn gravity_terms(
        &self,
        q: &SVector<f64, N>,
        xb: &SVector<f64, P>,
    ) -> (SVector<f64, N>, SVector<f64, P>) {
        self.gravity_terms_at(&self.kinematics(&State::at_rest(*q, *xb)))
    }
}

/// The planar motion cross product `v × m` (motion vectors `[ω, v_O]`).
#[inline]
fn cross_motion(v: &Vector3<f64>, m: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(0.0, m.x * v.z - v.x * m.z, v.x * m.y - m.x * v.y)
}

/// The planar force cross product `v ×* f` (force vectors `[n_O, f]`).
#[inline]
fn cross_force(v: &Vector3<f64>, f: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v.y * f.z - v.z * f.y, -v.x * f.z, v.x * f.y)
}

impl Composite {
    /// The planar spatial inertia as a matrix (what [`apply`](Self::apply) multiplies by).
    #[inline]
    fn matrix(&self) -> nalgebra::Matrix3<f64> {
        nalgebra::Matrix3::new(
            self.j, -self.h.y, self.h.x, -self.h.y, self.m, 0.0, self.h.x, 0.0, self.m,
        )
    }
}

impl<const N: usize, const P: usize> PlanarArmOnBase<N, P> {
    /// Forward dynamics by block elimination on the mass blocks (`O(N³)`, the Schur
    /// complement's LDLᵀ): the reference for the articulated-body
    /// [`forward_dynamics`](BaseManipulator::forward_dynamics).
    pub fn forward_dynamics_blocks(
        &self,
        state: &State<N, P>,
        tau: &SVector<f64, N>,
        f_d: &SVector<f64, P>,
    ) -> Accelerations<N, P> {
        super::solve_blocks(self, state, tau, f_d)
    }

    /// The articulated-body algorithm over the arm, in world-frame planar spatial algebra,
    /// then the `P` base rows: the arm seen through its first joint is one articulated
    /// inertia `I^a` and bias `p^a` on the base's last frame, so the base accelerations solve
    /// `(M_b + J_bᵀ I^a J_b) ẍ_b = f_d − C_b ẋ_b − K_b (x_b − x_rest) − g_b,own
    /// − J_bᵀ (I^a (c_B + a_g) + p^a)`, with `J_b` the base axes' motion vectors and `c_B`
    /// the base chain's velocity-product acceleration. `O(N + P³)`.
    fn articulated(
        &self,
        s: &State<N, P>,
        tau: &SVector<f64, N>,
        f_d: &SVector<f64, P>,
    ) -> Accelerations<N, P> {
        let nan = Accelerations {
            qdd: SVector::repeat(f64::NAN),
            xbdd: SVector::repeat(f64::NAN),
        };
        let k = self.kinematics(s);
        let jb = SMatrix::<f64, 3, P>::from_fn(|r, j| k.base_axes[j].motion()[r]);
        let mut v = Vector3::zeros();
        let mut c_base = Vector3::zeros();
        for j in 0..P {
            let sq = jb.column(j) * s.xbd[j];
            c_base += cross_motion(&v, &sq);
            v += sq;
        }
        let mut axes = [Vector3::zeros(); N];
        let mut c = [Vector3::zeros(); N];
        let mut ia = [nalgebra::Matrix3::zeros(); N];
        let mut pa = [Vector3::zeros(); N];
        for (i, link) in self.links.iter().enumerate() {
            axes[i] = Axis::Revolute(k.pivots[i]).motion();
            let sq = axes[i] * s.qd[i];
            c[i] = cross_motion(&v, &sq);
            v += sq;
            let com = k.coms[i];
            let body = Composite {
                m: link.mass,
                h: com * link.mass,
                j: link.inertia + link.mass * com.norm_squared(),
            };
            ia[i] = body.matrix();
            pa[i] = cross_force(&v, &body.apply(&v));
        }
        let mut u_vec = [Vector3::zeros(); N];
        let mut inv_d = [0.0; N];
        let mut u = [0.0; N];
        let (mut ia_root, mut pa_root) = (nalgebra::Matrix3::zeros(), Vector3::zeros());
        for i in (0..N).rev() {
            let ui = ia[i] * axes[i];
            let d = axes[i].dot(&ui);
            if d.is_nan() || d <= 0.0 {
                return nan;
            }
            inv_d[i] = 1.0 / d;
            u[i] = tau[i] - self.links[i].friction(s.qd[i]) - axes[i].dot(&pa[i]);
            u_vec[i] = ui;
            let ia_a = ia[i] - ui * ui.transpose() * inv_d[i];
            let pa_a = pa[i] + ia_a * c[i] + ui * (u[i] * inv_d[i]);
            if i > 0 {
                ia[i - 1] += ia_a;
                pa[i - 1] += pa_a;
            } else {
                (ia_root, pa_root) = (ia_a, pa_a);
            }
        }
        let a_g = Vector3::new(0.0, -self.gravity.x, -self.gravity.y);
        let lhs = self.base.inertia + jb.transpose() * ia_root * jb;
        let rhs = f_d
            - self.base.damping * s.xbd
            - self.base.stiffness * (s.xb - self.spring.rest)
            - self.base.own_weight
            - jb.transpose() * (ia_root * (c_base + a_g) + pa_root);
        let Some(f) = ldlt(&lhs) else {
            return nan;
        };
        let xbdd = f.solve(&rhs);
        let mut a = jb * xbdd + c_base + a_g;
        let mut qdd = SVector::<f64, N>::zeros();
        for i in 0..N {
            let ai = a + c[i];
            qdd[i] = inv_d[i] * (u[i] - u_vec[i].dot(&ai));
            a = ai + axes[i] * qdd[i];
        }
        Accelerations { qdd, xbdd }
    }
}

impl<const N: usize, const P: usize> BaseManipulator<N, P> for PlanarArmOnBase<N, P> {
    /// Forward dynamics by the articulated-body algorithm, `O(N)` for the arm (see
    /// [`forward_dynamics_blocks`](PlanarArmOnBase::forward_dynamics_blocks) for the block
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
            base: self.base_terms(s, vel_base, g_base),
        }
    }

    fn base_compliance(&self) -> SMatrix<f64, P, P> {
        self.spring.compliance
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
            base: self.base_terms(s, vel_base, g_base),
        }
    }

    fn base_stiffness(&self) -> &SMatrix<f64, P, P> {
        &self.base.stiffness
    }

    fn base_damping(&self) -> &SMatrix<f64, P, P> {
        &self.base.damping
    }

    fn potential_energy(&self, q: &SVector<f64, N>, xb: &SVector<f64, P>) -> f64 {
        let k = self.kinematics(&State::at_rest(*q, *xb));
        let gravity: f64 = self
            .links
            .iter()
            .zip(k.coms.iter())
            .map(|(l, c)| -l.mass * self.gravity.dot(c))
            .sum();
        let stretch = xb - self.spring.rest;
        gravity + self.base.own_weight.dot(xb) + 0.5 * stretch.dot(&(self.base.stiffness * stretch))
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
