//! The seed paper's plant in the closed form of Appendix A, with the misprints corrected
//! (listed in [`SeedPaper`]'s module docs).
//!
//! It is the same dynamics as the [`PlanarArmOnBase`](super::PlanarArmOnBase) that
//! [`SeedPaper::build`] gives, term by term (held to it to 1e-12 in `tests/dynamics.rs`),
//! at a fraction of the cost: one `sin_cos` per joint, no kinematic recursion, and a 3×3
//! solve with one division (`M_bb` is constant). The experiments simulate it.

use super::{
    Accelerations, ArmBias, BaseBias, BaseManipulator, Bias, MassBlocks, SeedPaper, State, Terms,
    TipKinematics, TipMotion,
};
use crate::error::ModelError;
use crate::integrate::{StageRate, classical_step};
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
    inv_m_bb: f64,
    stiffness: Matrix1<f64>,
    damping: Matrix1<f64>,
    compliance: Matrix1<f64>,
    spring_rest: f64,
    /// The total weight on the base row, `(M_b + m₁ + m₂) g`.
    weight: f64,
}

/// The trigonometric functions of one posture.
#[derive(Clone, Copy)]
struct Trig {
    c1: f64,
    s1: f64,
    c2: f64,
    s2: f64,
    c12: f64,
    s12: f64,
}

impl Trig {
    #[inline]
    fn new(q: &Vector2<f64>) -> Self {
        Self::of_joints(q[0].sin_cos(), q[1].sin_cos())
    }

    /// From each joint's `(sin, cos)`; the absolute angle `θ₁ + θ₂` by the addition formulas.
    #[inline]
    fn of_joints((s1, c1): (f64, f64), (s2, c2): (f64, f64)) -> Self {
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

/// `|δ|` up to which [`Trig::shifted`] takes the angle-addition formulas: `2⁻⁹`, an RK4
/// stage's move `h q̇` at 19.5 rad/s for `h = 1e-4 s`. There the truncated series below
/// err by under `δ⁶/720 < 1e-19` (relative `δ⁶/5040` for `sin δ`).
const SMALL_SHIFT: f64 = 1.0 / 512.0;

impl Trig {
    /// The functions at `q + δ` (`q_new`, as rounded), from these at `q`: by the
    /// angle-addition formulas with `sin δ` and `cos δ − 1` from their Taylor series when
    /// both `|δᵢ| ≤ SMALL_SHIFT` (an RK4 stage moves the joints by `h q̇/2` or `h q̇`),
    /// else afresh.
    #[inline]
    fn shifted(&self, delta: [f64; 2], q_new: &Vector2<f64>) -> Self {
        if !(delta[0].abs() <= SMALL_SHIFT && delta[1].abs() <= SMALL_SHIFT) {
            return Self::new(q_new);
        }
        let rotate = |s: f64, c: f64, d: f64| {
            let d2 = d * d;
            let sin_d = d + d * d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0));
            let cos_d_m1 = d2 * (-0.5 + d2 * (1.0 / 24.0));
            (
                s + (s * cos_d_m1 + c * sin_d),
                c + (c * cos_d_m1 - s * sin_d),
            )
        };
        Self::of_joints(
            rotate(self.s1, self.c1, delta[0]),
            rotate(self.s2, self.c2, delta[1]),
        )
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
            inv_m_bb: 1.0 / m_bb,
            stiffness: Matrix1::new(self.kb),
            damping: Matrix1::new(self.base_damping()),
            compliance: Matrix1::new(1.0 / self.kb),
            spring_rest: general.spring_rest()[0],
            weight: m_bb * self.g,
        })
    }
}

impl AppendixA {
    /// The parameters it was built from.
    pub fn paper(&self) -> &SeedPaper {
        &self.paper
    }

    #[inline]
    fn mass(&self, t: &Trig) -> MassBlocks<2, 1> {
        let m12 = self.m22 + self.k12 * t.c2;
        MassBlocks {
            m_r: Matrix2::new(self.m11 + 2.0 * self.k12 * t.c2, m12, m12, self.m22),
            m_rb: SMatrix::<f64, 2, 1>::new(self.k1 * t.c1 + self.k2 * t.c12, self.k2 * t.c12),
            m_bb: self.m_bb,
        }
    }

    /// `V(q, q̇)` (corrected `K₁, K₂`) and the arm's gravity torques.
    #[inline]
    fn arm_terms(&self, t: &Trig, w: &Vector2<f64>) -> (Vector2<f64>, Vector2<f64>) {
        let coriolis = Vector2::new(
            -self.k12 * (2.0 * w[0] * w[1] + w[1] * w[1]) * t.s2,
            self.k12 * w[0] * w[0] * t.s2,
        );
        let g = self.paper.g;
        let gravity = Vector2::new(g * (self.k1 * t.c1 + self.k2 * t.c12), g * self.k2 * t.c12);
        (coriolis, gravity)
    }

    /// The base row: `C_br`'s velocity part, damping, spring and weight.
    #[inline]
    fn base_terms(&self, t: &Trig, s: &State<2, 1>) -> BaseBias<1> {
        let (w1, w12) = (s.qd[0], s.qd[0] + s.qd[1]);
        BaseBias {
            coupling: Vector1::new(-self.k1 * w1 * w1 * t.s1 - self.k2 * w12 * w12 * t.s12),
            damping: self.damping * s.xbd,
            stiffness: Vector1::new(self.paper.kb * (s.xb[0] - self.spring_rest)),
            gravity: Vector1::new(self.weight),
        }
    }
}

impl BaseManipulator<2, 1> for AppendixA {
    fn mass_blocks(&self, q: &SVector<f64, 2>, _xb: &SVector<f64, 1>) -> MassBlocks<2, 1> {
        self.mass(&Trig::new(q))
    }

    fn bias(&self, s: &State<2, 1>) -> Bias<2, 1> {
        let t = Trig::new(&s.q);
        let (coriolis, gravity) = self.arm_terms(&t, &s.qd);
        Bias {
            arm: ArmBias {
                coriolis,
                // Zero for a translating base (misprint 2 of Appendix A).
                coupling: Vector2::zeros(),
                gravity,
                friction: Vector2::zeros(),
            },
            base: self.base_terms(&t, s),
        }
    }

    fn terms(&self, s: &State<2, 1>) -> Terms<2, 1> {
        let t = Trig::new(&s.q);
        let (coriolis, gravity) = self.arm_terms(&t, &s.qd);
        Terms {
            mass: self.mass(&t),
            arm: coriolis + gravity,
            base: self.base_terms(&t, s),
        }
    }

    fn base_stiffness(&self) -> &SMatrix<f64, 1, 1> {
        &self.stiffness
    }

    fn base_damping(&self) -> &SMatrix<f64, 1, 1> {
        &self.damping
    }

    fn base_compliance(&self) -> SMatrix<f64, 1, 1> {
        self.compliance
    }

    fn base_translational(&self) -> bool {
        true
    }

    fn potential_energy(&self, q: &SVector<f64, 2>, xb: &SVector<f64, 1>) -> f64 {
        let t = Trig::new(q);
        let stretch = xb[0] - self.spring_rest;
        self.paper.g * (self.k1 * t.s1 + self.k2 * t.s12)
            + self.weight * xb[0]
            + 0.5 * self.paper.kb * stretch * stretch
    }

    /// See `accelerations` (one `sin_cos` per joint, one division).
    fn forward_dynamics(
        &self,
        s: &State<2, 1>,
        tau: &SVector<f64, 2>,
        f_d: &SVector<f64, 1>,
    ) -> Accelerations<2, 1> {
        self.accelerations(&Trig::new(&s.q), s, tau, f_d)
    }

    /// The same arithmetic as the default, stage for stage, except that the three later
    /// stages take their trigonometric functions from the first stage's by the
    /// angle-addition formulas (`Trig::shifted`): one `sin_cos` pair a step instead of
    /// four. The result agrees with the default to rounding (tested in `tests/dynamics.rs`).
    fn rk4_step(&self, x: &mut State<2, 1>, tau: &SVector<f64, 2>, f_d: &SVector<f64, 1>, h: f64) {
        let mut stages = Stages {
            model: self,
            first: None,
            h,
            tau,
            f_d,
        };
        classical_step(x, h, &mut stages);
    }
}

/// The stages of [`AppendixA`]'s RK4 step: the first computes and keeps the
/// trigonometric functions, the later ones shift them by `c h k.q`.
struct Stages<'a> {
    model: &'a AppendixA,
    first: Option<Trig>,
    h: f64,
    tau: &'a SVector<f64, 2>,
    f_d: &'a SVector<f64, 1>,
}

impl StageRate<State<2, 1>> for Stages<'_> {
    #[inline(always)]
    fn rate(&mut self, c: f64, y: &State<2, 1>, k: &State<2, 1>) -> State<2, 1> {
        let ch = c * self.h;
        let trig = match &self.first {
            Some(t) => t.shifted([ch * k.q[0], ch * k.q[1]], &y.q),
            None => *self.first.insert(Trig::new(&y.q)),
        };
        let a = self.model.accelerations(&trig, y, self.tau, self.f_d);
        State {
            q: y.qd,
            xb: y.xbd,
            qd: a.qdd,
            xbd: a.xbdd,
        }
    }
}

impl AppendixA {
    /// Forward dynamics with the posture's trigonometric functions given: eliminates the
    /// base row (`M_bb` is a constant scalar) and solves the 2×2 Schur complement by its
    /// adjugate, one division.
    #[inline]
    fn accelerations(
        &self,
        trig: &Trig,
        s: &State<2, 1>,
        tau: &SVector<f64, 2>,
        f_d: &SVector<f64, 1>,
    ) -> Accelerations<2, 1> {
        let (coriolis, gravity) = self.arm_terms(trig, &s.qd);
        let (mass, arm) = (self.mass(trig), coriolis + gravity);
        let (a, b) = (&mass.m_r, &mass.m_rb);
        let ic = self.inv_m_bb;
        let rb = f_d[0] - self.base_terms(trig, s).total()[0];
        let r1 = tau[0] - arm[0] - b[0] * rb * ic;
        let r2 = tau[1] - arm[1] - b[1] * rb * ic;
        let s11 = a[(0, 0)] - b[0] * b[0] * ic;
        let s12 = a[(0, 1)] - b[0] * b[1] * ic;
        let s22 = a[(1, 1)] - b[1] * b[1] * ic;
        let det = s11 * s22 - s12 * s12;
        // Positive for every finite state (M is positive definite); NaN propagates.
        let inv_det = if det > 0.0 { 1.0 / det } else { f64::NAN };
        let qdd = Vector2::new(
            (s22 * r1 - s12 * r2) * inv_det,
            (s11 * r2 - s12 * r1) * inv_det,
        );
        Accelerations {
            qdd,
            xbdd: Vector1::new((rb - b[0] * qdd[0] - b[1] * qdd[1]) * ic),
        }
    }
}

impl TipKinematics<2, 1> for AppendixA {
    fn tip(&self, s: &State<2, 1>) -> TipMotion {
        let t = Trig::new(&s.q);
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
