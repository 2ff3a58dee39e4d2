//! The hierarchical representation of the coherence operator: the load nodes in a cluster
//! tree ([`super::cluster::Partition`]), near blocks dense, well-separated blocks in low rank
//! by adaptive cross approximation, rebuilt at every frequency from the pair coherences
//! (Eq. 43-47 with app. A). The coherence of two separated groups of nodes is a smooth
//! function of their separations (low rank at low frequency) and vanishes at high frequency
//! (the e^(−60) bound skips the block), so the work per frequency grows like N log N.
//!
//! The loads are gathered into the tree's order once per frequency, so that every block is a
//! contiguous range of rows and is applied by matrix products, as
//! Z = C [X_u | X_w | r_w X_w | r_u X_u] kernel by kernel (C_uu on the first group, C_ww on
//! the second, C_uw on the last two), and then Y_u = Z_1 − r_u Z_3, Y_w = Z_2 − r_w Z_4:
//! the operator [[C_uu, −K], [−Kᵀ, C_ww]] with K_ab = r_u,a C_uw,ab r_w,b.
//!
//! The entries come from the two nodes' data ([`NodeEntries`]: exponential coherence, or ESDU
//! 86010 with each pair's mean-height turbulence from a verified interpolant of the site's
//! profile), so nothing of size N² is stored. The set-up bounds every block's e^(−60)
//! frequency from its two clusters' bounding boxes ([`NodeEntries::block_dead_bound`], O(size)
//! per block) and finds the tentative blocks' probes (the exponential model's neighbouring
//! clusters only). A site whose profile has no such interpolant over the nodes' heights (a
//! kink) leaves the pairs to the dense representation.
//!
//! Besides the well-separated blocks, neighbouring clusters of one smooth member are tried in
//! low rank too (the exponential of the distance along a smooth curve is nearly separable:
//! e^(−κ|Δ|) exactly on a straight line). Such a tentative block is accepted only if the
//! residual of its approximation is below the tolerance on the row and the column through
//! its closest pair of nodes (where the kernel's kink at zero separation would show), and is
//! otherwise replaced by its partition into smaller blocks.
//!
//! A far block is refined the same way: where its ACA does not converge within a fraction of
//! its size ([`Tuning::refined_rank`]: a quarter for the exponential model, 2/5 for ESDU; at
//! most 32 terms, and given up early where the terms' decay says so), its
//! partition into smaller far blocks is tried instead. A kernel with a ridge along a
//! separation (ESDU 86010's switch to c = 1, Eq. 45) is then of low rank away from the ridge
//! and resolved near it by small blocks, instead of a large block computed densely. A block
//! that the switch crosses ([`NodeEntries::esdu_switch_inside`], from nine of its pairs) goes
//! to its partition without a try: across the kink it is of nearly full rank (two clusters of
//! 560 nodes at η = 1: rank 495 at the ACA's tolerance, 7 without the switch), its failed tries
//! were 22 % of the pairs evaluated over a run at 4481 nodes (counted), and a try that stopped
//! early across it was the whole of ESDU's difference from `--dense` (1.8e-9 of a diagonal
//! S_Q entry at 2241 nodes; 5e-14 without those tries).

use super::cluster::{aca_by_lines, Line, Partition};
use super::kernel::NodeEntries;
use crate::freq::strided::{gemm, View, ViewMut};

/// How the blocks are tried, by the kernel's form.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tuning {
    /// Neighbouring clusters of one member tried in low rank ([`Partition::new`]).
    pub neighbours: bool,
    /// Far blocks smaller than this on a side are computed densely (cheaper than the ACA).
    pub aca_min_size: usize,
    /// The largest rank tried on a block with a partition, as a fraction (numerator,
    /// denominator) of its smaller side (at most [`REFINED_MAX_RANK`]); beyond it the partition
    /// is used.
    pub refined_rank: (usize, usize),
    /// The ACA's tolerance applies to the larger of a block's Frobenius norm and this times
    /// √(entries) ([`aca_by_lines`]; coherences are at most 1): a block of weak coherences
    /// stops at the absolute accuracy of a block of strong ones. 0: relative to each block.
    pub aca_floor: f64,
}

impl Tuning {
    /// The exponential coherence (Eq. 43-44): exactly separable along a straight member, of
    /// rank 1-3 in a far block of two leaves, so that even those are worth the ACA.
    pub(crate) const EXPONENTIAL: Tuning = Tuning {
        neighbours: true,
        aca_min_size: 12,
        refined_rank: (1, 4),
        aca_floor: 1.0,
    };
    /// ESDU 86010 (Eq. 45-46): |Δ|^1.5 at zero separation and the c = 1 switch make its far
    /// blocks of rank 7-12 at the ACA's tolerance, so that a block of two leaves (≤ 24 on a
    /// side) saves little when it converges and costs twice its dense entries when it does
    /// not (measured on the refined 12-mode deck: 55 % of the entries went into failed tries).
    /// A far block of two clusters of ~35 (whose partition is four dense leaf blocks) takes
    /// ranks up to 2/5 of its side: its ESDU rank at η = 1 is 9-14 (the |Δ|^1.5 of Eq. 45 seen
    /// from a distance equal to the diameter), and a quarter of the side sent 83 % of those
    /// tries to their partition at 2241 nodes (counted; 2/5: 43 %, and 13 % fewer pairs evaluated
    /// over a run). The ACA's tolerance has the exponential model's floor since the blocks
    /// across the switch to c = 1 are no longer tried (before, a try across that kink could
    /// stop on a wrong approximation, and the floor let it stop earlier): 20 % fewer pairs
    /// evaluated, S_Q within 3e-11 of `--dense` (561 nodes) against 1.2e-10 without the
    /// switch test.
    pub(crate) const ESDU: Tuning = Tuning {
        neighbours: false,
        aca_min_size: 32,
        refined_rank: (2, 5),
        aca_floor: 1.0,
    };
}

/// Largest rank tried on a block that has a partition to fall back on.
const REFINED_MAX_RANK: usize = 32;

/// Relative Frobenius accuracy of every low-rank block.
const ACA_TOLERANCE: f64 = 1e-11;

/// Largest residual of a tentative block's low-rank form on its probe row and column,
/// relative to their largest entry. (A guard against a missed kink, not a bound on the whole
/// block: on the refined 12-mode deck the accepted blocks' largest entry errors were up to
/// 2e-9 of their largest entry, and S_Q within 6e-11 of the dense product.)
const PROBE_TOLERANCE: f64 = 1e-10;

/// The cluster tree, its blocks and how their entries are evaluated.
pub(crate) struct Hierarchical {
    partition: Partition,
    entries: NodeEntries,
    /// Per block, the largest `omega_dead` of its pairs (rad/s): above it the block is zero.
    block_dead: Vec<f64>,
    /// Per block, the closest pair of nodes (tree positions; tentative blocks only).
    probe: Vec<(usize, usize)>,
    aca_min_size: usize,
    refined_rank: (usize, usize),
    aca_floor: f64,
}

/// Per-thread scratch of the hierarchical representation.
#[derive(Default)]
pub(crate) struct HierScratch {
    /// The sources and the results in the tree's order, N rows of 8M.
    xp: Vec<f64>,
    zp: Vec<f64>,
    /// A dense block's three kernels (row-major, side by side).
    blk: Vec<f64>,
    line: Vec<f64>,
    slot: Vec<u32>,
    t: Vec<f64>,
    /// Node pairs whose three coherences were evaluated through this scratch (a measure of
    /// the work, for the tests of its growth with the mesh).
    pub(crate) pairs_evaluated: u64,
}

impl Hierarchical {
    /// The operator of the load nodes at `points` (m, any frame) with the entries that
    /// `entries` makes for the tree's permutation (`perm[k]`: the node at position k).
    /// `tuning`: how the blocks are tried, by the kernel's form.
    pub(crate) fn new(
        points: &[[f64; 3]],
        member: &[usize],
        tuning: Tuning,
        entries: impl FnOnce(&[usize]) -> NodeEntries,
    ) -> Self {
        let partition = Partition::new(points, member, tuning.neighbours);
        let entries = entries(&partition.perm);
        let perm = &partition.perm;
        // The blocks without descendants cover every pair once: each bounded from its two
        // ranges' boxes (O(size) per block); a block with descendants is dead above the
        // largest bound of the blocks of its partition.
        let blocks = &partition.blocks;
        let mut block_dead: Vec<f64> = blocks
            .iter()
            .map(|b| {
                if b.descendants == 0 {
                    entries.block_dead_bound(b.rows.0..b.rows.1, b.cols.0..b.cols.1)
                } else {
                    0.0
                }
            })
            .collect();
        for i in (0..blocks.len()).rev() {
            if blocks[i].descendants > 0 {
                let d = block_dead[i + 1..=i + blocks[i].descendants]
                    .iter()
                    .fold(0.0f64, |a, b| a.max(*b));
                block_dead[i] = d;
            }
        }
        let dist2 = |a: usize, b: usize| {
            let (p, q) = (points[perm[a]], points[perm[b]]);
            (0..3).map(|d| (p[d] - q[d]).powi(2)).sum::<f64>()
        };
        let probe = blocks
            .iter()
            .map(|b| {
                if b.tentative {
                    closest_pair(b.rows, b.cols, dist2)
                } else {
                    (b.rows.0, b.cols.0)
                }
            })
            .collect();
        Hierarchical {
            partition,
            entries,
            block_dead,
            probe,
            aca_min_size: tuning.aca_min_size,
            refined_rank: tuning.refined_rank,
            aca_floor: tuning.aca_floor,
        }
    }

    /// Whether the low-rank `lr` of the block (rows `r0..r1`, columns `c0..c1` of the tree)
    /// matches the three kernels to [`PROBE_TOLERANCE`] of their largest entry on row `i` and
    /// column `j` of the block.
    #[allow(clippy::too_many_arguments)]
    fn residual_ok(
        &self,
        lr: &super::cluster::LowRank,
        i: usize,
        j: usize,
        (r0, r1): (usize, usize),
        (c0, c1): (usize, usize),
        omega: f64,
        s: &mut HierScratch,
    ) -> bool {
        let (mr, nc, k) = (r1 - r0, c1 - c0, lr.rank());
        let mut worst = 0.0f64;
        let mut top = 0.0f64;
        s.blk.resize(3 * mr.max(nc), 0.0);
        // Row i: entry (i, c·nc + q) ≈ Σ_l u[l·mr + i] v[l·3nc + c·nc + q].
        self.entries
            .line(r0 + i, c0..c1, omega, &mut s.blk[..3 * nc]);
        s.pairs_evaluated += (nc + mr) as u64;
        for (q, e) in s.blk[..3 * nc].iter().enumerate() {
            let a: f64 = (0..k)
                .map(|l| lr.u[l * mr + i] * lr.v[l * 3 * nc + q])
                .sum();
            worst = worst.max((e - a).abs());
            top = top.max(e.abs());
        }
        // Column j of each kernel: entry (p, c·nc + j).
        self.entries
            .line(c0 + j, r0..r1, omega, &mut s.blk[..3 * mr]);
        for c in 0..3 {
            for p in 0..mr {
                let e = s.blk[c * mr + p];
                let a: f64 = (0..k)
                    .map(|l| lr.u[l * mr + p] * lr.v[l * 3 * nc + c * nc + j])
                    .sum();
                worst = worst.max((e - a).abs());
                top = top.max(e.abs());
            }
        }
        worst <= PROBE_TOLERANCE * top
    }

    /// Y = C X on the stacked loads: rows of [U | W] (2M values each, `m2` = 2M), the
    /// operator [[C_uu, −K], [−Kᵀ, C_ww]] with K_ab = r_u,a C_uw,ab r_w,b. Overwrites Y.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn apply(
        &self,
        omega: f64,
        x: &[f64],
        ru: &[f64],
        rw: &[f64],
        y: &mut [f64],
        m2: usize,
        s: &mut HierScratch,
    ) {
        let perm = &self.partition.perm;
        let nl = perm.len();
        let (w4, w) = (2 * m2, 4 * m2);
        s.xp.resize(nl * w, 0.0);
        s.zp.clear();
        s.zp.resize(nl * w, 0.0);
        for (k, &a) in perm.iter().enumerate() {
            let (xu, xw) = x[a * w4..(a + 1) * w4].split_at(m2);
            let row = &mut s.xp[k * w..(k + 1) * w];
            let (g0, rest) = row.split_at_mut(m2);
            let (g1, rest) = rest.split_at_mut(m2);
            let (g2, g3) = rest.split_at_mut(m2);
            g0.copy_from_slice(xu);
            g1.copy_from_slice(xw);
            for i in 0..m2 {
                g2[i] = rw[a] * xw[i];
                g3[i] = ru[a] * xu[i];
            }
        }
        // Kernel c acts on the column group (offset, width) of the sources.
        let groups = [(0, m2), (m2, m2), (2 * m2, 2 * m2)];
        let blocks = &self.partition.blocks;
        let mut bi = 0;
        while bi < blocks.len() {
            let b = &blocks[bi];
            if self.block_dead[bi] < omega {
                bi += 1 + b.descendants;
                continue;
            }
            let (r0, r1) = b.rows;
            let (c0, c1) = b.cols;
            let (mr, nc) = (r1 - r0, c1 - c0);
            // A block of two leaves may take up to half its size in rank (beyond that dense is
            // cheaper); one with a partition the tuning's fraction, at most REFINED_MAX_RANK,
            // else its partition is tried instead (a ridge of the kernel, as ESDU's c = 1 switch,
            // is then resolved by smaller blocks; a failed try costs O(rank (m + n))).
            let parts = b.descendants > 0;
            let max_rank = if parts {
                (mr.min(nc) * self.refined_rank.0 / self.refined_rank.1).min(REFINED_MAX_RANK)
            } else {
                mr.min(nc) / 2
            };
            let candidate = (b.far || b.tentative) && mr.min(nc) >= self.aca_min_size;
            // ESDU 86010's switch to c = 1 inside the block: nearly of full rank there, so no
            // try (its partition, or dense for two leaves).
            let try_low = candidate && !self.entries.esdu_switch_inside(r0..r1, c0..c1, omega);
            let low = if try_low {
                let entries = &self.entries;
                // Columns of the three kernels of one node come from one pass: keep them
                // (ACA's pivots often pick the same node in the three kernels).
                let (cache, slot, count) = (&mut s.line, &mut s.slot, &mut s.pairs_evaluated);
                cache.clear();
                slot.clear();
                slot.resize(nc, u32::MAX);
                aca_by_lines(
                    mr,
                    3 * nc,
                    |line, k, out| match line {
                        Line::Row => {
                            *count += nc as u64;
                            entries.line(r0 + k, c0..c1, omega, out)
                        }
                        Line::Column => {
                            let (comp, j) = (k / nc, k % nc);
                            if slot[j] == u32::MAX {
                                slot[j] = (cache.len() / (3 * mr)) as u32;
                                let at = cache.len();
                                cache.resize(at + 3 * mr, 0.0);
                                *count += mr as u64;
                                entries.line(c0 + j, r0..r1, omega, &mut cache[at..]);
                            }
                            let at = slot[j] as usize * 3 * mr + comp * mr;
                            out.copy_from_slice(&cache[at..at + mr]);
                        }
                    },
                    ACA_TOLERANCE,
                    self.aca_floor,
                    max_rank,
                )
            } else {
                None
            };
            let low = match low {
                Some(lr) if b.tentative => {
                    let (pr, pc) = self.probe[bi];
                    let ok = self.residual_ok(&lr, pr - r0, pc - c0, (r0, r1), (c0, c1), omega, s);
                    ok.then_some(lr)
                }
                other => other,
            };
            if parts && candidate && low.is_none() {
                // Not of low rank here: its partition instead.
                bi += 1;
                continue;
            }
            // Low rank, or dense (a block too small to try, or two leaves), whole.
            bi += 1 + b.descendants;
            match low {
                Some(lr) => {
                    // C_c = U V_cᵀ with U (mr × k, column l at l·mr) and V_c (nc × k, column l
                    // at l·3nc + c·nc).
                    let k = lr.rank();
                    if k == 0 {
                        continue;
                    }
                    for (c, &(g, gw)) in groups.iter().enumerate() {
                        let u = View::new(&lr.u, (mr, k), (1, mr));
                        let vt = View::new(&lr.v[c * nc..], (k, nc), (3 * nc, 1));
                        let ut = View::new(&lr.u, (k, mr), (mr, 1));
                        let v = View::new(&lr.v[c * nc..], (nc, k), (1, 3 * nc));
                        s.t.resize(k * gw, 0.0);
                        // Z_t += U (V_cᵀ X_s), then Z_s += V_c (Uᵀ X_t).
                        for (left, right, (src, ns), (dst, nd)) in
                            [(u, vt, (c0, nc), (r0, mr)), (v, ut, (r0, mr), (c0, nc))]
                        {
                            let x_src = View::new(&s.xp[src * w + g..], (ns, gw), (w, 1));
                            let t = ViewMut::new(&mut s.t, (k, gw), (gw, 1));
                            gemm(1.0, right, x_src, 0.0, t);
                            let t = View::new(&s.t, (k, gw), (gw, 1));
                            let z_dst = ViewMut::new(&mut s.zp[dst * w + g..], (nd, gw), (w, 1));
                            gemm(1.0, left, t, 1.0, z_dst);
                        }
                    }
                }
                None => {
                    // Dense: the three kernels of the block row by row, [C_u | C_w | C_uw]
                    // (each mr × nc, row-major), applied both ways off the diagonal.
                    s.blk.resize(3 * mr * nc, 0.0);
                    s.line.resize(3 * nc, 0.0);
                    // (A diagonal block is symmetric: its upper triangle row by row, mirrored.)
                    for i in 0..mr {
                        let from = if b.diagonal { i } else { 0 };
                        let w = nc - from;
                        self.entries
                            .line(r0 + i, c0 + from..c1, omega, &mut s.line[..3 * w]);
                        s.pairs_evaluated += w as u64;
                        for c in 0..3 {
                            let at = c * mr * nc + i * nc + from;
                            s.blk[at..at + w].copy_from_slice(&s.line[c * w..(c + 1) * w]);
                        }
                    }
                    if b.diagonal {
                        for c in 0..3 {
                            let blk = &mut s.blk[c * mr * nc..(c + 1) * mr * nc];
                            for i in 0..mr {
                                for j in 0..i {
                                    blk[i * nc + j] = blk[j * nc + i];
                                }
                            }
                        }
                    }
                    for (c, &(g, gw)) in groups.iter().enumerate() {
                        let blk = &s.blk[c * mr * nc..(c + 1) * mr * nc];
                        gemm(
                            1.0,
                            View::new(blk, (mr, nc), (nc, 1)),
                            View::new(&s.xp[c0 * w + g..], (nc, gw), (w, 1)),
                            1.0,
                            ViewMut::new(&mut s.zp[r0 * w + g..], (mr, gw), (w, 1)),
                        );
                        if !b.diagonal {
                            gemm(
                                1.0,
                                View::new(blk, (nc, mr), (1, nc)),
                                View::new(&s.xp[r0 * w + g..], (mr, gw), (w, 1)),
                                1.0,
                                ViewMut::new(&mut s.zp[c0 * w + g..], (nc, gw), (w, 1)),
                            );
                        }
                    }
                }
            }
        }
        for (k, &a) in perm.iter().enumerate() {
            let z = &s.zp[k * w..(k + 1) * w];
            let (yu, yw) = y[a * w4..(a + 1) * w4].split_at_mut(m2);
            for i in 0..m2 {
                yu[i] = z[i] - ru[a] * z[2 * m2 + i];
                yw[i] = z[m2 + i] - rw[a] * z[3 * m2 + i];
            }
        }
    }
}

/// The closest pair of nodes (positions `rows.0..rows.1` × `cols.0..cols.1`, squared distance
/// `dist2`) of a tentative block, in O(rows + columns): nearest neighbours in turn, from the
/// column nearest the rows' first node, until the pair repeats. Two neighbouring stretches of
/// one member meet at one place, where this lands on the closest pair (the test compares it
/// with every pair); elsewhere it gives a pair of locally closest nodes, which serves the
/// probe as well.
fn closest_pair(
    rows: (usize, usize),
    cols: (usize, usize),
    dist2: impl Fn(usize, usize) -> f64,
) -> (usize, usize) {
    let nearest = |from: usize, range: (usize, usize)| {
        (range.0..range.1)
            .map(|k| (dist2(from, k), k))
            .fold(
                (f64::INFINITY, range.0),
                |m, v| if v.0 < m.0 { v } else { m },
            )
            .1
    };
    let mut y = nearest(rows.0, cols);
    let mut x = nearest(y, rows);
    for _ in 0..16 {
        let y2 = nearest(x, cols);
        let x2 = nearest(y2, rows);
        if (x2, y2) == (x, y) {
            break;
        }
        (x, y) = (x2, y2);
    }
    (x, y)
}

#[cfg(test)]
mod tests {
    use super::super::PairPart;
    use crate::freq::loads::{CoherencePath, LoadState};
    use crate::structure::lumping::LoadLumping;
    use crate::wind::CoherenceModel;

    /// The load state of `c` at 30 m/s without static twist on the hierarchical and on the
    /// plain dense representation.
    fn hierarchical_and_dense(
        c: &crate::case::Case,
        lumping: LoadLumping,
    ) -> (LoadState<'_>, LoadState<'_>) {
        let zero = vec![0.0; c.model.nodes.len()];
        let build = |p| LoadState::with_lumping(&c.model, &c.site, 30.0, &zero, p, lumping);
        (
            build(CoherencePath::Hierarchical),
            build(CoherencePath::Dense),
        )
    }

    #[test]
    fn the_block_dead_bounds_hold_for_every_pair_of_their_block() {
        // ESDU 86010 on the 12-mode deck (cambered, one member) and on Kärkinen (deck, pylons
        // and stays: pairs across members, heights over some 100 m), and Kärkinen with 3-D
        // exponential coherence: every block's bound from its boxes is at least the largest
        // per-pair bound of its pairs (the pairs' own geometry, libm powers), app. A and nodal;
        // and it is not vacuous: on the far blocks it is within a factor of 1.5 of that largest
        // pair bound (the boxes' distance is nearly the closest pair's).
        let exponential = CoherenceModel::Exponential {
            cu: [3.0, 10.0, 10.0],
            cw: [3.0, 6.5, 3.0],
        };
        for (file, exp) in [
            ("data/suspension-12-modes/case.toml", false),
            ("data/karkinen-bridge/case.toml", false),
            ("data/karkinen-bridge/case.toml", true),
        ] {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
            let mut c = crate::case::load(&path).unwrap();
            if exp {
                c.site.coherence = exponential;
            } else {
                assert_eq!(c.site.coherence, CoherenceModel::Esdu86010);
            }
            if file.contains("karkinen") && !exp {
                // Lifted 50 m: the pylons' feet below ESDU 85020's lowest height put a kink
                // into the profile, which leaves the case to the dense pairs.
                c.model.nodes.iter_mut().for_each(|n| n.position[2] += 50.0);
            }
            let zero = vec![0.0; c.model.nodes.len()];
            for lumping in [LoadLumping::AppA, LoadLumping::Nodal] {
                let s = LoadState::with_lumping(
                    &c.model,
                    &c.site,
                    30.0,
                    &zero,
                    CoherencePath::Hierarchical,
                    lumping,
                );
                let PairPart::Hierarchical(h) = &s.coherence().pairs else {
                    panic!("{file}: not hierarchical");
                };
                let (mut finite, mut worst) = (0, 1.0f64);
                for b in h.partition.blocks.iter().filter(|b| b.descendants == 0) {
                    let want = (b.rows.0..b.rows.1)
                        .flat_map(|x| (b.cols.0..b.cols.1).map(move |y| (x, y)))
                        .map(|(x, y)| h.entries.dead_omega(x, y))
                        .fold(0.0, f64::max);
                    let got = h
                        .entries
                        .block_dead_bound(b.rows.0..b.rows.1, b.cols.0..b.cols.1);
                    assert!(
                        got >= want * (1.0 - 1e-12),
                        "{file} {lumping:?} block {:?}×{:?}: {got} below {want}",
                        b.rows,
                        b.cols
                    );
                    if b.far && want.is_finite() {
                        finite += 1;
                        worst = worst.max(got / want);
                    }
                }
                assert!(
                    finite > 0,
                    "{file}: far blocks with finite bounds are in play"
                );
                assert!(
                    worst <= 1.5,
                    "{file} {lumping:?}: a bound {worst}× the pairs'"
                );
            }
        }
    }

    #[test]
    fn the_esdu_switch_is_found_in_every_block_it_crosses() {
        // ESDU 86010 on the 12-mode deck (one cambered member) and on Kärkinen lifted 50 m
        // (deck, pylons, stays), both lumpings, at 60 frequencies from 0.0005 to 1 Hz: for
        // every far block, the switch to c = 1 of Eq. 45 lies inside it when the sign of
        // c₀ (base + w²)^(−b) − 1 differs between two of its pairs — each pair's own constants
        // from the dense oracle (`EsduPair::new` at the pair's mean height from the site, libm
        // powers). On the deck
        // the nine-pair test finds every such block (53), and never one without it; across
        // members, where a block's corners need not hold its extreme separations, it finds at
        // least 99 in 100 (measured: 25 017 of 25 036), never one without it.
        use std::collections::HashMap;
        for (file, lift) in [
            ("data/suspension-12-modes/case.toml", 0.0),
            ("data/karkinen-bridge/case.toml", 50.0),
        ] {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
            let mut c = crate::case::load(&path).unwrap();
            assert_eq!(c.site.coherence, CoherenceModel::Esdu86010);
            c.model.nodes.iter_mut().for_each(|n| n.position[2] += lift);
            for lumping in [LoadLumping::AppA, LoadLumping::Nodal] {
                let (hier, dense) = hierarchical_and_dense(&c, lumping);
                let PairPart::Hierarchical(h) = &hier.coherence().pairs else {
                    panic!("{file}: not hierarchical");
                };
                let pairs: HashMap<(usize, usize), &super::super::pairs::Pair> = dense
                    .coherence()
                    .dense_pairs()
                    .iter()
                    .map(|p| ((p.a.min(p.b), p.a.max(p.b)), p))
                    .collect();
                let perm = &h.partition.perm;
                let (mut crossed, mut found, mut false_alarms) = (0, 0, 0);
                for k in 0..60 {
                    let n_hz = 0.0005 * 2000f64.powf(k as f64 / 59.0);
                    let omega = 2.0 * std::f64::consts::PI * n_hz;
                    for b in h.partition.blocks.iter().filter(|b| b.far) {
                        let (mut above, mut below) = ([false; 2], [false; 2]);
                        for x in b.rows.0..b.rows.1 {
                            for y in b.cols.0..b.cols.1 {
                                let (na, nb) = (perm[x], perm[y]);
                                let p = pairs[&(na.min(nb), na.max(nb))];
                                let d2 = p.sep.dy * p.sep.dy + p.sep.dz * p.sep.dz;
                                let w2 = omega * omega * d2 / (p.u_mid * p.u_mid);
                                for (k, e) in [p.esdu_u, p.esdu_w].iter().enumerate() {
                                    if e.c0 == 0.0 {
                                        continue;
                                    }
                                    let g = e.c_free(w2);
                                    above[k] |= g > 1.0;
                                    below[k] |= g <= 1.0;
                                }
                            }
                        }
                        let inside = (above[0] && below[0]) || (above[1] && below[1]);
                        let flagged = h.entries.esdu_switch_inside(
                            b.rows.0..b.rows.1,
                            b.cols.0..b.cols.1,
                            omega,
                        );
                        crossed += usize::from(inside);
                        found += usize::from(inside && flagged);
                        false_alarms += usize::from(flagged && !inside);
                    }
                }
                assert!(
                    crossed >= 20,
                    "{file}: blocks across the switch are in play"
                );
                assert_eq!(false_alarms, 0, "{file} {lumping:?}");
                if lift == 0.0 {
                    assert_eq!(found, crossed, "{file} {lumping:?}");
                } else {
                    assert!(
                        100 * found >= 99 * crossed,
                        "{file} {lumping:?}: {found} of {crossed}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_probes_are_the_closest_pairs_of_their_blocks() {
        // Decks of 1500 nodes (10 m spacing): straight, cambered and hung in a 150 m sag, with
        // the nodes moved along and across by up to 40 % of the spacing, and a deck with a
        // pylon beside it (two members): every tentative block's probe, found in O(size), is as
        // close as the closest of all its pairs.
        use super::super::cluster::Partition;
        let mut tentative = 0;
        for variant in 0..4 {
            let n = 1500;
            let mut pts: Vec<[f64; 3]> = (0..n)
                .map(|i| {
                    let s = i as f64 / (n - 1) as f64 - 0.5;
                    let t = (i * 7919 % 13) as f64 / 6.0 - 1.0;
                    let y = 10.0 * i as f64;
                    match variant {
                        0 => [0.0, y, 60.0],
                        1 => [0.0, y, 60.0 + 20.0 * (1.0 - 4.0 * s * s)],
                        2 => [
                            4.0 * t,
                            y + 4.0 * t * t,
                            200.0 + 150.0 * (4.0 * s * s - 1.0),
                        ],
                        _ => [0.0, y, 60.0],
                    }
                })
                .collect();
            let mut member = vec![0usize; n];
            if variant == 3 {
                // The last 300 nodes stand as a pylon beside the deck's middle.
                for (k, p) in pts.iter_mut().enumerate().skip(n - 300) {
                    *p = [15.0, 7500.0, 2.0 * (k - (n - 300)) as f64];
                    member[k] = 1;
                }
            }
            let part = Partition::new(&pts, &member, true);
            let d2 = |a: usize, b: usize| -> f64 {
                let (p, q) = (pts[part.perm[a]], pts[part.perm[b]]);
                (0..3).map(|d| (p[d] - q[d]).powi(2)).sum()
            };
            for b in part.blocks.iter().filter(|b| b.tentative) {
                tentative += 1;
                let (x, y) = super::closest_pair(b.rows, b.cols, d2);
                let best = (b.rows.0..b.rows.1)
                    .flat_map(|i| (b.cols.0..b.cols.1).map(move |j| (i, j)))
                    .map(|(i, j)| d2(i, j))
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    d2(x, y) <= best,
                    "variant {variant}, block {:?}×{:?}: probe {} m², closest {best} m²",
                    b.rows,
                    b.cols,
                    d2(x, y)
                );
            }
        }
        assert!(
            tentative >= 100,
            "tentative blocks are in play: {tentative}"
        );
    }

    #[test]
    fn entries_from_the_nodes_equal_the_pair_kernel_on_every_pair() {
        // Kärkinen (deck, pylons, stays) with exponential coherence in all three directions:
        // every entry the hierarchical representation computes from the two nodes' data equals
        // the pair kernel on the tabulated pair geometry of the dense oracle (the
        // independent path: separations from the frame, gaps from the tributary intervals,
        // libm exponentials), under both lumpings, from 0.001 to 2 Hz.
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/karkinen-bridge/case.toml");
        let mut c = crate::case::load(&path).unwrap();
        c.site.coherence = CoherenceModel::Exponential {
            cu: [3.0, 10.0, 10.0],
            cw: [3.0, 6.5, 3.0],
        };
        for lumping in [LoadLumping::AppA, LoadLumping::Nodal] {
            let (hier, dense) = hierarchical_and_dense(&c, lumping);
            let PairPart::Hierarchical(h) = &hier.coherence().pairs else {
                panic!("not hierarchical");
            };
            let mut pos = vec![0; h.partition.perm.len()];
            for (k, &a) in h.partition.perm.iter().enumerate() {
                pos[a] = k;
            }
            let (op, pairs) = (dense.coherence(), dense.coherence().dense_pairs());
            assert_eq!(pairs.len(), pos.len() * (pos.len() + 1) / 2);
            let mut same_member = 0;
            for n_hz in [0.001, 0.05, 0.3, 2.0] {
                let omega = 2.0 * std::f64::consts::PI * n_hz;
                let mut out = [0.0; 3];
                for p in pairs {
                    let want = op.kernel.pair(p, omega);
                    let (a, b) = (pos[p.a], pos[p.b]);
                    h.entries.line(a, b..b + 1, omega, &mut out);
                    for (g, w) in out.iter().zip(want) {
                        assert!(
                            (g - w).abs() <= 1e-13 * w.abs() + 1e-300,
                            "{lumping:?} {n_hz} Hz pair {} {}: {g} vs {w}",
                            p.a,
                            p.b
                        );
                    }
                    same_member += usize::from(p.same_member && p.a != p.b && p.ds > 0.0);
                }
            }
            assert!(
                same_member > 1000,
                "the app. A pairs along members are in play"
            );
        }
    }
}
