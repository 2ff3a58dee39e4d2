//! Vortex-induced vibration and signature turbulence (thesis ch. 3): band-limited white-noise
//! excitation with turbulence and amplitude effects, amplitude-dependent spanwise correlation,
//! fixed-point iteration, the section-model relations, the multimode bridge response
//! (Eq. 86-91, 95-96) and the combination with buffeting (Eq. 119).

pub mod band;
pub mod bridge;
pub mod combine;
pub mod fixed_point;
pub mod section_model;

/// The section's vortex-shedding data live with the rest of its aerodynamics
/// (`aero::vortex`), below the structure that holds them; re-exported here, where they are used.
pub use crate::aero::vortex as section;
pub use crate::aero::vortex::{Branch, CurveShape, ReducedCurve, VivCorrelation, VivSection};
