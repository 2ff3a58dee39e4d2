//! Spatial root coherence of u and w: the exponential law (Eq. 43-44), ESDU 86010 (Eq. 45)
//! and the u-w cross-coherence (Eq. 47).

use std::f64::consts::PI;

/// Separation of two points in the wind frame, in m: along-wind Δx, lateral Δy, vertical Δz.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Separation {
    pub dx: f64,
    pub dy: f64,
    pub dz: f64,
}

impl Separation {
    /// Euclidean length of the separation in m.
    pub fn length(&self) -> f64 {
        (self.dx * self.dx + self.dy * self.dy + self.dz * self.dz).sqrt()
    }
}

/// The coherence model of a site.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CoherenceModel {
    /// Conventional exponential law (Eq. 43-44) with decay coefficients (c_x, c_y, c_z) for u
    /// and for w.
    Exponential { cu: [f64; 3], cw: [f64; 3] },
    /// ESDU 86010 (Eq. 45), from the lateral and vertical length scales of Eq. 46.
    Esdu86010,
}

/// Exponential root coherence χ = exp(C), C = −ω √(c_x²Δx² + c_y²Δy² + c_z²Δz²)/(π(Ū_i+Ū_j))
/// (Eq. 43-44); `omega` in rad/s, speeds in m/s.
pub fn exponential(omega: f64, speed_i: f64, speed_j: f64, c: [f64; 3], s: Separation) -> f64 {
    let d = ((c[0] * s.dx).powi(2) + (c[1] * s.dy).powi(2) + (c[2] * s.dz).powi(2)).sqrt();
    (-omega * d / (PI * (speed_i + speed_j))).exp()
}

/// Which velocity component an ESDU 86010 coherence is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Component {
    U,
    W,
}

/// ESDU 86010 root coherence (Eq. 45, taking ω in rad/s as printed; SPEC-NOTES §4).
///
/// `speed_mean` is Ū at the mean height of the two points, `yl`, `zl` the lateral and vertical
/// integral scales of the component there (Eq. 46). The along-wind separation is not part of the
/// model and is ignored.
pub fn esdu86010(
    component: Component,
    omega: f64,
    speed_mean: f64,
    yl: f64,
    zl: f64,
    s: Separation,
) -> f64 {
    let d2 = s.dy * s.dy + s.dz * s.dz;
    if d2 <= 0.0 {
        return 1.0;
    }
    let r = d2 / (2.0 * ((yl * s.dy).powi(2) + (zl * s.dz).powi(2)).sqrt());
    let w2 = omega * omega / (speed_mean * speed_mean) * d2;
    let base = (0.747 * r).powi(2);
    let b = 0.175 * r.powf(0.2);
    let c = (1.6 * r.powf(0.13) / (base + w2).powf(b)).max(1.0);
    let (k, p) = match component {
        Component::U => (1.15, 0.75),
        Component::W => (0.65, 0.65),
    };
    (-k * (base + c * c * w2).powf(p)).exp()
}

/// Root cross-coherence of u and w, χ_uw = √(χ_uu χ_ww) (Eq. 47).
pub fn cross_uw(chi_uu: f64, chi_ww: f64) -> f64 {
    (chi_uu * chi_ww).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponential_reduces_to_n_c_dy_over_u() {
        let s = Separation {
            dx: 0.0,
            dy: 30.0,
            dz: 0.0,
        };
        let n = 0.4;
        let chi = exponential(2.0 * PI * n, 30.0, 30.0, [0.0, 6.0, 0.0], s);
        assert!((chi - (-6.0 * n * 30.0 / 30.0f64).exp()).abs() < 1e-14);
    }

    #[test]
    fn esdu_is_one_at_zero_separation_and_decays() {
        let z = Separation::default();
        assert_eq!(esdu86010(Component::U, 1.0, 30.0, 60.0, 50.0, z), 1.0);
        let mut last = 1.0;
        for dy in [5.0, 20.0, 50.0, 100.0, 300.0] {
            let s = Separation {
                dx: 0.0,
                dy,
                dz: 0.0,
            };
            let c = esdu86010(Component::W, 2.5, 30.0, 10.0, 8.0, s);
            assert!(c < last && c > 0.0);
            last = c;
        }
    }
}
