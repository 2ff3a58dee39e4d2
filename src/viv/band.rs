//! Band-limited white-noise excitation (thesis §3.1.2): the band integral I(δ) of Eq. 81-83,
//! the bandwidth laws of Eq. 76-78 and the bandwidth-dependent peak factor of Eq. 84.

use std::f64::consts::PI;

/// Antiderivative of 1/((1 − β²)² + (2ζβ)²) (SPEC-NOTES §5, the closed form of Eq. 82-83):
/// F(β) = ln[(β² + 2sβ + 1)/(β² − 2sβ + 1)]/(8s) + atan2(2ζβ, 1 − β²)/(4ζ), s = √(1 − ζ²).
/// The atan2 branch is continuous through β = 1, so F is continuous on [0, ∞).
fn antiderivative(beta: f64, zeta: f64) -> f64 {
    let s = (1.0 - zeta * zeta).sqrt();
    let b2 = beta * beta;
    let num = b2 + 2.0 * s * beta + 1.0;
    let den = b2 - 2.0 * s * beta + 1.0; // = (β − s)² + ζ² > 0 for ζ > 0
    (num / den).ln() / (8.0 * s) + (2.0 * zeta * beta).atan2(1.0 - b2) / (4.0 * zeta)
}

/// The dimensionless band integral I(δ) = ∫_{1−δ/2}^{1+δ/2} dβ / ((1 − β²)² + (2ζβ)²) of
/// Eq. 81, in closed form (Eq. 82-83 as corrected in SPEC-NOTES §5). `delta` is the relative
/// bandwidth (0 ≤ δ ≤ 2), `zeta` the damping ratio (0 < ζ < 1).
///
/// Limits: I(δ)/δ → 1/(4ζ²) as δ → 0 (the harmonic Eq. 67-68); I over [0, ∞) is π/(4ζ).
pub fn band_integral(delta: f64, zeta: f64) -> f64 {
    let d = delta.clamp(0.0, 2.0);
    if d < 1e-6 {
        // The difference of antiderivatives cancels here; Simpson's rule on the tiny interval
        // is exact to far below round-off.
        let g = |b: f64| 1.0 / ((1.0 - b * b).powi(2) + (2.0 * zeta * b).powi(2));
        return d * (g(1.0 - 0.5 * d) + 4.0 * g(1.0) + g(1.0 + 0.5 * d)) / 6.0;
    }
    antiderivative(1.0 + 0.5 * d, zeta) - antiderivative(1.0 - 0.5 * d, zeta)
}

/// I(δ)/δ, continuous at δ = 0 where it is 1/(4ζ²) (Eq. 80).
pub fn band_ratio(delta: f64, zeta: f64) -> f64 {
    if delta <= 0.0 {
        1.0 / (4.0 * zeta * zeta)
    } else {
        band_integral(delta, zeta) / delta.min(2.0)
    }
}

/// The at-rest bandwidth in turbulent flow δ_St = √(δ0² + (k_u I_u)²) (Eq. 76-77).
pub fn bandwidth_at_rest(delta0: f64, k_u: f64, iu: f64) -> f64 {
    (delta0 * delta0 + (k_u * iu).powi(2)).sqrt()
}

/// The amplitude law of Eq. 78, starting from the at-rest bandwidth (SPEC-NOTES §5):
/// δ(σ) = (δ_St − δ_Min) |σ/σ_Cr − 1|^γ + δ_Min, clipped to [δ_Min, 2] (a band wider than
/// twice the natural frequency has no meaning in Eq. 81).
pub fn bandwidth(sigma: f64, sigma_cr: f64, delta_st: f64, delta_min: f64, gamma: f64) -> f64 {
    let r = (sigma / sigma_cr - 1.0).abs();
    ((delta_st - delta_min) * r.powf(gamma) + delta_min).clamp(delta_min.max(0.0), 2.0)
}

/// Peak factor of a band-limited response (Eq. 84): g = √2 + √(I(δ)/(π/(4ζ))) (g_max − √2),
/// √2 for a harmonic (δ → 0) and g_max (Eq. 63 at the natural frequency) for a broad band.
pub fn peak_factor(delta: f64, zeta: f64, g_max: f64) -> f64 {
    let ratio = (band_integral(delta, zeta) / (PI / (4.0 * zeta))).clamp(0.0, 1.0);
    2f64.sqrt() + ratio.sqrt() * (g_max - 2f64.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Adaptive Simpson quadrature, the independent oracle.
    fn adaptive(f: &dyn Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> f64 {
        fn simpson(f: &dyn Fn(f64) -> f64, a: f64, fa: f64, b: f64, fb: f64) -> (f64, f64, f64) {
            let m = 0.5 * (a + b);
            let fm = f(m);
            (m, fm, (b - a) / 6.0 * (fa + 4.0 * fm + fb))
        }
        #[allow(clippy::too_many_arguments)]
        fn rec(
            f: &dyn Fn(f64) -> f64,
            a: f64,
            fa: f64,
            b: f64,
            fb: f64,
            m: f64,
            fm: f64,
            whole: f64,
            tol: f64,
            depth: u32,
        ) -> f64 {
            let (lm, flm, left) = simpson(f, a, fa, m, fm);
            let (rm, frm, right) = simpson(f, m, fm, b, fb);
            let d = left + right - whole;
            if depth == 0 || d.abs() <= 15.0 * tol {
                return left + right + d / 15.0;
            }
            rec(f, a, fa, m, fm, lm, flm, left, 0.5 * tol, depth - 1)
                + rec(f, m, fm, b, fb, rm, frm, right, 0.5 * tol, depth - 1)
        }
        let (fa, fb) = (f(a), f(b));
        let (m, fm, whole) = simpson(f, a, fa, b, fb);
        rec(f, a, fa, b, fb, m, fm, whole, tol, 40)
    }

    #[test]
    fn closed_form_band_integral_matches_quadrature() {
        for zeta in [0.0014, 0.0064, 0.02, 0.1] {
            let g = move |b: f64| 1.0 / ((1.0 - b * b).powi(2) + (2.0 * zeta * b).powi(2));
            for delta in [1e-3, 0.01, 0.08, 0.3, 1.0, 1.9] {
                // Absolute tolerance relative to the integral's size (≤ π/(4ζ), ≈ δ/(4ζ²)).
                let size = (PI / (4.0 * zeta)).min(delta / (4.0 * zeta * zeta));
                let want = adaptive(&g, 1.0 - delta / 2.0, 1.0 + delta / 2.0, 1e-13 * size);
                let got = band_integral(delta, zeta);
                assert!(
                    (got - want).abs() <= 1e-10 * want,
                    "ζ = {zeta}, δ = {delta}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn band_integral_limits() {
        for zeta in [0.0018, 0.0064, 0.05] {
            // Full range: F(∞) − F(0) = π/(4ζ).
            let full = antiderivative(1e12, zeta) - antiderivative(0.0, zeta);
            assert!((full / (PI / (4.0 * zeta)) - 1.0).abs() < 1e-9);
            // δ → 0: I(δ)/δ → 1/(4ζ²), continuously across the Taylor switch.
            let h = 1.0 / (4.0 * zeta * zeta);
            for d in [1e-9, 1e-7, 9.9e-7, 1.01e-6] {
                assert!((band_ratio(d, zeta) / h - 1.0).abs() < 1e-6, "δ = {d}");
            }
            assert_eq!(band_ratio(0.0, zeta), h);
        }
    }

    #[test]
    fn peak_factor_runs_from_root_two_to_the_broad_band_value() {
        let (zeta, gmax) = (0.0064, 3.7);
        assert!((peak_factor(0.0, zeta, gmax) - 2f64.sqrt()).abs() < 1e-12);
        // A band of 2 (β from 0 to 2) holds nearly all of the response.
        assert!((peak_factor(2.0, zeta, gmax) - gmax).abs() < 0.01 * gmax);
        // Monotone in δ.
        let mut last = 0.0;
        for k in 0..50 {
            let g = peak_factor(0.04 * k as f64, zeta, gmax);
            assert!(g >= last - 1e-12);
            last = g;
        }
    }

    #[test]
    fn amplitude_law_is_at_rest_value_at_zero_and_minimum_at_critical() {
        let st = bandwidth_at_rest(0.08, 1.665, 0.1);
        assert!((st - (0.08f64.powi(2) + 0.1665f64.powi(2)).sqrt()).abs() < 1e-15);
        assert!((bandwidth(0.0, 0.05, st, 0.01, 2.0) - st).abs() < 1e-15);
        assert!((bandwidth(0.05, 0.05, st, 0.01, 2.0) - 0.01).abs() < 1e-15);
        assert!(
            (bandwidth(0.075, 0.05, st, 0.01, 2.0) - ((st - 0.01) * 0.25 + 0.01)).abs() < 1e-15
        );
    }
}
