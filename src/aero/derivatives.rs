//! The 18 flutter derivatives P1*-P6*, H1*-H6*, A1*-A6* (Eq. 17-20; SPEC-NOTES §2-3):
//! Theodorsen's flat plate, quasi-steady theory from static coefficients, or a table.

use super::static_coeffs::StaticCoefficients;
use super::table::Table1d;
use super::theodorsen::theodorsen;
use std::f64::consts::PI;

/// All 18 flutter derivatives at one reduced frequency, in the convention of SPEC-NOTES §1-2
/// (η down, θ nose-up). `p[0]` is P1*, …, `a[5]` is A6*.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FlutterDerivatives {
    pub p: [f64; 6],
    pub h: [f64; 6],
    pub a: [f64; 6],
}

impl FlutterDerivatives {
    /// The derivatives in the column order of the CSV tables: P1..P6, H1..H6, A1..A6.
    pub fn to_array(&self) -> [f64; 18] {
        let mut out = [0.0; 18];
        out[..6].copy_from_slice(&self.p);
        out[6..12].copy_from_slice(&self.h);
        out[12..].copy_from_slice(&self.a);
        out
    }

    /// Inverse of [`FlutterDerivatives::to_array`].
    pub fn from_array(v: &[f64; 18]) -> Self {
        let mut d = FlutterDerivatives::default();
        d.p.copy_from_slice(&v[..6]);
        d.h.copy_from_slice(&v[6..12]);
        d.a.copy_from_slice(&v[12..]);
        d
    }

    /// Aeroelastic damping and stiffness matrices per unit length, `(c, k)` with the forces
    /// (H, V, M) = c·(ξ', η', θ') + k·(ξ, η, θ) (Eq. 18-20 divided by the length l), for air
    /// density `rho`, width `b_m`, speed `u` and reduced frequency `k_reduced` = Bω/U.
    pub fn matrices(
        &self,
        rho: f64,
        b_m: f64,
        u: f64,
        k_reduced: f64,
    ) -> ([[f64; 3]; 3], [[f64; 3]; 3]) {
        let q = 0.5 * rho * u * u;
        let kk = k_reduced;
        let cf = q * b_m * kk / u;
        let kf = q * kk * kk;
        let (p, h, a) = (&self.p, &self.h, &self.a);
        let c = [
            [cf * p[0], cf * p[4], cf * b_m * p[1]],
            [cf * h[4], cf * h[0], cf * b_m * h[1]],
            [cf * b_m * a[4], cf * b_m * a[0], cf * b_m * b_m * a[1]],
        ];
        let k = [
            [kf * p[3], kf * p[5], kf * b_m * p[2]],
            [kf * h[5], kf * h[3], kf * b_m * h[2]],
            [kf * b_m * a[5], kf * b_m * a[3], kf * b_m * b_m * a[2]],
        ];
        (c, k)
    }
}

/// Which of Theodorsen's non-circulatory (apparent-mass) terms a flat plate keeps
/// (SPEC-NOTES §3). The default keeps them all, as Theodorsen's solution does.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ApparentMass {
    /// The 1 in H2* and H4* and the π/64 in A3*.
    #[default]
    Full,
    /// As `Full` without the π/64 of A3* (common in bridge codes).
    WithoutPi64,
    /// None of them (Bleich's Eq. 4).
    None,
}

/// Theodorsen flat-plate derivatives at K = Bω/U (Eq. 5; SPEC-NOTES §3).
pub fn flat_plate(k_reduced: f64, apparent: ApparentMass) -> FlutterDerivatives {
    let kk = k_reduced;
    let c = theodorsen(kk / 2.0);
    let (f, g) = (c.re, c.im);
    let one = if apparent == ApparentMass::None {
        0.0
    } else {
        1.0
    };
    let pi64 = if apparent == ApparentMass::Full {
        PI / 64.0
    } else {
        0.0
    };
    let mut d = FlutterDerivatives::default();
    d.h[0] = -2.0 * PI * f / kk;
    d.h[1] = -(PI / (2.0 * kk)) * (one + f + 4.0 * g / kk);
    d.h[2] = -(2.0 * PI / (kk * kk)) * (f - kk * g / 4.0);
    d.h[3] = (PI / 2.0) * (one + 4.0 * g / kk);
    d.a[0] = (PI / (2.0 * kk)) * f;
    d.a[1] = -(PI / (8.0 * kk)) * (1.0 - f - 4.0 * g / kk);
    d.a[2] = (PI / (2.0 * kk * kk)) * (f - kk * g / 4.0) + pi64;
    d.a[3] = -(PI / (2.0 * kk)) * g;
    d
}

/// Quasi-steady derivatives from static coefficients at K = Bω/U.
///
/// Derivation (Eq. 24 with the body's velocity in the relative wind): the air approaches the
/// section at U − ξ' horizontally and (w + η') upwards (η is positive down), at the angle of
/// attack θ + (w + η')/U. Linearising H = qB C_H, V = qB C_V, M = qB² C_M with the global-axis
/// slopes of [`StaticCoefficients::global`] and the body-rotation slopes C_D', −C_L', C_M' gives
/// the self-excited parts
/// H = qB[−2C_H ξ'/U + (C_D' − C_L) η'/U + C_D' θ],
/// V = qB[−2C_V ξ'/U − (C_L' + C_D) η'/U − C_L' θ],
/// M = qB²[−2C_M ξ'/U + C_M' η'/U + C_M' θ],
/// and matching Eq. 17 term by term:
/// P1* = −2C_H/K, P5* = (C_D' − C_L)/K, P3* = C_D'/K²;
/// H1* = −(C_L' + C_D)/K, H3* = −C_L'/K², H5* = −2C_V/K;
/// A1* = C_M'/K, A3* = C_M'/K², A5* = −2C_M/K; the rest zero (no rotation-rate terms).
/// For a flat plate (C_L' = 2π, C_M' = π/2) these are the K → 0 limits of [`flat_plate`].
pub fn quasi_steady(k_reduced: f64, s: &StaticCoefficients) -> FlutterDerivatives {
    let kk = k_reduced;
    let g = s.global();
    let mut d = FlutterDerivatives::default();
    d.p[0] = -2.0 * g.ch / kk;
    d.p[4] = (s.dcd - s.cl) / kk;
    d.p[2] = s.dcd / (kk * kk);
    d.h[0] = -(s.dcl + s.cd) / kk;
    d.h[2] = -s.dcl / (kk * kk);
    d.h[4] = -2.0 * g.cv / kk;
    d.a[0] = s.dcm / kk;
    d.a[2] = s.dcm / (kk * kk);
    d.a[4] = -2.0 * g.cm / kk;
    d
}

/// What a derivative table gives outside its tabulated range of U/(nB).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Extrapolation {
    /// Quasi-steady: the per-unit coefficients K·X* (damping group H1*, H2*, H5*, A1*, A2*,
    /// A5*, P1*, P2*, P5*) and K²·X* (stiffness group H3*, A3*, P3*) of the nearest end row are
    /// held, so those derivatives grow like U/(nB) and (U/(nB))²; H4*, H6*, A4*, A6*, P4*, P6*
    /// are held. The forces then follow quasi-steady theory (Eq. 24) at the table's end values,
    /// which is what the box-girder and suspension-bridge sources state beyond their
    /// measurements.
    #[default]
    QuasiSteady,
    /// The end values of the Scanlan-form derivatives are held (the aerodynamic damping then
    /// stops growing with the speed: kept for comparison with older runs).
    Hold,
}

impl Extrapolation {
    /// The rule named in a file: `None` (absent) is the default; an unknown name is `Err`
    /// with what is expected.
    pub fn from_name(name: Option<&str>) -> Result<Self, String> {
        match name {
            None | Some("quasi_steady") => Ok(Extrapolation::QuasiSteady),
            Some("hold") => Ok(Extrapolation::Hold),
            Some(other) => Err(format!("'{other}'; expected \"quasi_steady\" or \"hold\"")),
        }
    }
}

/// Growth exponent of each derivative (column order P1..P6, H1..H6, A1..A6) with U/(nB) under
/// quasi-steady extrapolation: 1 for the damping group, 2 for H3*, A3*, P3*, 0 for the rest.
pub const QUASI_STEADY_EXPONENT: [i32; 18] = [
    1, 1, 2, 0, 1, 0, // P1..P6
    1, 1, 2, 0, 1, 0, // H1..H6
    1, 1, 2, 0, 1, 0, // A1..A6
];

/// A measured table of all 18 derivatives against U/(nB) (columns P1..P6, H1..H6, A1..A6),
/// linear interpolation inside and the rule `extrapolate` outside.
#[derive(Clone, Debug, PartialEq)]
pub struct DerivativeTable {
    pub table: Table1d,
    pub extrapolate: Extrapolation,
}

impl DerivativeTable {
    /// A table with the default (quasi-steady) extrapolation.
    pub fn new(table: Table1d) -> Self {
        DerivativeTable {
            table,
            extrapolate: Extrapolation::QuasiSteady,
        }
    }

    /// The same table with another rule outside its range.
    pub fn with_extrapolation(mut self, extrapolate: Extrapolation) -> Self {
        self.extrapolate = extrapolate;
        self
    }

    /// Tabulated range of U/(nB), `[first, last]`.
    pub fn range(&self) -> [f64; 2] {
        let x = self.table.x();
        [x[0], x[x.len() - 1]]
    }

    /// Whether U/(nB) = `vr` lies inside the tabulated range.
    pub fn contains(&self, vr: f64) -> bool {
        self.table.contains(vr)
    }

    /// The range of U/(nB) that holds measured data: the tabulated range without the rows at
    /// either end that merely continue the end row quasi-steadily (tables that were extended
    /// by the rule of [`Extrapolation::QuasiSteady`], as the bundled ones are).
    pub fn measured_range(&self) -> [f64; 2] {
        let x = self.table.x();
        let n = x.len();
        let [lo, hi] = self.range();
        if n < 3 {
            return [lo, hi];
        }
        let follows = |r: usize, end: usize| {
            (0..18).all(|c| {
                let a = self.table.at(c, x[r]) * (x[end] / x[r]).powi(QUASI_STEADY_EXPONENT[c]);
                let b = self.table.at(c, x[end]);
                (a - b).abs() <= 1e-6 * b.abs().max(1e-9)
            })
        };
        let mut top = n - 1;
        while top > 1 && follows(top - 1, n - 1) {
            top -= 1;
        }
        let mut bottom = 0;
        while bottom + 1 < top && follows(bottom + 1, 0) {
            bottom += 1;
        }
        [x[bottom], x[top]]
    }

    /// The 18 derivatives at reduced velocity `vr` = U/(nB) (column order P1..P6, H1..H6,
    /// A1..A6).
    pub fn at_reduced_velocity(&self, vr: f64) -> [f64; 18] {
        let mut v = [0.0; 18];
        self.table.all_at(vr, &mut v);
        if self.extrapolate == Extrapolation::QuasiSteady && vr.is_finite() && vr > 0.0 {
            let [lo, hi] = self.range();
            let end = if vr > hi {
                hi
            } else if vr < lo && lo > 0.0 {
                lo
            } else {
                return v;
            };
            let r = vr / end;
            for (x, e) in v.iter_mut().zip(QUASI_STEADY_EXPONENT) {
                *x *= r.powi(e);
            }
        }
        v
    }
}

/// Where a member's flutter derivatives come from.
#[derive(Clone, Debug, PartialEq)]
pub enum DerivativeSource {
    /// No self-excited forces.
    None,
    /// Theodorsen's flat plate.
    FlatPlate(ApparentMass),
    /// Quasi-steady theory from the member's static coefficients.
    QuasiSteady(StaticCoefficients),
    /// A table of all 18 against U/(nB) (columns P1..P6, H1..H6, A1..A6), linear
    /// interpolation, quasi-steady or held outside (its [`Extrapolation`]).
    Table(DerivativeTable),
    /// A table for the deck's own derivatives with P1* replaced by its quasi-steady value
    /// −2C_H/K (thesis Table 3).
    TableWithQuasiSteadyP1 { table: DerivativeTable, ch: f64 },
    /// `base` with A2* constructed as the flat plate's A2* × (1 − V_r/V_r0), V_r = U/(nB) = 2π/K:
    /// negative (torsional damping) below V_r0 = `reduced_velocity` and positive above, the
    /// "deduced sign reversal" of thesis Table 3 for bluff H-sections whose measured
    /// derivatives are not public. A construction, not a measurement.
    A2SignReversal {
        base: Box<DerivativeSource>,
        reduced_velocity: f64,
    },
}

impl DerivativeSource {
    /// The measured table behind this source, if any (also inside an A2* sign reversal).
    pub fn table(&self) -> Option<&DerivativeTable> {
        match self {
            DerivativeSource::Table(t)
            | DerivativeSource::TableWithQuasiSteadyP1 { table: t, .. } => Some(t),
            DerivativeSource::A2SignReversal { base, .. } => base.table(),
            _ => None,
        }
    }

    /// The 18 derivatives at K = Bω/U (K > 0).
    pub fn at(&self, k_reduced: f64) -> FlutterDerivatives {
        match self {
            DerivativeSource::None => FlutterDerivatives::default(),
            DerivativeSource::FlatPlate(am) => flat_plate(k_reduced, *am),
            DerivativeSource::QuasiSteady(s) => quasi_steady(k_reduced, s),
            DerivativeSource::Table(t) => from_table(t, k_reduced),
            DerivativeSource::TableWithQuasiSteadyP1 { table, ch } => {
                let mut d = from_table(table, k_reduced);
                d.p[0] = -2.0 * ch / k_reduced;
                d
            }
            DerivativeSource::A2SignReversal {
                base,
                reduced_velocity,
            } => {
                let mut d = base.at(k_reduced);
                let vr = super::reduced_velocity(k_reduced);
                d.a[1] =
                    flat_plate(k_reduced, ApparentMass::Full).a[1] * (1.0 - vr / reduced_velocity);
                d
            }
        }
    }
}

fn from_table(t: &DerivativeTable, k_reduced: f64) -> FlutterDerivatives {
    FlutterDerivatives::from_array(&t.at_reduced_velocity(super::reduced_velocity(k_reduced)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_plate_table_of_spec_notes() {
        // SPEC-NOTES §3, to the three decimals printed.
        let rows: [(f64, [f64; 8]); 4] = [
            (
                4.0,
                [-2.222, -1.255, -1.533, 1.099, 0.556, -0.186, 0.432, 0.118],
            ),
            (
                8.0,
                [-5.019, -1.563, -6.723, 0.242, 1.255, -0.609, 1.730, 0.332],
            ),
            (
                12.0,
                [-8.225, -0.839, -16.262, -0.637, 2.056, -1.290, 4.114, 0.552],
            ),
            (
                20.0,
                [
                    -15.313, 3.095, -49.679, -2.175, 3.828, -3.274, 12.469, 0.936,
                ],
            ),
        ];
        for (vr, want) in rows {
            let d = flat_plate(2.0 * PI / vr, ApparentMass::Full);
            let got = [
                d.h[0], d.h[1], d.h[2], d.h[3], d.a[0], d.a[1], d.a[2], d.a[3],
            ];
            for (g, w) in got.iter().zip(want) {
                assert!((g - w).abs() <= 0.0006, "U/(nB) = {vr}: {g} vs {w}");
            }
        }
    }

    #[test]
    fn quasi_steady_is_the_low_frequency_limit_of_the_plate() {
        let plate = StaticCoefficients {
            dcl: 2.0 * PI,
            dcm: PI / 2.0,
            ..Default::default()
        };
        let k = 2e-4;
        let fp = flat_plate(k, ApparentMass::None);
        let qs = quasi_steady(k, &plate);
        for (a, b) in [
            (fp.h[0], qs.h[0]),
            (fp.h[2], qs.h[2]),
            (fp.a[0], qs.a[0]),
            (fp.a[2], qs.a[2]),
        ] {
            assert!((a / b - 1.0).abs() < 0.01, "{a} vs {b}");
        }
    }
}
