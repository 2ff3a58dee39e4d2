//! Section aerodynamics: Theodorsen's function, Sears and Horlock admittances, the 18 flutter
//! derivatives (flat plate, quasi-steady, tabulated) and static coefficients (thesis §1.4.3,
//! §2.2) and the section's vortex-shedding data (thesis ch. 3: the exciting coefficients,
//! bandwidths, correlation and signature spectra that `viv` evaluates).
//!
//! Reduced frequency K = Bω/U (Eq. 6); k = K/2 = bω/U; reduced velocity U/(nB) = 2π/K.

pub mod admittance;
pub mod consistency;
pub mod derivatives;
pub mod section;
pub mod static_coeffs;
pub mod table;
pub mod theodorsen;
pub mod vortex;

pub use admittance::{Admittance, AdmittanceSet};
pub use derivatives::{
    ApparentMass, DerivativeSource, DerivativeTable, Extrapolation, FlutterDerivatives,
};
pub use section::SectionAero;
pub use static_coeffs::{GlobalCoefficients, StaticCoefficients};
pub use table::Table1d;
pub use theodorsen::{horlock, sears, theodorsen};

/// Reduced velocity U/(nB) from the reduced frequency K = Bω/U.
pub fn reduced_velocity(k_reduced: f64) -> f64 {
    2.0 * std::f64::consts::PI / k_reduced
}
