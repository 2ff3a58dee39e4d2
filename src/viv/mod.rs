//! Vortex-induced vibration and signature turbulence (thesis ch. 3): band-limited white-noise
//! excitation with turbulence and amplitude effects, amplitude-dependent spanwise correlation,
//! fixed-point iteration, the section-model relations, the multimode bridge response
//! (Eq. 86-91, 95-96) and the combination with buffeting (Eq. 119).

pub mod band;
pub mod bridge;
pub mod combine;
pub mod fixed_point;
pub mod section;
pub mod section_model;

pub use section::{Branch, CurveShape, ReducedCurve, VivCorrelation, VivSection};
