//! Sensors: what the controller measures of the truth plant.

use super::noise::Gaussian;
use crate::control::Measurement;
use crate::error::{ParameterError, check};
use crate::model::State;
use nalgebra::SVector;

/// The sensors; the default measures the whole state exactly (the paper's ideal loop).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensors {
    /// Encoder resolution (rad per count): measured joint angles are rounded to it.
    pub encoder_resolution: Option<f64>,
    /// Standard deviation of the joint-angle noise (rad).
    pub encoder_noise: f64,
    /// Standard deviation of the joint-rate noise (rad/s).
    pub joint_rate_noise: f64,
    /// Joint-rate resolution (rad/s per count): measured joint rates are rounded to it (an
    /// encoder difference over a sample period: the encoder resolution over the period).
    pub rate_resolution: Option<f64>,
    /// Standard deviation of the base displacement sensor's noise (m or rad).
    pub base_noise: f64,
    /// Constant bias of the base displacement sensor (m or rad).
    pub base_bias: f64,
    /// The base rate sensor: `None` if the base rate is not measured, else the standard
    /// deviation of its noise (m/s or rad/s).
    pub base_rate: Option<f64>,
    /// A base accelerometer: `None` if there is none, else its noise's standard deviation
    /// (m/s² or rad/s²).
    pub accelerometer: Option<f64>,
    /// Seed of all the noise.
    pub seed: u64,
}

impl Default for Sensors {
    fn default() -> Self {
        Self {
            encoder_resolution: None,
            encoder_noise: 0.0,
            joint_rate_noise: 0.0,
            rate_resolution: None,
            base_noise: 0.0,
            base_bias: 0.0,
            base_rate: Some(0.0),
            accelerometer: None,
            seed: 1,
        }
    }
}

impl Sensors {
    /// Check every field (typed error naming it and the value).
    pub(crate) fn validate(&self) -> Result<(), ParameterError> {
        if let Some(r) = self.encoder_resolution {
            check::positive("Sensors::encoder_resolution (rad)", r)?;
        }
        check::non_negative("Sensors::encoder_noise (rad)", self.encoder_noise)?;
        check::non_negative("Sensors::joint_rate_noise (rad/s)", self.joint_rate_noise)?;
        if let Some(r) = self.rate_resolution {
            check::positive("Sensors::rate_resolution (rad/s)", r)?;
        }
        check::non_negative("Sensors::base_noise", self.base_noise)?;
        check::finite("Sensors::base_bias", self.base_bias)?;
        if let Some(s) = self.base_rate {
            check::non_negative("Sensors::base_rate noise", s)?;
        }
        if let Some(s) = self.accelerometer {
            check::non_negative("Sensors::accelerometer noise", s)?;
        }
        Ok(())
    }

    /// Whether the measurement is the state itself (no noise, no quantization, rate
    /// measured, no accelerometer).
    pub fn ideal(&self) -> bool {
        *self
            == Self {
                seed: self.seed,
                ..Self::default()
            }
    }
}

/// The sensors during a run.
#[derive(Debug, Clone)]
pub(crate) struct SensorState {
    spec: Sensors,
    noise: Gaussian,
}

impl SensorState {
    pub fn new(spec: &Sensors) -> Self {
        Self {
            spec: *spec,
            noise: Gaussian::new(spec.seed),
        }
    }

    /// Measure the truth state `x` (`PT` base DOF) as a controller with `PC` base DOF sees
    /// it: its first `PC` base coordinates. `xbdd` is the truth base acceleration (read
    /// only with an accelerometer).
    pub fn measure<const N: usize, const PT: usize, const PC: usize>(
        &mut self,
        x: &State<N, PT>,
        xbdd: impl FnOnce() -> SVector<f64, PT>,
    ) -> Measurement<N, PC> {
        let s = &self.spec;
        let noise = &mut self.noise;
        let mut add = |v: f64, sigma: f64| {
            if sigma > 0.0 {
                v + sigma * noise.sample()
            } else {
                v
            }
        };
        let quantized = |v: SVector<f64, N>, resolution: Option<f64>| match resolution {
            Some(res) => v.map(|v| (v / res).round() * res),
            None => v,
        };
        let q = quantized(x.q, s.encoder_resolution).map(|v| add(v, s.encoder_noise));
        let qd = quantized(x.qd, s.rate_resolution).map(|v| add(v, s.joint_rate_noise));
        let xb = SVector::<f64, PC>::from_fn(|i, _| add(x.xb[i] + s.base_bias, s.base_noise));
        let xbd = s
            .base_rate
            .map(|sigma| SVector::<f64, PC>::from_fn(|i, _| add(x.xbd[i], sigma)));
        let xbdd = s.accelerometer.map(|sigma| {
            let a = xbdd();
            SVector::<f64, PC>::from_fn(|i, _| add(a[i], sigma))
        });
        Measurement {
            q,
            qd,
            xb,
            xbd,
            xbdd,
        }
    }
}
