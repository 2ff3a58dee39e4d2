//! The matrix logarithm that Eq. 110 needs (Ã = ln(B̃)/Δt): nalgebra has none, so B̃ = V Λ V⁻¹
//! by its eigenvalues and null vectors, ln B̃ = V ln Λ V⁻¹ on the principal branch (valid while
//! every |arg λ| < π, i.e. |Im λ_A| Δt < π).

use nalgebra::{DMatrix, Matrix4};
use num_complex::Complex64;

/// ln of a real 4×4 matrix with distinct eigenvalues off the negative real axis; `None`
/// otherwise (or if the eigenvectors are singular).
pub fn logm4(b: &Matrix4<f64>) -> Option<Matrix4<f64>> {
    let ev = crate::numeric::eigenvalues(&DMatrix::from_fn(4, 4, |i, j| b[(i, j)]))?;
    let bc = DMatrix::<Complex64>::from_fn(4, 4, |i, j| Complex64::new(b[(i, j)], 0.0));
    let mut v = DMatrix::<Complex64>::zeros(4, 4);
    let mut ln = Vec::with_capacity(4);
    for (k, l) in ev.iter().enumerate() {
        if l.im.abs() < 1e-14 * l.norm() && l.re <= 0.0 {
            return None;
        }
        let mut m = bc.clone();
        for i in 0..4 {
            m[(i, i)] -= *l;
        }
        let svd = m.svd(false, true);
        let vt = svd.v_t?;
        let (imin, _) = svd
            .singular_values
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))?;
        for i in 0..4 {
            v[(i, k)] = vt[(imin, i)].conj();
        }
        ln.push(l.ln());
    }
    let vinv = v.clone().try_inverse()?;
    let d = DMatrix::<Complex64>::from_diagonal(&nalgebra::DVector::from_vec(ln));
    let l = &v * d * vinv;
    let out = Matrix4::from_fn(|i, j| l[(i, j)].re);
    if out.iter().all(|x| x.is_finite()) {
        Some(out)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_of_exp_is_the_matrix() {
        // A rig-like system matrix (two lightly damped, coupled modes) times Δt.
        let a = Matrix4::new(
            0.0, 0.0, 1.0, 0.0, //
            0.0, 0.0, 0.0, 1.0, //
            -2600.0, 30.0, -0.6, 0.05, //
            12.0, -6500.0, 0.02, -0.4,
        ) * (1.0 / 300.0);
        let back = logm4(&a.exp()).unwrap();
        assert!(
            (back - a).norm() < 1e-10 * a.norm(),
            "{}",
            (back - a).norm()
        );
    }
}
