//! The site: mean-wind profile, turbulence model and coherence model together, so that the
//! turbulence at any height and the cross-spectrum of any two points follow from one speed.

use super::coherence::{CoherenceModel, Separation};
use super::cross::{two_point_cross_spectrum, CrossSpectrum};
use super::esdu85020::{self, Esdu85020};
use super::profile;
use super::spectra::{PointTurbulence, SpectrumShape};

/// Mean-wind profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Profile {
    /// Logarithmic law with the Coriolis term (Eq. 22-23), roughness z0 in m.
    Log { z0_m: f64 },
    /// The same mean speed at every height (wind tunnels, benchmarks).
    Uniform,
}

/// One-point turbulence model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TurbulenceModel {
    /// ESDU 85020 from z0 (needs the log profile).
    Esdu85020,
    /// Von Kármán spectra with explicit intensities and along-wind scales (m), the same at
    /// every height.
    VonKarman {
        iu: f64,
        iw: f64,
        xlu_m: f64,
        xlw_m: f64,
    },
    /// Kaimal (IEC 61400-1 form) with explicit intensities and scale parameters (m).
    Kaimal {
        iu: f64,
        iw: f64,
        xlu_m: f64,
        xlw_m: f64,
    },
}

/// How the u-w co-spectrum is modelled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UwModel {
    /// Kaimal's co-spectrum, Eq. 41.
    Kaimal,
    /// u and w uncorrelated.
    None,
}

/// A bridge site.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Site {
    /// Latitude φ in degrees (for the Coriolis parameter, Eq. 22).
    pub latitude_deg: f64,
    pub profile: Profile,
    /// Height in m above ground of the reference mean speed (deck level, or 10 m).
    pub reference_height_m: f64,
    pub turbulence: TurbulenceModel,
    pub coherence: CoherenceModel,
    pub uw: UwModel,
    /// Air density ρ in kg/m³.
    pub air_density: f64,
    /// Friction velocity in m/s to use when the profile is uniform and the co-spectrum is on.
    pub ustar_override: Option<f64>,
}

/// The lowest height at which a log-profile site evaluates its turbulence, m.
pub const MIN_HEIGHT_M: f64 = 1.0;

impl Site {
    /// Coriolis parameter f_C in 1/s (Eq. 22).
    pub fn coriolis(&self) -> f64 {
        profile::coriolis_parameter(self.latitude_deg)
    }

    /// Friction velocity u* in m/s for the reference speed `reference_speed` (Eq. 23).
    pub fn ustar(&self, reference_speed: f64) -> Option<f64> {
        match self.profile {
            Profile::Log { z0_m } => Some(profile::friction_velocity(
                reference_speed,
                self.reference_height_m,
                z0_m,
                self.coriolis(),
            )),
            Profile::Uniform => self.ustar_override,
        }
    }

    /// Mean speed Ū(z) in m/s at height `height_m` for the reference speed (Eq. 22).
    pub fn mean_speed(&self, height_m: f64, reference_speed: f64) -> f64 {
        match self.profile {
            Profile::Log { z0_m } => {
                let us = self.ustar(reference_speed).unwrap_or(0.0);
                profile::mean_speed(us, height_m.max(z0_m * 1.01), z0_m, self.coriolis())
            }
            Profile::Uniform => reference_speed,
        }
    }

    /// Turbulence at height `height_m` above ground for the reference speed (Eq. 22-23, 36-46).
    /// ESDU 85020 is not defined at the ground: a point below [`MIN_HEIGHT_M`] (a pylon foot,
    /// say) takes the values at that height.
    pub fn point(&self, height_m: f64, reference_speed: f64) -> PointTurbulence {
        let height_m = match self.profile {
            Profile::Log { z0_m } => height_m.max(MIN_HEIGHT_M).max(1.01 * z0_m),
            Profile::Uniform => height_m,
        };
        let u = self.mean_speed(height_m, reference_speed);
        let ustar = self.ustar(reference_speed);
        let f = self.coriolis();
        let uw_cospectrum = self.uw == UwModel::Kaimal;
        match (self.turbulence, self.profile) {
            (TurbulenceModel::Esdu85020, Profile::Log { z0_m }) => {
                let us = ustar.unwrap_or(0.0);
                let e = Esdu85020::new(height_m, z0_m, us, f);
                let [ylu, zlu, ylw, zlw] = esdu85020::lateral_vertical_scales(
                    e.xlu,
                    e.sigma_w / e.sigma_u,
                    height_m,
                    e.boundary_layer_height,
                );
                PointTurbulence {
                    height_m,
                    mean_speed: u,
                    ustar,
                    boundary_layer_height: Some(e.boundary_layer_height),
                    sigma_u: e.sigma_u,
                    sigma_w: e.sigma_w,
                    xlu: e.xlu,
                    xlw: e.xlw,
                    ylu,
                    zlu,
                    ylw,
                    zlw,
                    shape: SpectrumShape::Esdu {
                        alpha: e.alpha,
                        beta1: e.beta1,
                    },
                    uw_cospectrum,
                }
            }
            (
                TurbulenceModel::VonKarman {
                    iu,
                    iw,
                    xlu_m,
                    xlw_m,
                },
                _,
            )
            | (
                TurbulenceModel::Kaimal {
                    iu,
                    iw,
                    xlu_m,
                    xlw_m,
                },
                _,
            ) => {
                let shape = match self.turbulence {
                    TurbulenceModel::Kaimal { .. } => SpectrumShape::Kaimal,
                    _ => SpectrumShape::VonKarman,
                };
                let h = ustar.map(|us| profile::boundary_layer_height(us, f));
                // Eq. 46 scales the w lengths by (σ_w/σ_u)³ xL_u. With one component of
                // turbulence that is 0/0-like (iu = 0: infinite, iw = 0: zero, where ESDU
                // 86010's r = Δ²/(2√(…)) is then undefined), so it takes 2 xL_w, its equal in
                // ESDU 85020 (xL_w = 0.5 (σ_w/σ_u)³ xL_u): the given w scale for w alone, and
                // finite lengths for the absent w, whose coherence then multiplies nothing.
                let ratio = if iu > 0.0 && iw > 0.0 {
                    iw / iu
                } else {
                    (2.0 * xlw_m / xlu_m).cbrt()
                };
                // Eq. 46 needs h_B; without it take its upper limit (c_B → ∞, far from ground).
                let [ylu, zlu, ylw, zlw] = match h {
                    Some(h) => esdu85020::lateral_vertical_scales(xlu_m, ratio, height_m, h),
                    None => {
                        let r3 = ratio.powi(3);
                        [0.5 * xlu_m, 0.5 * xlu_m, 0.5 * r3 * xlu_m, r3 * xlu_m]
                    }
                };
                PointTurbulence {
                    height_m,
                    mean_speed: u,
                    ustar,
                    boundary_layer_height: h,
                    sigma_u: iu * u,
                    sigma_w: iw * u,
                    xlu: xlu_m,
                    xlw: xlw_m,
                    ylu,
                    zlu,
                    ylw,
                    zlw,
                    shape,
                    uw_cospectrum,
                }
            }
            (TurbulenceModel::Esdu85020, Profile::Uniform) => {
                unreachable!("case validation rejects ESDU 85020 without a log profile")
            }
        }
    }

    /// Two-point cross-spectrum (Eq. 42, 48) between points at heights `zi`, `zj` (m) with the
    /// separation `s`, at `n_hz`, for the reference speed. The ESDU coherence takes its speed
    /// and scales at the mean height (Eq. 45).
    pub fn cross_spectrum(
        &self,
        zi: f64,
        zj: f64,
        s: Separation,
        n_hz: f64,
        reference_speed: f64,
    ) -> CrossSpectrum {
        let pi = self.point(zi, reference_speed);
        let pj = self.point(zj, reference_speed);
        let mid = self.point(0.5 * (zi + zj), reference_speed);
        two_point_cross_spectrum(&self.coherence, &pi, &pj, &mid, s, n_hz)
    }
}
