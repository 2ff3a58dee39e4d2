//! The two real products that project the stacked loads on the modes (Eq. 56; see
//! `LoadState::modal_spectrum`): P = [Xr Xi]ᵀ Yr (2M × M) and Q = Xiᵀ Yi (M × M), summed over the
//! 2N stacked rows of X and Y (each row [Re of M modes | Im of M modes], row stride 2M).
//!
//! The operands are small (2M ≈ 28 by 2N ≈ 400), so a general GEMM spends as long packing them
//! as multiplying. On CPUs with AVX-512 a packing-free kernel reads each row once per output
//! block: eight output rows in one register, up to 14 output columns as broadcasts. Elsewhere
//! the products go to matrixmultiply (`strided::gemm`).

use super::strided::{gemm, View, ViewMut};

/// P (column-major 2M × M, `p[i + 2M j]`) and Q (column-major M × M, `q[i + M j]`) from X and Y
/// (`rows` rows of 2M values each). Only the first `mr` ≤ M modes are needed (the rest are zero
/// padding): the kernel fills P(i, j) and P(M + i, j) and Q(i, j) for i, j < `mr`; the portable
/// path fills everything.
pub fn cross_products(
    x: &[f64],
    y: &[f64],
    rows: usize,
    m: usize,
    mr: usize,
    p: &mut [f64],
    q: &mut [f64],
) {
    let w = 2 * m;
    assert!(mr <= m, "mr ≤ M expected");
    assert!(
        x.len() >= rows * w && y.len() >= rows * w,
        "X, Y: {rows} rows of {w} expected"
    );
    assert!(p.len() >= w * m && q.len() >= m * m, "P, Q too small");
    #[cfg(target_arch = "x86_64")]
    {
        if mr > 0 && rows > 0 && std::is_x86_feature_detected!("avx512f") {
            // SAFETY: the feature is present; the bounds were checked above and every access
            // in `product_avx512` stays inside rows × 2M of X and Y and the output sizes.
            unsafe {
                product_avx512(x, y, rows, w, 0, mr, 0, mr, p, w, 0);
                product_avx512(x, y, rows, w, m, mr, 0, mr, p, w, m);
                product_avx512(x, y, rows, w, m, mr, m, mr, q, m, 0);
            }
            return;
        }
    }
    cross_products_gemm(x, y, rows, m, p, q);
}

/// [`cross_products`] by matrixmultiply (the portable path, and the oracle of the kernel).
pub fn cross_products_gemm(
    x: &[f64],
    y: &[f64],
    rows: usize,
    m: usize,
    p: &mut [f64],
    q: &mut [f64],
) {
    let w = 2 * m;
    let x_all = View::new(x, (w, rows), (1, w));
    let y_re = View::new(y, (rows, m), (w, 1));
    gemm(1.0, x_all, y_re, 0.0, ViewMut::new(p, (w, m), (1, w)));
    let x_im = View::new(&x[m..], (m, rows), (1, w));
    let y_im = View::new(&y[m..], (rows, m), (w, 1));
    gemm(1.0, x_im, y_im, 0.0, ViewMut::new(q, (m, m), (1, m)));
}

/// out[oo + i + ld j] = Σ_r x[r s + xo + i] y[r s + yo + j] for i < ni, j < nj (s the row
/// stride).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
unsafe fn product_avx512(
    x: &[f64],
    y: &[f64],
    rows: usize,
    s: usize,
    xo: usize,
    ni: usize,
    yo: usize,
    nj: usize,
    out: &mut [f64],
    ld: usize,
    oo: usize,
) {
    // Column chunks of at most 14 (14 accumulators + the row + a broadcast fit in 32 registers),
    // split evenly. The rows are taken in panels that stay in the L1 cache while every output
    // block passes over them (the accumulators are stored and reloaded between panels).
    let chunks = nj.div_ceil(14);
    let size = nj.div_ceil(chunks);
    let mut r0 = 0;
    while r0 < rows {
        let rn = PANEL.min(rows - r0);
        let (xp, yp) = (&x[r0 * s..], &y[r0 * s..]);
        let mut j0 = 0;
        while j0 < nj {
            let jn = size.min(nj - j0);
            let mut i0 = 0;
            while i0 < ni {
                let n = (ni - i0).min(8);
                let at = (xo + i0, n, yo + j0, oo + i0, j0, r0 == 0);
                macro_rules! go {
                    ($($k:literal)*) => {
                        match jn {
                            $($k => unsafe { block::<$k>(xp, yp, rn, s, at, out, ld) },)*
                            _ => unreachable!("chunks have 1-14 columns"),
                        }
                    };
                }
                go!(1 2 3 4 5 6 7 8 9 10 11 12 13 14);
                i0 += 8;
            }
            j0 += jn;
        }
        r0 += rn;
    }
}

/// Rows per panel of [`product_avx512`]: 48 rows of X and Y (2M ≤ 32 values each) fill
/// about 24 KiB.
#[cfg(target_arch = "x86_64")]
const PANEL: usize = 48;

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

    #[test]
    fn the_kernel_fills_the_real_modes_of_a_padded_layout() {
        let (rows, m, mr) = (40, 16, 14);
        let w = 2 * m;
        let f = |k: usize| ((k * 7919 + 13) % 1000) as f64 / 500.0 - 1.0;
        let x: Vec<f64> = (0..rows * w)
            .map(|k| if k % m < mr { f(k) } else { 0.0 })
            .collect();
        let y: Vec<f64> = (0..rows * w)
            .map(|k| if k % m < mr { f(k + 5) } else { 0.0 })
            .collect();
        let (mut p, mut q) = (vec![0.0; w * m], vec![0.0; m * m]);
        let (mut p2, mut q2) = (vec![0.0; w * m], vec![0.0; m * m]);
        cross_products(&x, &y, rows, m, mr, &mut p, &mut q);
        cross_products_gemm(&x, &y, rows, m, &mut p2, &mut q2);
        for i in 0..mr {
            for j in 0..mr {
                for (a, b) in [
                    (p[i + w * j], p2[i + w * j]),
                    (p[m + i + w * j], p2[m + i + w * j]),
                    (q[i + m * j], q2[i + m * j]),
                ] {
                    assert!((a - b).abs() < 1e-10);
                }
            }
        }
    }

    #[test]
    fn both_paths_equal_the_naive_sums() {
        for (rows, m) in [(400, 14), (7, 1), (33, 9), (50, 17), (12, 30)] {
            let w = 2 * m;
            let f = |k: usize| ((k * 7919 + 13) % 1000) as f64 / 500.0 - 1.0;
            let x: Vec<f64> = (0..rows * w).map(f).collect();
            let y: Vec<f64> = (0..rows * w).map(|k| f(k + 17)).collect();
            let (mut p, mut q) = (vec![0.0; w * m], vec![0.0; m * m]);
            let (mut p2, mut q2) = (vec![0.0; w * m], vec![0.0; m * m]);
            cross_products(&x, &y, rows, m, m, &mut p, &mut q);
            cross_products_gemm(&x, &y, rows, m, &mut p2, &mut q2);
            for (a, b) in p.iter().zip(&p2).chain(q.iter().zip(&q2)) {
                assert!((a - b).abs() < 1e-10, "kernel and gemm differ");
            }
            for i in 0..w {
                for j in 0..m {
                    let want: f64 = (0..rows).map(|r| x[r * w + i] * y[r * w + j]).sum();
                    assert!((p[i + w * j] - want).abs() < 1e-10, "P {rows} {m} {i} {j}");
                }
            }
            for i in 0..m {
                for j in 0..m {
                    let want: f64 = (0..rows).map(|r| x[r * w + m + i] * y[r * w + m + j]).sum();
                    assert!((q[i + m * j] - want).abs() < 1e-10, "Q {rows} {m} {i} {j}");
                }
            }
        }
    }
}
