//! The cluster tree, block partition and adaptive cross approximation (ACA) of the
//! hierarchical representation ([`super::hierarchical`]).
//!
//! The geometry (cluster tree and block partition) is built once per load state: the nodes
//! are split recursively at the median of their bounding box's longest side (so a cambered
//! deck, a pylon or a stay is a chain of clusters), and a pair of clusters is far when the
//! larger diameter is at most their distance. ACA with partial pivoting (Bebendorf 2000)
//! adds rank-one cross terms u vᵀ until ‖u‖‖v‖ ≤ ε ‖S_k‖_F; a block whose rank would reach
//! half its size is computed densely instead.

/// Largest cluster that is not split.
pub const LEAF: usize = 24;

/// A cluster: a contiguous range of the permuted nodes with its bounding box.
#[derive(Clone, Debug)]
struct Cluster {
    start: usize,
    end: usize,
    lo: [f64; 3],
    hi: [f64; 3],
    children: Option<(usize, usize)>,
    /// The group (member) of all its nodes, if they share one.
    group: Option<usize>,
}

impl Cluster {
    fn diameter(&self) -> f64 {
        (0..3)
            .map(|d| (self.hi[d] - self.lo[d]).powi(2))
            .sum::<f64>()
            .sqrt()
    }
    fn distance(&self, o: &Cluster) -> f64 {
        (0..3)
            .map(|d| {
                let g = (o.lo[d] - self.hi[d]).max(self.lo[d] - o.hi[d]).max(0.0);
                g * g
            })
            .sum::<f64>()
            .sqrt()
    }
}

/// A block (rows of cluster `t`, columns of cluster `s`, `t` ≤ `s` in the upper triangle of
/// the symmetric operator). A far or tentative block that is not a pair of leaves is followed
/// in the list by its `descendants`: its partition into smaller blocks, used where the block
/// is not of low rank at that frequency. The blocks without descendants cover every pair once.
#[derive(Clone, Copy, Debug)]
pub struct BlockRef {
    pub rows: (usize, usize),
    pub cols: (usize, usize),
    /// Whether the block is far (low rank) rather than near (dense).
    pub far: bool,
    /// On the diagonal (rows = cols).
    pub diagonal: bool,
    /// A block of two distinct clusters that are not well separated but may still be of low
    /// rank (neighbouring stretches of one smooth member): tried in low rank first, and only
    /// if that fails replaced by its descendants.
    pub tentative: bool,
    /// How many blocks follow as this block's partition (0: a block of two leaves, or near).
    pub descendants: usize,
}

/// The cluster tree and block partition of a node set.
#[derive(Clone, Debug)]
pub struct Partition {
    /// `perm[k]`: the node at permuted position k.
    pub perm: Vec<usize>,
    pub blocks: Vec<BlockRef>,
}

impl Partition {
    /// The partition of the nodes at `points` (m), each of group `group[k]` (its member):
    /// a cluster holds the nodes of one group only, unless it is a union of whole groups'
    /// clusters. (A block whose clusters mix members is a patchwork of kernels — app. A's
    /// corrected form along a member, the point coherence across — on which ACA's partial
    /// pivoting can converge on one piece and miss another.)
    ///
    /// With `neighbours` true, neighbouring clusters of one member are tentative blocks (for
    /// a kernel that is smooth along a member up to zero separation's kink, as the
    /// exponential, which is exactly separable on a straight line); false leaves them to
    /// their partition (a kernel like ESDU 86010's |Δ|^1.5, whose neighbouring blocks are
    /// not of low rank: trying them costs more than it saves).
    pub fn new(points: &[[f64; 3]], group: &[usize], neighbours: bool) -> Self {
        assert_eq!(points.len(), group.len());
        let mut perm: Vec<usize> = (0..points.len()).collect();
        perm.sort_by_key(|k| group[*k]);
        let mut clusters = Vec::new();
        if !points.is_empty() {
            split(points, group, &mut perm, 0, points.len(), &mut clusters);
        }
        let mut blocks = Vec::new();
        if !clusters.is_empty() {
            partition(&clusters, 0, 0, neighbours, &mut blocks);
        }
        Partition { perm, blocks }
    }
}

/// Builds the cluster of `perm[start..end]` and its subtree; returns its index.
fn split(
    points: &[[f64; 3]],
    group: &[usize],
    perm: &mut [usize],
    start: usize,
    end: usize,
    out: &mut Vec<Cluster>,
) -> usize {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for &k in &perm[start..end] {
        for d in 0..3 {
            lo[d] = lo[d].min(points[k][d]);
            hi[d] = hi[d].max(points[k][d]);
        }
    }
    let id = out.len();
    let (first, last) = (group[perm[start]], group[perm[end - 1]]);
    out.push(Cluster {
        start,
        end,
        lo,
        hi,
        children: None,
        group: (first == last).then_some(first),
    });
    if first != last {
        // Several groups (sorted by group): split at the group boundary nearest the middle.
        let half = start + (end - start) / 2;
        let mid = (start + 1..end)
            .filter(|&k| group[perm[k]] != group[perm[k - 1]])
            .min_by_key(|&k| k.abs_diff(half))
            .expect("two groups have a boundary");
        let c1 = split(points, group, perm, start, mid, out);
        let c2 = split(points, group, perm, mid, end, out);
        out[id].children = Some((c1, c2));
    } else if end - start > LEAF {
        let axis = (0..3)
            .max_by(|a, b| (hi[*a] - lo[*a]).total_cmp(&(hi[*b] - lo[*b])))
            .unwrap_or(0);
        perm[start..end].sort_by(|a, b| points[*a][axis].total_cmp(&points[*b][axis]));
        let mid = start + (end - start) / 2;
        let c1 = split(points, group, perm, start, mid, out);
        let c2 = split(points, group, perm, mid, end, out);
        out[id].children = Some((c1, c2));
    }
    id
}

/// The blocks of clusters (t, s), upper triangle only (t's range before s's, or t = s), in
/// pre-order: a far or tentative block is followed by its partition (a far block's children
/// are far again: their diameters are smaller and their distance larger).
fn partition(c: &[Cluster], t: usize, s: usize, neighbours: bool, out: &mut Vec<BlockRef>) {
    let (ct, cs) = (&c[t], &c[s]);
    let block = |far, tentative| BlockRef {
        rows: (ct.start, ct.end),
        cols: (cs.start, cs.end),
        far,
        diagonal: t == s,
        tentative,
        descendants: 0,
    };
    let leaves = ct.children.is_none() && cs.children.is_none();
    let far = t != s && ct.diameter().max(cs.diameter()) <= ct.distance(cs);
    if leaves {
        out.push(block(far, false));
        return;
    }
    // Neighbouring clusters of one member (a smooth line) are tried in low rank first; across
    // members (a junction, where the kernel has its kink) only their partition is used.
    let tentative = !far && neighbours && t != s && ct.group.is_some() && ct.group == cs.group;
    let me = out.len();
    if far || tentative {
        out.push(block(far, tentative));
    }
    match (ct.children, cs.children) {
        (Some((t1, t2)), Some(_)) if t == s => {
            partition(c, t1, t1, neighbours, out);
            partition(c, t1, t2, neighbours, out);
            partition(c, t2, t2, neighbours, out);
        }
        (Some((t1, t2)), Some((s1, s2))) => {
            for a in [t1, t2] {
                for b in [s1, s2] {
                    partition(c, a, b, neighbours, out);
                }
            }
        }
        (Some((t1, t2)), None) => {
            partition(c, t1, s, neighbours, out);
            partition(c, t2, s, neighbours, out);
        }
        (None, Some((s1, s2))) => {
            partition(c, t, s1, neighbours, out);
            partition(c, t, s2, neighbours, out);
        }
        (None, None) => unreachable!("leaf pairs are handled above"),
    }
    if far || tentative {
        out[me].descendants = out.len() - me - 1;
    }
}

/// A rank-k approximation u_1 v_1ᵀ + … of an m × n block: `u` holds k columns of m values,
/// `v` k columns of n values.
#[derive(Clone, Debug, Default)]
pub struct LowRank {
    pub m: usize,
    pub n: usize,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
}

impl LowRank {
    pub fn rank(&self) -> usize {
        if self.m == 0 {
            0
        } else {
            self.u.len() / self.m
        }
    }
}

/// ACA with partial pivoting of the m × n block `entry(i, j)` to relative Frobenius accuracy
/// `tol`; `None` when the rank reaches `max_rank` (the block is better dense).
pub fn aca(
    m: usize,
    n: usize,
    mut entry: impl FnMut(usize, usize) -> f64,
    tol: f64,
    max_rank: usize,
) -> Option<LowRank> {
    aca_by_lines(
        m,
        n,
        |line, k, out| match line {
            Line::Row => out
                .iter_mut()
                .enumerate()
                .for_each(|(j, o)| *o = entry(k, j)),
            Line::Column => out
                .iter_mut()
                .enumerate()
                .for_each(|(i, o)| *o = entry(i, k)),
        },
        tol,
        0.0,
        max_rank,
    )
}

/// A row or a column of a block.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Line {
    Row,
    Column,
}

/// [`aca`] with the block given by whole lines: `line(Row, i, out)` writes row i (n values),
/// `line(Column, j, out)` column j (m values), so that a row of several stacked kernels can
/// share the work of its entries. The tolerance `tol` is relative to the larger of the
/// approximation's Frobenius norm and `floor` √(mn) (0: purely relative; a bound on the
/// entries' size makes a block of small entries stop at the absolute accuracy of a block of
/// large ones).
pub fn aca_by_lines(
    m: usize,
    n: usize,
    mut line: impl FnMut(Line, usize, &mut [f64]),
    tol: f64,
    floor: f64,
    max_rank: usize,
) -> Option<LowRank> {
    // The tolerance is relative to max(‖S_k‖_F, floor √(mn)).
    let floor2 = floor * floor * (m * n) as f64;
    let mut out = LowRank {
        m,
        n,
        u: Vec::new(),
        v: Vec::new(),
    };
    if m == 0 || n == 0 {
        return Some(out);
    }
    let mut used_row = vec![false; m];
    let mut used_col = vec![false; n];
    let mut norm2 = 0.0f64;
    let mut i = 0usize;
    let mut row = vec![0.0; n];
    let mut col = vec![0.0; m];
    let mut tries = 0;
    // The sizes ‖u‖‖v‖ of the last four terms (a ring; `terms` counts them all).
    let mut last = [0.0f64; 4];
    let mut terms = 0usize;
    loop {
        let k = out.rank();
        used_row[i] = true;
        line(Line::Row, i, &mut row);
        for l in 0..k {
            let ui = out.u[l * m + i];
            if ui != 0.0 {
                for (r, v) in row.iter_mut().zip(&out.v[l * n..(l + 1) * n]) {
                    *r -= ui * v;
                }
            }
        }
        let Some(jp) = (0..n)
            .filter(|j| !used_col[*j])
            .max_by(|a, b| row[*a].abs().total_cmp(&row[*b].abs()))
        else {
            return Some(out);
        };
        let piv = row[jp];
        if piv == 0.0 || !piv.is_finite() {
            // A zero residual row before the tolerance is met: the rows the pivots lead to
            // may miss a part of the block that does not couple to the rest (at a high
            // frequency the kernel underflows between far-apart parts), so convergence cannot
            // be told from it. Try a few other rows, then leave the block to the caller (dense).
            tries += 1;
            match (0..m).find(|r| !used_row[*r]) {
                Some(r) if tries < 4 => {
                    i = r;
                    continue;
                }
                None => return Some(out),
                Some(_) => return None,
            }
        }
        tries = 0;
        if k >= max_rank {
            return None;
        }
        used_col[jp] = true;
        line(Line::Column, jp, &mut col);
        for l in 0..k {
            let vj = out.v[l * n + jp];
            if vj != 0.0 {
                for (c, u) in col.iter_mut().zip(&out.u[l * m..(l + 1) * m]) {
                    *c -= vj * u;
                }
            }
        }
        let inv = 1.0 / piv;
        row.iter_mut().for_each(|x| *x *= inv);
        // ‖S_k‖² = ‖S_(k−1)‖² + 2 Σ_l (uᵀu_l)(vᵀv_l) + ‖u‖²‖v‖².
        let (nu2, nv2) = (
            col.iter().map(|x| x * x).sum::<f64>(),
            row.iter().map(|x| x * x).sum::<f64>(),
        );
        let mut cross = 0.0;
        for l in 0..k {
            let uu: f64 = col
                .iter()
                .zip(&out.u[l * m..(l + 1) * m])
                .map(|(a, b)| a * b)
                .sum();
            let vv: f64 = row
                .iter()
                .zip(&out.v[l * n..(l + 1) * n])
                .map(|(a, b)| a * b)
                .sum();
            cross += uu * vv;
        }
        norm2 += 2.0 * cross + nu2 * nv2;
        out.u.extend_from_slice(&col);
        out.v.extend_from_slice(&row);
        let scale2 = norm2.max(floor2);
        if nu2 * nv2 <= tol * tol * scale2 {
            return Some(out);
        }
        // Give up early where the terms' decay so far says the tolerance needs more than
        // `max_rank` terms (a block that is not of low rank costs a few lines, not max_rank):
        // the rate over the last three terms, extrapolated.
        let size = (nu2 * nv2).sqrt();
        last[terms % 4] = size;
        terms += 1;
        if terms >= 5 {
            let rate = (size / last[terms % 4]).powf(1.0 / 3.0);
            let need = (tol * scale2.sqrt() / size).ln();
            let more = if rate < 1.0 {
                need / rate.ln()
            } else {
                f64::INFINITY
            };
            if (terms as f64 + more) > 1.25 * max_rank as f64 + 2.0 {
                return None;
            }
        }
        match (0..m)
            .filter(|r| !used_row[*r])
            .max_by(|a, b| col[*a].abs().total_cmp(&col[*b].abs()))
        {
            Some(r) => i = r,
            None => return Some(out),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chain(n: usize, sag: f64) -> Vec<[f64; 3]> {
        (0..n)
            .map(|k| {
                let y = k as f64 * 10.0;
                let s = y / (10.0 * n as f64) - 0.5;
                [0.0, y, sag * s * s]
            })
            .collect()
    }

    #[test]
    fn the_partition_covers_every_pair_once() {
        for (n, sag) in [(1, 0.0), (17, 0.0), (100, 40.0), (333, 100.0)] {
            let pts = chain(n, sag);
            let group: Vec<usize> = (0..n).map(|k| usize::from(k >= n / 3)).collect();
            for neighbours in [true, false] {
                let p = Partition::new(&pts, &group, neighbours);
                let mut seen = vec![0u8; n * n];
                // The blocks without descendants cover every pair once, and each block with
                // descendants is the union of those of its descendants that have none.
                for (k, b) in p.blocks.iter().enumerate() {
                    if b.descendants > 0 {
                        let area: usize = p.blocks[k + 1..=k + b.descendants]
                            .iter()
                            .filter(|d| d.descendants == 0)
                            .map(|d| (d.rows.1 - d.rows.0) * (d.cols.1 - d.cols.0))
                            .sum();
                        assert_eq!(area, (b.rows.1 - b.rows.0) * (b.cols.1 - b.cols.0));
                        for d in &p.blocks[k + 1..=k + b.descendants] {
                            assert!(d.rows.0 >= b.rows.0 && d.rows.1 <= b.rows.1);
                            assert!(d.cols.0 >= b.cols.0 && d.cols.1 <= b.cols.1);
                            assert!(!b.far || d.far, "a far block's partition is far");
                        }
                    }
                    assert!(neighbours || !b.tentative);
                }
                for b in p.blocks.iter().filter(|b| b.descendants == 0) {
                    for i in b.rows.0..b.rows.1 {
                        for j in b.cols.0..b.cols.1 {
                            let (a, c) = (p.perm[i], p.perm[j]);
                            seen[a * n + c] += 1;
                            if !b.diagonal {
                                seen[c * n + a] += 1;
                            }
                        }
                    }
                }
                assert!(seen.iter().all(|s| *s == 1), "n = {n}");
                let mut sorted = p.perm.clone();
                sorted.sort();
                assert_eq!(sorted, (0..n).collect::<Vec<_>>());
            }
        }
    }

    #[test]
    fn aca_reproduces_an_exponential_kernel_of_separated_clusters() {
        // e^(−a |x − y|) with 2-D separations (a cambered chain), clusters 200 m apart.
        let pts = chain(120, 60.0);
        for a in [1e-4, 1e-2, 0.05] {
            let k = |i: usize, j: usize| {
                let (p, q) = (pts[i], pts[60 + j]);
                let d = ((p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
                (-a * d).exp()
            };
            let lr = aca(40, 60, |i, j| k(i, j), 1e-12, 30).expect("low rank");
            let mut err = 0.0f64;
            let mut norm = 0.0f64;
            for i in 0..40 {
                for j in 0..60 {
                    let mut x = 0.0;
                    for l in 0..lr.rank() {
                        x += lr.u[l * 40 + i] * lr.v[l * 60 + j];
                    }
                    err += (x - k(i, j)).powi(2);
                    norm += k(i, j).powi(2);
                }
            }
            assert!(
                err.sqrt() <= 1e-10 * norm.sqrt(),
                "a = {a}: rank {}",
                lr.rank()
            );
        }
    }

    #[test]
    fn aca_gives_up_on_a_full_rank_block() {
        let lr = aca(20, 20, |i, j| if i == j { 1.0 } else { 0.0 }, 1e-12, 10);
        assert!(lr.is_none());
    }
}
