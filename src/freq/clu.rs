//! A small dense complex LU factorisation with partial pivoting, in place and allocation-free,
//! for the per-frequency solves with the impedance matrix B̃ (Eq. 53, 58). nalgebra's LU does
//! the same but allocates per call and solves one right-hand side at a time.

use nalgebra::DMatrix;
use num_complex::Complex64;

/// PA = LU of an n × n matrix, stored in place (unit lower L below the diagonal).
pub struct ComplexLu {
    lu: DMatrix<Complex64>,
    perm: Vec<usize>,
    singular: bool,
}

impl ComplexLu {
    /// Workspace for n × n matrices.
    pub fn new(n: usize) -> Self {
        ComplexLu {
            lu: DMatrix::zeros(n, n),
            perm: (0..n).collect(),
            singular: false,
        }
    }

    /// The matrix [`ComplexLu::factor_stored`] factors: write it here first (no copy).
    pub fn matrix_mut(&mut self) -> &mut DMatrix<Complex64> {
        &mut self.lu
    }

    /// Factors the matrix written into [`ComplexLu::matrix_mut`], in place. Returns false if a
    /// pivot is exactly zero (singular matrix).
    pub fn factor_stored(&mut self) -> bool {
        self.factor_dispatch(None)
    }

    /// Factors `a` (copied). Returns false if a pivot is exactly zero (singular matrix).
    pub fn factor(&mut self, a: &DMatrix<Complex64>) -> bool {
        self.factor_dispatch(Some(a))
    }

    fn factor_dispatch(&mut self, a: Option<&DMatrix<Complex64>>) -> bool {
        // The same code compiled for AVX-512 or AVX2 + FMA where the processor has them.
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx512f") {
            // SAFETY: the feature this function is compiled for was detected just above.
            return unsafe { self.factor_avx512(a) };
        }
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            // SAFETY: the features this function is compiled for were detected just above.
            return unsafe { self.factor_avx2(a) };
        }
        self.factor_portable(a)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2,fma")]
    fn factor_avx512(&mut self, a: Option<&DMatrix<Complex64>>) -> bool {
        self.factor_portable(a)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn factor_avx2(&mut self, a: Option<&DMatrix<Complex64>>) -> bool {
        self.factor_portable(a)
    }

    #[inline(always)]
    fn factor_portable(&mut self, a: Option<&DMatrix<Complex64>>) -> bool {
        if let Some(a) = a {
            self.lu.copy_from(a);
        }
        let n = self.lu.nrows();
        self.singular = false;
        let lu = self.lu.as_mut_slice(); // column-major: (i, j) at i + j·n
        for (i, p) in self.perm.iter_mut().enumerate() {
            *p = i;
        }
        for k in 0..n {
            let mut piv = k;
            let mut best = lu[k + k * n].norm_sqr();
            for i in k + 1..n {
                let v = lu[i + k * n].norm_sqr();
                if v > best {
                    best = v;
                    piv = i;
                }
            }
            if best == 0.0 || !best.is_finite() {
                self.singular = true;
                return false;
            }
            if piv != k {
                self.perm.swap(k, piv);
                for j in 0..n {
                    lu.swap(k + j * n, piv + j * n);
                }
            }
            let inv = 1.0 / lu[k + k * n];
            for i in k + 1..n {
                lu[i + k * n] *= inv;
            }
            for j in k + 1..n {
                let f = lu[k + j * n];
                if f == Complex64::new(0.0, 0.0) {
                    continue;
                }
                let (left, right) = lu.split_at_mut(j * n);
                let lcol = &left[k * n + k + 1..k * n + n];
                for (x, l) in right[k + 1..n].iter_mut().zip(lcol) {
                    *x -= l * f;
                }
            }
        }
        true
    }

    /// Solves A x = b for one right-hand side into `x` (no allocation).
    pub fn solve_vector(&self, b: &[Complex64], x: &mut [Complex64]) {
        let n = self.perm.len();
        let lu = self.lu.as_slice();
        for k in 0..n {
            x[k] = b[self.perm[k]];
        }
        for j in 0..n {
            let xj = x[j];
            if xj != Complex64::new(0.0, 0.0) {
                for i in j + 1..n {
                    x[i] -= lu[i + j * n] * xj;
                }
            }
        }
        for j in (0..n).rev() {
            x[j] /= lu[j + j * n];
            let xj = x[j];
            for i in 0..j {
                x[i] -= lu[i + j * n] * xj;
            }
        }
    }

    /// Solves Aᵀ x = b (transpose, not conjugate) for one right-hand side into `x`:
    /// Aᵀ = Uᵀ Lᵀ P, so Uᵀ z = b, Lᵀ w = z, x = Pᵀ w; `w` is scratch of n values.
    pub fn solve_transpose_vector(
        &self,
        b: &[Complex64],
        x: &mut [Complex64],
        w: &mut [Complex64],
    ) {
        let n = self.perm.len();
        let lu = self.lu.as_slice();
        w[..n].copy_from_slice(&b[..n]);
        for j in 0..n {
            // Row j of Uᵀ is column j of U.
            let mut s = w[j];
            for i in 0..j {
                s -= lu[i + j * n] * w[i];
            }
            w[j] = s / lu[j + j * n];
        }
        for j in (0..n).rev() {
            let mut s = w[j];
            for i in j + 1..n {
                s -= lu[i + j * n] * w[i];
            }
            w[j] = s;
        }
        for k in 0..n {
            x[self.perm[k]] = w[k];
        }
    }

    /// Solves A X = B in place (B is n × r, column-major, overwritten by X).
    pub fn solve_in_place(&self, b: &mut DMatrix<Complex64>, work: &mut SolveWork) {
        let src = b.clone_owned();
        self.solve_into(|p, j| src[(p, j)], b, work);
    }

    /// Solves A X = B for the right-hand side given entry by entry, `rhs(i, j)` = B_ij, into
    /// `out` (n × r). The substitutions run row by row over all right-hand sides at once in
    /// split real and imaginary arrays, so the inner loops vectorise. Infinite where A is
    /// singular.
    pub fn solve_into(
        &self,
        rhs: impl Fn(usize, usize) -> Complex64,
        out: &mut DMatrix<Complex64>,
        work: &mut SolveWork,
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx512f") {
            // SAFETY: the feature this function is compiled for was detected just above.
            unsafe { self.solve_avx512(rhs, out, work) };
            return;
        }
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            // SAFETY: the features this function is compiled for were detected just above.
            unsafe { self.solve_avx2(rhs, out, work) };
            return;
        }
        self.solve_portable::<false>(rhs, out, work)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2,fma")]
    fn solve_avx512(
        &self,
        rhs: impl Fn(usize, usize) -> Complex64,
        out: &mut DMatrix<Complex64>,
        work: &mut SolveWork,
    ) {
        self.solve_portable::<true>(rhs, out, work)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn solve_avx2(
        &self,
        rhs: impl Fn(usize, usize) -> Complex64,
        out: &mut DMatrix<Complex64>,
        work: &mut SolveWork,
    ) {
        self.solve_portable::<true>(rhs, out, work)
    }

    #[inline(always)]
    fn solve_portable<const F: bool>(
        &self,
        rhs: impl Fn(usize, usize) -> Complex64,
        out: &mut DMatrix<Complex64>,
        work: &mut SolveWork,
    ) {
        let n = self.lu.nrows();
        let cols = out.ncols();
        if self.singular {
            out.fill(Complex64::new(f64::INFINITY, 0.0));
            return;
        }
        // Rows padded to whole vector registers (the padding columns stay zero), so that the
        // substitutions have no scalar remainder.
        let r = cols.div_ceil(8) * 8;
        work.re.clear();
        work.re.resize(n * r, 0.0);
        work.im.clear();
        work.im.resize(n * r, 0.0);
        let (xr, xi) = (&mut work.re, &mut work.im);
        for i in 0..n {
            for j in 0..cols {
                let v = rhs(self.perm[i], j);
                xr[i * r + j] = v.re;
                xi[i * r + j] = v.im;
            }
        }
        let lu = &self.lu;
        // Forward: L y = P b (unit diagonal).
        for k in 0..n {
            let (top_r, low_r) = xr.split_at_mut((k + 1) * r);
            let (top_i, low_i) = xi.split_at_mut((k + 1) * r);
            let (kr, ki) = (&top_r[k * r..], &top_i[k * r..]);
            for (i, (rr, ri)) in low_r
                .chunks_exact_mut(r)
                .zip(low_i.chunks_exact_mut(r))
                .enumerate()
            {
                let l = lu[(k + 1 + i, k)];
                axpy_neg::<F>(l, kr, ki, rr, ri);
            }
        }
        // Back: U x = y.
        for k in (0..n).rev() {
            let inv = 1.0 / lu[(k, k)];
            let (top_r, low_r) = xr.split_at_mut(k * r);
            let (top_i, low_i) = xi.split_at_mut(k * r);
            let (kr, ki) = (&mut low_r[..r], &mut low_i[..r]);
            for (a, b) in kr.iter_mut().zip(ki.iter_mut()) {
                let (x, y) = (*a, *b);
                *a = x * inv.re - y * inv.im;
                *b = x * inv.im + y * inv.re;
            }
            for (i, (rr, ri)) in top_r
                .chunks_exact_mut(r)
                .zip(top_i.chunks_exact_mut(r))
                .enumerate()
            {
                axpy_neg::<F>(lu[(i, k)], kr, ki, rr, ri);
            }
        }
        for i in 0..n {
            for j in 0..cols {
                out[(i, j)] = Complex64::new(xr[i * r + j], xi[i * r + j]);
            }
        }
    }
}

/// Scratch for [`ComplexLu::solve_into`].
#[derive(Default)]
pub struct SolveWork {
    re: Vec<f64>,
    im: Vec<f64>,
}

/// (dr + i di) −= c (sr + i si), element-wise.
#[inline(always)]
fn axpy_neg<const F: bool>(c: Complex64, sr: &[f64], si: &[f64], dr: &mut [f64], di: &mut [f64]) {
    for (((dr, di), sr), si) in dr.iter_mut().zip(di.iter_mut()).zip(sr).zip(si) {
        if F {
            // Fused where the build has FMA: d − c s = (d + c_i s_i) − c_r s_r, and so on.
            *dr = (-c.re).mul_add(*sr, c.im.mul_add(*si, *dr));
            *di = (-c.re).mul_add(*si, (-c.im).mul_add(*sr, *di));
        } else {
            *dr -= c.re * sr - c.im * si;
            *di -= c.re * si + c.im * sr;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vector_solves_agree_with_nalgebra() {
        let n = 9;
        let a = DMatrix::from_fn(n, n, |i, j| {
            Complex64::new(
                ((i * 7 + j * 3) % 11) as f64 - 5.0,
                ((i + 2 * j) % 5) as f64 - 2.0,
            )
        });
        let b: Vec<Complex64> = (0..n).map(|i| Complex64::new(i as f64, 1.0)).collect();
        let mut lu = ComplexLu::new(n);
        assert!(lu.factor(&a));
        let bv = nalgebra::DVector::from_vec(b.clone());
        let want = a.clone().lu().solve(&bv).unwrap();
        let want_t = a.transpose().lu().solve(&bv).unwrap();
        let (mut x, mut xt) = (
            vec![Complex64::new(0.0, 0.0); n],
            vec![Complex64::new(0.0, 0.0); n],
        );
        lu.solve_vector(&b, &mut x);
        let mut w = vec![Complex64::new(0.0, 0.0); n];
        lu.solve_transpose_vector(&b, &mut xt, &mut w);
        for i in 0..n {
            assert!((x[i] - want[i]).norm() < 1e-10 * (1.0 + want[i].norm()));
            assert!((xt[i] - want_t[i]).norm() < 1e-10 * (1.0 + want_t[i].norm()));
        }
    }

    #[test]
    fn solves_like_a_textbook_lu_and_reports_singularity() {
        let n = 7;
        let a = DMatrix::from_fn(n, n, |i, j| {
            let x = ((i * 13 + j * 7) % 11) as f64 - 5.0;
            Complex64::new(x, ((i + 2 * j) % 5) as f64 - 2.0)
        });
        let xs = DMatrix::from_fn(n, 3, |i, j| {
            Complex64::new(i as f64 - j as f64, 0.5 * j as f64)
        });
        let mut b = &a * &xs;
        let mut lu = ComplexLu::new(n);
        assert!(lu.factor(&a));
        let mut work = SolveWork::default();
        lu.solve_in_place(&mut b, &mut work);
        assert!((&b - &xs).norm() < 1e-10 * xs.norm());
        let mut s = a.clone();
        for j in 0..n {
            s[(3, j)] = s[(1, j)] * 2.0;
        }
        assert!(
            !lu.factor(&s) || {
                // Round-off may leave a tiny pivot instead of an exact zero; the solve must then
                // show it rather than return a tidy number.
                let mut b = DMatrix::from_element(n, 1, Complex64::new(1.0, 0.0));
                lu.solve_in_place(&mut b, &mut work);
                b.iter().any(|v| v.norm() > 1e10 || !v.is_finite())
            }
        );
    }

    #[test]
    fn every_build_of_the_substitutions_solves_alike() {
        let n = 14; // the padded rows have a remainder (14 of 16)
        let a = DMatrix::from_fn(n, n, |i, j| {
            let x = ((i * 13 + j * 7) % 11) as f64 - 5.0 + if i == j { 20.0 } else { 0.0 };
            Complex64::new(x, ((i + 2 * j) % 5) as f64 - 2.0)
        });
        let xs = DMatrix::from_fn(n, n, |i, j| {
            Complex64::new(i as f64 - j as f64, 0.5 * j as f64)
        });
        let b = &a * &xs;
        let mut lu = ComplexLu::new(n);
        assert!(lu.factor(&a));
        let mut work = SolveWork::default();
        let mut outs = Vec::new();
        let mut out = DMatrix::zeros(n, n);
        lu.solve_portable::<false>(|i, j| b[(i, j)], &mut out, &mut work);
        outs.push(out.clone());
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                // SAFETY: the features were detected just above.
                unsafe { lu.solve_avx2(|i, j| b[(i, j)], &mut out, &mut work) };
                outs.push(out.clone());
                let mut lu2 = ComplexLu::new(n);
                // SAFETY: as above.
                assert!(unsafe { lu2.factor_avx2(Some(&a)) });
                lu2.solve_portable::<false>(|i, j| b[(i, j)], &mut out, &mut work);
                outs.push(out.clone());
            }
            if std::is_x86_feature_detected!("avx512f") {
                // SAFETY: the feature was detected just above.
                unsafe { lu.solve_avx512(|i, j| b[(i, j)], &mut out, &mut work) };
                outs.push(out.clone());
            }
        }
        // The matrix written in place and factored there.
        let mut lu3 = ComplexLu::new(n);
        lu3.matrix_mut().copy_from(&a);
        assert!(lu3.factor_stored());
        lu3.solve_portable::<false>(|i, j| b[(i, j)], &mut out, &mut work);
        outs.push(out.clone());
        for o in &outs {
            assert!((o - &xs).norm() < 1e-10 * xs.norm());
        }
    }
}
