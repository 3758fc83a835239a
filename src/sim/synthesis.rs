//! A sum of sinusoids streamed along a run at a cost per evaluation that does not depend on
//! the number of sinusoids: the synthesis behind sea-state excitations and deck motions.
//!
//! # Design
//!
//! A sea state is a sum of up to [`MAX_COMPONENTS`](super::MAX_COMPONENTS) sinusoids, read
//! at every RK4 stage of the plant (four times per plant step). Evaluating each with `sin`
//! costs `K` transcendental functions per stage. The sum is band-limited, and the plant step
//! oversamples it by orders of magnitude, so [`SineSynthesis`] computes it exactly only on a
//! *coarse grid* and interpolates between:
//!
//! - **Coarse grid.** Times `t_j = j Δ` with `Δ = 0.15/ω_max` (`ω_max` the highest angular
//!   frequency; at most 1 s). The sum at `t_j` is advanced from `t_{j−1}` by rotating each
//!   component's phasor `(cos θ, sin θ)` by `ω Δ` (one complex multiplication, no `sin`),
//!   and the phasors are set again from the exact `sin_cos(ω t_j + φ)` every 256 coarse
//!   steps, so rounding cannot accumulate beyond 256 rotations (≈ 10⁻¹⁴ of each
//!   amplitude). The newest 64 coarse values are kept in a ring allocated once: a run of any
//!   length streams through it.
//! - **Interpolation.** Between `t_j` and `t_{j+1}`, the polynomial of degree 11 through the
//!   12 coarse values `t_{j−5} … t_{j+6}` (centred on the interval), in monomial form of
//!   `σ = t/Δ − j − ½`, its coefficients computed once per interval from exact
//!   Lagrange-basis coefficients; an evaluation is then one Horner pass per channel. For a
//!   sinusoid of amplitude `a` the interpolation error is at most
//!   `a (ωΔ)¹² max|∏(σ − σ_i)|/12! ≤ a · 0.15¹² · 5.5·10⁻⁵ ≈ 7·10⁻¹⁵ a`, so the streamed
//!   sum equals the direct one to about 10⁻¹⁴ of `Σ|a_k|`, at any time (not only on the
//!   plant's grid: the loop's samples, a stepper with another step, any `t`).
//! - **Stage grid** ([`SineSynthesis::with_stage_grid`]). The loop declares its RK4 stage
//!   grid (`h/2`); the values and rates at its points are filled 64 at a time from the
//!   polynomial, and a stage reads its point, corrected to first order for the rounding of
//!   its time (a lookup and one multiply-add per channel instead of a Horner chain).
//! - **Access pattern.** Times that move forward (as a run's stages do) advance the stream;
//!   a jump far ahead, or back behind the kept window (a second run on the same synthesis),
//!   sets the phasors at the new place and streams on from there; only a time too far from
//!   0 for its coarse index to be exact is answered by the direct sum
//!   ([`SineSynthesis::direct`], which the tests also compare with). Nothing is allocated
//!   after construction.
//!
//! The cost per run is `K` phasor rotations per coarse step (`duration/Δ` of them) plus a
//! fixed cost per evaluation, so it no longer scales as `K` times the number of stages.
//!
//! Each channel carries `D` orders: the value and its first `D − 1` time derivatives, each an
//! exact sum of its own (a deck motion's position, velocity and acceleration), not the
//! derivative of the interpolant.

use super::excitation::Sine;
use crate::error::{ParameterError, check};
use nalgebra::SVector;
use std::cell::RefCell;

/// Coarse values the interpolating polynomial passes through.
const NODES: usize = 12;
/// The coarse step times the highest angular frequency (rad): the interpolation error
/// bound of the module docs at 12 nodes.
const RHO: f64 = 0.15;
/// The longest coarse step (s), for slow or constant sums.
const MAX_STEP: f64 = 1.0;
/// Coarse steps between exact settings of the phasors.
const RESEED: usize = 256;
/// Coarse values kept behind the newest one.
const RING: usize = 64;
/// Stage-grid points per precomputed chunk.
const CHUNK: usize = 64;
/// How far from a stage-grid point (in grid spacings) a time may lie and be read from the
/// chunk, corrected to first order: the correction errs by `(δt)² |f''|/2`, below 10⁻¹⁷ of
/// the amplitude at the plant steps the loop allows.
const SNAP: f64 = 1e-6;

/// One sinusoid of a [`SineSynthesis`]: `s sin(ω t + φ) + c cos(ω t + φ)` on each channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SineComponent<const P: usize> {
    /// Angular frequency ω (rad/s).
    pub omega: f64,
    /// Phase φ (rad).
    pub phase: f64,
    /// The coefficient of `sin(ω t + φ)` on each channel.
    pub sin: SVector<f64, P>,
    /// The coefficient of `cos(ω t + φ)` on each channel.
    pub cos: SVector<f64, P>,
}

impl<const P: usize> From<&Sine<P>> for SineComponent<P> {
    fn from(s: &Sine<P>) -> Self {
        Self {
            omega: s.omega,
            phase: s.phase,
            sin: s.amplitude,
            cos: SVector::zeros(),
        }
    }
}

/// A sum of sinusoids on `P` channels with its first `D − 1` time derivatives, streamed at
/// a cost per evaluation independent of the number of sinusoids (module docs).
///
/// Reads through `&self` (the stream advances behind a `RefCell`), so that it can serve an
/// ODE's right-hand side; one per run (it is `Send`, not `Sync`). Cloning copies the stream.
/// One allocation, at construction.
#[derive(Debug, Clone)]
pub struct SineSynthesis<const P: usize, const D: usize> {
    step: f64,
    inv_step: f64,
    /// The stage grid's spacing and its inverse, when one is set.
    grid: Option<(f64, f64)>,
    /// The Lagrange basis of the 12 nodes in monomials of σ: `basis[m][i]`.
    basis: [[f64; NODES]; NODES],
    stream: RefCell<Stream<P, D>>,
}

/// One sinusoid: its data, and its phasor where the stream stands.
#[derive(Debug, Clone, Copy)]
struct Lane<const P: usize, const D: usize> {
    omega: f64,
    phase: f64,
    /// `(cos ωΔ, sin ωΔ)`.
    rotation: (f64, f64),
    /// Per order, the coefficients of `sin θ` and `cos θ`.
    coef: [(SVector<f64, P>, SVector<f64, P>); D],
    /// `(cos θ, sin θ)` at the coarse index `next`.
    phasor: (f64, f64),
}

/// The values and time derivatives of every order at one time.
type Point<const P: usize, const D: usize> = ([SVector<f64, P>; D], [SVector<f64, P>; D]);

#[derive(Debug, Clone)]
struct Stream<const P: usize, const D: usize> {
    lanes: Vec<Lane<P, D>>,
    /// Whether the phasors have been set at all.
    started: bool,
    /// The coarse index whose value is computed next.
    next: i64,
    /// Rotations since the phasors were last set exactly.
    since_set: usize,
    /// Coarse values: index `i` at `ring[i mod RING]`, for the `kept` indices below `next`.
    ring: [[SVector<f64, P>; D]; RING],
    kept: usize,
    /// The interval of the last evaluation and its polynomial's coefficients per order.
    poly: Option<(i64, Coefficients<P, D>)>,
    /// Values and time derivatives on the stage grid's points `first … first + len − 1`.
    chunk_first: i64,
    chunk_len: usize,
    chunk: [Point<P, D>; CHUNK],
}

impl<const P: usize> SineSynthesis<P, 1> {
    /// The synthesis of an excitation's sinusoids (their values only).
    pub fn from_sines(sines: &[Sine<P>]) -> Self {
        Self::new(sines.iter().map(SineComponent::from))
    }
}

impl<const P: usize, const D: usize> SineSynthesis<P, D> {
    /// The synthesis of `components` (their frequencies finite and non-negative, as the
    /// excitations and deck motions that build it check).
    pub fn new(components: impl IntoIterator<Item = SineComponent<P>>) -> Self {
        let mut lanes: Vec<Lane<P, D>> = components
            .into_iter()
            .map(|c| Lane {
                omega: c.omega,
                phase: c.phase,
                rotation: (1.0, 0.0),
                coef: derivatives::<P, D>(&c),
                phasor: (1.0, 0.0),
            })
            .collect();
        let w_max = lanes.iter().map(|l| l.omega).fold(0.0, f64::max);
        let step = if w_max * MAX_STEP > RHO {
            RHO / w_max
        } else {
            MAX_STEP
        };
        for l in &mut lanes {
            let (s, c) = (l.omega * step).sin_cos();
            l.rotation = (c, s);
        }
        let stream = Stream {
            lanes,
            started: false,
            next: 0,
            since_set: 0,
            ring: [[SVector::zeros(); D]; RING],
            kept: 0,
            poly: None,
            chunk_first: 0,
            chunk_len: 0,
            chunk: [([SVector::zeros(); D], [SVector::zeros(); D]); CHUNK],
        };
        Self {
            step,
            inv_step: 1.0 / step,
            grid: None,
            basis: lagrange_monomials(),
            stream: RefCell::new(stream),
        }
    }

    /// The number of sinusoids.
    pub fn len(&self) -> usize {
        self.stream.borrow().lanes.len()
    }

    /// Whether it holds no sinusoid (the sum is zero).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The coarse step Δ (s) on which the sum is computed exactly.
    pub fn coarse_step(&self) -> f64 {
        self.step
    }

    /// The sum and its derivatives at `t` (s) by direct evaluation: a `sin_cos` per
    /// sinusoid. The reference the streamed values are tested against.
    pub fn direct(&self, t: f64) -> [SVector<f64, P>; D] {
        let mut out = [SVector::zeros(); D];
        for lane in &self.stream.borrow().lanes {
            let (s, c) = (lane.omega * t + lane.phase).sin_cos();
            for (o, (a, b)) in out.iter_mut().zip(&lane.coef) {
                *o += a * s + b * c;
            }
        }
        out
    }

    /// The same synthesis, read from precomputed chunks at the times of a grid of spacing
    /// `spacing` (s): the RK4 stage grid `h/2` of a plant step `h` (module docs).
    ///
    /// Errors: a spacing that is not positive and finite.
    pub fn with_stage_grid(mut self, spacing: f64) -> Result<Self, ParameterError> {
        check::positive("SineSynthesis stage grid spacing (s)", spacing)?;
        self.grid = Some((spacing, 1.0 / spacing));
        Ok(self)
    }

    /// The sum and its derivatives at `t` (s), streamed (module docs). Allocates nothing.
    pub fn at(&self, t: f64) -> [SVector<f64, P>; D] {
        if let Some((spacing, inv)) = self.grid {
            let v = t * inv;
            // Rounded by conversion (one instruction; `round` is a library call on the
            // baseline x86-64 target).
            let m = if v >= 0.0 {
                (v + 0.5) as i64
            } else {
                -((0.5 - v) as i64)
            };
            let off = v - m as f64;
            if off.abs() <= SNAP && v.abs() < 4.0e15 {
                let mut s = self.stream.borrow_mut();
                let mut i = m - s.chunk_first;
                if !(0..s.chunk_len as i64).contains(&i) {
                    if !self.fill(&mut s, m, spacing) {
                        drop(s);
                        return self.direct(t);
                    }
                    i = 0;
                }
                let (value, rate) = &s.chunk[i as usize];
                let dt = off * spacing;
                return std::array::from_fn(|d| value[d] + rate[d] * dt);
            }
        }
        let mut s = self.stream.borrow_mut();
        match self.interpolate(&mut s, t) {
            Some((value, _)) => value,
            None => {
                drop(s);
                self.direct(t)
            }
        }
    }

    /// The chunk of grid points from `m` on; false when a point's coarse index is not exact.
    /// The points of one coarse interval are evaluated in one pass from its polynomial (the
    /// same arithmetic as [`interpolate`](Self::interpolate), point by point, without its
    /// per-point lookup of the interval).
    fn fill(&self, s: &mut Stream<P, D>, m: i64, spacing: f64) -> bool {
        let scaled = |n: usize| (m + n as i64) as f64 * spacing * self.inv_step;
        let mut n = 0;
        while n < CHUNK {
            let Some(j) = interval(scaled(n)) else {
                return false;
            };
            let c = self.polynomial(s, j);
            while n < CHUNK {
                let u = scaled(n);
                if interval(u) != Some(j) {
                    break;
                }
                s.chunk[n] = horner(&c, u - j as f64 - 0.5, self.inv_step);
                n += 1;
            }
        }
        s.chunk_first = m;
        s.chunk_len = CHUNK;
        true
    }

    /// The interpolant's value and time derivative at `t` (`None` when `t` lies too far
    /// from 0 for the interval's index to be exact).
    fn interpolate(&self, s: &mut Stream<P, D>, t: f64) -> Option<Point<P, D>> {
        let u = t * self.inv_step;
        let j = interval(u)?;
        let c = self.polynomial(s, j);
        Some(horner(&c, u - j as f64 - 0.5, self.inv_step))
    }

    /// The coefficients of coarse interval `j`'s polynomial, computed once per interval.
    #[inline(always)]
    fn polynomial(&self, s: &mut Stream<P, D>, j: i64) -> Coefficients<P, D> {
        if let Some((i, c)) = &s.poly
            && *i == j
        {
            return *c;
        }
        let first = j - (NODES as i64 / 2 - 1);
        s.reach(first, self.step);
        let coefficients = s.interpolant(&self.basis, first);
        s.poly = Some((j, coefficients));
        coefficients
    }
}

/// The monomial coefficients of an interval's polynomial, per order.
type Coefficients<const P: usize, const D: usize> = [[SVector<f64, P>; NODES]; D];

/// The coarse interval `⌊u⌋` of the scaled time `u = t/Δ` (`None` for NaN or `|u| ≥ 4·10¹⁵`,
/// where the index would not be exact). By conversion rather than `floor`, a library call on
/// the baseline x86-64 target; equal to `u.floor() as i64` in that range.
#[inline(always)]
fn interval(u: f64) -> Option<i64> {
    if u.is_nan() || u.abs() >= 4.0e15 {
        return None;
    }
    let j = u as i64;
    Some(if (j as f64) > u { j - 1 } else { j })
}

/// Horner for the polynomial and its derivative in σ, per order; the derivative in time is
/// `dp/dσ · 1/Δ`.
#[inline(always)]
fn horner<const P: usize, const D: usize>(
    c: &Coefficients<P, D>,
    sigma: f64,
    inv_step: f64,
) -> Point<P, D> {
    let mut value = [SVector::zeros(); D];
    let mut rate = [SVector::zeros(); D];
    for d in 0..D {
        let (mut p, mut dp) = (c[d][NODES - 1], SVector::zeros());
        for cm in c[d][..NODES - 1].iter().rev() {
            dp = dp * sigma + p;
            p = p * sigma + cm;
        }
        value[d] = p;
        rate[d] = dp * inv_step;
    }
    (value, rate)
}

impl<const P: usize, const D: usize> Stream<P, D> {
    /// Bring the coarse values `first … first + NODES − 1` into the ring.
    fn reach(&mut self, first: i64, step: f64) {
        let last = first + NODES as i64 - 1;
        // A jump far ahead, or back behind the kept window (a second run on the same
        // synthesis): set the phasors there, one `sin_cos` per sinusoid, what a single
        // direct evaluation costs, and stream on from it.
        if !self.started || last >= self.next + RING as i64 || first < self.next - self.kept as i64
        {
            self.set_phasors(first, step);
            self.started = true;
            self.kept = 0;
        }
        while self.next <= last {
            self.advance(step);
        }
    }

    /// Set the phasors exactly at coarse index `index`.
    fn set_phasors(&mut self, index: i64, step: f64) {
        let t = index as f64 * step;
        for lane in &mut self.lanes {
            let (s, c) = (lane.omega * t + lane.phase).sin_cos();
            lane.phasor = (c, s);
        }
        self.next = index;
        self.since_set = 0;
    }

    /// The value at coarse index `next` into the ring, and the phasors one step on.
    fn advance(&mut self, step: f64) {
        let mut v = [SVector::<f64, P>::zeros(); D];
        for lane in &mut self.lanes {
            let (c, s) = lane.phasor;
            for (o, (a, b)) in v.iter_mut().zip(&lane.coef) {
                *o += a * s + b * c;
            }
            let (cr, sr) = lane.rotation;
            lane.phasor = (c * cr - s * sr, s * cr + c * sr);
        }
        self.ring[self.next.rem_euclid(RING as i64) as usize] = v;
        self.next += 1;
        self.kept = (self.kept + 1).min(RING);
        self.since_set += 1;
        if self.since_set == RESEED {
            self.set_phasors(self.next, step);
        }
    }

    /// The monomial coefficients (in σ) of the polynomial through the coarse values
    /// `first … first + NODES − 1`, per order.
    fn interpolant(
        &self,
        basis: &[[f64; NODES]; NODES],
        first: i64,
    ) -> [[SVector<f64, P>; NODES]; D] {
        let y = |i: usize| &self.ring[(first + i as i64).rem_euclid(RING as i64) as usize];
        std::array::from_fn(|d| {
            std::array::from_fn(|m| {
                (0..NODES).fold(SVector::zeros(), |acc, i| acc + y(i)[d] * basis[m][i])
            })
        })
    }
}

/// The coefficients of `sin θ` and `cos θ` of a component and of its first `D − 1` time
/// derivatives: `d/dt (a sin θ + b cos θ) = ω (a cos θ − b sin θ)`.
fn derivatives<const P: usize, const D: usize>(
    c: &SineComponent<P>,
) -> [(SVector<f64, P>, SVector<f64, P>); D] {
    let mut out = [(SVector::zeros(), SVector::zeros()); D];
    let (mut a, mut b) = (c.sin, c.cos);
    for o in &mut out {
        *o = (a, b);
        (a, b) = (-b * c.omega, a * c.omega);
    }
    out
}

/// The Lagrange basis polynomials of the nodes `σ_i = i − 5.5` (`i = 0 … 11`) as monomial
/// coefficients in σ: `basis[m][i]` is the coefficient of `σ^m` in `L_i`. Computed in the
/// variable `x = 2σ`, whose nodes are the odd integers `−11 … 11`: the numerators' coefficients
/// are integers below 2⁵³ (exact), and each entry is rounded once, by its division.
fn lagrange_monomials() -> [[f64; NODES]; NODES] {
    let node = |i: usize| 2.0 * i as f64 - (NODES - 1) as f64;
    let mut basis = [[0.0; NODES]; NODES];
    for i in 0..NODES {
        // ∏_{j≠i} (x − x_j), lowest power first.
        let mut num = [0.0; NODES];
        num[0] = 1.0;
        let mut den = 1.0;
        for (degree, j) in (0..NODES).filter(|&j| j != i).enumerate() {
            for m in (0..=degree).rev() {
                num[m + 1] += num[m];
                num[m] *= -node(j);
            }
            den *= node(i) - node(j);
        }
        for m in 0..NODES {
            // x^m = 2^m σ^m.
            basis[m][i] = num[m] * 2f64.powi(m as i32) / den;
        }
    }
    basis
}
