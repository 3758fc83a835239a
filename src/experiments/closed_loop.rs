//! The closed loop as on a real test bed: the controller sampled at a rate with a
//! zero-order hold, the plant integrated by RK4 at a finer step, with optional encoder
//! quantization, seeded base-sensor noise and actuator torque limits.

use super::noise::Gaussian;
use super::trajectory::Trajectory;
use crate::control::Controller;
use crate::error::SimulationError;
use crate::integrate::OdeState;
use crate::model::{BaseManipulator, State, TipKinematics};
use nalgebra::{SVector, Vector2};

/// How the loop is run and measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopOptions {
    /// Controller sample rate (Hz); the torque is held between samples.
    pub sample_rate: f64,
    /// Largest plant integration step (s); shortened to divide the sample period.
    pub plant_step: f64,
    /// Length of the run (s).
    pub duration: f64,
    /// Encoder resolution (rad per count): measured joint angles are rounded to it.
    pub encoder_resolution: Option<f64>,
    /// Standard deviation of the noise on the measured base displacement (m).
    pub base_noise: f64,
    /// Standard deviation of the noise on the measured base rate (m/s).
    pub base_rate_noise: f64,
    /// Seed of the noise.
    pub noise_seed: u64,
    /// Actuator torque limit (N m), applied to every joint.
    pub torque_limit: Option<f64>,
}

impl Default for LoopOptions {
    fn default() -> Self {
        Self {
            sample_rate: 1000.0,
            plant_step: 1e-4,
            duration: 10.0,
            encoder_resolution: None,
            base_noise: 0.0,
            base_rate_noise: 0.0,
            noise_seed: 1,
            torque_limit: None,
        }
    }
}

/// One controller sample of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<const N: usize, const P: usize> {
    /// Time (s).
    pub t: f64,
    /// The plant's true state.
    pub state: State<N, P>,
    /// Desired joint angles.
    pub q_d: SVector<f64, N>,
    /// Applied (held) joint torques.
    pub tau: SVector<f64, N>,
    /// The stabilizer's command `u_f`.
    pub u_f: SVector<f64, N>,
    /// Tip position (world frame, base motion included).
    pub tip: Vector2<f64>,
    /// Desired tip position (desired angles on a base at rest at `x_b = 0`).
    pub tip_d: Vector2<f64>,
}

impl<const N: usize, const P: usize> Sample<N, P> {
    /// The joint error `e = q_d − q`.
    pub fn error(&self) -> SVector<f64, N> {
        self.q_d - self.state.q
    }
}

/// Run `controller` on `plant` along `trajectory` from `x0`.
///
/// Errors: [`SimulationError::BadStep`] for a non-positive sample rate, step or duration;
/// [`SimulationError::Diverged`] naming the time and state when the state stops being
/// finite.
pub fn simulate<M, C, T, const N: usize, const P: usize>(
    plant: &M,
    controller: &C,
    trajectory: &T,
    x0: State<N, P>,
    options: &LoopOptions,
) -> Result<Vec<Sample<N, P>>, SimulationError>
where
    M: BaseManipulator<N, P> + TipKinematics<N, P>,
    C: Controller<N, P> + ?Sized,
    T: Trajectory<N>,
{
    let period = 1.0 / options.sample_rate;
    let ok = |v: f64| v > 0.0 && v.is_finite();
    if !(ok(period) && ok(options.plant_step) && ok(options.duration)) {
        return Err(SimulationError::BadStep {
            step: options.plant_step,
            span: options.duration,
        });
    }
    let substeps = (period / options.plant_step).ceil().max(1.0) as usize;
    let h = period / substeps as f64;
    let n_samples = (options.duration * options.sample_rate).round();
    // The samples are kept in memory: refuse runs that could not be.
    if n_samples > 1e8 {
        return Err(SimulationError::BadStep {
            step: period,
            span: options.duration,
        });
    }
    let n_samples = n_samples as usize;
    let mut noise = Gaussian::new(options.noise_seed);
    let mut samples = Vec::with_capacity(n_samples + 1);
    let mut x = x0;
    // The desired tip is redone only when the desired angles change, bit for bit (between
    // the switches of a step reference they do not).
    let mut desired: Option<(SVector<f64, N>, Vector2<f64>)> = None;
    for k in 0..=n_samples {
        let t = k as f64 * period;
        let measured = measure(&x, options, &mut noise);
        let reference = trajectory.at(t);
        let out = controller
            .control(&measured, &reference)
            .ok_or_else(|| diverged(t, &x, &x))?;
        let mut tau = out.tau;
        if let Some(limit) = options.torque_limit {
            tau = tau.map(|v| v.clamp(-limit, limit));
        }
        let tip_d = match desired {
            Some((q_d, tip)) if same_bits(&q_d, &reference.q) => tip,
            _ => {
                let tip = plant
                    .tip(&State::at_rest(reference.q, SVector::zeros()))
                    .position;
                desired = Some((reference.q, tip));
                tip
            }
        };
        samples.push(Sample {
            t,
            state: x,
            q_d: reference.q,
            tau,
            u_f: out.u_f,
            tip: plant.tip(&x).position,
            tip_d,
        });
        if k == n_samples {
            break;
        }
        if let Err(stop) = plant.rk4_steps(&mut x, &tau, &SVector::zeros(), h, substeps) {
            let at = t + (stop.step + 1) as f64 * h;
            return Err(diverged(at, &stop.last_finite, &x));
        }
    }
    Ok(samples)
}

/// `a` and `b` hold the same numbers bit for bit.
fn same_bits<const N: usize>(a: &SVector<f64, N>, b: &SVector<f64, N>) -> bool {
    a.iter()
        .zip(b.iter())
        .all(|(u, v)| u.to_bits() == v.to_bits())
}

fn diverged<const N: usize, const P: usize>(
    t: f64,
    last: &State<N, P>,
    x: &State<N, P>,
) -> SimulationError {
    SimulationError::Diverged {
        time: t,
        last_finite_state: last.to_vec(),
        state: x.to_vec(),
    }
}

/// What the controller sees: quantized angles, noisy base measurements.
fn measure<const N: usize, const P: usize>(
    x: &State<N, P>,
    o: &LoopOptions,
    noise: &mut Gaussian,
) -> State<N, P> {
    let mut m = *x;
    if let Some(res) = o.encoder_resolution.filter(|r| *r > 0.0) {
        m.q = m.q.map(|v| (v / res).round() * res);
    }
    if o.base_noise > 0.0 {
        m.xb = m.xb.map(|v| v + o.base_noise * noise.sample());
    }
    if o.base_rate_noise > 0.0 {
        m.xbd = m.xbd.map(|v| v + o.base_rate_noise * noise.sample());
    }
    m
}
