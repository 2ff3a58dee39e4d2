//! e^(−y) and (1 − e^(−x))/x for non-negative arguments, branch-free so that loops over many
//! pairs vectorise (libm's `exp` and `expm1` are calls with branches: one value at a time).
//! They serve the exponential coherences of the dense node pairs with app. A's correction
//! (`structure::lumping::corrected_pair_correlation`), evaluated for thousands of pairs per
//! frequency. Accuracy: a few units in the last place against libm (tests below).
//!
//! e^(−y) = 2^(−k) e^(−r) with k = round(y/ln 2) and |r| ≤ ln 2/2 (Cody–Waite reduction with a
//! two-part ln 2), e^(−r) by its Taylor polynomial to degree 13 (remainder below 1e-17); below
//! e^(−700) the result is 0. (1 − e^(−x))/x by its alternating series to degree 16 below
//! x = 0.5 (no cancellation), by the exponential above.
//!
//! For ESDU 86010's powers (Eq. 45: four per component and pair), [`exp`] for either sign and
//! [`ln_pos`]: x = 2^e m with m in [√½, √2), ln m = 2 atanh s, s = (m − 1)/(m + 1), |s| ≤ 0.172,
//! by its series to s^23 (remainder below 1e-19); [`pow_pos`] = e^(p ln x).

const LN2_HI: f64 = 6.931_471_803_691_238_2e-1;
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
const ROUNDER: f64 = 6_755_399_441_055_744.0; // 1.5 · 2^52

/// 1/n! for n = 0…17.
const INV_FACTORIAL: [f64; 18] = {
    let mut t = [1.0; 18];
    let mut n = 1;
    while n < 18 {
        t[n] = t[n - 1] / n as f64;
        n += 1;
    }
    t
};

/// e^(−y) for y ≥ 0 (0 for y > 700; NaN stays NaN).
#[inline(always)]
pub fn exp_neg(y: f64) -> f64 {
    let yc = y.min(700.0);
    // Round to nearest by adding 1.5·2^52 (the sum's low mantissa bits are then k itself):
    // no call to `round`, and the integer k comes from the bits.
    let shifted = yc * std::f64::consts::LOG2_E + ROUNDER;
    let k = shifted - ROUNDER;
    let ki = shifted.to_bits().wrapping_sub(ROUNDER.to_bits());
    let r = (yc - k * LN2_HI) - k * LN2_LO;
    // e^(−r) = Σ (−r)^n/n!, n = 0…13, by Horner.
    let x = -r;
    let mut p = INV_FACTORIAL[13];
    for c in INV_FACTORIAL[..13].iter().rev() {
        p = p * x + c;
    }
    // 2^(−k) from the exponent bits (k ≤ 1010 here, so the result is normal).
    let scale = f64::from_bits(1023u64.wrapping_sub(ki) << 52);
    let v = p * scale;
    if y > 700.0 {
        0.0
    } else if y.is_nan() {
        y
    } else {
        v
    }
}

/// (1 − e^(−x))/x for x ≥ 0 (1 at 0).
#[inline(always)]
pub fn one_minus_exp_neg_over(x: f64) -> f64 {
    // Series Σ (−x)^n/(n+1)!, n = 0…16: at x = 0.5 the next term is below 2e-22.
    let mut s = INV_FACTORIAL[17];
    for c in INV_FACTORIAL[1..17].iter().rev() {
        s = s * -x + c;
    }
    let big = (1.0 - exp_neg(x)) / x.max(0.5);
    if x < 0.5 {
        s
    } else {
        big
    }
}

/// e^y for |y| ≤ 700 (the argument is clamped there; NaN stays NaN), branch-free.
#[inline(always)]
pub fn exp(y: f64) -> f64 {
    let yc = y.clamp(-700.0, 700.0);
    let shifted = yc * std::f64::consts::LOG2_E + ROUNDER;
    let k = shifted - ROUNDER;
    // k as a signed integer from the low bits (two's complement for k < 0).
    let ki = shifted.to_bits().wrapping_sub(ROUNDER.to_bits()) as i64;
    let r = (yc - k * LN2_HI) - k * LN2_LO;
    let mut p = INV_FACTORIAL[13];
    for c in INV_FACTORIAL[..13].iter().rev() {
        p = p * r + c;
    }
    // 2^k from the exponent bits (|k| ≤ 1010 here, so the result is normal).
    let scale = f64::from_bits(((1023 + ki) as u64) << 52);
    let v = p * scale;
    if y.is_nan() {
        y
    } else {
        v
    }
}

/// ln x for x > 0 (arguments below 1e-300 are taken as 1e-300), branch-free.
#[inline(always)]
pub fn ln_pos(x: f64) -> f64 {
    let xc = x.max(1e-300);
    let bits = xc.to_bits();
    let e = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | (1023u64 << 52)); // [1, 2)
    let big = m > std::f64::consts::SQRT_2;
    let m = if big { 0.5 * m } else { m };
    let e = (e + big as i64) as f64;
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    // 2 atanh s = 2 Σ s^(2n+1)/(2n+1), n = 0…11.
    let mut t = 1.0 / 23.0;
    for n in (0..11).rev() {
        t = t * s2 + 1.0 / (2 * n + 1) as f64;
    }
    let ln_m = 2.0 * s * t;
    e * LN2_HI + (e * LN2_LO + ln_m)
}

/// x^p for x > 0 as e^(p ln x) ([`exp`], [`ln_pos`]).
#[inline(always)]
pub fn pow_pos(x: f64, p: f64) -> f64 {
    exp(p * ln_pos(x))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_neg_agrees_with_libm() {
        let mut worst = 0.0f64;
        for k in 0..200_000 {
            let y = 700.0 * (k as f64 / 200_000.0).powi(3);
            let (a, b) = (exp_neg(y), (-y).exp());
            worst = worst.max((a - b).abs() / b);
        }
        assert!(worst < 1e-15, "{worst:e}");
        assert_eq!(exp_neg(0.0), 1.0);
        assert_eq!(exp_neg(800.0), 0.0);
        assert_eq!(exp_neg(f64::INFINITY), 0.0);
        assert!(exp_neg(f64::NAN).is_nan());
    }

    #[test]
    fn exp_ln_and_pow_agree_with_libm() {
        let (mut we, mut wl, mut wp) = (0.0f64, 0.0f64, 0.0f64);
        for k in 0..200_000 {
            let t = k as f64 / 200_000.0;
            let y = -700.0 + 1400.0 * t;
            let (a, b) = (exp(y), y.exp());
            we = we.max((a - b).abs() / b);
            let x = 10f64.powf(-250.0 + 500.0 * t);
            let (a, b) = (ln_pos(x), x.ln());
            wl = wl.max((a - b).abs() / b.abs().max(1.0));
            let x = 1e-12 * (1e20f64).powf(t);
            for p in [0.13, 0.2, 0.65, 0.75, -0.3] {
                let (a, b) = (pow_pos(x, p), x.powf(p));
                wp = wp.max((a - b).abs() / b);
            }
        }
        // Near 1 the absolute error is what a power e^(p ln x) feels.
        let mut near = 0.0f64;
        for k in 0..10_000 {
            let x = 1.0 + (k as f64 - 5000.0) * 1e-7;
            near = near.max((ln_pos(x) - x.ln()).abs());
        }
        assert!(near < 1e-16, "ln near 1 {near:e}");
        assert!(we < 2e-15, "exp {we:e}");
        assert!(wl < 2e-15, "ln {wl:e}");
        assert!(wp < 1e-14, "pow {wp:e}");
        assert_eq!(exp(0.0), 1.0);
        assert!(exp(f64::NAN).is_nan());
        assert_eq!(ln_pos(1.0), 0.0);
    }

    #[test]
    fn one_minus_exp_over_agrees_with_libm() {
        let mut worst = 0.0f64;
        for k in 1..200_000 {
            let x = 1e-12 * (1e15f64).powf(k as f64 / 200_000.0);
            let want = -(-x).exp_m1() / x;
            worst = worst.max((one_minus_exp_neg_over(x) - want).abs() / want);
        }
        assert!(worst < 2e-15, "{worst:e}");
        assert_eq!(one_minus_exp_neg_over(0.0), 1.0);
    }
}
