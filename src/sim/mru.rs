//! A motion reference unit (MRU): what a vessel's motion sensor reports of its deck's
//! motion — late, noisy, and with a slowly drifting bias.
//!
//! Per DOF the reading is the true deck state `latency` earlier, with white noise on the
//! position, rate and acceleration, and a bias on the position that drifts as a random walk
//! (`b_{k+1} = b_k + σ_b √T ξ_k`: its standard deviation grows as `σ_b √t`), as an MRU's
//! heave and angle outputs drift.

use super::noise::Gaussian;
use crate::error::{ParameterError, check};
use crate::model::SupportState;
use nalgebra::SVector;

/// The MRU's imperfections; the default is ideal (no latency, no noise, no drift).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mru<const P: usize> {
    /// The latency (s): the reading is the deck's state this long ago (rounded to whole
    /// samples).
    pub latency: f64,
    /// Standard deviation of the position noise per DOF (m or rad).
    pub position_noise: SVector<f64, P>,
    /// Standard deviation of the rate noise per DOF (m/s or rad/s).
    pub rate_noise: SVector<f64, P>,
    /// Standard deviation of the acceleration noise per DOF (m/s² or rad/s²).
    pub acceleration_noise: SVector<f64, P>,
    /// The bias drift's random-walk intensity per DOF (m/√s or rad/√s).
    pub bias_drift: SVector<f64, P>,
    /// Seed of the noise and the drift.
    pub seed: u64,
}

impl<const P: usize> Default for Mru<P> {
    fn default() -> Self {
        Self {
            latency: 0.0,
            position_noise: SVector::zeros(),
            rate_noise: SVector::zeros(),
            acceleration_noise: SVector::zeros(),
            bias_drift: SVector::zeros(),
            seed: 1,
        }
    }
}

/// The longest MRU latency accepted (s).
pub const MAX_MRU_LATENCY: f64 = 10.0;

impl<const P: usize> Mru<P> {
    /// Check every field (typed error naming it and the value).
    pub(crate) fn validate(&self) -> Result<(), ParameterError> {
        check::non_negative("Mru::latency (s)", self.latency)?;
        if self.latency > MAX_MRU_LATENCY {
            return Err(ParameterError {
                name: "Mru::latency (s)",
                value: self.latency,
                expected: "at most 10 s",
            });
        }
        for (name, v) in [
            ("Mru::position_noise", &self.position_noise),
            ("Mru::rate_noise", &self.rate_noise),
            ("Mru::acceleration_noise", &self.acceleration_noise),
            ("Mru::bias_drift", &self.bias_drift),
        ] {
            for x in v.iter() {
                check::non_negative(name, *x)?;
            }
        }
        Ok(())
    }

    /// The latency in whole samples of `sample_time`.
    pub(crate) fn latency_samples(&self, sample_time: f64) -> usize {
        (self.latency / sample_time).round() as usize
    }
}

/// An MRU during a run: the delay line (allocated once), the noise, the drifting bias.
#[derive(Debug, Clone)]
pub struct MruReader<const P: usize> {
    spec: Mru<P>,
    sample_time: f64,
    line: Vec<SupportState<P>>,
    head: usize,
    filled: bool,
    noise: Gaussian,
    bias: SVector<f64, P>,
}

impl<const P: usize> MruReader<P> {
    /// An MRU read every `sample_time` (s). Errors name a bad field or the sample time.
    pub fn new(spec: &Mru<P>, sample_time: f64) -> Result<Self, ParameterError> {
        spec.validate()?;
        check::positive("MruReader sample time (s)", sample_time)?;
        Ok(Self {
            spec: *spec,
            sample_time,
            line: vec![SupportState::at_rest(); spec.latency_samples(sample_time) + 1],
            head: 0,
            filled: false,
            noise: Gaussian::new(spec.seed),
            bias: SVector::zeros(),
        })
    }

    /// The current bias of the position reading.
    pub fn bias(&self) -> &SVector<f64, P> {
        &self.bias
    }

    /// Take the true deck state now and return the reading (the true state `latency` ago,
    /// the first one until the line has filled, with noise and bias). Allocates nothing.
    pub fn read(&mut self, truth: &SupportState<P>) -> SupportState<P> {
        let len = self.line.len();
        if !self.filled {
            self.line.fill(*truth);
            self.filled = true;
        }
        self.line[self.head] = *truth;
        self.head = (self.head + 1) % len;
        // The oldest entry is the next to be overwritten.
        let late = self.line[self.head % len];
        let s = &self.spec;
        let root_t = self.sample_time.sqrt();
        let noise = &mut self.noise;
        let mut draw = |sigma: f64| {
            if sigma > 0.0 {
                sigma * noise.sample()
            } else {
                0.0
            }
        };
        for k in 0..P {
            self.bias[k] += draw(s.bias_drift[k] * root_t);
        }
        SupportState {
            position: late.position
                + self.bias
                + SVector::from_fn(|k, _| draw(s.position_noise[k])),
            velocity: late.velocity + SVector::from_fn(|k, _| draw(s.rate_noise[k])),
            acceleration: late.acceleration
                + SVector::from_fn(|k, _| draw(s.acceleration_noise[k])),
        }
    }
}
