//! Products with the exponential coherence kernel E_ab = exp(−a |s_a − s_b|) along a line in
//! O(N) per column (the matrix is semiseparable: SPEC-NOTES §9; thesis Eq. 43-44).

/// Computes `out = E v` for positions `s` sorted ascending (m), decay `a` (1/m), for each of the
/// `cols` columns of the column-major `v` (N × cols). `r` is a scratch of length N for the
/// per-segment factors.
pub fn exp_kernel_apply(s: &[f64], a: f64, v: &[f64], out: &mut [f64], cols: usize, r: &mut [f64]) {
    let n = s.len();
    for k in 1..n {
        r[k] = (-a * (s[k] - s[k - 1])).exp();
    }
    for c in 0..cols {
        let vc = &v[c * n..(c + 1) * n];
        let oc = &mut out[c * n..(c + 1) * n];
        // forward: f_k = v_k + r_k f_{k-1}
        let mut f = 0.0;
        for k in 0..n {
            f = vc[k] + if k > 0 { r[k] * f } else { 0.0 };
            oc[k] = f;
        }
        // backward: b_k = v_k + r_{k+1} b_{k+1}; (E v)_k = f_k + b_k − v_k
        let mut b = 0.0;
        for k in (0..n).rev() {
            b = vc[k] + if k + 1 < n { r[k + 1] * b } else { 0.0 };
            oc[k] += b - vc[k];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_dense_kernel() {
        let s = [0.0, 3.0, 7.5, 8.0, 20.0];
        let a = 0.13;
        let v = [1.0, -2.0, 0.5, 3.0, 1.5, 0.1, 0.2, 0.3, 0.4, 0.5];
        let mut out = [0.0; 10];
        let mut r = [0.0; 5];
        exp_kernel_apply(&s, a, &v, &mut out, 2, &mut r);
        for c in 0..2 {
            for i in 0..5 {
                let want: f64 = (0..5).map(|j| (-a * (s[i] - s[j]).abs()).exp() * v[c * 5 + j]).sum();
                assert!((out[c * 5 + i] - want).abs() < 1e-13);
            }
        }
    }
}
