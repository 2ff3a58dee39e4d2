//! The O(N) factor of the exponential-coherence target along a line (SPEC-NOTES §9; Cao, Xiang &
//! Zhou 2000): the node vector z_k = (u_k, w_k) follows the first-order chain
//! z_k = R_k z_{k−1} + L_k ε_k, R_k = diag(ρ_u,k, ρ_w,k), ρ = e^{−c n Δy/Ū} (Eq. 43-44), with
//! L_k L_kᵀ = Σ − R_k Σ R_k and Σ the one-point 2 × 2 bin covariance [[S_uu, S_uw], [S_uw, S_ww]]Δn.
//! The u-u and w-w coherences are exactly e^{−c_u n Δy/Ū} and e^{−c_w n Δy/Ū}; the two-point u-w
//! term decays with c_u on one side and c_w on the other, where Eq. 47 takes their mean (the
//! one-point co-spectrum is exact). Where Σ − RΣR is not positive semi-definite (the u-w
//! correlation too strong for the decay difference, SPEC-NOTES §4) the u-w term of that node is
//! reduced to the largest admissible value and the change is reported.

use super::SynthPoint;
use num_complex::Complex64;

/// The chain's geometry and spectra.
pub struct Chain {
    /// Lateral spacing to the previous point (m), first entry unused.
    dy: Vec<f64>,
    speed: f64,
    cu: f64,
    cw: f64,
    turb: crate::wind::PointTurbulence,
}

impl Chain {
    /// For points sorted along the line, all at one height.
    pub fn new(pts: &[SynthPoint], cu: f64, cw: f64) -> Self {
        let dy = std::iter::once(0.0)
            .chain(pts.windows(2).map(|w| w[1].lateral_m - w[0].lateral_m))
            .collect();
        Chain {
            dy,
            speed: pts[0].turbulence.mean_speed,
            cu,
            cw,
            turb: pts[0].turbulence,
        }
    }

    /// For bin `l` of a record of length `t` (s): out[2k + c] = Σ_m H_(2k+c),m weights[m], i.e.
    /// the chain driven by the complex source weights, in O(N). Returns the relative change of
    /// the largest u-w repair in this bin (0 if none).
    pub fn apply(&self, l: usize, t: f64, weights: &[Complex64], out: &mut [Complex64]) -> f64 {
        let n_hz = (l as f64 + 0.5) / t;
        let dn = 1.0 / t;
        let (suu, sww, suw) = (
            self.turb.s_uu(n_hz) * dn,
            self.turb.s_ww(n_hz) * dn,
            -self.turb.s_uw(n_hz).abs() * dn,
        );
        let mut repair: f64 = 0.0;
        // First node: Cholesky of Σ (repaired if |r| ≥ 1, which cannot happen for Eq. 41, as
        // |S_uw| < √(S_uu S_ww) there).
        let chol = |a: f64, b: f64, c: f64| -> ([f64; 3], f64) {
            // [[a, b], [b, c]] = L Lᵀ, L = [[l0, 0], [l1, l2]]; b clipped for positivity.
            let lim = (a * c).sqrt() * (1.0 - 1e-12);
            let bb = b.clamp(-lim, lim);
            let ch = if b != 0.0 { (b - bb).abs() / b.abs() } else { 0.0 };
            let l0 = a.sqrt();
            let l1 = if l0 > 0.0 { bb / l0 } else { 0.0 };
            let l2 = (c - l1 * l1).max(0.0).sqrt();
            ([l0, l1, l2], ch)
        };
        let (l, ch) = chol(suu, suw, sww);
        repair = repair.max(ch);
        let mut zu = weights[0] * l[0];
        let mut zw = weights[0] * l[1] + weights[1] * l[2];
        out[0] = zu;
        out[1] = zw;
        let f = n_hz / self.speed;
        let mut last = (f64::NAN, [0.0; 3], 0.0, 0.0);
        for k in 1..self.dy.len() {
            let d = self.dy[k];
            if d != last.0 {
                let ru = (-self.cu * f * d).exp();
                let rw = (-self.cw * f * d).exp();
                let (lk, ch) = chol(suu * (1.0 - ru * ru), suw * (1.0 - ru * rw), sww * (1.0 - rw * rw));
                repair = repair.max(ch);
                last = (d, lk, ru, rw);
            }
            let (_, lk, ru, rw) = last;
            let (e0, e1) = (weights[2 * k], weights[2 * k + 1]);
            zu = zu * ru + e0 * lk[0];
            zw = zw * rw + e0 * lk[1] + e1 * lk[2];
            out[2 * k] = zu;
            out[2 * k + 1] = zw;
        }
        repair
    }
}
