//! One-point turbulence at a height: intensities, length scales and the one-sided spectra
//! S_uu, S_ww (Eq. 36) and the u-w co-spectrum S_uw (Eq. 41), all per hertz.

use super::esdu85020;

/// The shape of the one-point spectra.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SpectrumShape {
    /// ESDU 85020 modified von Kármán (SPEC-NOTES §4) with its parameters α and β1.
    Esdu { alpha: f64, beta1: f64 },
    /// Von Kármán: n S_u/σ² = 4x/(1+70.8x²)^(5/6), n S_w/σ² = 4x(1+755.2x²)/(1+283.2x²)^(11/6),
    /// x = n ˣL/U.
    VonKarman,
    /// Kaimal in the IEC 61400-1 form: n S/σ² = 4x/(1+6x)^(5/3), x = n L/U.
    Kaimal,
}

/// Turbulence at one point: the quantities that define the one-point spectra there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointTurbulence {
    /// Height above ground in m.
    pub height_m: f64,
    /// Mean wind speed Ū in m/s at this height.
    pub mean_speed: f64,
    /// Friction velocity u* in m/s (needed by the Kaimal co-spectrum, Eq. 41), if known.
    pub ustar: Option<f64>,
    /// Boundary-layer height in m, if the model defines one.
    pub boundary_layer_height: Option<f64>,
    /// σ_u in m/s.
    pub sigma_u: f64,
    /// σ_w in m/s.
    pub sigma_w: f64,
    /// Along-wind integral scales ˣL_u, ˣL_w in m.
    pub xlu: f64,
    pub xlw: f64,
    /// Lateral and vertical scales ʸL_u, ᶻL_u, ʸL_w, ᶻL_w in m (Eq. 46).
    pub ylu: f64,
    pub zlu: f64,
    pub ylw: f64,
    pub zlw: f64,
    /// Spectral shape.
    pub shape: SpectrumShape,
    /// Whether the u-w co-spectrum of Eq. 41 is included.
    pub uw_cospectrum: bool,
}

impl PointTurbulence {
    /// Turbulence intensity I_u = σ_u/Ū (Eq. 40).
    pub fn iu(&self) -> f64 {
        self.sigma_u / self.mean_speed
    }
    /// Turbulence intensity I_w = σ_w/Ū (Eq. 40).
    pub fn iw(&self) -> f64 {
        self.sigma_w / self.mean_speed
    }

    /// The shares of the u and w variance below `n_hz` (Hz): ∫₀ⁿ S dn/σ² by the trapezoidal
    /// rule in ln n from 1e-8 Hz (the flat low-frequency end below it taken as S(1e-8)·1e-8).
    pub fn variance_share_below(&self, n_hz: f64) -> (f64, f64) {
        let share = |s: &dyn Fn(f64) -> f64, var: f64| {
            if var <= 0.0 || n_hz <= 0.0 {
                return 0.0;
            }
            let lo = 1e-8f64.min(n_hz);
            let k = 400;
            let (a, b) = (lo.ln(), n_hz.ln());
            let mut sum = s(lo) * lo;
            let mut prev = s(lo) * lo;
            for i in 1..=k {
                let n = (a + (b - a) * i as f64 / k as f64).exp();
                let cur = s(n) * n;
                sum += 0.5 * (prev + cur) * (b - a) / k as f64;
                prev = cur;
            }
            sum / var
        };
        (
            share(&|n| self.s_uu(n), self.sigma_u * self.sigma_u),
            share(&|n| self.s_ww(n), self.sigma_w * self.sigma_w),
        )
    }

    /// The highest frequency (Hz) below which both the u and the w spectrum hold at most
    /// `share` of their variance (bisection in ln n between 1e-7 and 1 Hz).
    pub fn low_band_limit(&self, share: f64) -> f64 {
        let worst = |n: f64| {
            let (u, w) = self.variance_share_below(n);
            u.max(w)
        };
        let (mut lo, mut hi) = (1e-7f64, 1.0f64);
        if worst(lo) > share {
            return lo;
        }
        if worst(hi) <= share {
            return hi;
        }
        for _ in 0..60 {
            let mid = (lo * hi).sqrt();
            if worst(mid) > share {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        lo
    }

    /// One-sided u spectrum S_uu(n) in m²/s, n in Hz (Eq. 36).
    pub fn s_uu(&self, n_hz: f64) -> f64 {
        if n_hz <= 0.0 {
            return 0.0;
        }
        let g = match self.shape {
            SpectrumShape::Esdu { alpha, beta1 } => {
                esdu85020::u_spectrum_normalised(n_hz, self.xlu, self.mean_speed, alpha, beta1)
            }
            SpectrumShape::VonKarman => {
                let x = n_hz * self.xlu / self.mean_speed;
                4.0 * x / (1.0 + 70.8 * x * x).powf(5.0 / 6.0)
            }
            SpectrumShape::Kaimal => kaimal(n_hz * self.xlu / self.mean_speed),
        };
        self.sigma_u * self.sigma_u * g / n_hz
    }

    /// One-sided w spectrum S_ww(n) in m²/s, n in Hz (Eq. 36).
    pub fn s_ww(&self, n_hz: f64) -> f64 {
        if n_hz <= 0.0 {
            return 0.0;
        }
        let g = match self.shape {
            SpectrumShape::Esdu { alpha, beta1 } => {
                esdu85020::w_spectrum_normalised(n_hz, self.xlw, self.mean_speed, alpha, beta1)
            }
            SpectrumShape::VonKarman => {
                let x = n_hz * self.xlw / self.mean_speed;
                4.0 * x * (1.0 + 755.2 * x * x) / (1.0 + 283.2 * x * x).powf(11.0 / 6.0)
            }
            SpectrumShape::Kaimal => kaimal(n_hz * self.xlw / self.mean_speed),
        };
        self.sigma_w * self.sigma_w * g / n_hz
    }

    /// One-sided u-w co-spectrum S_uw(n) in m²/s (Kaimal, Eq. 41):
    /// n S_uw/u*² = −14 f/(1 + 9.6 f)^2.4 with f = n z/Ū. Zero when it is switched off or u* is
    /// unknown, and with one component of turbulence (σ_u or σ_w = 0: a component without
    /// variance correlates with nothing, |S_uw|² ≤ S_uu S_ww). The quadrature spectrum is
    /// ignored, as in the thesis (§2.3.2).
    pub fn s_uw(&self, n_hz: f64) -> f64 {
        let both = self.sigma_u > 0.0 && self.sigma_w > 0.0;
        match (self.uw_cospectrum, self.ustar) {
            (true, Some(us)) if n_hz > 0.0 && both => {
                let f = n_hz * self.height_m / self.mean_speed;
                -us * us * 14.0 * f / (1.0 + 9.6 * f).powf(2.4) / n_hz
            }
            _ => 0.0,
        }
    }
}

fn kaimal(x: f64) -> f64 {
    4.0 * x / (1.0 + 6.0 * x).powf(5.0 / 3.0)
}
