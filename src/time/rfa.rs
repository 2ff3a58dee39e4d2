//! Roger's rational-function approximation of the self-excited forces (SPEC-NOTES §9):
//! Q(iK) ≈ A0 + A1 (iK) + A2 (iK)² + Σ_l A_{l+2} iK/(iK + d_l), fitted to
//! Q(K) = K² [[P4*+iP1*, P6*+iP5*, P3*+iP2*], [H6*+iH5*, H4*+iH1*, H3*+iH2*],
//! [A6*+iA5*, A4*+iA1*, A3*+iA2*]] (the 18 derivatives of Eq. 17-20 on q̃ = [ξ/B, η/B, θ]) by
//! linear least squares for fixed lags d_l, the lags by a Nelder-Mead search on ln d.
//! Forces per unit length: f = q̄ R [A0 R x + A1 (B/U) R ẋ + A2 (B/U)² R ẍ + Σ A_{l+2} R φ_l],
//! R = diag(1, 1, B), φ_l' = −(d_l U/B) φ_l + ẋ.

use crate::aero::DerivativeSource;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use serde::Serialize;

/// A fitted approximation.
#[derive(Clone, Debug, Serialize)]
pub struct Rfa {
    /// Lags d_l (dimensionless, in units of the reduced frequency).
    pub lags: Vec<f64>,
    /// A0, A1, A2, A3.. (3 × 3 each, row-major).
    pub a: Vec<[[f64; 3]; 3]>,
    /// The fitted reduced-frequency range [K_lo, K_hi].
    pub k_range: [f64; 2],
    /// Relative RMS error ‖Q_fit − Q‖/‖Q‖ over the fit points (all entries), each point weighted
    /// by 1/K² as in the fit.
    pub error: f64,
}

/// The dimensionless matrix Q(K) of the derivatives at K = Bω/U.
pub fn target(src: &DerivativeSource, k: f64) -> [[Complex64; 3]; 3] {
    let d = src.at(k);
    let (p, h, a) = (d.p, d.h, d.a);
    let c = |re: f64, im: f64| Complex64::new(re, im) * (k * k);
    [
        [c(p[3], p[0]), c(p[5], p[4]), c(p[2], p[1])],
        [c(h[5], h[4]), c(h[3], h[0]), c(h[2], h[1])],
        [c(a[5], a[4]), c(a[3], a[0]), c(a[2], a[1])],
    ]
}

impl Rfa {
    /// Q(iK) of the approximation.
    pub fn eval(&self, k: f64) -> [[Complex64; 3]; 3] {
        let ik = Complex64::new(0.0, k);
        std::array::from_fn(|r| {
            std::array::from_fn(|c| {
                let mut v = self.a[0][r][c] + ik * self.a[1][r][c] + ik * ik * self.a[2][r][c];
                for (l, d) in self.lags.iter().enumerate() {
                    v += self.a[3 + l][r][c] * ik / (ik + d);
                }
                v
            })
        })
    }
}

/// Least squares for fixed lags: returns the matrices and the summed relative residual².
fn solve(ks: &[f64], q: &[[[Complex64; 3]; 3]], lags: &[f64]) -> (Vec<[[f64; 3]; 3]>, f64) {
    let nu = 3 + lags.len();
    let nk = ks.len();
    let mut m = DMatrix::zeros(2 * nk, nu);
    // Q grows like K²: each point is weighted by 1/K² so that the fit is relative across the
    // range (the low-frequency modes meet the low K).
    let wt: Vec<f64> = ks.iter().map(|k| 1.0 / (k * k)).collect();
    for (i, k) in ks.iter().enumerate() {
        // Re: A0 − A2 K² + Σ A K²/(K² + d²); Im: A1 K + Σ A K d/(K² + d²).
        let w = wt[i];
        m[(2 * i, 0)] = w;
        m[(2 * i, 2)] = -k * k * w;
        m[(2 * i + 1, 1)] = *k * w;
        for (l, d) in lags.iter().enumerate() {
            let den = k * k + d * d;
            m[(2 * i, 3 + l)] = k * k / den * w;
            m[(2 * i + 1, 3 + l)] = k * d / den * w;
        }
    }
    let svd = m.clone().svd(true, true);
    // Relative rank threshold: nearly collinear lag columns must not trade huge opposite
    // coefficients (which would make the state matrix ill-conditioned).
    let tol = 1e-9 * svd.singular_values.max();
    let mut a = vec![[[0.0; 3]; 3]; nu];
    let mut res = 0.0;
    for r in 0..3 {
        for c in 0..3 {
            let y = DVector::from_fn(2 * nk, |j, _| {
                let v = q[j / 2][r][c] * wt[j / 2];
                if j % 2 == 0 {
                    v.re
                } else {
                    v.im
                }
            });
            let norm2 = y.norm_squared();
            if norm2 == 0.0 {
                continue;
            }
            let x = svd.solve(&y, tol).unwrap_or_else(|_| DVector::zeros(nu));
            for u in 0..nu {
                a[u][r][c] = x[u];
            }
            res += (&m * &x - &y).norm_squared() / norm2;
        }
    }
    (a, res)
}

/// Fits `n_lags` (1-4) lags to `src` over [k_lo, k_hi] (60 logarithmically spaced points).
pub fn fit(src: &DerivativeSource, k_lo: f64, k_hi: f64, n_lags: usize) -> Rfa {
    // A degenerate range (a zero or non-finite speed upstream) falls back to K = 0.01-10.
    let (k_lo, k_hi) = if k_lo.is_finite() && k_hi.is_finite() && k_lo > 0.0 && k_hi > k_lo {
        (k_lo, k_hi)
    } else {
        (0.01, 10.0)
    };
    let n = 60;
    let ks: Vec<f64> = (0..n)
        .map(|i| k_lo * (k_hi / k_lo).powf(i as f64 / (n - 1) as f64))
        .collect();
    let q: Vec<_> = ks.iter().map(|k| target(src, *k)).collect();
    // Lags stay inside the fitted range: outside it a lag degenerates into an extra stiffness
    // (d → ∞) or a pole at the origin (d → 0), which fits the points but not the physics.
    let (lo, hi) = (k_lo.ln(), k_hi.ln());
    let clamp = |x: f64| x.clamp(lo, hi);
    let cost = |lnd: &[f64]| {
        let (d, pen) = lags_and_penalty(lnd, lo, hi);
        solve(&ks, &q, &d).1 * (1.0 + pen)
    };
    // Start: lags spread over the range; Nelder-Mead on ln d.
    let start: Vec<f64> = (0..n_lags)
        .map(|l| (k_lo * (k_hi / k_lo).powf((l as f64 + 0.5) / n_lags as f64)).ln())
        .collect();
    let best = nelder_mead(&cost, &start, 0.5, 400);
    let lags: Vec<f64> = best.iter().map(|x| clamp(*x).exp()).collect();
    let (a, _) = solve(&ks, &q, &lags);
    let mut rfa = Rfa {
        lags,
        a,
        k_range: [k_lo, k_hi],
        error: 0.0,
    };
    let (mut num, mut den) = (0.0, 0.0);
    for (k, qt) in ks.iter().zip(&q) {
        let f = rfa.eval(*k);
        let w = 1.0 / (k * k);
        for r in 0..3 {
            for c in 0..3 {
                num += (f[r][c] - qt[r][c]).norm_sqr() * w * w;
                den += qt[r][c].norm_sqr() * w * w;
            }
        }
    }
    rfa.error = if den > 0.0 { (num / den).sqrt() } else { 0.0 };
    rfa
}

/// The lags e^x of the search variables `lnd`, clamped to [e^lo, e^hi], and the penalty the
/// search adds: the squared distance of each variable outside the range, and lags closer than
/// a factor 1.5, which duplicate each other.
pub(crate) fn lags_and_penalty(lnd: &[f64], lo: f64, hi: f64) -> (Vec<f64>, f64) {
    let clamp = |x: f64| x.clamp(lo, hi);
    let d: Vec<f64> = lnd.iter().map(|x| clamp(*x).exp()).collect();
    let mut pen: f64 = lnd.iter().map(|x| (x - clamp(*x)).powi(2)).sum();
    for i in 0..d.len() {
        for j in 0..i {
            let gap = (d[i] / d[j]).ln().abs();
            if gap < 1.5f64.ln() {
                pen += (1.5f64.ln() - gap).powi(2) * 100.0;
            }
        }
    }
    (d, pen)
}

/// A plain Nelder-Mead minimiser (initial simplex step `step`, at most `iters` iterations).
pub(crate) fn nelder_mead(
    f: &dyn Fn(&[f64]) -> f64,
    x0: &[f64],
    step: f64,
    iters: usize,
) -> Vec<f64> {
    let n = x0.len();
    let mut pts: Vec<Vec<f64>> = vec![x0.to_vec()];
    for i in 0..n {
        let mut p = x0.to_vec();
        p[i] += step;
        pts.push(p);
    }
    let mut vals: Vec<f64> = pts.iter().map(|p| f(p)).collect();
    for _ in 0..iters {
        let mut idx: Vec<usize> = (0..=n).collect();
        idx.sort_by(|a, b| vals[*a].total_cmp(&vals[*b]));
        pts = idx.iter().map(|i| pts[*i].clone()).collect();
        vals = idx.iter().map(|i| vals[*i]).collect();
        if (vals[n] - vals[0]).abs() <= 1e-12 * vals[0].abs().max(1e-300) {
            break;
        }
        let cen: Vec<f64> = (0..n)
            .map(|j| pts[..n].iter().map(|p| p[j]).sum::<f64>() / n as f64)
            .collect();
        let along =
            |t: f64| -> Vec<f64> { (0..n).map(|j| cen[j] + t * (pts[n][j] - cen[j])).collect() };
        let xr = along(-1.0);
        let fr = f(&xr);
        if fr < vals[0] {
            let xe = along(-2.0);
            let fe = f(&xe);
            if fe < fr {
                pts[n] = xe;
                vals[n] = fe;
            } else {
                pts[n] = xr;
                vals[n] = fr;
            }
        } else if fr < vals[n - 1] {
            pts[n] = xr;
            vals[n] = fr;
        } else {
            let xc = along(0.5);
            let fc = f(&xc);
            if fc < vals[n] {
                pts[n] = xc;
                vals[n] = fc;
            } else {
                let first = pts[0].clone();
                for i in 1..=n {
                    for (pj, fj) in pts[i].iter_mut().zip(&first) {
                        *pj = fj + 0.5 * (*pj - fj);
                    }
                    vals[i] = f(&pts[i]);
                }
            }
        }
    }
    let best = (0..=n)
        .min_by(|a, b| vals[*a].total_cmp(&vals[*b]))
        .unwrap_or(0);
    pts[best].clone()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::ApparentMass;

    #[test]
    fn theodorsen_is_fitted_closely_by_two_lags_and_better_by_more() {
        let src = DerivativeSource::FlatPlate(ApparentMass::Full);
        let e1 = fit(&src, 0.05, 3.0, 1).error;
        let e2 = fit(&src, 0.05, 3.0, 2).error;
        let e3 = fit(&src, 0.05, 3.0, 3).error;
        assert!(e2 < 0.01, "2 lags: {e2}");
        assert!(e2 <= e1 && e3 <= e2 * 1.0001, "{e1} {e2} {e3}");
    }
}
