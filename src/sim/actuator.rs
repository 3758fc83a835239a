//! Actuators between the controller's command and the plant: a transport delay in
//! samples, torque saturation, a rate limit and a first-order lag per joint.

use crate::error::{ParameterError, check};
use nalgebra::SVector;

/// The actuators' imperfections; the default is ideal (the command is applied at once).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuators<const N: usize> {
    /// First-order lag time constant per joint (s, ≥ 0; 0 for none): `T τ̇ = τ_cmd − τ`.
    pub lag: SVector<f64, N>,
    /// Transport delay (samples): the command computed at sample `k` reaches the
    /// actuators at sample `k + delay` (1 models a one-sample computation delay). Until
    /// then they hold the first command.
    pub delay: usize,
    /// Torque saturation per joint (N m, positive; `+∞` for none).
    pub torque_limit: SVector<f64, N>,
    /// Torque rate limit per joint (N m/s, positive; `+∞` for none).
    pub rate_limit: SVector<f64, N>,
}

impl<const N: usize> Default for Actuators<N> {
    fn default() -> Self {
        Self {
            lag: SVector::zeros(),
            delay: 0,
            torque_limit: SVector::repeat(f64::INFINITY),
            rate_limit: SVector::repeat(f64::INFINITY),
        }
    }
}

/// The longest transport delay accepted (samples).
pub const MAX_DELAY: usize = 10_000;

impl<const N: usize> Actuators<N> {
    /// Ideal actuators with torque saturation `limit` (N m) on every joint.
    pub fn saturated(limit: f64) -> Self {
        Self {
            torque_limit: SVector::repeat(limit),
            ..Self::default()
        }
    }

    /// Check every field (typed error naming it and the value).
    pub(crate) fn validate(&self) -> Result<(), ParameterError> {
        for v in self.lag.iter() {
            check::non_negative("Actuators::lag (s)", *v)?;
        }
        for v in self.torque_limit.iter() {
            check::positive_or_infinite("Actuators::torque_limit (N m)", *v)?;
        }
        for v in self.rate_limit.iter() {
            check::positive_or_infinite("Actuators::rate_limit (N m/s)", *v)?;
        }
        if self.delay > MAX_DELAY {
            return Err(ParameterError {
                name: "Actuators::delay (samples)",
                value: self.delay as f64,
                expected: "at most 10000",
            });
        }
        Ok(())
    }

    /// Whether the applied torque moves between samples (a lag or a rate limit), so that
    /// the plant must be stepped one plant step at a time.
    pub(crate) fn dynamic(&self) -> bool {
        self.lag.iter().any(|t| *t > 0.0) || self.rate_limit.iter().any(|r| r.is_finite())
    }
}

/// The actuators during a run: the delay line and the applied torque.
#[derive(Debug, Clone)]
pub(crate) struct ActuatorState<const N: usize> {
    spec: Actuators<N>,
    /// `e^{−h/T}` per joint at the plant step `h` (0 where there is no lag).
    decay: SVector<f64, N>,
    /// The largest torque change per plant step.
    max_change: SVector<f64, N>,
    line: Vec<SVector<f64, N>>,
    head: usize,
    target: SVector<f64, N>,
    applied: SVector<f64, N>,
    started: bool,
    /// [`Actuators::dynamic`].
    dynamic: bool,
    /// No delay, no saturation and not dynamic: the command is applied as it is.
    ideal: bool,
}

impl<const N: usize> ActuatorState<N> {
    /// Ready for a run with plant step `h` (allocates the delay line once).
    pub fn new(spec: &Actuators<N>, h: f64) -> Self {
        let dynamic = spec.dynamic();
        Self {
            spec: *spec,
            decay: spec.lag.map(|t| if t > 0.0 { (-h / t).exp() } else { 0.0 }),
            max_change: spec.rate_limit * h,
            line: vec![SVector::zeros(); spec.delay],
            head: 0,
            target: SVector::zeros(),
            applied: SVector::zeros(),
            started: false,
            dynamic,
            ideal: spec.delay == 0
                && !dynamic
                && spec.torque_limit.iter().all(|l| *l == f64::INFINITY),
        }
    }

    /// Take the controller's command at a sample; returns the saturated command that now
    /// reaches the actuators (the one from `delay` samples ago).
    pub fn command(&mut self, tau: &SVector<f64, N>) -> SVector<f64, N> {
        if self.ideal {
            (self.target, self.applied, self.started) = (*tau, *tau, true);
            return *tau;
        }
        if !self.started {
            self.line.iter_mut().for_each(|slot| *slot = *tau);
        }
        let arriving = match self.line.get_mut(self.head) {
            Some(slot) => std::mem::replace(slot, *tau),
            None => *tau,
        };
        if !self.line.is_empty() {
            self.head = (self.head + 1) % self.line.len();
        }
        let limit = &self.spec.torque_limit;
        self.target = arriving.zip_map(limit, |v, l| v.clamp(-l, l));
        // Without a lag or a rate limit the actuators apply the target at once; with them,
        // from the first command on, only `advance` moves the applied torque.
        if !self.started || !self.dynamic {
            self.applied = self.target;
        }
        self.started = true;
        self.target
    }

    /// Whether the applied torque moves between samples ([`Actuators::dynamic`]), so that
    /// the loop must [`advance`](Self::advance) it plant step by plant step.
    pub fn dynamic(&self) -> bool {
        self.dynamic
    }

    /// The torque applied now.
    pub fn applied(&self) -> SVector<f64, N> {
        self.applied
    }

    /// Advance the applied torque over one plant step toward the target: the lag's exact
    /// decay, then the rate limit. Returns the torque held over that step.
    pub fn advance(&mut self) -> SVector<f64, N> {
        let lagged = self.target + (self.applied - self.target).component_mul(&self.decay);
        let change = (lagged - self.applied).zip_map(&self.max_change, |d, m| d.clamp(-m, m));
        self.applied += change;
        self.applied
    }
}
