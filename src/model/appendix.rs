//! The seed paper's plant in the closed form of Appendix A, with the misprints corrected
//! (listed in [`SeedPaper`]'s module docs).
//!
//! It is the same dynamics as the [`PlanarArmOnBase`](super::PlanarArmOnBase) that
//! [`SeedPaper::build`] gives, term by term (held to it to 1e-12 in `tests/suite/model/dynamics.rs`),
//! at a fraction of the cost: one `sin_cos` per joint, no kinematic recursion, and a 3×3
//! solve by the adjugate with one division (`M_bb` is constant). Its terms are also
//! available at given trigonometric functions ([`PostureTrig`]), which lets a stepper carry
//! them from stage to stage instead of calling `sin_cos` again
//! (`crate::sim::CarriedTrigRk4`). The experiments simulate it.

use super::{
    Accelerations, ArmBias, BaseBias, BaseManipulator, Bias, MassBlocks, SeedPaper, SpringBase,
    State, Terms, TipKinematics, TipMotion,
};
use crate::model::ModelError;
use nalgebra::{Matrix1, Matrix2, SMatrix, SVector, Vector1, Vector2};

/// The Table 1 plant (two point-mass links on a vertical spring–damper base) as closed-form
/// expressions. Angles are measured from the horizontal, the base translates along `+y`
/// against gravity along `−y` (Appendix A's conventions).
///
/// ```
/// use basedamp::model::{BaseManipulator, SeedPaper, State};
/// use nalgebra::{vector, Vector1};
///
/// let paper = SeedPaper::default();
/// let (fast, general) = (paper.closed_form().unwrap(), paper.build().unwrap());
/// let s = State { qd: vector![1.0, -0.5], ..State::at_rest(vector![0.3, 0.5], Vector1::new(0.01)) };
/// let tau = vector![0.2, 0.1];
/// let (a, b) = (fast.forward_dynamics(&s, &tau, &Vector1::zeros()),
///               general.forward_dynamics(&s, &tau, &Vector1::zeros()));
/// assert!((a.qdd - b.qdd).amax() < 1e-9 && (a.xbdd - b.xbdd).amax() < 1e-9);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AppendixA {
    paper: SeedPaper,
    /// `(m₁ + m₂) a₁`, `m₂ a₂`, `m₂ a₁ a₂`: the coefficients every term is built from.
    k1: f64,
    k2: f64,
    k12: f64,
    /// `(m₁ + m₂) a₁² + m₂ a₂²` and `m₂ a₂²`: the constant parts of `M_r`.
    m11: f64,
    m22: f64,
    m_bb: Matrix1<f64>,
    /// The general chain's springs (its preload too); the terms use the scalars of Table 1.
    springs: SpringBase<1>,
    /// The total weight on the base row, `(M_b + m₁ + m₂) g`.
    weight: f64,
    /// Joint friction `(F_v, F_d, k)`: `F_v q̇ + F_d tanh(k q̇)` on each joint.
    friction: (f64, f64, f64),
    /// `F_v = F_d = 0` (Table 1).
    frictionless: bool,
}

/// The trigonometric functions of one posture of the two-link arm: `cos`, `sin` of `θ₁`,
/// `θ₂` and of the absolute angle `θ₁ + θ₂`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PostureTrig {
    /// `cos θ₁`.
    pub(crate) c1: f64,
    /// `sin θ₁`.
    pub(crate) s1: f64,
    /// `cos θ₂`.
    pub(crate) c2: f64,
    /// `sin θ₂`.
    pub(crate) s2: f64,
    /// `cos(θ₁ + θ₂)`.
    pub(crate) c12: f64,
    /// `sin(θ₁ + θ₂)`.
    pub(crate) s12: f64,
}

impl PostureTrig {
    /// The functions at joint angles `q` (one `sin_cos` per joint).
    #[inline(always)]
    pub(crate) fn new(q: &Vector2<f64>) -> Self {
        Self::of_joints(q[0].sin_cos(), q[1].sin_cos())
    }

    /// From each joint's `(sin, cos)`; the absolute angle `θ₁ + θ₂` by the addition formulas.
    #[inline(always)]
    pub(crate) fn of_joints((s1, c1): (f64, f64), (s2, c2): (f64, f64)) -> Self {
        Self {
            c1,
            s1,
            c2,
            s2,
            c12: c1 * c2 - s1 * s2,
            s12: s1 * c2 + c1 * s2,
        }
    }
}

impl SeedPaper {
    /// The plant in closed form ([`AppendixA`]); errors as [`SeedPaper::build`], whose
    /// validation and spring preload it shares.
    pub fn closed_form(&self) -> Result<AppendixA, ModelError> {
        let general = self.build()?;
        let (m12, m2, a1, a2) = (self.m1 + self.m2, self.m2, self.a1, self.a2);
        let m_bb = self.mb + m12;
        Ok(AppendixA {
            paper: *self,
            k1: m12 * a1,
            k2: m2 * a2,
            k12: m2 * a1 * a2,
            m11: m12 * a1 * a1 + m2 * a2 * a2,
            m22: m2 * a2 * a2,
            m_bb: Matrix1::new(m_bb),
            springs: *general.spring_base(),
            weight: m_bb * self.g,
            friction: self.friction,
            frictionless: self.friction.0 == 0.0 && self.friction.1 == 0.0,
        })
    }
}

impl AppendixA {
    /// The parameters it was built from.
    pub fn paper(&self) -> &SeedPaper {
        &self.paper
    }

    /// The mass blocks at the posture whose functions are `t`.
    #[inline(always)]
    pub(crate) fn mass_at(&self, t: &PostureTrig) -> MassBlocks<2, 1> {
        let m12 = self.m22 + self.k12 * t.c2;
        MassBlocks {
            m_r: Matrix2::new(self.m11 + 2.0 * self.k12 * t.c2, m12, m12, self.m22),
            m_rb: SMatrix::<f64, 2, 1>::new(self.k1 * t.c1 + self.k2 * t.c12, self.k2 * t.c12),
            m_bb: self.m_bb,
        }
    }

    /// The bias of eq. (4) at state `s`, whose posture's functions are `t`: the one place
    /// the closed form's terms are written, which [`bias`](BaseManipulator::bias),
    /// [`terms`](BaseManipulator::terms) and the forward dynamics all read.
    ///
    /// Arm rows: `V(q, q̇)` with the corrected `K₁, K₂`, the gravity torques and the joint
    /// friction (none in Table 1); no coupling (zero for a translating base, misprint 2 of
    /// Appendix A). Base row: minus the links' centripetal forces along the base axis
    /// (`k₁ s₁ θ̇₁²`, `k₂ s₁₂ (θ̇₁ + θ̇₂)²`), damping, spring and the total weight.
    #[inline(always)]
    pub(crate) fn bias_at(&self, t: &PostureTrig, s: &State<2, 1>) -> Bias<2, 1> {
        let w = &s.qd;
        let k12_s2 = self.k12 * t.s2;
        let coriolis = Vector2::new(
            (-2.0 * w[0] - w[1]) * (k12_s2 * w[1]),
            k12_s2 * (w[0] * w[0]),
        );
        let g = self.paper.g;
        let gravity = Vector2::new(g * (self.k1 * t.c1 + self.k2 * t.c12), g * self.k2 * t.c12);
        let w12 = w[0] + w[1];
        let lift1 = (self.k1 * t.s1) * (w[0] * w[0]);
        let lift2 = (self.k2 * t.s12) * (w12 * w12);
        let (viscous, coulomb, sharpness) = self.friction;
        let friction = if self.frictionless {
            Vector2::zeros()
        } else if coulomb == 0.0 {
            w * viscous
        } else {
            w.map(|v| viscous * v + coulomb * (sharpness * v).tanh())
        };
        Bias {
            arm: ArmBias {
                coriolis,
                coupling: Vector2::zeros(),
                gravity,
                friction,
            },
            base: BaseBias {
                coupling: Vector1::new(-lift1 - lift2),
                damping: self.springs.damping() * s.xbd,
                stiffness: Vector1::new(self.paper.kb * (s.xb[0] - self.springs.rest()[0])),
                gravity: Vector1::new(self.weight),
            },
        }
    }

    /// Forward dynamics at state `s` whose posture's functions are `t`: the bias of
    /// [`bias_at`](Self::bias_at), solved by the adjugate of the 3×3 mass matrix (one
    /// division; the cofactors and `1/det M` depend on the posture alone).
    ///
    /// Every field of the bias is subtracted from the input, the posture-only ones first
    /// (gravity, spring) so that the velocity terms pass through few operations: an RK4
    /// step is a chain of four of these, bound by latency.
    #[inline(always)]
    pub(crate) fn forward_dynamics_at(
        &self,
        t: &PostureTrig,
        s: &State<2, 1>,
        tau: &SVector<f64, 2>,
        f_d: &SVector<f64, 1>,
    ) -> Accelerations<2, 1> {
        let p = self.posture(t);
        let Bias { arm, base } = self.bias_at(t, s);
        // Without friction its (zero) field stays off the velocity chain.
        let posture = (tau - arm.gravity) - arm.coupling;
        let r = if self.frictionless {
            posture - arm.coriolis
        } else {
            (posture - arm.friction) - arm.coriolis
        };
        let rb = ((((f_d - base.gravity) - base.stiffness) - base.damping) - base.coupling)[0];
        let [[c11, c12, c1b], [_, c22, c2b], [_, _, cbb]] = p.cofactors;
        Accelerations {
            qdd: Vector2::new(
                ((c11 * r[0] + c12 * r[1]) + c1b * rb) * p.inv_det,
                ((c12 * r[0] + c22 * r[1]) + c2b * rb) * p.inv_det,
            ),
            xbdd: Vector1::new(((c1b * r[0] + c2b * r[1]) + cbb * rb) * p.inv_det),
        }
    }

    /// The cofactors of the mass matrix and `1/det M` at one posture.
    #[inline(always)]
    fn posture(&self, t: &PostureTrig) -> Posture {
        let m = self.mass_at(t);
        let (a11, a12, m22, mb) = (m.m_r[(0, 0)], m.m_r[(0, 1)], m.m_r[(1, 1)], m.m_bb[(0, 0)]);
        let (b1, b2) = (m.m_rb[0], m.m_rb[1]);
        // Cofactors of M = [a11 a12 b1; a12 m22 b2; b1 b2 m_bb] (symmetric).
        let c11 = m22 * mb - b2 * b2;
        let c12 = b1 * b2 - a12 * mb;
        let c1b = a12 * b2 - m22 * b1;
        let c22 = a11 * mb - b1 * b1;
        let c2b = a12 * b1 - a11 * b2;
        let cbb = a11 * m22 - a12 * a12;
        let det = (a11 * c11 + a12 * c12) + b1 * c1b;
        Posture {
            cofactors: [[c11, c12, c1b], [c12, c22, c2b], [c1b, c2b, cbb]],
            // Positive for every finite state (M is positive definite); NaN propagates.
            inv_det: if det > 0.0 { 1.0 / det } else { f64::NAN },
        }
    }
}

impl BaseManipulator<2, 1> for AppendixA {
    fn mass_blocks(&self, q: &SVector<f64, 2>, _xb: &SVector<f64, 1>) -> MassBlocks<2, 1> {
        self.mass_at(&PostureTrig::new(q))
    }

    fn bias(&self, s: &State<2, 1>) -> Bias<2, 1> {
        self.bias_at(&PostureTrig::new(&s.q), s)
    }

    fn terms(&self, s: &State<2, 1>) -> Terms<2, 1> {
        let t = PostureTrig::new(&s.q);
        let bias = self.bias_at(&t, s);
        Terms {
            mass: self.mass_at(&t),
            arm: bias.arm.total(),
            base: bias.base,
        }
    }

    fn spring_base(&self) -> &SpringBase<1> {
        &self.springs
    }

    fn base_translational(&self) -> bool {
        true
    }

    fn potential_energy(&self, q: &SVector<f64, 2>, xb: &SVector<f64, 1>) -> f64 {
        let t = PostureTrig::new(q);
        let stretch = xb[0] - self.springs.rest()[0];
        self.paper.g * (self.k1 * t.s1 + self.k2 * t.s12)
            + self.weight * xb[0]
            + 0.5 * self.paper.kb * stretch * stretch
    }

    /// By the adjugate of the 3×3 mass matrix (one `sin_cos` per joint, one division).
    fn forward_dynamics(
        &self,
        s: &State<2, 1>,
        tau: &SVector<f64, 2>,
        f_d: &SVector<f64, 1>,
    ) -> Accelerations<2, 1> {
        self.forward_dynamics_at(&PostureTrig::new(&s.q), s, tau, f_d)
    }
}

/// The mass matrix's cofactors and `1/det M` at one posture.
struct Posture {
    cofactors: [[f64; 3]; 3],
    inv_det: f64,
}

impl TipKinematics<2, 1> for AppendixA {
    fn tip(&self, s: &State<2, 1>) -> TipMotion {
        let t = PostureTrig::new(&s.q);
        let (a1, a2) = (self.paper.a1, self.paper.a2);
        let (w1, w12) = (s.qd[0], s.qd[0] + s.qd[1]);
        TipMotion {
            position: Vector2::new(a1 * t.c1 + a2 * t.c12, s.xb[0] + a1 * t.s1 + a2 * t.s12),
            velocity: Vector2::new(
                -a1 * t.s1 * w1 - a2 * t.s12 * w12,
                s.xbd[0] + a1 * t.c1 * w1 + a2 * t.c12 * w12,
            ),
        }
    }
}

impl super::MountLoad<2, 1> for AppendixA {
    /// As the general chain's: the base row of eq. (4) less the base body's own mass `M_b`
    /// and weight `M_b g` (its only terms: the closed form's base has no velocity products),
    /// reversed.
    fn mount_force(&self, state: &State<2, 1>, acc: &Accelerations<2, 1>) -> SVector<f64, 1> {
        let t = self.terms(state);
        let own = self.paper.mb;
        -(t.mass.m_rb.transpose() * acc.qdd
            + (t.mass.m_bb - Matrix1::new(own)) * acc.xbdd
            + t.base.coupling
            + t.base.gravity
            - Vector1::new(own * self.paper.g))
    }
}
