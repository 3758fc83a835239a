//! The redundant (3-link) variant of the Table 1 arm, and the hold experiment for
//! reaction-null-space control ([`crate::control::ReactionNullSpace`]).
//!
//! Links 1 and 2 are Table 1's point masses (`m₁ = 0.3872 kg` at `a₁ = 0.155 m`,
//! `m₂ = 0.1194 kg` at `a₂ = 0.145 m`), a third link of `a₃ = 0.10 m` carries a `0.05 kg`
//! point mass at its end, on Table 1's base (`M_b = 3.027 kg`, `K_b = 800 N/m`, vertical,
//! 2% damping with the whole arm's mass on it). The reach is `0.40 m`, so the paper's 30 cm
//! circle lies inside it and a tip held on it leaves the arm one direction of self-motion.
//!
//! **Hold**: the base starts at rest displaced by `x_b(0)` (5 mm); the tip holds, in the
//! world frame, the point it starts at; the posture is the one whose vertical centre of
//! mass sits mid-range along the self-motion that keeps the tip there (so that the arm has
//! room to push on the base both ways).

use super::ExperimentError;
use super::metrics::rms;
use crate::control::Controller;
use crate::error::{ParameterError, check};
use crate::model::ModelError;
use crate::model::{
    BaseJoint, BaseManipulator, BaseOrigin, Link, PlanarArmOnBase, PlanarBase, SeedPaper, State,
    TipKinematics,
};
use crate::reference::Reference;
use crate::sim::{PlantStepper, Sample, Testbed, simulate};
use nalgebra::{SMatrix, SVector, Vector2, Vector3};

/// The 3-link arm's parameters: Table 1's (links 1 and 2, base) and the third link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RedundantArm {
    /// Table 1 (links 1 and 2, the base, gravity, base damping ratio).
    pub table1: SeedPaper,
    /// Link 3 length `a₃` (m).
    pub a3: f64,
    /// Link 3 point mass `m₃` (kg).
    pub m3: f64,
}

impl Default for RedundantArm {
    fn default() -> Self {
        Self {
            table1: SeedPaper::default(),
            a3: 0.10,
            m3: 0.05,
        }
    }
}

/// One posture along a tip's self-motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SelfMotionPoint {
    /// Absolute angle of link 3 (rad), the self-motion's parameter.
    pub phi3: f64,
    /// The joint angles.
    pub q: Vector3<f64>,
    /// Height of the arm's centre of mass above the shoulder (m).
    pub com_height: f64,
}

impl RedundantArm {
    /// The arm hanging straight down.
    pub fn hanging() -> Vector3<f64> {
        Vector3::new(-std::f64::consts::FRAC_PI_2, 0.0, 0.0)
    }

    /// The arm's mass `m₁ + m₂ + m₃` (kg).
    pub fn arm_mass(&self) -> f64 {
        self.table1.m1 + self.table1.m2 + self.m3
    }

    /// The reach `a₁ + a₂ + a₃` (m).
    pub fn reach(&self) -> f64 {
        self.table1.a1 + self.table1.a2 + self.a3
    }

    /// `C_b = 2ζ√(K_b (M_b + m₁ + m₂ + m₃))` (N s/m).
    pub fn base_damping(&self) -> f64 {
        let p = &self.table1;
        2.0 * p.damping_ratio * (p.kb * (p.mb + self.arm_mass())).sqrt()
    }

    fn links(&self) -> [Link; 3] {
        let p = &self.table1;
        [
            Link::point_mass(p.a1, p.m1),
            Link::point_mass(p.a2, p.m2),
            Link::point_mass(self.a3, self.m3),
        ]
    }

    /// The plant, `x_b = 0` at the static equilibrium (errors as [`PlanarArmOnBase::new`],
    /// naming a bad parameter).
    pub fn build(&self) -> Result<PlanarArmOnBase<3, 1>, ModelError> {
        self.build_with_links(self.links())
    }

    /// The plant with the same friction on every joint ([`Link::with_friction`]).
    pub fn build_with_friction(
        &self,
        viscous: f64,
        coulomb: f64,
        sharpness: f64,
    ) -> Result<PlanarArmOnBase<3, 1>, ModelError> {
        self.build_with_links(
            self.links()
                .map(|l| l.with_friction(viscous, coulomb, sharpness)),
        )
    }

    fn build_with_links(&self, links: [Link; 3]) -> Result<PlanarArmOnBase<3, 1>, ModelError> {
        let p = &self.table1;
        let base = PlanarBase {
            joints: [BaseJoint::Translation {
                direction: Vector2::new(0.0, 1.0),
            }],
            inertia: SMatrix::<f64, 1, 1>::new(p.mb),
            damping: SMatrix::<f64, 1, 1>::new(self.base_damping()),
            stiffness: SMatrix::<f64, 1, 1>::new(p.kb),
            own_weight: SVector::<f64, 1>::new(p.mb * p.g),
            mount: Vector2::zeros(),
        };
        PlanarArmOnBase::new(links, base, Vector2::new(0.0, -p.g))?
            .with_origin(BaseOrigin::StaticEquilibrium { q: Self::hanging() })
    }

    /// The self-motion that keeps the tip at `tip` (m, from the shoulder, base at rest),
    /// sampled at `samples` angles of link 3 over a full turn, on the elbow branch of sign
    /// `elbow` (`q₂ ≥ 0` for `+1`). Angles with the wrist out of links 1–2's reach are left
    /// out. Allocates (design time).
    pub fn self_motion(
        &self,
        tip: Vector2<f64>,
        elbow: f64,
        samples: usize,
    ) -> Vec<SelfMotionPoint> {
        let p = &self.table1;
        let (a1, a2, a3) = (p.a1, p.a2, self.a3);
        let m = self.arm_mass();
        (0..samples)
            .filter_map(|k| {
                let phi3 =
                    -std::f64::consts::PI + std::f64::consts::TAU * k as f64 / samples as f64;
                let w = tip - a3 * Vector2::new(phi3.cos(), phi3.sin());
                let c2 = (w.norm_squared() - a1 * a1 - a2 * a2) / (2.0 * a1 * a2);
                if !(-1.0..=1.0).contains(&c2) {
                    return None;
                }
                let q2 = elbow.signum() * c2.acos();
                let q1 = w.y.atan2(w.x) - (a2 * q2.sin()).atan2(a1 + a2 * q2.cos());
                let q3 = phi3 - q1 - q2;
                let y1 = a1 * q1.sin();
                let y2 = y1 + a2 * (q1 + q2).sin();
                let com_height = (p.m1 * y1 + p.m2 * y2 + self.m3 * tip.y) / m;
                Some(SelfMotionPoint {
                    phi3,
                    q: Vector3::new(q1, q2, q3),
                    com_height,
                })
            })
            .collect()
    }

    /// The posture that holds the tip at `tip` with the arm's vertical centre of mass
    /// mid-way between its lowest and highest along the self-motion (elbow branch `elbow`),
    /// and that range `(lowest, highest)` (m). Errors if `tip` is out of reach or not
    /// finite.
    pub fn mid_range_posture(
        &self,
        tip: Vector2<f64>,
        elbow: f64,
    ) -> Result<(Vector3<f64>, (f64, f64)), ParameterError> {
        check::finite("RedundantArm::mid_range_posture tip x (m)", tip.x)?;
        check::finite("RedundantArm::mid_range_posture tip y (m)", tip.y)?;
        let points = self.self_motion(tip, elbow, 7200);
        if points.is_empty() {
            return Err(ParameterError {
                name: "RedundantArm::mid_range_posture tip distance (m)",
                value: tip.norm(),
                expected: "within the arm's reach",
            });
        }
        let lo = points
            .iter()
            .map(|p| p.com_height)
            .fold(f64::INFINITY, f64::min);
        let hi = points
            .iter()
            .map(|p| p.com_height)
            .fold(f64::NEG_INFINITY, f64::max);
        let mid = 0.5 * (lo + hi);
        let best = points
            .iter()
            .min_by(|a, b| {
                (a.com_height - mid)
                    .abs()
                    .total_cmp(&(b.com_height - mid).abs())
            })
            .map(|p| p.q)
            .unwrap_or_else(Vector3::zeros);
        Ok((best, (lo, hi)))
    }
}

/// The hold experiment (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct HoldExperiment {
    /// The arm.
    pub arm: RedundantArm,
    /// The posture the reference holds (the tip's world point is where it puts the tip on
    /// the base at rest at zero).
    pub posture: Vector3<f64>,
    /// The base's initial displacement (m).
    pub base_start: f64,
}

/// What the hold experiment measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoldMetrics {
    /// RMS base displacement over the run (m).
    pub base_rms: f64,
    /// The largest `|x_b|` after 1 s over `|x_b(0)|`.
    pub amplitude_after_1s: f64,
    /// The largest world-frame tip error over the run (m).
    pub tip_error_max: f64,
    /// The largest `|τ_i|` over the run (N m).
    pub peak_torque: f64,
    /// The RMS of `|τ|` over the run (N m).
    pub rms_torque: f64,
}

impl HoldExperiment {
    /// The tip 0.25 m out from the shoulder at its height, the posture mid-range along the
    /// self-motion (elbow up), the base starting at `base_start` (m).
    pub fn new(arm: RedundantArm, base_start: f64) -> Result<Self, ExperimentError> {
        check::finite("HoldExperiment base_start (m)", base_start)?;
        let (posture, _) = arm.mid_range_posture(Vector2::new(0.25, 0.0), 1.0)?;
        Ok(Self {
            arm,
            posture,
            base_start,
        })
    }

    /// The reference: hold [`posture`](Self::posture).
    pub fn reference(&self) -> Reference<3> {
        Reference::hold(self.posture)
    }

    /// The initial state: the base at rest at `base_start`, the joints at rest where they
    /// put the tip on its world point (damped Newton steps from the posture).
    pub fn initial_state(&self) -> Result<State<3, 1>, ExperimentError> {
        let plant = self.arm.build()?;
        let xb = SVector::<f64, 1>::new(self.base_start);
        let target = plant
            .tip(&State::at_rest(self.posture, SVector::zeros()))
            .position;
        let mut q = self.posture;
        for _ in 0..20 {
            let j = crate::control::tip_jacobian(&plant, &q, &xb);
            let err = target - plant.tip(&State::at_rest(q, xb)).position;
            let jjt = j * j.transpose();
            let inv = jjt.try_inverse().ok_or(ParameterError {
                name: "HoldExperiment posture",
                value: f64::NAN,
                expected: "a posture where the tip Jacobian has full rank",
            })?;
            q += j.transpose() * (inv * err);
        }
        Ok(State::at_rest(q, xb))
    }

    /// Run `controller` on `plant` (stepped by `stepper`) in `testbed` (whose timing sets
    /// the duration).
    pub fn run<M, S, C>(
        &self,
        plant: &M,
        mut stepper: S,
        controller: &mut C,
        testbed: &Testbed<3, 1>,
    ) -> Result<Vec<Sample<3, 1, C::Diagnostics>>, ExperimentError>
    where
        M: BaseManipulator<3, 1> + TipKinematics<3, 1>,
        S: PlantStepper<M, 3, 1>,
        C: Controller<3, 1>,
    {
        let x0 = self.initial_state()?;
        Ok(simulate(
            plant,
            &mut stepper,
            controller,
            &self.reference(),
            x0,
            testbed,
        )?)
    }

    /// The metrics of a run.
    pub fn metrics<D>(&self, run: &[Sample<3, 1, D>]) -> HoldMetrics {
        let start = run.first().map_or(self.base_start, |s| s.state.xb[0]).abs();
        HoldMetrics {
            base_rms: rms(run.iter().map(|s| s.state.xb[0])),
            amplitude_after_1s: run
                .iter()
                .filter(|s| s.t >= 1.0 - 1e-12)
                .map(|s| s.state.xb[0].abs())
                .fold(0.0, f64::max)
                / start,
            tip_error_max: run
                .iter()
                .map(|s| (s.tip - s.tip_d).norm())
                .fold(0.0, f64::max),
            peak_torque: run.iter().map(|s| s.tau.amax()).fold(0.0, f64::max),
            rms_torque: rms(run.iter().map(|s| s.tau.norm())),
        }
    }
}
