//! Plausibility of a measured derivative table against the member's static coefficients
//! (quasi-steady theory, Eq. 24; SPEC-NOTES §2): a sign slip in a data set (η up instead of
//! down, θ the other way) shows here on load.
//!
//! Two rules, each evaluated on the table's own rows:
//! - P1*, P3*, P5*, H5*, A5* are often tabulated in their quasi-steady form (K·X* or K²·X*
//!   constant over the table). Where a column has that form, its constant must equal the
//!   quasi-steady value −2C_D/K, C_D'/K², (C_D' − C_L)/K, 2C_L/K, −2C_M/K to 1 %.
//! - H3*, A1*, A3* must have the quasi-steady signs (−C_L', C_M', C_M') at the table's highest
//!   U/(nB), where any section tends to quasi-steady behaviour.

use super::derivatives::{DerivativeTable, QUASI_STEADY_EXPONENT};
use super::static_coeffs::StaticCoefficients;

/// Column names in table order.
pub const NAMES: [&str; 18] = [
    "P1", "P2", "P3", "P4", "P5", "P6", "H1", "H2", "H3", "H4", "H5", "H6", "A1", "A2", "A3", "A4",
    "A5", "A6",
];

/// One disagreement of a table with quasi-steady theory.
#[derive(Clone, Debug, PartialEq)]
pub struct Inconsistency {
    /// Column index (0 = P1* … 17 = A6*).
    pub column: usize,
    /// What was found and what quasi-steady theory expects.
    pub message: String,
}

/// The quasi-steady per-unit coefficient K^e·X* of each derivative (`None` for those without
/// one), from the wind-axis static coefficients (Eq. 24).
pub fn quasi_steady_constants(s: &StaticCoefficients) -> [Option<f64>; 18] {
    let g = s.global();
    let mut c = [None; 18];
    c[0] = Some(-2.0 * g.ch); // P1* = −2C_D/K
    c[2] = Some(s.dcd); // P3* = C_D'/K²
    c[4] = Some(s.dcd - s.cl); // P5* = (C_D' − C_L)/K
    c[6] = Some(-(s.dcl + s.cd)); // H1*
    c[8] = Some(-s.dcl); // H3* = −C_L'/K²
    c[10] = Some(-2.0 * g.cv); // H5* = 2C_L/K
    c[12] = Some(s.dcm); // A1* = C_M'/K
    c[14] = Some(s.dcm); // A3* = C_M'/K²
    c[16] = Some(-2.0 * g.cm); // A5* = −2C_M/K
    c
}

/// Checks `t` against the static coefficients `s`; returns every disagreement.
pub fn check_table(t: &DerivativeTable, s: &StaticCoefficients) -> Vec<Inconsistency> {
    let qs = quasi_steady_constants(s);
    let x = t.table.x();
    let mut out = Vec::new();
    // Per-unit coefficient of column `c` at row `r`.
    let unit = |c: usize, vr: f64| {
        let k = 2.0 * std::f64::consts::PI / vr;
        t.table.at(c, vr) * k.powi(QUASI_STEADY_EXPONENT[c])
    };
    for c in [0usize, 2, 4, 10, 16] {
        let Some(want) = qs[c] else { continue };
        let vals: Vec<f64> = x.iter().map(|&vr| unit(c, vr)).collect();
        let (lo, hi) = vals
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(*v), b.max(*v))
            });
        let scale = lo.abs().max(hi.abs());
        let constant = x.len() >= 3 && scale > 0.0 && hi - lo <= 1e-3 * scale;
        if !constant {
            continue; // measured, not tabulated in its quasi-steady form
        }
        let got = 0.5 * (lo + hi);
        if (got - want).abs() > 0.01 * want.abs().max(1e-3 * scale.max(1e-12)) {
            let e = QUASI_STEADY_EXPONENT[c];
            let k = if e == 2 { "K²" } else { "K" };
            out.push(Inconsistency {
                column: c,
                message: format!(
                    "{}* is tabulated in quasi-steady form with {k}·{}* = {got:.5}, but the static coefficients give {want:.5}{}",
                    NAMES[c],
                    NAMES[c],
                    if got * want < 0.0 { " (opposite sign: is η or θ in the other sense?)" } else { "" }
                ),
            });
        }
    }
    let top = x[x.len() - 1];
    for c in [8usize, 12, 14] {
        let Some(want) = qs[c] else { continue };
        let got = unit(c, top);
        if want.abs() > 1e-9 && got * want < 0.0 {
            let e = QUASI_STEADY_EXPONENT[c];
            let k = if e == 2 { "K²" } else { "K" };
            out.push(Inconsistency {
                column: c,
                message: format!(
                    "{}* at the highest U/(nB) = {top} has {k}·{}* = {got:.4}, the opposite sign of its quasi-steady value {want:.4} (is η or θ in the other sense?)",
                    NAMES[c], NAMES[c]
                ),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::derivatives::quasi_steady;
    use crate::aero::Table1d;

    fn coeffs() -> StaticCoefficients {
        StaticCoefficients {
            cd: 0.05,
            dcd: -0.15,
            cl: -0.2,
            dcl: 4.2,
            cm: 0.12,
            dcm: 1.2,
        }
    }

    /// A table written from quasi-steady theory itself (an independent path: `quasi_steady`).
    fn qs_table(flip: Option<usize>) -> DerivativeTable {
        let s = coeffs();
        let x: Vec<f64> = (1..=20).map(|i| i as f64).collect();
        let mut cols = vec![Vec::new(); 18];
        for &vr in &x {
            let d = quasi_steady(2.0 * std::f64::consts::PI / vr, &s).to_array();
            for (c, v) in d.iter().enumerate() {
                let sign = if flip == Some(c) { -1.0 } else { 1.0 };
                cols[c].push(sign * v);
            }
        }
        DerivativeTable::new(Table1d::new(x, cols).unwrap())
    }

    #[test]
    fn a_quasi_steady_table_is_consistent() {
        assert!(check_table(&qs_table(None), &coeffs()).is_empty());
    }

    #[test]
    fn every_sign_slip_is_caught_and_named() {
        for c in [0usize, 2, 4, 8, 10, 12, 14, 16] {
            let found = check_table(&qs_table(Some(c)), &coeffs());
            assert_eq!(found.len(), 1, "{}: {found:?}", NAMES[c]);
            assert_eq!(found[0].column, c);
            assert!(found[0].message.starts_with(NAMES[c]));
        }
    }
}
