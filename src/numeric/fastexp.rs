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
