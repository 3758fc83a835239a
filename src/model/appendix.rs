//! The seed paper's plant in the closed form of Appendix A, with the misprints corrected
//! (listed in [`SeedPaper`]'s module docs).
//!
//! It is the same dynamics as the [`PlanarArmOnBase`](super::PlanarArmOnBase) that
//! [`SeedPaper::build`] gives, term by term (held to it to 1e-12 in `tests/dynamics.rs`),
//! at a fraction of the cost: one `sin_cos` per joint, no kinematic recursion, and a 3×3
//! solve by the adjugate with one division (`M_bb` is constant). Its RK4 steps carry the
//! trigonometric functions from stage to stage and step to step instead of calling
//! `sin_cos` again. The experiments simulate it.

use super::{
    Accelerations, ArmBias, BaseBias, BaseManipulator, Bias, MassBlocks, NonFiniteStep, SeedPaper,
    State, Terms, TipKinematics, TipMotion,
};
use crate::error::ModelError;
use crate::integrate::{OdeState, StageRate, classical_step};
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
    #[inline(always)]
    fn new(q: &Vector2<f64>) -> Self {
        Self::of_joints(q[0].sin_cos(), q[1].sin_cos())
    }

    /// From each joint's `(sin, cos)`; the absolute angle `θ₁ + θ₂` by the addition formulas.
    #[inline(always)]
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

/// `|δ|` up to which [`Turn::small`] serves: `2⁻⁹`, the half step's move `h q̇/2` at
/// 39 rad/s for `h = 1e-4 s`. There the truncated series err by under
/// `δ⁶/720 < 1e-19` (relative `δ⁶/5040` for `sin δ`).
const SMALL_SHIFT: f64 = 1.0 / 512.0;

/// `sin δ` and `cos δ − 1` of both joints' moves: what [`Trig::turned`] rotates by.
#[derive(Clone, Copy)]
struct Turn {
    sin: [f64; 2],
    cos_m1: [f64; 2],
}

impl Turn {
    /// By the Taylor series to `δ⁵` and `δ⁴`, for `|δ| ≤ SMALL_SHIFT`.
    #[inline(always)]
    fn small(d: [f64; 2]) -> Self {
        let d2 = d.map(|d| d * d);
        Self {
            sin: std::array::from_fn(|i| {
                d[i] + d[i] * d2[i] * (-1.0 / 6.0 + d2[i] * (1.0 / 120.0))
            }),
            cos_m1: d2.map(|d2| d2 * (-0.5 + d2 * (1.0 / 24.0))),
        }
    }

    /// To first and second order, for `|ε| ≤ TINY_SHIFT`.
    #[inline(always)]
    fn tiny(e: [f64; 2]) -> Self {
        Self {
            sin: e,
            cos_m1: e.map(|e| (-0.5 * e) * e),
        }
    }
}

/// `|ε|` up to which [`Turn::tiny`] serves: `2⁻¹⁸`, where the terms it drops are below
/// `ε³/6 < 1e-17`.
const TINY_SHIFT: f64 = 1.0 / 262_144.0;

impl Trig {
    /// The functions at `q + δ` from these at `q`, by the angle-addition formulas.
    #[inline(always)]
    fn turned(&self, t: &Turn) -> Self {
        let rotate = |s: f64, c: f64, i: usize| {
            (
                (s + c * t.sin[i]) + s * t.cos_m1[i],
                (c - s * t.sin[i]) + c * t.cos_m1[i],
            )
        };
        Self::of_joints(rotate(self.s1, self.c1, 0), rotate(self.s2, self.c2, 1))
    }

    /// The functions at `q + δ` (`q_new`, as rounded): turned by [`Turn::small`] when
    /// both `|δᵢ| ≤ SMALL_SHIFT`, else afresh.
    #[inline(always)]
    fn shifted(&self, delta: [f64; 2], q_new: &Vector2<f64>) -> Self {
        if small(delta, SMALL_SHIFT) {
            self.turned(&Turn::small(delta))
        } else {
            Self::new(q_new)
        }
    }

    /// As [`shifted`](Self::shifted), by [`Turn::tiny`] for the moves `ε` of order
    /// `h² q̈` that allows.
    #[inline(always)]
    fn nudged(&self, e: [f64; 2], q_new: &Vector2<f64>) -> Self {
        if small(e, TINY_SHIFT) {
            self.turned(&Turn::tiny(e))
        } else {
            self.shifted(e, q_new)
        }
    }
}

/// Both `|δᵢ| ≤ limit` (false for NaN).
#[inline(always)]
fn small(d: [f64; 2], limit: f64) -> bool {
    d[0].abs() <= limit && d[1].abs() <= limit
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

    #[inline(always)]
    fn mass(&self, t: &Trig) -> MassBlocks<2, 1> {
        let m12 = self.m22 + self.k12 * t.c2;
        MassBlocks {
            m_r: Matrix2::new(self.m11 + 2.0 * self.k12 * t.c2, m12, m12, self.m22),
            m_rb: SMatrix::<f64, 2, 1>::new(self.k1 * t.c1 + self.k2 * t.c12, self.k2 * t.c12),
            m_bb: self.m_bb,
        }
    }

    /// `V(q, q̇)` (corrected `K₁, K₂`) and the arm's gravity torques. The velocity
    /// products are bracketed so that they wait on `q̇` through few operations (see
    /// `accelerations`).
    #[inline(always)]
    fn arm_terms(&self, t: &Trig, w: &Vector2<f64>) -> (Vector2<f64>, Vector2<f64>) {
        let k12_s2 = self.k12 * t.s2;
        let coriolis = Vector2::new(
            (-2.0 * w[0] - w[1]) * (k12_s2 * w[1]),
            k12_s2 * (w[0] * w[0]),
        );
        let g = self.paper.g;
        let gravity = Vector2::new(g * (self.k1 * t.c1 + self.k2 * t.c12), g * self.k2 * t.c12);
        (coriolis, gravity)
    }

    /// The two links' centripetal forces along the base axis, `k₁ s₁ θ̇₁²` and
    /// `k₂ s₁₂ (θ̇₁ + θ̇₂)²` (the base row's `C_br` is minus their sum).
    #[inline(always)]
    fn centripetal_lift(&self, t: &Trig, w: &Vector2<f64>) -> (f64, f64) {
        let w12 = w[0] + w[1];
        (
            (self.k1 * t.s1) * (w[0] * w[0]),
            (self.k2 * t.s12) * (w12 * w12),
        )
    }

    /// The base row: `C_br`'s velocity part (from the [`centripetal_lift`] terms
    /// `lift`), damping, spring and weight.
    ///
    /// [`centripetal_lift`]: Self::centripetal_lift
    #[inline(always)]
    fn base_terms(&self, (link1, link2): (f64, f64), s: &State<2, 1>) -> BaseBias<1> {
        BaseBias {
            coupling: Vector1::new(-link1 - link2),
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
            base: self.base_terms(self.centripetal_lift(&t, &s.qd), s),
        }
    }

    fn terms(&self, s: &State<2, 1>) -> Terms<2, 1> {
        let t = Trig::new(&s.q);
        let (coriolis, gravity) = self.arm_terms(&t, &s.qd);
        Terms {
            mass: self.mass(&t),
            arm: coriolis + gravity,
            base: self.base_terms(self.centripetal_lift(&t, &s.qd), s),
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

    /// The same arithmetic as the default, stage for stage, except for where the stages'
    /// trigonometric functions come from: see [`rk4_steps`](Self::rk4_steps). The result
    /// agrees with the default to rounding (tested in `tests/dynamics.rs`).
    fn rk4_step(&self, x: &mut State<2, 1>, tau: &SVector<f64, 2>, f_d: &SVector<f64, 1>, h: f64) {
        self.carried_step(x, Trig::new(&x.q), tau, f_d, h);
    }

    /// Carries the trigonometric functions from stage to stage and from step to step by
    /// the angle-addition formulas, so that a step needs no `sin_cos` (one every
    /// `REANCHOR` steps, and at the start). The stages' postures are `q + h q̇/2` and
    /// `q + h q̇` (shifted from `q`'s functions when the step is taken) plus the small
    /// corrections `h² q̈₁/4`, `h² q̈₂/2` and, for the next step, `h²(q̈₁ + q̈₂ + q̈₃)/6`,
    /// which each wait on one acceleration only. Agrees with `n` calls of the default to
    /// rounding (tested in `tests/dynamics.rs`).
    fn rk4_steps(
        &self,
        x: &mut State<2, 1>,
        tau: &SVector<f64, 2>,
        f_d: &SVector<f64, 1>,
        h: f64,
        n: usize,
    ) -> Result<(), NonFiniteStep<2, 1>> {
        // Each component is carried as `x + h·slope`, so once one is not finite it stays
        // so: checking the end suffices, and only a failed run is replayed, step by step,
        // to find the first bad step (the replay repeats the same arithmetic exactly).
        let start = *x;
        self.carried_steps::<false>(x, tau, f_d, h, n)?;
        if x.is_finite() {
            return Ok(());
        }
        *x = start;
        self.carried_steps::<true>(x, tau, f_d, h, n)
    }
}

/// Steps after which [`AppendixA::rk4_steps`] recomputes the trigonometric functions
/// afresh: the carried ones move off the rounded angles by about an ulp a step.
const REANCHOR: usize = 16;

impl AppendixA {
    /// `n` carried steps; with `CHECK`, stopping at the first whose result is not finite.
    #[inline(always)]
    fn carried_steps<const CHECK: bool>(
        &self,
        x: &mut State<2, 1>,
        tau: &SVector<f64, 2>,
        f_d: &SVector<f64, 1>,
        h: f64,
        n: usize,
    ) -> Result<(), NonFiniteStep<2, 1>> {
        let mut trig = Trig::new(&x.q);
        for step in 0..n {
            let last_finite = *x;
            trig = self.carried_step(x, trig, tau, f_d, h);
            if CHECK && !x.is_finite() {
                return Err(NonFiniteStep { step, last_finite });
            }
            if (step + 1) % REANCHOR == 0 {
                trig = Trig::new(&x.q);
            }
        }
        Ok(())
    }

    /// One RK4 step from `trig`, the functions at `x.q`; returns those at the new `x.q`.
    #[inline(always)]
    fn carried_step(
        &self,
        x: &mut State<2, 1>,
        trig: Trig,
        tau: &SVector<f64, 2>,
        f_d: &SVector<f64, 1>,
        h: f64,
    ) -> Trig {
        let mut stages = Stages {
            model: self,
            h,
            tau,
            f_d,
            stage: 0,
            trig: [trig; 3],
            qdd: [Vector2::zeros(); 3],
        };
        classical_step(x, h, &mut stages);
        let [a1, a2, a3] = stages.qdd;
        let end = (a1 + a2 + a3) * (h * h / 6.0);
        stages.trig[2].nudged([end[0], end[1]], &x.q)
    }
}

/// The stages of [`AppendixA`]'s RK4 step and what they share: the functions at `q`,
/// `q + h q̇/2` and `q + h q̇`, and the first three stages' joint accelerations.
struct Stages<'a> {
    model: &'a AppendixA,
    h: f64,
    tau: &'a SVector<f64, 2>,
    f_d: &'a SVector<f64, 1>,
    stage: usize,
    trig: [Trig; 3],
    qdd: [Vector2<f64>; 3],
}

impl StageRate<State<2, 1>> for Stages<'_> {
    #[inline(always)]
    fn rate(&mut self, _c: f64, y: &State<2, 1>, _k: &State<2, 1>) -> State<2, 1> {
        let (h, [a1, a2, _]) = (self.h, self.qdd);
        // Stage by stage, y.q is q + h q̇/2, q + h q̇/2 + h² q̈₁/4 and q + h q̇ + h² q̈₂/2.
        let trig = match self.stage {
            0 => {
                // The half step's turn, twice for the whole step.
                let (half, v) = (0.5 * h, y.qd);
                let d = [half * v[0], half * v[1]];
                let start = self.trig[0];
                if small(d, SMALL_SHIFT) {
                    let turn = Turn::small(d);
                    self.trig[1] = start.turned(&turn);
                    self.trig[2] = self.trig[1].turned(&turn);
                } else {
                    self.trig[1] = Trig::new(&(y.q + v * half));
                    self.trig[2] = Trig::new(&(y.q + v * h));
                }
                start
            }
            1 => self.trig[1],
            2 => self.trig[1].nudged([0.25 * h * h * a1[0], 0.25 * h * h * a1[1]], &y.q),
            _ => self.trig[2].nudged([0.5 * h * h * a2[0], 0.5 * h * h * a2[1]], &y.q),
        };
        let a = self.model.accelerations(&trig, y, self.tau, self.f_d);
        if let Some(slot) = self.qdd.get_mut(self.stage) {
            *slot = a.qdd;
        }
        self.stage += 1;
        State {
            q: y.qd,
            xb: y.xbd,
            qd: a.qdd,
            xbd: a.xbdd,
        }
    }
}

impl AppendixA {
    /// Forward dynamics with the posture's trigonometric functions given, by the adjugate
    /// of the 3×3 mass matrix: one division. Written for latency, because an RK4 step is a
    /// chain of four of these: everything that depends on the posture alone (the
    /// cofactors, `1/det M`, gravity and spring) is formed apart from the velocity terms,
    /// which then pass through few operations (the bracketing below fixes the order).
    #[inline(always)]
    fn accelerations(
        &self,
        trig: &Trig,
        s: &State<2, 1>,
        tau: &SVector<f64, 2>,
        f_d: &SVector<f64, 1>,
    ) -> Accelerations<2, 1> {
        let p = self.posture(trig);
        let (coriolis, gravity) = self.arm_terms(trig, &s.qd);
        let lift = self.centripetal_lift(trig, &s.qd);
        let base = self.base_terms(lift, s);
        // The right-hand side τ − bias, posture part first; the base row takes the two
        // lift terms one at a time rather than their sum, one operation shorter.
        let r1 = (tau[0] - gravity[0]) - coriolis[0];
        let r2 = (tau[1] - gravity[1]) - coriolis[1];
        let rb =
            (((f_d[0] - base.gravity[0] - base.stiffness[0]) - base.damping[0]) + lift.0) + lift.1;
        let [[c11, c12, c1b], [_, c22, c2b], [_, _, cbb]] = p.cofactors;
        Accelerations {
            qdd: Vector2::new(
                ((c11 * r1 + c12 * r2) + c1b * rb) * p.inv_det,
                ((c12 * r1 + c22 * r2) + c2b * rb) * p.inv_det,
            ),
            xbdd: Vector1::new(((c1b * r1 + c2b * r2) + cbb * rb) * p.inv_det),
        }
    }

    /// The posture-only part of [`accelerations`](Self::accelerations): the cofactors of
    /// the mass matrix and `1/det M`.
    #[inline(always)]
    fn posture(&self, t: &Trig) -> Posture {
        let m = self.mass(t);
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

/// The mass matrix's cofactors and `1/det M` at one posture.
struct Posture {
    cofactors: [[f64; 3]; 3],
    inv_det: f64,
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
