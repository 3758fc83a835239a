//! RK4 for the closed form of Appendix A with the trigonometric functions carried from
//! stage to stage and from step to step by the angle-addition formulas, so that a step
//! needs no `sin_cos` (one every [`REANCHOR`] steps, and at the start). Built from the
//! model's public terms ([`AppendixA::forward_dynamics_at`]), so it integrates exactly
//! the dynamics the model states.

use super::stepper::{NonFiniteStep, PlantStepper};
use crate::integrate::{OdeState, StageRate, classical_step};
use crate::model::{AppendixA, PostureTrig, State};
use nalgebra::{SVector, Vector2};

/// The carried-trigonometry RK4 stepper of [`AppendixA`]. Its steps equal classical RK4's
/// ([`Rk4Stepper`](super::Rk4Stepper)) to rounding.
///
/// The stages' postures are `q + h q̇/2` and `q + h q̇` (turned from `q`'s functions when
/// the step is taken) plus the small corrections `h² q̈₁/4`, `h² q̈₂/2` and, for the next
/// step, `h²(q̈₁ + q̈₂ + q̈₃)/6`, which each wait on one acceleration only.
///
/// It keeps the functions it ended a call with, and the posture they belong to: a call
/// that starts where the last one ended (the same angles, bit for bit) carries on from
/// them, so that calls of one step each (a loop whose torque changes every plant step)
/// compute exactly what one call of many steps would.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CarriedTrigRk4 {
    carried: Option<Carried>,
}

/// The functions a call ended with: the posture's angles (bits), the functions, and the
/// steps taken since they were last computed afresh.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Carried {
    q: [u64; 2],
    trig: PostureTrig,
    since_anchor: usize,
}

impl CarriedTrigRk4 {
    /// A stepper with nothing carried yet.
    pub const fn new() -> Self {
        Self { carried: None }
    }

    /// The functions to start from at `q`: the carried ones if they belong to `q`.
    fn start(&self, q: &Vector2<f64>) -> (PostureTrig, usize) {
        match self.carried {
            Some(c) if c.q == [q[0].to_bits(), q[1].to_bits()] => (c.trig, c.since_anchor),
            _ => (PostureTrig::new(q), 0),
        }
    }
}

/// Steps after which the functions are computed afresh: the carried ones move off the
/// rounded angles by about an ulp a step.
pub const REANCHOR: usize = 16;

impl PlantStepper<AppendixA, 2, 1> for CarriedTrigRk4 {
    fn steps<F: Fn(f64) -> SVector<f64, 1>>(
        &mut self,
        plant: &AppendixA,
        x: &mut State<2, 1>,
        t: f64,
        tau: &SVector<f64, 2>,
        f_d: &F,
        h: f64,
        n: usize,
    ) -> Result<(), NonFiniteStep<2, 1>> {
        // Each component is carried as `x + h·slope`, so once one is not finite it stays
        // so: checking the end suffices, and only a failed run is replayed, step by step,
        // to find the first bad step (the replay repeats the same arithmetic exactly).
        let start = *x;
        let from = self.start(&x.q);
        let run = Run { plant, tau, f_d, h };
        let (trig, since_anchor) = run.steps::<false>(x, t, n, from)?;
        if x.is_finite() {
            self.carried = Some(Carried {
                q: [x.q[0].to_bits(), x.q[1].to_bits()],
                trig,
                since_anchor,
            });
            return Ok(());
        }
        self.carried = None;
        *x = start;
        run.steps::<true>(x, t, n, from).map(|_| ())
    }
}

/// One held-input run of steps.
struct Run<'a, F> {
    plant: &'a AppendixA,
    tau: &'a SVector<f64, 2>,
    f_d: &'a F,
    h: f64,
}

impl<F: Fn(f64) -> SVector<f64, 1>> Run<'_, F> {
    /// `n` carried steps from time `t`, from the functions `trig` at `x.q` computed
    /// afresh `since` steps ago; with `CHECK`, stopping at the first whose result is not
    /// finite. Returns the functions at the end and the steps since they were fresh.
    #[inline(always)]
    fn steps<const CHECK: bool>(
        &self,
        x: &mut State<2, 1>,
        t: f64,
        n: usize,
        (mut trig, mut since): (PostureTrig, usize),
    ) -> Result<(PostureTrig, usize), NonFiniteStep<2, 1>> {
        for step in 0..n {
            let last_finite = *x;
            trig = self.step(x, t + step as f64 * self.h, trig);
            if CHECK && !x.is_finite() {
                return Err(NonFiniteStep { step, last_finite });
            }
            since += 1;
            if since == REANCHOR {
                trig = PostureTrig::new(&x.q);
                since = 0;
            }
        }
        Ok((trig, since))
    }

    /// One RK4 step from `trig`, the functions at `x.q`; returns those at the new `x.q`.
    #[inline(always)]
    fn step(&self, x: &mut State<2, 1>, t: f64, trig: PostureTrig) -> PostureTrig {
        let mut stages = Stages {
            run: self,
            t,
            stage: 0,
            trig: [trig; 3],
            qdd: [Vector2::zeros(); 3],
        };
        classical_step(x, self.h, &mut stages);
        let [a1, a2, a3] = stages.qdd;
        let end = (a1 + a2 + a3) * (self.h * self.h / 6.0);
        nudged(&stages.trig[2], [end[0], end[1]], &x.q)
    }
}

/// The stages of one step and what they share: the functions at `q`, `q + h q̇/2` and
/// `q + h q̇`, and the first three stages' joint accelerations.
struct Stages<'a, 'b, F> {
    run: &'b Run<'a, F>,
    t: f64,
    stage: usize,
    trig: [PostureTrig; 3],
    qdd: [Vector2<f64>; 3],
}

impl<F: Fn(f64) -> SVector<f64, 1>> StageRate<State<2, 1>> for Stages<'_, '_, F> {
    #[inline(always)]
    fn rate(&mut self, c: f64, y: &State<2, 1>, _k: &State<2, 1>) -> State<2, 1> {
        let (h, [a1, a2, _]) = (self.run.h, self.qdd);
        // Stage by stage, y.q is q + h q̇/2, q + h q̇/2 + h² q̈₁/4 and q + h q̇ + h² q̈₂/2.
        let trig = match self.stage {
            0 => {
                // The half step's turn, twice for the whole step.
                let (half, v) = (0.5 * h, y.qd);
                let d = [half * v[0], half * v[1]];
                let start = self.trig[0];
                if small(d, SMALL_SHIFT) {
                    let turn = Turn::small(d);
                    self.trig[1] = turned(&start, &turn);
                    self.trig[2] = turned(&self.trig[1], &turn);
                } else {
                    self.trig[1] = PostureTrig::new(&(y.q + v * half));
                    self.trig[2] = PostureTrig::new(&(y.q + v * h));
                }
                start
            }
            1 => self.trig[1],
            2 => nudged(
                &self.trig[1],
                [0.25 * h * h * a1[0], 0.25 * h * h * a1[1]],
                &y.q,
            ),
            _ => nudged(
                &self.trig[2],
                [0.5 * h * h * a2[0], 0.5 * h * h * a2[1]],
                &y.q,
            ),
        };
        let f_d = (self.run.f_d)(self.t + c * h);
        let a = self
            .run
            .plant
            .forward_dynamics_at(&trig, y, self.run.tau, &f_d);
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

/// `|δ|` up to which [`Turn::small`] serves: `2⁻⁹`, the half step's move `h q̇/2` at
/// 39 rad/s for `h = 1e-4 s`. There the truncated series err by under
/// `δ⁶/720 < 1e-19` (relative `δ⁶/5040` for `sin δ`).
const SMALL_SHIFT: f64 = 1.0 / 512.0;

/// `|ε|` up to which [`Turn::tiny`] serves: `2⁻¹⁸`, where the terms it drops are below
/// `ε³/6 < 1e-17`.
const TINY_SHIFT: f64 = 1.0 / 262_144.0;

/// `sin δ` and `cos δ − 1` of both joints' moves: what [`turned`] rotates by.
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

/// The functions at `q + δ` from those at `q`, by the angle-addition formulas.
#[inline(always)]
fn turned(f: &PostureTrig, t: &Turn) -> PostureTrig {
    let rotate = |s: f64, c: f64, i: usize| {
        (
            (s + c * t.sin[i]) + s * t.cos_m1[i],
            (c - s * t.sin[i]) + c * t.cos_m1[i],
        )
    };
    PostureTrig::of_joints(rotate(f.s1, f.c1, 0), rotate(f.s2, f.c2, 1))
}

/// The functions at `q + δ` (`q_new`, as rounded): turned by [`Turn::small`] when both
/// `|δᵢ| ≤ SMALL_SHIFT`, else afresh.
#[inline(always)]
fn shifted(f: &PostureTrig, delta: [f64; 2], q_new: &Vector2<f64>) -> PostureTrig {
    if small(delta, SMALL_SHIFT) {
        turned(f, &Turn::small(delta))
    } else {
        PostureTrig::new(q_new)
    }
}

/// As [`shifted`], by [`Turn::tiny`] for the moves `ε` of order `h² q̈` that allows.
#[inline(always)]
fn nudged(f: &PostureTrig, e: [f64; 2], q_new: &Vector2<f64>) -> PostureTrig {
    if small(e, TINY_SHIFT) {
        turned(f, &Turn::tiny(e))
    } else {
        shifted(f, e, q_new)
    }
}

/// Both `|δᵢ| ≤ limit` (false for NaN).
#[inline(always)]
fn small(d: [f64; 2], limit: f64) -> bool {
    d[0].abs() <= limit && d[1].abs() <= limit
}
