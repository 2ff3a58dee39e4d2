//! The combined response of statistically independent mechanisms (thesis Eq. 119).

/// σ = √(Σ σ_k²) and g = √(Σ g_k² σ_k² / σ²) over the mechanisms (σ_k, g_k) (Eq. 119: buffeting,
/// signature turbulence, vortex shedding). g is 0 when every σ_k is 0.
pub fn combine(parts: &[(f64, f64)]) -> (f64, f64) {
    let var: f64 = parts.iter().map(|(s, _)| s * s).sum();
    let gv: f64 = parts.iter().map(|(s, g)| g * g * s * s).sum();
    let g = if var > 0.0 { (gv / var).sqrt() } else { 0.0 };
    (var.sqrt(), g)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_mechanism_is_itself_and_equal_parts_add_in_quadrature() {
        assert_eq!(combine(&[(2.0, 3.5)]), (2.0, 3.5));
        let (s, g) = combine(&[(1.0, 3.0), (1.0, 3.0), (0.0, 9.0)]);
        assert!((s - 2f64.sqrt()).abs() < 1e-15 && (g - 3.0).abs() < 1e-15);
        // The combined peak g σ lies between the largest single peak and the sum of peaks.
        let parts = [(1.0, 3.6), (0.5, 1.414), (0.2, 3.0)];
        let (s, g) = combine(&parts);
        let peaks: Vec<f64> = parts.iter().map(|(s, g)| s * g).collect();
        assert!(g * s >= peaks.iter().cloned().fold(0.0, f64::max));
        assert!(g * s <= peaks.iter().sum::<f64>());
        assert_eq!(combine(&[]), (0.0, 0.0));
    }
}
