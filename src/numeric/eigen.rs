//! Eigenvalues of a real square matrix: diagonal balancing (Parlett & Reinsch), then nalgebra's
//! real Schur decomposition with a bounded number of iterations.

use nalgebra::{DMatrix, Schur};
use num_complex::Complex64;

/// Iterations allowed per dimension before the Schur iteration is declared non-convergent.
const ITERATIONS_PER_DIM: usize = 200;

/// Balances `a` in place by a diagonal similarity with powers of two (Parlett & Reinsch, as in
/// LAPACK's xGEBAL without permutations): row and column norms of every index are made
/// comparable, which leaves the eigenvalues unchanged and makes the QR iteration converge on
/// matrices whose states have very different scales.
pub fn balance(a: &mut DMatrix<f64>) {
    let n = a.nrows();
    let radix = 2.0f64;
    for _sweep in 0..100 {
        let mut converged = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += a[(j, i)].abs();
                    r += a[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 || !c.is_finite() || !r.is_finite() {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let (mut c2, mut r2) = (c, r);
            while c2 < r2 / radix {
                c2 *= radix;
                r2 /= radix;
                f *= radix;
            }
            while c2 > r2 * radix {
                c2 /= radix;
                r2 *= radix;
                f /= radix;
            }
            if (c2 + r2) < 0.95 * s {
                converged = false;
                for j in 0..n {
                    a[(i, j)] /= f;
                    a[(j, i)] *= f;
                }
            }
        }
        if converged {
            break;
        }
    }
}

/// The eigenvalues of `a`, or `None` when `a` holds a non-finite entry or the Schur iteration
/// does not converge within a bounded number of steps (never a hang).
pub fn eigenvalues(a: &DMatrix<f64>) -> Option<Vec<Complex64>> {
    if a.nrows() != a.ncols() || a.iter().any(|x| !x.is_finite()) {
        return None;
    }
    if a.nrows() == 0 {
        return Some(vec![]);
    }
    let mut b = a.clone();
    balance(&mut b);
    let n = b.nrows();
    // The QR iteration can cycle without converging on some matrices; a reflection
    // similarity H B H (H = I − 2vvᵀ, v fixed pseudo-random) changes the Hessenberg form it
    // starts from, not the eigenvalues, and breaks the cycle.
    // Deflation tolerance relative to the (internally normalised) matrix: a little above
    // machine precision, as LAPACK's, so that round-off cannot hold a converged block back.
    for (attempt, eps) in [
        (0u64, 1e-14),
        (0, 1e-12),
        (1, 1e-12),
        (2, 1e-11),
        (3, 1e-10),
    ] {
        let m = if attempt == 0 {
            b.clone()
        } else {
            reflect(&b, attempt)
        };
        if let Some(schur) = Schur::try_new(m, eps, ITERATIONS_PER_DIM * n) {
            let out: Vec<Complex64> = schur.complex_eigenvalues().iter().copied().collect();
            if out.iter().all(|l| l.is_finite()) {
                return Some(out);
            }
        }
    }
    None
}

/// H B H with the Householder reflection H = I − 2vvᵀ/(vᵀv) of a fixed pseudo-random v (a
/// similarity: H = H⁻¹).
fn reflect(b: &DMatrix<f64>, seed: u64) -> DMatrix<f64> {
    let n = b.nrows();
    let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let v = nalgebra::DVector::from_fn(n, |_, _| {
        // xorshift64*: deterministic, no state kept.
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        (x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    });
    let v = &v / v.norm();
    // H B H = B − 2v(vᵀB) − 2(Bv)vᵀ + 4(vᵀBv) vvᵀ
    let vt_b = v.transpose() * b;
    let b_v = b * &v;
    let s = (v.transpose() * &b_v)[0];
    b - (&v * &vt_b) * 2.0 - (&b_v * v.transpose()) * 2.0 + (&v * v.transpose()) * (4.0 * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalues_of_a_badly_scaled_companion_matrix() {
        // (λ + 1)(λ + 1e-4)(λ² + 2·0.01·λ + 1) as a companion matrix, then scaled by a diagonal
        // similarity of eight decades: the eigenvalues must not move.
        let roots = [
            Complex64::new(-1.0, 0.0),
            Complex64::new(-1e-4, 0.0),
            Complex64::new(-0.01, (1.0f64 - 1e-4).sqrt()),
            Complex64::new(-0.01, -(1.0f64 - 1e-4).sqrt()),
        ];
        // Polynomial coefficients from the roots.
        let mut p = vec![Complex64::new(1.0, 0.0)];
        for r in roots {
            let mut q = vec![Complex64::new(0.0, 0.0); p.len() + 1];
            for (i, c) in p.iter().enumerate() {
                q[i] += c;
                q[i + 1] -= c * r;
            }
            p = q;
        }
        let n = 4;
        let mut a = DMatrix::zeros(n, n);
        for i in 0..n {
            a[(0, i)] = -p[i + 1].re;
        }
        for i in 1..n {
            a[(i, i - 1)] = 1.0;
        }
        let d = [1.0, 1e4, 1e-4, 1e8];
        let scaled = DMatrix::from_fn(n, n, |i, j| a[(i, j)] * d[i] / d[j]);
        let mut ev = eigenvalues(&scaled).unwrap();
        for r in roots {
            let (k, best) = ev
                .iter()
                .enumerate()
                .map(|(k, l)| (k, (l - r).norm()))
                .min_by(|x, y| x.1.total_cmp(&y.1))
                .unwrap();
            assert!(best < 1e-8 * r.norm().max(1e-4), "{r}: {ev:?}");
            ev.remove(k);
        }
    }

    #[test]
    fn non_finite_input_gives_none() {
        let mut a = DMatrix::identity(3, 3);
        a[(1, 2)] = f64::NAN;
        assert!(eigenvalues(&a).is_none());
    }
}
