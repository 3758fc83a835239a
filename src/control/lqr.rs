//! A full-state LQR on the coupled model linearized about the reference posture: the peer a
//! control engineer would pick instead of the two-time-scale design.
//!
//! Through the linearizing torque of eq. (9) the joints obey `q̈ = u` exactly; with
//! `u = q̈_d + v` and the base measured from the slow manifold of the reference,
//! `η = x_b − x̄_b(q_d, q̇_d, q̈_d)` (eq. 22), the linear model about the reference is
//!
//! ```text
//! d/dt [q̃; q̃̇; η; η̇] = [0 I 0 0; 0 0 0 0; 0 0 0 I; 0 0 −K̄^cl −M̄_bb⁻¹C_b] [q̃; q̃̇; η; η̇]
//!                        + [0; I; 0; H̄^a] v,                 q̃ = q − q_d,
//! ```
//!
//! (eqs. 12, 15 and 26 in physical time, with `C_b`). The joint block is a double
//! integrator, stabilizable wherever the base's input matrix `H̄^a` vanishes (a straight arm
//! along the base's motion); the base block is then left to its own damping `C_b`, which
//! must be positive there for the Riccati equation to have a stabilizing solution.
//! `v = −K z` with `K` from the CARE (`crate::linalg::lqr`); `η̇` is taken as the
//! measured `ẋ_b` (the manifold's rate neglected, as the linearization about a fixed
//! reference neglects it).
//!
//! The discrete variant ([`FullStateLqr::discrete`]) designs the same law at the loop's
//! sample time `T`: the linear model is discretized with the command held over the sample
//! (zero-order hold, `Φ = e^{AT}`, `Γ = ∫₀ᵀ e^{As} ds B`) and the gain comes from the DARE
//! with the same `Q`, `R` (a sum over samples of the continuous integrand, so that the
//! discrete gain tends to the continuous one as `T → 0`).

use super::stabilizer::{DEFAULT_MOTION_BUDGET, motion_bound};
use super::{Command, ControlOutput, Controller, DampingReport, Measurement};
use crate::control::ControlError;
use crate::error::{ParameterError, check};
use crate::inverse::FeedbackLinearization;
use crate::linalg::ldlt;
use crate::model::BaseManipulator;
use crate::model::DynamicsError;
use crate::perturbation::SlowFast;
use crate::reference::Reference;
use nalgebra::{DMatrix, SMatrix, SVector};

/// The weights of [`FullStateLqr`]: `Q = diag(joint·I, joint_rate·I, base·I, base_rate·I)`
/// on `[q̃, q̃̇, η, η̇]`, `R = input·I` on `v` (rad/s²).
///
/// With `base = base_rate = 0` the joint law is a PD with `ω = (joint/input)^{1/4}`,
/// `2ζω = √(joint_rate/input + 2ω²)`: `joint = 4096`, `joint_rate = 128`, `input = 1` is
/// `Pd::from_poles(8.0, 1.0)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullStateWeights {
    /// Weight on the joint errors (1/rad²).
    pub joint: f64,
    /// Weight on the joint rate errors (s²/rad²).
    pub joint_rate: f64,
    /// Weight on the base's offset from the slow manifold (1/m² for a translation).
    pub base: f64,
    /// Weight on the base rate.
    pub base_rate: f64,
    /// Weight on the joint-acceleration input (s⁴/rad²).
    pub input: f64,
}

impl FullStateWeights {
    /// Joint weights as for a critically damped PD of bandwidth `omega` (rad/s), with base
    /// weights `base` and `base_rate`, `input = 1`.
    pub fn new(omega: f64, base: f64, base_rate: f64) -> Result<Self, ParameterError> {
        check::positive("FullStateWeights::new omega (rad/s)", omega)?;
        let w2 = omega * omega;
        let w = Self {
            joint: w2 * w2,
            joint_rate: 2.0 * w2,
            base,
            base_rate,
            input: 1.0,
        };
        w.validate()?;
        Ok(w)
    }

    /// Check every weight (non-negative, the input weight positive).
    pub(crate) fn validate(&self) -> Result<(), ParameterError> {
        check::non_negative("FullStateWeights::joint", self.joint)?;
        check::non_negative("FullStateWeights::joint_rate", self.joint_rate)?;
        check::non_negative("FullStateWeights::base", self.base)?;
        check::non_negative("FullStateWeights::base_rate", self.base_rate)?;
        check::positive("FullStateWeights::input", self.input)?;
        Ok(())
    }
}

/// The LQR gain, split by state block: `v = −(K_q q̃ + K_v q̃̇ + K_η η + K_η̇ η̇)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullStateGain<const N: usize, const P: usize> {
    /// On the joint errors.
    pub k_q: SMatrix<f64, N, N>,
    /// On the joint rate errors.
    pub k_qd: SMatrix<f64, N, N>,
    /// On `η`.
    pub k_eta: SMatrix<f64, N, P>,
    /// On `η̇`.
    pub k_etad: SMatrix<f64, N, P>,
}

/// The full-state LQR controller with the eq. (9) feedforward, rescheduled when the
/// reference posture changes. The gains of the postures given to
/// [`with_schedule`](Self::with_schedule) are designed beforehand, and a step at one of
/// them allocates nothing; at any other posture the Riccati equation is solved on the spot
/// (dense matrices: that step allocates) and kept until `q_d` changes bit for bit.
#[derive(Debug, Clone)]
pub struct FullStateLqr<M, const N: usize, const P: usize> {
    /// The controller's model of the plant.
    model: M,
    weights: FullStateWeights,
    /// `Some(T)`: the gain is the discrete LQR's at sample time `T` (s).
    sample_time: Option<f64>,
    /// Gains designed beforehand, by posture.
    schedule: Vec<(SVector<f64, N>, FullStateGain<N, P>)>,
    scheduled: Option<(SVector<f64, N>, FullStateGain<N, P>)>,
    /// The joint-motion budget on the base feedback `u_f` (rad), as
    /// [`Stabilizer::with_motion_budget`](super::Stabilizer::with_motion_budget).
    motion_budget: f64,
    /// The sum of the base feedback's shares let through, and the samples.
    share_sum: f64,
    samples: usize,
}

impl<M: BaseManipulator<N, P>, const N: usize, const P: usize> FullStateLqr<M, N, P> {
    /// A controller on `model` with `weights` (errors name a bad weight).
    pub fn new(model: M, weights: FullStateWeights) -> Result<Self, ParameterError> {
        weights.validate()?;
        Ok(Self {
            model,
            weights,
            sample_time: None,
            schedule: Vec::new(),
            scheduled: None,
            motion_budget: DEFAULT_MOTION_BUDGET,
            share_sum: 0.0,
            samples: 0,
        })
    }

    /// The same controller with joint-motion budget `budget` (rad) on its base feedback
    /// `v_η = −(K_η η + K_η̇ η̇)`, scaled down as a whole to at most `ω₁² · budget` (why: see
    /// [`Stabilizer::with_motion_budget`](super::Stabilizer::with_motion_budget)); the default is
    /// [`DEFAULT_MOTION_BUDGET`](super::DEFAULT_MOTION_BUDGET), `+∞` gives the plain LQR.
    /// Errors name a budget that is not positive.
    pub fn with_motion_budget(mut self, budget: f64) -> Result<Self, ParameterError> {
        check::positive_or_infinite("FullStateLqr motion_budget (rad)", budget)?;
        self.motion_budget = budget;
        Ok(self)
    }

    /// The least damping ratio of the closed-loop poles of the linear model about `q_d`
    /// under the gain there: the damping the law achieves on the base modes (the joints'
    /// poles are the tracking law's, better damped). Errors as [`gain_at`](Self::gain_at).
    pub fn achieved_damping(&self, q_d: &SVector<f64, N>) -> Result<f64, ControlError> {
        let (mut a, b) = self.linear_model(q_d)?;
        let g = self.gain_at(q_d)?;
        let n = 2 * (N + P);
        let k = DMatrix::from_fn(N, n, |i, j| {
            if j < N {
                g.k_q[(i, j)]
            } else if j < 2 * N {
                g.k_qd[(i, j - N)]
            } else if j < 2 * N + P {
                g.k_eta[(i, j - 2 * N)]
            } else {
                g.k_etad[(i, j - 2 * N - P)]
            }
        });
        a -= &b * k;
        Ok(crate::linalg::eigenvalues(&a)
            .iter()
            .map(|l| {
                if l.norm() > 0.0 {
                    -l.re / l.norm()
                } else {
                    0.0
                }
            })
            .fold(f64::INFINITY, f64::min))
    }

    /// Design the gains at `postures` now (the distinct postures of a step reference, say),
    /// so that the steps at them allocate nothing. Errors as [`gain_at`](Self::gain_at).
    pub fn with_schedule(mut self, postures: &[SVector<f64, N>]) -> Result<Self, ControlError> {
        for q in postures {
            let g = self.gain_at(q)?;
            self.schedule.push((*q, g));
        }
        Ok(self)
    }

    /// The discrete LQR at the loop's sample time `sample_time` (s): the gain minimizes the
    /// sampled cost on the zero-order-hold discretization of the linear model (module docs).
    /// Errors name a bad weight or a non-positive sample time.
    pub fn discrete(
        model: M,
        weights: FullStateWeights,
        sample_time: f64,
    ) -> Result<Self, ParameterError> {
        check::positive("FullStateLqr::discrete sample_time (s)", sample_time)?;
        let mut c = Self::new(model, weights)?;
        c.sample_time = Some(sample_time);
        Ok(c)
    }

    /// The sample time of a discrete design (`None` for the continuous one).
    pub fn sample_time(&self) -> Option<f64> {
        self.sample_time
    }

    /// The zero-order-hold discretization `(Φ, Γ)` of [`linear_model`](Self::linear_model)
    /// about `q_d` over `sample_time` (s).
    pub fn discrete_model(
        &self,
        q_d: &SVector<f64, N>,
        sample_time: f64,
    ) -> Result<(DMatrix<f64>, DMatrix<f64>), ControlError> {
        let (a, b) = self.linear_model(q_d)?;
        crate::linalg::zoh(&a, &b, sample_time).map_err(|source| ControlError::Matrix {
            what: "zero-order-hold discretization of the linear model",
            source,
        })
    }

    /// The linear model `(A, B)` about posture `q_d` (the module docs' matrices).
    pub fn linear_model(
        &self,
        q_d: &SVector<f64, N>,
    ) -> Result<(DMatrix<f64>, DMatrix<f64>), ControlError> {
        DynamicsError::check_finite("reference q_d", q_d.iter())?;
        let zero = SVector::<f64, N>::zeros();
        let sf = SlowFast::new(&self.model, q_d, &zero, &zero)?;
        let m_bb = self.model.mass_blocks(q_d, &SVector::zeros()).m_bb;
        let c = ldlt(&m_bb)
            .ok_or(DynamicsError::Singular {
                what: "base mass block M_bb",
            })?
            .solve(self.model.base_damping());
        let n = 2 * (N + P);
        let mut a = DMatrix::zeros(n, n);
        let mut b = DMatrix::zeros(n, N);
        for i in 0..N {
            a[(i, N + i)] = 1.0;
            b[(N + i, i)] = 1.0;
        }
        let (e, ed) = (2 * N, 2 * N + P);
        for i in 0..P {
            a[(e + i, ed + i)] = 1.0;
            for j in 0..P {
                a[(ed + i, e + j)] = -sf.k_cl[(i, j)];
                a[(ed + i, ed + j)] = -c[(i, j)];
            }
            for j in 0..N {
                b[(ed + i, j)] = sf.h_a[(i, j)];
            }
        }
        Ok((a, b))
    }

    /// The LQR gain about posture `q_d` (from the CARE, or the DARE for a discrete design).
    /// Errors with [`DynamicsError::Singular`] if the Riccati equation has no stabilizing
    /// solution (an undamped base where `H̄^a` vanishes).
    pub fn gain_at(&self, q_d: &SVector<f64, N>) -> Result<FullStateGain<N, P>, ControlError> {
        let (a, b) = match self.sample_time {
            None => self.linear_model(q_d)?,
            Some(t) => self.discrete_model(q_d, t)?,
        };
        let w = &self.weights;
        let n = 2 * (N + P);
        let q = DMatrix::from_fn(n, n, |i, j| {
            if i != j {
                0.0
            } else if i < N {
                w.joint
            } else if i < 2 * N {
                w.joint_rate
            } else if i < 2 * N + P {
                w.base
            } else {
                w.base_rate
            }
        });
        let r = DMatrix::identity(N, N) * w.input;
        let solved = match self.sample_time {
            None => crate::linalg::lqr(&a, &b, &q, &r),
            Some(_) => crate::linalg::dlqr(&a, &b, &q, &r),
        };
        let (k, _) = solved.map_err(|source| ControlError::Riccati {
            what: "full-state LQR",
            source,
        })?;
        DynamicsError::check_finite("full-state LQR gain", k.iter())?;
        Ok(FullStateGain {
            k_q: SMatrix::from_fn(|i, j| k[(i, j)]),
            k_qd: SMatrix::from_fn(|i, j| k[(i, N + j)]),
            k_eta: SMatrix::from_fn(|i, j| k[(i, 2 * N + j)]),
            k_etad: SMatrix::from_fn(|i, j| k[(i, 2 * N + P + j)]),
        })
    }

    /// The gain in use (after the first step).
    pub fn gain(&self) -> Option<&FullStateGain<N, P>> {
        self.scheduled.as_ref().map(|(_, g)| g)
    }
}

impl<M: BaseManipulator<N, P>, const N: usize, const P: usize> Controller<N, P>
    for FullStateLqr<M, N, P>
{
    type Diagnostics = ControlOutput<N, P>;

    /// The discrete design's sample time (`None` for the continuous one).
    fn designed_sample_time(&self) -> Option<f64> {
        self.sample_time
    }

    fn control(
        &mut self,
        _t: f64,
        measurement: &Measurement<N, P>,
        reference: &Reference<N>,
    ) -> Result<Command<N, ControlOutput<N, P>>, ControlError> {
        let state = measurement.state()?;
        reference.check()?;
        let designed = self
            .schedule
            .iter()
            .find(|(q, _)| crate::linalg::same_bits(q, &reference.q));
        let g = match (designed, &self.scheduled) {
            (Some((_, g)), _) => {
                let g = *g;
                self.scheduled = Some((reference.q, g));
                g
            }
            (None, Some((q, g))) if crate::linalg::same_bits(q, &reference.q) => *g,
            _ => {
                let g = self.gain_at(&reference.q)?;
                self.scheduled = Some((reference.q, g));
                g
            }
        };
        let manifold = SlowFast::manifold(&self.model, &reference.q, &reference.qd, &reference.qdd);
        let eta = state.xb - manifold;
        let u_bar =
            reference.qdd - g.k_q * (state.q - reference.q) - g.k_qd * (state.qd - reference.qd);
        let u_lin = -(g.k_eta * eta) - g.k_etad * state.xbd;
        let terms = self.model.terms(&state);
        let fl = FeedbackLinearization::from_terms(&terms)?;
        // The joint-motion budget on the base feedback, at the base's stiffness here.
        let k_cl = fl.ldl_bb.solve(self.model.base_stiffness());
        let (bound, peak) = (motion_bound(&k_cl, self.motion_budget), u_lin.amax());
        let share = if peak > bound { bound / peak } else { 1.0 };
        let u_f = u_lin * share;
        self.share_sum += share;
        self.samples += 1;
        let tau = fl.torque(&(u_bar + u_f));
        DynamicsError::check_finite("full-state LQR torque", tau.iter())?;
        let out = ControlOutput {
            tau,
            u_bar,
            u_f,
            slow_manifold: manifold,
            eta,
        };
        Ok(Command {
            tau: out.tau,
            diagnostics: out,
        })
    }

    fn reset(&mut self) {
        self.share_sum = 0.0;
        self.samples = 0;
    }

    /// The achieved damping of the linear design at the posture in use
    /// ([`achieved_damping`](FullStateLqr::achieved_damping)); nothing is asked (the weights
    /// say what is), so the report warns only when the budget cut the base feedback.
    fn damping_report(&self) -> Option<DampingReport> {
        let (q, _) = self.scheduled.as_ref()?;
        let achieved = self.achieved_damping(q).ok()?;
        Some(DampingReport {
            requested: None,
            achieved,
            share: self.share_sum / self.samples.max(1) as f64,
        })
    }
}
