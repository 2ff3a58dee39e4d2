//! Products with the exponential coherence kernel along a line, with the load-lumping
//! correction of app. A, in O(N) per column: the matrix exp(−a|s_a − s_b|) is semiseparable
//! (SPEC-NOTES §9; thesis Eq. 43-44).

/// `out = C v` for the load-lumping-corrected exponential kernel along a line (app. A):
/// C_ab = e^(−a|s_a − s_b|) J_AB (Eq. A5) off the diagonal, C_aa = J_aa (Eq. A4), for
/// positions `s` (ascending, m), interference lengths `l` (m) whose centred intervals do not
/// overlap, decay `a` (1/m); `v` and `out` are N × cols row-major; `scratch` has length ≥ 3N.
/// O(N) per column: with D = diag(sinh(al/2)/(al/2)) the off-diagonal part is D E D, computed by forward and backward recursions on the scaled partial sums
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
    let (alpha, rest) = scratch.split_at_mut(s.len());
    let (beta, jd) = rest.split_at_mut(s.len());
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
    // Coefficients, reusing the previous node's where its geometry is the same (a uniform mesh
    // needs only a handful of transcendental evaluations).
    let mut prev: Option<(f64, f64, f64, f64, f64)> = None; // (l_{k-1}, l_k, Δ, α, ld_k)
    let mut ld_prev = 0.0;
    let mut last_l = f64::NAN;
    let (mut last_ld, mut last_beta, mut last_j) = (0.0, 0.0, 0.0);
    for k in 0..n {
        if l[k] != last_l {
            last_l = l[k];
            last_ld = ln_d(0.5 * a * l[k]);
            last_beta = (-2.0 * last_ld).exp();
            last_j = crate::structure::lumping::j_self(a, l[k]);
        }
        beta[k] = last_beta;
        jd[k] = last_j;
        alpha[k] = if k == 0 {
            0.0
        } else {
            let d = s[k] - s[k - 1];
            match prev {
                Some((lp, lk, dp, al, _))
                    if lp == l[k - 1] && lk == l[k] && (dp - d).abs() <= 1e-13 * d.abs() =>
                {
                    al
                }
                _ => {
                    let al = (-a * d + last_ld + ld_prev).exp();
                    prev = Some((l[k - 1], l[k], d, al, last_ld));
                    al
                }
            }
        };
        ld_prev = last_ld;
    }
    // Row-major: the recursions run along k with the columns side by side (independent
    // chains, vectorised over the columns).
    let mut lt = vec![0.0; cols];
    for k in 0..n {
        let row = &v[k * cols..(k + 1) * cols];
        if k > 0 {
            let prev = &v[(k - 1) * cols..k * cols];
            for c in 0..cols {
                lt[c] = alpha[k] * (beta[k - 1] * lt[c] + prev[c]);
            }
        }
        let o = &mut out[k * cols..(k + 1) * cols];
        for c in 0..cols {
            o[c] = lt[c] + jd[k] * row[c];
        }
    }
    lt.iter_mut().for_each(|x| *x = 0.0);
    for k in (0..n.saturating_sub(1)).rev() {
        let next = &v[(k + 1) * cols..(k + 2) * cols];
        for c in 0..cols {
            lt[c] = alpha[k + 1] * (beta[k + 1] * lt[c] + next[c]);
        }
        let o = &mut out[k * cols..(k + 1) * cols];
        for c in 0..cols {
            o[c] += lt[c];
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
            let (mut out, mut sc) = ([0.0; 6], [0.0; 18]);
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
