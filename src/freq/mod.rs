//! The frequency-domain solver of thesis ch. 2: modal load cross-spectra, modal impedance with
//! all 18 flutter derivatives, response spectra and covariances, peak factors, static response
//! and divergence, flutter onset, and the sweep over wind speeds.

pub mod adaptive;
pub mod clu;
pub mod coherence;
pub mod flutter;
pub mod grid;
pub mod impedance;
pub mod load_interp;
pub mod loads;
pub mod project;
pub mod response;
pub mod static_resp;
pub mod strided;
pub mod sweep;
