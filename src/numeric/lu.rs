//! LU factorisation with partial pivoting of small dense complex matrices (the M × M modal
//! impedances and quadratic eigenproblems of the flutter search, M ≈ 2-50), in a reusable
//! buffer: no allocation per factorisation. nalgebra's generic LU allocates and was a third
//! of the flutter search's time on the 12-mode model; this is the textbook algorithm (Golub &
//! Van Loan, Alg. 3.4.1) on one row-major slice, and nalgebra's LU is its test oracle.

use num_complex::Complex64;

/// A factorised square matrix P A = L U (row-major, L unit lower, U upper, in place).
#[derive(Clone, Debug, Default)]
pub struct ComplexLu {
    n: usize,
    a: Vec<Complex64>,
    pivot: Vec<usize>,
}

impl ComplexLu {
    /// An empty factorisation for n × n matrices.
    pub fn new(n: usize) -> Self {
        ComplexLu {
            n,
            a: vec![Complex64::new(0.0, 0.0); n * n],
            pivot: vec![0; n],
        }
    }

    /// The row-major matrix to factorise: fill it, then call [`ComplexLu::factor`].
    pub fn matrix_mut(&mut self) -> &mut [Complex64] {
        &mut self.a
    }

    /// Factorises the matrix in place; false when a pivot is zero or not finite (singular to
    /// working precision).
    pub fn factor(&mut self) -> bool {
        let n = self.n;
        let a = &mut self.a;
        for k in 0..n {
            // Pivot: largest |Re| + |Im| in column k at or below the diagonal.
            let (mut p, mut best) = (k, -1.0);
            for i in k..n {
                let v = a[i * n + k].l1_norm();
                if v > best {
                    (p, best) = (i, v);
                }
            }
            if !(best > 0.0 && best.is_finite()) {
                return false;
            }
            self.pivot[k] = p;
            if p != k {
                for j in 0..n {
                    a.swap(k * n + j, p * n + j);
                }
            }
            let inv = a[k * n + k].inv();
            for i in k + 1..n {
                let l = a[i * n + k] * inv;
                a[i * n + k] = l;
                if l != Complex64::new(0.0, 0.0) {
                    let (top, bottom) = a.split_at_mut(i * n);
                    let rk = &top[k * n + k + 1..k * n + n];
                    for (x, y) in bottom[k + 1..n].iter_mut().zip(rk) {
                        *x -= l * y;
                    }
                }
            }
        }
        true
    }

    /// Solves A x = b in place (b overwritten by x) after [`ComplexLu::factor`].
    pub fn solve(&self, b: &mut [Complex64]) {
        let n = self.n;
        let a = &self.a;
        for k in 0..n {
            b.swap(k, self.pivot[k]);
        }
        for i in 1..n {
            let s: Complex64 = (0..i).map(|j| a[i * n + j] * b[j]).sum();
            b[i] -= s;
        }
        for i in (0..n).rev() {
            let s: Complex64 = (i + 1..n).map(|j| a[i * n + j] * b[j]).sum();
            b[i] = (b[i] - s) / a[i * n + i];
        }
    }

    /// Solves Aᵀ x = b in place after [`ComplexLu::factor`] (Aᵀ = Uᵀ Lᵀ P).
    pub fn solve_transpose(&self, b: &mut [Complex64]) {
        let n = self.n;
        let a = &self.a;
        for i in 0..n {
            let s: Complex64 = (0..i).map(|j| a[j * n + i] * b[j]).sum();
            b[i] = (b[i] - s) / a[i * n + i];
        }
        for i in (0..n.saturating_sub(1)).rev() {
            let s: Complex64 = (i + 1..n).map(|j| a[j * n + i] * b[j]).sum();
            b[i] -= s;
        }
        for k in (0..n).rev() {
            b.swap(k, self.pivot[k]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    fn matrix(n: usize, seed: u64) -> DMatrix<Complex64> {
        let mut x = seed | 1;
        let mut r = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x % 2001) as f64 / 1000.0 - 1.0
        };
        DMatrix::from_fn(n, n, |_, _| Complex64::new(r(), r()))
    }

    #[test]
    fn solves_agree_with_nalgebra() {
        for (n, seed) in [(1, 3), (2, 5), (7, 11), (12, 13), (40, 17)] {
            let a = matrix(n, seed);
            let b = DVector::from_fn(n, |i, _| Complex64::new(1.0 + i as f64, -0.5));
            let mut lu = ComplexLu::new(n);
            for i in 0..n {
                for j in 0..n {
                    lu.matrix_mut()[i * n + j] = a[(i, j)];
                }
            }
            assert!(lu.factor());
            let want = a.clone().lu().solve(&b).unwrap();
            let want_t = a.transpose().lu().solve(&b).unwrap();
            let mut x: Vec<Complex64> = b.iter().copied().collect();
            lu.solve(&mut x);
            let mut xt: Vec<Complex64> = b.iter().copied().collect();
            lu.solve_transpose(&mut xt);
            for i in 0..n {
                assert!((x[i] - want[i]).norm() < 1e-10 * (1.0 + want[i].norm()), "{n} {i}");
                assert!((xt[i] - want_t[i]).norm() < 1e-10 * (1.0 + want_t[i].norm()));
            }
        }
    }

    #[test]
    fn a_singular_matrix_is_refused() {
        let mut lu = ComplexLu::new(3);
        for (k, v) in lu.matrix_mut().iter_mut().enumerate() {
            *v = Complex64::new((k / 3) as f64, 0.0); // rows 0, 1, 2 all constant: rank 1
        }
        assert!(!lu.factor());
        let mut nan = ComplexLu::new(2);
        nan.matrix_mut()[0] = Complex64::new(f64::NAN, 0.0);
        assert!(!nan.factor());
    }
}
