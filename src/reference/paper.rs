//! The paper's desired joint trajectories: the step pulse of Fig. 8 and the sweep of Fig. 12.

use super::{Reference, Trajectory};
use nalgebra::SVector;

/// The step pulse of Fig. 8: every joint's desired angle alternates between `offset +
/// amplitude` and `offset`, switching every `half_period` seconds, starting high.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepPulse<const N: usize> {
    /// Pulse height per joint (rad).
    pub amplitude: SVector<f64, N>,
    /// The low level per joint (rad).
    pub offset: SVector<f64, N>,
    /// Time between switches (s).
    pub half_period: f64,
}

impl<const N: usize> StepPulse<N> {
    /// The paper's pulse: 1 rad on every joint, switching every 1 s, from `offset`.
    pub fn paper(offset: SVector<f64, N>) -> Self {
        Self {
            amplitude: SVector::repeat(1.0),
            offset,
            half_period: 1.0,
        }
    }
}

impl<const N: usize> Trajectory<N> for StepPulse<N> {
    fn at(&self, t: f64) -> Reference<N> {
        let high = (t / self.half_period).floor() as i64 % 2 == 0;
        Reference::hold(if high {
            self.offset + self.amplitude
        } else {
            self.offset
        })
    }
    fn switch_times(&self, until: f64) -> Vec<f64> {
        (0..)
            .map(|k| k as f64 * self.half_period)
            .take_while(|t| *t <= until)
            .collect()
    }
}

/// Fig. 12: joint 1 sweeps `sweep` radians in `duration` seconds with a minimum-jerk
/// (quintic) profile, starting and ending at rest, while the other joints hold `start`.
/// With a straight arm (θ₂ = 0) the tip draws a circle of radius `a₁ + a₂`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointSweep<const N: usize> {
    /// The posture at `t = 0`.
    pub start: SVector<f64, N>,
    /// The swept angle of joint 1 (rad).
    pub sweep: f64,
    /// The sweep time (s).
    pub duration: f64,
}

impl<const N: usize> Trajectory<N> for JointSweep<N> {
    fn at(&self, t: f64) -> Reference<N> {
        let s = (t / self.duration).clamp(0.0, 1.0);
        // s ↦ 10s³ − 15s⁴ + 6s⁵ and its derivatives.
        let p = s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
        let inside = if (0.0..1.0).contains(&s) { 1.0 } else { 0.0 };
        let dp = inside * 30.0 * s * s * (1.0 - s) * (1.0 - s) / self.duration;
        let ddp = inside * 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (self.duration * self.duration);
        let mut r = Reference::hold(self.start);
        r.q[0] += self.sweep * p;
        r.qd[0] = self.sweep * dp;
        r.qdd[0] = self.sweep * ddp;
        r
    }
}
