//! Correction for the load-lumping error due to imperfect spanwise correlation (appendix A).

/// J_ii = 2/(c l)² (c l − 1 + e^(−c l)) (Eq. A4): the reduction of a node's own load spectrum
/// for the exponential correlation e^(−c|Δs|) over its interference length `l_m`; `c` in 1/m.
pub fn j_self(c_per_m: f64, l_m: f64) -> f64 {
    let x = c_per_m * l_m;
    if x.abs() < 1e-4 {
        1.0 - x / 3.0 + x * x / 12.0
    } else {
        2.0 / (x * x) * (x - 1.0 + (-x).exp())
    }
}

/// J_AB = 4 sinh(c l_A/2) sinh(c l_B/2)/(c² l_A l_B) (Eq. A5 in the better conditioned form of
/// SPEC-NOTES §7): the factor on the centre-to-centre correlation e^(−c|Δs|) of two nodes whose
/// interference lengths do not overlap.
pub fn j_pair(c_per_m: f64, la_m: f64, lb_m: f64) -> f64 {
    shc(0.5 * c_per_m * la_m) * shc(0.5 * c_per_m * lb_m)
}

/// sinh(x)/x, exact near zero.
fn shc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        1.0 + x * x / 6.0
    } else {
        x.sinh() / x
    }
}

/// The equivalent exponential decay c_Eq = −ln R/|Δs| (Eq. A6) of a correlation `r` at the
/// separation `ds_m`, in 1/m. R ≥ 1 gives 0, R ≤ 0 a large decay.
pub fn equivalent_decay(r: f64, ds_m: f64) -> f64 {
    if r >= 1.0 || ds_m <= 0.0 {
        0.0
    } else {
        -(r.max(1e-300)).ln() / ds_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Midpoint-rule double integral of e^(−c|r1 − r2|) over two intervals.
    fn double_integral(c: f64, a: (f64, f64), b: (f64, f64)) -> f64 {
        let n = 2000;
        let (ha, hb) = ((a.1 - a.0) / n as f64, (b.1 - b.0) / n as f64);
        let mut s = 0.0;
        for i in 0..n {
            let r1 = a.0 + (i as f64 + 0.5) * ha;
            for j in 0..n {
                let r2 = b.0 + (j as f64 + 0.5) * hb;
                s += (-c * (r1 - r2).abs()).exp();
            }
        }
        s * ha * hb
    }

    #[test]
    fn j_self_matches_double_integration() {
        for (c, l) in [(0.05, 14.0), (0.2, 10.0), (1.0, 3.0)] {
            let want = double_integral(c, (0.0, l), (0.0, l)) / (l * l);
            assert!((j_self(c, l) - want).abs() < 1e-5, "{c} {l}");
        }
    }

    #[test]
    fn j_pair_matches_double_integration() {
        for (c, la, lb, ds) in [
            (0.05, 14.0, 10.0, 12.0),
            (0.3, 5.0, 5.0, 5.0),
            (0.1, 8.0, 2.0, 40.0),
        ] {
            let a = (-la / 2.0, la / 2.0);
            let b = (ds - lb / 2.0, ds + lb / 2.0);
            let want = double_integral(c, a, b) / (la * lb * (-c * ds).exp());
            assert!(
                (j_pair(c, la, lb) - want).abs() < 1e-5,
                "{c} {la} {lb} {ds}"
            );
        }
    }

    #[test]
    fn j_pair_equals_the_printed_eq_a5() {
        let (c, la, lb) = (0.07f64, 9.0f64, 13.0f64);
        let a5 = -((c * (lb - la) / 2.0).exp()) / (c * c * la * lb)
            * ((c * la).exp() - 1.0)
            * ((-c * lb).exp() - 1.0);
        assert!((j_pair(c, la, lb) - a5).abs() < 1e-12);
    }
}
