//! The O(N) factor of the exponential-coherence target along a line (SPEC-NOTES §9; Cao, Xiang &
//! Zhou 2000): the node vector z_k = (u_k, w_k) follows the first-order chain
//! z_k = R_k z_{k−1} + L_k ε_k, R_k = diag(ρ_u,k, ρ_w,k), ρ = e^{−c n Δy/Ū} (Eq. 43-44), with
//! L_k L_kᵀ = Σ − R_k Σ R_k and Σ the one-point 2 × 2 bin covariance [[S_uu, S_uw], [S_uw, S_ww]]Δn.
//! The u-u and w-w coherences are exactly e^{−c_u n Δy/Ū} and e^{−c_w n Δy/Ū}; the two-point u-w
//! term decays with c_u on one side and c_w on the other, where Eq. 47 takes their mean (the
//! one-point co-spectrum is exact). Where Σ − RΣR is not positive semi-definite (the u-w
//! correlation too strong for the decay difference, SPEC-NOTES §4) the u-w term of that node is
//! reduced to the largest admissible value and the change is reported.
//! Process order: (u_1, w_1, u_2, w_2, ...), sources likewise.

use super::SynthPoint;
use num_complex::Complex64;

/// The chain's geometry and spectra.
pub struct Chain {
    /// Decay to the previous point, (√((c_uy Δy)² + (c_uz Δz)²), the same for w): Eq. 44's
    /// exponent per unit n/Ū; first entry unused.
    gap: Vec<(f64, f64)>,
    speed: f64,
    turb: crate::wind::PointTurbulence,
}

impl Chain {
    /// For points sorted along a line across the wind with one set of one-point spectra (one
    /// height, or a uniform profile); `cu`, `cw` are Eq. 44's [c_x, c_y, c_z]. On a gently
    /// curved line (camber, sag) the chain's coherence between two points is the product over
    /// the segments between them, e^(−Σ decay), against Eq. 44's e^(−direct decay): equal on a
    /// straight line, and on a slope that changes by s between the two points larger by a
    /// relative s²/8 of the exponent (2e-4 on a 1600 m span with 18 m of camber).
    pub fn new(pts: &[SynthPoint], cu: [f64; 3], cw: [f64; 3]) -> Self {
        let gap = std::iter::once((0.0, 0.0))
            .chain(pts.windows(2).map(|w| {
                let dy = w[1].lateral_m - w[0].lateral_m;
                let dz = w[1].height_m - w[0].height_m;
                let d = |c: [f64; 3]| ((c[1] * dy).powi(2) + (c[2] * dz).powi(2)).sqrt();
                (d(cu), d(cw))
            }))
            .collect();
        Chain {
            gap,
            speed: pts[0].turbulence.mean_speed,
            turb: pts[0].turbulence,
        }
    }

    /// The whole field, node by node (SPEC-NOTES §9 with the Taylor-shifted FFTs of
    /// [`super::taylor`]): the chain state of every Taylor term and bin advances one node at a
    /// time; each node's (u, w) pair then takes one FFT per term, and the terms are summed by
    /// Horner's rule while the node's rows are in cache. Memory O(terms × steps + N × steps).
    pub fn synthesize(
        &self,
        bins: usize,
        steps: usize,
        t: f64,
        phasors: &[Complex64],
        progress: &mut impl FnMut(usize, usize),
    ) -> (Vec<Vec<f64>>, super::Repair) {
        use super::taylor::{abscissae, chebyshev, factors, pair_idft, TERMS};
        let n = self.gap.len();
        let p = 2 * n;
        let fac: Vec<Vec<Complex64>> = (0..TERMS).map(|r| factors(p, r)).collect();
        let dn = 1.0 / t;
        let nh: Vec<f64> = (0..bins).map(|l| (l as f64 + 0.5) / t).collect();
        let s: Vec<[f64; 3]> = nh
            .iter()
            .map(|nn| {
                [
                    self.turb.s_uu(*nn) * dn,
                    self.turb.s_ww(*nn) * dn,
                    -self.turb.s_uw(*nn).abs() * dn,
                ]
            })
            .collect();
        let chol = |a: f64, b: f64, c: f64| -> ([f64; 3], f64) {
            let lim = (a * c).sqrt() * (1.0 - 1e-12);
            let bb = b.clamp(-lim, lim);
            let ch = if b != 0.0 {
                (b - bb).abs() / b.abs()
            } else {
                0.0
            };
            let l0 = a.sqrt();
            let l1 = if l0 > 0.0 { bb / l0 } else { 0.0 };
            let l2 = (c - l1 * l1).max(0.0).sqrt();
            ([l0, l1, l2], ch)
        };
        let sm = phasors; // source-major
        let mut repair = super::Repair::default();
        let mut rep_bin = vec![0.0f64; bins];
        // Chain state per term: zu[r][l], zw[r][l]; nodes are taken in blocks: the chains of the
        // block advance in parallel over the terms (each term's chain is independent), then the
        // block's nodes take their FFTs and sums in parallel.
        let zero = Complex64::new(0.0, 0.0);
        let mut zu = vec![vec![zero; bins]; TERMS];
        let mut zw = vec![vec![zero; bins]; TERMS];
        // Coefficients [ru, rw, l0, l1, l2] per node spacing (cached by spacing value).
        let mut coef_of: Vec<((f64, f64), Vec<[f64; 5]>)> = Vec::new();
        let mut node_coef = Vec::with_capacity(n);
        for k in 0..n {
            let d = if k == 0 {
                (f64::INFINITY, f64::INFINITY)
            } else {
                self.gap[k]
            };
            let idx = match coef_of.iter().position(|(dd, _)| *dd == d) {
                Some(i) => i,
                None => {
                    let c: Vec<[f64; 5]> = (0..bins)
                        .map(|l| {
                            let [a, c, b] = s[l];
                            let (ru, rw) = if k == 0 {
                                (0.0, 0.0)
                            } else {
                                let fr = nh[l] / self.speed;
                                ((-fr * d.0).exp(), (-fr * d.1).exp())
                            };
                            let (lk, ch) = chol(
                                a * (1.0 - ru * ru),
                                b * (1.0 - ru * rw),
                                c * (1.0 - rw * rw),
                            );
                            rep_bin[l] = rep_bin[l].max(ch);
                            [ru, rw, lk[0], lk[1], lk[2]]
                        })
                        .collect();
                    coef_of.push((d, c));
                    coef_of.len() - 1
                }
            };
            node_coef.push(idx);
        }
        let cheb = chebyshev(&abscissae(steps));
        let fft = crate::numeric::fftplan::inverse(steps);
        let mut rows: Vec<Vec<f64>> = Vec::with_capacity(p);
        let block = 16.min(n.max(1));
        // States of the block's nodes: [r][(node in block)·2·bins + c·bins + l].
        let mut states = vec![vec![zero; block * 2 * bins]; TERMS];
        for k0 in (0..n).step_by(block) {
            let k1 = (k0 + block).min(n);
            let advance =
                |r: usize, zu: &mut [Complex64], zw: &mut [Complex64], st: &mut [Complex64]| {
                    for k in k0..k1 {
                        let coef = &coef_of[node_coef[k]].1;
                        let (q0, q1) = (
                            &sm[2 * k * bins..(2 * k + 1) * bins],
                            &sm[(2 * k + 1) * bins..(2 * k + 2) * bins],
                        );
                        let (f0, f1) = (fac[r][2 * k], fac[r][2 * k + 1]);
                        let o = (k - k0) * 2 * bins;
                        // The previous node's state: the carried one for the block's first node.
                        let (before, cur) = st.split_at_mut(o);
                        let (pu, pw): (&[Complex64], &[Complex64]) = if k == k0 {
                            (&*zu, &*zw)
                        } else {
                            let q = before.len() - 2 * bins;
                            (&before[q..q + bins], &before[q + bins..])
                        };
                        let (cu_, cw_) = cur[..2 * bins].split_at_mut(bins);
                        for l in 0..bins {
                            let [ru, rw, l0, l1, l2] = coef[l];
                            let e0 = q0[l] * f0;
                            let e1 = q1[l] * f1;
                            cu_[l] = pu[l] * ru + e0 * l0;
                            cw_[l] = pw[l] * rw + e0 * l1 + e1 * l2;
                        }
                    }
                    let o = (k1 - 1 - k0) * 2 * bins;
                    zu.copy_from_slice(&st[o..o + bins]);
                    zw.copy_from_slice(&st[o + bins..o + 2 * bins]);
                };
            let states_ref = &mut states;
            #[cfg(feature = "parallel")]
            {
                use rayon::prelude::*;
                zu.par_iter_mut()
                    .zip(zw.par_iter_mut())
                    .zip(states_ref.par_iter_mut())
                    .enumerate()
                    .for_each(|(r, ((a, b), st))| advance(r, a, b, st));
            }
            #[cfg(not(feature = "parallel"))]
            for (r, ((a, b), st)) in zu
                .iter_mut()
                .zip(zw.iter_mut())
                .zip(states_ref.iter_mut())
                .enumerate()
            {
                advance(r, a, b, st);
            }
            let states_ro = &states;
            let node_rows = |kb: usize, buf: &mut Vec<Complex64>, scratch: &mut Vec<Complex64>| {
                let mut ru_row = vec![0.0; steps];
                let mut rw_row = vec![0.0; steps];
                buf.resize(steps, zero);
                for r in 0..TERMS {
                    let o = kb * 2 * bins;
                    let st = &states_ro[r];
                    pair_idft(
                        &st[o..o + bins],
                        &st[o + bins..o + 2 * bins],
                        fft.as_ref(),
                        buf,
                        scratch,
                    );
                    for (((a, b), v), t) in ru_row
                        .iter_mut()
                        .zip(rw_row.iter_mut())
                        .zip(buf.iter())
                        .zip(&cheb[r])
                    {
                        *a += t * v.re;
                        *b += t * v.im;
                    }
                }
                (ru_row, rw_row)
            };
            #[cfg(feature = "parallel")]
            let done: Vec<(Vec<f64>, Vec<f64>)> = {
                use rayon::prelude::*;
                (0..k1 - k0)
                    .into_par_iter()
                    .map_init(
                        || (Vec::new(), Vec::new()),
                        |(b, sc), kb| node_rows(kb, b, sc),
                    )
                    .collect()
            };
            #[cfg(not(feature = "parallel"))]
            let done: Vec<(Vec<f64>, Vec<f64>)> = {
                let (mut b, mut sc) = (Vec::new(), Vec::new());
                (0..k1 - k0)
                    .map(|kb| node_rows(kb, &mut b, &mut sc))
                    .collect()
            };
            for (a, b) in done {
                rows.push(a);
                rows.push(b);
            }
            progress(k1, n);
        }
        for (l, c) in rep_bin.iter().enumerate() {
            repair.merge(l, *c);
        }
        (rows, repair)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wind::spectra::{PointTurbulence, SpectrumShape};

    #[test]
    fn on_a_cambered_line_the_chain_decay_is_the_direct_decay() {
        // A 1624 m main span with 18 m of parabolic camber, 71 points: the chain's coherence
        // between any two points, e^(−Σ segment decays), against Eq. 44's direct decay.
        let turb = PointTurbulence {
            height_m: 60.0,
            mean_speed: 30.0,
            ustar: None,
            boundary_layer_height: None,
            sigma_u: 3.0,
            sigma_w: 1.5,
            xlu: 200.0,
            xlw: 20.0,
            ylu: 0.0,
            zlu: 0.0,
            ylw: 0.0,
            zlw: 0.0,
            shape: SpectrumShape::VonKarman,
            uw_cospectrum: false,
        };
        let pts: Vec<SynthPoint> = (0..71)
            .map(|k| {
                let y = -812.0 + 1624.0 * k as f64 / 70.0;
                SynthPoint {
                    node: k,
                    lateral_m: y,
                    height_m: 60.0 + 18.0 * (1.0 - (y / 812.0).powi(2)),
                    turbulence: turb,
                    share: 1.0,
                    member: None,
                }
            })
            .collect();
        let (cu, cw) = ([0.0, 10.0, 10.0], [0.0, 6.5, 3.0]);
        let chain = Chain::new(&pts, cu, cw);
        for a in 0..71 {
            for b in a + 1..71 {
                let (mut su, mut sw) = (0.0, 0.0);
                for k in a + 1..=b {
                    su += chain.gap[k].0;
                    sw += chain.gap[k].1;
                }
                let dy = pts[b].lateral_m - pts[a].lateral_m;
                let dz = pts[b].height_m - pts[a].height_m;
                let d = |c: [f64; 3]| ((c[1] * dy).powi(2) + (c[2] * dz).powi(2)).sqrt();
                assert!(
                    su >= d(cu) * (1.0 - 1e-12) && su / d(cu) - 1.0 < 1e-3,
                    "{a}-{b}"
                );
                assert!(
                    sw >= d(cw) * (1.0 - 1e-12) && sw / d(cw) - 1.0 < 1e-3,
                    "{a}-{b}"
                );
            }
        }
    }
}
