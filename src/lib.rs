//! # spanwind
//!
//! Wind-induced vibration and aeroelastic stability of long-span bridges, after the
//! frequency-domain method of the doctoral thesis "Frequency-domain approach for calculating
//! wind-induced vibration and aeroelastic stability characteristics of long-span bridges"
//! (Laboratory of Bridge Engineering, Helsinki University of Technology): buffeting with all 18 flutter
//! derivatives, flutter onset, static response and divergence, vortex shedding and signature
//! turbulence; with a time-domain cross-check and a section-model rig and identifier.
//!
//! Where to find things:
//!
//! | module | what |
//! |---|---|
//! | [`case`] | TOML case files, CSV mode shapes and tables, located validation errors |
//! | [`wind`] | mean profile (Eq. 22-23), ESDU 85020 / von Kármán / Kaimal spectra, u-w co-spectrum (Eq. 41), coherence (Eq. 43-47), two-point cross-spectra (Eq. 42, 48) |
//! | [`aero`] | Theodorsen, Sears, Horlock (Eq. 5, 26), flutter derivatives (Eq. 17-20), static coefficients, admittances |
//! | [`structure`] | nodes, members, mode shapes and mass normalisation, interference lengths, load-lumping correction (app. A) |
//! | [`request`] | requests checked once for every front end: a field out of range as a located problem |
//! | [`stats`] | statistics shared by the frequency domain, the vortex-induced response and the time domain: Davenport's peak factor (Eq. 63) |
//!
//! Conventions: DOFs (ξ, η, θ) along-wind, vertical **down**, rotation nose-up (SPEC-NOTES §1);
//! K = Bω/U; one-sided spectra per hertz; SI units throughout.

pub mod aero;
pub mod campaign;
pub mod case;
pub mod freq;
pub mod ident;
pub mod numeric;
pub mod report;
pub mod request;
pub mod rig;
pub mod stats;
pub mod structure;
pub mod time;
pub mod viv;
pub mod wind;
