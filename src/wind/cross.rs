//! Two-point cross-spectra of u and w (Eq. 42, 47-48).

use super::coherence::{self, CoherenceModel, Component, Separation};
use super::spectra::PointTurbulence;
use std::f64::consts::PI;

/// One-sided 2×2 cross-spectral matrix between points i and j at one frequency, in m²/s:
/// `[[S_uᵢuⱼ, S_uᵢwⱼ], [S_wᵢuⱼ, S_wᵢwⱼ]]`. Real, since all phase angles are zero except
/// θ_uw = θ_wu = π (thesis §2.3.3, after Eq. 48).
pub type CrossSpectrum = [[f64; 2]; 2];

/// Root coherences (χ_uu, χ_ww) between two points (Eq. 43-45).
///
/// `mid` is the turbulence at the mean height of the two points, whose speed and length scales
/// ESDU 86010 uses (Eq. 45). `n_hz` in Hz.
pub fn root_coherences(
    model: &CoherenceModel,
    pi: &PointTurbulence,
    pj: &PointTurbulence,
    mid: &PointTurbulence,
    s: Separation,
    n_hz: f64,
) -> (f64, f64) {
    let omega = 2.0 * PI * n_hz;
    match *model {
        CoherenceModel::Exponential { cu, cw } => (
            coherence::exponential(omega, pi.mean_speed, pj.mean_speed, cu, s),
            coherence::exponential(omega, pi.mean_speed, pj.mean_speed, cw, s),
        ),
        CoherenceModel::Esdu86010 => (
            coherence::esdu86010(Component::U, omega, mid.mean_speed, mid.ylu, mid.zlu, s),
            coherence::esdu86010(Component::W, omega, mid.mean_speed, mid.ylw, mid.zlw, s),
        ),
    }
}

/// Two-point cross-spectral matrix (Eq. 42 and 48 with Eq. 47 for u-w), one-sided, in m²/s.
pub fn two_point_cross_spectrum(
    model: &CoherenceModel,
    pi: &PointTurbulence,
    pj: &PointTurbulence,
    mid: &PointTurbulence,
    s: Separation,
    n_hz: f64,
) -> CrossSpectrum {
    let (cu, cw) = root_coherences(model, pi, pj, mid, s, n_hz);
    let suu = (pi.s_uu(n_hz) * pj.s_uu(n_hz)).sqrt() * cu;
    let sww = (pi.s_ww(n_hz) * pj.s_ww(n_hz)).sqrt() * cw;
    // θ_uw = π: the co-spectrum of Eq. 41 is negative, the cross term keeps its sign.
    let suw = -(pi.s_uw(n_hz).abs() * pj.s_uw(n_hz).abs()).sqrt() * coherence::cross_uw(cu, cw);
    [[suu, suw], [suw, sww]]
}
