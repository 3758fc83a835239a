//! World-frame tip tracking for planar arms: the tip follows the desired path in the world
//! frame, using the measured base displacement, rather than following the desired joint
//! angles on a base that moves.
//!
//! The desired tip is where the desired joint angles put it on a base at rest at `x_b = 0`
//! (what the test bed scores against). Each sample, damped least squares (DLS) inverse
//! kinematics on the measured base finds the joint reference that puts the tip there,
//! `q_r = q_d + Δq`, with `Δq = Jᵀ(JJᵀ + λ²I)⁻¹ (p_d − p(q_r, x_b))` iterated from the last
//! sample's `q_r` (shifted by the change of `q_d`; from `q_d` on the first sample), and
//! the joint rate reference `q̇_r = q̇_d + Jᵀ(JJᵀ + λ²I)⁻¹ (ṗ_d − ṗ_base − J q̇_d)` (the tip
//! velocity the base's motion gives subtracted, `J` at `(q_r, x_b)`): both references are
//! corrections of the desired joint motion, to which they return as `λ` grows. The damping factor is variable (singularity robust):
//! `λ² = λ_max² (1 − (σ_min/σ₀)²)` when the smallest singular value `σ_min` of the tip
//! Jacobian `J` is below `σ₀`, else zero. The joints then track `(q_r, q̇_r, q̈_r)` through
//! the composite controller (eq. 19 by the torque of eq. 9), `q̈_r` being `q̈_d` plus the
//! backward difference of the rate correction over the sample.
//!
//! On a straight arm (the paper's circle, at full reach) the base pushes the tip past the
//! reach: the solve then bends the elbow to pull it back, which only a warm start can find
//! (at `q₂ = 0` the Jacobian has no radial direction).
//!
//! **Yielding the task** ([`WorldTipTracking::with_correction_budget`]). Where the base
//! moves more than the arm can counter (the world target leaves the workspace, or passes
//! near the shoulder), the solve follows the target around and the joints wind up by whole
//! turns, driving the base through their reactions. The correction `Δq` is therefore scaled
//! (every joint by one factor, so its direction is kept, and the rate correction by the
//! same factor) to at most the correction budget: below it the tip is held exactly, above
//! it the arm tracks the desired joint motion plus the budget's share of the correction.
//! The scaling holds no state, so there is nothing to wind up.

use super::{Command, CompositeController, ControlOutput, Controller, Measurement};
use super::{Stabilizer, TrackingController};
use crate::control::ControlError;
use crate::error::{ParameterError, check};
use crate::linalg::{Ldlt, ldlt, symmetric_eigenvalues};
use crate::model::DynamicsError;
use crate::model::{BaseManipulator, State, TipKinematics};
use crate::reference::Reference;
use nalgebra::{SMatrix, SVector};

/// The default [`WorldTipTracking::with_correction_budget`] (rad).
pub const DEFAULT_CORRECTION_BUDGET: f64 = 0.3;

/// The DLS options of [`WorldTipTracking`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampedLeastSquares {
    /// The largest damping factor `λ_max` (m), at a singularity.
    pub lambda_max: f64,
    /// The smallest singular value `σ₀` (m/rad) below which damping starts.
    pub sigma0: f64,
    /// Newton–DLS iterations per sample.
    pub iterations: usize,
}

impl Default for DampedLeastSquares {
    fn default() -> Self {
        Self {
            lambda_max: 0.005,
            sigma0: 0.05,
            iterations: 3,
        }
    }
}

impl DampedLeastSquares {
    /// Check the options (errors name the field).
    pub(crate) fn validate(&self) -> Result<(), ParameterError> {
        check::positive("DampedLeastSquares::lambda_max (m)", self.lambda_max)?;
        check::positive("DampedLeastSquares::sigma0 (m/rad)", self.sigma0)?;
        if self.iterations == 0 {
            return Err(ParameterError {
                name: "DampedLeastSquares::iterations",
                value: 0.0,
                expected: "at least 1",
            });
        }
        Ok(())
    }

    /// `λ²` for a Jacobian whose `JJᵀ` is `jjt` (any task dimension `M`): from its
    /// smallest eigenvalue `σ_min²`.
    pub fn damping_squared<const M: usize>(&self, jjt: &SMatrix<f64, M, M>) -> f64 {
        // σ_min > σ₀ exactly when JJᵀ − σ₀²I is positive definite: a factorization that
        // succeeds proves that no damping is due, without the eigenvalues.
        let s0 = self.sigma0 * self.sigma0;
        if ldlt(&(jjt - SMatrix::<f64, M, M>::identity() * s0)).is_some() {
            return 0.0;
        }
        let s2 = symmetric_eigenvalues(jjt)[0].max(0.0);
        let r = s2 / (self.sigma0 * self.sigma0);
        if r < 1.0 {
            self.lambda_max * self.lambda_max * (1.0 - r)
        } else {
            0.0
        }
    }

    /// `Jᵀ(JJᵀ + λ²I)⁻¹ v` with the variable `λ`, for a task of `M` rows.
    pub fn solve<const M: usize, const N: usize>(
        &self,
        j: &SMatrix<f64, M, N>,
        v: &SVector<f64, M>,
    ) -> Result<SVector<f64, N>, ControlError> {
        Ok(self.factor(j)?.solve(v))
    }

    /// The damped inverse `Jᵀ(JJᵀ + λ²I)⁻¹` of `j`, factored once for several right-hand
    /// sides (a rate and an acceleration on the same Jacobian).
    pub fn factor<const M: usize, const N: usize>(
        &self,
        j: &SMatrix<f64, M, N>,
    ) -> Result<DampedInverse<M, N>, ControlError> {
        let jjt = j * j.transpose();
        let l2 = self.damping_squared(&jjt);
        let m = jjt + SMatrix::<f64, M, M>::identity() * l2;
        let f = ldlt(&m).ok_or(DynamicsError::Singular {
            what: "damped tip Jacobian JJᵀ + λ²I",
        })?;
        Ok(DampedInverse {
            jt: j.transpose(),
            factor: f,
        })
    }
}

/// `Jᵀ(JJᵀ + λ²I)⁻¹` of one Jacobian, factored ([`DampedLeastSquares::factor`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampedInverse<const M: usize, const N: usize> {
    jt: SMatrix<f64, N, M>,
    factor: Ldlt<M>,
}

impl<const M: usize, const N: usize> DampedInverse<M, N> {
    /// `Jᵀ(JJᵀ + λ²I)⁻¹ v`.
    pub fn solve(&self, v: &SVector<f64, M>) -> SVector<f64, N> {
        self.jt * self.factor.solve(v)
    }
}

/// The tip Jacobian `∂p/∂q` (2×N) at `(q, x_b)`: column `j` is the tip velocity for a unit
/// rate of joint `j` (exact, the tip velocity being linear in the rates).
pub fn tip_jacobian<M, const N: usize, const P: usize>(
    model: &M,
    q: &SVector<f64, N>,
    xb: &SVector<f64, P>,
) -> SMatrix<f64, 2, N>
where
    M: TipKinematics<N, P> + ?Sized,
{
    let mut j = SMatrix::<f64, 2, N>::zeros();
    for c in 0..N {
        let mut s = State::at_rest(*q, *xb);
        s.qd[c] = 1.0;
        j.set_column(c, &model.tip(&s).velocity);
    }
    j
}

/// World-frame tip tracking (module docs): DLS inverse kinematics on the measured base,
/// then the composite controller on the joint reference it gives. Its step allocates
/// nothing.
#[derive(Debug, Clone)]
pub struct WorldTipTracking<M, T, const N: usize, const P: usize> {
    /// The joint-space controller that tracks the world-frame joint reference.
    inner: CompositeController<M, T, N, P>,
    dls: DampedLeastSquares,
    /// The largest joint correction `‖q_r − q_d‖∞` (rad) before the task yields.
    correction_budget: f64,
    /// The last sample's `(q_d, q_r)`: the next solve starts from `q_r` shifted by the
    /// reference's change, so that a bent elbow the solve found is kept (from a straight
    /// arm, the Jacobian's missing direction cannot be found by Newton steps).
    previous: Option<Previous<N>>,
}

/// What the next sample's solve starts from.
#[derive(Debug, Clone, Copy)]
struct Previous<const N: usize> {
    t: f64,
    q_d: SVector<f64, N>,
    qd_d: SVector<f64, N>,
    q_r: SVector<f64, N>,
    qd_r: SVector<f64, N>,
}

impl<M, T, const N: usize, const P: usize> WorldTipTracking<M, T, N, P>
where
    M: BaseManipulator<N, P> + TipKinematics<N, P>,
    T: TrackingController<N>,
{
    /// A controller on `model` with tracking law `tracking`, stabilizer `stabilizer` and
    /// DLS options `dls` (errors name a bad option).
    pub fn new(
        model: M,
        tracking: T,
        stabilizer: Stabilizer<N, P>,
        dls: DampedLeastSquares,
    ) -> Result<Self, ParameterError> {
        dls.validate()?;
        Ok(Self {
            inner: CompositeController::new(model, tracking, stabilizer),
            dls,
            correction_budget: DEFAULT_CORRECTION_BUDGET,
            previous: None,
        })
    }

    /// The same controller with the world-frame correction bounded by `budget` (rad, `> 0`
    /// or `+∞` for the unbounded task): `‖q_r − q_d‖∞ ≤ budget` (module docs: yielding the
    /// task). Default [`DEFAULT_CORRECTION_BUDGET`]: a base excursion the arm counters by
    /// less is held exactly.
    pub fn with_correction_budget(mut self, budget: f64) -> Result<Self, ParameterError> {
        check::positive_or_infinite("WorldTipTracking correction budget (rad)", budget)?;
        self.correction_budget = budget;
        Ok(self)
    }

    /// The joint reference `q_d + s Δq` for the solve's `q = q_d + Δq` and the rate of the
    /// scaled correction, from the solve's rate correction `Δq̇`: within the budget `q` and
    /// `Δq̇` themselves; else `s = budget / |Δq_k|` (`k` the joint of the largest
    /// correction) and the rate `s Δq̇ + ṡ Δq`, `ṡ = −s sgn(Δq_k) Δq̇_k / |Δq_k|`, so that
    /// the rate reference is the position reference's derivative (the bound joint's
    /// reference rests at the budget instead of running past it).
    fn yielded(
        &self,
        q_d: &SVector<f64, N>,
        q: &SVector<f64, N>,
        rate: &SVector<f64, N>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        let correction = q - q_d;
        let k = correction.iamax();
        let peak = correction[k].abs();
        if peak <= self.correction_budget {
            return (*q, *rate);
        }
        let share = self.correction_budget / peak;
        let share_rate = -share * correction[k].signum() * rate[k] / peak;
        (
            q_d + correction * share,
            rate * share + correction * share_rate,
        )
    }

    /// The joint reference that puts the tip, on the base at `xb` moving at `xbd`, where
    /// `reference` puts it on a base at rest at zero; the DLS iterations start from `start`
    /// (`reference.q` for a cold start). The correction is scaled to the correction budget
    /// (module docs).
    pub fn world_reference(
        &self,
        reference: &Reference<N>,
        xb: &SVector<f64, P>,
        xbd: &SVector<f64, P>,
        start: &SVector<f64, N>,
    ) -> Result<Reference<N>, ControlError> {
        let model = &self.inner.model;
        let desired = model.tip(&State {
            q: reference.q,
            xb: SVector::zeros(),
            qd: reference.qd,
            xbd: SVector::zeros(),
        });
        let mut q = *start;
        for _ in 0..self.dls.iterations {
            let j = tip_jacobian(model, &q, xb);
            let p = model.tip(&State::at_rest(q, *xb)).position;
            q += self.dls.solve(&j, &(desired.position - p))?;
        }
        let j = tip_jacobian(model, &q, xb);
        let base_velocity = model
            .tip(&State {
                q,
                xb: *xb,
                qd: SVector::zeros(),
                xbd: *xbd,
            })
            .velocity;
        // The correction to the desired joint rates, not a least-norm rate: where the arm is
        // redundant for the tip (a straight arm), the minimum-norm rate would move joints
        // the position reference holds, and the two references would disagree.
        let rate = self
            .dls
            .solve(&j, &(desired.velocity - base_velocity - j * reference.qd))?;
        let (q, rate) = self.yielded(&reference.q, &q, &rate);
        let r = Reference {
            q,
            qd: reference.qd + rate,
            qdd: reference.qdd,
        };
        r.check()?;
        Ok(r)
    }
}

impl<M, T, const N: usize, const P: usize> Controller<N, P> for WorldTipTracking<M, T, N, P>
where
    M: BaseManipulator<N, P> + TipKinematics<N, P>,
    T: TrackingController<N>,
{
    type Diagnostics = ControlOutput<N, P>;

    fn control(
        &mut self,
        t: f64,
        measurement: &Measurement<N, P>,
        reference: &Reference<N>,
    ) -> Result<Command<N, ControlOutput<N, P>>, ControlError> {
        let state = measurement.state()?;
        reference.check()?;
        let start = match &self.previous {
            Some(p) => p.q_r + (reference.q - p.q_d),
            None => reference.q,
        };
        let mut r = self.world_reference(reference, &state.xb, &state.xbd, &start)?;
        // The correction's acceleration, by a backward difference of the rate correction
        // over the sample (the DLS gives rates and positions only).
        if let Some(p) = &self.previous {
            let dt = t - p.t;
            if dt > 0.0 {
                r.qdd += ((r.qd - reference.qd) - (p.qd_r - p.qd_d)) / dt;
            }
        }
        self.previous = Some(Previous {
            t,
            q_d: reference.q,
            qd_d: reference.qd,
            q_r: r.q,
            qd_r: r.qd,
        });
        let out = self.inner.step_monitored(&state, &r)?;
        Ok(Command {
            tau: out.tau,
            diagnostics: out,
        })
    }

    fn reset(&mut self) {
        self.previous = None;
        self.inner.reset();
    }

    /// The inner stabilizer's achieved damping where its authority was least.
    fn damping_report(&self) -> Option<super::DampingReport> {
        self.inner.damping_report()
    }
}
