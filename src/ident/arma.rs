//! The ARMA model of the accelerations (thesis Eq. 104-107) and its estimates: ordinary least
//! squares (Eq. 111) and instrumental variables (Eq. 115), in the consistent dimensions of
//! SPEC-NOTES §6: X = [Ẍ_i; Ẍ_{i−1}] as 4 × N columns, Y = Ẍ_{i+1} as 2 × N, Z like X from a
//! noise-free (simulated) response; OLS [F1 F2] = Y Xᵀ (X Xᵀ)⁻¹, IV [F1 F2] = Y Zᵀ (X Zᵀ)⁻¹.

use nalgebra::{Matrix2x4, Matrix4};

/// [F1 F2] as a 2 × 4 matrix.
pub type Arma = Matrix2x4<f64>;

/// Y Wᵀ (X Wᵀ)⁻¹ over i = 1 + lag..n−1, with X built from `x` and W from `w` delayed by `lag`
/// samples (W = X and lag 0 give OLS).
fn estimate_lagged(x: &[[f64; 2]], w: &[[f64; 2]], lag: usize) -> Option<Arma> {
    let n = x.len();
    if n < 8 + lag || w.len() != n {
        return None;
    }
    let mut yw = Matrix2x4::<f64>::zeros();
    let mut xw = Matrix4::<f64>::zeros();
    for i in 1 + lag..n - 1 {
        let xi = [x[i][0], x[i][1], x[i - 1][0], x[i - 1][1]];
        let wi = [
            w[i - lag][0],
            w[i - lag][1],
            w[i - lag - 1][0],
            w[i - lag - 1][1],
        ];
        for c in 0..4 {
            for r in 0..2 {
                yw[(r, c)] += x[i + 1][r] * wi[c];
            }
            for r in 0..4 {
                xw[(r, c)] += xi[r] * wi[c];
            }
        }
    }
    let inv = xw.try_inverse()?;
    let f = yw * inv;
    f.iter().all(|v| v.is_finite()).then_some(f)
}

fn estimate(x: &[[f64; 2]], w: &[[f64; 2]]) -> Option<Arma> {
    estimate_lagged(x, w, 0)
}

/// Ordinary least squares (Eq. 111).
pub fn ols(x: &[[f64; 2]]) -> Option<Arma> {
    estimate(x, x)
}

/// Instrumental variables from the data itself delayed by two samples: with white measurement
/// noise the equation error of Eq. 104 is a moving average over Ẍ_{i+1}, Ẍ_i, Ẍ_{i−1}, so
/// Ẍ_{i−2}, Ẍ_{i−3} are uncorrelated with it and the estimate is consistent where OLS is biased.
/// The start of the model-based iterations of Eq. 115 when the data are noisy (an OLS start at
/// 20 dB can be too far off for them to converge).
pub fn delayed_iv(x: &[[f64; 2]]) -> Option<Arma> {
    estimate_lagged(x, x, 2)
}

/// The response of the ARMA model (Eq. 104 without W) from the two initial values `z0`, `z1`,
/// `n` samples long.
pub fn simulate(f: &Arma, z0: [f64; 2], z1: [f64; 2], n: usize) -> Vec<[f64; 2]> {
    let mut z = Vec::with_capacity(n);
    z.push(z0);
    if n > 1 {
        z.push(z1);
    }
    while z.len() < n {
        let (a, b) = (z[z.len() - 1], z[z.len() - 2]);
        let mut next = [0.0; 2];
        for (r, nx) in next.iter_mut().enumerate() {
            *nx = f[(r, 0)] * a[0] + f[(r, 1)] * a[1] + f[(r, 2)] * b[0] + f[(r, 3)] * b[1];
        }
        z.push(next);
    }
    z
}

/// One instrumental-variable step (Eq. 115) with the instrument `z` (a noise-free response).
pub fn iv_step(x: &[[f64; 2]], z: &[[f64; 2]]) -> Option<Arma> {
    estimate(x, z)
}

/// B̃ of Eq. 107: [[0, I], [F2, F1]].
pub fn transition(f: &Arma) -> Matrix4<f64> {
    let mut b = Matrix4::zeros();
    b[(0, 2)] = 1.0;
    b[(1, 3)] = 1.0;
    for r in 0..2 {
        for c in 0..2 {
            b[(2 + r, c)] = f[(r, 2 + c)];
            b[(2 + r, 2 + c)] = f[(r, c)];
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn least_squares_recovers_an_exact_arma_process() {
        let f = Arma::new(1.7, 0.1, -0.95, 0.02, -0.05, 1.5, 0.01, -0.97);
        let x = simulate(&f, [1.0, -0.5], [0.8, 0.3], 400);
        let g = ols(&x).unwrap();
        assert!((g - f).norm() < 1e-9);
        let h = iv_step(&x, &x).unwrap();
        assert!((h - f).norm() < 1e-9);
    }
}
