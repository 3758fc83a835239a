//! An arm on a vessel's deck holding its tool at a world point: the deck's motion from a sea
//! state, the MRU and the actuators' latency, and the tool's world-frame error without
//! compensation, with it, and with it and deck-motion prediction.
//!
//! The arm rides a rigid deck ([`simulate_on_deck`]); its pedestal stands at a lever arm from
//! the vessel's centre of motion, where the deck's six DOF (surge, sway, heave along the
//! world axes, then roll, pitch, yaw about them, as [`SpatialBase::six_dof`] chains them)
//! are given. The *uncompensated tool excursion* is how far the tool moves from its world
//! target with the joints locked at the start posture: the deck's motion at the tool,
//! computed from the kinematics alone.

use crate::control::{
    CompensationOptions, MotionCompensation, PredictionError, PredictorOptions, ToolTask,
};
use crate::model::JointLimits;
use crate::model::spatial::{RigidBody, SpatialArm, SpatialArmOnBase, SpatialBase, SpatialError};
use crate::model::{State, SupportMotion, SupportState, TipFrameKinematics};
use crate::sim::Spectrum;
use crate::sim::seakeeping::{
    DeckMotion, Dof, ParametricRao, Resonance, ResponseOperator, SeaError, SeaState,
};
use crate::sim::{
    Actuators, DeckLoop, DeckSample, LoopOptions, Mru, SimulationError, simulate_on_deck,
};
use nalgebra::{Isometry3, SMatrix, SVector, Vector3};

/// The arm on a 6-DOF deck: a [`SpatialArmOnBase`] whose base coordinates are the deck's
/// motion at the centre of motion. The base's stiffness and body are nominal (a rigid deck
/// uses neither).
pub fn on_deck(
    arm: SpatialArm<6>,
    pedestal: Isometry3<f64>,
) -> Result<SpatialArmOnBase<6, 6>, SpatialError> {
    let body = RigidBody {
        mass: 1.0,
        com: Vector3::zeros(),
        inertia: SMatrix::identity() * 0.1,
    };
    let base = SpatialBase::six_dof(body, SMatrix::identity(), SMatrix::zeros(), pedestal);
    SpatialArmOnBase::new(arm, base, Vector3::new(0.0, 0.0, -9.81))
}

/// What a run on the deck scores, over the samples from `VesselCase::score_from` on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToolScore {
    /// RMS of the tool's world-frame position error (m).
    pub error_rms: f64,
    /// Peak of the tool's world-frame position error (m).
    pub error_peak: f64,
    /// RMS of the uncompensated tool excursion (m).
    pub excursion_rms: f64,
    /// Peak of the uncompensated tool excursion (m).
    pub excursion_peak: f64,
    /// Peak joint speed over its limit, per joint (1 is at the limit).
    pub speed_demand: SVector<f64, 6>,
    /// Peak joint torque over its limit, per joint (1 is at the limit).
    pub torque_demand: SVector<f64, 6>,
    /// The fraction of scored samples at which a limit clipped the command.
    pub limited: f64,
    /// The deck predictor's error, with prediction on.
    pub prediction: Option<PredictionError<6>>,
    /// The score over the samples where the target was within reach, when the run was
    /// given the case's [`Reach`] ([`VesselCase::run_within`]).
    pub within_reach: Option<WithinReach>,
}

/// A run's score over the samples at which the target was within the arm's reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WithinReach {
    /// The fraction of scored samples at which the target was within reach.
    pub fraction: f64,
    /// RMS of the tool's world-frame position error over them (m).
    pub error_rms: f64,
    /// RMS of the uncompensated tool excursion over them (m).
    pub excursion_rms: f64,
    /// The fraction of them at which a limit clipped the command.
    pub limited: f64,
}

impl WithinReach {
    /// The tool error's RMS as a fraction of the uncompensated excursion's RMS, within
    /// reach.
    pub fn relative_error(&self) -> f64 {
        self.error_rms / self.excursion_rms
    }
}

/// Where the target lies against the arm's workspace along a run on a deck: at each
/// control sample, the *ideal* compensation (the true deck, no latency, no noise; the
/// case's DLS, joint travel and speed limits) is solved from the last sample's solution;
/// the target is within reach where that solve (or, failing it, one from the start
/// posture) puts the tool within [`REACH_TOLERANCE`] of it, and has done so for the last
/// [`REACH_SETTLE`] (the compensation's recovery once the target is back in reach). Also
/// the mount's excursion, to compare with the arm's size.
#[derive(Debug, Clone, PartialEq)]
pub struct Reach {
    /// Per control sample (from `t = 0`), whether the target was within reach.
    pub within: Vec<bool>,
    /// The fraction of scored samples at which it was not (or had not been for
    /// [`REACH_SETTLE`]).
    pub out_of_reach: f64,
    /// The RMS of the mount point's world displacement from its place at rest, per world
    /// axis, over the scored samples (m).
    pub mount_rms: Vector3<f64>,
    /// Its peak, per world axis (m).
    pub mount_peak: Vector3<f64>,
}

/// How close (m) the ideal compensation must hold the tool for the target to count as
/// within reach: far above its converged residual, far below the DLS's error at the edge
/// of the workspace.
pub const REACH_TOLERANCE: f64 = 1e-3;

/// How long (s) the target must have been within reach for a sample to count as within
/// reach: a few time constants of the compensation's joint feedback (poles at 15 rad/s),
/// so that the arm's catching up after an excursion out of reach is not scored as within.
pub const REACH_SETTLE: f64 = 0.5;

impl ToolScore {
    /// The tool error's RMS as a fraction of the uncompensated excursion's RMS.
    pub fn relative_error(&self) -> f64 {
        self.error_rms / self.excursion_rms
    }
}

/// A vessel-arm case: the arm on its deck, its posture, the loop, the compensation.
#[derive(Debug, Clone)]
pub struct VesselCase {
    /// The arm on the deck.
    pub model: SpatialArmOnBase<6, 6>,
    /// The start posture; the tool's world target is where it puts the tool with the deck
    /// at rest at zero.
    pub posture: SVector<f64, 6>,
    /// The loop (timing, MRU, actuators).
    pub deck_loop: DeckLoop<6, 6>,
    /// The compensating controller's options (its prediction's horizon is set from the
    /// loop's total latency by [`with_prediction`](Self::with_prediction)).
    pub compensation: CompensationOptions<6>,
    /// Samples before this time (s) are not scored (the predictor's warm-up).
    pub score_from: f64,
}

impl VesselCase {
    /// The `vessel_arm` case for a UR5-class arm (six joints, the UR5's layout) and its
    /// limits: the pedestal at [`PEDESTAL`] from the centre of motion, the
    /// arm at mid-reach with its forearm out and its tool level; 1 kHz control and a 1 ms
    /// plant step; a total latency `latency` (s), half in the MRU and half in the actuators;
    /// an MRU of 2 mm and 0.2 mrad position noise (the same per second on the rates, 10 mm/s²
    /// and 1 mrad/s² on the accelerations) and a bias drifting by 0.1 mm/√s and 0.01 mrad/√s
    /// on heave, roll and pitch, all scaled by `noise`; runs of `duration` (s) scored from
    /// half-way (at most from 20 s).
    pub fn ur5(
        arm: SpatialArm<6>,
        limits: [JointLimits; 6],
        latency: f64,
        duration: f64,
        noise: f64,
    ) -> Result<Self, SpatialError> {
        let rate = 1000.0;
        let dofs = |h: f64, angle: f64| SVector::from([0.0, 0.0, h, angle, angle, 0.0]) * noise;
        Ok(Self {
            model: on_deck(
                arm,
                Isometry3::translation(PEDESTAL[0], PEDESTAL[1], PEDESTAL[2]),
            )?,
            posture: SVector::from([0.0, 0.643, 1.96, -1.03, std::f64::consts::FRAC_PI_2, 0.0]),
            deck_loop: DeckLoop {
                timing: LoopOptions {
                    sample_rate: rate,
                    plant_step: 1e-3,
                    duration,
                },
                mru: Mru {
                    latency: 0.5 * latency,
                    position_noise: dofs(0.002, 2e-4),
                    rate_noise: dofs(0.002, 2e-4),
                    acceleration_noise: dofs(0.01, 1e-3),
                    bias_drift: dofs(1e-4, 1e-5),
                    seed: 7,
                },
                actuators: Actuators {
                    delay: (0.5 * latency * rate).round() as usize,
                    ..Actuators::default()
                },
            },
            compensation: CompensationOptions {
                limits,
                task: ToolTask::Pose,
                ..CompensationOptions::default()
            },
            score_from: (0.5 * duration).min(20.0),
        })
    }

    /// This case with the arm's pedestal at `lever` (m) from the centre of motion (x
    /// forward, y to port, z up), the posture, target and loop kept.
    /// Errors: a non-finite lever arm (the model's "arm mount").
    pub fn with_pedestal(mut self, lever: Vector3<f64>) -> Result<Self, SpatialError> {
        self.model = on_deck(*self.model.arm(), Isometry3::from(lever))?;
        Ok(self)
    }

    /// The arm's pedestal: its lever arm from the centre of motion (m).
    pub fn pedestal(&self) -> Vector3<f64> {
        self.model.base().mount.translation.vector
    }

    /// The total latency (s): the MRU's and the actuators' delay.
    pub fn latency(&self) -> f64 {
        self.deck_loop.mru.latency
            + self.deck_loop.actuators.delay as f64 / self.deck_loop.timing.sample_rate
    }

    /// This case with deck-motion prediction over its total latency (`options`' other
    /// fields kept), or without it (`None`).
    pub fn with_prediction(mut self, options: Option<PredictorOptions>) -> Self {
        let latency = self.latency();
        self.compensation.actuator_delay = self.deck_loop.actuators.delay;
        self.compensation.prediction = options.map(|o| PredictorOptions {
            horizon: latency,
            sample_time: 1.0 / self.deck_loop.timing.sample_rate,
            ..o
        });
        self
    }

    /// The tool's world target pose.
    pub fn target(&self) -> Isometry3<f64> {
        self.model
            .tip_frame(&State::at_rest(self.posture, SVector::zeros()))
            .pose
    }

    /// The compensating controller of this case.
    pub fn controller(
        &self,
    ) -> Result<MotionCompensation<&SpatialArmOnBase<6, 6>, 6, 6>, SimulationError> {
        Ok(MotionCompensation::new(
            &self.model,
            self.target(),
            self.compensation,
        )?)
    }

    /// Run the case with compensation on the deck `support`, each sample handed to
    /// `observe` with the uncompensated tool position; the score.
    pub fn run<S, F>(&self, support: &S, observe: F) -> Result<ToolScore, SimulationError>
    where
        S: SupportMotion<6> + ?Sized,
        F: FnMut(&DeckSample<6, 6, crate::control::CompensationOutput<6, 6>>, &Vector3<f64>),
    {
        self.run_within(support, None, observe)
    }

    /// [`run`](Self::run), scored also over the samples where `reach` (this case's
    /// [`reach`](Self::reach) on the same `support`) has the target within reach.
    pub fn run_within<S, F>(
        &self,
        support: &S,
        reach: Option<&Reach>,
        mut observe: F,
    ) -> Result<ToolScore, SimulationError>
    where
        S: SupportMotion<6> + ?Sized,
        F: FnMut(&DeckSample<6, 6, crate::control::CompensationOutput<6, 6>>, &Vector3<f64>),
    {
        let mut controller = self.controller()?;
        let target = self.target().translation.vector;
        let start = self.start(&controller, support)?;
        let limits = self.compensation.limits;
        let mut score = Accumulator::default();
        let mut inside = Accumulator::default();
        let mut k = 0;
        simulate_on_deck(
            &self.model,
            support,
            &mut controller,
            start,
            &self.deck_loop,
            |s| {
                let locked = self
                    .model
                    .tip_frame(&State::at_rest(self.posture, s.state.xb))
                    .pose
                    .translation
                    .vector;
                observe(s, &locked);
                let within = reach.is_some_and(|r| r.within.get(k).copied().unwrap_or(false));
                k += 1;
                if s.t + 1e-12 < self.score_from {
                    return;
                }
                let (error, excursion) = (
                    (s.tool.translation.vector - target).norm(),
                    (locked - target).norm(),
                );
                score.add(error, excursion);
                if within {
                    inside.add(error, excursion);
                }
                for i in 0..6 {
                    score.speed[i] = score.speed[i].max(s.state.qd[i].abs() / limits[i].velocity);
                    score.torque[i] = score.torque[i].max(s.tau.abs()[i] / limits[i].effort);
                }
                score.limited += usize::from(s.diagnostics.limited);
                if within {
                    inside.limited += usize::from(s.diagnostics.limited);
                }
            },
        )?;
        let scored = score.n.max(1) as f64;
        let mut out = score.finish(controller.prediction_error());
        out.within_reach = reach.map(|_| WithinReach {
            fraction: inside.n as f64 / scored,
            error_rms: inside.rms_error(),
            excursion_rms: inside.rms_excursion(),
            limited: inside.limited as f64 / inside.n.max(1) as f64,
        });
        Ok(out)
    }

    /// The joint state the runs start from: the references at the deck's initial state
    /// (no start-up transient).
    fn start<S: SupportMotion<6> + ?Sized>(
        &self,
        controller: &MotionCompensation<&SpatialArmOnBase<6, 6>, 6, 6>,
        support: &S,
    ) -> Result<(SVector<f64, 6>, SVector<f64, 6>), SimulationError> {
        let deck0 = support.at(0.0);
        let at_start = |error| SimulationError::Control { time: 0.0, error };
        let mut q0 = self.posture;
        for _ in 0..20 {
            q0 = controller
                .joint_references(&deck0, &q0)
                .map_err(at_start)?
                .0
                .q;
        }
        let r = controller
            .joint_references(&deck0, &q0)
            .map_err(at_start)?
            .0;
        Ok((r.q, r.qd))
    }

    /// The target against the arm's workspace on the deck `support` over this case's run
    /// ([`Reach`]).
    pub fn reach<S: SupportMotion<6> + ?Sized>(
        &self,
        support: &S,
    ) -> Result<Reach, SimulationError> {
        let ideal = MotionCompensation::new(
            &self.model,
            self.target(),
            CompensationOptions {
                prediction: None,
                actuator_delay: 0,
                ..self.compensation
            },
        )?;
        let target = self.target().translation.vector;
        let (samples, _, _) = self.deck_loop.timing.plan()?;
        let period = 1.0 / self.deck_loop.timing.sample_rate;
        let mount = self.pedestal();
        let (mut q, _) = self.start(&ideal, support)?;
        let mut within = Vec::with_capacity(samples + 1);
        let (mut n, mut out, mut sq, mut peak) =
            (0usize, 0usize, Vector3::zeros(), Vector3::zeros());
        let settle = (REACH_SETTLE * self.deck_loop.timing.sample_rate).round() as usize;
        let mut run_in = 0usize;
        for k in 0..=samples {
            let t = k as f64 * period;
            let deck = support.at(t);
            let at = |error| SimulationError::Control { time: t, error };
            let miss = |q: &SVector<f64, 6>| {
                (self
                    .model
                    .tip_jacobians(q, &deck.position)
                    .pose
                    .translation
                    .vector
                    - target)
                    .norm()
            };
            q = ideal.joint_references(&deck, &q).map_err(at)?.0.q;
            if miss(&q) > REACH_TOLERANCE {
                // Lost at the workspace's edge: start again from the posture.
                let mut fresh = self.posture;
                for _ in 0..20 {
                    fresh = ideal.joint_references(&deck, &fresh).map_err(at)?.0.q;
                }
                if miss(&fresh) < miss(&q) {
                    q = fresh;
                }
            }
            let inside = miss(&q) <= REACH_TOLERANCE;
            run_in = if inside { run_in + 1 } else { 0 };
            within.push(run_in > settle);
            if t + 1e-12 >= self.score_from {
                let at_rest = nalgebra::Point3::from(mount);
                let d = deck_pose(&deck.position) * at_rest - at_rest;
                n += 1;
                out += usize::from(!within[k]);
                sq += d.component_mul(&d);
                peak = peak.zip_map(&d, |p: f64, v: f64| p.max(v.abs()));
            }
        }
        let n = n.max(1) as f64;
        Ok(Reach {
            within,
            out_of_reach: out as f64 / n,
            mount_rms: (sq / n).map(f64::sqrt),
            mount_peak: peak,
        })
    }
}

/// The lever arm (m) of the `vessel_arm` pedestal from the vessel's centre of motion
/// (x forward, y to port, z up): near it, on the centreline, so that roll and pitch add
/// little to the heave the arm has to take.
pub const PEDESTAL: [f64; 3] = [-2.0, 0.0, 2.0];

/// The deck's pose at the six deck coordinates of [`on_deck`]: translations along the
/// world axes, then rotations about x, y and z, each in the frame of the one before.
fn deck_pose(x: &SVector<f64, 6>) -> Isometry3<f64> {
    let r = nalgebra::UnitQuaternion::from_axis_angle(&Vector3::x_axis(), x[3])
        * nalgebra::UnitQuaternion::from_axis_angle(&Vector3::y_axis(), x[4])
        * nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), x[5]);
    Isometry3::from_parts(nalgebra::Translation3::new(x[0], x[1], x[2]), r)
}

/// Running sums of a score.
#[derive(Debug, Default)]
struct Accumulator {
    n: usize,
    error_sq: f64,
    error_peak: f64,
    excursion_sq: f64,
    excursion_peak: f64,
    speed: SVector<f64, 6>,
    torque: SVector<f64, 6>,
    limited: usize,
}

impl Accumulator {
    fn add(&mut self, error: f64, excursion: f64) {
        self.n += 1;
        self.error_sq += error * error;
        self.error_peak = self.error_peak.max(error);
        self.excursion_sq += excursion * excursion;
        self.excursion_peak = self.excursion_peak.max(excursion);
    }

    fn rms_error(&self) -> f64 {
        (self.error_sq / self.n.max(1) as f64).sqrt()
    }

    fn rms_excursion(&self) -> f64 {
        (self.excursion_sq / self.n.max(1) as f64).sqrt()
    }

    fn finish(self, prediction: Option<PredictionError<6>>) -> ToolScore {
        let n = self.n.max(1) as f64;
        ToolScore {
            error_rms: self.rms_error(),
            error_peak: self.error_peak,
            excursion_rms: self.rms_excursion(),
            excursion_peak: self.excursion_peak,
            speed_demand: self.speed,
            torque_demand: self.torque,
            limited: self.limited as f64 / n,
            prediction,
            within_reach: None,
        }
    }
}

/// The supply vessel's parametric RAO of the `vessel_arm` case: heave a resonance of period
/// 6 s and damping ratio 0.4, roll 10 s and 0.15, pitch 5 s and 0.6.
pub fn supply_vessel_rao() -> ParametricRao {
    let r = |natural_period, damping_ratio| Resonance {
        natural_period,
        damping_ratio,
    };
    ParametricRao {
        heave: r(6.0, 0.4),
        roll: r(10.0, 0.15),
        pitch: r(5.0, 0.6),
    }
}

/// A deck's heave, roll and pitch from a sea state ([`DeckMotion`]) as the motion of the
/// six deck DOF of [`on_deck`] (surge, sway and yaw at rest).
#[derive(Debug, Clone)]
pub struct SeaDeck(pub DeckMotion<3>);

impl SeaDeck {
    /// The deck of a JONSWAP sea (`γ = 3.3`) of `hs` (m) and `tp` (s) from `heading`
    /// (degrees, 180 = head seas) through `rao`, synthesized from `components` random-phase
    /// sinusoids seeded by `seed`.
    pub fn jonswap(
        rao: &ParametricRao,
        (hs, tp, heading): (f64, f64, f64),
        components: usize,
        seed: u64,
    ) -> Result<Self, SeaError> {
        let sea = SeaState {
            spectrum: Spectrum::Jonswap { hs, tp, gamma: 3.3 },
            heading,
            components,
            seed,
        };
        Self::new(rao, &sea)
    }

    /// The deck of the sea state `sea` through `rao` (a parametric RAO or a table).
    pub fn new(rao: &impl ResponseOperator, sea: &SeaState) -> Result<Self, SeaError> {
        Ok(Self(DeckMotion::new(
            rao,
            [Dof::Heave, Dof::Roll, Dof::Pitch],
            sea,
        )?))
    }
}

impl SupportMotion<6> for SeaDeck {
    fn at(&self, t: f64) -> SupportState<6> {
        let s = self.0.at(t);
        let spread = |v: &SVector<f64, 3>| SVector::from([0.0, 0.0, v[0], v[1], v[2], 0.0]);
        SupportState {
            position: spread(&s.position),
            velocity: spread(&s.velocity),
            acceleration: spread(&s.acceleration),
        }
    }
}
