//! What damping the arm can add to each base mode at a posture, within its actuators'
//! torque, its joint-rate limit and a joint-motion budget: the question to answer before
//! tuning any base-damping controller (issue 23).
//!
//! Under the linearizing torque of eq. (9) the joints obey `q̈ = u` and the base's offset
//! from the slow manifold `η̈ + M_bb⁻¹C_b η̇ + K̄^cl η = H̄^a u` (eq. 26 with `C_b`). In the
//! mass-normalized modes `φ_i` of `(M̄_bb, K_b)` (`η = Σ φ_i r_i`) mode `i` reads
//! `r̈_i + 2ζ₀ω_i ṙ_i + ω_i² r_i = b_iᵀ u` with the **modal participation**
//! `b_i = −M̄_rb φ_i` (N): how strongly the joint accelerations reach the mode. The joint
//! acceleration that pushes on mode `i` alone, with the least norm, is `u = d_i a` with
//! `d_i = H̄^a⁺ φ_i` (the pseudo-inverse the damping stabilizer uses, so that
//! `H̄^a d_i = φ_i`); its **authority** is `1/‖d_i‖`, the modal acceleration per unit of
//! joint acceleration.
//!
//! Adding `Δζ` to a mode that moves as `r_i = A sin ω_i t` takes the modal force
//! `2Δζ ω_i ṙ_i`, that is joint accelerations of amplitude `2Δζ ω² A |d_i|` (per joint), joint
//! rates `2Δζ ω A |d_i|`, joint motion `2Δζ A |d_i|` and torques `2Δζ ω² A |S d_i|` on top of
//! the static torque at the posture (`S = M_r − M_rb M_bb⁻¹ M_rbᵀ`, eq. 9's Schur
//! complement). Each is linear in `Δζ`, so the damping the arm can add is the least of the
//! limits over these demands ([`ModeAuthority::added_damping`]): any damping is achievable
//! by a linear law on a linear model; what bounds it is how far the base moves (`A`) and
//! what the actuators allow. The amplitude `A` is given as the base excursion to counter per
//! base coordinate (the mode's amplitude is where its first coordinate reaches it).

use super::fast_subsystem_modes;
use crate::error::{ParameterError, check};
use crate::inverse::FeedbackLinearization;
use crate::linalg::ldlt;
use crate::model::{BaseManipulator, DynamicsError, State};
use crate::perturbation::SlowFast;
use nalgebra::{SMatrix, SVector};
use std::fmt;

/// The actuators' limits and the joint-motion budget the added damping may use, per joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits<const N: usize> {
    /// Torque limit (N m); the static torque at the posture is taken from it first.
    pub torque: SVector<f64, N>,
    /// Joint-rate limit (rad/s).
    pub rate: SVector<f64, N>,
    /// Joint-motion budget: the amplitude of joint motion the damping may cause (rad).
    pub motion: SVector<f64, N>,
}

impl<const N: usize> JointLimits<N> {
    /// The same limits on every joint: `torque` (N m), `rate` (rad/s), `motion` (rad);
    /// `+∞` for none. Errors name a limit that is not positive.
    pub fn uniform(torque: f64, rate: f64, motion: f64) -> Result<Self, ParameterError> {
        let l = Self {
            torque: SVector::repeat(torque),
            rate: SVector::repeat(rate),
            motion: SVector::repeat(motion),
        };
        l.validate()?;
        Ok(l)
    }

    /// Check every limit: positive, or `+∞` for none (errors name it and the value).
    pub fn validate(&self) -> Result<(), ParameterError> {
        for v in self.torque.iter() {
            check::positive_or_infinite("JointLimits::torque (N m)", *v)?;
        }
        for v in self.rate.iter() {
            check::positive_or_infinite("JointLimits::rate (rad/s)", *v)?;
        }
        for v in self.motion.iter() {
            check::positive_or_infinite("JointLimits::motion (rad)", *v)?;
        }
        Ok(())
    }
}

/// Which limit bounds the damping a mode can get.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Binding {
    /// The torque of this joint (after the static torque at the posture).
    Torque {
        /// Joint index (0-based).
        joint: usize,
    },
    /// The rate limit of this joint.
    Rate {
        /// Joint index (0-based).
        joint: usize,
    },
    /// The joint-motion budget of this joint.
    Motion {
        /// Joint index (0-based).
        joint: usize,
    },
    /// The arm cannot push on the mode at this posture (its authority is lost).
    Authority,
    /// Nothing: no limit is finite.
    None,
}

impl fmt::Display for Binding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Torque { joint } => write!(f, "torque {}", joint + 1),
            Self::Rate { joint } => write!(f, "rate {}", joint + 1),
            Self::Motion { joint } => write!(f, "motion {}", joint + 1),
            Self::Authority => write!(f, "authority"),
            Self::None => write!(f, "none"),
        }
    }
}

/// One base mode at a posture: its own damping, the arm's authority on it, and what each
/// unit of added damping ratio demands of each joint at the given base excursion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeAuthority<const N: usize> {
    /// Natural frequency `ω_i` with the joints held (rad/s).
    pub natural_frequency: f64,
    /// The mode's own damping ratio `ζ₀` (from `C_b`).
    pub own_damping: f64,
    /// The modal amplitude `A` the demands are for (mass-normalized modal units).
    pub amplitude: f64,
    /// `‖b_i‖ = ‖M̄_rb φ_i‖`: how strongly the joint accelerations reach the mode.
    pub participation: f64,
    /// `1/‖d_i‖`: the mode's acceleration per unit of the joint acceleration that pushes on
    /// it alone (0 where the arm has lost authority).
    pub authority: f64,
    /// Joint torque amplitude per unit added damping ratio, `2ω²A|S d_i|` (N m).
    pub torque_per_zeta: SVector<f64, N>,
    /// Joint rate amplitude per unit added damping ratio, `2ωA|d_i|` (rad/s).
    pub rate_per_zeta: SVector<f64, N>,
    /// Joint motion amplitude per unit added damping ratio, `2A|d_i|` (rad).
    pub motion_per_zeta: SVector<f64, N>,
    /// The torque the posture itself takes, `|τ₀|` at rest (N m).
    pub static_torque: SVector<f64, N>,
}

impl<const N: usize> ModeAuthority<N> {
    /// The largest added damping ratio `Δζ` within `limits`, and the limit that binds it
    /// (the least of `limit / demand` over the joints and the three limits).
    pub fn added_damping(&self, limits: &JointLimits<N>) -> (f64, Binding) {
        if self.authority <= 0.0 {
            return (0.0, Binding::Authority);
        }
        let mut best = (f64::INFINITY, Binding::None);
        let mut consider = |limit: f64, demand: f64, binding: Binding| {
            let z = if demand > 0.0 {
                (limit / demand).max(0.0)
            } else {
                f64::INFINITY
            };
            if z < best.0 {
                best = (z, binding);
            }
        };
        for j in 0..N {
            let available = limits.torque[j] - self.static_torque[j];
            consider(
                available,
                self.torque_per_zeta[j],
                Binding::Torque { joint: j },
            );
            consider(
                limits.rate[j],
                self.rate_per_zeta[j],
                Binding::Rate { joint: j },
            );
            consider(
                limits.motion[j],
                self.motion_per_zeta[j],
                Binding::Motion { joint: j },
            );
        }
        best
    }

    /// The damping ratio the mode reaches within `limits`: its own plus the largest added.
    pub fn achievable_damping(&self, limits: &JointLimits<N>) -> f64 {
        self.own_damping + self.added_damping(limits).0
    }
}

/// The base modes' authorities at one posture (sorted by frequency), for given limits.
#[derive(Debug, Clone, PartialEq)]
pub struct Achievability<const N: usize, const P: usize> {
    /// The posture (rad).
    pub posture: SVector<f64, N>,
    /// The base excursion the demands are for, per base coordinate (m or rad).
    pub excursion: SVector<f64, P>,
    /// The limits of [`Display`](fmt::Display) and [`damping`](Self::damping).
    pub limits: JointLimits<N>,
    /// One per base mode, by frequency.
    pub modes: Vec<ModeAuthority<N>>,
}

impl<const N: usize, const P: usize> Achievability<N, P> {
    /// The achievable damping ratio of each mode within the limits, with the binding limit.
    pub fn damping(&self) -> Vec<(f64, Binding)> {
        self.modes
            .iter()
            .map(|m| {
                let (dz, b) = m.added_damping(&self.limits);
                (m.own_damping + dz, b)
            })
            .collect()
    }

    /// The achievable damping ratio of each mode within the limits but a motion budget of
    /// `motion` rad on every joint: the frontier between base damping and joint motion.
    pub fn frontier(&self, motion: f64) -> Vec<f64> {
        let limits = JointLimits {
            motion: SVector::repeat(motion),
            ..self.limits
        };
        self.modes
            .iter()
            .map(|m| m.achievable_damping(&limits))
            .collect()
    }
}

impl<const N: usize, const P: usize> fmt::Display for Achievability<N, P> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let q: Vec<String> = self.posture.iter().map(|v| format!("{v:.2}")).collect();
        writeln!(f, "achievable base damping at q = [{}] rad", q.join(", "))?;
        writeln!(
            f,
            "{:<5} {:>9} {:>7} {:>13} {:>10} {:>10} {:>10}",
            "mode", "ω (rad/s)", "ζ own", "participation", "authority", "ζ reached", "bound by"
        )?;
        for (i, (m, (z, b))) in self.modes.iter().zip(self.damping()).enumerate() {
            let z = if z.is_finite() {
                format!("{z:.4}")
            } else {
                "any".into()
            };
            writeln!(
                f,
                "{:<5} {:>9.3} {:>7.4} {:>13.3e} {:>10.3e} {:>10} {:>10}",
                i + 1,
                m.natural_frequency,
                m.own_damping,
                m.participation,
                m.authority,
                z,
                b.to_string()
            )?;
        }
        Ok(())
    }
}

/// Why an achievability could not be computed.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum AchievabilityError {
    /// A limit, the excursion or the posture is invalid.
    Parameter(ParameterError),
    /// The model cannot be evaluated or factored at the posture.
    Dynamics(DynamicsError),
}

impl fmt::Display for AchievabilityError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Parameter(e) => write!(f, "{e}"),
            Self::Dynamics(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for AchievabilityError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            // Transparent wrappers: their text is the inner error's, so is their cause.
            Self::Parameter(e) => e.source(),
            Self::Dynamics(e) => e.source(),
        }
    }
}

impl From<ParameterError> for AchievabilityError {
    fn from(e: ParameterError) -> Self {
        Self::Parameter(e)
    }
}

impl From<DynamicsError> for AchievabilityError {
    fn from(e: DynamicsError) -> Self {
        Self::Dynamics(e)
    }
}

/// The achievable damping of every base mode at posture `q` (module docs), the base moving
/// by `excursion` (per base coordinate, m or rad, positive) and the joints within `limits`.
///
/// Errors name an invalid limit or excursion, a non-finite posture, or a model that cannot
/// be factored there.
pub fn achievability<M, const N: usize, const P: usize>(
    model: &M,
    q: &SVector<f64, N>,
    excursion: &SVector<f64, P>,
    limits: &JointLimits<N>,
) -> Result<Achievability<N, P>, AchievabilityError>
where
    M: BaseManipulator<N, P>,
{
    limits.validate()?;
    for v in excursion.iter() {
        check::positive("achievability excursion", *v)?;
    }
    let modes = fast_subsystem_modes(model, q)?;
    let zero = SVector::<f64, N>::zeros();
    let sf = SlowFast::new(model, q, &zero, &zero)?;
    let rest = State::at_rest(*q, SVector::zeros());
    let terms = model.terms(&rest);
    let fl = FeedbackLinearization::from_terms(&terms)?;
    let static_torque = fl.torque(&zero).abs();
    let hht = sf.h_a * sf.h_a.transpose();
    // Authority to rounding, judged as the controllability test judges it.
    let floor = 1e-10 * sf.authority_scale();
    let invertible =
        N >= P && ldlt(&(hht - SMatrix::<f64, P, P>::identity() * (floor * floor))).is_some();
    let gram = ldlt(&hht).filter(|_| invertible);
    let modes = modes
        .iter()
        .map(|m| {
            let phi = SVector::<f64, P>::from_fn(|i, _| m.shape[i]);
            let amplitude = phi
                .iter()
                .zip(excursion.iter())
                .map(|(p, e)| e / p.abs())
                .fold(f64::INFINITY, f64::min);
            let b = -(terms.mass.m_rb * phi);
            let w = m.natural_frequency;
            let (authority, d) = match &gram {
                Some(g) => {
                    let d = sf.h_a.transpose() * g.solve(&phi);
                    (1.0 / d.norm(), d)
                }
                None => (0.0, SVector::zeros()),
            };
            ModeAuthority {
                natural_frequency: w,
                own_damping: m.damping_ratio,
                amplitude,
                participation: b.norm(),
                authority,
                torque_per_zeta: fl.schur_mul(&d).abs() * (2.0 * w * w * amplitude),
                rate_per_zeta: d.abs() * (2.0 * w * amplitude),
                motion_per_zeta: d.abs() * (2.0 * amplitude),
                static_torque,
            }
        })
        .collect();
    Ok(Achievability {
        posture: *q,
        excursion: *excursion,
        limits: *limits,
        modes,
    })
}

/// [`achievability`] at each of `postures`: where the arm can add the most damping (a scan
/// over the postures a task allows). Errors as [`achievability`], at the first posture that
/// fails.
pub fn scan<M, const N: usize, const P: usize>(
    model: &M,
    postures: &[SVector<f64, N>],
    excursion: &SVector<f64, P>,
    limits: &JointLimits<N>,
) -> Result<Vec<Achievability<N, P>>, AchievabilityError>
where
    M: BaseManipulator<N, P>,
{
    postures
        .iter()
        .map(|q| achievability(model, q, excursion, limits))
        .collect()
}

/// The index into `scan` of the posture where mode `mode` reaches the most damping (`None`
/// for an empty scan or a mode it does not have).
pub fn best_posture<const N: usize, const P: usize>(
    scan: &[Achievability<N, P>],
    mode: usize,
) -> Option<usize> {
    scan.iter()
        .enumerate()
        .filter_map(|(i, a)| a.damping().get(mode).map(|(z, _)| (i, *z)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}
