//! Base-state estimation: what a controller uses for `ẋ_b` when the loop does not measure
//! it (the paper's test bed measures the base with a force sensor, not a rate sensor).
//!
//! An estimator turns the sampled measurements, and the joint acceleration the controller
//! commanded at the previous sample (the arm's reaction on the base is a known input), into
//! an estimate of `(x_b, ẋ_b)`. [`Estimated`] puts one in front of any [`Controller`].

use super::{ControlOutput, Controller, Measurement, Reference};
use crate::error::{ControlError, ParameterError, check};
use nalgebra::SVector;

/// An estimator of the base state `(x_b, ẋ_b)` from sampled measurements.
pub trait BaseEstimator<const N: usize, const P: usize> {
    /// The estimate at sample time `t` (s) from the measurement and the joint acceleration
    /// `qdd_command` the controller commanded over the sample before (zero at the first).
    fn estimate(
        &mut self,
        t: f64,
        measurement: &Measurement<N, P>,
        qdd_command: &SVector<f64, N>,
    ) -> Result<(SVector<f64, P>, SVector<f64, P>), ControlError>;

    /// Forget the past (before a new run).
    fn reset(&mut self);
}

/// The base rate as the measured displacement's difference quotient, low-pass filtered
/// (first order, exact discretization at the actual sample spacing): `v ← a v + (1 − a) Δx/Δt`
/// with `a = e^{−ω_c Δt}`. The displacement passes unfiltered. It lags the rate by about
/// `1/ω_c` at low frequency, which costs the stabilizer damping at the base's frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilteredDifference<const P: usize> {
    cutoff: f64,
    last: Option<(f64, SVector<f64, P>)>,
    rate: SVector<f64, P>,
}

impl<const P: usize> FilteredDifference<P> {
    /// A filter with cutoff `cutoff` (rad/s, positive and finite).
    pub fn new(cutoff: f64) -> Result<Self, ParameterError> {
        check::positive("FilteredDifference cutoff (rad/s)", cutoff)?;
        Ok(Self {
            cutoff,
            last: None,
            rate: SVector::zeros(),
        })
    }

    /// The cutoff (rad/s).
    pub fn cutoff(&self) -> f64 {
        self.cutoff
    }
}

impl<const N: usize, const P: usize> BaseEstimator<N, P> for FilteredDifference<P> {
    fn estimate(
        &mut self,
        t: f64,
        m: &Measurement<N, P>,
        _qdd_command: &SVector<f64, N>,
    ) -> Result<(SVector<f64, P>, SVector<f64, P>), ControlError> {
        ControlError::check_finite("measured base displacement x_b", m.xb.iter())?;
        if let Some((t0, x0)) = self.last {
            let dt = t - t0;
            if dt > 0.0 {
                let a = (-self.cutoff * dt).exp();
                self.rate = self.rate * a + (m.xb - x0) * ((1.0 - a) / dt);
            }
        }
        self.last = Some((t, m.xb));
        Ok((m.xb, self.rate))
    }

    fn reset(&mut self) {
        self.last = None;
        self.rate = SVector::zeros();
    }
}

/// A controller fed by a base-state estimator: the estimate replaces the measured base
/// displacement and supplies the rate, whether or not the loop measures one.
#[derive(Debug, Clone)]
pub struct Estimated<C, E, const N: usize> {
    /// The controller.
    pub controller: C,
    /// Its estimator.
    pub estimator: E,
    /// The joint acceleration commanded at the last sample, `ū + u_f`.
    qdd_command: SVector<f64, N>,
}

impl<C, E, const N: usize> Estimated<C, E, N> {
    /// `controller` fed by `estimator`.
    pub fn new(controller: C, estimator: E) -> Self {
        Self {
            controller,
            estimator,
            qdd_command: SVector::zeros(),
        }
    }
}

impl<C, E, const N: usize, const P: usize> Controller<N, P> for Estimated<C, E, N>
where
    C: Controller<N, P>,
    E: BaseEstimator<N, P>,
{
    fn control(
        &mut self,
        t: f64,
        measurement: &Measurement<N, P>,
        reference: &Reference<N>,
    ) -> Result<ControlOutput<N, P>, ControlError> {
        let (xb, xbd) = self.estimator.estimate(t, measurement, &self.qdd_command)?;
        let estimated = Measurement {
            xb,
            xbd: Some(xbd),
            ..*measurement
        };
        let out = self.controller.control(t, &estimated, reference)?;
        self.qdd_command = out.u_bar + out.u_f;
        Ok(out)
    }

    fn reset(&mut self) {
        self.controller.reset();
        self.estimator.reset();
        self.qdd_command = SVector::zeros();
    }
}
