//! Statistics shared by the frequency domain, the vortex-induced response and the time domain:
//! what a random response's extremes are expected to be (Davenport's peak factor, thesis
//! Eq. 63). Below `freq`, `viv` and `time`, so that each takes them from here and none from
//! another.

/// Davenport's peak factor g = √(2 ln νT) + 0.5772/√(2 ln νT) (Eq. 63) for the zero
/// up-crossing rate ν (Hz) and averaging time T (s). Below νT = e the formula loses meaning;
/// νT is then taken as e (g ≈ 1.82).
pub fn peak_factor(nu_hz: f64, t_s: f64) -> f64 {
    if nu_hz.is_nan() {
        return f64::NAN;
    }
    let x = (2.0 * (nu_hz * t_s).max(std::f64::consts::E).ln()).sqrt();
    x + 0.5772 / x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn davenport_peak_factor_against_its_closed_form() {
        // νT = 0.2 Hz × 600 s = 120: √(2 ln 120) = 3.09435, + 0.5772/3.09435 = 3.28088.
        let g = peak_factor(0.2, 600.0);
        let x = (2.0 * 120f64.ln()).sqrt();
        assert!((g - (x + 0.5772 / x)).abs() < 1e-12 && (g - 3.28088).abs() < 1e-5);
        // Below νT = e the factor holds at its value there, √2 + 0.5772/√2.
        let floor = 2f64.sqrt() + 0.5772 / 2f64.sqrt();
        assert!((peak_factor(1e-3, 1.0) - floor).abs() < 1e-12);
    }
}
