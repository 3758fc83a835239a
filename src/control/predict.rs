//! Deck-motion prediction over the loop's latency: an autoregressive model fitted online by
//! recursive least squares (RLS), one per DOF.
//!
//! A motion-compensating arm acts on a deck state its motion reference unit (MRU) measured
//! some time ago, through actuators that take effect some time later: without prediction
//! the tool lags the deck by the total latency `H`. Wave-induced deck motion is narrow-band
//! and nearly linear, so its future is well predicted by a linear combination of its past,
//! the direct `H`-step-ahead autoregression
//!
//! ```text
//! x(t + H) ≈ Σ_{i<O} θ_i x(t − iΔ)
//! ```
//!
//! with `O` taps `Δ` apart, fitted per DOF by exponentially weighted RLS on the measured
//! samples (regressors `H` old against the newest one). A relation that holds at every `t`
//! holds for its time derivatives with the same `θ`: the MRU's rates and accelerations are
//! predicted with the coefficients fitted on the positions. Until the fit has seen
//! [`PredictorOptions::warm_up`] of data the prediction is the latest measurement (no
//! prediction). The error of each prediction is scored when its time arrives, against the
//! measurement then, next to the error of holding the measurement
//! ([`DeckPredictor::error`]).

use crate::error::{ParameterError, check};
use crate::model::SupportState;
use nalgebra::{SMatrix, SVector};

/// The options of a [`DeckPredictor`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PredictorOptions {
    /// The horizon `H` (s): the total latency to predict over (rounded to whole samples).
    pub horizon: f64,
    /// The spacing `Δ` of the autoregression's taps (s, rounded to whole samples): about a
    /// tenth of the deck's period lets a few taps span its cycle.
    pub spacing: f64,
    /// The time constant of the RLS forgetting (s): how long the fit remembers.
    pub memory: f64,
    /// How long the fit learns before its prediction is used (s).
    pub warm_up: f64,
    /// The sample time (s) the predictor is updated at (the controller's).
    pub sample_time: f64,
}

impl Default for PredictorOptions {
    fn default() -> Self {
        Self {
            horizon: 0.02,
            spacing: 0.5,
            memory: 60.0,
            warm_up: 10.0,
            sample_time: 1e-3,
        }
    }
}

impl PredictorOptions {
    /// Check the options (errors name the field and the value): all positive, the horizon
    /// and the spacing at least one sample.
    pub(crate) fn validate(&self) -> Result<(), ParameterError> {
        check::positive("PredictorOptions::sample_time (s)", self.sample_time)?;
        check::positive("PredictorOptions::memory (s)", self.memory)?;
        check::non_negative("PredictorOptions::warm_up (s)", self.warm_up)?;
        for (name, v) in [
            ("PredictorOptions::horizon (s)", self.horizon),
            ("PredictorOptions::spacing (s)", self.spacing),
        ] {
            check::positive(name, v)?;
            if v < 0.5 * self.sample_time || v > 1e4 * self.sample_time {
                return Err(ParameterError {
                    name,
                    value: v,
                    expected: "between half a sample time and 10⁴ sample times",
                });
            }
        }
        Ok(())
    }
}

/// The prediction error so far, per DOF (m or rad): RMS over the predictions whose time has
/// come since the warm-up, with the RMS error of no prediction (the measurement held over
/// the horizon) over the same samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PredictionError<const P: usize> {
    /// RMS error of the prediction.
    pub predicted: SVector<f64, P>,
    /// RMS error of holding the measurement over the horizon.
    pub held: SVector<f64, P>,
    /// How many predictions were scored.
    pub samples: usize,
}

/// One DOF's recursive least squares fit.
#[derive(Debug, Clone, Copy)]
struct Rls<const O: usize> {
    theta: SVector<f64, O>,
    cov: SMatrix<f64, O, O>,
}

impl<const O: usize> Rls<O> {
    /// The hold predictor (`θ = e₀`) and a diffuse covariance.
    fn new() -> Self {
        Self {
            theta: SVector::from_fn(|i, _| if i == 0 { 1.0 } else { 0.0 }),
            cov: SMatrix::identity() * 1e4,
        }
    }

    /// One exponentially weighted update with forgetting factor `lambda`.
    fn update(&mut self, phi: &SVector<f64, O>, y: f64, lambda: f64) {
        let p_phi = self.cov * phi;
        let denom = lambda + phi.dot(&p_phi);
        if !(denom.is_finite() && denom > 0.0) {
            return;
        }
        let gain = p_phi / denom;
        self.theta += gain * (y - self.theta.dot(phi));
        self.cov = (self.cov - gain * p_phi.transpose()) / lambda;
        // Keep the covariance symmetric against rounding.
        self.cov = (self.cov + self.cov.transpose()) * 0.5;
    }
}

/// The deck-motion predictor (module docs): per DOF an `O`-tap autoregression fitted by RLS.
/// Its history is allocated at construction; an update allocates nothing.
#[derive(Debug, Clone)]
pub struct DeckPredictor<const P: usize, const O: usize = 6> {
    options: PredictorOptions,
    /// The horizon and the tap spacing in samples.
    horizon: usize,
    spacing: usize,
    lambda: f64,
    warm_up: usize,
    /// The measured states, newest at `head`; `count` stored so far (saturating).
    history: Vec<SupportState<P>>,
    head: usize,
    count: usize,
    /// The positions predicted for each of the next `horizon` samples, and whether each
    /// was a prediction (after the warm-up) to score.
    pending: Vec<Option<SVector<f64, P>>>,
    fits: [Rls<O>; P],
    updates: usize,
    sum_predicted: SVector<f64, P>,
    sum_held: SVector<f64, P>,
    scored: usize,
}

impl<const P: usize, const O: usize> DeckPredictor<P, O> {
    /// A predictor with these options (errors name a bad option).
    pub fn new(options: PredictorOptions) -> Result<Self, ParameterError> {
        const { assert!(O > 0, "the autoregression needs at least one tap") };
        options.validate()?;
        let samples = |t: f64| ((t / options.sample_time).round() as usize).max(1);
        let (horizon, spacing) = (samples(options.horizon), samples(options.spacing));
        let len = horizon + (O - 1) * spacing + 1;
        Ok(Self {
            options,
            horizon,
            spacing,
            lambda: (-options.sample_time / options.memory).exp(),
            warm_up: (options.warm_up / options.sample_time).round() as usize,
            history: vec![SupportState::at_rest(); len],
            head: 0,
            count: 0,
            pending: vec![None; horizon],
            fits: [Rls::new(); P],
            updates: 0,
            sum_predicted: SVector::zeros(),
            sum_held: SVector::zeros(),
            scored: 0,
        })
    }

    /// The options.
    pub fn options(&self) -> &PredictorOptions {
        &self.options
    }

    /// Forget everything (a new run).
    pub fn reset(&mut self) {
        self.history.fill(SupportState::at_rest());
        self.pending.fill(None);
        self.head = 0;
        self.count = 0;
        self.fits = [Rls::new(); P];
        self.updates = 0;
        self.sum_predicted = SVector::zeros();
        self.sum_held = SVector::zeros();
        self.scored = 0;
    }

    /// The state stored `lag` samples before the newest.
    fn back(&self, lag: usize) -> &SupportState<P> {
        let len = self.history.len();
        &self.history[(self.head + len - lag) % len]
    }

    /// The taps of DOF `k` of the field `field` (position, velocity, acceleration), the
    /// newest `lag` samples back.
    fn taps(
        &self,
        k: usize,
        lag: usize,
        field: impl Fn(&SupportState<P>) -> &SVector<f64, P>,
    ) -> SVector<f64, O> {
        SVector::from_fn(|i, _| field(self.back(lag + i * self.spacing))[k])
    }

    /// Take the newest measurement, refit, and return the deck state predicted one horizon
    /// ahead of it (the measurement itself during the warm-up). Scores the prediction made
    /// one horizon ago.
    pub fn update(&mut self, measured: &SupportState<P>) -> SupportState<P> {
        let len = self.history.len();
        self.head = (self.head + 1) % len;
        self.history[self.head] = *measured;
        self.count = (self.count + 1).min(len);
        let slot = self.updates % self.horizon;
        if let Some(predicted) = self.pending[slot].take() {
            let held = self.back(self.horizon).position;
            self.sum_predicted += (predicted - measured.position).map(|e| e * e);
            self.sum_held += (held - measured.position).map(|e| e * e);
            self.scored += 1;
        }
        self.updates += 1;
        if self.count < len {
            return *measured;
        }
        for k in 0..P {
            let phi = self.taps(k, self.horizon, |s| &s.position);
            let y = measured.position[k];
            self.fits[k].update(&phi, y, self.lambda);
        }
        if self.updates < len + self.warm_up {
            return *measured;
        }
        let predict = |field: fn(&SupportState<P>) -> &SVector<f64, P>| {
            SVector::<f64, P>::from_fn(|k, _| self.fits[k].theta.dot(&self.taps(k, 0, field)))
        };
        let out = SupportState {
            position: predict(|s| &s.position),
            velocity: predict(|s| &s.velocity),
            acceleration: predict(|s| &s.acceleration),
        };
        self.pending[slot] = Some(out.position);
        out
    }

    /// The prediction error so far (see [`PredictionError`]).
    pub fn error(&self) -> PredictionError<P> {
        let n = self.scored.max(1) as f64;
        PredictionError {
            predicted: (self.sum_predicted / n).map(f64::sqrt),
            held: (self.sum_held / n).map(f64::sqrt),
            samples: self.scored,
        }
    }
}
