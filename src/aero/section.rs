//! Everything aerodynamic about one member's cross-section.

use super::admittance::AdmittanceSet;
use super::derivatives::DerivativeSource;
use super::static_coeffs::StaticCoefficients;

/// A member's section aerodynamics: reference width, static coefficients (referred to the
/// width), flutter derivatives and admittances.
#[derive(Clone, Debug, PartialEq)]
pub struct SectionAero {
    /// Reference width B in m (deck width; pylon or cable diameter).
    pub width_m: f64,
    pub coefficients: StaticCoefficients,
    pub derivatives: DerivativeSource,
    pub admittance: AdmittanceSet,
}
