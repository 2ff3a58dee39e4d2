//! Modal buffeting-load cross-spectra S_Q(n) (thesis Eq. 25, 34-35, 42-48, 56; appendix A).
//!
//! For every loaded node a, the buffeting force of Eq. 25 is f_a = A_a [u_a, w_a]ᵀ with the
//! 3 × 2 complex matrix A_a = (q̄Bl/Ū)_a [[2C_H Θ_Hu, C_H' Θ_Hw], [2C_V Θ_Vu, C_V' Θ_Vw],
//! [2BC_M Θ_Mu, BC_M' Θ_Mw]]. The modal load is Q = Φᵀ f, so
//! S_Q = Σ_ab Φ_aᵀ A_a S_ab A_bᴴ Φ_b (Eq. 56 with Eq. 34-35), where S_ab is the two-point 2 × 2
//! cross-spectrum of Eq. 42/48 times the nodal-load correlation correction J (app. A).
//!
//! One evaluation, in order: [`LoadState::modal_spectrum`] fills the load rows X (admittance,
//! load coefficients, root spectra, mode shapes), the coherence operator of
//! [`super::coherence`] gives Y = C X (semiseparable, dense or hierarchical), and
//! [`super::project::hermitian_products`] forms S_Q = Xᵀ Y.

use super::coherence::dense::Dense;
use super::coherence::hierarchical::{Hierarchical, Tuning};
use super::coherence::kernel::{HeightProfile, NodeEntries, PairKernel};
use super::coherence::pairs::{self, live_prefix, EsduPair};
use super::coherence::semiseparable::LineGeometry;
use super::coherence::{CoherenceOperator, LineMember, PairPart, Representation, Scratch};
use crate::aero::StaticCoefficients;
use crate::structure::lumping::{tributary_gap, tributary_halves, LoadLumping};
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
    /// The hierarchical representation for every pair wherever the coherence model allows it
    /// (exponential coherence; ESDU 86010 where the site's profile has the verified
    /// interpolant), no member on the O(N) recursion: to test the representation on any model.
    Hierarchical,
}

pub use crate::structure::lumping::LoadNode;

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
    /// The coherence operator C of S_Q = Xᵀ C X̄.
    coherence: CoherenceOperator,
    /// Index of each load node's turbulence among the distinct heights (`unique_turb`).
    turb_index: Vec<usize>,
    unique_turb: Vec<PointTurbulence>,
}

/// Whether member `m` may take the semiseparable representation (the O(N) recursion): a deck
/// or pylon of several nodes on one level straight line normal to the wind, with exponential
/// coherence and app. A lumping. (It then does if its nodes' loaded intervals do not overlap,
/// which [`LoadState`] checks.)
pub fn may_take_line(
    model: &Model,
    m: &crate::structure::Member,
    lumping: LoadLumping,
    coherence: &CoherenceModel,
) -> bool {
    let Some(first) = m.nodes.first() else {
        return false;
    };
    let ax = model.frame.along_axis;
    let p0 = model.nodes[*first].position;
    lumping == LoadLumping::AppA
        && m.kind != MemberKind::Cable
        && matches!(coherence, CoherenceModel::Exponential { .. })
        && m.nodes.len() > 1
        && m.nodes.iter().all(|k| {
            let p = model.nodes[*k].position;
            (p[2] - p0[2]).abs() < 1e-6 && (p[ax] - p0[ax]).abs() < 1e-6
        })
}

/// At least this many load nodes, none of them on the semiseparable representation, take the
/// hierarchical representation of the coherence operator (fewer: dense, which is faster
/// there: measured on the refined 12-mode deck, dense 0.7-1.0 ms per load spectrum at 211
/// nodes against 1.5-1.7 ms, hierarchical 1.5 ms at 281 against 1.7-1.9 ms; with ESDU 86010,
/// `spanwind run` at one speed 2.3 s hierarchical against 2.9 s dense at 281 nodes).
pub const HMATRIX_MIN_NODES: usize = 256;

/// Per-thread scratch for one frequency.
///
/// The load vectors are stored node-major: row a holds [Re U, Im U, Re W, Im W] over the M
/// modes (4M values), so that a node's values are contiguous for the fill and the O(N)
/// recursions, and the same buffer read with row stride 2M is the (2N × 2M) real matrix
/// [Re | Im] of the stacked u and w loads.
pub struct Workspace {
    x: Vec<f64>,
    y: Vec<f64>,
    /// Re S_Q (upper triangle) and A = Xiᵀ Yr (M × M each; see `project`).
    re: DMatrix<f64>,
    a: DMatrix<f64>,
    ru: Vec<f64>,
    rw: Vec<f64>,
    coherence: Scratch,
    theta: Vec<[[Complex64; 2]; 3]>,
    amps: Vec<[f64; 3]>,
    kcoef: Vec<[[f64; 3]; 4]>,
}

impl Workspace {
    /// Node pairs whose coherences the hierarchical representation evaluated through this
    /// workspace so far ([`super::coherence::Scratch::pairs_evaluated`]; 0 on the other
    /// representations).
    pub fn coherence_pairs_evaluated(&self) -> u64 {
        self.coherence.pairs_evaluated()
    }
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
            let qualifies =
                path == CoherencePath::Fast && may_take_line(model, m, lumping, &site.coherence);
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
        // The coherence operator: the members that qualify on the O(N) recursion, the other
        // pairs dense or, on a large mesh with no such member, hierarchical.
        let unit: Vec<crate::wind::Separation> =
            nodes.iter().map(|n| blocks[n.member].unit).collect();
        let unit_esdu = (0..nl)
            .map(|a| {
                let t = &turb[a];
                [
                    EsduPair::new(t.ylu, t.zlu, &unit[a]),
                    EsduPair::new(t.ylw, t.zlw, &unit[a]),
                ]
            })
            .collect();
        let kernel = PairKernel {
            coherence: site.coherence,
            lumping,
            l: nodes.iter().map(|n| n.l).collect(),
            speed: speed_a.clone(),
            unit,
            unit_esdu,
        };
        let in_line: Vec<bool> = blocks.iter().map(|b| b.line.is_some()).collect();
        let fast = path != CoherencePath::Dense;
        let hierarchical = match path {
            CoherencePath::Fast => nl >= HMATRIX_MIN_NODES && !in_line.iter().any(|l| *l),
            CoherencePath::Hierarchical => true,
            CoherencePath::Dense => false,
        };
        let points: Vec<[f64; 3]> = nodes.iter().map(|n| model.nodes[n.node].position).collect();
        let lat = 1 - frame.along_axis;
        let wind: Vec<[f64; 3]> = points
            .iter()
            .map(|p| [p[frame.along_axis], p[lat], p[2]])
            .collect();
        let member: Vec<usize> = nodes.iter().map(|n| n.member).collect();
        // ESDU 86010 takes its pair constants at each pair's mean height: from a verified
        // interpolant of the site's profile, or (where none is found) the dense pairs.
        let profile = (hierarchical && site.coherence == CoherenceModel::Esdu86010)
            .then(|| {
                let (lo, hi) = heights
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), z| {
                        (a.min(*z), b.max(*z))
                    });
                HeightProfile::new(site, speed, lo, hi)
            })
            .flatten();
        let pair_part = match (hierarchical, site.coherence, profile) {
            (true, CoherenceModel::Exponential { cu, cw }, _) => PairPart::Hierarchical(Box::new(
                Hierarchical::new(&points, &member, Tuning::EXPONENTIAL, |perm| {
                    NodeEntries::new(&nodes, &wind, &kernel, cu, cw, perm)
                }),
            )),
            (true, CoherenceModel::Esdu86010, Some(profile)) => PairPart::Hierarchical(Box::new(
                Hierarchical::new(&points, &member, Tuning::ESDU, |perm| {
                    NodeEntries::esdu(&nodes, &wind, &kernel, &heights, profile, perm)
                }),
            )),
            _ => {
                let pairs = pairs::enumerate(
                    model, site, speed, &nodes, &heights, &speed_a, &in_line, fast,
                );
                if pairs.is_empty() {
                    PairPart::None
                } else {
                    PairPart::Dense(Dense::new(pairs, &nodes, &kernel, fast))
                }
            }
        };
        let lines = blocks
            .iter_mut()
            .filter_map(|b| {
                b.line.take().map(|geometry| LineMember {
                    start: b.start,
                    end: b.end,
                    geometry,
                })
            })
            .collect();
        let coherence = CoherenceOperator {
            kernel,
            lines,
            pairs: pair_part,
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
            speed: speed_a,
            turb,
            coef,
            phi_t,
            mp,
            groups,
            group_of,
            coherence,
        }
    }

    /// Whether the pairs outside the semiseparable members take the hierarchical
    /// representation of the coherence operator rather than dense matrices.
    pub fn hierarchical(&self) -> bool {
        self.coherence.representation() == Representation::Hierarchical
    }

    /// The coherence operator C of S_Q = Xᵀ C X̄.
    pub fn coherence(&self) -> &CoherenceOperator {
        &self.coherence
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
        for p in self.coherence.dense_pairs() {
            let v = self.coherence.kernel.pair(p, omega);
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
    /// Zeros unless the representation is dense.
    pub fn dense_pair_counts(&self, n_hz: f64) -> (usize, usize, usize) {
        let pairs = self.coherence.dense_pairs();
        let live = live_prefix(pairs, 2.0 * PI * n_hz, |p| p.omega_dead);
        let total = pairs.len();
        (total, self.coherence.dense_classes(), total - live)
    }

    /// A workspace sized for this model.
    pub fn workspace(&self) -> Workspace {
        let nl = self.nodes.len();
        let m = self.mp;
        Workspace {
            x: vec![0.0; 4 * m * nl],
            y: vec![0.0; 4 * m * nl],
            re: DMatrix::zeros(m, m),
            a: DMatrix::zeros(m, m),
            ru: vec![0.0; nl],
            rw: vec![0.0; nl],
            coherence: self.coherence.scratch(nl, m),
            theta: Vec::with_capacity(self.groups.len()),
            amps: Vec::with_capacity(self.unique_turb.len()),
            kcoef: vec![[[0.0; 3]; 4]; nl],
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
        self.coherence.apply(
            omega,
            &ws.x,
            &ws.ru,
            &ws.rw,
            &mut ws.y,
            m,
            &mut ws.coherence,
        );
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
        self.coherence
            .correct(&ws.x, nl, m, mr, &mut ws.re, &mut ws.a, &mut ws.coherence);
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
