//! The step experiment on the test bed, for any plant, as a study's experiment: a step
//! pulse about a posture, under a sea state, the controller on its own (mismatched) model,
//! each run's metrics streamed by an observer (no samples kept).

use super::first_dof::FirstBaseDof;
use super::{Experiment, Levels, Outcome, Scenario, ScenarioSpace, StudyError};
use crate::control::{
    Acceleration, AddOnController, CompositeController, Controller, DampedLeastSquares,
    DampingReport, DampingWarning, Erased, Estimated, FastGain, FilteredDifference, FullStateLqr,
    FullStateWeights, KalmanOptions, NullSpaceDamping, NullSpaceLaw, Pd, ReactionNullSpace,
    RnsOptions, Stabilizer, SteadyStateKalman, WorldTipTracking,
};
use crate::error::{ParameterError, check};
use crate::integrate::Flow;
use crate::integrate::IntegrationError;
use crate::model::spatial::{SpatialArm, SpatialArmOnBase, SpatialBase};
use crate::model::{
    BaseManipulator, BaseOrigin, Link, PlanarArmOnBase, PlanarBase, State, TipKinematics,
    TipPosition,
};
use crate::reference::{ShapedTrajectory, Shaper, ShaperKind, StepPulse, Trajectory};
use crate::sim::observe::Observer;
use crate::sim::{
    Excitation, Rk4Stepper, Sample, SimulationError, Spectrum, Testbed, simulate_with,
};
use nalgebra::{SVector, Vector2, Vector3};

/// The controller's model against the truth plant: fractions by which it is wrong.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Mismatch {
    /// The last link's mass and inertia are `(1 + payload)` times the truth's.
    pub payload: f64,
    /// The base's mass (inertia) and own weight are `(1 + base_mass)` times the truth's.
    pub base_mass: f64,
    /// The base's stiffness is `(1 + base_stiffness)` times the truth's.
    pub base_stiffness: f64,
}

impl Mismatch {
    /// Check every fraction: finite and above −1 (a positive mass and stiffness).
    pub fn validate(&self) -> Result<(), ParameterError> {
        for (name, v) in [
            ("Mismatch::payload", self.payload),
            ("Mismatch::base_mass", self.base_mass),
            ("Mismatch::base_stiffness", self.base_stiffness),
        ] {
            if !(v.is_finite() && v > -1.0) {
                return Err(ParameterError {
                    name,
                    value: v,
                    expected: "finite and above -1 (a positive mass or stiffness)",
                });
            }
        }
        Ok(())
    }
}

/// A model with a planar tip's kinematics (position and velocity in the arm's plane): what
/// the controllers that track the tip in the world frame need.
pub trait PlanarTip<const N: usize, const P: usize>:
    BaseManipulator<N, P> + TipKinematics<N, P>
{
}

impl<T, const N: usize, const P: usize> PlanarTip<N, P> for T where
    T: BaseManipulator<N, P> + TipKinematics<N, P> + ?Sized
{
}

/// A plant that a study can build with a mismatch: the truth plant (no mismatch) and the
/// controller's models.
pub trait PlantFamily<const N: usize, const P: usize>: Sync {
    /// The plant type.
    type Plant: BaseManipulator<N, P> + TipPosition<N, P> + Sync;

    /// The plant with `mismatch` (none for the truth), its base origin at the static
    /// equilibrium at [`posture`](Self::posture).
    fn build(&self, mismatch: &Mismatch) -> Result<Self::Plant, StudyError>;

    /// The posture the runs start from and the step pulse is centred on (rad).
    fn posture(&self) -> SVector<f64, N>;

    /// `plant` with its planar tip kinematics, for the world-frame tip tracking and the
    /// reaction-null-space families; `None` (the default) for a plant without them (a
    /// spatial arm), which refuses those families.
    fn planar_tip(plant: &Self::Plant) -> Option<&dyn PlanarTip<N, P>> {
        let _ = plant;
        None
    }
}

/// A planar arm on a planar base.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarPlant<const N: usize, const P: usize> {
    /// The links, from the base outwards.
    pub links: [Link; N],
    /// The base.
    pub base: PlanarBase<P>,
    /// Gravity in the plane (m/s²).
    pub gravity: Vector2<f64>,
    /// The start posture (rad).
    pub posture: SVector<f64, N>,
}

impl<const N: usize, const P: usize> PlantFamily<N, P> for PlanarPlant<N, P> {
    type Plant = PlanarArmOnBase<N, P>;

    fn build(&self, m: &Mismatch) -> Result<Self::Plant, StudyError> {
        m.validate()?;
        let mut links = self.links;
        if let Some(last) = links.last_mut() {
            last.mass *= 1.0 + m.payload;
            last.inertia *= 1.0 + m.payload;
        }
        let base = PlanarBase {
            inertia: self.base.inertia * (1.0 + m.base_mass),
            own_weight: self.base.own_weight * (1.0 + m.base_mass),
            stiffness: self.base.stiffness * (1.0 + m.base_stiffness),
            ..self.base
        };
        Ok(PlanarArmOnBase::new(links, base, self.gravity)?
            .with_origin(BaseOrigin::StaticEquilibrium { q: self.posture })?)
    }

    fn posture(&self) -> SVector<f64, N> {
        self.posture
    }

    fn planar_tip(plant: &Self::Plant) -> Option<&dyn PlanarTip<N, P>> {
        Some(plant)
    }
}

/// A spatial arm (from a URDF, say) on a spatial base.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialPlant<const N: usize, const P: usize> {
    /// The arm.
    pub arm: SpatialArm<N>,
    /// The base.
    pub base: SpatialBase<P>,
    /// Gravity (m/s²).
    pub gravity: Vector3<f64>,
    /// The start posture (rad).
    pub posture: SVector<f64, N>,
}

impl<const N: usize, const P: usize> PlantFamily<N, P> for SpatialPlant<N, P> {
    type Plant = SpatialArmOnBase<N, P>;

    fn build(&self, m: &Mismatch) -> Result<Self::Plant, StudyError> {
        m.validate()?;
        let mut arm = self.arm;
        if let Some(last) = arm.links.last_mut() {
            last.body.mass *= 1.0 + m.payload;
            last.body.inertia *= 1.0 + m.payload;
        }
        let mut base = self.base;
        base.body.mass *= 1.0 + m.base_mass;
        base.body.inertia *= 1.0 + m.base_mass;
        base.stiffness *= 1.0 + m.base_stiffness;
        Ok(SpatialArmOnBase::new(arm, base, self.gravity)?
            .with_origin(BaseOrigin::StaticEquilibrium { q: self.posture })?)
    }

    fn posture(&self) -> SVector<f64, N> {
        self.posture
    }
}

/// A JONSWAP sea state driving the base: the wave elevation's spectrum synthesized from the
/// run's seed, times a force per metre of wave on each base DOF.
#[derive(Debug, Clone, PartialEq)]
pub struct SeaState<const P: usize> {
    /// Significant wave height `H_s` (m), unless the space has an axis `hs`.
    pub hs: f64,
    /// Peak period `T_p` (s), unless the space has an axis `tp`.
    pub tp: f64,
    /// Peak enhancement γ.
    pub gamma: f64,
    /// Force per metre of wave on each base DOF (N/m or N m/m).
    pub force_per_metre: SVector<f64, P>,
    /// Sinusoids of the synthesis.
    pub components: usize,
    /// Named directions over the base DOF for an axis `sea_direction`: each multiplies
    /// [`force_per_metre`](Self::force_per_metre) component by component.
    pub directions: Vec<(String, SVector<f64, P>)>,
}

/// Where the controllers' base rate comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BaseRateSource {
    /// The test bed's base rate sensor.
    Measured,
    /// The filtered difference of the base displacement sensor, cutoff (rad/s).
    FilteredDifference(f64),
    /// A steady-state Kalman filter on the controller's model, with this unknown base
    /// acceleration (m/s² or rad/s²).
    Kalman(f64),
}

/// A controller family and its gains. Every family tracks at the same bandwidth
/// ([`StepStudy::tracking_omega`], critically damped: the joint PD, or the tip task of the
/// reaction null space), so that they differ only in how they treat the base.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControllerFamily {
    /// The composite controller without stabilizer: the undamped reference.
    Undamped,
    /// The composite controller with the boundary-layer stabilizer at damping ratio
    /// `zeta` (an axis `zeta` overrides it); `relative_rate` feeds the rate relative to the
    /// slow manifold (false: the paper's exact law).
    Stabilizer {
        /// Requested damping ratio of the base modes.
        zeta: f64,
        /// The rate relative to the slow manifold.
        relative_rate: bool,
    },
    /// The composite controller with the stabilizer placing every base mode at frequency
    /// `omega` with damping ratio `zeta` ([`Stabilizer::pole_placement`], the safe
    /// variant: the rate relative to the slow manifold, the joint-motion budget).
    PolePlacement {
        /// Closed-loop base frequency (rad/s).
        omega: f64,
        /// Closed-loop damping ratio of the base modes.
        zeta: f64,
    },
    /// The stabilizer added on to the tracking command ([`AddOnController`]).
    AddOn {
        /// Requested damping ratio of the base modes.
        zeta: f64,
        /// The rate relative to the slow manifold.
        relative_rate: bool,
    },
    /// The full-state discrete LQR, its joint weights those of the tracking PD
    /// ([`FullStateWeights::new`]), with these base weights (an axis `lqr_base`
    /// overrides `base`).
    Lqr {
        /// Weight on the base's offset from the slow manifold.
        base: f64,
        /// Weight on the base rate.
        base_rate: f64,
    },
    /// The undamped composite controller on the step pulse convolved with an input shaper
    /// of `kind` designed for a mode of frequency `omega` and damping ratio `zeta`
    /// ([`Shaper::design`]): no base damping, the arm's own excitation of that mode
    /// cancelled. Its tracking errors are measured against the unshaped pulse, like every
    /// family's (the shaper's delay is part of its cost).
    Shaped {
        /// The shaper.
        kind: ShaperKind,
        /// The design mode's natural frequency (rad/s).
        omega: f64,
        /// The design mode's damping ratio (`0 ≤ ζ < 1`).
        zeta: f64,
    },
    /// World-frame tip tracking ([`WorldTipTracking`]): the joint reference corrected for
    /// the measured base so that the tip holds its world-frame path, the correction bounded
    /// by `correction_budget`, and the stabilizer (safe variant) at damping ratio `zeta` (an
    /// axis `zeta` overrides it). Needs a planar tip ([`PlantFamily::planar_tip`]).
    WorldTip {
        /// Requested damping ratio of the base modes.
        zeta: f64,
        /// The largest joint correction `‖q_r − q_d‖∞` (rad).
        correction_budget: f64,
    },
    /// Reaction-null-space control ([`ReactionNullSpace`]): the tip tracked in the world
    /// frame at the tracking bandwidth, the null space damping the first base DOF at ratio
    /// `base_zeta` (an axis `zeta` overrides it) and bringing the arm's mass shift back at
    /// `return_omega`. Needs a redundant planar arm (`N ≥ 3`) on a translating base; the
    /// controller models the first base DOF (the others locked).
    NullSpace {
        /// The base pair's damping ratio `ζ_b`.
        base_zeta: f64,
        /// The return pair's natural frequency `ω_r` (rad/s).
        return_omega: f64,
    },
}

/// A named controller of a study (the levels of its `controller` axis).
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSpec {
    /// The name, as in the CSV.
    pub name: String,
    /// The family and gains.
    pub family: ControllerFamily,
}

/// The axes a [`StepStudy`] knows: name, unit, what it sets.
pub const AXES: &[(&str, &str, &str)] = &[
    (
        "controller",
        "label",
        "the controller, by ControllerSpec::name",
    ),
    ("hs", "m", "the sea state's significant wave height"),
    ("tp", "s", "the sea state's peak period"),
    (
        "sea_direction",
        "label",
        "the sea's direction over the base DOF, by SeaState::directions",
    ),
    (
        "payload",
        "fraction",
        "the model's last-link mass error, Mismatch::payload",
    ),
    (
        "base_mass",
        "fraction",
        "the model's base mass error, Mismatch::base_mass",
    ),
    (
        "base_stiffness",
        "fraction",
        "the model's base stiffness error, Mismatch::base_stiffness",
    ),
    ("lag", "s", "the actuators' first-order lag on every joint"),
    ("delay", "samples", "the actuators' transport delay"),
    (
        "torque_limit",
        "N m",
        "the torque saturation on every joint",
    ),
    (
        "rate_limit",
        "N m/s",
        "the torque rate limit on every joint",
    ),
    (
        "base_noise",
        "m or rad",
        "the base displacement sensor's noise",
    ),
    ("encoder_noise", "rad", "the joint-angle noise"),
    (
        "zeta",
        "1",
        "the requested damping ratio of the stabilizer, add-on, world-frame and null-space families",
    ),
    ("lqr_base", "1/m²", "the LQR family's base weight"),
];

/// The step experiment on the test bed as a study's experiment: from the plant's posture,
/// a step pulse, the truth plant stepped by RK4 under a sea state, each run's metrics
/// streamed ([`StepMetrics`]): per base DOF the rms displacement, the rms joint error
/// (over all joints) and the rms world-frame tip error, all from [`settle`](Self::settle)
/// on, and the peak applied torque; then what the controller's base damping achieved
/// ([`DAMPING_METRICS`], empty for a controller without base damping).
pub struct StepStudy<F: PlantFamily<N, P>, const N: usize, const P: usize> {
    /// The plant.
    pub plant: F,
    /// The loop: timing (with the run's duration), actuators, sensors; its excitation is
    /// replaced by the sea state's.
    pub testbed: Testbed<N, P>,
    /// The sea state (`None`: no excitation).
    pub sea: Option<SeaState<P>>,
    /// The step pulse's height per joint (rad) about the posture.
    pub amplitude: SVector<f64, N>,
    /// Time between the pulse's switches (s).
    pub half_period: f64,
    /// The tracking bandwidth every family shares (rad/s).
    pub tracking_omega: f64,
    /// The controllers.
    pub controllers: Vec<ControllerSpec>,
    /// The base rate's source.
    pub base_rate: BaseRateSource,
    /// Metrics from this time on (s).
    pub settle: f64,
    truth: F::Plant,
}

impl<F: PlantFamily<N, P>, const N: usize, const P: usize> StepStudy<F, N, P> {
    /// The study's experiment with the default loop (1 kHz control, 10 kHz plant, 10 s),
    /// a pulse of 0.2 rad on every joint every 2 s, tracking at 8 rad/s, the undamped and
    /// the relative-rate stabilizer (ζ = 0.3) controllers, the base rate measured, metrics
    /// from 1 s on; no sea. Errors: the truth plant cannot be built.
    pub fn new(plant: F) -> Result<Self, StudyError> {
        let truth = plant.build(&Mismatch::default())?;
        Ok(Self {
            plant,
            testbed: Testbed::default(),
            sea: None,
            amplitude: SVector::repeat(0.2),
            half_period: 2.0,
            tracking_omega: 8.0,
            controllers: vec![
                ControllerSpec {
                    name: "undamped".into(),
                    family: ControllerFamily::Undamped,
                },
                ControllerSpec {
                    name: "stabilizer".into(),
                    family: ControllerFamily::Stabilizer {
                        zeta: 0.3,
                        relative_rate: true,
                    },
                },
            ],
            base_rate: BaseRateSource::Measured,
            settle: 1.0,
            truth,
        })
    }

    /// The truth plant.
    pub fn truth(&self) -> &F::Plant {
        &self.truth
    }

    /// The reference: the step pulse about the posture.
    pub fn reference(&self) -> StepPulse<N> {
        StepPulse {
            amplitude: self.amplitude,
            offset: self.plant.posture(),
            half_period: self.half_period,
        }
    }

    /// The mismatch of a scenario.
    fn mismatch(s: &Scenario<'_>) -> Mismatch {
        Mismatch {
            payload: s.number("payload").unwrap_or(0.0),
            base_mass: s.number("base_mass").unwrap_or(0.0),
            base_stiffness: s.number("base_stiffness").unwrap_or(0.0),
        }
    }

    /// The loop of a scenario, but its excitation.
    fn loop_of(&self, s: &Scenario<'_>) -> Testbed<N, P> {
        let mut t = Testbed {
            excitation: Excitation::None,
            ..self.testbed.clone()
        };
        if let Some(v) = s.number("lag") {
            t.actuators.lag = SVector::repeat(v);
        }
        if let Some(v) = s.number("delay") {
            // Whole and non-negative: checked with the space.
            t.actuators.delay = v as usize;
        }
        if let Some(v) = s.number("torque_limit") {
            t.actuators.torque_limit = SVector::repeat(v);
        }
        if let Some(v) = s.number("rate_limit") {
            t.actuators.rate_limit = SVector::repeat(v);
        }
        if let Some(v) = s.number("base_noise") {
            t.sensors.base_noise = v;
        }
        if let Some(v) = s.number("encoder_noise") {
            t.sensors.encoder_noise = v;
        }
        // The sensor noise's own stream, apart from the sea's.
        t.sensors.seed = s.seed ^ 0x5EED_0F5E_A5E5_0001;
        t
    }

    /// The sea state's spectrum and force direction of a scenario.
    fn sea_of(&self, s: &Scenario<'_>) -> Option<(Spectrum, SVector<f64, P>)> {
        let sea = self.sea.as_ref()?;
        let spectrum = Spectrum::Jonswap {
            hs: s.number("hs").unwrap_or(sea.hs),
            tp: s.number("tp").unwrap_or(sea.tp),
            gamma: sea.gamma,
        };
        let direction = s
            .label("sea_direction")
            .and_then(|d| sea.directions.iter().find(|(n, _)| n == d))
            .map_or(SVector::repeat(1.0), |(_, v)| *v);
        Some((spectrum, sea.force_per_metre.component_mul(&direction)))
    }

    fn controller_of(&self, s: &Scenario<'_>) -> Result<&ControllerSpec, StudyError> {
        match s.label("controller") {
            None => self.controllers.first(),
            Some(name) => self.controllers.iter().find(|c| c.name == name),
        }
        .ok_or_else(|| StudyError::Axis {
            axis: "controller".into(),
            reason: "no controller of that name".into(),
        })
    }

    /// Run `controller` (fed by the base-rate source; it models the first `PC` base DOF on
    /// `model`) on the truth plant in `testbed` along `trajectory`, the metrics taken
    /// against the unshaped step pulse, and the damping the controller reports.
    fn simulate<MC, const PC: usize>(
        &self,
        controller: &mut dyn Controller<N, PC, Diagnostics = Acceleration<N>>,
        model: &MC,
        testbed: &Testbed<N, P>,
        trajectory: &dyn Trajectory<N>,
    ) -> Result<Outcome, StudyError>
    where
        MC: BaseManipulator<N, PC>,
    {
        let x0 = State::at_rest(self.plant.posture(), SVector::zeros());
        let mut metrics = StepMetrics::new(self.settle);
        let pulse = self.reference();
        let mut observer = AgainstIntended {
            metrics: &mut metrics,
            plant: &self.truth,
            intended: &pulse,
            desired: None,
        };
        let run = match self.base_rate {
            BaseRateSource::Measured => simulate_with(
                &self.truth,
                &mut Rk4Stepper,
                controller,
                trajectory,
                x0,
                testbed,
                &mut observer,
            ),
            BaseRateSource::FilteredDifference(cutoff) => simulate_with(
                &self.truth,
                &mut Rk4Stepper,
                &mut Estimated::new(controller, FilteredDifference::new(cutoff)?),
                trajectory,
                x0,
                testbed,
                &mut observer,
            ),
            BaseRateSource::Kalman(process_noise) => {
                let options = KalmanOptions {
                    sample_time: 1.0 / testbed.timing.sample_rate,
                    measurement_noise: testbed.sensors.base_noise.max(1e-6),
                    process_noise,
                };
                let kalman = SteadyStateKalman::new(model, &self.plant.posture(), &options)?;
                simulate_with(
                    &self.truth,
                    &mut Rk4Stepper,
                    &mut Estimated::new(controller, kalman),
                    trajectory,
                    x0,
                    testbed,
                    &mut observer,
                )
            }
        };
        match run {
            Ok(end) => Ok(Outcome::Completed(
                metrics
                    .values()
                    .into_iter()
                    .map(Some)
                    .chain(damping_fields(end.damping.as_ref()))
                    .collect(),
            )),
            Err(SimulationError::Integration(IntegrationError::Diverged { time, .. })) => {
                Ok(Outcome::Diverged { time })
            }
            Err(e) => Err(e.into()),
        }
    }
}

/// The columns of what a run's base-damping controller achieved
/// ([`Controller::damping_report`], the same report the experiments and the test bed give),
/// after [`StepMetrics`]' in every run of a [`StepStudy`]: the least damping ratio the law
/// gives the base modes over the run; the ratio asked for (a law given by gains or weights
/// asks none); the mean share of the command its bounds let through; 1 where the request
/// exceeds what the run could give ([`DampingWarning::Unachievable`]), else 0. Empty fields
/// (`None`) for a controller without base damping.
pub const DAMPING_METRICS: [&str; 4] = [
    "achieved_damping (1)",
    "requested_damping (1)",
    "command_share (1)",
    "damping_unachievable (1 if warned)",
];

/// A run's [`DAMPING_METRICS`] from its controller's report.
fn damping_fields(report: Option<&DampingReport>) -> [Option<f64>; 4] {
    let Some(r) = report else {
        return [None; 4];
    };
    let unachievable = r
        .warnings()
        .any(|w| matches!(w, DampingWarning::Unachievable { .. }));
    [
        Some(r.achieved),
        r.requested,
        Some(r.share),
        Some(if unachievable { 1.0 } else { 0.0 }),
    ]
}

/// The step metrics of each sample against the intended reference (the unshaped step
/// pulse) rather than the one the controller was given: the same for every family but the
/// shaped one, whose delay then counts as tracking error. The desired tip is redone only
/// when the intended angles change, as the loop does.
struct AgainstIntended<'a, M, const N: usize, const P: usize> {
    metrics: &'a mut StepMetrics<N, P>,
    plant: &'a M,
    intended: &'a StepPulse<N>,
    desired: Option<(SVector<f64, N>, Vector3<f64>)>,
}

impl<M, D: Copy, const N: usize, const P: usize> Observer<N, P, D> for AgainstIntended<'_, M, N, P>
where
    M: TipPosition<N, P>,
{
    fn start(&mut self, samples: usize) -> Result<(), SimulationError> {
        self.desired = None;
        Observer::<N, P, D>::start(&mut *self.metrics, samples)
    }

    fn observe(&mut self, s: &Sample<N, P, D>) -> Flow {
        let q_d = self.intended.at(s.t).q;
        let tip_d = match self.desired {
            Some((q, tip)) if crate::linalg::same_bits(&q, &q_d) => tip,
            _ => {
                let tip = self
                    .plant
                    .tip_position(&State::at_rest(q_d, SVector::zeros()));
                self.desired = Some((q_d, tip));
                tip
            }
        };
        let sample = Sample { q_d, tip_d, ..*s };
        self.metrics.observe(&sample)
    }
}

/// Check that an axis holds numbers (or labels), naming it.
fn kind(space: &ScenarioSpace, name: &str, labels: bool) -> Result<(), StudyError> {
    let Some(i) = space.axis(name) else {
        return Ok(());
    };
    let ok = matches!(space.axes()[i].levels, Levels::Labels(_)) == labels;
    if ok {
        Ok(())
    } else {
        Err(StudyError::Axis {
            axis: name.into(),
            reason: if labels {
                "its levels must be labels".into()
            } else {
                "its levels must be numbers".into()
            },
        })
    }
}

fn labels_among(space: &ScenarioSpace, axis: &str, known: &[&str]) -> Result<(), StudyError> {
    let Some(i) = space.axis(axis) else {
        return Ok(());
    };
    if let Levels::Labels(v) = &space.axes()[i].levels
        && let Some(l) = v.iter().find(|l| !known.contains(&l.as_str()))
    {
        return Err(StudyError::Axis {
            axis: axis.into(),
            reason: format!("'{l}' is not one of {known:?}"),
        });
    }
    Ok(())
}

impl<F: PlantFamily<N, P>, const N: usize, const P: usize> Experiment for StepStudy<F, N, P>
where
    F::Plant: Sync,
{
    fn metrics(&self) -> Vec<String> {
        let mut names = StepMetrics::<N, P>::names();
        names.extend(DAMPING_METRICS.iter().map(|m| m.to_string()));
        names
    }

    fn check_space(&self, space: &ScenarioSpace) -> Result<(), StudyError> {
        for a in space.axes() {
            let known = AXES.iter().find(|(n, _, _)| *n == a.name);
            let Some((name, unit, _)) = known else {
                let names: Vec<&str> = AXES.iter().map(|a| a.0).collect();
                return Err(StudyError::Axis {
                    axis: a.name.clone(),
                    reason: format!("a step study knows the axes {names:?}"),
                });
            };
            kind(space, name, *unit == "label")?;
        }
        let names: Vec<&str> = self.controllers.iter().map(|c| c.name.as_str()).collect();
        if names.is_empty() {
            return Err(StudyError::Axis {
                axis: "controller".into(),
                reason: "the study has no controllers".into(),
            });
        }
        labels_among(space, "controller", &names)?;
        let directions: Vec<&str> = self
            .sea
            .iter()
            .flat_map(|s| s.directions.iter().map(|d| d.0.as_str()))
            .collect();
        labels_among(space, "sea_direction", &directions)?;
        for axis in ["hs", "tp", "sea_direction"] {
            if self.sea.is_none() && space.axis(axis).is_some() {
                return Err(StudyError::Axis {
                    axis: axis.into(),
                    reason: "the study has no sea state".into(),
                });
            }
        }
        if let Some(i) = space.axis("delay")
            && let Levels::Numbers(v) = &space.axes()[i].levels
            && let Some(d) = v.iter().find(|d| !(d.fract() == 0.0 && **d >= 0.0))
        {
            return Err(StudyError::Axis {
                axis: "delay".into(),
                reason: format!("{d} is not a whole number of samples"),
            });
        }
        check::positive("StepStudy::tracking_omega (rad/s)", self.tracking_omega)?;
        check::positive("StepStudy::half_period (s)", self.half_period)?;
        check::non_negative("StepStudy::settle (s)", self.settle)?;
        if self.settle >= self.testbed.timing.duration {
            return Err(ParameterError {
                name: "StepStudy::settle (s)",
                value: self.settle,
                expected: "below the run's duration (the metrics are taken after it)",
            }
            .into());
        }
        check::all_finite("StepStudy::amplitude (rad)", self.amplitude.iter())?;
        // Every grid point's loop, sea and model, checked before any run (the seed does not
        // change what is valid).
        for point in 0..space.points() {
            let s = space.scenario(point * space.seeds());
            let fail = |e: StudyError| StudyError::Run {
                run: s.run,
                source: Box::new(e),
            };
            // A run too long is refused as such (not as the loop's refusal).
            self.plant_steps(&s)?;
            self.loop_of(&s).validate().map_err(|e| fail(e.into()))?;
            if let Some((spectrum, _)) = self.sea_of(&s) {
                spectrum.validate().map_err(|e| fail(e.into()))?;
            }
            Self::mismatch(&s).validate().map_err(|e| fail(e.into()))?;
            self.controller_of(&s)?;
        }
        Ok(())
    }

    fn plant_steps(&self, s: &Scenario<'_>) -> Result<f64, StudyError> {
        // The loop's own refusal of a run too long, reported as the study's.
        let too_long = |steps: f64| StudyError::RunTooLong {
            run: s.run,
            steps,
            limit: crate::integrate::MAX_STEPS,
        };
        match self.loop_of(s).timing.plan() {
            Ok((samples, substeps, _)) => Ok(samples as f64 * substeps as f64),
            Err(SimulationError::TooManySamples { samples, .. }) => Err(too_long(samples)),
            Err(SimulationError::Integration(IntegrationError::TooManySteps { steps, .. })) => {
                Err(too_long(steps))
            }
            Err(e) => Err(e.into()),
        }
    }

    fn run(&self, s: &Scenario<'_>) -> Result<Outcome, StudyError> {
        self.run_family(&self.controller_of(s)?.family, s)
    }
}

impl<F: PlantFamily<N, P>, const N: usize, const P: usize> StepStudy<F, N, P>
where
    F::Plant: Sync,
{
    /// Run `scenario` with the controller `family` in place of the one its `controller`
    /// axis names (the gains a tuner tries on the study's scenarios); the space's `zeta`
    /// and `lqr_base` axes still override the family's gains.
    pub fn run_family(
        &self,
        family: &ControllerFamily,
        s: &Scenario<'_>,
    ) -> Result<Outcome, StudyError> {
        let mut testbed = self.loop_of(s);
        if let Some((spectrum, force)) = self.sea_of(s) {
            let components = self.sea.as_ref().map_or(0, |sea| sea.components);
            testbed.excitation = Excitation::random(&spectrum, force, components, s.seed)?;
        }
        let mismatched = Self::mismatch(s);
        let model = if mismatched == Mismatch::default() {
            None
        } else {
            Some(self.plant.build(&mismatched)?)
        };
        let model = model.as_ref().unwrap_or(&self.truth);
        let pd = Pd::from_poles(self.tracking_omega, 1.0);
        let pulse = self.reference();
        let zeta_of = |zeta: f64| s.number("zeta").unwrap_or(zeta);
        let stabilizer = |zeta: f64, relative_rate: bool| -> Result<Stabilizer<N, P>, StudyError> {
            let zeta = zeta_of(zeta);
            // The rate relative to the slow manifold is the safe default; without it, the
            // paper's exact law (no motion budget, no authority fade).
            Ok(if relative_rate {
                Stabilizer::damping(zeta)?
            } else {
                Stabilizer::paper(FastGain::Damping { zeta })?
            })
        };
        let composite = |st| Erased(CompositeController::new(model, pd, st));
        match *family {
            ControllerFamily::Undamped => {
                self.simulate(&mut composite(Stabilizer::off()), model, &testbed, &pulse)
            }
            ControllerFamily::Stabilizer {
                zeta,
                relative_rate,
            } => self.simulate(
                &mut composite(stabilizer(zeta, relative_rate)?),
                model,
                &testbed,
                &pulse,
            ),
            ControllerFamily::PolePlacement { omega, zeta } => self.simulate(
                &mut composite(Stabilizer::pole_placement(omega, zeta_of(zeta))?),
                model,
                &testbed,
                &pulse,
            ),
            ControllerFamily::AddOn {
                zeta,
                relative_rate,
            } => self.simulate(
                &mut Erased(AddOnController::new(
                    model,
                    pd,
                    stabilizer(zeta, relative_rate)?,
                )),
                model,
                &testbed,
                &pulse,
            ),
            ControllerFamily::Lqr { base, base_rate } => {
                let weights = FullStateWeights::new(
                    self.tracking_omega,
                    s.number("lqr_base").unwrap_or(base),
                    base_rate,
                )?;
                let postures = [pulse.at(0.0).q, pulse.at(self.half_period).q];
                let lqr = FullStateLqr::discrete(model, weights, 1.0 / testbed.timing.sample_rate)?
                    .with_schedule(&postures)?;
                self.simulate(&mut Erased(lqr), model, &testbed, &pulse)
            }
            ControllerFamily::Shaped { kind, omega, zeta } => {
                let shaped = self.shaped(kind, omega, zeta)?;
                self.simulate(&mut composite(Stabilizer::off()), model, &testbed, &shaped)
            }
            ControllerFamily::WorldTip {
                zeta,
                correction_budget,
            } => {
                let world = self.world_tip(model, zeta_of(zeta), correction_budget)?;
                self.simulate(&mut Erased(world), model, &testbed, &pulse)
            }
            ControllerFamily::NullSpace {
                base_zeta,
                return_omega,
            } => {
                let rns = self.null_space(model, zeta_of(base_zeta), return_omega)?;
                let view = *rns.model();
                self.simulate(&mut Erased(rns), &view, &testbed, &pulse)
            }
        }
    }

    /// Whether `family` can run on this study's plant, before any run: the world-frame
    /// and null-space families need a planar tip (and the null space a redundant arm on a
    /// translating base), the shaper a valid design. Errors name the family and why
    /// ([`StudyError::Unsupported`], or the controller's own refusal).
    pub fn check_family(&self, family: &ControllerFamily) -> Result<(), StudyError> {
        match *family {
            ControllerFamily::Shaped { kind, omega, zeta } => {
                self.shaped(kind, omega, zeta)?;
            }
            ControllerFamily::WorldTip {
                zeta,
                correction_budget,
            } => {
                self.world_tip(&self.truth, zeta, correction_budget)?;
            }
            ControllerFamily::NullSpace {
                base_zeta,
                return_omega,
            } => {
                self.null_space(&self.truth, base_zeta, return_omega)?;
            }
            _ => {}
        }
        Ok(())
    }

    /// The step pulse through the shaper `kind` designed for `(omega, zeta)`, from rest at
    /// the posture.
    fn shaped(
        &self,
        kind: ShaperKind,
        omega: f64,
        zeta: f64,
    ) -> Result<ShapedTrajectory<StepPulse<N>, N>, StudyError> {
        Ok(ShapedTrajectory::new(
            self.reference(),
            Shaper::design(kind, omega, zeta)?,
            self.plant.posture(),
        ))
    }

    /// `model` with its planar tip, or the refusal of `family`, which needs it.
    fn planar<'m>(
        model: &'m F::Plant,
        family: &'static str,
    ) -> Result<&'m dyn PlanarTip<N, P>, StudyError> {
        F::planar_tip(model).ok_or(StudyError::Unsupported {
            family,
            reason: "it needs a planar tip's kinematics (the plant is not a planar arm)",
        })
    }

    /// World-frame tip tracking on `model` at the tracking bandwidth, its stabilizer at
    /// `zeta` (the safe variant), its correction bounded by `budget` (rad).
    fn world_tip<'m>(
        &self,
        model: &'m F::Plant,
        zeta: f64,
        budget: f64,
    ) -> Result<WorldTip<'m, N, P>, StudyError> {
        let tip = Self::planar(model, "world-frame tip tracking")?;
        Ok(WorldTipTracking::new(
            tip,
            Pd::from_poles(self.tracking_omega, 1.0),
            Stabilizer::damping(zeta)?,
            DampedLeastSquares::default(),
        )?
        .with_correction_budget(budget)?)
    }

    /// Reaction-null-space control on `model`'s first base DOF: the tip task at the
    /// tracking bandwidth, the base pair at ratio `base_zeta` (its own frequency), the
    /// return pair at `return_omega` (critically damped).
    fn null_space<'m>(
        &self,
        model: &'m F::Plant,
        base_zeta: f64,
        return_omega: f64,
    ) -> Result<ReactionNullSpace<FirstBaseDof<&'m dyn PlanarTip<N, P>, P>, N>, StudyError> {
        let family = "reaction null space";
        let tip = Self::planar(model, family)?;
        if !tip.base_translational() {
            return Err(StudyError::Unsupported {
                family,
                reason: "it needs a translating base (the plant's base rotates)",
            });
        }
        let options = RnsOptions {
            task_omega: self.tracking_omega,
            null_space: NullSpaceLaw::Damping(NullSpaceDamping {
                base_zeta,
                return_omega,
                ..NullSpaceDamping::default()
            }),
            ..RnsOptions::default()
        };
        Ok(ReactionNullSpace::new(FirstBaseDof::new(tip)?, options)?)
    }
}

/// The world-frame tip tracking the study builds.
type WorldTip<'m, const N: usize, const P: usize> =
    WorldTipTracking<&'m dyn PlanarTip<N, P>, Pd<N>, N, P>;

/// The step study's metrics of one run, accumulated sample by sample (nothing kept): from
/// `settle` on, the rms of each base coordinate, of the joint-error norm and of the
/// world-frame tip error; over the whole run, the peak applied torque.
#[derive(Debug, Clone)]
pub struct StepMetrics<const N: usize, const P: usize> {
    settle: f64,
    base: SVector<f64, P>,
    joint: f64,
    tip: f64,
    count: usize,
    peak_torque: f64,
}

impl<const N: usize, const P: usize> StepMetrics<N, P> {
    /// Metrics from time `settle` (s) on.
    pub fn new(settle: f64) -> Self {
        Self {
            settle,
            base: SVector::zeros(),
            joint: 0.0,
            tip: 0.0,
            count: 0,
            peak_torque: 0.0,
        }
    }

    /// The column names, with units.
    pub fn names() -> Vec<String> {
        (1..=P)
            .map(|i| format!("base_rms_{i} (m or rad)"))
            .chain([
                "joint_error_rms (rad)".to_string(),
                "tip_error_rms (m)".to_string(),
                "peak_torque (N m)".to_string(),
            ])
            .collect()
    }

    /// The values, in [`names`](Self::names)' order (NaN for the rms values if no sample
    /// came after `settle`).
    pub fn values(&self) -> Vec<f64> {
        let mean = |sum: f64| (sum / self.count as f64).sqrt();
        self.base
            .iter()
            .map(|s| mean(*s))
            .chain([mean(self.joint), mean(self.tip), self.peak_torque])
            .collect()
    }
}

impl<const N: usize, const P: usize, D> Observer<N, P, D> for StepMetrics<N, P> {
    fn start(&mut self, _samples: usize) -> Result<(), SimulationError> {
        *self = Self::new(self.settle);
        Ok(())
    }

    fn observe(&mut self, s: &Sample<N, P, D>) -> Flow {
        self.peak_torque = s.tau.iter().fold(self.peak_torque, |m, t| m.max(t.abs()));
        if s.t >= self.settle - 1e-12 {
            self.base += s.state.xb.component_mul(&s.state.xb);
            self.joint += s.error().norm_squared();
            self.tip += (s.tip - s.tip_d).norm_squared();
            self.count += 1;
        }
        Flow::Continue
    }
}
