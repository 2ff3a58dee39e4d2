//! The two real products that project the stacked loads on the modes (Eq. 56; see
//! `LoadState::modal_spectrum`). The loads X and their coherence products Y = C X are stored
//! node-major, row a = [Re U | Im U | Re W | Im W] over M (padded) modes. With C real and
//! symmetric, S_Q = Xᵀ C X̄ has
//!
//! - Re S_Q = Xrᵀ Yr + Xiᵀ Yi: one sum over all 4N rows of M values, symmetric, so only its
//!   upper triangle is formed (`re`);
//! - Im S_Q = Xiᵀ Yr − Xrᵀ Yi = A − Aᵀ with A = Xiᵀ Yr over the 2N (u, w) rows (`a`).
//!
//! The operands are small (M ≈ 14 by 4N ≈ 800), so a general GEMM spends as long packing them
//! as multiplying. On CPUs with AVX-512 a packing-free kernel reads each row once per output
//! block: eight output rows in one register, up to 14 output columns as broadcasts, over row
//! panels that stay in the L1 cache. Elsewhere the products go to matrixmultiply
//! (`strided::gemm`), which is also the kernel's test oracle.

use super::strided::{gemm, View, ViewMut};

/// The two real parts of S_Q = Xᵀ C X̄ (Eq. 56 with Eq. 34-35). `re` (column-major M × M,
/// `re[i + M j]`): Σ over the `nodes`·4 rows of M values of
/// x_i y_j, for i ≤ j < `mr` (at least; the kernel leaves the rest of the lower triangle
/// unspecified). `a` (M × M): Σ over the `nodes`·2 rows of 2M values of x_(M+i) y_j for
/// i, j < `mr`. `mr` ≤ M are the real modes (the rest is zero padding).
pub fn hermitian_products(
    x: &[f64],
    y: &[f64],
    nodes: usize,
    m: usize,
    mr: usize,
    re: &mut [f64],
    a: &mut [f64],
) {
    assert!(mr <= m, "mr ≤ M expected");
    let len = 4 * m * nodes;
    assert!(
        x.len() >= len && y.len() >= len,
        "X, Y: {nodes} node rows of {} expected",
        4 * m
    );
    assert!(re.len() >= m * m && a.len() >= m * m, "outputs too small");
    #[cfg(target_arch = "x86_64")]
    {
        if mr > 0 && nodes > 0 && std::is_x86_feature_detected!("avx512f") {
            // SAFETY: the feature is present; the bounds were checked above and every access
            // in `product_avx512` stays inside the rows of X and Y and the output sizes.
            unsafe {
                product_avx512(x, y, 4 * nodes, m, (0, mr, 0, mr), re, m, true);
                product_avx512(x, y, 2 * nodes, 2 * m, (m, mr, 0, mr), a, m, false);
            }
            return;
        }
    }
    hermitian_products_gemm(x, y, nodes, m, re, a);
}

/// [`hermitian_products`] by matrixmultiply, both outputs in full (the portable path, and
/// the oracle of the kernel).
pub fn hermitian_products_gemm(
    x: &[f64],
    y: &[f64],
    nodes: usize,
    m: usize,
    re: &mut [f64],
    a: &mut [f64],
) {
    let (r4, r2, w) = (4 * nodes, 2 * nodes, 2 * m);
    let x_all = View::new(x, (m, r4), (1, m));
    let y_all = View::new(y, (r4, m), (m, 1));
    gemm(1.0, x_all, y_all, 0.0, ViewMut::new(re, (m, m), (1, m)));
    let x_im = View::new(&x[m..], (m, r2), (1, w));
    let y_re = View::new(y, (r2, m), (w, 1));
    gemm(1.0, x_im, y_re, 0.0, ViewMut::new(a, (m, m), (1, m)));
}

/// out[i + ld j] = Σ_r x[r s + xo + i] y[r s + yo + j] for i < ni, j < nj (s the row stride),
/// with `(xo, ni, yo, nj)`; with `upper`, only the column blocks that reach i ≤ j.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
unsafe fn product_avx512(
    x: &[f64],
    y: &[f64],
    rows: usize,
    s: usize,
    (xo, ni, yo, nj): (usize, usize, usize, usize),
    out: &mut [f64],
    ld: usize,
    upper: bool,
) {
    // Column chunks of at most 14 (14 accumulators + the row + a broadcast fit in 32 registers),
    // split evenly. The rows are taken in panels that stay in the L1 cache while every output
    // block passes over them (the accumulators are stored and reloaded between panels).
    let mut r0 = 0;
    while r0 < rows {
        let rn = (PANEL_VALUES / s).max(8).min(rows - r0);
        let (xp, yp) = (&x[r0 * s..], &y[r0 * s..]);
        let mut i0 = 0;
        while i0 < ni {
            let n = (ni - i0).min(8);
            let js = if upper { i0 } else { 0 };
            let chunks = (nj - js).div_ceil(14);
            let size = (nj - js).div_ceil(chunks);
            let mut j0 = js;
            while j0 < nj {
                let jn = size.min(nj - j0);
                let at = (xo + i0, n, yo + j0, i0, j0, r0 == 0);
                macro_rules! go {
                    ($($k:literal)*) => {
                        match jn {
                            $($k => unsafe { block::<$k>(xp, yp, rn, s, at, out, ld) },)*
                            _ => unreachable!("chunks have 1-14 columns"),
                        }
                    };
                }
                go!(1 2 3 4 5 6 7 8 9 10 11 12 13 14);
                j0 += jn;
            }
            i0 += 8;
        }
        r0 += rn;
    }
}

/// Values per operand in one row panel of [`product_avx512`]: X and Y panels of 1536 values
/// fill about 24 KiB.
#[cfg(target_arch = "x86_64")]
const PANEL_VALUES: usize = 1536;

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
unsafe fn block<const J: usize>(
    x: &[f64],
    y: &[f64],
    rows: usize,
    s: usize,
    (xo, n, yo, i0, j0, first): (usize, usize, usize, usize, usize, bool),
    out: &mut [f64],
    ld: usize,
) {
    use std::arch::x86_64::*;
    let mask: __mmask8 = if n >= 8 {
        0xff
    } else {
        ((1u16 << n) - 1) as u8
    };
    let op = out.as_mut_ptr();
    let mut acc = [_mm512_setzero_pd(); J];
    if !first {
        for (jj, a) in acc.iter_mut().enumerate() {
            // SAFETY: the same entries as the stores below.
            *a = unsafe { _mm512_maskz_loadu_pd(mask, op.add((j0 + jj) * ld + i0)) };
        }
    }
    let (xp, yp) = (x.as_ptr(), y.as_ptr());
    for r in 0..rows {
        // SAFETY: r s + xo + n ≤ rows × s and r s + yo + J ≤ rows × s (checked by the caller's
        // bounds); masked lanes are not read.
        unsafe {
            let xv = _mm512_maskz_loadu_pd(mask, xp.add(r * s + xo));
            let yr = yp.add(r * s + yo);
            for (jj, a) in acc.iter_mut().enumerate() {
                *a = _mm512_fmadd_pd(xv, _mm512_set1_pd(*yr.add(jj)), *a);
            }
        }
    }
    for (jj, a) in acc.iter().enumerate() {
        // SAFETY: (j0 + jj) ld + i0 + n ≤ the output's size.
        unsafe { _mm512_mask_storeu_pd(op.add((j0 + jj) * ld + i0), mask, *a) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data(nodes: usize, m: usize, mr: usize, seed: usize) -> Vec<f64> {
        let f = |k: usize| ((k * 7919 + 13 + seed) % 1000) as f64 / 500.0 - 1.0;
        (0..4 * m * nodes)
            .map(|k| if k % m < mr { f(k) } else { 0.0 })
            .collect()
    }

    #[test]
    fn both_paths_equal_the_naive_sums() {
        // Padded and unpadded layouts, one panel and several, mode counts across the 8-row
        // tiles and the 14-column chunks.
        for (nodes, m, mr) in [
            (200, 16, 14),
            (4, 1, 1),
            (17, 9, 9),
            (25, 17, 17),
            (6, 32, 30),
        ] {
            let (x, y) = (data(nodes, m, mr, 0), data(nodes, m, mr, 17));
            let (mut re, mut a) = (vec![0.0; m * m], vec![0.0; m * m]);
            let (mut re2, mut a2) = (vec![0.0; m * m], vec![0.0; m * m]);
            hermitian_products(&x, &y, nodes, m, mr, &mut re, &mut a);
            hermitian_products_gemm(&x, &y, nodes, m, &mut re2, &mut a2);
            for j in 0..mr {
                for i in 0..mr {
                    // Re S_Q over the 4N rows of M values; A over the 2N rows of 2M values.
                    let want_re: f64 = (0..4 * nodes).map(|r| x[r * m + i] * y[r * m + j]).sum();
                    let want_a: f64 = (0..2 * nodes)
                        .map(|r| x[r * 2 * m + m + i] * y[r * 2 * m + j])
                        .sum();
                    let tol = 1e-10 * (1.0 + want_re.abs() + want_a.abs());
                    if i <= j {
                        assert!(
                            (re[i + m * j] - want_re).abs() < tol,
                            "re {nodes} {m} {i} {j}"
                        );
                    }
                    assert!((re2[i + m * j] - want_re).abs() < tol, "gemm re {i} {j}");
                    assert!((a[i + m * j] - want_a).abs() < tol, "a {nodes} {m} {i} {j}");
                    assert!((a2[i + m * j] - want_a).abs() < tol, "gemm a {i} {j}");
                }
            }
        }
    }
}
