//! Vortex-shedding and signature-turbulence data of a cross-section (thesis §3.1, Table 3,
//! Eq. 76-78, 85-87, 93, 117-118): RMS exciting coefficients and normalised signature spectra
//! as functions of the reduced velocity U/(h n), bandwidth parameters and the spanwise
//! correlation model.

use crate::aero::Table1d;

/// A dimensionless quantity as a function of the reduced velocity U_r = U/(h n), zero outside
/// its ranges.
#[derive(Clone, Debug, PartialEq)]
pub struct ReducedCurve {
    pub shape: CurveShape,
    /// Closed intervals [U_r,lo, U_r,hi] where the curve applies; empty = everywhere.
    pub ranges: Vec<[f64; 2]>,
}

/// The form of a [`ReducedCurve`].
#[derive(Clone, Debug, PartialEq)]
pub enum CurveShape {
    /// Σ c_k U_r^k, coefficients in ascending powers (Eq. 117).
    Polynomial(Vec<f64>),
    /// (c/U_r)² (Eq. 118).
    InverseSquare(f64),
    /// Linear interpolation in a table (zero outside it).
    Table(Table1d),
}

impl ReducedCurve {
    /// The value at reduced velocity `ur`; zero outside the ranges (thesis after Eq. 117), and
    /// never negative (a polynomial fit that dips below zero near its range ends is read as 0).
    pub fn at(&self, ur: f64) -> f64 {
        let inside = self.ranges.is_empty() || self.ranges.iter().any(|r| ur >= r[0] && ur <= r[1]);
        if !inside || !ur.is_finite() {
            return 0.0;
        }
        let v = match &self.shape {
            CurveShape::Polynomial(c) => c.iter().rev().fold(0.0, |acc, ck| acc * ur + ck),
            CurveShape::InverseSquare(c) => {
                if ur > 0.0 {
                    (c / ur).powi(2)
                } else {
                    0.0
                }
            }
            CurveShape::Table(t) => {
                if t.contains(ur) {
                    t.at(0, ur)
                } else {
                    0.0
                }
            }
        };
        v.max(0.0)
    }

    /// Zero everywhere.
    pub fn zero() -> Self {
        ReducedCurve {
            shape: CurveShape::Polynomial(vec![]),
            ranges: vec![],
        }
    }
}

/// Spanwise correlation of the vortex-induced loads (Eq. 85-87).
#[derive(Clone, Debug, PartialEq)]
pub enum VivCorrelation {
    /// Ehsan & Bosch, amplitude dependent: R = exp(−ã1/(ã2 + σ_ηm/h) √(|Δs|/h)) for heave,
    /// exp(−ã3/(ã4 + σ_θm B/(2h)) √(|Δs|/h)) for torsion, ã = a/√2 (Eq. 86-87); `a` = a1..a4.
    EhsanBosch { a: [f64; 4] },
    /// exp(−c |Δs|/h), amplitude independent.
    Exponential { c: f64 },
    /// R = 1 (a rigid section model; the upper bound).
    Full,
}

impl VivCorrelation {
    /// Ehsan & Bosch's constants for an H-shaped section (thesis after Eq. 85).
    pub const EHSAN_BOSCH: [f64; 4] = [0.01578, 0.02694, 0.01102, 0.02116];

    /// The decay c̃ of DOF `dof` (0 heave, 1 torsion) at the mean local amplitude `sigma_m`
    /// (m for heave, rad for torsion) of Eq. 86-87, ã = a/√2: R = exp(−c̃ √(|Δs|/h)) for Ehsan &
    /// Bosch; c of R = exp(−c|Δs|/h) for the exponential model; 0 for full correlation.
    pub fn decay(&self, dof: usize, sigma_m: f64, h_m: f64, b_m: f64) -> f64 {
        match self {
            VivCorrelation::EhsanBosch { a } => {
                let r = std::f64::consts::SQRT_2;
                if dof == 0 {
                    a[0] / r / (a[1] / r + sigma_m / h_m)
                } else {
                    a[2] / r / (a[3] / r + sigma_m * b_m / (2.0 * h_m))
                }
            }
            VivCorrelation::Exponential { c } => *c,
            VivCorrelation::Full => 0.0,
        }
    }

    /// Normalised covariances (R_η, R_θ) at separation `ds_m` for the mean local standard
    /// deviations σ_ηm (m) and σ_θm (rad) of the two points (Eq. 86-87), section height `h_m`
    /// and width `b_m`.
    pub fn at(
        &self,
        ds_m: f64,
        sigma_eta_m: f64,
        sigma_theta_rad: f64,
        h_m: f64,
        b_m: f64,
    ) -> (f64, f64) {
        let x = match self {
            VivCorrelation::EhsanBosch { .. } => (ds_m.abs() / h_m).sqrt(),
            _ => ds_m.abs() / h_m,
        };
        let r = |dof: usize, s: f64| (-self.decay(dof, s, h_m, b_m) * x).exp();
        (r(0, sigma_eta_m), r(1, sigma_theta_rad))
    }
}

/// Vortex-shedding and signature-turbulence data of a section (thesis Table 3 rows "Vortex and
/// signature turbulence induced vibration"). Pairs are (heave η, torsion θ).
#[derive(Clone, Debug, PartialEq)]
pub struct VivSection {
    /// Reference height h in m (the reduced velocity is U/(h n)).
    pub height_m: f64,
    /// RMS exciting coefficients C̃_η, C̃_θ (Eq. 68, 117).
    pub c_rms: [ReducedCurve; 2],
    /// Smooth-flow bandwidths δ_0 (Eq. 77).
    pub delta0: [f64; 2],
    /// Turbulence constants k_u (Eq. 76).
    pub k_u: [f64; 2],
    /// Critical standard deviations: σ_η/h (dimensionless) and σ_θ in rad (Eq. 78; SPEC-NOTES §5).
    pub sigma_cr: [f64; 2],
    /// Minimum bandwidths δ_Min (Eq. 78); not in Table 3, default 0 (the harmonic response at
    /// σ = σ_Cr, the thesis's reading of the Kärkinen record as "almost harmonic").
    pub delta_min: [f64; 2],
    /// Exponents γ (Eq. 78; 2 in the thesis).
    pub gamma: [f64; 2],
    /// Whether the approach-flow turbulence widens the band (Eq. 76); off = smooth-flow estimate.
    pub turbulence_reduction: bool,
    pub correlation: VivCorrelation,
    /// Normalised signature-turbulence spectra S̃_VS, S̃_MS (Eq. 93, 118).
    pub signature: [ReducedCurve; 2],
    /// Spanwise coherence decay c_s of the signature turbulence (exponential, Eq. 44).
    pub c_s: f64,
    /// Which solution of the fixed point to report where the amplitude law allows two.
    pub branch: Branch,
}

/// The reported solution of the vortex-induced fixed point when there are two stable ones.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Branch {
    /// The largest stable solution: the locked-in response the wind tunnel records (δ near
    /// δ_Min, peak factor near √2); conservative.
    Upper,
    /// The solution the damped iteration reaches from rest.
    FromRest,
}

impl VivSection {
    /// The Kärkinen Bridge data of Table 3 and Eq. 117-118 (heave and torsion), with δ_Min = 0.
    pub fn karkinen(height_m: f64) -> Self {
        VivSection {
            height_m,
            c_rms: [
                ReducedCurve {
                    shape: CurveShape::Polynomial(vec![18.704, -8.3335, 1.2044, -0.0562]),
                    ranges: vec![[6.8, 9.5]],
                },
                ReducedCurve {
                    shape: CurveShape::Polynomial(vec![-27.961, 6.9356, -0.5289, 0.0117]),
                    ranges: vec![[8.6, 10.7]],
                },
            ],
            delta0: [0.08, 0.08],
            k_u: [1.665, 1.665],
            sigma_cr: [0.05, 0.006],
            delta_min: [0.0, 0.0],
            gamma: [2.0, 2.0],
            turbulence_reduction: true,
            correlation: VivCorrelation::EhsanBosch {
                a: VivCorrelation::EHSAN_BOSCH,
            },
            signature: [
                ReducedCurve {
                    shape: CurveShape::InverseSquare(0.5638),
                    ranges: vec![[0.0, 6.8], [9.5, 19.0]],
                },
                ReducedCurve {
                    shape: CurveShape::InverseSquare(0.5579),
                    ranges: vec![[0.0, 8.6], [10.7, 12.0]],
                },
            ],
            c_s: 4.0,
            branch: Branch::Upper,
        }
    }
}
