//! Roger's rational-function approximation fitted to the generalised (modal) self-excited
//! forces at one wind speed, weighted by what the response is sensitive to.
//!
//! The section fit ([`super::rfa`]) approximates the 3 × 3 matrix of the 18 derivatives with
//! lags shared by all nine entries, each entry weighted alike. On a long-span model that
//! spends its accuracy where no mode is: on the 12-mode suspension bridge at 60 m/s, the
//! frequency-domain RMS computed with the section fit's derivatives in place of the table's is
//! 4.6 % low in the vertical at mid-span. Here, as aeroelastic practice does (Roger's
//! original fit, Karpel's minimum-state method), the fit is made to the modal matrix
//! Q_g(K) = K̃_Ae + iω C̃_Ae of every node group g of the frequency domain
//! ([`crate::freq::impedance::Aeroelastic`]: one member, one band of 1 % in mean speed, Eq. 52
//! with the derivatives of Eq. 17-20), K = Bω/U_g, in the same form
//!
//!   Q_g(iK) ≈ A0 + A1 (iK) + A2 (iK)² + Σ_l A_{l+2} iK/(iK + d_l),   A_k real M × M,
//!
//! and each entry (i, j) is weighted by how much its error changes the response: the relative
//! error of the modal impedance, |δQ_ij| / √(|B_i(ω)| |B_j(ω)|) with
//! B_i(ω) = ω_i² − ω² + 2iζ_iω_iω of the in-wind mode i (circular frequency ω_i, damping ratio
//! ζ_i, Eq. 17-20 by p-k). At resonance that is |δQ_ii|/(2ζ_iω_i²), the relative change of the
//! mode's damping; away from it the error counts less as the mode is stiffness- or
//! mass-controlled there, and a heavily damped mode is weighted over its whole bandwidth. The
//! points run from a decade below the lowest mode (the quasi-static background, where Q → A0
//! must meet the table's quasi-steady limit) to 1.5 × the highest, 80 logarithmically spaced
//! plus nine across ± 25 % of every mode. The lags (shared within a group, so the state needs
//! M states per lag) are found by Nelder–Mead on ln d from the section fit's lags.
//!
//! The fit belongs to one speed: the time domain at another speed fits again.

use super::rfa::{lags_and_penalty, nelder_mead};
use crate::freq::impedance::Aeroelastic;
use crate::structure::Model;
use crate::wind::Site;
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;

/// The fit points: this many logarithmically spaced over the range, …
const POINTS: usize = 80;
/// … from this fraction of the lowest mode's reduced frequency …
const LOW: f64 = 0.1;
/// … to this multiple of the highest's, and these multiples of every mode's.
const HIGH: f64 = 1.5;
const AROUND: [f64; 9] = [0.8, 0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.17, 1.25];

/// The modal fit of one node group.
#[derive(Clone, Debug)]
pub struct ModalGroup {
    /// The member of the group and its mean speed U_g (m/s) and width B (m).
    pub member: usize,
    pub speed_m_s: f64,
    pub width_m: f64,
    /// Lags d_l (dimensionless, in units of K).
    pub lags: Vec<f64>,
    /// A0, A1, A2, A3.. (M × M each).
    pub a: Vec<DMatrix<f64>>,
}

/// The modal fits of every group at one reference speed.
#[derive(Clone, Debug)]
pub struct ModalFit {
    /// The reference speed (m/s) the fit belongs to.
    pub speed_m_s: f64,
    pub groups: Vec<ModalGroup>,
    /// Weighted relative RMS error √(Σ w²|Q_fit − Q|² / Σ w²|Q|²) over the fit points, all
    /// groups and entries.
    pub error: f64,
}

/// Fits every group of `model` at reference speed `speed` (m/s) with `n_lags` lags. `inwind`:
/// the in-wind modes (frequency Hz, damping ratio; Eq. 17-20 by p-k) at that speed, which set
/// the weights; `start_lags(width, k_lo, k_hi)` gives the lags to start from (the section
/// fit's). `None` if the model has no modes or no member with self-excited forces.
pub fn fit(
    model: &Model,
    site: &Site,
    speed: f64,
    inwind: &[(f64, f64)],
    n_lags: usize,
    start_lags: impl Fn(usize, f64, f64) -> Vec<f64>,
) -> Option<ModalFit> {
    let m = model.modes.len();
    if m == 0 || inwind.len() != m || !(speed.is_finite() && speed > 0.0) {
        return None;
    }
    let aero = Aeroelastic::new(model, site, speed);
    let w: Vec<f64> = inwind.iter().map(|(f, _)| 2.0 * PI * f.max(1e-9)).collect();
    let zeta: Vec<f64> = inwind.iter().map(|(_, z)| z.max(1e-3)).collect();
    let (w_min, w_max) = w
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(*x), b.max(*x)));
    let mut groups = Vec::new();
    let (mut num, mut den) = (0.0, 0.0);
    for g in 0..aero.group_count() {
        let (member, u) = aero.group(g);
        if u <= 0.0 {
            continue;
        }
        let b = model.members[member].aero.width_m;
        let (k_lo, k_hi) = (b * LOW * w_min / u, b * HIGH * w_max / u);
        let mut ks: Vec<f64> = (0..POINTS)
            .map(|i| k_lo * (k_hi / k_lo).powf(i as f64 / (POINTS - 1) as f64))
            .collect();
        let k_mode: Vec<f64> = w.iter().map(|wi| b * wi / u).collect();
        for km in &k_mode {
            ks.extend(AROUND.map(|f| f * km));
        }
        ks.sort_by(f64::total_cmp);
        // The target Q_g(K) = K̃ + iω C̃ at ω = K U_g / B.
        let (mut c, mut k) = (DMatrix::zeros(m, m), DMatrix::zeros(m, m));
        let mut q_re = Vec::with_capacity(ks.len());
        let mut q_im = Vec::with_capacity(ks.len());
        for kk in &ks {
            let omega = kk * u / b;
            aero.group_matrices(g, omega, &mut c, &mut k);
            q_re.push(k.clone());
            q_im.push(&c * omega);
        }
        let b_mag: Vec<Vec<f64>> = ks
            .iter()
            .map(|kk| {
                let om = kk * u / b;
                w.iter()
                    .zip(&zeta)
                    .map(|(wi, zi)| {
                        ((wi * wi - om * om).powi(2) + (2.0 * zi * wi * om).powi(2)).sqrt()
                    })
                    .collect()
            })
            .collect();
        let problem = Problem {
            ks: &ks,
            q_re: &q_re,
            q_im: &q_im,
            b_mag: &b_mag,
        };
        let (lo, hi) = (k_lo.ln(), k_hi.ln());
        let clamp = |x: f64| x.clamp(lo, hi);
        let cost = |lnd: &[f64]| {
            let (d, pen) = lags_and_penalty(lnd, lo, hi);
            let (r, t) = problem.solve(&d).1;
            r / t.max(1e-300) * (1.0 + pen)
        };
        let start: Vec<f64> = start_lags(member, k_lo, k_hi)
            .iter()
            .map(|d| clamp(d.ln()))
            .collect();
        let start = if start.len() == n_lags {
            start
        } else {
            (0..n_lags)
                .map(|l| lo + (hi - lo) * (l as f64 + 0.5) / n_lags as f64)
                .collect()
        };
        let best = nelder_mead(&cost, &start, 0.3, 300);
        let lags: Vec<f64> = best.iter().map(|x| clamp(*x).exp()).collect();
        let (a, (r, t)) = problem.solve(&lags);
        num += r;
        den += t;
        groups.push(ModalGroup {
            member,
            speed_m_s: u,
            width_m: b,
            lags,
            a,
        });
    }
    if groups.is_empty() {
        return None;
    }
    Some(ModalFit {
        speed_m_s: speed,
        groups,
        error: if den > 0.0 { (num / den).sqrt() } else { 0.0 },
    })
}

/// The weighted least-squares problem of one group.
struct Problem<'p> {
    ks: &'p [f64],
    q_re: &'p [DMatrix<f64>],
    q_im: &'p [DMatrix<f64>],
    /// |B_i(ω_p)| of every mode at every point.
    b_mag: &'p [Vec<f64>],
}

impl Problem<'_> {
    /// The coefficients for fixed lags, entry by entry from its weighted normal equations
    /// (columns equilibrated, a ridge of 1e-12 of the diagonal), with the weighted residual
    /// Σ w²|Q_fit − Q|² and the weighted Σ w²|Q|².
    fn solve(&self, lags: &[f64]) -> (Vec<DMatrix<f64>>, (f64, f64)) {
        let m = self.q_re[0].nrows();
        let nu = 3 + lags.len();
        let np = self.ks.len();
        // The basis at every point: Re row [1, 0, −K², K²/(K²+d²)..], Im row [0, K, 0, Kd/(K²+d²)..].
        let mut re = vec![0.0; np * nu];
        let mut im = vec![0.0; np * nu];
        for (p, k) in self.ks.iter().enumerate() {
            let (r, i) = (&mut re[p * nu..(p + 1) * nu], &mut im[p * nu..(p + 1) * nu]);
            r[0] = 1.0;
            r[2] = -k * k;
            i[1] = *k;
            for (l, d) in lags.iter().enumerate() {
                let den = k * k + d * d;
                r[3 + l] = k * k / den;
                i[3 + l] = k * d / den;
            }
        }
        // The points' outer products r rᵀ + i iᵀ (lower triangle, row-major), shared by the
        // entries: the weight is the same for the real and imaginary parts.
        let tri = nu * (nu + 1) / 2;
        let mut outer = vec![0.0; np * tri];
        for p in 0..np {
            let (r, im_row) = (&re[p * nu..(p + 1) * nu], &im[p * nu..(p + 1) * nu]);
            let o = &mut outer[p * tri..(p + 1) * tri];
            let mut t = 0;
            for u in 0..nu {
                for v in 0..=u {
                    o[t] = r[u] * r[v] + im_row[u] * im_row[v];
                    t += 1;
                }
            }
        }
        // One row of entries (i, ·): coefficients, residual, total.
        let row = |i: usize| -> (Vec<Vec<f64>>, f64, f64) {
            let mut n = DMatrix::<f64>::zeros(nu, nu);
            let mut rhs = DVector::<f64>::zeros(nu);
            let mut packed = vec![0.0; tri];
            let mut xs = Vec::with_capacity(m);
            let (mut res, mut tot) = (0.0, 0.0);
            for j in 0..m {
                packed.fill(0.0);
                rhs.fill(0.0);
                let mut yy = 0.0;
                for p in 0..np {
                    // Weight² 1/(|B_i| |B_j|), the same for the real and imaginary parts.
                    let w = 1.0 / (self.b_mag[p][i] * self.b_mag[p][j]);
                    let (yr, yi) = (self.q_re[p][(i, j)], self.q_im[p][(i, j)]);
                    let (r, im_row) = (&re[p * nu..(p + 1) * nu], &im[p * nu..(p + 1) * nu]);
                    for u in 0..nu {
                        rhs[u] += w * (r[u] * yr + im_row[u] * yi);
                    }
                    for (a, o) in packed.iter_mut().zip(&outer[p * tri..(p + 1) * tri]) {
                        *a += w * o;
                    }
                    yy += w * (yr * yr + yi * yi);
                }
                if yy == 0.0 {
                    xs.push(vec![0.0; nu]);
                    continue;
                }
                let mut t = 0;
                for u in 0..nu {
                    for v in 0..=u {
                        n[(u, v)] = packed[t];
                        n[(v, u)] = packed[t];
                        t += 1;
                    }
                }
                let x = solve_spd(&n, &rhs);
                // Residual: yy − 2 xᵀ rhs + xᵀ N x (the normal equations' quadratic form).
                let nx = &n * &x;
                res += (yy - 2.0 * x.dot(&rhs) + x.dot(&nx)).max(0.0);
                tot += yy;
                xs.push(x.iter().copied().collect());
            }
            (xs, res, tot)
        };
        #[cfg(feature = "parallel")]
        let rows: Vec<_> = {
            use rayon::prelude::*;
            (0..m).into_par_iter().map(row).collect()
        };
        #[cfg(not(feature = "parallel"))]
        let rows: Vec<_> = (0..m).map(row).collect();
        let mut a = vec![DMatrix::zeros(m, m); nu];
        let (mut res, mut tot) = (0.0, 0.0);
        for (i, (xs, r, t)) in rows.into_iter().enumerate() {
            res += r;
            tot += t;
            for (j, x) in xs.iter().enumerate() {
                for u in 0..nu {
                    a[u][(i, j)] = x[u];
                }
            }
        }
        (a, (res, tot))
    }
}

/// Solves the symmetric positive semi-definite system N x = b with the columns equilibrated
/// and a ridge of 1e-12 of the (unit) diagonal; zero where N has no information.
fn solve_spd(n: &DMatrix<f64>, b: &DVector<f64>) -> DVector<f64> {
    let nu = n.nrows();
    let d: Vec<f64> = (0..nu)
        .map(|u| {
            let v = n[(u, u)];
            if v > 0.0 {
                1.0 / v.sqrt()
            } else {
                0.0
            }
        })
        .collect();
    let mut s = DMatrix::from_fn(nu, nu, |u, v| n[(u, v)] * d[u] * d[v]);
    for u in 0..nu {
        s[(u, u)] += 1e-12 + if d[u] == 0.0 { 1.0 } else { 0.0 };
    }
    let sb = DVector::from_fn(nu, |u, _| b[u] * d[u]);
    let y = match s.clone().cholesky() {
        Some(ch) => ch.solve(&sb),
        None => s
            .svd(true, true)
            .solve(&sb, 1e-12)
            .unwrap_or_else(|_| DVector::zeros(nu)),
    };
    DVector::from_fn(nu, |u, _| y[u] * d[u])
}

/// Q_fit(iK) of a group at reduced frequency `k` (M × M, real and imaginary parts).
pub fn eval(g: &ModalGroup, k: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut re = &g.a[0] - &g.a[2] * (k * k);
    let mut im = &g.a[1] * k;
    for (l, d) in g.lags.iter().enumerate() {
        let den = k * k + d * d;
        re += &g.a[3 + l] * (k * k / den);
        im += &g.a[3 + l] * (k * d / den);
    }
    (re, im)
}
