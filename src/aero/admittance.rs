//! Aerodynamic admittance (correction) functions Θ_iu, Θ_iw of the buffeting loads (Eq. 25-26).

use super::table::Table1d;
use super::theodorsen::{horlock, sears};
use num_complex::Complex64;

/// One complex correction function Θ(K) of Eq. 25, K = Bω/U.
#[derive(Clone, Debug, PartialEq)]
pub enum Admittance {
    /// Θ = 1 (quasi-steady loads).
    Unity,
    /// Sears' function (Eq. 26), for the w-induced lift and moment of a thin aerofoil.
    Sears,
    /// Horlock's function (Eq. 26, halved as in the thesis), for the u-induced lift and moment.
    Horlock,
    /// Davenport-type real admittance |Θ|² = 2(λ − 1 + e^(−λ))/λ², λ = c n B/U = c K/(2π),
    /// with the decay constant c.
    Davenport { decay: f64 },
    /// A table of modulus |Θ| (column 0) and argument in rad (column 1) against U/(nB); linear
    /// interpolation, end values held outside.
    Table(Table1d),
}

impl Admittance {
    /// Θ at the reduced frequency K = Bω/U.
    pub fn at(&self, k_reduced: f64) -> Complex64 {
        match self {
            Admittance::Unity => Complex64::new(1.0, 0.0),
            Admittance::Sears => sears(k_reduced / 2.0),
            Admittance::Horlock => horlock(k_reduced / 2.0),
            Admittance::Davenport { decay } => {
                let lam = decay * k_reduced / (2.0 * std::f64::consts::PI);
                let chi2 = if lam < 1e-4 {
                    1.0 - lam / 3.0
                } else {
                    2.0 * (lam - 1.0 + (-lam).exp()) / (lam * lam)
                };
                Complex64::new(chi2.sqrt(), 0.0)
            }
            Admittance::Table(t) => {
                let vr = super::reduced_velocity(k_reduced);
                Complex64::from_polar(t.at(0, vr), t.at(1, vr))
            }
        }
    }
}

/// The six correction functions of Eq. 25 for one section: (H, V, M) × (u, w).
#[derive(Clone, Debug, PartialEq)]
pub struct AdmittanceSet {
    pub hu: Admittance,
    pub hw: Admittance,
    pub vu: Admittance,
    pub vw: Admittance,
    pub mu: Admittance,
    pub mw: Admittance,
}

impl AdmittanceSet {
    /// All six unity (quasi-steady buffeting, Eq. 24).
    pub fn unity() -> Self {
        AdmittanceSet {
            hu: Admittance::Unity,
            hw: Admittance::Unity,
            vu: Admittance::Unity,
            vw: Admittance::Unity,
            mu: Admittance::Unity,
            mw: Admittance::Unity,
        }
    }

    /// The thesis's choice (§5.1, Table 3): Horlock for u and Sears for w on the vertical force
    /// and the moment, unity for the horizontal force.
    pub fn sears_horlock() -> Self {
        AdmittanceSet {
            vu: Admittance::Horlock,
            vw: Admittance::Sears,
            mu: Admittance::Horlock,
            mw: Admittance::Sears,
            ..Self::unity()
        }
    }

    /// The same function for all six components.
    pub fn all(a: Admittance) -> Self {
        AdmittanceSet {
            hu: a.clone(),
            hw: a.clone(),
            vu: a.clone(),
            vw: a.clone(),
            mu: a.clone(),
            mw: a,
        }
    }

    /// Θ at K for the six components, in the order [[Hu, Hw], [Vu, Vw], [Mu, Mw]].
    pub fn at(&self, k_reduced: f64) -> [[Complex64; 2]; 3] {
        [
            [self.hu.at(k_reduced), self.hw.at(k_reduced)],
            [self.vu.at(k_reduced), self.vw.at(k_reduced)],
            [self.mu.at(k_reduced), self.mw.at(k_reduced)],
        ]
    }
}
