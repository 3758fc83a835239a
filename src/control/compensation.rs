//! Motion compensation: the tool held (or tracked) at a pose in the world frame while the
//! arm's deck moves, from the measured deck motion — for planar and spatial arms alike,
//! through [`TipFrameKinematics`].
//!
//! Each sample the deck state `(x̂_b, x̂̇_b, x̂̈_b)` is the MRU's measurement, or its
//! prediction over the loop's latency ([`DeckPredictor`]). Then:
//!
//! 1. **Position reference**: damped least squares (DLS) inverse kinematics on the deck
//!    at `x̂_b`, `q_r ← q_r + Jᵀ(JJᵀ + λ²I)⁻¹ e` from the last sample's `q_r`, with `e` the
//!    task error (the tool position error, and with [`ToolTask::Pose`] the orientation
//!    error as a rotation vector) and the variable damping factor of
//!    [`DampedLeastSquares`] (singularity robust); `q_r` clamped into the joints' travel.
//! 2. **Rate reference**: `q̇_r = Jᵀ(JJᵀ + λ²I)⁻¹ (ẋ_task − J_b x̂̇_b)`, the task rate
//!    less what the deck's motion gives the tool, clamped to the joints' speed limits.
//! 3. **Acceleration reference**: differentiating `J q̇_r + J_b ẋ_b = ẋ_task` gives
//!    `J q̈_r = −J_b ẍ_b − (J̇ q̇_r + J̇_b ẋ_b)`, the velocity-product term from the
//!    model ([`TipFrameKinematics::tip_bias`]: exact for spatial arms).
//! 4. **Computed torque** on the joint references with the crate's dynamics at the
//!    measured joints and the deck estimate:
//!    `τ = M_r (q̈_r + K_p (q_r − q) + K_d (q̇_r − q̇)) + (C_r + C_b/r) + M_rb x̂̈_b`,
//!    clamped to the joints' effort limits.
//!
//! A task row the arm has no DOF for (orientation on a 3-joint arm) is simply not asked
//! for: choose [`ToolTask::Position`].

use super::predict::{DeckPredictor, PredictionError, PredictorOptions};
use super::{
    Command, ControlError, Controller, DampedInverse, DampedLeastSquares, Diagnostics, Measurement,
    Pd,
};
use crate::error::ParameterError;
use crate::model::{BaseManipulator, JointLimits, State, SupportState, TipFrameKinematics};
use crate::reference::Reference;
use nalgebra::{Isometry3, SMatrix, SVector, Vector3};

/// Which of the tool's DOF are held in the world.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ToolTask {
    /// The tool point's position (3 rows).
    Position,
    /// Position and orientation (6 rows; the arm needs 6 joints or more).
    Pose,
}

/// The options of [`MotionCompensation`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompensationOptions<const N: usize> {
    /// The DLS inverse kinematics (its `λ_max` and `σ₀` in m, and rad for orientation rows).
    pub dls: DampedLeastSquares,
    /// The joints' limits (from the URDF where it gives them).
    pub limits: [JointLimits; N],
    /// The joint-space PD gains of the computed torque.
    pub gains: Pd<N>,
    /// Which tool DOF are held.
    pub task: ToolTask,
    /// The deck-motion prediction over the latency, or `None` to act on the measurement.
    pub prediction: Option<PredictorOptions>,
    /// The actuators' transport delay (samples). With prediction on, the references are
    /// solved for the time the torque takes effect, and the feedback compares the joints
    /// with the references solved this many samples earlier for now (a Smith predictor):
    /// comparing them with references for the future would push the arm ahead of them.
    pub actuator_delay: usize,
}

impl<const N: usize> Default for CompensationOptions<N> {
    fn default() -> Self {
        Self {
            dls: DampedLeastSquares {
                lambda_max: 0.1,
                sigma0: 0.1,
                iterations: 2,
            },
            limits: [JointLimits::NONE; N],
            gains: Pd::from_poles(15.0, 1.0),
            task: ToolTask::Pose,
            prediction: None,
            actuator_delay: 0,
        }
    }
}

impl<const N: usize> CompensationOptions<N> {
    /// Check the options (errors name the field and the value).
    pub(crate) fn validate(&self) -> Result<(), ParameterError> {
        self.dls.validate()?;
        for l in &self.limits {
            l.validate()?;
        }
        for (name, g) in [
            ("CompensationOptions::gains.kp (1/s²)", &self.gains.kp),
            ("CompensationOptions::gains.kd (1/s)", &self.gains.kd),
        ] {
            for &v in g.iter() {
                crate::error::check::non_negative(name, v)?;
            }
        }
        if let Some(p) = &self.prediction {
            p.validate()?;
        }
        Ok(())
    }
}

/// What [`MotionCompensation`] reports each sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompensationOutput<const N: usize, const P: usize> {
    /// The joint position reference `q_r` (rad).
    pub q_r: SVector<f64, N>,
    /// The joint rate reference `q̇_r` (rad/s), after the speed limits.
    pub qd_r: SVector<f64, N>,
    /// The joint acceleration reference `q̈_r` (rad/s²).
    pub qdd_r: SVector<f64, N>,
    /// The deck position the references were solved on (predicted or measured).
    pub deck: SVector<f64, P>,
    /// Whether a travel, speed or effort limit clipped the command this sample.
    pub limited: bool,
}

impl<const N: usize, const P: usize> Diagnostics for CompensationOutput<N, P> {
    const COLUMNS: &'static [(&'static str, usize, &'static str)] = &[
        ("q_r", N, "rad"),
        ("qd_r", N, "rad/s"),
        ("deck", P, "m or rad"),
        ("limited", 1, "1"),
    ];

    fn values(&self) -> impl Iterator<Item = f64> + '_ {
        self.q_r
            .iter()
            .chain(self.qd_r.iter())
            .chain(self.deck.iter())
            .copied()
            .chain(std::iter::once(f64::from(u8::from(self.limited))))
    }
}

impl<const N: usize, const P: usize> super::JointAcceleration<N> for CompensationOutput<N, P> {
    fn joint_acceleration(&self) -> SVector<f64, N> {
        self.qdd_r
    }
}

/// The motion-compensating controller (module docs). Its step allocates nothing.
#[derive(Debug, Clone)]
pub struct MotionCompensation<M, const N: usize, const P: usize> {
    model: M,
    target: Isometry3<f64>,
    options: CompensationOptions<N>,
    predictor: Option<DeckPredictor<P>>,
    /// The last sample's position reference: the next solve starts there.
    q_r: Option<SVector<f64, N>>,
    /// The references of the last `actuator_delay` samples (with prediction on), the
    /// oldest at `head`: the one for now.
    pipeline: Vec<Reference<N>>,
    head: usize,
}

impl<M, const N: usize, const P: usize> MotionCompensation<M, N, P>
where
    M: BaseManipulator<N, P> + TipFrameKinematics<N, P>,
{
    /// A controller on `model` holding the tool at the world pose `target` (errors name a
    /// bad option).
    pub fn new(
        model: M,
        target: Isometry3<f64>,
        options: CompensationOptions<N>,
    ) -> Result<Self, ParameterError> {
        options.validate()?;
        for v in target
            .translation
            .vector
            .iter()
            .chain(target.rotation.coords.iter())
        {
            crate::error::check::finite("MotionCompensation target pose", *v)?;
        }
        let predictor = options.prediction.map(DeckPredictor::new).transpose()?;
        let stages = if predictor.is_some() {
            options.actuator_delay
        } else {
            0
        };
        Ok(Self {
            model,
            target,
            options,
            predictor,
            q_r: None,
            pipeline: vec![Reference::hold(SVector::zeros()); stages],
            head: 0,
        })
    }

    /// The prediction error so far, with prediction on.
    pub fn prediction_error(&self) -> Option<PredictionError<P>> {
        self.predictor.as_ref().map(DeckPredictor::error)
    }

    /// The task error `e` of the tool pose `pose` against the target: position, then the
    /// rotation vector taking the tool's orientation to the target's.
    fn task_error(&self, pose: &Isometry3<f64>) -> SVector<f64, 6> {
        let p = self.target.translation.vector - pose.translation.vector;
        let r: Vector3<f64> = (self.target.rotation * pose.rotation.inverse()).scaled_axis();
        SVector::<f64, 6>::new(p.x, p.y, p.z, r.x, r.y, r.z)
    }

    /// The DLS inverse of the task's rows of the 6-row Jacobian `j`.
    fn inverse(&self, j: &SMatrix<f64, 6, N>) -> Result<TaskInverse<N>, ControlError> {
        let dls = &self.options.dls;
        Ok(match self.options.task {
            ToolTask::Pose => TaskInverse::Pose(dls.factor(j)?),
            ToolTask::Position => {
                TaskInverse::Position(dls.factor(&j.fixed_rows::<3>(0).into_owned())?)
            }
        })
    }

    /// The joint references `(q_r, q̇_r, q̈_r)` that hold the tool at the target on the
    /// deck state `deck`, the solve starting from `start`; and whether a limit clipped them.
    /// One pass of the chain per DLS iteration ([`TipFrameKinematics::tip_jacobians`]),
    /// one for the rates' Jacobians, one for the velocity product
    /// ([`TipFrameKinematics::tip_bias`]); the rate and the acceleration share one damped
    /// inverse.
    pub fn joint_references(
        &self,
        deck: &SupportState<P>,
        start: &SVector<f64, N>,
    ) -> Result<(Reference<N>, bool), ControlError> {
        let (xb, xbd) = (&deck.position, &deck.velocity);
        let limits = &self.options.limits;
        let mut q = *start;
        for _ in 0..self.options.dls.iterations {
            let k = self.model.tip_jacobians(&q, xb);
            q += self.inverse(&k.arm)?.solve(&self.task_error(&k.pose));
        }
        let clamped_q = SVector::from_fn(|i, _| limits[i].clamp_position(q[i]));
        let mut limited = clamped_q != q;
        let q = clamped_q;
        let k = self.model.tip_jacobians(&q, xb);
        let inverse = self.inverse(&k.arm)?;
        let qd = inverse.solve(&-(k.base * xbd));
        let clamped_qd = SVector::from_fn(|i, _| limits[i].clamp_velocity(qd[i]));
        limited |= clamped_qd != qd;
        let qd = clamped_qd;
        let bias = self.model.tip_bias(&State {
            q,
            xb: *xb,
            qd,
            xbd: *xbd,
        });
        let qdd = inverse.solve(&-(k.base * deck.acceleration + bias));
        let r = Reference { q, qd, qdd };
        r.check()?;
        Ok((r, limited))
    }
}

/// The damped inverse of a task's rows.
// It lives on the stack for one sample; boxing the larger variant would allocate per step.
#[allow(clippy::large_enum_variant)]
enum TaskInverse<const N: usize> {
    Position(DampedInverse<3, N>),
    Pose(DampedInverse<6, N>),
}

impl<const N: usize> TaskInverse<N> {
    /// The joint motion for the task-space motion `v` (its task rows).
    fn solve(&self, v: &SVector<f64, 6>) -> SVector<f64, N> {
        match self {
            Self::Position(f) => f.solve(&v.fixed_rows::<3>(0).into_owned()),
            Self::Pose(f) => f.solve(v),
        }
    }
}

impl<M, const N: usize, const P: usize> Controller<N, P> for MotionCompensation<M, N, P>
where
    M: BaseManipulator<N, P> + TipFrameKinematics<N, P>,
{
    type Diagnostics = CompensationOutput<N, P>;

    /// `reference` is not used: the target is a world pose (joint references follow from
    /// it). The deck's acceleration is read from the MRU (`xbdd`), zero if not measured.
    fn control(
        &mut self,
        _t: f64,
        measurement: &Measurement<N, P>,
        _reference: &Reference<N>,
    ) -> Result<Command<N, CompensationOutput<N, P>>, ControlError> {
        let state = measurement.state()?;
        let measured = SupportState {
            position: state.xb,
            velocity: state.xbd,
            acceleration: measurement.xbdd.unwrap_or_else(SVector::zeros),
        };
        crate::model::DynamicsError::check_finite(
            "deck acceleration",
            measured.acceleration.iter(),
        )?;
        let deck = match &mut self.predictor {
            Some(p) => p.update(&measured),
            None => measured,
        };
        let start = self.q_r.unwrap_or(state.q);
        let (r, mut limited) = self.joint_references(&deck, &start)?;
        if self.q_r.is_none() {
            self.pipeline.fill(r);
        }
        self.q_r = Some(r.q);
        // The reference for now: the one solved an actuator delay ago (or this one).
        let now = match self.pipeline.get_mut(self.head) {
            Some(slot) => std::mem::replace(slot, r),
            None => r,
        };
        if !self.pipeline.is_empty() {
            self.head = (self.head + 1) % self.pipeline.len();
        }
        let at_deck = State {
            xb: deck.position,
            xbd: deck.velocity,
            ..state
        };
        let terms = self.model.terms(&at_deck);
        let g = &self.options.gains;
        let u = r.qdd
            + g.kp.component_mul(&(now.q - state.q))
            + g.kd.component_mul(&(now.qd - state.qd));
        let tau = terms.mass.m_r * u + terms.arm + terms.mass.m_rb * deck.acceleration;
        let limits = &self.options.limits;
        let clamped = SVector::from_fn(|i, _| tau[i].clamp(-limits[i].effort, limits[i].effort));
        limited |= clamped != tau;
        Ok(Command {
            tau: clamped,
            diagnostics: CompensationOutput {
                q_r: r.q,
                qd_r: r.qd,
                qdd_r: r.qdd,
                deck: deck.position,
                limited,
            },
        })
    }

    fn reset(&mut self) {
        self.q_r = None;
        self.head = 0;
        if let Some(p) = &mut self.predictor {
            p.reset();
        }
    }

    fn designed_sample_time(&self) -> Option<f64> {
        self.predictor.as_ref().map(|p| p.options().sample_time)
    }
}
