//! The instrumental-variable identifier of thesis §4.1.3 (SPEC-NOTES §6): from the two
//! acceleration channels of a trigger-release record to the eight flutter derivatives
//! H1*-H4*, A1*-A4*.
//!
//! - [`filter`]: the ideal FFT band-pass;
//! - [`arma`]: the ARMA model of the accelerations (Eq. 104-107), ordinary least squares
//!   (Eq. 111) and the instrumental-variable iterations (Eq. 115);
//! - [`logm`]: the matrix logarithm of Eq. 110 by eigendecomposition;
//! - [`extract`]: the whole chain with the initial-condition iteration (Eq. 116), the time-origin
//!   shift and Eq. 100.

pub mod arma;
pub mod extract;
pub mod filter;
pub mod logm;
pub mod output_error;

pub use extract::{identify, IdentError, IdentOptions, Identified, Method};

/// The accuracy measure: per derivative ([`crate::rig::truth::NAMES`] order), the range of
/// the true values over `pairs` (truth, identified) and the largest |identified − true|.
pub fn range_errors(pairs: &[([f64; 8], [f64; 8])]) -> [(f64, f64); 8] {
    std::array::from_fn(|k| {
        let (lo, hi) = pairs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.0[k]), hi.max(p.0[k]))
            });
        let err = pairs
            .iter()
            .map(|p| (p.1[k] - p.0[k]).abs())
            .fold(0.0, f64::max);
        (hi - lo, err)
    })
}
