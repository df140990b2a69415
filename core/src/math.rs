//! Small numeric kernels of the right-hand side.
//!
//! [`sin_cos`]: the sine and cosine of one angle together, for the forcing phases (unbalance
//! `Omega t`, harmonic base motion `w t`) that every right-hand-side evaluation needs. libm's
//! `sincos` costs about 20 ns here, a quarter of a whole 5-DOF evaluation; this kernel shares
//! one range reduction and two short polynomials and is about 2-3 times cheaper, accurate to
//! about one unit in the last place (tested against `f64::sin_cos`).
//!
//! Method: `x = k pi/16 + r`, `|r| <= pi/32`, with `k = round(16 x / pi)` and `pi/16` split in
//! three parts (33, 33 and 53 bits: `k P1` and `k P2` are exact for `|k| < 2^20`, so the
//! reduction error is below 1e-21 rad for `|x| <` [`REDUCTION_LIMIT`]); `sin r` and `cos r - 1`
//! by their Taylor series to `r^9` and `r^10` (truncation below 3e-19 on `|r| <= pi/32`); then
//! the angle-sum formulas with the correctly rounded `sin(j pi/16)`, `cos(j pi/16)`,
//! `j = k mod 32`. Larger or non-finite arguments fall back to `f64::sin_cos`.

/// Arguments up to this magnitude (rad) take the fast path (`|k| < 2^20`).
pub const REDUCTION_LIMIT: f64 = 2.0e5;

/// pi/16 = P1 + P2 + P3 (+ 1.3e-38): the first two with 33 significant bits.
const P1: f64 = f64::from_bits(0x3FC9_21FB_5440_0000);
const P2: f64 = f64::from_bits(0x3DA0_B461_1A60_0000);
const P3: f64 = f64::from_bits(0x3B73_198A_2E03_7073);
/// 16 / pi.
const SIXTEEN_OVER_PI: f64 = 16.0 / std::f64::consts::PI;
/// 1.5 * 2^52: adding and subtracting it rounds to the nearest integer (|v| < 2^51).
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// sin(j pi/16), j = 0..8, correctly rounded.
const S0: f64 = 0.0;
const S1: f64 = 0.195_090_322_016_128_28;
const S2: f64 = 0.382_683_432_365_089_8;
const S3: f64 = 0.555_570_233_019_602_2;
const S4: f64 = std::f64::consts::FRAC_1_SQRT_2;
const S5: f64 = 0.831_469_612_302_545_2;
const S6: f64 = 0.923_879_532_511_286_7;
const S7: f64 = 0.980_785_280_403_230_4;
const S8: f64 = 1.0;

/// `[sin(j pi/16), cos(j pi/16)]`, j = 0..31.
const TABLE: [[f64; 2]; 32] = [
    [S0, S8],
    [S1, S7],
    [S2, S6],
    [S3, S5],
    [S4, S4],
    [S5, S3],
    [S6, S2],
    [S7, S1],
    [S8, S0],
    [S7, -S1],
    [S6, -S2],
    [S5, -S3],
    [S4, -S4],
    [S3, -S5],
    [S2, -S6],
    [S1, -S7],
    [S0, -S8],
    [-S1, -S7],
    [-S2, -S6],
    [-S3, -S5],
    [-S4, -S4],
    [-S5, -S3],
    [-S6, -S2],
    [-S7, -S1],
    [-S8, S0],
    [-S7, S1],
    [-S6, S2],
    [-S5, S3],
    [-S4, S4],
    [-S3, S5],
    [-S2, S6],
    [-S1, S7],
];

/// `(sin x, cos x)` (see the module doc); about 1 ulp.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // Also true for NaN (so it goes to libm, which returns NaN).
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(x.abs() < REDUCTION_LIMIT) {
        return x.sin_cos();
    }
    let kf = (x * SIXTEEN_OVER_PI + ROUNDER) - ROUNDER;
    let r = ((x - kf * P1) - kf * P2) - kf * P3;
    let j = (kf as i64 & 31) as usize;
    let [sa, ca] = TABLE[j];
    let r2 = r * r;
    // sin r = r + r^3 (-1/3! + r^2 (1/5! + r^2 (-1/7! + r^2 / 9!)))
    let sr = r + r
        * r2
        * (-1.0 / 6.0 + r2 * (1.0 / 120.0 + r2 * (-1.0 / 5040.0 + r2 * (1.0 / 362_880.0))));
    // cos r - 1 = r^2 (-1/2 + r^2 (1/4! + r^2 (-1/6! + r^2 (1/8! - r^2 / 10!))))
    let cm1 = r2
        * (-0.5
            + r2 * (1.0 / 24.0
                + r2 * (-1.0 / 720.0 + r2 * (1.0 / 40_320.0 + r2 * (-1.0 / 3_628_800.0)))));
    (sa + (sa * cm1 + ca * sr), ca + (ca * cm1 - sa * sr))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The split of pi/16 is exact to 1e-37 (pi from its 20 first digits is not enough: the
    /// check is that P1 + P2 reproduce f64's pi/16 and P3 is the next part, in size).
    #[test]
    fn pi_split() {
        assert_eq!(P1 + P2 + P3, std::f64::consts::PI / 16.0);
        assert!(P2 < 1e-11 && P3 < 1e-21 && P3 > 1e-22);
        // 33 significant bits in P1 and P2: the low 20 mantissa bits are zero.
        assert_eq!(P1.to_bits() & 0xF_FFFF, 0);
        assert_eq!(P2.to_bits() & 0xF_FFFF, 0);
    }

    /// Libm at `fl(j pi/16)`: the argument itself is off by up to half an ulp of `j pi/16`.
    #[test]
    fn table_matches_libm() {
        for (j, [s, c]) in TABLE.iter().enumerate() {
            let a = j as f64 * std::f64::consts::PI / 16.0;
            let tol = f64::EPSILON * (1.0 + a / 2.0);
            assert!((s - a.sin()).abs() <= tol, "sin at j = {j}");
            assert!((c - a.cos()).abs() <= tol, "cos at j = {j}");
        }
    }

    /// Against libm on 2e6 arguments over the fast range, including the multiples of pi/32
    /// where the reduction switches table entry: absolute error at most 2.5e-16 (libm itself is
    /// within 1 ulp, 1.1e-16 near 1).
    #[test]
    fn matches_libm_to_about_one_ulp() {
        let mut worst: f64 = 0.0;
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for i in 0..2_000_000 {
            let x = match i % 4 {
                0 => (next() - 0.5) * 2.0 * REDUCTION_LIMIT,
                1 => (next() - 0.5) * 20.0,
                2 => (next() - 0.5) * 1e-3,
                _ => ((i / 4) as f64 - 250_000.0) * std::f64::consts::PI / 32.0,
            };
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
        }
        assert!(worst <= 2.5e-16, "largest difference from libm {worst:e}");
    }

    #[test]
    fn special_arguments() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        let (s, c) = sin_cos(1e-300);
        assert_eq!((s, c), (1e-300, 1.0));
        // Outside the fast range: libm.
        assert_eq!(sin_cos(1e7), 1e7f64.sin_cos());
        assert_eq!(sin_cos(-3e5), (-3e5f64).sin_cos());
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        let (s, _) = sin_cos(f64::INFINITY);
        assert!(s.is_nan());
    }
}

/// Golden-section search for the maximum of a unimodal `f` on `[a, b]`: the abscissa to
/// `rel_tol` relative and the value there (the value is flat to about `rel_tol^2`). Refines the
/// peaks of frequency-response sweeps and unbalance responses on the exact response.
pub fn golden_section_max<E>(
    f: &mut impl FnMut(f64) -> std::result::Result<f64, E>,
    a: f64,
    b: f64,
    rel_tol: f64,
) -> std::result::Result<(f64, f64), E> {
    let g = (5.0_f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (a, b);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    while (b - a) > rel_tol * b.abs().max(1e-300) {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c)?;
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d)?;
        }
    }
    Ok(if fc > fd { (c, fc) } else { (d, fd) })
}
