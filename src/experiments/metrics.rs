//! The paper's metrics, defined precisely.
//!
//! - **Steady-state tracking error** of a joint over a window: the RMS of its error over
//!   the samples of the window that lie at least `settle` seconds after the latest reference
//!   switch (the settled part of each pulse; the paper's "from 5 to 8 s", Fig. 10(b), with
//!   `settle = 0.5 s`).
//! - **Steady-state base displacement** over a window: the RMS of `x_b` over the window (the
//!   paper's "from 6.25 to 7 s", Fig. 11(e)).
//! - **Normalized RMS** of a signal: its RMS over the whole run divided by the peak `|·|` of
//!   the reference run (the run without the stabilizer), so that both runs share one scale and
//!   their ratio is the ratio of their RMS values (the paper's 0.632 → 0.382).
//! - **Normalized RMS tip error** (circle): the RMS of the world-frame distance between tip
//!   and desired tip, divided by the circle's radius (the paper's 0.447 → 0.155).
//! - **Overshoot** of a joint on a step reference: after each switch, the largest excursion
//!   of the joint past its new desired angle, as a percentage of the switch's jump; the
//!   largest over the switches (the paper's Fig. 9 shows link 1 overshooting).
//! - **Reduction**: `1 − with/without`, in percent.
//! - **Load summary** of a load's time series (a mount force or torque component, see
//!   [`crate::sim::MountLog`]): its peak `|·|`, mean, RMS, the RMS of its fluctuation about
//!   the mean, and the dominant period of that fluctuation, at the highest peak of its
//!   Hann-windowed periodogram (zero-padded to at least four times the series, the peak
//!   refined by a parabola through the three highest bins).

use crate::error::{ParameterError, check};
use crate::sim::Sample;
use std::f64::consts::TAU;

/// Root mean square; zero for no values.
pub fn rms(values: impl IntoIterator<Item = f64>) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for v in values {
        sum += v * v;
        n += 1;
    }
    if n == 0 { 0.0 } else { (sum / n as f64).sqrt() }
}

/// The samples with `t0 ≤ t ≤ t1`.
pub fn window<const N: usize, const P: usize, D>(
    s: &[Sample<N, P, D>],
    t0: f64,
    t1: f64,
) -> impl Iterator<Item = &Sample<N, P, D>> {
    s.iter()
        .filter(move |x| x.t >= t0 - 1e-12 && x.t <= t1 + 1e-12)
}

/// Steady-state tracking error of `joint` over `[t0, t1]` (definition in the module docs).
pub fn steady_state_error<const N: usize, const P: usize, D>(
    s: &[Sample<N, P, D>],
    joint: usize,
    (t0, t1): (f64, f64),
    switches: &[f64],
    settle: f64,
) -> f64 {
    let settled = |t: f64| {
        let last = switches
            .iter()
            .copied()
            .filter(|w| *w <= t + 1e-12)
            .fold(f64::NEG_INFINITY, f64::max);
        t - last >= settle - 1e-12
    };
    rms(window(s, t0, t1)
        .filter(|x| settled(x.t))
        .map(|x| x.error()[joint]))
}

/// RMS of base coordinate `dof` over `[t0, t1]`.
pub fn base_rms<const N: usize, const P: usize, D>(
    s: &[Sample<N, P, D>],
    dof: usize,
    (t0, t1): (f64, f64),
) -> f64 {
    rms(window(s, t0, t1).map(|x| x.state.xb[dof]))
}

/// Peak `|x_b[dof]|` over the run.
pub fn base_peak<const N: usize, const P: usize, D>(s: &[Sample<N, P, D>], dof: usize) -> f64 {
    s.iter().map(|x| x.state.xb[dof].abs()).fold(0.0, f64::max)
}

/// Normalized RMS of base coordinate `dof`: RMS over the run over `reference_peak`.
pub fn normalized_base_rms<const N: usize, const P: usize, D>(
    s: &[Sample<N, P, D>],
    dof: usize,
    reference_peak: f64,
) -> f64 {
    rms(s.iter().map(|x| x.state.xb[dof])) / reference_peak
}

/// RMS world-frame tip error over the run divided by `radius`.
pub fn normalized_tip_error<const N: usize, const P: usize, D>(
    s: &[Sample<N, P, D>],
    radius: f64,
) -> f64 {
    rms(s.iter().map(|x| (x.tip - x.tip_d).norm())) / radius
}

/// RMS world-frame tip error over `[t0, t1]` divided by `radius` (the circle's travel
/// window, where the reference moves).
pub(crate) fn normalized_tip_error_over<const N: usize, const P: usize, D>(
    s: &[Sample<N, P, D>],
    radius: f64,
    (t0, t1): (f64, f64),
) -> f64 {
    rms(window(s, t0, t1).map(|x| (x.tip - x.tip_d).norm())) / radius
}

/// Peak overshoot of `joint` (percent of each jump; definition in the module docs), over
/// the reference switches `switches` (times at which `q_d` jumps; a switch with no jump is
/// skipped). Zero if the joint never passes its target.
pub fn overshoot<const N: usize, const P: usize, D>(
    s: &[Sample<N, P, D>],
    joint: usize,
    switches: &[f64],
) -> f64 {
    let mut worst: f64 = 0.0;
    for (k, &t_switch) in switches.iter().enumerate() {
        let end = switches.get(k + 1).copied().unwrap_or(f64::INFINITY);
        let mut pulse = s
            .iter()
            .filter(|x| x.t >= t_switch - 1e-12 && x.t < end - 1e-12);
        let Some(first) = pulse.next() else { continue };
        let before = s
            .iter()
            .rev()
            .find(|x| x.t < t_switch - 1e-12)
            .map_or(first.state.q[joint], |x| x.q_d[joint]);
        let jump = first.q_d[joint] - before;
        if jump.abs() < 1e-12 {
            continue;
        }
        let past = pulse
            .chain(std::iter::once(first))
            .map(|x| (x.state.q[joint] - x.q_d[joint]) / jump)
            .fold(0.0, f64::max);
        worst = worst.max(100.0 * past);
    }
    worst
}

/// `1 − with/without` in percent.
pub fn reduction(without: f64, with: f64) -> f64 {
    100.0 * (1.0 - with / without)
}

/// The summary of a load's time series (definition in the module docs), in the load's unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadSummary {
    /// The largest `|load|`.
    pub peak: f64,
    /// The mean.
    pub mean: f64,
    /// The RMS (static part included).
    pub rms: f64,
    /// The RMS of the fluctuation about the mean.
    pub fluctuation: f64,
    /// The fluctuation's dominant period (s); `None` when the load does not fluctuate.
    pub dominant_period: Option<f64>,
}

/// The summary of `loads`, sampled every `sample_time` seconds: at least two finite values.
///
/// Errors name the argument: a non-positive or non-finite `sample_time`, a non-finite load,
/// fewer than two loads.
pub fn load_summary(
    loads: impl IntoIterator<Item = f64>,
    sample_time: f64,
) -> Result<LoadSummary, ParameterError> {
    check::positive("load_summary sample_time (s)", sample_time)?;
    let x: Vec<f64> = loads.into_iter().collect();
    check::all_finite("load_summary loads", x.iter())?;
    if x.len() < 2 {
        return Err(ParameterError {
            name: "load_summary loads (count)",
            value: x.len() as f64,
            expected: "at least 2 samples",
        });
    }
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let fluctuation = rms(x.iter().map(|v| v - mean));
    Ok(LoadSummary {
        peak: x.iter().fold(0.0, |m: f64, v| m.max(v.abs())),
        mean,
        rms: rms(x.iter().copied()),
        fluctuation,
        dominant_period: (fluctuation > 1e-12 * mean.abs())
            .then(|| dominant_period(&x, mean, sample_time))
            .flatten(),
    })
}

/// The period at the highest peak of the Hann-windowed periodogram of `x − mean`.
fn dominant_period(x: &[f64], mean: f64, dt: f64) -> Option<f64> {
    let n = x.len();
    let len = (4 * n).next_power_of_two();
    let mut re = vec![0.0; len];
    let mut im = vec![0.0; len];
    for (i, v) in x.iter().enumerate() {
        let hann = 0.5 - 0.5 * (TAU * i as f64 / (n - 1) as f64).cos();
        re[i] = (v - mean) * hann;
    }
    fft(&mut re, &mut im);
    let power = |k: usize| re[k] * re[k] + im[k] * im[k];
    // The first bins hold the window's own leakage of a drift: start past the main lobe.
    let (k, _) = (2..len / 2)
        .map(|k| (k, power(k)))
        .fold((0, 0.0), |best, kp| if kp.1 > best.1 { kp } else { best });
    if k == 0 {
        return None;
    }
    let (a, b, c) = (power(k - 1).sqrt(), power(k).sqrt(), power(k + 1).sqrt());
    let denom = a - 2.0 * b + c;
    let shift = if denom < 0.0 {
        0.5 * (a - c) / denom
    } else {
        0.0
    };
    Some(len as f64 * dt / (k as f64 + shift))
}

/// In-place radix-2 FFT (length a power of two), decimation in time.
fn fft(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut size = 2;
    while size <= n {
        let (ws, wc) = (-TAU / size as f64).sin_cos();
        for start in (0..n).step_by(size) {
            let (mut cr, mut ci) = (1.0, 0.0);
            for k in 0..size / 2 {
                let (p, q) = (start + k, start + k + size / 2);
                let (tr, ti) = (re[q] * cr - im[q] * ci, re[q] * ci + im[q] * cr);
                (re[q], im[q]) = (re[p] - tr, im[p] - ti);
                re[p] += tr;
                im[p] += ti;
                (cr, ci) = (cr * wc - ci * ws, cr * ws + ci * wc);
            }
        }
        size <<= 1;
    }
}
