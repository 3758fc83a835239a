//! Base-state estimation: what a controller uses for `ẋ_b` when the loop does not measure
//! it (the paper's test bed measures the base with a force sensor, not a rate sensor).
//!
//! An estimator turns the sampled measurements, and the joint acceleration the controller
//! commanded at the previous sample (the arm's reaction on the base is a known input), into
//! an estimate of `(x_b, ẋ_b)`: the [`FilteredDifference`] of the displacement, or a
//! [`SteadyStateKalman`] filter on the base model. [`Estimated`] puts one in front of any
//! [`Controller`].

use super::{BaseEstimate, Command, Controller, JointAcceleration, Measurement};
use crate::control::ControlError;
use crate::error::{ParameterError, check};
use crate::linalg::{MatrixError, RiccatiError, dare, ldlt, zoh};
use crate::model::DynamicsError;
use crate::model::{BaseManipulator, State};
use crate::reference::Reference;
use nalgebra::{DMatrix, SMatrix, SVector};
use std::fmt;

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

    /// The sample time (s) the estimator was designed for, if any (a discrete filter's).
    fn designed_sample_time(&self) -> Option<f64> {
        None
    }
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
}

impl<const N: usize, const P: usize> BaseEstimator<N, P> for FilteredDifference<P> {
    fn estimate(
        &mut self,
        t: f64,
        m: &Measurement<N, P>,
        _qdd_command: &SVector<f64, N>,
    ) -> Result<(SVector<f64, P>, SVector<f64, P>), ControlError> {
        DynamicsError::check_finite("measured base displacement x_b", m.xb.iter())?;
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
pub struct Estimated<C, E, const N: usize, const P: usize> {
    /// The controller.
    controller: C,
    /// Its estimator.
    estimator: E,
    /// The joint acceleration commanded at the last sample, `ū + u_f`.
    qdd_command: SVector<f64, N>,
    /// The last sample's estimate.
    last: Option<BaseEstimate<P>>,
}

impl<C, E, const N: usize, const P: usize> Estimated<C, E, N, P> {
    /// `controller` fed by `estimator`.
    pub fn new(controller: C, estimator: E) -> Self {
        Self {
            controller,
            estimator,
            qdd_command: SVector::zeros(),
            last: None,
        }
    }

    /// The controller fed (to read what it kept of the run).
    pub fn controller(&self) -> &C {
        &self.controller
    }
}

impl<C, E, const N: usize, const P: usize> Controller<N, P> for Estimated<C, E, N, P>
where
    C: Controller<N, P>,
    C::Diagnostics: JointAcceleration<N>,
    E: BaseEstimator<N, P>,
{
    type Diagnostics = C::Diagnostics;

    fn control(
        &mut self,
        t: f64,
        measurement: &Measurement<N, P>,
        reference: &Reference<N>,
    ) -> Result<Command<N, C::Diagnostics>, ControlError> {
        let (xb, xbd) = self.estimator.estimate(t, measurement, &self.qdd_command)?;
        self.last = Some(BaseEstimate { xb, xbd });
        let estimated = Measurement {
            xb,
            xbd: Some(xbd),
            ..*measurement
        };
        let out = self.controller.control(t, &estimated, reference)?;
        self.qdd_command = out.diagnostics.joint_acceleration();
        Ok(out)
    }

    /// The estimator's design rate, else the controller's.
    fn designed_sample_time(&self) -> Option<f64> {
        self.estimator
            .designed_sample_time()
            .or(self.controller.designed_sample_time())
    }

    fn reset(&mut self) {
        self.controller.reset();
        self.estimator.reset();
        self.qdd_command = SVector::zeros();
        self.last = None;
    }

    fn base_estimate(&self) -> Option<BaseEstimate<P>> {
        self.last
    }

    fn damping_report(&self) -> Option<super::DampingReport> {
        self.controller.damping_report()
    }
}

/// Why a base-state estimator could not be designed.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum EstimatorError {
    /// An option is invalid.
    Parameter(ParameterError),
    /// The model's blocks at the nominal posture cannot be used (singular or not finite).
    Model(DynamicsError),
    /// The discretization failed.
    Discretization(MatrixError),
    /// The filter's Riccati equation has no stabilizing solution.
    Design(RiccatiError),
}

impl fmt::Display for EstimatorError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Parameter(e) => write!(f, "{e}"),
            Self::Model(_) => write!(f, "the base model at the nominal posture cannot be used"),
            Self::Discretization(_) => write!(f, "the discretization of the base model failed"),
            Self::Design(_) => write!(f, "the Kalman filter's design failed"),
        }
    }
}

impl std::error::Error for EstimatorError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Parameter(e) => e.source(),
            Self::Model(e) => Some(e),
            Self::Discretization(e) => Some(e),
            Self::Design(e) => Some(e),
        }
    }
}

impl From<ParameterError> for EstimatorError {
    fn from(e: ParameterError) -> Self {
        Self::Parameter(e)
    }
}

/// The noise levels and sample time a [`SteadyStateKalman`] is designed for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KalmanOptions {
    /// The controller's sample time (s).
    pub sample_time: f64,
    /// Standard deviation of the base displacement sensor's noise (m or rad, positive).
    pub measurement_noise: f64,
    /// Standard deviation of the unknown base acceleration (the excitation, the model's
    /// errors), held over a sample (m/s² or rad/s², positive).
    pub process_noise: f64,
}

/// A steady-state Kalman filter of the base state on the base rows of eq. (4): with the
/// arm's reaction as known input,
///
/// ```text
/// M_bb ẍ_b + C_b ẋ_b + K_b x_b = −M_rbᵀ q̈ − C̄_br(q, q̇) + w,
/// ```
///
/// `q̈` the joint acceleration the controller commanded (exact under eq. 9's
/// linearization), `C̄_br` what the base rows hold beyond `C_b ẋ_b + K_b x_b` (velocity
/// coupling, gravity, spring preload), evaluated at the last estimate and the measured
/// joints, and `w` the unknown force. The linear part is discretized at the sample time by
/// zero-order hold with `M_bb` at a nominal posture (exact for translational bases, whose
/// `M_bb` does not depend on the posture); the known input uses the blocks at the last
/// estimate. The gain is the steady-state one, from the DARE of the
/// discretized model ([`crate::linalg::dare`]), so a step costs a few `P × P` products.
#[derive(Debug, Clone)]
pub struct SteadyStateKalman<M, const N: usize, const P: usize> {
    model: M,
    /// `Φ = [Φ₁₁ Φ₁₂; Φ₂₁ Φ₂₂]`, `Γ = [Γ₁; Γ₂]` (per unit of base acceleration), the gain
    /// `L = [L₁; L₂]` on the innovation.
    phi: [[SMatrix<f64, P, P>; 2]; 2],
    gamma: [SMatrix<f64, P, P>; 2],
    gain: [SMatrix<f64, P, P>; 2],
    /// The posterior estimate and the measured joint state of the last sample.
    last: Option<(SVector<f64, P>, SVector<f64, P>, Measurement<N, P>)>,
    /// The sample time of the discretization (s).
    sample_time: f64,
}

impl<M, const N: usize, const P: usize> SteadyStateKalman<M, N, P>
where
    M: BaseManipulator<N, P>,
{
    /// Design the filter on `model` with `M_bb` at posture `q_nominal`.
    pub fn new(
        model: M,
        q_nominal: &SVector<f64, N>,
        options: &KalmanOptions,
    ) -> Result<Self, EstimatorError> {
        let t = check::positive("KalmanOptions::sample_time (s)", options.sample_time)?;
        let sigma_v = check::positive(
            "KalmanOptions::measurement_noise",
            options.measurement_noise,
        )?;
        let sigma_w = check::positive("KalmanOptions::process_noise", options.process_noise)?;
        DynamicsError::check_finite("nominal posture q", q_nominal.iter())
            .map_err(EstimatorError::Model)?;
        let m_bb = model.mass_blocks(q_nominal, &SVector::zeros()).m_bb;
        let ldl = ldlt(&m_bb).ok_or(EstimatorError::Model(DynamicsError::Singular {
            what: "base mass block M_bb",
        }))?;
        let k = ldl.solve(model.base_stiffness());
        let c = ldl.solve(model.base_damping());
        let n = 2 * P;
        let mut a = DMatrix::zeros(n, n);
        let mut b = DMatrix::zeros(n, P);
        for i in 0..P {
            a[(i, P + i)] = 1.0;
            b[(P + i, i)] = 1.0;
            for j in 0..P {
                a[(P + i, j)] = -k[(i, j)];
                a[(P + i, P + j)] = -c[(i, j)];
            }
        }
        let (phi, gamma) = zoh(&a, &b, t).map_err(EstimatorError::Discretization)?;
        let q = &gamma * gamma.transpose() * (sigma_w * sigma_w);
        let h = DMatrix::from_fn(P, n, |i, j| if i == j { 1.0 } else { 0.0 });
        let r = DMatrix::identity(P, P) * (sigma_v * sigma_v);
        let prior =
            dare(&phi.transpose(), &h.transpose(), &q, &r).map_err(EstimatorError::Design)?;
        let s = &h * &prior * h.transpose() + &r;
        let s_inv = s
            .try_inverse()
            .ok_or(EstimatorError::Design(RiccatiError::NoStabilizingSolution))?;
        let l = &prior * h.transpose() * s_inv;
        let block = |m: &DMatrix<f64>, r0: usize, c0: usize| {
            SMatrix::<f64, P, P>::from_fn(|i, j| m[(r0 + i, c0 + j)])
        };
        Ok(Self {
            model,
            phi: [
                [block(&phi, 0, 0), block(&phi, 0, P)],
                [block(&phi, P, 0), block(&phi, P, P)],
            ],
            gamma: [block(&gamma, 0, 0), block(&gamma, P, 0)],
            gain: [block(&l, 0, 0), block(&l, P, 0)],
            last: None,
            sample_time: t,
        })
    }

    /// The steady-state gain `[L₁; L₂]` on the innovation `y − x̂_b⁻`.
    pub fn gain(&self) -> [SMatrix<f64, P, P>; 2] {
        self.gain
    }

    /// The known base acceleration over the sample after `m`, from the estimate
    /// `(x, v)`, under joint acceleration `qdd`: `M_bb⁻¹ (−M_rbᵀ q̈ − r)`, with `r` what the
    /// base rows hold beyond the filter's linear `K_b x_b + C_b ẋ_b` (the velocity coupling,
    /// gravity, the spring preload, and for rotational DOF gravity's dependence on `x_b`),
    /// all at the estimate.
    fn known_acceleration(
        &self,
        m: &Measurement<N, P>,
        (x, v): (&SVector<f64, P>, &SVector<f64, P>),
        qdd: &SVector<f64, N>,
    ) -> Result<SVector<f64, P>, ControlError> {
        let at = State {
            q: m.q,
            xb: *x,
            qd: m.qd,
            xbd: *v,
        };
        let terms = self.model.terms(&at);
        let linear = self.model.base_stiffness() * x + self.model.base_damping() * v;
        let ldl = ldlt(&terms.mass.m_bb).ok_or(DynamicsError::Singular {
            what: "base mass block M_bb",
        })?;
        Ok(ldl.solve(&(-(terms.mass.m_rb.transpose() * qdd) - (terms.base.total() - linear))))
    }
}

impl<M, const N: usize, const P: usize> BaseEstimator<N, P> for SteadyStateKalman<M, N, P>
where
    M: BaseManipulator<N, P>,
{
    fn estimate(
        &mut self,
        _t: f64,
        m: &Measurement<N, P>,
        qdd_command: &SVector<f64, N>,
    ) -> Result<(SVector<f64, P>, SVector<f64, P>), ControlError> {
        DynamicsError::check_finite("measured base displacement x_b", m.xb.iter())?;
        DynamicsError::check_finite("measured joint angle q", m.q.iter())?;
        DynamicsError::check_finite("measured joint rate q̇", m.qd.iter())?;
        let (x_prior, v_prior) = match &self.last {
            None => (m.xb, SVector::zeros()),
            Some((x, v, before)) => {
                let a = self.known_acceleration(before, (x, v), qdd_command)?;
                let [[p11, p12], [p21, p22]] = &self.phi;
                (
                    p11 * x + p12 * v + self.gamma[0] * a,
                    p21 * x + p22 * v + self.gamma[1] * a,
                )
            }
        };
        let innovation = m.xb - x_prior;
        let x = x_prior + self.gain[0] * innovation;
        let v = v_prior + self.gain[1] * innovation;
        self.last = Some((x, v, *m));
        Ok((x, v))
    }

    fn designed_sample_time(&self) -> Option<f64> {
        Some(self.sample_time)
    }

    fn reset(&mut self) {
        self.last = None;
    }
}
