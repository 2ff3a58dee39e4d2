//! The atmosphere: mean-wind profile, one-point turbulence spectra, spatial coherence and
//! two-point cross-spectra (thesis §2.2.2, §2.3.2-2.3.3; SPEC-NOTES §4).
//!
//! Spectra are one-sided in hertz, `S(n)` in m²/s, so that `∫₀^∞ S(n) dn = σ²`.

pub mod coherence;
pub mod cross;
pub mod esdu85020;
pub mod profile;
pub mod site;
pub mod spectra;

pub use coherence::{CoherenceModel, Separation};
pub use cross::{two_point_cross_spectrum, CrossSpectrum};
pub use site::{Profile, Site, TurbulenceModel, UwModel};
pub use spectra::{PointTurbulence, SpectrumShape};
