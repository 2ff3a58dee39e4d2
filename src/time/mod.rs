//! Time domain (the cross-check of the frequency-domain solver): multi-point turbulence
//! synthesis by spectral representation, and its statistics.

pub mod buffeting;
pub mod check;
pub mod integrator;
pub mod modal_fit;
pub mod rfa;
pub mod statespace;
pub mod stats;
pub mod synth;
pub mod verify;
pub mod vortex;
