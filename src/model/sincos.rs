//! `sin` and `cos` of two angles at once, in two-lane packed instructions: the
//! trigonometric functions of a two-joint posture ([`PostureTrig::new`](super::PostureTrig::new)).
//!
//! The platform `sin_cos` is called once per angle and reduces each argument with care
//! for any magnitude. A posture's two angles need neither the call nor the generality:
//!
//! * `x = n π/2 + r`, `|r| ≤ π/4`, with `n = round(2x/π)` and `r` by a three-part
//!   Cody–Waite reduction (`π/2 = P₁ + P₂ + P₃`, `P₁` and `P₂` of 33 significant bits, so
//!   that `n P₁` and `n P₂` are exact for `|n| < 2²⁰` and `x − n P₁` is exact).
//! * `sin r` and `cos r` by fdlibm's minimax polynomials of degree 13 and 14 on
//!   `|r| ≤ π/4` (their coefficients below), `cos r` summed as `1 − r²/2` plus the rest so
//!   that its leading term is not rounded away.
//! * The quadrant `n mod 4` swaps and negates the pair.
//!
//! The results are within 2 ulp of the platform's (checked over four million arguments
//! and next to every multiple of `π/2` up to 1000 in the tests below). Outside
//! `|x| < LIMIT`, and for infinite or NaN angles, the platform `sin_cos` is called for
//! both.

use wide::f64x2;

/// `π/2` in three parts: the first 33 bits, the next 33 bits (note the zero low words),
/// the rest; fdlibm's `pio2_1`, `pio2_2`, `pio2_2t`, by their bits.
const P1: f64 = f64::from_bits(0x3ff9_21fb_5440_0000);
const P2: f64 = f64::from_bits(0x3dd0_b461_1a60_0000);
const P3: f64 = f64::from_bits(0x3ba3_198a_2e03_7073);

/// `1.5 · 2⁵²`: added to a value below `2⁵¹` in magnitude, it rounds it to an integer
/// whose low bits are the sum's low mantissa bits.
const ROUND: f64 = 6_755_399_441_055_744.0;

/// Arguments below which `n ≤ 2²⁰` (so that `n P₁`, `n P₂` are exact): `2¹⁹ π`.
const LIMIT: f64 = 1_647_099.0;

/// `sin r = r + r³ (S₁ + r² S₂ + … + r¹⁰ S₆)` on `|r| ≤ π/4` (fdlibm's `__kernel_sin`).
const S: [f64; 6] = [
    f64::from_bits(0xbfc5_5555_5555_5549),
    f64::from_bits(0x3f81_1111_1110_f8a6),
    f64::from_bits(0xbf2a_01a0_19c1_61d5),
    f64::from_bits(0x3ec7_1de3_57b1_fe7d),
    f64::from_bits(0xbe5a_e5e6_8a2b_9ceb),
    f64::from_bits(0x3de5_d93a_5acf_d57c),
];

/// `cos r = 1 − r²/2 + r⁴ (C₁ + r² C₂ + … + r¹⁰ C₆)` on `|r| ≤ π/4` (fdlibm's `__kernel_cos`).
const C: [f64; 6] = [
    f64::from_bits(0x3fa5_5555_5555_554c),
    f64::from_bits(0xbf56_c16c_16c1_5177),
    f64::from_bits(0x3efa_01a0_19cb_1590),
    f64::from_bits(0xbe92_7e4f_809c_52ad),
    f64::from_bits(0x3e21_ee9e_bdb4_b1c4),
    f64::from_bits(0xbda8_fae9_be88_38d4),
];

/// `(sin a, cos a)` and `(sin b, cos b)`.
#[inline(always)]
pub(crate) fn sin_cos_pair(a: f64, b: f64) -> ((f64, f64), (f64, f64)) {
    // Also false for NaN.
    if !(a.abs() < LIMIT && b.abs() < LIMIT) {
        return (a.sin_cos(), b.sin_cos());
    }
    let splat = f64x2::splat;
    let x = f64x2::new([a, b]);
    let rounded = x * splat(std::f64::consts::FRAC_2_PI) + splat(ROUND);
    let n = rounded - splat(ROUND);
    let r = ((x - n * splat(P1)) - n * splat(P2)) - n * splat(P3);
    let z = r * r;
    let w = z * z;
    let sin_tail =
        splat(S[1]) + z * (splat(S[2]) + z * splat(S[3])) + z * w * (splat(S[4]) + z * splat(S[5]));
    let sin = r + z * r * (splat(S[0]) + z * sin_tail);
    let cos_tail = z * (splat(C[0]) + z * (splat(C[1]) + z * splat(C[2])))
        + w * w * (splat(C[3]) + z * (splat(C[4]) + z * splat(C[5])));
    let half = splat(0.5) * z;
    let lead = splat(1.0) - half;
    let cos = lead + (((splat(1.0) - lead) - half) + z * cos_tail);
    let [na, nb] = rounded.to_array();
    let [sa, sb] = sin.to_array();
    let [ca, cb] = cos.to_array();
    (
        quadrant(na.to_bits(), sa, ca),
        quadrant(nb.to_bits(), sb, cb),
    )
}

/// `(sin, cos)` of `n π/2 + r` from those of `r`, `n mod 4` in the low bits of `bits`.
#[inline(always)]
fn quadrant(bits: u64, sin: f64, cos: f64) -> (f64, f64) {
    match bits & 3 {
        0 => (sin, cos),
        1 => (cos, -sin),
        2 => (-sin, -cos),
        _ => (-cos, sin),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `|v − exact|` in units of the last place of `exact` (of the smallest normal at zero).
    fn ulps(v: f64, exact: f64) -> f64 {
        let e = exact.abs().max(f64::MIN_POSITIVE);
        (v - exact).abs() / (f64::from_bits(e.to_bits() + 1) - e)
    }

    /// The larger error of the pair against the platform's, in ulp.
    fn worst(a: f64, b: f64) -> f64 {
        let ((sa, ca), (sb, cb)) = sin_cos_pair(a, b);
        let ((ea, fa), (eb, fb)) = (a.sin_cos(), b.sin_cos());
        [ulps(sa, ea), ulps(ca, fa), ulps(sb, eb), ulps(cb, fb)]
            .into_iter()
            .fold(0.0, f64::max)
    }

    #[test]
    fn the_parts_of_a_quarter_turn_sum_to_it_and_the_first_two_multiply_exactly() {
        assert_eq!(P1 + P2, std::f64::consts::FRAC_PI_2);
        // 33 significant bits: the low 20 of the 52 stored are zero.
        assert!([P1, P2].iter().all(|p| p.to_bits() & 0xf_ffff == 0));
        // The rest is below the last of the 33 bits of `P₂`.
        assert!(P3 > 0.0 && P3 < P2 * 2f64.powi(-32));
    }

    #[test]
    fn within_two_ulp_of_the_platform_over_random_angles() {
        let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut uniform = || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut max = 0.0f64;
        for i in 0..2_000_000 {
            // Joint angles, then the whole fast range.
            let span = if i % 2 == 0 { 20.0 } else { 2.0 * LIMIT };
            max = max.max(worst(span * uniform(), span * uniform()));
        }
        assert!(max <= 2.0, "{max} ulp");
    }

    #[test]
    fn within_two_ulp_next_to_multiples_of_a_quarter_turn() {
        let mut max = 0.0f64;
        for k in -640i64..=640 {
            let x = k as f64 * std::f64::consts::FRAC_PI_2;
            for d in -3i64..=3 {
                let near = f64::from_bits(x.to_bits().wrapping_add_signed(d));
                if x != 0.0 {
                    max = max.max(worst(near, -near));
                }
            }
        }
        assert!(max <= 2.0, "{max} ulp");
        assert_eq!(sin_cos_pair(0.0, -0.0), ((0.0, 1.0), (-0.0, 1.0)));
    }

    #[test]
    fn large_and_non_finite_angles_fall_back_to_the_platform() {
        let ((s, c), (t, d)) = sin_cos_pair(0.5, 1e7);
        assert_eq!((t, d), 1e7f64.sin_cos());
        assert!(ulps(s, 0.5f64.sin()) <= 2.0 && ulps(c, 0.5f64.cos()) <= 2.0);
        let ((s, c), _) = sin_cos_pair(f64::NAN, 0.0);
        assert!(s.is_nan() && c.is_nan());
        let (_, (s, c)) = sin_cos_pair(0.0, f64::INFINITY);
        assert!(s.is_nan() && c.is_nan());
        // Just inside the limit the reduction is still exact.
        assert!(worst(LIMIT - 1.0, -(LIMIT - 0.5)) <= 2.0);
    }
}
