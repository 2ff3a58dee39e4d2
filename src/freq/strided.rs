//! Real matrix products on strided views of flat buffers, by matrixmultiply (the kernel
//! nalgebra itself calls for large products). The loads of [`super::loads`] live in node-major
//! buffers that are read as several matrices with different strides; nalgebra's own small-size
//! path mishandles such views (it walks the whole backing slice), so the products go here,
//! with the bounds checked once per view.

/// A read-only rows × cols view: element (i, j) at `data[i·rs + j·cs]`.
#[derive(Clone, Copy)]
pub struct View<'a> {
    data: &'a [f64],
    rows: usize,
    cols: usize,
    rs: usize,
    cs: usize,
}

/// A mutable rows × cols view: element (i, j) at `data[i·rs + j·cs]`.
pub struct ViewMut<'a> {
    data: &'a mut [f64],
    rows: usize,
    cols: usize,
    rs: usize,
    cs: usize,
}

fn last_index(rows: usize, cols: usize, rs: usize, cs: usize) -> Option<usize> {
    (rows > 0 && cols > 0).then(|| (rows - 1) * rs + (cols - 1) * cs)
}

impl<'a> View<'a> {
    /// Panics if the view reaches beyond `data`.
    pub fn new(data: &'a [f64], (rows, cols): (usize, usize), (rs, cs): (usize, usize)) -> Self {
        if let Some(last) = last_index(rows, cols, rs, cs) {
            assert!(last < data.len(), "strided view beyond its buffer");
        }
        View {
            data,
            rows,
            cols,
            rs,
            cs,
        }
    }
}

impl<'a> ViewMut<'a> {
    /// Panics if the view reaches beyond `data` or its elements overlap.
    pub fn new(
        data: &'a mut [f64],
        (rows, cols): (usize, usize),
        (rs, cs): (usize, usize),
    ) -> Self {
        if let Some(last) = last_index(rows, cols, rs, cs) {
            assert!(last < data.len(), "strided view beyond its buffer");
            // Distinct elements: one stride must step over the whole extent of the other.
            assert!(
                rows == 1 || cols == 1 || rs >= cols * cs.max(1) || cs >= rows * rs.max(1),
                "overlapping mutable view"
            );
        }
        ViewMut {
            data,
            rows,
            cols,
            rs,
            cs,
        }
    }
}

/// C ← α A B + β C (β = 0 overwrites C without reading it).
pub fn gemm(alpha: f64, a: View, b: View, beta: f64, c: ViewMut) {
    assert!(
        a.cols == b.rows && a.rows == c.rows && b.cols == c.cols,
        "gemm: shapes"
    );
    if c.rows == 0 || c.cols == 0 {
        return;
    }
    if a.cols == 0 {
        for i in 0..c.rows {
            for j in 0..c.cols {
                let v = &mut c.data[i * c.rs + j * c.cs];
                *v = if beta == 0.0 { 0.0 } else { beta * *v };
            }
        }
        return;
    }
    // SAFETY: the three views were bounds-checked on construction (every index
    // i·rs + j·cs < len), C's elements are distinct, and C is borrowed mutably, so it aliases
    // neither A nor B.
    unsafe {
        matrixmultiply::dgemm(
            a.rows,
            a.cols,
            b.cols,
            alpha,
            a.data.as_ptr(),
            a.rs as isize,
            a.cs as isize,
            b.data.as_ptr(),
            b.rs as isize,
            b.cs as isize,
            beta,
            c.data.as_mut_ptr(),
            c.rs as isize,
            c.cs as isize,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strided_products_match_the_definition_for_small_and_large_shapes() {
        for (m, k, n) in [(1, 1, 1), (2, 3, 1), (3, 7, 2), (28, 400, 14)] {
            // A read transposed from a row-major k × m buffer with a gap; B row-major with a gap.
            let (lda, ldb) = (m + 1, n + 2);
            let a: Vec<f64> = (0..k * lda).map(|i| ((i * 7 % 13) as f64) - 6.0).collect();
            let b: Vec<f64> = (0..k * ldb).map(|i| ((i * 5 % 11) as f64) - 5.0).collect();
            let mut c = vec![1.0; m * n * 2];
            gemm(
                2.0,
                View::new(&a, (m, k), (1, lda)),
                View::new(&b, (k, n), (ldb, 1)),
                1.0,
                ViewMut::new(&mut c, (m, n), (1, 2 * m)),
            );
            for i in 0..m {
                for j in 0..n {
                    let want: f64 =
                        1.0 + 2.0 * (0..k).map(|l| a[l * lda + i] * b[l * ldb + j]).sum::<f64>();
                    assert!((c[i + 2 * m * j] - want).abs() < 1e-9 * want.abs().max(1.0));
                }
            }
            // The gap columns of C were not touched.
            for j in 0..n {
                for i in m..2 * m {
                    assert_eq!(c[i + 2 * m * j], 1.0);
                }
            }
        }
    }

    #[test]
    #[should_panic(expected = "beyond")]
    fn a_view_beyond_its_buffer_is_refused() {
        let d = [0.0; 5];
        let _ = View::new(&d, (2, 3), (3, 1));
    }
}
