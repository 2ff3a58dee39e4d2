//! The entries of the coherence operator: the u, w and u-w coherences of two load nodes at a
//! circular frequency ω (thesis Eq. 43-47), with the load-lumping correction of appendix A
//! (J_ii of Eq. A4 on the diagonal, the double integral of Eq. A5 along one member).
//!
//! Three ways to the same numbers, for three uses:
//! - [`PairKernel::pair`] for one [`Pair`] of precomputed geometry (any coherence model; the
//!   dense oracle and the ESDU 86010 model use it);
//! - [`ExpClasses`], the exponential model for many pair classes at once (vectorised);
//! - [`NodeEntries`], the exponential or ESDU 86010 model from the two nodes' own data (ESDU's
//!   mean-height turbulence from a verified interpolant of the site's profile,
//!   [`HeightProfile`]), for a whole row of a block at once, with nothing stored per pair (the
//!   hierarchical representation).

#[cfg(test)]
use super::pairs::{esdu_dead_omega, exp_dead_omega};
use super::pairs::{EsduPair, Pair};
use crate::numeric::fastexp::{exp, exp_neg, ln_pos, one_minus_exp_neg_over as g, pow_pos};
#[cfg(test)]
use crate::structure::lumping::tributary_gap;
use crate::structure::lumping::LoadNode;
use crate::structure::lumping::{corrected_pair_correlation, j_self, LoadLumping};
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

/// −ln χ of ESDU 86010 (Eq. 45) for a pair with squared separation `d2` = `dy2` + `dz2` (m²),
/// length scales `yl`, `zl` (m) at its mean height, w² = ω²Δ²/Ū_m² = `w2` and the component's
/// (k, p): [`EsduPair::new`] and [`EsduPair::ln_chi`] with the powers as e^(p ln x)
/// ([`pow_pos`]), branch-free so that a row vectorises; 0 at zero separation.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn esdu_decay(d2: f64, dy2: f64, dz2: f64, yl: f64, zl: f64, w2: f64, k: f64, p: f64) -> f64 {
    let r = d2 / (2.0 * (yl * yl * dy2 + zl * zl * dz2).sqrt()).max(1e-300);
    let ln_r = ln_pos(r);
    let base = (0.747 * r) * (0.747 * r);
    let b = 0.175 * exp(0.2 * ln_r);
    let c0 = 1.6 * exp(0.13 * ln_r);
    let c = (c0 * exp(-b * ln_pos(base + w2))).max(1.0);
    let v = k * pow_pos(base + c * c * w2, p);
    if d2 > 0.0 {
        v
    } else {
        0.0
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

/// The u, w and u-w coherences of a pair from their decays `k` (−ln χ at the pair's distance
/// `ds`, m): with app. A along one member (`same`) the average of e^(−k|Δ|/Δs) over the two
/// loaded lengths `la`, `lb` (m) whose tributary ends `ta`, `tb` (m) face each other
/// ([`lumped_exp`], the gap of `structure::lumping::tributary_gap` written out), else e^(−k).
/// Selects only, so that a row vectorises.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn lumped_triplet(
    k: [f64; 3],
    ds: f64,
    same: bool,
    ta: f64,
    tb: f64,
    la: f64,
    lb: f64,
) -> [f64; 3] {
    let inv = 1.0 / ds.max(1e-300);
    let gap = if same {
        (ds - ta - tb).max(0.0) * inv
    } else {
        1.0
    };
    let sa = if same { la * inv } else { 0.0 };
    let sb = if same { lb * inv } else { 0.0 };
    // Written out: `k.map(..)` is not inlined into the row's loop, which then stays scalar.
    [
        lumped_exp(k[0], gap, sa, sb),
        lumped_exp(k[1], gap, sa, sb),
        lumped_exp(k[2], gap, sa, sb),
    ]
}

/// The exponential (Eq. 43-44) or ESDU 86010 (Eq. 45-46) coherences, with Eq. 47 and app. A or
/// nodal lumping, of any pair of load nodes computed from the two nodes' data, nothing stored
/// per pair: what lets the
/// hierarchical representation grow like N log N in memory and set-up as well as in work.
/// The same numbers as [`PairKernel::pair`] on the pair's geometry (to rounding). The nodes
/// are stored in the order of a permutation (the cluster tree's), so that a block's columns
/// are a contiguous range and a row is one vectorised pass.
pub(crate) struct NodeEntries {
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
    /// The decays per rad/s of each node's own u and w lumping (J_ii), 1/m (exponential).
    unit: Vec<(f64, f64)>,
    decay: Decay,
    app_a: bool,
}

/// What [`NodeEntries::block_dead_bound`] needs of a range of nodes.
struct RangeBox {
    lo: [f64; 3],
    hi: [f64; 3],
    speed: f64,
    half: f64,
    h: (f64, f64),
    member: Option<u32>,
}

/// How a pair's decay follows from the two nodes' data.
enum Decay {
    /// Eq. 43-44: ωD/(π(Ū_a + Ū_b)) with the decay coefficients of u and w.
    Exponential { cu: [f64; 3], cw: [f64; 3] },
    /// Eq. 45-46 at the pair's mean height.
    Esdu(EsduNodes),
}

/// What ESDU 86010 needs per node (in the stored order): its height, the constants of its unit
/// separation along its member (J_ii), and the site's profile.
struct EsduNodes {
    h: Vec<f64>,
    unit_esdu: Vec<[EsduPair; 2]>,
    profile: HeightProfile,
}

impl EsduNodes {
    /// The profile's five values at the mean heights of node height `ha` (m) with the nodes
    /// `cols` (at most [`CHUNK`]) into `out[v][j]`: the whole chunk at once (Chebyshev) or
    /// per pair (the table).
    #[inline(always)]
    fn profile_chunk(&self, ha: f64, cols: std::ops::Range<usize>, out: &mut [[f64; CHUNK]; 5]) {
        let mut zm = [0.0f64; CHUNK];
        let m = cols.len().min(CHUNK);
        for (z, &hb) in zm[..m].iter_mut().zip(&self.h[cols]) {
            *z = 0.5 * (ha + hb);
        }
        match &self.profile.cheb {
            Some(ch) => ch.chunk(&zm[..m], out),
            None => {
                for (j, &z) in zm[..m].iter().enumerate() {
                    for (p, x) in out.iter_mut().zip(self.profile.at(z)) {
                        p[j] = x;
                    }
                }
            }
        }
    }
}

/// The mean speed and the ESDU 86010 length scales (Ū, ʸL_u, ᶻL_u, ʸL_w, ᶻL_w; Eq. 46) of the
/// site against height over the mean heights of the load nodes' pairs, equal to the site's own
/// values to [`HeightProfile::TOLERANCE`]: a Chebyshev interpolant of degree 7, 15, 31 or 63
/// where one gets there (checked at 257 heights), else a four-point Lagrange interpolant on a
/// uniform grid, built by halving the spacing until it is within the tolerance at the quarter
/// points of every cell (where the error of a cubic interpolant peaks); refused (`None`) when
/// neither gets there, e.g. across a kink of the profile, and the pairs then take the dense
/// representation.
pub(crate) struct HeightProfile {
    z0: f64,
    dz: f64,
    values: Vec<[f64; 5]>,
    /// Where a Chebyshev interpolant of degree ≤ 64 reaches the tolerance (a smooth profile
    /// over the heights, as a deck's): evaluated for a whole chunk of pairs at once, without
    /// the table's lookups.
    cheb: Option<Chebyshev>,
}

/// Σ c_k T_k((z − centre)/half) for the five values of [`HeightProfile`].
struct Chebyshev {
    centre: f64,
    half: f64,
    coef: Vec<[f64; 5]>,
}

impl Chebyshev {
    /// The interpolant of `f` at the `n` Chebyshev points of [lo, hi].
    fn new(f: &dyn Fn(f64) -> [f64; 5], lo: f64, hi: f64, n: usize) -> Self {
        let (centre, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        let x: Vec<f64> = (0..n)
            .map(|i| (PI * (i as f64 + 0.5) / n as f64).cos())
            .collect();
        let fx: Vec<[f64; 5]> = x.iter().map(|x| f(centre + half * x)).collect();
        let coef = (0..n)
            .map(|k| {
                let scale = if k == 0 { 1.0 } else { 2.0 } / n as f64;
                std::array::from_fn(|v| {
                    scale
                        * (0..n)
                            .map(|i| fx[i][v] * (PI * k as f64 * (i as f64 + 0.5) / n as f64).cos())
                            .sum::<f64>()
                })
            })
            .collect();
        Chebyshev { centre, half, coef }
    }

    fn at(&self, z: f64) -> [f64; 5] {
        let t = (z - self.centre) / self.half;
        std::array::from_fn(|v| {
            let (mut b1, mut b2) = (0.0, 0.0);
            for c in self.coef[1..].iter().rev() {
                let b0 = 2.0 * t * b1 - b2 + c[v];
                b2 = b1;
                b1 = b0;
            }
            t * b1 - b2 + self.coef[0][v]
        })
    }

    /// The five values at every height of `z` (at most [`CHUNK`]) into `out[v][j]`, by
    /// Clenshaw's recurrence with the pairs innermost (so that it vectorises).
    #[inline(always)]
    fn chunk(&self, z: &[f64], out: &mut [[f64; CHUNK]; 5]) {
        let m = z.len().min(CHUNK);
        let mut t = [0.0f64; CHUNK];
        let inv = 1.0 / self.half;
        for (t, z) in t[..m].iter_mut().zip(&z[..m]) {
            *t = (z - self.centre) * inv;
        }
        // Eight pairs at a time with the five recurrences' states in registers (the
        // coefficients outermost would send every state through memory at every degree).
        const L: usize = 8;
        for j0 in (0..m).step_by(L) {
            let tj: [f64; L] = std::array::from_fn(|l| t[(j0 + l).min(m - 1)]);
            let mut b1 = [[0.0f64; L]; 5];
            let mut b2 = [[0.0f64; L]; 5];
            for c in self.coef[1..].iter().rev() {
                for v in 0..5 {
                    for l in 0..L {
                        let b0 = 2.0 * tj[l] * b1[v][l] - b2[v][l] + c[v];
                        b2[v][l] = b1[v][l];
                        b1[v][l] = b0;
                    }
                }
            }
            for (v, o) in out.iter_mut().enumerate() {
                let c0 = self.coef[0][v];
                for l in 0..L.min(m - j0) {
                    o[j0 + l] = tj[l] * b1[v][l] - b2[v][l] + c0;
                }
            }
        }
    }
}

/// Pairs per chunk of the ESDU 86010 rows.
const CHUNK: usize = 64;

impl HeightProfile {
    /// Relative accuracy of every interpolated value.
    pub(crate) const TOLERANCE: f64 = 1e-12;

    /// The profile of `site` at reference speed `speed` (m/s) over heights `z_lo..=z_hi` (m).
    pub(crate) fn new(site: &crate::wind::Site, speed: f64, z_lo: f64, z_hi: f64) -> Option<Self> {
        let exact = |z: f64| {
            let t = site.point(z, speed);
            [t.mean_speed, t.ylu, t.zlu, t.ylw, t.zlw]
        };
        if !(z_lo.is_finite() && z_hi.is_finite() && z_hi >= z_lo) {
            return None;
        }
        if z_hi - z_lo <= 1e-9 * z_hi.abs().max(1.0) {
            let v = exact(0.5 * (z_lo + z_hi));
            return v.iter().all(|x| x.is_finite()).then_some(HeightProfile {
                z0: z_lo,
                dz: 0.0,
                values: vec![v],
                cheb: None,
            });
        }
        let close = |a: [f64; 5], b: [f64; 5]| {
            a.iter()
                .zip(&b)
                .all(|(x, y)| (x - y).abs() <= Self::TOLERANCE * y.abs())
        };
        for n in [8usize, 16, 32, 64] {
            let ch = Chebyshev::new(&exact, z_lo, z_hi, n);
            let ok = (0..=256).all(|i| {
                let z = z_lo + (z_hi - z_lo) * i as f64 / 256.0;
                close(ch.at(z), exact(z))
            });
            if ok && ch.coef.iter().flatten().all(|c| c.is_finite()) {
                return Some(HeightProfile {
                    z0: z_lo,
                    dz: 0.0,
                    values: Vec::new(),
                    cheb: Some(ch),
                });
            }
        }
        let mut cells = 16usize;
        while cells <= 1 << 15 {
            let dz = (z_hi - z_lo) / cells as f64;
            // One extra node below and two above, so that every cell has its four-point stencil.
            let z0 = z_lo - dz;
            let values: Vec<[f64; 5]> = (0..cells + 4).map(|i| exact(z0 + i as f64 * dz)).collect();
            if values.iter().flatten().any(|x| !x.is_finite()) {
                return None;
            }
            let p = HeightProfile {
                z0,
                dz,
                values,
                cheb: None,
            };
            let ok = (0..cells).all(|c| {
                [0.25, 0.5, 0.75].iter().all(|f| {
                    let z = z_lo + (c as f64 + f) * dz;
                    let (a, b) = (p.at(z), exact(z));
                    a.iter()
                        .zip(&b)
                        .all(|(x, y)| (x - y).abs() <= Self::TOLERANCE * y.abs())
                })
            });
            if ok {
                return Some(p);
            }
            cells *= 2;
        }
        None
    }

    /// The interpolated values at height `z` (m), inside the built range.
    #[inline(always)]
    pub(crate) fn at(&self, z: f64) -> [f64; 5] {
        if let Some(c) = &self.cheb {
            return c.at(z);
        }
        if self.dz == 0.0 {
            return self.values[0];
        }
        let t = (z - self.z0) / self.dz;
        let i = (t.floor() as usize).clamp(1, self.values.len() - 3);
        let x = t - i as f64; // in [0, 1] within cell i
                              // Lagrange weights on the nodes i−1, i, i+1, i+2 (at −1, 0, 1, 2).
        let w = [
            -x * (x - 1.0) * (x - 2.0) / 6.0,
            (x + 1.0) * (x - 1.0) * (x - 2.0) / 2.0,
            -(x + 1.0) * x * (x - 2.0) / 2.0,
            (x + 1.0) * x * (x - 1.0) / 6.0,
        ];
        let v = &self.values;
        std::array::from_fn(|k| {
            w[0] * v[i - 1][k] + w[1] * v[i][k] + w[2] * v[i + 1][k] + w[3] * v[i + 2][k]
        })
    }
}

impl NodeEntries {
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
        Self::with_decay(nodes, pos, kernel, Decay::Exponential { cu, cw }, perm)
    }

    /// The ESDU 86010 entries (Eq. 45-46) of the load nodes at heights `heights` (m, load-node
    /// order) with the site's `profile` over their range.
    pub(crate) fn esdu(
        nodes: &[LoadNode],
        pos: &[[f64; 3]],
        kernel: &PairKernel,
        heights: &[f64],
        profile: HeightProfile,
        perm: &[usize],
    ) -> Self {
        let e = EsduNodes {
            h: perm.iter().map(|&a| heights[a]).collect(),
            unit_esdu: perm.iter().map(|&a| kernel.unit_esdu[a]).collect(),
            profile,
        };
        Self::with_decay(nodes, pos, kernel, Decay::Esdu(e), perm)
    }

    fn with_decay(
        nodes: &[LoadNode],
        pos: &[[f64; 3]],
        kernel: &PairKernel,
        decay: Decay,
        perm: &[usize],
    ) -> Self {
        let take = |f: &dyn Fn(usize) -> f64| perm.iter().map(|&a| f(a)).collect::<Vec<f64>>();
        let exponential = matches!(decay, Decay::Exponential { .. });
        NodeEntries {
            x: take(&|a| pos[a][0]),
            y: take(&|a| pos[a][1]),
            z: take(&|a| pos[a][2]),
            speed: take(&|a| kernel.speed[a]),
            l: take(&|a| kernel.l[a]),
            member: perm.iter().map(|&a| nodes[a].member as u32).collect(),
            order: perm.iter().map(|&a| nodes[a].pos as u32).collect(),
            half0: take(&|a| nodes[a].half[0]),
            half1: take(&|a| nodes[a].half[1]),
            unit: if exponential {
                perm.iter().map(|&a| kernel.unit_decay(a, 1.0)).collect()
            } else {
                Vec::new()
            },
            decay,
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

    /// One pass over the columns, then the diagonal entry if `a` is among them.
    #[inline(always)]
    fn line_impl(&self, a: usize, cols: std::ops::Range<usize>, omega: f64, out: &mut [f64]) {
        match &self.decay {
            Decay::Exponential { cu, cw } => self.exp_line(a, cols.clone(), omega, *cu, *cw, out),
            Decay::Esdu(e) => self.esdu_line(e, a, cols.clone(), omega, out),
        }
        if cols.contains(&a) {
            let (c0, n) = (cols.start, cols.len());
            let j = a - c0;
            let la = self.l[a];
            let v = if !self.app_a {
                [1.0; 3]
            } else {
                let (du, dw) = match &self.decay {
                    Decay::Exponential { .. } => {
                        let (du, dw) = self.unit[a];
                        (omega * du, omega * dw)
                    }
                    Decay::Esdu(e) => {
                        let [eu, ew] = &e.unit_esdu[a];
                        let w2 = omega * omega / (self.speed[a] * self.speed[a]);
                        (-eu.ln_chi(w2, 1.15, 0.75), -ew.ln_chi(w2, 0.65, 0.65))
                    }
                };
                [j_self(du, la), j_self(dw, la), j_self(0.5 * (du + dw), la)]
            };
            (out[j], out[n + j], out[2 * n + j]) = (v[0], v[1], v[2]);
        }
    }

    /// The ESDU 86010 coherences (Eq. 45-47, app. A along one member) of node `a` with `cols`:
    /// the pair constants of [`EsduPair::new`] at the pair's mean height, from the profile.
    #[inline(always)]
    fn esdu_line(
        &self,
        e: &EsduNodes,
        a: usize,
        cols: std::ops::Range<usize>,
        omega: f64,
        out: &mut [f64],
    ) {
        let (c0, n) = (cols.start, cols.len());
        let (ou, rest) = out[..3 * n].split_at_mut(n);
        let (ow, ouw) = rest.split_at_mut(n);
        let (ya, za, ha) = (self.y[a], self.z[a], e.h[a]);
        let (la, ma, ka) = (self.l[a], self.member[a], self.order[a]);
        let (h0a, h1a) = (self.half0[a], self.half1[a]);
        let w_sq = omega * omega;
        // In chunks: the profile's values at the pairs' mean heights first (a table lookup),
        // then one branch-free pass over slices of the chunk's length, which vectorises.
        let mut prof = [[0.0f64; CHUNK]; 5];
        let mut start = 0;
        while start < n {
            let m = (n - start).min(CHUNK);
            let (b0, b1) = (c0 + start, c0 + start + m);
            e.profile_chunk(ha, b0..b1, &mut prof);
            let [um, ylu, zlu, ylw, zlw] = &prof;
            let (um, ylu, zlu, ylw, zlw) = (&um[..m], &ylu[..m], &zlu[..m], &ylw[..m], &zlw[..m]);
            let (by, bz, bl) = (&self.y[b0..b1], &self.z[b0..b1], &self.l[b0..b1]);
            let (bm, bk) = (&self.member[b0..b1], &self.order[b0..b1]);
            let (bh0, bh1) = (&self.half0[b0..b1], &self.half1[b0..b1]);
            let (ou, ow, ouw) = (
                &mut ou[start..start + m],
                &mut ow[start..start + m],
                &mut ouw[start..start + m],
            );
            for j in 0..m {
                let (dy, dz) = (by[j] - ya, bz[j] - za);
                let (dy2, dz2) = (dy * dy, dz * dz);
                let d2 = dy2 + dz2;
                let w2 = w_sq / (um[j] * um[j]) * d2;
                let ku = esdu_decay(d2, dy2, dz2, ylu[j], zlu[j], w2, 1.15, 0.75);
                let kw = esdu_decay(d2, dy2, dz2, ylw[j], zlw[j], w2, 0.65, 0.65);
                let kuw = 0.5 * (ku + kw);
                let ds = d2.sqrt();
                let same = self.app_a & (bm[j] == ma) & (ds > 0.0);
                let ta = if bk[j] > ka { h1a } else { h0a };
                let tb = if ka > bk[j] { bh1[j] } else { bh0[j] };
                [ou[j], ow[j], ouw[j]] = lumped_triplet([ku, kw, kuw], ds, same, ta, tb, la, bl[j]);
            }
            start += m;
        }
    }

    /// The exponential coherences of node `a` with `cols`: one branch-free pass (selects only,
    /// so that it vectorises).
    #[inline(always)]
    fn exp_line(
        &self,
        a: usize,
        cols: std::ops::Range<usize>,
        omega: f64,
        cu: [f64; 3],
        cw: [f64; 3],
        out: &mut [f64],
    ) {
        let (c0, n) = (cols.start, cols.len());
        let (ou, rest) = out[..3 * n].split_at_mut(n);
        let (ow, ouw) = rest.split_at_mut(n);
        let (xa, ya, za) = (self.x[a], self.y[a], self.z[a]);
        let (ua, la, ma, ka) = (self.speed[a], self.l[a], self.member[a], self.order[a]);
        let (h0a, h1a) = (self.half0[a], self.half1[a]);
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
            [ou[j], ow[j], ouw[j]] = lumped_triplet([ku, kw, kuw], ds, same, ta, tb, la, bl[j]);
        }
    }

    /// An upper bound (rad/s) of the dead frequencies ([`super::pairs::esdu_dead_omega`],
    /// [`super::pairs::exp_dead_omega`]) of every pair of the block `rows` × `cols` (positions
    /// in the stored order), from the two ranges' bounding boxes, so that the set-up costs
    /// O(size) per block instead of O(size²). Every pair's separation is at least the boxes'
    /// distance Δ_min; its app. A gap ratio g/Δs at least (Δ_min − t_a − t_b)/Δ_min with the
    /// largest tributary halves of either range (the ratio grows with Δs); its mean speed at
    /// most the larger range's (exponential: Ū_a + Ū_b, Eq. 43-44). ESDU 86010 (Eq. 45-46):
    /// the profile's speed and length scales at most their largest at the ends and the middle
    /// of the block's mean heights, with a relative margin of 1e-6 (the log law's speed and
    /// ESDU 85020's scales grow with height; the uniform profile's are constant), so that the
    /// base term is at least (0.747 Δ_min/(2 L_max))², and c ≥ 1. A block with a pair at zero
    /// gap is never dead.
    pub(crate) fn block_dead_bound(
        &self,
        rows: std::ops::Range<usize>,
        cols: std::ops::Range<usize>,
    ) -> f64 {
        let (a, b) = (self.range_box(rows), self.range_box(cols));
        let gap = |d: usize| (b.lo[d] - a.hi[d]).max(a.lo[d] - b.hi[d]).max(0.0);
        let (gx, gy, gz) = (gap(0), gap(1), gap(2));
        let ds = (gy * gy + gz * gz).sqrt();
        let other_members = matches!((a.member, b.member), (Some(p), Some(q)) if p != q);
        let ratio = if other_members {
            1.0
        } else {
            (ds - a.half - b.half).max(0.0) / ds.max(1e-300)
        };
        if !(ratio > 0.0 && ds > 0.0) {
            return f64::INFINITY;
        }
        let need = super::pairs::DEAD_LN / ratio;
        match &self.decay {
            Decay::Exponential { cu, cw } => {
                let d = |c: &[f64; 3]| {
                    ((c[0] * gx).powi(2) + (c[1] * gy).powi(2) + (c[2] * gz).powi(2)).sqrt()
                };
                let dmin = d(cu).min(d(cw));
                if dmin > 0.0 {
                    need * PI * (a.speed + b.speed) / dmin
                } else {
                    f64::INFINITY
                }
            }
            Decay::Esdu(e) => {
                // The profile's largest values over the block's mean heights (its ends and
                // middle: the speed and ESDU 85020's scales grow with height), with a margin.
                let (z_lo, z_hi) = (0.5 * (a.h.0 + b.h.0), 0.5 * (a.h.1 + b.h.1));
                let top = [z_lo, 0.5 * (z_lo + z_hi), z_hi]
                    .map(|z| e.profile.at(z))
                    .into_iter()
                    .fold([0.0f64; 5], |m, v| std::array::from_fn(|k| m[k].max(v[k])))
                    .map(|v| v * (1.0 + 1e-6));
                // r = Δ²/(2 √(ʸL² Δy² + ᶻL² Δz²)) ≥ Δ_min/(2 max(ʸL, ᶻL)), base = (0.747 r)².
                let w2 = |yl: f64, zl: f64, k: f64, p: f64| {
                    let base = (0.747 * ds / (2.0 * yl.max(zl))).powi(2);
                    ((need / k).powf(1.0 / p) - base).max(0.0)
                };
                let w2 = w2(top[1], top[2], 1.15, 0.75).max(w2(top[3], top[4], 0.65, 0.65));
                w2.sqrt() / ds * top[0]
            }
        }
    }

    /// Whether ESDU 86010's switch to c = 1 (Eq. 45: c = max(c₀ (base + w²)^(−b), 1)) falls
    /// inside the block `rows` × `cols` (positions in the stored order) at `omega` (rad/s),
    /// for u or w: the sign of c₀ (base + w²)^(−b) − 1 differs between two of the block's
    /// corner, edge-middle and middle pairs. The switch is a kink of the kernel along a
    /// separation, and a block across it is of nearly full rank (u, two clusters of 560 nodes
    /// 0.72 m apart on a line, η = 1, ʸL_u = 70 m, 30 m/s, 0.003 Hz: rank 495 at the ACA's
    /// tolerance by SVD, 7 without the switch): a try costs its work and can stop early on a
    /// wrong approximation. On a member ordered along its length the corners hold the block's
    /// smallest and largest separations, so that a switch between them shows (the test
    /// compares every block with all its pairs). False for the exponential coherence (no
    /// switch). It only chooses the path: the entries do not depend on it.
    pub(crate) fn esdu_switch_inside(
        &self,
        rows: std::ops::Range<usize>,
        cols: std::ops::Range<usize>,
        omega: f64,
    ) -> bool {
        let Decay::Esdu(e) = &self.decay else {
            return false;
        };
        let pick = |r: &std::ops::Range<usize>| [r.start, (r.start + r.end) / 2, r.end - 1];
        let (mut above, mut below) = ([false; 2], [false; 2]);
        for a in pick(&rows) {
            for b in pick(&cols) {
                let (dy, dz) = (self.y[b] - self.y[a], self.z[b] - self.z[a]);
                let d2 = dy * dy + dz * dz;
                if d2 <= 0.0 {
                    continue;
                }
                let [um, ylu, zlu, ylw, zlw] = e.profile.at(0.5 * (e.h[a] + e.h[b]));
                let w2 = omega * omega * d2 / (um * um);
                let sep = Separation { dx: 0.0, dy, dz };
                for (k, (yl, zl)) in [(ylu, zlu), (ylw, zlw)].into_iter().enumerate() {
                    let c = EsduPair::new(yl, zl, &sep).c_free(w2);
                    above[k] |= c > 1.0;
                    below[k] |= c <= 1.0;
                }
            }
        }
        (above[0] && below[0]) || (above[1] && below[1])
    }

    /// The wind-frame bounding box of the stored nodes `r`, their largest mean speed (m/s),
    /// largest tributary half (m), height range (m, ESDU) and member if they share one.
    fn range_box(&self, r: std::ops::Range<usize>) -> RangeBox {
        let mut out = RangeBox {
            lo: [f64::INFINITY; 3],
            hi: [f64::NEG_INFINITY; 3],
            speed: 0.0,
            half: 0.0,
            h: (f64::INFINITY, f64::NEG_INFINITY),
            member: self.member.get(r.start).copied(),
        };
        for k in r {
            for (d, c) in [&self.x, &self.y, &self.z].into_iter().enumerate() {
                out.lo[d] = out.lo[d].min(c[k]);
                out.hi[d] = out.hi[d].max(c[k]);
            }
            out.speed = out.speed.max(self.speed[k]);
            out.half = out.half.max(self.half0[k]).max(self.half1[k]);
            if let Decay::Esdu(e) = &self.decay {
                out.h = (out.h.0.min(e.h[k]), out.h.1.max(e.h[k]));
            }
            if out.member != Some(self.member[k]) {
                out.member = None;
            }
        }
        out
    }

    /// The circular frequency (rad/s) above which the coherences of the nodes at positions
    /// `a` and `b` are provably below e^(−60) ([`super::pairs::exp_dead_omega`] or
    /// [`esdu_dead_omega`] on the pair's geometry, as the dense pairs take it): the per-pair
    /// reference of [`Self::block_dead_bound`].
    #[cfg(test)]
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
        match &self.decay {
            Decay::Exponential { cu, cw } => {
                exp_dead_omega(&sep, self.speed[a] + self.speed[b], *cu, *cw, ratio)
            }
            Decay::Esdu(e) => {
                let [um, ylu, zlu, ylw, zlw] = e.profile.at(0.5 * (e.h[a] + e.h[b]));
                let (eu, ew) = (EsduPair::new(ylu, zlu, &sep), EsduPair::new(ylw, zlw, &sep));
                let d2 = sep.dy * sep.dy + sep.dz * sep.dz;
                esdu_dead_omega(&eu, &ew, d2, um, ratio)
            }
        }
    }
}
