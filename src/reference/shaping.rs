//! Input shaping of the joint reference (Singer and Seering 1990; Singhose, Seering and
//! Singer 1994): the reference convolved with a few impulses, timed and sized from the base
//! mode so that the vibration each impulse excites cancels the others'.
//!
//! For a mode of natural frequency `ω` and damping ratio `ζ`, with damped period
//! `T_d = 2π / (ω√(1−ζ²))` and `K = exp(−ζπ/√(1−ζ²))`:
//!
//! - **ZV**: `[1, K] / (1+K)` at `[0, T_d/2]`;
//! - **ZVD**: `[1, 2K, K²] / (1+K)²` at `[0, T_d/2, T_d]`;
//! - **EI** (tolerance `V`): `[x, yK, xK²]` at `[0, T_d/2, T_d]` with
//!   `x = (1 + VK)/(1+K)²`, `y = 2x − V`. For `ζ = 0` this is the standard closed form
//!   `[(1+V)/4, (1−V)/2, (1+V)/4]`; for `V = 0` it is ZVD; for any `ζ` the amplitudes sum to
//!   one and the residual vibration at the design frequency is exactly `V`. (Singhose's
//!   damped EI also shifts the middle impulse a little in time; this one keeps `T_d/2`, so
//!   its insensitivity band is the undamped EI's only approximately for `ζ > 0`.)
//!
//! The base mode to design for is the one under the linearizing torque of eq. (9), the fast
//! subsystem `K̄^cl = M̄_bb⁻¹K_b` with `C_b` (`crate::analysis::fast_subsystem_modes`).

use super::{Reference, Trajectory};
use crate::error::{ParameterError, check};
use nalgebra::SVector;

/// The most impulses a shaper here has.
pub const MAX_IMPULSES: usize = 3;

/// Which shaper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ShaperKind {
    /// Zero vibration (two impulses, delay `T_d/2`).
    Zv,
    /// Zero vibration and derivative (three impulses, delay `T_d`).
    Zvd,
    /// Extra insensitive with vibration tolerance `V` (three impulses, delay `T_d`); the
    /// usual choice is `V = 0.05`.
    Ei {
        /// Residual vibration allowed at the design frequency (fraction, `0 ≤ V < 1`).
        tolerance: f64,
    },
}

/// An input shaper: impulse amplitudes (summing to one) and times (the first at zero).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shaper {
    amplitudes: [f64; MAX_IMPULSES],
    times: [f64; MAX_IMPULSES],
    len: usize,
}

impl Shaper {
    /// Design a shaper of `kind` for a mode of natural frequency `omega` (rad/s, positive)
    /// and damping ratio `zeta` (`0 ≤ ζ < 1`). Errors name the argument and its value.
    pub fn design(kind: ShaperKind, omega: f64, zeta: f64) -> Result<Self, ParameterError> {
        check::positive("Shaper::design omega (rad/s)", omega)?;
        check::non_negative("Shaper::design zeta", zeta)?;
        if zeta >= 1.0 {
            return Err(ParameterError {
                name: "Shaper::design zeta",
                value: zeta,
                expected: "below 1 (an underdamped mode)",
            });
        }
        let root = (1.0 - zeta * zeta).sqrt();
        let td = 2.0 * std::f64::consts::PI / (omega * root);
        let k = (-zeta * std::f64::consts::PI / root).exp();
        let (amplitudes, len) = match kind {
            ShaperKind::Zv => ([1.0 / (1.0 + k), k / (1.0 + k), 0.0], 2),
            ShaperKind::Zvd => {
                let n = (1.0 + k) * (1.0 + k);
                ([1.0 / n, 2.0 * k / n, k * k / n], 3)
            }
            ShaperKind::Ei { tolerance } => {
                check::non_negative("ShaperKind::Ei tolerance", tolerance)?;
                if tolerance >= 1.0 {
                    return Err(ParameterError {
                        name: "ShaperKind::Ei tolerance",
                        value: tolerance,
                        expected: "below 1",
                    });
                }
                let x = (1.0 + tolerance * k) / ((1.0 + k) * (1.0 + k));
                let y = 2.0 * x - tolerance;
                ([x, y * k, x * k * k], 3)
            }
        };
        Ok(Self {
            amplitudes,
            times: [0.0, 0.5 * td, td],
            len,
        })
    }

    /// The impulse amplitudes.
    pub fn amplitudes(&self) -> &[f64] {
        &self.amplitudes[..self.len]
    }

    /// The impulse times (s).
    pub fn times(&self) -> &[f64] {
        &self.times[..self.len]
    }

    /// The shaper's delay: the last impulse's time (s).
    pub fn delay(&self) -> f64 {
        self.times[self.len - 1]
    }

    /// The residual vibration of a mode (`omega`, `zeta`) after the impulses, as a fraction
    /// of a single unit impulse's: `|Σ Aᵢ e^{ζωtᵢ} e^{iω_d tᵢ}|` (time independent once
    /// the last impulse has passed).
    pub fn residual(&self, omega: f64, zeta: f64) -> f64 {
        let wd = omega * (1.0 - zeta * zeta).sqrt();
        let (mut c, mut s) = (0.0, 0.0);
        for (a, t) in self.amplitudes().iter().zip(self.times()) {
            let g = a * (zeta * omega * t).exp();
            c += g * (wd * t).cos();
            s += g * (wd * t).sin();
        }
        c.hypot(s)
    }
}

/// A reference trajectory convolved with a [`Shaper`]: `q_d`, `q̇_d` and `q̈_d` each the
/// amplitude-weighted sum of the trajectory at `t − tᵢ`. Before `t = 0` the trajectory is
/// taken to hold `initial` at rest. Evaluating it allocates nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapedTrajectory<T, const N: usize> {
    /// The unshaped trajectory.
    trajectory: T,
    /// The shaper.
    shaper: Shaper,
    /// The posture held before `t = 0`.
    initial: SVector<f64, N>,
}

impl<T: Trajectory<N>, const N: usize> ShapedTrajectory<T, N> {
    /// Shape `trajectory`, which held `initial` at rest before `t = 0`.
    pub fn new(trajectory: T, shaper: Shaper, initial: SVector<f64, N>) -> Self {
        Self {
            trajectory,
            shaper,
            initial,
        }
    }
}

impl<T: Trajectory<N>, const N: usize> Trajectory<N> for ShapedTrajectory<T, N> {
    fn at(&self, t: f64) -> Reference<N> {
        let mut r = Reference::hold(SVector::zeros());
        for (a, ti) in self.shaper.amplitudes().iter().zip(self.shaper.times()) {
            let s = if t - ti < 0.0 {
                Reference::hold(self.initial)
            } else {
                self.trajectory.at(t - ti)
            };
            r.q += s.q * *a;
            r.qd += s.qd * *a;
            r.qdd += s.qdd * *a;
        }
        r
    }

    /// The unshaped trajectory's switches (the shaped move starts at each).
    fn switch_times(&self, until: f64) -> Vec<f64> {
        self.trajectory.switch_times(until)
    }
}
