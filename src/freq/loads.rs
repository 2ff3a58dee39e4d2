//! Modal buffeting-load cross-spectra S_Q(n) (thesis Eq. 25, 34-35, 42-48, 56; appendix A).
//!
//! For every loaded node a, the buffeting force of Eq. 25 is f_a = A_a [u_a, w_a]ᵀ with the
//! 3 × 2 complex matrix A_a = (q̄Bl/Ū)_a [[2C_H Θ_Hu, C_H' Θ_Hw], [2C_V Θ_Vu, C_V' Θ_Vw],
//! [2BC_M Θ_Mu, BC_M' Θ_Mw]]. The modal load is Q = Φᵀ f, so
//! S_Q = Σ_ab Φ_aᵀ A_a S_ab A_bᴴ Φ_b (Eq. 56 with Eq. 34-35), where S_ab is the two-point 2 × 2
//! cross-spectrum of Eq. 42/48 times the nodal-load correlation correction J (app. A). It is
//! evaluated as four products X_kᵀ C_kl X̄_l with the coherence-and-correction matrices C_kl,
//! which for exponential coherence along a straight member are applied in O(N) (semiseparable;
//! [`super::semisep`]) and otherwise densely.

use super::hmatrix::{aca_by_lines, Line, LowRank, Partition};
use super::pairs::{coherence_classes, dead_omega, live_prefix, EsduPair, Pair};
use super::semisep::{lumped_uw_apply_line, uw_scratch_len, LineGeometry};
use super::strided::{gemm, View, ViewMut};
use crate::aero::StaticCoefficients;
use crate::structure::lumping::{
    corrected_pair_correlation, j_self, tributary_gap, tributary_halves, LoadLumping,
};
use crate::structure::{MemberKind, Model};
use crate::wind::{CoherenceModel, PointTurbulence, Site};
use nalgebra::DMatrix;
use num_complex::Complex64;
use std::f64::consts::PI;

/// How the coherence products are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CoherencePath {
    /// O(N) recursion where a member qualifies (exponential coherence, straight, level), dense
    /// elsewhere, with one coherence per distinct pair geometry and provably negligible pairs
    /// (below e^(−60)) left out.
    Fast,
    /// Dense everywhere, every pair computed (the test oracle).
    Dense,
}

/// One loaded node of one member.
#[derive(Clone, Debug)]
pub struct LoadNode {
    pub member: usize,
    /// Index into the model's nodes.
    pub node: usize,
    /// Interference length l in m.
    pub l: f64,
    /// Position of the node in its member's node list.
    pub pos: usize,
    /// The parts (h⁻, h⁺) of `l` toward the previous and the next node of the member, m
    /// ([`crate::structure::lumping::tributary_halves`]).
    pub half: [f64; 2],
}

impl LoadNode {
    /// How far this node's loaded interval reaches toward `other` (a node of the same member), m.
    pub fn toward(&self, other: &LoadNode) -> f64 {
        if other.pos > self.pos {
            self.half[1]
        } else {
            self.half[0]
        }
    }
}

/// A member's contiguous range of load nodes.
#[derive(Clone, Debug)]
struct Block {
    start: usize,
    end: usize,
    /// Sorted lateral coordinates and interference lengths if the member qualifies for the
    /// O(N) path.
    line: Option<LineGeometry>,
    /// Unit vector (wind frame components) along the member, for the J_ii decay (Eq. A6).
    unit: crate::wind::Separation,
}

/// The load model of a case for one wind speed: nodes, their turbulence, coefficients and the
/// precomputed pair geometry.
pub struct LoadState<'a> {
    /// How the distributed loads are lumped to the nodes.
    pub lumping: LoadLumping,
    model: &'a Model,
    site: &'a Site,
    pub nodes: Vec<LoadNode>,
    blocks: Vec<Block>,
    /// Mean speed Ū_a at each load node, m/s.
    pub speed: Vec<f64>,
    /// Turbulence at each load node.
    pub turb: Vec<PointTurbulence>,
    /// Static coefficients at each load node (after the static twist).
    pub coef: Vec<StaticCoefficients>,
    /// Mode shapes at the load nodes, `phi_t[(3a + dof)·M_p + i]`, zero for i ≥ M.
    phi_t: Vec<f64>,
    /// The number of modes padded to a multiple of 4 (zero shapes): the load rows then split into
    /// whole SIMD registers (AVX2 and AVX-512) with no scalar remainders in the hot loops.
    mp: usize,
    /// Admittance groups: (member, speed) with the load nodes' group index.
    groups: Vec<(usize, f64)>,
    group_of: Vec<usize>,
    dense_pairs: Vec<Pair>,
    /// Distinct coherence inputs among the dense pairs (a uniform member repeats each
    /// separation many times): one representative pair each, and the largest `omega_dead` of
    /// the pairs that use it. `Pair::coh` indexes this.
    coh_classes: Vec<(Pair, f64)>,
    /// ESDU 86010 constants (u, w) of each load node's unit separation along its member.
    unit_esdu: Vec<[EsduPair; 2]>,
    any_dense: bool,
    /// The dense pairs' coherence operator as a hierarchical matrix (fast path, many dense
    /// nodes and no O(N) lines): see [`super::hmatrix`].
    hmatrix: Option<HOperator>,
    /// The pair classes' exponential coherences in batch form (fast path, exponential model).
    exp_classes: Option<ExpClasses>,
    /// Index of each load node's turbulence among the distinct heights (`unique_turb`).
    turb_index: Vec<usize>,
    unique_turb: Vec<PointTurbulence>,
}

/// The exponential coherences (Eq. 43-44, 47) of the dense pair classes with the app. A
/// correction, in a form evaluated for all classes at once: kernel c (u, w, u-w) of class k is
/// e^(−ω a) g(ω b) g(ω c) with g(x) = (1 − e^(−x))/x and `abc[3k + c]` = (a, b, c) per rad/s,
/// the same values as `pair_coherence` (which the dense oracle uses).
struct ExpClasses {
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
}

impl ExpClasses {
    fn new(
        classes: &[(Pair, f64)],
        nodes: &[LoadNode],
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
                    let (la, lb) = (nodes[p.a].l, nodes[p.b].l);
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
    fn eval(&self, omega: f64, live: usize, out: &mut Vec<[f64; 3]>) {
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
    use crate::numeric::fastexp::{exp_neg, one_minus_exp_neg_over as g};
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

/// The geometry of the hierarchical coherence operator of a load state.
struct HOperator {
    partition: Partition,
    /// `pair_index[a·N + b]`: the dense pair of load nodes a and b.
    pair_index: Vec<u32>,
    /// Per block, the largest `omega_dead` of its pairs (rad/s): above it the block is zero.
    block_dead: Vec<f64>,
}

/// At least this many load nodes, all on the dense path with few repeated pair geometries,
/// take the hierarchical operator.
pub const HMATRIX_MIN_NODES: usize = 400;

/// Far blocks smaller than this on a side are computed densely (cheaper than the ACA).
const ACA_MIN_SIZE: usize = 12;

/// Relative Frobenius accuracy of every low-rank block.
const ACA_TOLERANCE: f64 = 1e-11;

/// Per-thread scratch for one frequency.
///
/// The load vectors are stored node-major: row a holds [Re U, Im U, Re W, Im W] over the M
/// modes (4M values), so that a node's values are contiguous for the fill and the O(N)
/// recursions, and the same buffer read with row stride 2M is the (2N × 2M) real matrix
/// [Re | Im] of the stacked u and w loads.
pub struct Workspace {
    x: Vec<f64>,
    y: Vec<f64>,
    cuu: DMatrix<f64>,
    cww: DMatrix<f64>,
    /// r_u,a C_uw,ab r_w,b (the u-w cross kernel with the spectral amplitude ratios).
    kuw: DMatrix<f64>,
    /// T = K X_w (N × 2M, row-major) and the M × M products P, Q of `cross_correction`.
    t: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
    /// Re S_Q (upper triangle) and A = Xiᵀ Yr (M × M each; see `project`).
    re: DMatrix<f64>,
    a: DMatrix<f64>,
    ru: Vec<f64>,
    rw: Vec<f64>,
    scratch: Vec<f64>,
    theta: Vec<[[Complex64; 2]; 3]>,
    amps: Vec<[f64; 3]>,
    coh_vals: Vec<[f64; 3]>,
    kcoef: Vec<[[f64; 3]; 4]>,
}

/// x_a = [Re U | Im U | Re W | Im W]_a over the modes: each a row of `k_a` (the load
/// coefficients times the root spectra) applied to the mode shapes ξ, η, θ of node a.
fn project_loads(phi_t: &[f64], kcoef: &[[[f64; 3]; 4]], x: &mut [f64], m: usize) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx512f") {
        // SAFETY: the feature this function is compiled for was detected just above.
        unsafe { project_loads_avx512(phi_t, kcoef, x, m) };
        return;
    }
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        // SAFETY: the features this function is compiled for were detected just above.
        unsafe { project_loads_avx2(phi_t, kcoef, x, m) };
        return;
    }
    project_loads_portable(phi_t, kcoef, x, m);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn project_loads_avx512(phi_t: &[f64], kcoef: &[[[f64; 3]; 4]], x: &mut [f64], m: usize) {
    project_loads_impl::<true>(phi_t, kcoef, x, m);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn project_loads_avx2(phi_t: &[f64], kcoef: &[[[f64; 3]; 4]], x: &mut [f64], m: usize) {
    project_loads_impl::<true>(phi_t, kcoef, x, m);
}

fn project_loads_portable(phi_t: &[f64], kcoef: &[[[f64; 3]; 4]], x: &mut [f64], m: usize) {
    project_loads_impl::<false>(phi_t, kcoef, x, m);
}

/// The four rows of a node from one pass over its three mode-shape rows, fused
/// multiply-adds where the build has FMA (`F`).
#[inline(always)]
fn project_loads_impl<const F: bool>(
    phi_t: &[f64],
    kcoef: &[[[f64; 3]; 4]],
    x: &mut [f64],
    m: usize,
) {
    let dot = |k: &[f64; 3], a: f64, b: f64, c: f64| {
        if F {
            k[0].mul_add(a, k[1].mul_add(b, k[2] * c))
        } else {
            k[0] * a + k[1] * b + k[2] * c
        }
    };
    for ((ph, k), row) in phi_t
        .chunks_exact(3 * m)
        .zip(kcoef)
        .zip(x.chunks_exact_mut(4 * m))
    {
        let (p0, rest) = ph.split_at(m);
        let (p1, p2) = rest.split_at(m);
        let (r0, rest) = row.split_at_mut(m);
        let (r1, rest) = rest.split_at_mut(m);
        let (r2, r3) = rest.split_at_mut(m);
        assert!(p2.len() == m && r3.len() == m);
        for i in 0..m {
            let (a, b, c) = (p0[i], p1[i], p2[i]);
            r0[i] = dot(&k[0], a, b, c);
            r1[i] = dot(&k[1], a, b, c);
            r2[i] = dot(&k[2], a, b, c);
            r3[i] = dot(&k[3], a, b, c);
        }
    }
}

impl<'a> LoadState<'a> {
    /// Prepares the loads at reference speed `speed` (m/s) with the static twist `twist_rad`
    /// per model node (nose-up) added to each member's angle of attack.
    pub fn new(
        model: &'a Model,
        site: &'a Site,
        speed: f64,
        twist_rad: &[f64],
        path: CoherencePath,
    ) -> Self {
        Self::with_lumping(model, site, speed, twist_rad, path, LoadLumping::AppA)
    }

    /// [`LoadState::new`] with the load lumping `lumping` (app. A, or plain nodal lumping,
    /// which takes the dense pair path everywhere).
    pub fn with_lumping(
        model: &'a Model,
        site: &'a Site,
        speed: f64,
        twist_rad: &[f64],
        path: CoherencePath,
        lumping: LoadLumping,
    ) -> Self {
        let frame = &model.frame;
        let mut nodes = Vec::new();
        let mut blocks = Vec::new();
        for (mi, m) in model.members.iter().enumerate() {
            let start = nodes.len();
            let mut idx: Vec<usize> = (0..m.nodes.len()).collect();
            let pts: Vec<[f64; 3]> = m.nodes.iter().map(|k| model.nodes[*k].position).collect();
            let lat = 1 - frame.along_axis;
            let level = pts.iter().all(|p| {
                (p[2] - pts[0][2]).abs() < 1e-6
                    && (p[frame.along_axis] - pts[0][frame.along_axis]).abs() < 1e-6
            });
            let qualifies = path == CoherencePath::Fast
                && lumping == LoadLumping::AppA
                && level
                && m.kind != MemberKind::Cable
                && matches!(site.coherence, CoherenceModel::Exponential { .. })
                && pts.len() > 1;
            let seg: Vec<f64> = pts
                .windows(2)
                .map(|w| frame.projected_length(&w[0], &w[1]))
                .collect();
            let half = tributary_halves(&seg, &m.interference_m);
            let member_nodes: Vec<LoadNode> = (0..pts.len())
                .map(|k| LoadNode {
                    member: mi,
                    node: m.nodes[k],
                    l: m.interference_m[k],
                    pos: k,
                    half: half[k],
                })
                .collect();
            let mut qualifies = qualifies;
            if qualifies {
                idx.sort_by(|a, b| pts[*a][lat].total_cmp(&pts[*b][lat]));
                // The O(N) form needs neighbours whose loaded (tributary) intervals do not
                // overlap (always so when the lengths are the mesh's own).
                qualifies = idx.windows(2).all(|w| {
                    let ds = (pts[w[1]][lat] - pts[w[0]][lat]).abs();
                    let (a, b) = (&member_nodes[w[0]], &member_nodes[w[1]]);
                    ds >= (a.toward(b) + b.toward(a)) * (1.0 - 1e-9)
                });
            }
            for &k in &idx {
                nodes.push(member_nodes[k].clone());
            }
            let line = qualifies.then(|| {
                // The recursion sees positions only through the spacings: a spacing that makes
                // its centred-interval form e^(−aΔ') d_(k−1) d_k equal the tributary one
                // e^(−a g) g(a l_(k−1)) g(a l_k), i.e. Δ' = g + (l_(k−1) + l_k)/2.
                let mut s = Vec::with_capacity(idx.len());
                for (j, &k) in idx.iter().enumerate() {
                    if j == 0 {
                        s.push(pts[k][lat]);
                        continue;
                    }
                    let p = idx[j - 1];
                    let (a, b) = (&member_nodes[p], &member_nodes[k]);
                    let ds = (pts[k][lat] - pts[p][lat]).abs();
                    let gap = tributary_gap(ds, a.toward(b), b.toward(a));
                    s.push(s[j - 1] + gap + 0.5 * (a.l + b.l));
                }
                let l: Vec<f64> = idx.iter().map(|k| m.interference_m[*k]).collect();
                LineGeometry::new(&s, &l)
            });
            // Unit separation along the member (its first segment), or lateral.
            let unit = if pts.len() > 1 {
                let s = frame.separation(&pts[0], &pts[pts.len() - 1]);
                let len = (s.dy * s.dy + s.dz * s.dz).sqrt().max(1e-9);
                crate::wind::Separation {
                    dx: 0.0,
                    dy: s.dy / len,
                    dz: s.dz / len,
                }
            } else {
                crate::wind::Separation {
                    dx: 0.0,
                    dy: 1.0,
                    dz: 0.0,
                }
            };
            blocks.push(Block {
                start,
                end: nodes.len(),
                line,
                unit,
            });
        }
        let nl = nodes.len();
        let heights: Vec<f64> = nodes
            .iter()
            .map(|n| frame.height(&model.nodes[n.node].position))
            .collect();
        let speed_a: Vec<f64> = heights.iter().map(|z| site.mean_speed(*z, speed)).collect();
        let turb: Vec<PointTurbulence> = heights.iter().map(|z| site.point(*z, speed)).collect();
        let coef = nodes
            .iter()
            .map(|n| {
                model.members[n.member]
                    .aero
                    .coefficients
                    .at_twist(twist_rad.get(n.node).copied().unwrap_or(0.0))
            })
            .collect();
        // Admittance groups: one per member and speed bucket of 0.25 %.
        let mut groups: Vec<(usize, f64)> = Vec::new();
        let mut keys: Vec<(usize, i64)> = Vec::new();
        let mut group_of = Vec::with_capacity(nl);
        for (a, n) in nodes.iter().enumerate() {
            let key = (
                n.member,
                ((speed_a[a] / speed).ln() / 0.0025).round() as i64,
            );
            let g = match keys.iter().position(|k| *k == key) {
                Some(g) => g,
                None => {
                    keys.push(key);
                    groups.push((n.member, speed_a[a]));
                    groups.len() - 1
                }
            };
            group_of.push(g);
        }
        let m = model.modes.len();
        let mp = m.div_ceil(4) * 4;
        let mut phi_t = vec![0.0; 3 * nl * mp];
        for (a, n) in nodes.iter().enumerate() {
            for d in 0..3 {
                for i in 0..m {
                    phi_t[(3 * a + d) * mp + i] = model.modes.shapes[(3 * n.node + d, i)];
                }
            }
        }
        // Dense pairs: every pair not inside one O(N) block.
        let block_of: Vec<usize> = nodes.iter().map(|n| n.member).collect();
        let mut dense_pairs = Vec::new();
        // The turbulence at each distinct mean height of a pair (a deck repeats them).
        let mut at_height: std::collections::HashMap<u64, PointTurbulence> =
            std::collections::HashMap::new();
        for a in 0..nl {
            for b in a..nl {
                let same = block_of[a] == block_of[b];
                if same && blocks[block_of[a]].line.is_some() {
                    continue;
                }
                let pa = model.nodes[nodes[a].node].position;
                let pb = model.nodes[nodes[b].node].position;
                let sep = frame.separation(&pa, &pb);
                let zm = 0.5 * (heights[a] + heights[b]);
                let mid = *at_height
                    .entry(zm.to_bits())
                    .or_insert_with(|| site.point(zm, speed));
                let ds = (sep.dy * sep.dy + sep.dz * sep.dz).sqrt();
                let mut pair = Pair {
                    a,
                    b,
                    same_member: same,
                    ds,
                    gap: if same && a != b {
                        tributary_gap(ds, nodes[a].toward(&nodes[b]), nodes[b].toward(&nodes[a]))
                    } else {
                        ds
                    },
                    sep,
                    u_mid: mid.mean_speed,
                    sum_speed: speed_a[a] + speed_a[b],
                    esdu_u: EsduPair::new(mid.ylu, mid.zlu, &sep),
                    esdu_w: EsduPair::new(mid.ylw, mid.zlw, &sep),
                    omega_dead: f64::INFINITY,
                    coh: 0,
                };
                // g/Δs: the lumped pairs of one member are averaged over their loaded lengths.
                let gap_ratio = if a == b || pair.ds <= 0.0 {
                    0.0
                } else if same {
                    pair.gap / pair.ds
                } else {
                    1.0
                };
                if path == CoherencePath::Fast {
                    let dead = dead_omega(&pair, &site.coherence, gap_ratio);
                    // (A NaN bound would sort first and hide every pair: keep such a pair.)
                    pair.omega_dead = if dead >= 0.0 { dead } else { f64::INFINITY };
                }
                dense_pairs.push(pair);
            }
        }
        let coh_classes = coherence_classes(&mut dense_pairs, &nodes, path == CoherencePath::Fast);
        // The ESDU 86010 constants of each node's unit separation along its member (J_ii).
        let unit_esdu = (0..nl)
            .map(|a| {
                let (t, unit) = (&turb[a], &blocks[nodes[a].member].unit);
                [
                    EsduPair::new(t.ylu, t.zlu, unit),
                    EsduPair::new(t.ylw, t.zlw, unit),
                ]
            })
            .collect();
        let any_dense = !dense_pairs.is_empty();
        // (A mesh whose pairs repeat a few geometries, such as a uniform one, is cheaper dense:
        // one coherence per geometry; the hierarchical operator evaluates pairs one by one.)
        let hmatrix = (path == CoherencePath::Fast
            && nl >= HMATRIX_MIN_NODES
            && 4 * coh_classes.len() > dense_pairs.len()
            && blocks.iter().all(|b| b.line.is_none()))
        .then(|| {
            let pts: Vec<[f64; 3]> = nodes.iter().map(|n| model.nodes[n.node].position).collect();
            let partition = Partition::new(&pts);
            let mut pair_index = vec![0u32; nl * nl];
            for (k, p) in dense_pairs.iter().enumerate() {
                pair_index[p.a * nl + p.b] = k as u32;
                pair_index[p.b * nl + p.a] = k as u32;
            }
            let block_dead = partition
                .blocks
                .iter()
                .map(|b| {
                    let mut d = 0.0f64;
                    for i in b.rows.0..b.rows.1 {
                        for j in b.cols.0..b.cols.1 {
                            let (x, y) = (partition.perm[i], partition.perm[j]);
                            d = d.max(dense_pairs[pair_index[x * nl + y] as usize].omega_dead);
                        }
                    }
                    d
                })
                .collect();
            HOperator {
                partition,
                pair_index,
                block_dead,
            }
        });
        let exp_classes = match (path, site.coherence) {
            (CoherencePath::Fast, CoherenceModel::Exponential { cu, cw }) => {
                Some(ExpClasses::new(&coh_classes, &nodes, cu, cw, lumping))
            }
            _ => None,
        };
        let mut unique_turb: Vec<PointTurbulence> = Vec::new();
        let turb_index = turb
            .iter()
            .map(|t| match unique_turb.iter().position(|u| u == t) {
                Some(i) => i,
                None => {
                    unique_turb.push(*t);
                    unique_turb.len() - 1
                }
            })
            .collect();
        LoadState {
            lumping,
            turb_index,
            unique_turb,
            model,
            site,
            nodes,
            blocks,
            speed: speed_a,
            turb,
            coef,
            phi_t,
            mp,
            groups,
            group_of,
            dense_pairs,
            coh_classes,
            unit_esdu,
            any_dense,
            hmatrix,
            exp_classes,
        }
    }

    /// Whether the dense pairs go through the hierarchical low-rank operator
    /// ([`super::hmatrix`]) rather than dense matrices.
    pub fn hierarchical(&self) -> bool {
        self.hmatrix.is_some()
    }

    /// The load nodes (one per member and node), in the order of every per-node quantity here.
    pub fn load_nodes(&self) -> &[LoadNode] {
        &self.nodes
    }

    /// The one-point turbulence of load node `a` (at its height, Eq. 36-41).
    pub fn point_turbulence(&self, a: usize) -> &PointTurbulence {
        &self.turb[a]
    }

    /// The u, w and u-w coherences of the lumped loads of every pair of load nodes at `n_hz`
    /// (N × N each, symmetric): what multiplies √(S_a S_b) in the load cross-spectra — with
    /// app. A, J_ii (Eq. A5 at zero separation) on the diagonal, the exact average over the two
    /// loaded lengths and their gap along a member (Eq. A5), the point coherence (Eq. 43-47)
    /// across members; with nodal lumping 1 on the diagonal and the point coherence elsewhere.
    /// Only the dense pairs are filled: build the state with [`CoherencePath::Dense`] for all.
    /// The time domain synthesises its lumped turbulence from these, so that its loads have
    /// the frequency domain's spectra.
    pub fn coherence_matrices(&self, n_hz: f64) -> [DMatrix<f64>; 3] {
        let nl = self.nodes.len();
        let omega = 2.0 * PI * n_hz;
        let mut out = [
            DMatrix::zeros(nl, nl),
            DMatrix::zeros(nl, nl),
            DMatrix::zeros(nl, nl),
        ];
        for p in &self.dense_pairs {
            let v = self.pair_coherence(p, omega);
            for (mat, v) in out.iter_mut().zip(v) {
                mat[(p.a, p.b)] = v;
                mat[(p.b, p.a)] = v;
            }
        }
        out
    }

    /// Number of load nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether there are no load nodes.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The dense pairs (node pairs outside the O(N) blocks, the diagonal included, whose
    /// coherences of Eq. 43-47 are computed one by one), their distinct coherence geometries,
    /// and how many are provably negligible (coherence below e^(−60), so left out) at `n_hz`.
    pub fn dense_pair_counts(&self, n_hz: f64) -> (usize, usize, usize) {
        let live = live_prefix(&self.dense_pairs, 2.0 * PI * n_hz, |p| p.omega_dead);
        let total = self.dense_pairs.len();
        (total, self.coh_classes.len(), total - live)
    }

    /// A workspace sized for this model.
    pub fn workspace(&self) -> Workspace {
        let nl = self.nodes.len();
        let m = self.mp;
        let dense = if self.any_dense && self.hmatrix.is_none() {
            nl
        } else {
            0
        };
        Workspace {
            x: vec![0.0; 4 * m * nl],
            y: vec![0.0; 4 * m * nl],
            cuu: DMatrix::zeros(dense, dense),
            cww: DMatrix::zeros(dense, dense),
            kuw: DMatrix::zeros(dense, dense),
            t: vec![0.0; 2 * m * dense],
            p: vec![0.0; m * m],
            q: vec![0.0; m * m],
            re: DMatrix::zeros(m, m),
            a: DMatrix::zeros(m, m),
            scratch: vec![0.0; uw_scratch_len(nl.max(1), 2 * m)],
            ru: vec![0.0; nl],
            rw: vec![0.0; nl],
            theta: Vec::with_capacity(self.groups.len()),
            amps: Vec::with_capacity(self.unique_turb.len()),
            coh_vals: Vec::with_capacity(self.coh_classes.len()),
            kcoef: vec![[[0.0; 3]; 4]; nl],
        }
    }

    /// The u, w and u-w coherences of a dense pair at ω with the load-lumping correction
    /// (Eq. 43-47, app. A: J_ii on the diagonal, Eq. A5 along one member).
    fn pair_coherence(&self, p: &Pair, omega: f64) -> [f64; 3] {
        if self.lumping == LoadLumping::Nodal {
            if p.a == p.b {
                return [1.0; 3];
            }
            let (lu, lw) = p.ln_coherence(&self.site.coherence, omega);
            return [lu.exp(), lw.exp(), (0.5 * (lu + lw)).exp()];
        }
        if p.a == p.b {
            let (du, dw) = self.unit_decay(p.a, omega);
            let l = self.nodes[p.a].l;
            return [j_self(du, l), j_self(dw, l), j_self(0.5 * (du + dw), l)];
        }
        let (lu, lw) = p.ln_coherence(&self.site.coherence, omega);
        let luw = 0.5 * (lu + lw); // Eq. 47
        if p.same_member && p.ds > 0.0 {
            let (la, lb) = (self.nodes[p.a].l, self.nodes[p.b].l);
            let f = |lc: f64| corrected_pair_correlation(-lc / p.ds, la, lb, p.gap);
            [f(lu), f(lw), f(luw)]
        } else {
            [lu.exp(), lw.exp(), luw.exp()]
        }
    }

    /// Equivalent decays (u, w) per metre along the member of load node `a` (Eq. A6 at unit
    /// separation, as the thesis does for J_ii).
    fn unit_decay(&self, a: usize, omega: f64) -> (f64, f64) {
        let blk = &self.blocks[self.nodes[a].member];
        let u = self.speed[a];
        match self.site.coherence {
            CoherenceModel::Exponential { cu, cw } => {
                let d = |c: [f64; 3]| {
                    ((c[1] * blk.unit.dy).powi(2) + (c[2] * blk.unit.dz).powi(2)).sqrt()
                };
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

    /// The modal load cross-spectral matrix S_Q(n) (one-sided, per Hz; N² or N²m² per Hz) at
    /// frequency `n_hz` into `out` (M × M, Hermitian).
    pub fn modal_spectrum(&self, n_hz: f64, ws: &mut Workspace, out: &mut DMatrix<Complex64>) {
        let nl = self.nodes.len();
        // The padded mode count sets the layout; `mr` modes are real.
        let m = self.mp;
        let mr = self.model.modes.len();
        let omega = 2.0 * PI * n_hz;
        let rho = self.site.air_density;
        // Admittances per group (Eq. 25-26) and one-point spectra once per distinct height
        // (√S_uu, √S_ww, √|S_uw|), into the workspace (no allocation per frequency).
        let mut theta = std::mem::take(&mut ws.theta);
        theta.clear();
        theta.extend(self.groups.iter().map(|(mi, u)| {
            let sec = &self.model.members[*mi].aero;
            sec.admittance.at(sec.width_m * omega / u)
        }));
        let mut amps = std::mem::take(&mut ws.amps);
        amps.clear();
        amps.extend(self.unique_turb.iter().map(|t| {
            [
                t.s_uu(n_hz).sqrt(),
                t.s_ww(n_hz).sqrt(),
                t.s_uw(n_hz).abs().sqrt(),
            ]
        }));
        // Fill the four stacked real matrices X = [U; W; CU; CW], each nl × [Re | Im] (every
        // entry is written below).
        for a in 0..nl {
            let mem = &self.model.members[self.nodes[a].member];
            let b = mem.aero.width_m;
            let g = self.coef[a].global();
            let th = &theta[self.group_of[a]];
            let s = 0.5 * rho * self.speed[a] * b * self.nodes[a].l; // q̄Bl/Ū
                                                                     // Pylons and cables carry drag only (thesis §5.1).
            let lift_moment = mem.kind == MemberKind::Deck;
            let au = [
                th[0][0] * (2.0 * g.ch * s),
                if lift_moment {
                    th[1][0] * (2.0 * g.cv * s)
                } else {
                    Complex64::new(0.0, 0.0)
                },
                if lift_moment {
                    th[2][0] * (2.0 * b * g.cm * s)
                } else {
                    Complex64::new(0.0, 0.0)
                },
            ];
            let aw = [
                th[0][1] * (g.dch * s),
                if lift_moment {
                    th[1][1] * (g.dcv * s)
                } else {
                    Complex64::new(0.0, 0.0)
                },
                if lift_moment {
                    th[2][1] * (b * g.dcm * s)
                } else {
                    Complex64::new(0.0, 0.0)
                },
            ];
            let [su, sw, sc] = amps[self.turb_index[a]];
            // CU = r_u U and CW = r_w W row by row: the cross terms fold into the U and W rows.
            ws.ru[a] = if su > 0.0 { sc / su } else { 0.0 };
            ws.rw[a] = if sw > 0.0 { sc / sw } else { 0.0 };
            // Real coefficient rows (Re, Im of u then w) so that the loop over modes vectorises.
            // (Written out: array `map` here did not inline and cost ~5 % of a sweep.)
            ws.kcoef[a] = [
                [au[0].re * su, au[1].re * su, au[2].re * su],
                [au[0].im * su, au[1].im * su, au[2].im * su],
                [aw[0].re * sw, aw[1].re * sw, aw[2].re * sw],
                [aw[0].im * sw, aw[1].im * sw, aw[2].im * sw],
            ];
        }
        project_loads(&self.phi_t, &ws.kcoef, &mut ws.x, m);
        ws.theta = theta;
        ws.amps = amps;
        // Y = C X with the symmetric 2N × 2N operator [[C_uu, −K], [−Kᵀ, C_ww]] on the stacked
        // (u, w) loads, K_ab = r_u,a C_uw,ab r_w,b (the u-w term of Eq. 42 with its phase π:
        // CU_a = r_u,a U_a, CW_b = r_w,b W_b).
        let w4 = 4 * m;
        if let Some(h) = &self.hmatrix {
            self.apply_hmatrix(h, omega, ws);
        } else if self.any_dense {
            for c in [&mut ws.cuu, &mut ws.cww, &mut ws.kuw] {
                c.as_mut_slice().fill(0.0);
            }
            // The coherences (the costly part: powers and exponentials) once per distinct pair
            // geometry; the diagonal terms per node. Classes and pairs are sorted so that the
            // live ones (coherence not provably below e^(−60)) come first; the rest stay zero.
            let live_classes = live_prefix(&self.coh_classes, omega, |c| c.1);
            let live_pairs = live_prefix(&self.dense_pairs, omega, |p| p.omega_dead);
            let mut vals = std::mem::take(&mut ws.coh_vals);
            vals.clear();
            match &self.exp_classes {
                Some(e) => e.eval(omega, live_classes, &mut vals),
                None => vals.extend(
                    self.coh_classes[..live_classes]
                        .iter()
                        .map(|(rep, _)| self.pair_coherence(rep, omega)),
                ),
            }
            for p in &self.dense_pairs[..live_pairs] {
                let [vu, vw, vuw] = if p.a == p.b {
                    self.pair_coherence(p, omega)
                } else {
                    vals[p.coh as usize]
                };
                for (mat, v) in [(&mut ws.cuu, vu), (&mut ws.cww, vw)] {
                    mat[(p.a, p.b)] = v;
                    mat[(p.b, p.a)] = v;
                }
                ws.kuw[(p.a, p.b)] = ws.ru[p.a] * vuw * ws.rw[p.b];
                ws.kuw[(p.b, p.a)] = ws.ru[p.b] * vuw * ws.rw[p.a];
            }
            ws.coh_vals = vals;
            let sq = (nl, nl);
            let k_mat = View::new(ws.kuw.as_slice(), sq, (1, nl));
            let xu = View::new(&ws.x, (nl, 2 * m), (w4, 1));
            let xw = View::new(&ws.x[2 * m..], (nl, 2 * m), (w4, 1));
            // Y_u = C_uu X_u − T with T = K X_w, and Y_w = C_ww X_w: the cross term of Y_w,
            // −Kᵀ X_u, adds the transpose of T's contribution to S_Q (see `cross_correction`),
            // so three products of N² × 2M instead of four.
            gemm(
                1.0,
                k_mat,
                xw,
                0.0,
                ViewMut::new(&mut ws.t, (nl, 2 * m), (2 * m, 1)),
            );
            for (off, c, own) in [(0, &ws.cuu, xu), (2 * m, &ws.cww, xw)] {
                let c = View::new(c.as_slice(), sq, (1, nl));
                let y = &mut ws.y[off..];
                gemm(1.0, c, own, 0.0, ViewMut::new(y, (nl, 2 * m), (w4, 1)));
            }
            for a in 0..nl {
                let (ya, ta) = (
                    &mut ws.y[a * w4..a * w4 + 2 * m],
                    &ws.t[a * 2 * m..(a + 1) * 2 * m],
                );
                for (yv, tv) in ya.iter_mut().zip(ta) {
                    *yv -= tv;
                }
            }
        }
        let mut first = !self.any_dense;
        for blk in &self.blocks {
            let Some(line) = &blk.line else { continue };
            self.apply_line(blk, line, omega, ws, first);
            first = false;
        }
        // S_Q = Xᵀ C X̄ in real parts (C real symmetric): Re S_Q = Xrᵀ Yr + Xiᵀ Yi (symmetric,
        // its upper triangle) and Im S_Q = A − Aᵀ with A = Xiᵀ Yr, so S_Q is Hermitian by
        // construction.
        super::project::hermitian_products(
            &ws.x,
            &ws.y,
            nl,
            m,
            mr,
            ws.re.as_mut_slice(),
            ws.a.as_mut_slice(),
        );
        if self.any_dense && self.hmatrix.is_none() {
            self.cross_correction(ws);
        }
        for j in 0..mr {
            for i in 0..=j {
                let re = ws.re[(i, j)];
                let im = if i == j {
                    0.0
                } else {
                    ws.a[(i, j)] - ws.a[(j, i)]
                };
                out[(i, j)] = Complex64::new(re, im);
                out[(j, i)] = Complex64::new(re, -im);
            }
        }
    }

    /// The contribution of the dense pairs' −Kᵀ X_u to Y_w, which `modal_spectrum` leaves
    /// out of Y: it is the transpose of the contribution of −T = −K X_w to Y_u. In the real
    /// parts of [`super::project::hermitian_products`], with X_u = [U_r | U_i] and
    /// T = [T_r | T_i]: Re S_Q gains −Pᵀ with P = U_rᵀ T_r + U_iᵀ T_i (its upper triangle is
    /// what is kept), and A gains −Qᵀ with Q = U_rᵀ T_i.
    fn cross_correction(&self, ws: &mut Workspace) {
        let nl = self.nodes.len();
        let m = self.mp;
        let w4 = 4 * m;
        let w2 = 2 * m;
        let ur = View::new(&ws.x, (m, nl), (1, w4));
        let ui = View::new(&ws.x[m..], (m, nl), (1, w4));
        let tr = View::new(&ws.t, (nl, m), (w2, 1));
        let ti = View::new(&ws.t[m..], (nl, m), (w2, 1));
        let mm = (m, m);
        gemm(1.0, ur, tr, 0.0, ViewMut::new(&mut ws.p, mm, (m, 1)));
        gemm(1.0, ui, ti, 1.0, ViewMut::new(&mut ws.p, mm, (m, 1)));
        gemm(1.0, ur, ti, 0.0, ViewMut::new(&mut ws.q, mm, (m, 1)));
        let mr = self.model.modes.len();
        // p, q row-major (i, j) at i·m + j; re, a column-major.
        for j in 0..mr {
            for i in 0..mr {
                if i <= j {
                    ws.re[(i, j)] -= ws.p[j * m + i];
                }
                ws.a[(i, j)] -= ws.q[j * m + i];
            }
        }
    }

    /// Y = C X for the dense pairs by the hierarchical operator (see [`super::hmatrix`]): the
    /// same product as the dense matrices of `modal_spectrum`, Y_u = C_uu X_u − K X_w and
    /// Y_w = C_ww X_w − Kᵀ X_u with K_ab = r_u,a C_uw,ab r_w,b, block by block.
    fn apply_hmatrix(&self, h: &HOperator, omega: f64, ws: &mut Workspace) {
        let nl = self.nodes.len();
        let m2 = 2 * self.mp;
        let w4 = 2 * m2;
        ws.y[..nl * w4].fill(0.0);
        let perm = &h.partition.perm;
        let coh = |a: usize, b: usize| -> [f64; 3] {
            let p = &self.dense_pairs[h.pair_index[a * nl + b] as usize];
            if p.omega_dead < omega {
                [0.0; 3]
            } else {
                self.pair_coherence(p, omega)
            }
        };
        let (x, y, ru, rw) = (&ws.x, &mut ws.y, &ws.ru, &ws.rw);
        let mut t = Vec::new();
        let mut tri: Vec<[f64; 3]> = Vec::new();
        for (bi, b) in h.partition.blocks.iter().enumerate() {
            if h.block_dead[bi] < omega {
                continue;
            }
            let rows = &perm[b.rows.0..b.rows.1];
            let cols = &perm[b.cols.0..b.cols.1];
            let (mr, nc) = (rows.len(), cols.len());
            // Far blocks: one ACA of the three kernels side by side, [C_u | C_w | C_uw] (a row
            // of all three from one pass over the pairs); too small or too high a rank: dense.
            let low = if b.far && mr.min(nc) >= ACA_MIN_SIZE {
                aca_by_lines(
                    mr,
                    3 * nc,
                    |line, k, out| match line {
                        Line::Row => {
                            for (j, &c) in cols.iter().enumerate() {
                                let t = coh(rows[k], c);
                                out[j] = t[0];
                                out[nc + j] = t[1];
                                out[2 * nc + j] = t[2];
                            }
                        }
                        Line::Column => {
                            let (comp, j) = (k / nc, k % nc);
                            for (i, &a) in rows.iter().enumerate() {
                                out[i] = coh(a, cols[j])[comp];
                            }
                        }
                    },
                    ACA_TOLERANCE,
                    mr.min(nc) / 2,
                )
                .map(|lr| {
                    // Split V into the three kernels' factors (k columns of n each).
                    let k = lr.rank();
                    let parts: Vec<LowRank> = (0..3)
                        .map(|c| LowRank {
                            m: mr,
                            n: nc,
                            u: lr.u.clone(),
                            v: (0..k)
                                .flat_map(|l| {
                                    lr.v[l * 3 * nc + c * nc..l * 3 * nc + (c + 1) * nc]
                                        .iter()
                                        .copied()
                                })
                                .collect(),
                        })
                        .collect();
                    parts
                })
            } else {
                None
            };
            match low {
                Some(lr) => {
                    // C_uu, C_ww on their own loads; the u-w kernel scaled by r_u, r_w.
                    for (dir, (p, q, pn, qn)) in [(rows, cols, 0usize, 1usize), (cols, rows, 1, 0)]
                        .into_iter()
                        .enumerate()
                    {
                        if dir == 1 && b.diagonal {
                            break;
                        }
                        fn f(l: &LowRank, s: usize) -> &[f64] {
                            if s == 0 {
                                &l.u
                            } else {
                                &l.v
                            }
                        }
                        let (a, bb) = (pn, qn);
                        // (kernel, source and receiving half, source and receiving scaling, sign)
                        let terms: [(usize, (usize, usize), Option<&[f64]>, Option<&[f64]>, f64);
                            4] = [
                            (0, (0, 0), None, None, 1.0),
                            (1, (m2, m2), None, None, 1.0),
                            (2, (m2, 0), Some(rw), Some(ru), -1.0),
                            (2, (0, m2), Some(ru), Some(rw), -1.0),
                        ];
                        for (kern, halves, ss, ds, sign) in terms {
                            let (fa, fb) = (f(&lr[kern], a), f(&lr[kern], bb));
                            low_rank_apply(
                                fa, fb, p, q, x, y, halves, ss, ds, sign, m2, w4, &mut t,
                            );
                        }
                    }
                }
                None => {
                    // Dense: each pair's coherences once (on a diagonal block the upper
                    // triangle), applied both ways.
                    tri.clear();
                    for (i, &a) in rows.iter().enumerate() {
                        let from = if b.diagonal { i } else { 0 };
                        for &c in &cols[from..] {
                            tri.push(coh(a, c));
                        }
                    }
                    let mut t = tri.iter();
                    for (i, &a) in rows.iter().enumerate() {
                        let from = if b.diagonal { i } else { 0 };
                        for (j, &c) in cols.iter().enumerate().skip(from) {
                            let [vu, vw, vuw] = *t.next().expect("one value per pair");
                            dense_pair_apply(a, c, vu, vw, vuw, x, y, ru, rw, m2, w4);
                            if !(b.diagonal && i == j) {
                                dense_pair_apply(c, a, vu, vw, vuw, x, y, ru, rw, m2, w4);
                            }
                        }
                    }
                }
            }
        }
    }

    /// The O(N) product for one straight, level member with exponential coherence: the kernel
    /// e^(−a|Δs|) J_AB off the diagonal and J_ii on it ([`lumped_exp_apply`]). `first` means
    /// Y has not been written yet (overwrite instead of accumulate).
    fn apply_line(
        &self,
        blk: &Block,
        line: &LineGeometry,
        omega: f64,
        ws: &mut Workspace,
        first: bool,
    ) {
        let CoherenceModel::Exponential { cu, cw } = self.site.coherence else {
            return;
        };
        let m = self.mp;
        let w4 = 4 * m;
        let u = self.speed[blk.start];
        let f = omega / (2.0 * PI * u);
        let (au, aw) = (f * cu[1], f * cw[1]);
        // A level member has one height, so r_u r_w (the u-w coherence magnitude) is constant.
        let rr = ws.ru[blk.start] * ws.rw[blk.start];
        let beta = if first { 0.0 } else { 1.0 };
        let base = blk.start * w4;
        let n = blk.end - blk.start;
        lumped_uw_apply_line(
            line,
            [au, aw, 0.5 * (au + aw)], // Eq. 47 for the u-w decay
            rr,
            &ws.x[base..],
            &mut ws.y[base..],
            (2 * m, w4),
            beta,
            &mut ws.scratch[..uw_scratch_len(n, 2 * m)],
        );
    }
}

/// One pair's terms of Y = C X (see `apply_hmatrix`): row a receives from node b
/// y_u,a += c_u x_u,b − r_u,a c_uw r_w,b x_w,b and y_w,a += c_w x_w,b − r_w,a c_uw r_u,b x_u,b.
#[allow(clippy::too_many_arguments)]
#[inline]
fn dense_pair_apply(
    a: usize,
    b: usize,
    vu: f64,
    vw: f64,
    vuw: f64,
    x: &[f64],
    y: &mut [f64],
    ru: &[f64],
    rw: &[f64],
    m2: usize,
    w4: usize,
) {
    let (ku, kw) = (ru[a] * vuw * rw[b], rw[a] * vuw * ru[b]);
    let xb = &x[b * w4..(b + 1) * w4];
    let (xu, xw) = xb.split_at(m2);
    let ya = &mut y[a * w4..(a + 1) * w4];
    let (yu, yw) = ya.split_at_mut(m2);
    for k in 0..m2 {
        yu[k] += vu * xu[k] - ku * xw[k];
        yw[k] += vw * xw[k] - kw * xu[k];
    }
}

/// y[p_i][dst..dst+2M] += sign · d_(p_i) Σ_l a_l[i] Σ_j b_l[j] s_(q_j) x[q_j][src..src+2M]
/// for the rank-k factors `a` (k columns over p) and `b` (k columns over q), with the optional
/// diagonal scalings d (`dscale`, on the receiving node) and s (`sscale`, on the source);
/// `(src, dst)` are the offsets of the u or w half of a node's row.
#[allow(clippy::too_many_arguments)]
fn low_rank_apply(
    a: &[f64],
    b: &[f64],
    p: &[usize],
    q: &[usize],
    x: &[f64],
    y: &mut [f64],
    (src, dst): (usize, usize),
    sscale: Option<&[f64]>,
    dscale: Option<&[f64]>,
    sign: f64,
    m2: usize,
    w4: usize,
    t: &mut Vec<f64>,
) {
    let (np, nq) = (p.len(), q.len());
    if np == 0 || nq == 0 {
        return;
    }
    let k = b.len() / nq;
    t.clear();
    t.resize(k * m2, 0.0);
    for l in 0..k {
        let tl = &mut t[l * m2..(l + 1) * m2];
        for (j, &node) in q.iter().enumerate() {
            let w = b[l * nq + j] * sscale.map_or(1.0, |s| s[node]);
            let xr = &x[node * w4 + src..node * w4 + src + m2];
            for (tv, xv) in tl.iter_mut().zip(xr) {
                *tv += w * xv;
            }
        }
    }
    for (i, &node) in p.iter().enumerate() {
        let d = sign * dscale.map_or(1.0, |s| s[node]);
        let yr = &mut y[node * w4 + dst..node * w4 + dst + m2];
        for l in 0..k {
            let w = d * a[l * np + i];
            for (yv, tv) in yr.iter_mut().zip(&t[l * m2..(l + 1) * m2]) {
                *yv += w * tv;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_build_of_the_load_projection_is_the_same_sum() {
        let (nl, m) = (5, 8);
        let phi: Vec<f64> = (0..3 * nl * m)
            .map(|k| ((k * 37 % 19) as f64) - 9.0)
            .collect();
        let kc: Vec<[[f64; 3]; 4]> = (0..nl)
            .map(|a| {
                std::array::from_fn(|r| {
                    std::array::from_fn(|d| (a + 2 * r + 3 * d) as f64 * 0.25 - 1.0)
                })
            })
            .collect();
        let want: Vec<f64> = (0..nl * 4 * m)
            .map(|at| {
                let (a, r, i) = (at / (4 * m), (at / m) % 4, at % m);
                (0..3).map(|d| kc[a][r][d] * phi[(3 * a + d) * m + i]).sum()
            })
            .collect();
        let mut outs = Vec::new();
        let mut x = vec![0.0; nl * 4 * m];
        project_loads(&phi, &kc, &mut x, m);
        outs.push(x.clone());
        project_loads_portable(&phi, &kc, &mut x, m);
        outs.push(x.clone());
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                // SAFETY: the features were detected just above.
                unsafe { project_loads_avx2(&phi, &kc, &mut x, m) };
                outs.push(x.clone());
            }
            if std::is_x86_feature_detected!("avx512f") {
                // SAFETY: the feature was detected just above.
                unsafe { project_loads_avx512(&phi, &kc, &mut x, m) };
                outs.push(x.clone());
            }
        }
        for o in &outs {
            for (g, w) in o.iter().zip(&want) {
                assert!((g - w).abs() < 1e-12 * w.abs().max(1.0));
            }
        }
    }
}
