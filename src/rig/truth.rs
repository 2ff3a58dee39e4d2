//! The linear aeroelastic section model of thesis Eq. 99-100 (SPEC-NOTES §6), the truth a rig
//! record carries: Ẏ = A Y, Y = [η, θ, η̇, θ̇], with the η-terms evaluated at the in-wind heave
//! frequency ω̃_η and the θ-terms at ω̃_θ, which are themselves the vibration frequencies
//! (|Im λ|) of A: a fixed point, iterated here.

use super::model::Rig;
use nalgebra::Matrix4;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The eight derivatives of a heave-torsion section, in the order H1* H2* H3* H4* A1* A2* A3* A4*.
pub const NAMES: [&str; 8] = ["H1", "H2", "H3", "H4", "A1", "A2", "A3", "A4"];

/// Whether derivative k (index into [`NAMES`]) belongs to the heave frequency (H1, H4, A1, A4:
/// the η and η̇ terms of Eq. 100) or to the torsion one.
pub fn uses_heave_frequency(k: usize) -> bool {
    matches!(k, 0 | 3 | 4 | 7)
}

/// The true state of a rig at one flow speed.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Truth {
    pub speed_m_s: f64,
    /// In-wind circular frequencies ω̃_η, ω̃_θ (rad/s) and damping ratios.
    pub omega: [f64; 2],
    pub damping: [f64; 2],
    /// H1*..H4*, A1*..A4* at K = B ω̃/U of their mode.
    pub derivatives: [f64; 8],
    /// U/(ñ B) of the heave and torsion frequencies.
    pub reduced_velocity: [f64; 2],
}

/// The system matrix of Eq. 100 for derivatives `d` ([`NAMES`] order) at in-wind frequencies
/// `omega_tilde` (rad/s): per unit length, heave row with m, torsion row with J.
pub fn system_matrix(rig: &Rig, d: &[f64; 8], omega_tilde: [f64; 2]) -> Matrix4<f64> {
    let (rho, b, m, j) = (
        rig.air_density,
        rig.width_m,
        rig.mass_kg_m,
        rig.inertia_kg_m2_m,
    );
    let (we, wt) = (omega_tilde[0], omega_tilde[1]);
    let (w0, w1) = (rig.omega(0), rig.omega(1));
    let (z0, z1) = (rig.damping[0], rig.damping[1]);
    let mut a = Matrix4::zeros();
    a[(0, 2)] = 1.0;
    a[(1, 3)] = 1.0;
    // η'' row (Eq. 100, SPEC-NOTES §6): columns η, θ, η', θ'.
    a[(2, 0)] = rho * b * b * we * we * d[3] / (2.0 * m) - w0 * w0;
    a[(2, 1)] = rho * b.powi(3) * wt * wt * d[2] / (2.0 * m);
    a[(2, 2)] = rho * b * b * we * d[0] / (2.0 * m) - 2.0 * z0 * w0;
    a[(2, 3)] = rho * b.powi(3) * wt * d[1] / (2.0 * m);
    // θ'' row.
    a[(3, 0)] = rho * b.powi(3) * we * we * d[7] / (2.0 * j);
    a[(3, 1)] = rho * b.powi(4) * wt * wt * d[6] / (2.0 * j) - w1 * w1;
    a[(3, 2)] = rho * b.powi(3) * we * d[4] / (2.0 * j);
    a[(3, 3)] = rho * b.powi(4) * wt * d[5] / (2.0 * j) - 2.0 * z1 * w1;
    a
}

/// Inverse of [`system_matrix`]: the derivatives from an (identified) A, the still-air ω and ζ of
/// `rig`, and in-wind frequencies `omega_tilde` (Eq. 100 solved entry by entry).
pub fn derivatives_from_matrix(rig: &Rig, a: &Matrix4<f64>, omega_tilde: [f64; 2]) -> [f64; 8] {
    let (rho, b, m, j) = (
        rig.air_density,
        rig.width_m,
        rig.mass_kg_m,
        rig.inertia_kg_m2_m,
    );
    let (we, wt) = (omega_tilde[0], omega_tilde[1]);
    let (w0, w1) = (rig.omega(0), rig.omega(1));
    let (z0, z1) = (rig.damping[0], rig.damping[1]);
    [
        2.0 * m * (a[(2, 2)] + 2.0 * z0 * w0) / (rho * b * b * we),
        2.0 * m * a[(2, 3)] / (rho * b.powi(3) * wt),
        2.0 * m * a[(2, 1)] / (rho * b.powi(3) * wt * wt),
        2.0 * m * (a[(2, 0)] + w0 * w0) / (rho * b * b * we * we),
        2.0 * j * a[(3, 2)] / (rho * b.powi(3) * we),
        2.0 * j * (a[(3, 3)] + 2.0 * z1 * w1) / (rho * b.powi(4) * wt),
        2.0 * j * (a[(3, 1)] + w1 * w1) / (rho * b.powi(4) * wt * wt),
        2.0 * j * a[(3, 0)] / (rho * b.powi(3) * we * we),
    ]
}

/// The two modes of A: (|Im λ|, ζ = −Re λ/|λ|) for heave and torsion, the heave mode being the
/// one whose eigenvector has the larger |η| against (B/2)|θ|.
pub fn modes(a: &Matrix4<f64>, width_m: f64) -> Option<[(f64, f64); 2]> {
    let ev = crate::numeric::eigenvalues(&nalgebra::DMatrix::from_fn(4, 4, |i, j| a[(i, j)]))?;
    let mut pairs: Vec<(num_complex::Complex64, f64)> = Vec::new();
    for l in ev.iter().filter(|l| l.im > 0.0) {
        // Eigenvector from the 2×2 block: for [q, λq], (λ² I − A21 − λ A22) q = 0.
        let m11 = l * l - a[(2, 0)] - l * a[(2, 2)];
        let m12 = -(a[(2, 1)] + l * a[(2, 3)]);
        // q = [−m12, m11] solves the first row.
        let (qe, qt) = (-m12, m11);
        let heave_share = qe.norm() / (qe.norm() + 0.5 * width_m * qt.norm()).max(1e-300);
        pairs.push((*l, heave_share));
    }
    if pairs.len() != 2 {
        return None;
    }
    pairs.sort_by(|x, y| y.1.total_cmp(&x.1));
    let f = |l: num_complex::Complex64| (l.im, -l.re / l.norm());
    Some([f(pairs[0].0), f(pairs[1].0)])
}

/// The truth at flow speed `u` (m/s): the derivatives of `rig.derivatives` (or of its
/// rational fit) at the in-wind
/// frequencies, found by fixed-point iteration from the still-air ones; `None` at flutter or
/// beyond (an in-wind damping ≤ 0) or if the iteration does not settle.
pub fn truth(rig: &Rig, u: f64) -> Option<Truth> {
    let b = rig.width_m;
    let mut w = [rig.omega(0), rig.omega(1)];
    let derivs = |w: [f64; 2]| -> [f64; 8] {
        if u <= 0.0 {
            return [0.0; 8];
        }
        if let Some(r) = &rig.rational_fit {
            // Q(K) = K² [.. [H4 + iH1, H3 + iH2], [A4 + iA1, A3 + iA2]] (rows η, θ).
            let (ke, kt) = (b * w[0] / u, b * w[1] / u);
            let (qe, qt) = (r.eval(ke), r.eval(kt));
            let (e2, t2) = (ke * ke, kt * kt);
            return [
                qe[1][1].im / e2,
                qt[1][2].im / t2,
                qt[1][2].re / t2,
                qe[1][1].re / e2,
                qe[2][1].im / e2,
                qt[2][2].im / t2,
                qt[2][2].re / t2,
                qe[2][1].re / e2,
            ];
        }
        let de = rig.derivatives.at(b * w[0] / u);
        let dt = rig.derivatives.at(b * w[1] / u);
        [
            de.h[0], dt.h[1], dt.h[2], de.h[3], de.a[0], dt.a[1], dt.a[2], de.a[3],
        ]
    };
    for _ in 0..200 {
        let d = derivs(w);
        let m = modes(&system_matrix(rig, &d, w), b)?;
        let wn = [m[0].0, m[1].0];
        let done = (wn[0] - w[0]).abs() < 1e-13 * w[0] && (wn[1] - w[1]).abs() < 1e-13 * w[1];
        w = wn;
        if done {
            let d = derivs(w);
            let m = modes(&system_matrix(rig, &d, w), b)?;
            if m[0].1 <= 0.0 || m[1].1 <= 0.0 {
                return None;
            }
            return Some(Truth {
                speed_m_s: u,
                omega: w,
                damping: [m[0].1, m[1].1],
                derivatives: d,
                reduced_velocity: [2.0 * PI * u / (w[0] * b), 2.0 * PI * u / (w[1] * b)],
            });
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_matrix_and_its_inverse_round_trip() {
        let rig = Rig::karkinen();
        let d = [-2.2, -1.25, -1.5, 1.1, 0.55, -0.19, 0.43, 0.12];
        let w = [50.0, 80.0];
        let back = derivatives_from_matrix(&rig, &system_matrix(&rig, &d, w), w);
        for k in 0..8 {
            assert!((back[k] - d[k]).abs() < 1e-12, "{k}");
        }
    }

    #[test]
    fn still_air_is_the_structure() {
        let rig = Rig::karkinen();
        let t = truth(&rig, 0.0).unwrap();
        for k in 0..2 {
            let wd = rig.omega(k) * (1.0 - rig.damping[k].powi(2)).sqrt();
            assert!((t.omega[k] - wd).abs() < 1e-9 * wd);
            assert!((t.damping[k] - rig.damping[k]).abs() < 1e-12);
        }
    }

    #[test]
    fn in_wind_frequencies_are_the_eigenfrequencies_they_were_evaluated_at() {
        let rig = Rig::karkinen();
        let t = truth(&rig, 20.0).unwrap();
        let m = modes(&system_matrix(&rig, &t.derivatives, t.omega), rig.width_m).unwrap();
        assert!((m[0].0 - t.omega[0]).abs() < 1e-9 * t.omega[0]);
        assert!((m[1].0 - t.omega[1]).abs() < 1e-9 * t.omega[1]);
        // Flat-plate heave damping grows with the flow (H1* < 0).
        assert!(t.damping[0] > 5.0 * rig.damping[0]);
    }
}
