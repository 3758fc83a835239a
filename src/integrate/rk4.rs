//! The classical Runge–Kutta method of order four.

use super::IntegrationError;
use super::{Flow, Observer, OdeState, Outcome, System};

/// Classical RK4 with a fixed step. Holds no buffers: the stages live on the stack, so a
/// step allocates nothing for stack-sized states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4 {
    /// Step size (s).
    pub h: f64,
}

impl Rk4 {
    /// An integrator with step `h`.
    pub fn new(h: f64) -> Self {
        Self { h }
    }

    /// Advance `x` from `t` by one step of size `h` (pass a shorter `h` for a last partial step).
    pub fn step<S: OdeState, F: System<S> + ?Sized>(&self, f: &F, t: f64, x: &mut S, h: f64) {
        classical_step(x, h, &mut |c, y: &S, _: &S| {
            let mut dy = *y;
            f.derivative(t + c * h, y, &mut dy);
            dy
        });
    }
}

/// A right-hand side that sees the stages of one RK4 step, so it can share work between
/// them (see [`classical_step`]). Closures `FnMut(c, y, k) -> slope` implement it.
pub trait StageRate<S> {
    /// The slope at the stage node `t + c h` (`c` = 0, ½, ½, 1) and `y = x + c h k`, with
    /// `k` the previous stage's slope (`x` itself for the first stage, where `c = 0`).
    fn rate(&mut self, c: f64, y: &S, k: &S) -> S;
}

impl<S, F: FnMut(f64, &S, &S) -> S> StageRate<S> for F {
    #[inline(always)]
    fn rate(&mut self, c: f64, y: &S, k: &S) -> S {
        self(c, y, k)
    }
}

/// The classical RK4 tableau over a [`StageRate`]; [`Rk4::step`] is this with the
/// system's derivative as the rate.
#[inline(always)]
pub fn classical_step<S: OdeState>(x: &mut S, h: f64, f: &mut impl StageRate<S>) {
    let x0 = *x;
    let k1 = f.rate(0.0, &x0, &x0);
    let mut y = x0;
    y.axpy(0.5 * h, &k1);
    let k2 = f.rate(0.5, &y, &k1);
    y = x0;
    y.axpy(0.5 * h, &k2);
    let k3 = f.rate(0.5, &y, &k2);
    y = x0;
    y.axpy(h, &k3);
    let k4 = f.rate(1.0, &y, &k3);
    x.axpy(h / 6.0, &k1);
    x.axpy(h / 3.0, &k2);
    x.axpy(h / 3.0, &k3);
    x.axpy(h / 6.0, &k4);
}

/// The most steps one run may take: a step so small that the interval needs more is refused
/// (it would not finish in reasonable time, and its count could overflow).
pub const MAX_STEPS: f64 = 1e9;

/// Integrate `f` from `(t0, x0)` to `t_end` with fixed step `h` (the last step is shortened
/// to land on `t_end`), calling `observer` at the start and after every step.
///
/// Errors: [`IntegrationError::BadStep`] for a non-positive or non-finite step or interval,
/// [`IntegrationError::TooManySteps`] when the interval needs more than [`MAX_STEPS`] steps,
/// and [`IntegrationError::Diverged`] with the time and state as soon as the state stops
/// being finite.
///
/// ```
/// use basedamp::integrate::{integrate, Flow};
/// use nalgebra::Vector2;
/// // A harmonic oscillator, one period.
/// let f = |_t: f64, x: &Vector2<f64>, dx: &mut Vector2<f64>| *dx = Vector2::new(x[1], -x[0]);
/// let tau = 2.0 * std::f64::consts::PI;
/// let end = integrate(&f, 0.0, Vector2::new(1.0, 0.0), tau, 1e-2, |_t, _x: &_| Flow::Continue).unwrap();
/// assert!((end.x[0] - 1.0).abs() < 1e-8);
/// ```
pub fn integrate<S, F, O>(
    f: &F,
    t0: f64,
    x0: S,
    t_end: f64,
    h: f64,
    mut observer: O,
) -> Result<Outcome<S>, IntegrationError>
where
    S: OdeState,
    F: System<S> + ?Sized,
    O: Observer<S>,
{
    let span = t_end - t0;
    if !(h > 0.0 && h.is_finite() && span.is_finite() && span >= 0.0) {
        return Err(IntegrationError::BadStep { step: h, span });
    }
    let steps = (span / h).ceil();
    if steps > MAX_STEPS {
        return Err(IntegrationError::TooManySteps {
            steps,
            limit: MAX_STEPS,
        });
    }
    let rk = Rk4::new(h);
    let mut x = x0;
    if !x.is_finite() {
        return Err(IntegrationError::Diverged {
            time: t0,
            last_finite_state: Vec::new(),
            state: x.to_vec(),
        });
    }
    let mut outcome = Outcome {
        t: t0,
        x,
        steps: 0,
        stopped_early: false,
    };
    if observer.observe(t0, &x) == Flow::Stop {
        outcome.stopped_early = true;
        return Ok(outcome);
    }
    // Count steps by index so that rounding never adds a sliver step.
    let n_full = (span / h).floor() as usize;
    let rest = span - n_full as f64 * h;
    let n = if rest > 1e-9 * h { n_full + 1 } else { n_full };
    for i in 0..n {
        let t = t0 + i as f64 * h;
        let hi = if i == n_full { rest } else { h };
        let prev = x;
        rk.step(f, t, &mut x, hi);
        let t_next = if i + 1 == n { t_end } else { t + hi };
        if !x.is_finite() {
            return Err(IntegrationError::Diverged {
                time: t_next,
                last_finite_state: prev.to_vec(),
                state: x.to_vec(),
            });
        }
        outcome = Outcome {
            t: t_next,
            x,
            steps: i + 1,
            stopped_early: false,
        };
        if observer.observe(t_next, &x) == Flow::Stop {
            outcome.stopped_early = i + 1 < n;
            return Ok(outcome);
        }
    }
    Ok(outcome)
}
