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

pub use extract::{identify, IdentError, IdentOptions, Identified, Method};
