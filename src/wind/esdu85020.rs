//! ESDU 85020 turbulence intensities, integral length scales and the modified von Kármán
//! spectra (thesis Eq. 36-37, 46; the data item's formulae as quoted in SPEC-NOTES §4).

use std::f64::consts::PI;

/// ESDU 85020 quantities at one height for one mean-wind state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Esdu85020 {
    /// Friction velocity u* in m/s.
    pub ustar: f64,
    /// Boundary-layer height h_B = u*/(6 f_C) in m.
    pub boundary_layer_height: f64,
    /// Standard deviation of u in m/s.
    pub sigma_u: f64,
    /// Standard deviation of w in m/s.
    pub sigma_w: f64,
    /// Along-wind integral length scale of u, ˣL_u, in m.
    pub xlu: f64,
    /// Along-wind integral length scale of w, ˣL_w, in m.
    pub xlw: f64,
    /// Spectral parameter A of the modified von Kármán model.
    pub a: f64,
    /// Spectral parameter α.
    pub alpha: f64,
    /// Weight β1 of the first spectral term (β2 = 1 − β1).
    pub beta1: f64,
}

impl Esdu85020 {
    /// Evaluates ESDU 85020 at height `height_m` above a surface of roughness `z0_m`, for the
    /// friction velocity `ustar` (m/s) and Coriolis parameter `coriolis` (1/s); SPEC-NOTES §4.
    pub fn new(height_m: f64, z0_m: f64, ustar: f64, coriolis: f64) -> Self {
        let z = height_m;
        let h = ustar / (6.0 * coriolis);
        let zh = (z / h).min(0.999);
        let eta = 1.0 - zh;
        let sigma_u = 7.5 * eta * ustar * (0.538 + 0.09 * (z / z0_m).ln()).powf(eta.powi(16))
            / (1.0 + 0.156 * (ustar / (coriolis * z0_m)).ln());
        let sigma_w = sigma_u * w_over_u_ratio(z, h);
        let a = 0.115 * (1.0 + 0.315 * eta.powi(6)).powf(2.0 / 3.0);
        let r0 = ustar / (coriolis * z0_m);
        let k0 = 0.39 / r0.powf(0.11);
        let b0 = 24.0 * r0.powf(0.155);
        let n_exp = 1.24 * r0.powf(0.008);
        let kz = 0.19 - (0.19 - k0) * (-b0 * zh.powf(n_exp)).exp();
        let xlu = a.powf(1.5) * (sigma_u / ustar).powi(3) * z
            / (2.5 * kz.powf(1.5) * eta * eta * (1.0 + 5.75 * zh));
        let xlw = 0.5 * (sigma_w / sigma_u).powi(3) * xlu;
        let alpha = 0.535 + 2.76 * (0.138 - a).max(0.0).powf(0.68);
        let beta1 = 2.357 * alpha - 0.761;
        Esdu85020 {
            ustar,
            boundary_layer_height: h,
            sigma_u,
            sigma_w,
            xlu,
            xlw,
            a,
            alpha,
            beta1,
        }
    }
}

/// σ_w/σ_u = I_w/I_u = 1 − 0.45 cos⁴(π z/(2 h_B)) (Eq. 46; SPEC-NOTES §4).
pub fn w_over_u_ratio(height_m: f64, boundary_layer_height: f64) -> f64 {
    1.0 - 0.45
        * (PI * height_m / (2.0 * boundary_layer_height))
            .cos()
            .powi(4)
}

/// Normalised ESDU u spectrum n S_u/σ_u² (Eq. 36 with SPEC-NOTES §4), n in Hz, U in m/s.
pub fn u_spectrum_normalised(n_hz: f64, xlu: f64, speed: f64, alpha: f64, beta1: f64) -> f64 {
    let x = n_hz * xlu / (speed * alpha);
    if x <= 0.0 {
        return 0.0;
    }
    let beta2 = 1.0 - beta1;
    let f1 = 1.0 + 0.455 * (-0.76 * x.powf(-0.8)).exp();
    beta1 * 2.987 * x / (1.0 + (2.0 * PI * x).powi(2)).powf(5.0 / 6.0)
        + beta2 * 1.294 * x / (1.0 + (PI * x).powi(2)).powf(5.0 / 6.0) * f1
}

/// Normalised ESDU w spectrum n S_w/σ_w² (Eq. 36 with SPEC-NOTES §4), n in Hz, U in m/s.
pub fn w_spectrum_normalised(n_hz: f64, xlw: f64, speed: f64, alpha: f64, beta1: f64) -> f64 {
    let x = n_hz * xlw / (speed * alpha);
    if x <= 0.0 {
        return 0.0;
    }
    let beta2 = 1.0 - beta1;
    let f2 = 1.0 + 2.88 * (-0.218 * x.powf(-0.9)).exp();
    let p = (4.0 * PI * x).powi(2);
    beta1 * 2.987 * x * (1.0 + (8.0 / 3.0) * p) / (1.0 + p).powf(11.0 / 6.0)
        + beta2 * 1.294 * x / (1.0 + (2.0 * PI * x).powi(2)).powf(5.0 / 6.0) * f2
}

/// Lateral and vertical integral length scales ʸL_u, ᶻL_u, ʸL_w, ᶻL_w in m (Eq. 46).
pub fn lateral_vertical_scales(
    xlu: f64,
    iw_over_iu: f64,
    height_m: f64,
    boundary_layer_height: f64,
) -> [f64; 4] {
    let cb = 35.0 * (height_m / boundary_layer_height).powf(1.7);
    let e = (-cb).exp();
    let r3 = iw_over_iu.powi(3);
    [
        (0.5 - 0.23 * e) * xlu,
        (0.5 - 0.34 * e) * xlu,
        (0.5 - 0.23 * e) * r3 * xlu,
        (1.0 - 0.68 * e) * r3 * xlu,
    ]
}
