//! Theodorsen's function (Eq. 5) and the Sears and Horlock functions (Eq. 26).

use num_complex::Complex64;

/// Theodorsen's function C(k) = H₁⁽²⁾(k) / (H₁⁽²⁾(k) + i H₀⁽²⁾(k)), k = bω/U (Eq. 5), with
/// H_n⁽²⁾ = J_n − i Y_n. C(0) = 1, C(∞) = 1/2; G = Im C < 0 for k > 0.
pub fn theodorsen(k: f64) -> Complex64 {
    if k <= 0.0 {
        return Complex64::new(1.0, 0.0);
    }
    if k > 1e6 {
        return Complex64::new(0.5, 0.0);
    }
    let h1 = Complex64::new(libm::j1(k), -libm::y1(k));
    let h0 = Complex64::new(libm::j0(k), -libm::y0(k));
    h1 / (h1 + Complex64::i() * h0)
}

/// Sears' function Θ_w(k) = C(k)[J₀(k) − i J₁(k)] + i J₁(k) (Eq. 26), k = bω/U.
pub fn sears(k: f64) -> Complex64 {
    let (j0, j1) = (libm::j0(k), libm::j1(k));
    theodorsen(k) * Complex64::new(j0, -j1) + Complex64::new(0.0, j1)
}

/// Horlock's function Θ_u(k) = C(k)/2 [J₀(k) − i J₁(k)] + J₀(k)/2 + i J₁(k) (Eq. 26), halved
/// as in the thesis for the factor 2 of Eq. 25.
pub fn horlock(k: f64) -> Complex64 {
    let (j0, j1) = (libm::j0(k), libm::j1(k));
    theodorsen(k) * 0.5 * Complex64::new(j0, -j1) + Complex64::new(0.5 * j0, j1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_values_of_spec_notes() {
        let c = theodorsen(0.1);
        assert!((c.re - 0.831924).abs() < 1e-6 && (c.im + 0.172302).abs() < 1e-6);
        let c = theodorsen(0.5);
        assert!((c.re - 0.597936).abs() < 1e-6 && (c.im + 0.150710).abs() < 1e-6);
    }

    #[test]
    fn limits() {
        assert!((theodorsen(1e-6) - 1.0).norm() < 1e-4);
        assert!((theodorsen(200.0) - 0.5).norm() < 1e-3);
        for f in [sears, horlock] {
            assert!((f(1e-6) - 1.0).norm() < 1e-4);
            assert!(f(500.0).norm() < 0.05);
        }
    }
}

/// Selberg's estimate of the flutter speed of a flat-plate section (m/s; Selberg 1961, in the
/// form quoted beside the thesis's §2.4 flat-plate checks):
/// U_F = 3.72 B f_θ √(m r (1 − (f_η/f_θ)²) / (ρ B³)), r = √(J/m),
/// with width `b_m`, mass `mass_kg_m` (kg/m), inertia `inertia_kg_m2_m` (kg m²/m), still-air
/// heave and torsion frequencies (Hz) and air density (kg/m³). Within a few per cent of the
/// two-mode Theodorsen solution for f_θ/f_η between 1.5 and 3.2; `None` when f_θ ≤ f_η (the
/// formula has no real value) or an input is not positive.
pub fn selberg_flutter_speed(
    b_m: f64,
    mass_kg_m: f64,
    inertia_kg_m2_m: f64,
    heave_hz: f64,
    torsion_hz: f64,
    air_density: f64,
) -> Option<f64> {
    let all_positive = [
        b_m,
        mass_kg_m,
        inertia_kg_m2_m,
        heave_hz,
        torsion_hz,
        air_density,
    ]
    .iter()
    .all(|v| v.is_finite() && *v > 0.0);
    if !all_positive || torsion_hz <= heave_hz {
        return None;
    }
    let r = (inertia_kg_m2_m / mass_kg_m).sqrt();
    let radicand =
        mass_kg_m * r * (1.0 - (heave_hz / torsion_hz).powi(2)) / (air_density * b_m.powi(3));
    Some(3.72 * b_m * torsion_hz * radicand.sqrt())
}
