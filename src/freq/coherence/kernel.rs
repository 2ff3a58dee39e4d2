//! The entries of the coherence operator: the u, w and u-w coherences of two load nodes at a
//! circular frequency ω (thesis Eq. 43-47), with the load-lumping correction of appendix A
//! (J_ii of Eq. A4 on the diagonal, the double integral of Eq. A5 along one member).
//!
//! Three ways to the same numbers, for three uses:
//! - [`PairKernel::pair`] for one [`Pair`] of precomputed geometry (any coherence model; the
//!   dense oracle and the ESDU 86010 model use it);
//! - [`ExpClasses`], the exponential model for many pair classes at once (vectorised);
//! - [`ExpNodes`], the exponential model from the two nodes' own data, for a whole row of a
//!   block at once, with nothing stored per pair (the hierarchical representation).

use super::pairs::{exp_dead_omega, EsduPair, Pair};
use crate::freq::loads::LoadNode;
use crate::numeric::fastexp::{exp_neg, one_minus_exp_neg_over as g};
use crate::structure::lumping::{corrected_pair_correlation, j_self, tributary_gap, LoadLumping};
use crate::wind::{CoherenceModel, Separation};
use std::f64::consts::PI;

/// What every representation needs to evaluate a pair's coherences: the model, the lumping,
/// and per load node its loaded length, mean speed and unit separation along its member (for
/// J_ii, which the thesis takes at the member's direction, Eq. A6).
pub struct PairKernel {
    pub(crate) coherence: CoherenceModel,
    pub(crate) lumping: LoadLumping,
    /// Interference length l of each load node, m.
    pub(crate) l: Vec<f64>,
    /// Mean speed at each load node, m/s.
    pub(crate) speed: Vec<f64>,
    /// Unit separation along each load node's member (wind-frame components).
    pub(crate) unit: Vec<Separation>,
    /// ESDU 86010 constants (u, w) of each node's unit separation along its member.
    pub(crate) unit_esdu: Vec<[EsduPair; 2]>,
}

impl PairKernel {
    /// The u, w and u-w coherences of pair `p` at `omega` (rad/s) with the lumping correction
    /// (Eq. 43-47, app. A: J_ii on the diagonal, Eq. A5 along one member).
    pub(crate) fn pair(&self, p: &Pair, omega: f64) -> [f64; 3] {
        if self.lumping == LoadLumping::Nodal {
            if p.a == p.b {
                return [1.0; 3];
            }
            let (lu, lw) = p.ln_coherence(&self.coherence, omega);
            return [lu.exp(), lw.exp(), (0.5 * (lu + lw)).exp()];
        }
        if p.a == p.b {
            return self.diagonal(p.a, omega);
        }
        let (lu, lw) = p.ln_coherence(&self.coherence, omega);
        let luw = 0.5 * (lu + lw); // Eq. 47
        if p.same_member && p.ds > 0.0 {
            let (la, lb) = (self.l[p.a], self.l[p.b]);
            let f = |lc: f64| corrected_pair_correlation(-lc / p.ds, la, lb, p.gap);
            [f(lu), f(lw), f(luw)]
        } else {
            [lu.exp(), lw.exp(), luw.exp()]
        }
    }

    /// J_ii (Eq. A4) of load node `a` for u, w and u-w at `omega` (1 with nodal lumping).
    pub(crate) fn diagonal(&self, a: usize, omega: f64) -> [f64; 3] {
        if self.lumping == LoadLumping::Nodal {
            return [1.0; 3];
        }
        let (du, dw) = self.unit_decay(a, omega);
        let l = self.l[a];
        [j_self(du, l), j_self(dw, l), j_self(0.5 * (du + dw), l)]
    }

    /// Equivalent decays (u, w) per metre along the member of load node `a` (Eq. A6 at unit
    /// separation, as the thesis does for J_ii).
    pub(crate) fn unit_decay(&self, a: usize, omega: f64) -> (f64, f64) {
        let unit = &self.unit[a];
        let u = self.speed[a];
        match self.coherence {
            CoherenceModel::Exponential { cu, cw } => {
                let d = |c: [f64; 3]| ((c[1] * unit.dy).powi(2) + (c[2] * unit.dz).powi(2)).sqrt();
                let f = omega / (2.0 * PI * u);
                (f * d(cu), f * d(cw))
            }
            CoherenceModel::Esdu86010 => {
                let [eu, ew] = &self.unit_esdu[a];
                let w2 = omega * omega / (u * u);
                (-eu.ln_chi(w2, 1.15, 0.75), -ew.ln_chi(w2, 0.65, 0.65))
            }
        }
    }
}

/// The exponential coherences (Eq. 43-44, 47) of the dense pair classes with the app. A
/// correction, in a form evaluated for all classes at once: kernel c (u, w, u-w) of class k is
/// e^(−ω a) g(ω b) g(ω c) with g(x) = (1 − e^(−x))/x and `abc[3k + c]` = (a, b, c) per rad/s,
/// the same values as [`PairKernel::pair`] (which the dense oracle uses).
pub(crate) struct ExpClasses {
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
}

impl ExpClasses {
    pub(crate) fn new(
        classes: &[(Pair, f64)],
        l: &[f64],
        cu: [f64; 3],
        cw: [f64; 3],
        lumping: LoadLumping,
    ) -> Self {
        let n = 3 * classes.len();
        let (mut a, mut b, mut c) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        for (p, _) in classes {
            let d = |k: [f64; 3]| {
                ((k[0] * p.sep.dx).powi(2) + (k[1] * p.sep.dy).powi(2) + (k[2] * p.sep.dz).powi(2))
                    .sqrt()
            };
            let (ku, kw) = (d(cu) / (PI * p.sum_speed), d(cw) / (PI * p.sum_speed));
            for kappa in [ku, kw, 0.5 * (ku + kw)] {
                if lumping == LoadLumping::AppA && p.same_member && p.ds > 0.0 {
                    let (la, lb) = (l[p.a], l[p.b]);
                    a.push(kappa * p.gap / p.ds);
                    b.push(kappa * la / p.ds);
                    c.push(kappa * lb / p.ds);
                } else {
                    a.push(kappa);
                    b.push(0.0);
                    c.push(0.0);
                }
            }
        }
        ExpClasses { a, b, c }
    }

    /// The coherences of the first `live` classes at ω (rad/s), appended to `out` (written in
    /// place: no allocation per frequency once `out` has grown).
    pub(crate) fn eval(&self, omega: f64, live: usize, out: &mut Vec<[f64; 3]>) {
        let n = 3 * live;
        let start = out.len();
        out.resize(start + live, [0.0; 3]);
        let flat = out[start..].as_flattened_mut();
        let (a, b, c) = (&self.a[..n], &self.b[..n], &self.c[..n]);
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx512f") {
                // SAFETY: the feature this function is compiled for was detected just above.
                unsafe { exp_kernels_avx512(omega, a, b, c, flat) };
            } else if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
            {
                // SAFETY: as above.
                unsafe { exp_kernels_avx2(omega, a, b, c, flat) };
            } else {
                exp_kernels(omega, a, b, c, flat);
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        exp_kernels(omega, a, b, c, flat);
    }
}

/// out_i = e^(−ω a_i) g(ω b_i) g(ω c_i), g(x) = (1 − e^(−x))/x (see [`ExpClasses`]).
#[inline(always)]
fn exp_kernels(omega: f64, a: &[f64], b: &[f64], c: &[f64], out: &mut [f64]) {
    for (((o, a), b), c) in out.iter_mut().zip(a).zip(b).zip(c) {
        *o = exp_neg(omega * a) * g(omega * b) * g(omega * c);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn exp_kernels_avx512(omega: f64, a: &[f64], b: &[f64], c: &[f64], out: &mut [f64]) {
    exp_kernels(omega, a, b, c, out);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn exp_kernels_avx2(omega: f64, a: &[f64], b: &[f64], c: &[f64], out: &mut [f64]) {
    exp_kernels(omega, a, b, c, out);
}

/// e^(−κ g) G(κ s_a) G(κ s_b), G(x) = (1 − e^(−x))/x: app. A's average of e^(−κ|Δ|/Δs) over
/// two loaded lengths s_a Δs, s_b Δs a gap g Δs apart (per unit Δs; `structure::lumping::
/// corrected_pair_correlation`), the point coherence e^(−κ) with g = 1, s = 0.
#[inline(always)]
fn lumped_exp(kappa: f64, gap: f64, sa: f64, sb: f64) -> f64 {
    exp_neg(kappa * gap) * g(kappa * sa) * g(kappa * sb)
}

/// The exponential coherences (Eq. 43-44, 47, with app. A or nodal lumping) of any pair of
/// load nodes computed from the two nodes' data, nothing stored per pair: what lets the
/// hierarchical representation grow like N log N in memory and set-up as well as in work.
/// The same numbers as [`PairKernel::pair`] on the pair's geometry (to rounding). The nodes
/// are stored in the order of a permutation (the cluster tree's), so that a block's columns
/// are a contiguous range and a row is one vectorised pass.
pub(crate) struct ExpNodes {
    /// Wind-frame coordinates of each node (along-wind, lateral, vertical), m.
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    /// Mean speed Ū_a, m/s (a pair's decay divides by Ū_a + Ū_b, Eq. 43-44).
    speed: Vec<f64>,
    /// Interference length, m.
    l: Vec<f64>,
    member: Vec<u32>,
    /// Position in the member's node list, and the loaded length toward the previous and the
    /// next node ([`LoadNode::half`]), m.
    order: Vec<u32>,
    half0: Vec<f64>,
    half1: Vec<f64>,
    /// The decays per rad/s of each node's own u and w lumping (J_ii), 1/m.
    unit: Vec<(f64, f64)>,
    cu: [f64; 3],
    cw: [f64; 3],
    app_a: bool,
}

impl ExpNodes {
    /// `pos`: wind-frame coordinates of the load nodes (along-wind, lateral, vertical), m;
    /// `perm[k]`: the load node stored at position k.
    pub(crate) fn new(
        nodes: &[LoadNode],
        pos: &[[f64; 3]],
        kernel: &PairKernel,
        cu: [f64; 3],
        cw: [f64; 3],
        perm: &[usize],
    ) -> Self {
        let take = |f: &dyn Fn(usize) -> f64| perm.iter().map(|&a| f(a)).collect::<Vec<f64>>();
        ExpNodes {
            x: take(&|a| pos[a][0]),
            y: take(&|a| pos[a][1]),
            z: take(&|a| pos[a][2]),
            speed: take(&|a| kernel.speed[a]),
            l: take(&|a| kernel.l[a]),
            member: perm.iter().map(|&a| nodes[a].member as u32).collect(),
            order: perm.iter().map(|&a| nodes[a].pos as u32).collect(),
            half0: take(&|a| nodes[a].half[0]),
            half1: take(&|a| nodes[a].half[1]),
            unit: perm.iter().map(|&a| kernel.unit_decay(a, 1.0)).collect(),
            cu,
            cw,
            app_a: kernel.lumping == LoadLumping::AppA,
        }
    }

    /// The three coherences of node `a` with the nodes `cols` (positions in the stored
    /// order) at `omega` (rad/s): u into `out[j]`, w into `out[n + j]`, u-w into `out[2n + j]`
    /// (n = the number of columns).
    pub(crate) fn line(&self, a: usize, cols: std::ops::Range<usize>, omega: f64, out: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx512f") {
                // SAFETY: the feature this function is compiled for was detected just above.
                unsafe { self.line_avx512(a, cols, omega, out) };
                return;
            } else if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
            {
                // SAFETY: as above.
                unsafe { self.line_avx2(a, cols, omega, out) };
                return;
            }
        }
        self.line_impl(a, cols, omega, out);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2,fma")]
    fn line_avx512(&self, a: usize, cols: std::ops::Range<usize>, omega: f64, out: &mut [f64]) {
        self.line_impl(a, cols, omega, out);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn line_avx2(&self, a: usize, cols: std::ops::Range<usize>, omega: f64, out: &mut [f64]) {
        self.line_impl(a, cols, omega, out);
    }

    /// One branch-free pass over the columns (selects only, so that it vectorises), then the
    /// diagonal entry if `a` is among them.
    #[inline(always)]
    fn line_impl(&self, a: usize, cols: std::ops::Range<usize>, omega: f64, out: &mut [f64]) {
        let (c0, n) = (cols.start, cols.len());
        let (ou, rest) = out[..3 * n].split_at_mut(n);
        let (ow, ouw) = rest.split_at_mut(n);
        let (xa, ya, za) = (self.x[a], self.y[a], self.z[a]);
        let (ua, la, ma, ka) = (self.speed[a], self.l[a], self.member[a], self.order[a]);
        let (h0a, h1a) = (self.half0[a], self.half1[a]);
        let (cu, cw) = (self.cu, self.cw);
        let sq = |c: f64| c * c;
        let (cu0, cu1, cu2) = (sq(cu[0]), sq(cu[1]), sq(cu[2]));
        let (cw0, cw1, cw2) = (sq(cw[0]), sq(cw[1]), sq(cw[2]));
        let c1 = c0 + n;
        let (bx, by, bz) = (&self.x[c0..c1], &self.y[c0..c1], &self.z[c0..c1]);
        let (bu, bl, bm) = (&self.speed[c0..c1], &self.l[c0..c1], &self.member[c0..c1]);
        let (bk, b0, b1) = (
            &self.order[c0..c1],
            &self.half0[c0..c1],
            &self.half1[c0..c1],
        );
        let k = omega / PI;
        for j in 0..n {
            let (dx, dy, dz) = (bx[j] - xa, by[j] - ya, bz[j] - za);
            let (dx2, dy2, dz2) = (dx * dx, dy * dy, dz * dz);
            let du = (cu0 * dx2 + cu1 * dy2 + cu2 * dz2).sqrt();
            let dw = (cw0 * dx2 + cw1 * dy2 + cw2 * dz2).sqrt();
            let f = k / (ua + bu[j]);
            let (ku, kw) = (f * du, f * dw);
            let kuw = 0.5 * (ku + kw);
            let ds = (dy2 + dz2).sqrt();
            let same = self.app_a & (bm[j] == ma) & (ds > 0.0);
            let ta = if bk[j] > ka { h1a } else { h0a };
            let tb = if ka > bk[j] { b1[j] } else { b0[j] };
            let inv = 1.0 / ds.max(1e-300);
            // (`structure::lumping::tributary_gap`, written out so that the loop vectorises.)
            let gap = if same {
                (ds - ta - tb).max(0.0) * inv
            } else {
                1.0
            };
            let sa = if same { la * inv } else { 0.0 };
            let sb = if same { bl[j] * inv } else { 0.0 };
            ou[j] = lumped_exp(ku, gap, sa, sb);
            ow[j] = lumped_exp(kw, gap, sa, sb);
            ouw[j] = lumped_exp(kuw, gap, sa, sb);
        }
        if cols.contains(&a) {
            let j = a - c0;
            let v = if self.app_a {
                let (du, dw) = self.unit[a];
                let (du, dw) = (omega * du, omega * dw);
                [j_self(du, la), j_self(dw, la), j_self(0.5 * (du + dw), la)]
            } else {
                [1.0; 3]
            };
            (ou[j], ow[j], ouw[j]) = (v[0], v[1], v[2]);
        }
    }

    /// The circular frequency (rad/s) above which the coherences of the nodes at positions
    /// `a` and `b` are provably below e^(−60) ([`super::pairs::exp_dead_omega`] on the pair's
    /// geometry, as the dense pairs take it).
    pub(crate) fn dead_omega(&self, a: usize, b: usize) -> f64 {
        if a == b {
            return f64::INFINITY;
        }
        let sep = Separation {
            dx: (self.x[b] - self.x[a]).abs(),
            dy: (self.y[b] - self.y[a]).abs(),
            dz: (self.z[b] - self.z[a]).abs(),
        };
        let ds = (sep.dy * sep.dy + sep.dz * sep.dz).sqrt();
        if ds <= 0.0 {
            return f64::INFINITY;
        }
        let ratio = if self.member[a] == self.member[b] {
            let (ka, kb) = (self.order[a], self.order[b]);
            let ta = if kb > ka {
                self.half1[a]
            } else {
                self.half0[a]
            };
            let tb = if ka > kb {
                self.half1[b]
            } else {
                self.half0[b]
            };
            tributary_gap(ds, ta, tb) / ds
        } else {
            1.0
        };
        exp_dead_omega(&sep, self.speed[a] + self.speed[b], self.cu, self.cw, ratio)
    }
}
