//! Flutter onset two independent ways (thesis §2.3, "flutter velocity and frequency"):
//!
//! a. [`spectral_peak_onset`] (`spectral_peak.rs`): the thesis's way, automated. As U rises,
//!    each modal response spectral peak (Eq. 58) narrows; its half-power width gives
//!    ζ ≈ Δn/(2n_peak). The onset is the speed where the width goes to zero and the height to
//!    infinity; since the width is |ζ| on both sides, it is found as the minimum of the width.
//! b. [`pk_sweep`] (`pk.rs`): complex eigenvalues of the modal equations of motion (Eq. 52;
//!    the p-k iteration: the derivatives are evaluated at the frequency of the eigenvalue they
//!    produce), each mode continued in speed by Newton's method on its own eigenpair, with its
//!    identity checked by eigenvector continuity (modal assurance criterion), so that modes 1 %
//!    apart in frequency keep their identity.

mod pk;
mod spectral_peak;

pub use pk::{pk_sweep, pk_sweep_full, Branch, PkSweep};
pub use spectral_peak::{spectral_peak_onset, spectral_peak_onset_with, Peak, PeakSearch};

/// A flutter onset.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Onset {
    /// Reference mean speed in m/s.
    pub speed_m_s: f64,
    /// Flutter frequency in Hz.
    pub frequency_hz: f64,
    /// Index (0-based) of the still-air mode whose branch goes unstable.
    pub mode: usize,
}
