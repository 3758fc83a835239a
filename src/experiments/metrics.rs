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

use crate::sim::Sample;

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
pub fn normalized_tip_error_over<const N: usize, const P: usize, D>(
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
