//! `x^y` for `x ≥ 0`: the one transcendental of the bell membership function, computed as
//! `2^(y log₂ x)` with table-driven reductions of both the logarithm and the exponential.
//!
//! The platform `pow` is correctly rounded and pays for it (double-double logarithm,
//! special cases, a call); the ten powers of a 25-rule evaluation need neither. Here:
//!
//! * `log₂ x = e + log₂ c + log₂(1 + r)` with `x = 2^e m`, `m ∈ [0.6875, 1.375)`, `c` the
//!   centre of one of 256 bins of `m` (a table of `c`, `1/c` and `log₂ c`),
//!   `r = (m − c)/c`, `|r| < 2⁻⁹`, and `ln(1 + r)` by its Taylor polynomial of degree 5
//!   (truncation below `1e-17`), `log₂ e` folded into its coefficients.
//! * `2^w = 2^(k/256) e^(s ln 2)` with `k = round(256 w)`, `s = w − k/256` (exact),
//!   `|s ln 2| ≤ ln 2 / 512`, `2^(j/256)` from a table and `e^σ` by its Taylor polynomial
//!   of degree 4 (truncation below `4e-17`), taken in `u = 256 s` (exact) with `ln 2/256`
//!   folded into the coefficients.
//!
//! Working in base 2 keeps the exponent `e` and the table index `k/256` exact, so no
//! two-part `ln 2` is needed. What is left is rounding: of `w = y log₂ x` itself, and of
//! the tables (within 4 ulp, computed at compile time by series). The relative error of the
//! result is at most `2e-15 + 6e-16 |y ln x|` (checked against the platform `pow` over
//! three million cases in `tests/suite/fuzzy/inference.rs`): below `1e-14` for `|y ln x| ≤ 13` (a bell at
//! `μ ≥ 2e-6`) and `4.2e-13` at the largest `|y ln x| = 700` of the fast path. Outside
//! `e^±700`, and for `x` zero, subnormal, infinite or NaN, the platform `pow` is called.
//!
//! Speed: see BENCHMARKS.md. About 28 floating-point operations per power; the ten of a
//! 25-rule evaluation go through [`pow_abs_grid`], two at a time in packed instructions and
//! stage by stage over all ten, so that their dependency chains overlap.
//!
//! The tables are computed at compile time (`const fn`, below), not pasted as literals.

use wide::f64x2;

/// Bins per octave of both tables.
const BITS: u32 = 8;
const BINS: usize = 1 << BITS;

const MANTISSA: u64 = (1 << 52) - 1;

/// `|y log₂ x|` beyond which the platform `pow` takes over: `700 / ln 2`, so that results
/// stay normal (`e^±700`).
const MAX_LOG2: f64 = 700.0 * std::f64::consts::LOG2_E;

/// `ln v` for `v ∈ [0.7, 1.5]` by `2 atanh((v − 1)/(v + 1))`, at compile time.
const fn ln_series(v: f64) -> f64 {
    let s = (v - 1.0) / (v + 1.0);
    let s2 = s * s;
    let mut term = s;
    let mut sum = 0.0;
    let mut k = 0;
    while k < 40 {
        sum += term / (2 * k + 1) as f64;
        term *= s2;
        k += 1;
    }
    2.0 * sum
}

/// `e^v` for `|v| ≤ 1` by its Taylor series, at compile time.
const fn exp_series(v: f64) -> f64 {
    let mut term = 1.0;
    let mut sum = 1.0;
    let mut k = 1;
    while k < 30 {
        term *= v / k as f64;
        sum += term;
        k += 1;
    }
    sum
}

/// Where the logarithm's reduction starts: `x = 2^e m` with `m ∈ [0.6875, 1.375)`, so that
/// near `x = 1` (where `log x` is small) `e = 0` and nothing cancels.
const LOG_OFFSET: u64 = 0x3fe6_0000_0000_0000;

/// `(c, 1/c, log₂ c)` per bin of `m`, `c` the bin's centre (a double, so `m − c` is exact).
const LOG_TABLE: [(f64, f64, f64); BINS] = {
    let mut t = [(0.0, 0.0, 0.0); BINS];
    let mut i = 0;
    while i < BINS {
        let c = f64::from_bits(LOG_OFFSET + ((2 * i as u64 + 1) << (51 - BITS)));
        t[i] = (c, 1.0 / c, ln_series(c) * std::f64::consts::LOG2_E);
        i += 1;
    }
    t
};

/// `2^(j/256)` for `j = 0, …, 255`.
const EXP_TABLE: [f64; BINS] = {
    let mut t = [0.0; BINS];
    let mut j = 0;
    while j < BINS {
        t[j] = exp_series(j as f64 * std::f64::consts::LN_2 / BINS as f64);
        j += 1;
    }
    t
};

/// `x^y` for `x ≥ 0` (and any `y`), to the relative accuracy documented in the module
/// docs. For `x < 0` it returns `|x|^y` (the bell only ever raises `|t|`).
///
/// ```
/// use basedamp::fuzzy::kernels::pow_abs;
/// let p = pow_abs(0.37, 4.3);
/// assert!((p / 0.37f64.powf(4.3) - 1.0).abs() < 1e-13);
/// ```
#[inline(always)]
#[must_use]
pub fn pow_abs(x: f64, y: f64) -> f64 {
    pow_abs_grid(&[[x]], &[[y]])[0][0]
}

/// [`pow_abs`] elementwise over an `I × M` array (the bells of a grid partition), two
/// elements at a time in packed instructions and stage by stage over all of them: every
/// logarithm, then every exponential. Each power is one long dependency chain, and this
/// order lets the chains of different pairs overlap (faster than carrying each pair
/// through both stages at once: BENCHMARKS.md). Elements outside the fast path are redone
/// by the platform `pow` after the packed stages.
#[inline(always)]
#[must_use]
pub fn pow_abs_grid<const I: usize, const M: usize>(
    x: &[[f64; M]; I],
    y: &[[f64; M]; I],
) -> [[f64; M]; I] {
    pow_abs_grid_flagged(x, y).0
}

/// [`pow_abs_grid`], and whether some element left the fast path (only those can be
/// infinite, zero or subnormal).
#[inline(always)]
pub(crate) fn pow_abs_grid_flagged<const I: usize, const M: usize>(
    x: &[[f64; M]; I],
    y: &[[f64; M]; I],
) -> ([[f64; M]; I], bool) {
    let mut out = [[0.0; M]; I];
    let slow = pow_abs_each(x.as_flattened(), y.as_flattened(), out.as_flattened_mut());
    (out, slow)
}

/// `out[k] = |xs[k]|^ys[k]` for every `k` of `out`, block by block.
#[inline(always)]
fn pow_abs_each(xs: &[f64], ys: &[f64], out: &mut [f64]) -> bool {
    let mut slow = false;
    let blocks = xs.chunks(BLOCK).zip(ys.chunks(BLOCK));
    for ((xs, ys), out) in blocks.zip(out.chunks_mut(BLOCK)) {
        slow |= pow_abs_block(xs, ys, out);
    }
    slow
}

/// The most powers [`pow_abs_block`] takes at once (its `y log₂ x` are kept on the stack).
const BLOCK: usize = 64;

/// `out[k] = |xs[k]|^ys[k]` for at most [`BLOCK`] elements, as [`pow_abs_grid`] computes
/// it; returns whether some element left the fast path.
#[inline(always)]
fn pow_abs_block(xs: &[f64], ys: &[f64], out: &mut [f64]) -> bool {
    let n = out.len();
    let (xs, ys) = (&xs[..n], &ys[..n]);
    let mut z = [0.0; BLOCK];
    let z = &mut z[..n];
    // Lanes off the fast path compute garbage (every table index is masked); each pair's
    // test is a lane mask, and the masks are looked at once, after the stages.
    let mut fast = f64x2::splat(f64::from_bits(u64::MAX));
    pairwise([xs, ys], [1.0, 1.0], [z], |[x, y]| {
        let z = std::array::from_fn(|l| y_log2_x(x[l], y[l]));
        fast &= fast_lanes(f64x2::new(x), f64x2::new(z));
        [z]
    });
    pairwise([z], [0.0], [out], |[z]| [z.map(exp2_reduced)]);
    let all_fast = fast.all();
    if !all_fast {
        for k in 0..n {
            // The same `z` as the packed stage computed, so the same test.
            let z = f64x2::splat(y_log2_x(xs[k], ys[k]));
            if !fast_lanes(f64x2::splat(xs[k]), z).all() {
                out[k] = xs[k].abs().powf(ys[k]);
            }
        }
    }
    !all_fast
}

/// `outs = f(inputs)` two elements at a time, written lane by lane so that each stage of
/// `f` pairs into packed instructions; an odd last element is paired with `pad` (and its
/// second lane of output dropped).
#[inline(always)]
pub(super) fn pairwise<const N: usize, const K: usize>(
    inputs: [&[f64]; N],
    pad: [f64; N],
    mut outs: [&mut [f64]; K],
    mut f: impl FnMut([[f64; 2]; N]) -> [[f64; 2]; K],
) {
    let n = outs.first().map_or(0, |o| o.len());
    for k in (0..n).step_by(2) {
        let two = k + 1 < n;
        let v = f(std::array::from_fn(|i| {
            [inputs[i][k], if two { inputs[i][k + 1] } else { pad[i] }]
        }));
        for (out, v) in outs.iter_mut().zip(v) {
            out[k] = v[0];
            if two {
                out[k + 1] = v[1];
            }
        }
    }
}

/// The lanes of `x^y` on the fast path (all ones): `|x|` normal and finite and
/// `|y log₂ x| ≤ MAX_LOG2`, `z` being `y log₂ x` as computed (NaN fails every comparison).
#[inline(always)]
fn fast_lanes(x: f64x2, z: f64x2) -> f64x2 {
    let ax = x.abs();
    ax.simd_ge(f64x2::splat(f64::MIN_POSITIVE))
        & ax.simd_le(f64x2::splat(f64::MAX))
        & z.abs().simd_le(f64x2::splat(MAX_LOG2))
}

/// `y log₂ |x|`, the exponent of `2^(y log₂ x)` (garbage off the fast path).
#[inline(always)]
fn y_log2_x(x: f64, y: f64) -> f64 {
    y * log2_normal(x.abs().to_bits())
}

/// `log₂ x` from the bits of a positive normal `x`.
#[inline(always)]
fn log2_normal(bits: u64) -> f64 {
    let tmp = bits.wrapping_sub(LOG_OFFSET);
    // The exponent `tmp` holds (12-bit two's complement), as a double by the 2⁵² trick:
    // no 64-bit integer conversion, which SSE2 lacks for packed lanes.
    let biased = ((tmp >> 52) + 2048) & 4095;
    let e = f64::from_bits(0x4330_0000_0000_0000 | biased) - (4503599627370496.0 + 2048.0);
    let (c, invc, log2c) = LOG_TABLE[((tmp >> (52 - BITS)) as usize) & (BINS - 1)];
    let m = f64::from_bits(bits.wrapping_sub(tmp & !MANTISSA));
    // `m − c` is exact, so `r` carries no absolute error of order 1 ulp (as `m/c − 1`
    // would without a fused multiply-add).
    let r = (m - c) * invc;
    // log₂(1 + r) = log₂e (r − r²/2 + r³/3 − r⁴/4 + r⁵/5) by Estrin's scheme (short
    // dependency chains: ten of these run at once), log₂e folded into the coefficients.
    const L: f64 = std::f64::consts::LOG2_E;
    let r2 = r * r;
    let log2_1p = r * L + r2 * ((-0.5 * L + r * (L / 3.0)) + r2 * (-0.25 * L + r * (L / 5.0)));
    (e + log2c) + log2_1p
}

/// `2^w` for `|w| ≤ MAX_LOG2`.
#[inline(always)]
fn exp2_reduced(w: f64) -> f64 {
    // Round 256 w to an integer by the 1.5·2⁵² shifter (no SSE4.1 `round` needed).
    // Worked in units of 1/256 (`v = 256 w`, exact): `u = v − k` is exact too, and
    // `e^(u ln 2/256)` is a polynomial in `u` with the scale folded into its coefficients.
    const SHIFTER: f64 = 6755399441055744.0;
    const S: f64 = std::f64::consts::LN_2 / BINS as f64;
    let v = w * BINS as f64;
    let shifted = v + SHIFTER;
    let k = shifted.to_bits().wrapping_sub(SHIFTER.to_bits());
    let u = v - (shifted - SHIFTER);
    let u2 = u * u;
    let es =
        (1.0 + u * S) + u2 * ((S * S / 2.0 + u * (S * S * S / 6.0)) + u2 * (S * S * S * S / 24.0));
    // 2^(k/256) = 2^⌊k/256⌋ · 2^((k mod 256)/256): add the octave to the exponent field
    // (`k << 44` with the mantissa bits cleared is `⌊k/256⌋ << 52`, also for negative k).
    let table = EXP_TABLE[(k as usize) & (BINS - 1)].to_bits();
    f64::from_bits(table.wrapping_add((k << (52 - BITS)) & !MANTISSA)) * es
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The compile-time tables against the platform's `ln` and `exp2`.
    #[test]
    fn tables_are_accurate_to_a_few_ulp() {
        for (c, invc, log2c) in LOG_TABLE {
            assert_eq!(invc, 1.0 / c);
            assert!((log2c - c.log2()).abs() <= 4.0 * f64::EPSILON * c.log2().abs().max(1e-3));
        }
        for (j, t) in EXP_TABLE.iter().enumerate() {
            let want = (j as f64 / BINS as f64).exp2();
            assert!((t - want).abs() <= 3.0 * f64::EPSILON * want);
        }
    }
}
