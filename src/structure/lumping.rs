//! Correction for the load-lumping error due to imperfect spanwise correlation (appendix A).

/// How the distributed buffeting loads are lumped to the nodes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LoadLumping {
    /// Appendix A: the node's load integrates the wind over its loaded length with the
    /// coherence, J_ii (Eq. A4) on the diagonal and J_AB (Eq. A5) between nodes (the thesis).
    #[default]
    AppA,
    /// Plain nodal lumping: the wind at the node, fully coherent over the node's loaded length
    /// (J = 1). Mesh-dependent where elements are long against the coherence length; for
    /// comparison with codes that lump this way.
    Nodal,
}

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

/// The corrected correlation of two nodes' lumped loads, R·J_AB, for the exponential
/// correlation e^(−c|Δs|): the double integral of app. A over the two nodes' loaded intervals,
/// of lengths `la_m`, `lb_m`, that lie `gap_m` apart, divided by l_A l_B:
/// e^(−c g) (1 − e^(−c l_A))(1 − e^(−c l_B))/(c² l_A l_B). It never overflows. With intervals
/// centred on nodes Δs apart (g = Δs − (l_A + l_B)/2 ≥ 0) it equals e^(−cΔs) J_AB of Eq. A5
/// exactly; the load states pass the gap between the nodes' tributary intervals
/// ([`tributary_halves`], [`tributary_gap`]), which is what the mesh's loaded lengths cover.
pub fn corrected_pair_correlation(c_per_m: f64, la_m: f64, lb_m: f64, gap_m: f64) -> f64 {
    (-c_per_m * gap_m.max(0.0)).exp()
        * one_minus_exp_over(c_per_m * la_m)
        * one_minus_exp_over(c_per_m * lb_m)
}

/// Each node's loaded length split into the parts (h⁻, h⁺) toward the previous and the next
/// node of its member (in member order), m: in proportion to the half-segments on either side,
/// so that midpoint-to-midpoint lengths give exactly the tributary intervals — an end node's
/// whole length lies inside the member, on the side of its neighbour. A node without
/// neighbours keeps its length centred. `seg_m[k]` is the length between nodes k and k + 1
/// (as the interference lengths measure it: normal to the wind).
pub fn tributary_halves(seg_m: &[f64], l_m: &[f64]) -> Vec<[f64; 2]> {
    let n = l_m.len();
    (0..n)
        .map(|k| {
            let dm = if k > 0 { 0.5 * seg_m[k - 1] } else { 0.0 };
            let dp = if k + 1 < n { 0.5 * seg_m[k] } else { 0.0 };
            if dm + dp > 0.0 {
                [l_m[k] * dm / (dm + dp), l_m[k] * dp / (dm + dp)]
            } else {
                [0.5 * l_m[k], 0.5 * l_m[k]]
            }
        })
        .collect()
}

/// The gap between the loaded intervals of two nodes of one member `ds_m` apart, each reaching
/// `toward_a_m` and `toward_b_m` toward the other (their h⁺ or h⁻ of [`tributary_halves`]),
/// m; never negative (intervals that overlap on a non-uniform mesh are taken as abutting).
pub fn tributary_gap(ds_m: f64, toward_a_m: f64, toward_b_m: f64) -> f64 {
    (ds_m - toward_a_m - toward_b_m).max(0.0)
}

/// (1 − e^(−x))/x, exact near zero.
fn one_minus_exp_over(x: f64) -> f64 {
    if x.abs() < 1e-8 {
        1.0 - 0.5 * x
    } else {
        -(-x).exp_m1() / x
    }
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

    /// A member's lumped loads with the tributary gaps carry exactly the variance of the
    /// distributed load of a rigid mode: Σ_ab l_a l_b R_ab = L² J(c, L) (Eq. A4 over the whole
    /// member), on the 2-node section, a uniform and a graded mesh.
    #[test]
    fn tributary_lumping_integrates_a_rigid_mode_exactly() {
        for s in [
            vec![0.0, 1.0],
            vec![0.0, 10.0, 20.0, 30.0, 40.0],
            vec![0.0, 3.0, 10.0, 12.0, 30.0, 31.0],
        ] {
            let n = s.len();
            let seg: Vec<f64> = s.windows(2).map(|w| w[1] - w[0]).collect();
            let mut l = vec![0.0; n];
            for (k, d) in seg.iter().enumerate() {
                l[k] += 0.5 * d;
                l[k + 1] += 0.5 * d;
            }
            let h = tributary_halves(&seg, &l);
            let length = s[n - 1] - s[0];
            for c in [0.01, 0.3, 2.0, 40.0] {
                let mut sum = 0.0;
                for a in 0..n {
                    sum += l[a] * l[a] * j_self(c, l[a]);
                    for b in a + 1..n {
                        let gap = tributary_gap(s[b] - s[a], h[a][1], h[b][0]);
                        sum += 2.0 * l[a] * l[b] * corrected_pair_correlation(c, l[a], l[b], gap);
                    }
                }
                let want = length * length * j_self(c, length);
                assert!(
                    (sum / want - 1.0).abs() < 1e-12,
                    "{s:?}, c = {c}: {sum} vs {want}"
                );
            }
            for k in 0..n {
                assert!((h[k][0] + h[k][1] - l[k]).abs() < 1e-15);
            }
        }
        // A lone node keeps its length centred.
        assert_eq!(tributary_halves(&[], &[4.0]), vec![[2.0, 2.0]]);
    }

    #[test]
    fn corrected_pair_correlation_is_r_times_j_ab_and_stays_finite() {
        for (c, la, lb, ds) in [
            (0.05f64, 14.0, 10.0, 12.0f64),
            (0.3, 5.0, 5.0, 5.0),
            (0.1, 8.0, 2.0, 40.0),
        ] {
            let want = (-c * ds).exp() * j_pair(c, la, lb);
            let gap = ds - 0.5 * (la + lb);
            assert!((corrected_pair_correlation(c, la, lb, gap) / want - 1.0).abs() < 1e-12);
        }
        // Incoherent neighbours: J_AB alone overflows, the product is 1/(c² l_A l_B).
        let (c, l) = (200.0, 24.0);
        let v = corrected_pair_correlation(c, l, l, 0.0);
        assert!(v.is_finite() && (v * c * c * l * l - 1.0).abs() < 1e-9);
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

/// One loaded node of one member: where the loads of Eq. 25 are lumped, with the interval
/// they are lumped from (the geometry every representation of the coherence and the App. A
/// correction share).
#[derive(Clone, Debug)]
pub struct LoadNode {
    pub member: usize,
    /// Index into the model's nodes.
    pub node: usize,
    /// Interference length l in m.
    pub l: f64,
    /// Position of the node in its member's node list.
    pub pos: usize,
    /// The parts (h⁻, h⁺) of `l` toward the previous and the next node of the member, m
    /// ([`tributary_halves`]).
    pub half: [f64; 2],
}

impl LoadNode {
    /// How far this node's loaded interval reaches toward `other` (a node of the same member), m.
    pub fn toward(&self, other: &LoadNode) -> f64 {
        if other.pos > self.pos {
            self.half[1]
        } else {
            self.half[0]
        }
    }
}
