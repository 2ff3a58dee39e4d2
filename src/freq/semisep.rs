//! Products with the exponential coherence kernel along a line, with the load-lumping
//! correction of app. A, in O(N) per column: the matrix exp(−a|s_a − s_b|) is semiseparable
//! (SPEC-NOTES §9; thesis Eq. 43-44).

/// `out = C v` for the load-lumping-corrected exponential kernel along a line (app. A):
/// C_ab = e^(−a|s_a − s_b|) J_AB (Eq. A5) off the diagonal, C_aa = J_aa (Eq. A4), for
/// positions `s` (ascending, m), interference lengths `l` (m) whose centred intervals do not
/// overlap, decay `a` (1/m); `scratch` has length ≥ 2N. O(N) per column: with D = diag(sinh(al/2)/(al/2)) the off-diagonal
/// part is D E D, computed by forward and backward recursions on the scaled partial sums
/// L̃_k = d_k Σ_{j<k} e^(−a(s_k−s_j)) d_j v_j, whose coefficients α_k = e^(−aΔ_k) d_k d_{k−1} ≤ 1
/// and 1/d_k² ≤ 1 are formed from logarithms, so nothing overflows or cancels.
pub fn lumped_exp_apply(
    s: &[f64],
    l: &[f64],
    a: f64,
    v: &[f64],
    out: &mut [f64],
    cols: usize,
    scratch: &mut [f64],
) {
    let (alpha, beta) = scratch.split_at_mut(s.len());
    let n = s.len();
    let ln_d = |x: f64| {
        let x = x.abs();
        if x > 20.0 {
            x - (2.0 * x).ln()
        } else if x < 1e-4 {
            x * x / 6.0
        } else {
            (x.sinh() / x).ln()
        }
    };
    let ld: Vec<f64> = l.iter().map(|li| ln_d(0.5 * a * li)).collect();
    for k in 0..n {
        beta[k] = (-2.0 * ld[k]).exp();
        alpha[k] = if k > 0 {
            (-a * (s[k] - s[k - 1]) + ld[k] + ld[k - 1]).exp()
        } else {
            0.0
        };
    }
    for c in 0..cols {
        let vc = &v[c * n..(c + 1) * n];
        let oc = &mut out[c * n..(c + 1) * n];
        let mut lt = 0.0;
        for k in 0..n {
            if k > 0 {
                lt = alpha[k] * (beta[k - 1] * lt + vc[k - 1]);
            }
            oc[k] = lt + crate::structure::lumping::j_self(a, l[k]) * vc[k];
        }
        let mut rt = 0.0;
        for k in (0..n.saturating_sub(1)).rev() {
            rt = alpha[k + 1] * (beta[k + 1] * rt + vc[k + 1]);
            oc[k] += rt;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lumped_kernel_matches_the_dense_corrected_correlation() {
        use crate::structure::lumping::{corrected_pair_correlation, j_self};
        let s = [0.0, 10.0, 20.0, 35.0, 50.0, 60.0];
        let l = [5.0, 9.0, 10.0, 14.0, 10.0, 5.0]; // centred intervals that do not overlap
        let v = [1.0, -2.0, 0.5, 3.0, 1.5, -0.7];
        for a in [1e-6, 0.01, 0.3, 5.0, 80.0] {
            let (mut out, mut sc) = ([0.0; 6], [0.0; 12]);
            lumped_exp_apply(&s, &l, a, &v, &mut out, 1, &mut sc);
            for i in 0..6 {
                let want: f64 = (0..6)
                    .map(|j| {
                        v[j] * if i == j {
                            j_self(a, l[i])
                        } else {
                            corrected_pair_correlation(a, l[i], l[j], (s[i] - s[j]).abs())
                        }
                    })
                    .sum();
                assert!(
                    (out[i] - want).abs() <= 1e-12 * want.abs().max(1e-300) + 1e-300,
                    "a = {a}, i = {i}: {} vs {want}",
                    out[i]
                );
                assert!(out[i].is_finite());
            }
        }
    }
}
