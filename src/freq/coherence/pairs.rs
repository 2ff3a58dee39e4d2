//! The dense node pairs of the modal load spectra (those outside the O(N) blocks of
//! [`super::semiseparable`]): their geometry, the two-point coherences of Eq. 43-47 (ESDU 86010 or
//! exponential), and two exact shortcuts of the fast path: one coherence per distinct pair
//! geometry ([`coherence_classes`]) and pairs whose coherence is provably negligible at a
//! frequency left out ([`dead_omega`]).

use crate::structure::lumping::LoadNode;
use crate::wind::CoherenceModel;
use std::f64::consts::PI;

/// Geometry of a pair of load nodes for the dense path.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pair {
    pub(crate) a: usize,
    pub(crate) b: usize,
    pub(crate) same_member: bool,
    /// Separation length used for c_Eq (Eq. A6), m.
    pub(crate) ds: f64,
    /// Gap between the two nodes' loaded (tributary) intervals along one member, m (app. A's
    /// double integral); `ds` for pairs on different members.
    pub(crate) gap: f64,
    pub(crate) sep: crate::wind::Separation,
    /// Mean speed at the mean height and ESDU length scales there.
    pub(crate) u_mid: f64,
    pub(crate) sum_speed: f64,
    pub(crate) esdu_u: EsduPair,
    pub(crate) esdu_w: EsduPair,
    /// Above this circular frequency (rad/s) the pair's u, w and u-w coherences, with the
    /// lumping correction, are provably below e^(−[`DEAD_LN`]) and are left at zero.
    pub(crate) omega_dead: f64,
    /// Index of the pair's coherence class (`LoadState::coh_classes`; unused on the diagonal).
    pub(crate) coh: u32,
}

/// −ln of the coherence below which a dense pair is dropped: e^(−60) ≈ 1e-26, far below the
/// round-off of the diagonal terms (which are 1).
pub(crate) const DEAD_LN: f64 = 60.0;

/// The frequency above which a pair's coherence is provably negligible (see `Pair::omega_dead`).
///
/// Every coherence here is e^(−decay·distance) averaged over the two loaded lengths (app. A;
/// e^(ln χ) for pairs on different members), and every distance between the two intervals is at
/// least the gap g between their loaded intervals (`Pair::gap`; Δs for pairs on different members). The decay is
/// −ln χ/Δs with −ln χ ≥ k (base + w²)^p for ESDU 86010 (c ≥ 1 in Eq. 45) and = ωD/(πΣU) for the
/// exponential model (Eq. 43-44), both increasing in ω; so the pair is negligible once
/// −ln χ · g/Δs > DEAD_LN for u and for w (the u-w term takes their mean, Eq. 47).
pub(crate) fn dead_omega(p: &Pair, coherence: &CoherenceModel, gap_ratio: f64) -> f64 {
    if gap_ratio <= 0.0 || !gap_ratio.is_finite() {
        return f64::INFINITY;
    }
    match coherence {
        CoherenceModel::Exponential { cu, cw } => {
            exp_dead_omega(&p.sep, p.sum_speed, *cu, *cw, gap_ratio)
        }
        CoherenceModel::Esdu86010 => {
            let d2 = p.sep.dy * p.sep.dy + p.sep.dz * p.sep.dz;
            esdu_dead_omega(&p.esdu_u, &p.esdu_w, d2, p.u_mid, gap_ratio)
        }
    }
}

/// [`dead_omega`] of ESDU 86010 (Eq. 45) for a pair of constants `eu`, `ew` (u, w), squared
/// separation `d2` (m²), mean speed `u_mid` at the pair's mean height (m/s) and gap ratio g/Δs.
pub(crate) fn esdu_dead_omega(
    eu: &EsduPair,
    ew: &EsduPair,
    d2: f64,
    u_mid: f64,
    gap_ratio: f64,
) -> f64 {
    if gap_ratio <= 0.0 || !gap_ratio.is_finite() || d2 <= 0.0 || eu.c0 == 0.0 || ew.c0 == 0.0 {
        return f64::INFINITY;
    }
    let need = DEAD_LN / gap_ratio;
    // k (base + w²)^p ≥ need  ⇔  w² ≥ (need/k)^(1/p) − base, with w² = ω²Δ²/Ū_m².
    let w2 = |e: &EsduPair, k: f64, pw: f64| ((need / k).powf(1.0 / pw) - e.base).max(0.0);
    let w2_dead = w2(eu, 1.15, 0.75).max(w2(ew, 0.65, 0.65));
    (w2_dead / d2).sqrt() * u_mid
}

/// [`dead_omega`] of the exponential model (Eq. 43-44) for a pair `sep` apart whose mean
/// speeds sum to `sum_speed` (m/s), with decay coefficients `cu`, `cw` and the gap ratio g/Δs.
pub(crate) fn exp_dead_omega(
    sep: &crate::wind::Separation,
    sum_speed: f64,
    cu: [f64; 3],
    cw: [f64; 3],
    gap_ratio: f64,
) -> f64 {
    if gap_ratio <= 0.0 || !gap_ratio.is_finite() {
        return f64::INFINITY;
    }
    let d = |c: [f64; 3]| {
        ((c[0] * sep.dx).powi(2) + (c[1] * sep.dy).powi(2) + (c[2] * sep.dz).powi(2)).sqrt()
    };
    let dmin = d(cu).min(d(cw));
    if dmin > 0.0 {
        DEAD_LN / gap_ratio * PI * sum_speed / dmin
    } else {
        f64::INFINITY
    }
}

#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct EsduPair {
    pub(crate) base: f64,
    pub(crate) b: f64,
    pub(crate) c0: f64,
}

impl EsduPair {
    pub(crate) fn new(yl: f64, zl: f64, s: &crate::wind::Separation) -> Self {
        let d2 = s.dy * s.dy + s.dz * s.dz;
        if d2 <= 0.0 {
            return EsduPair::default();
        }
        let r = d2 / (2.0 * ((yl * s.dy).powi(2) + (zl * s.dz).powi(2)).sqrt());
        EsduPair {
            base: (0.747 * r).powi(2),
            b: 0.175 * r.powf(0.2),
            c0: 1.6 * r.powf(0.13),
        }
    }

    /// c₀ (base + w²)^(−b) of Eq. 45 for ω²Δ²/Ū_m² = `w2`, before the "or c = 1, whichever is
    /// greater" (where it passes 1 the kernel has a kink along the separation).
    pub(crate) fn c_free(&self, w2: f64) -> f64 {
        self.c0 / (self.base + w2).powf(self.b)
    }

    /// ln χ of Eq. 45 for ω²Δ²/Ū_m² = `w2`; (k, p) = (1.15, 0.75) for u, (0.65, 0.65) for w.
    pub(crate) fn ln_chi(&self, w2: f64, k: f64, p: f64) -> f64 {
        if self.c0 == 0.0 {
            return 0.0;
        }
        let c = self.c_free(w2).max(1.0);
        -k * (self.base + c * c * w2).powf(p)
    }
}

/// Groups the dense off-diagonal pairs by the inputs of their coherence (member, separation
/// components, loaded lengths, mean speeds, ESDU 86010 constants; equal to about 12
/// significant digits), sets each pair's `coh` and returns one representative per class with the class's
/// largest `omega_dead`; classes and pairs come back sorted by descending `omega_dead`.
/// With `merge` false every off-diagonal pair is a class of its own (the plain dense path).
pub(crate) fn coherence_classes(
    pairs: &mut [Pair],
    nodes: &[LoadNode],
    merge: bool,
) -> Vec<(Pair, f64)> {
    // |x| rounded to 40 bits of mantissa (about 12 significant digits), from its bit pattern:
    // no logarithm per value.
    let q = |x: f64| -> i64 {
        if x == 0.0 || !x.is_finite() {
            return 0;
        }
        ((x.abs().to_bits() + (1 << 11)) >> 12) as i64
    };
    let key = |p: &Pair| {
        let (la, lb) = (nodes[p.a].l, nodes[p.b].l);
        [
            p.same_member as i64,
            q(p.ds),
            q(la.min(lb)),
            q(la.max(lb)),
            q(p.gap),
            q(p.sep.dx.abs()),
            q(p.sep.dy.abs()),
            q(p.sep.dz.abs()),
            q(p.u_mid),
            q(p.sum_speed),
            q(p.esdu_u.base),
            q(p.esdu_u.b),
            q(p.esdu_u.c0),
            q(p.esdu_w.base),
            q(p.esdu_w.b),
            q(p.esdu_w.c0),
        ]
    };
    // Classes by sorting the keys (a stable sort: each class's representative is its first
    // pair), numbered in order of first appearance.
    let off: Vec<usize> = (0..pairs.len())
        .filter(|&i| pairs[i].a != pairs[i].b)
        .collect();
    let mut classes: Vec<(Pair, f64)> = Vec::new();
    if merge {
        let keys: Vec<[i64; 16]> = off.iter().map(|&i| key(&pairs[i])).collect();
        let mut order: Vec<usize> = (0..off.len()).collect();
        order.sort_by(|a, b| keys[*a].cmp(&keys[*b]));
        let mut class_of = vec![0usize; off.len()];
        let mut run_start = 0;
        for r in 0..order.len() {
            if r > 0 && keys[order[r]] != keys[order[r - 1]] {
                run_start = r;
            }
            class_of[order[r]] = order[run_start];
        }
        // Number the classes by their first pair's position.
        let mut number = vec![u32::MAX; off.len()];
        for k in 0..off.len() {
            let f = class_of[k];
            if number[f] == u32::MAX {
                number[f] = classes.len() as u32;
                classes.push((pairs[off[f]], 0.0));
            }
            let c = number[f];
            let p = &mut pairs[off[k]];
            p.coh = c;
            let dead = &mut classes[c as usize].1;
            *dead = dead.max(p.omega_dead);
        }
    } else {
        for &i in &off {
            let p = &mut pairs[i];
            p.coh = classes.len() as u32;
            classes.push((*p, p.omega_dead));
        }
    }
    // Classes and pairs in descending `omega_dead`, so that at each frequency the live ones are
    // a prefix (`live_prefix`) and the dead ones are not even visited.
    let mut order: Vec<usize> = (0..classes.len()).collect();
    order.sort_by(|a, b| classes[*b].1.total_cmp(&classes[*a].1));
    let mut new_index = vec![0u32; classes.len()];
    for (new, old) in order.iter().enumerate() {
        new_index[*old] = new as u32;
    }
    let classes: Vec<(Pair, f64)> = order.iter().map(|c| classes[*c]).collect();
    for p in pairs.iter_mut().filter(|p| p.a != p.b) {
        p.coh = new_index[p.coh as usize];
    }
    pairs.sort_by(|a, b| b.omega_dead.total_cmp(&a.omega_dead));
    classes
}

/// The number of leading entries whose `omega_dead` (by `dead`) is at least `omega`: the live
/// part of a list sorted by [`coherence_classes`].
pub(crate) fn live_prefix<T>(items: &[T], omega: f64, dead: impl Fn(&T) -> f64) -> usize {
    items.partition_point(|x| dead(x) >= omega)
}

impl Pair {
    /// ln of the root coherences (u, w) of the pair at ω (Eq. 43-45).
    pub(crate) fn ln_coherence(&self, coherence: &CoherenceModel, omega: f64) -> (f64, f64) {
        match *coherence {
            CoherenceModel::Exponential { cu, cw } => {
                let d = |c: [f64; 3]| {
                    ((c[0] * self.sep.dx).powi(2)
                        + (c[1] * self.sep.dy).powi(2)
                        + (c[2] * self.sep.dz).powi(2))
                    .sqrt()
                };
                let f = -omega / (PI * self.sum_speed);
                (f * d(cu), f * d(cw))
            }
            CoherenceModel::Esdu86010 => {
                let w2 = omega * omega / (self.u_mid * self.u_mid)
                    * (self.sep.dy * self.sep.dy + self.sep.dz * self.sep.dz);
                (
                    self.esdu_u.ln_chi(w2, 1.15, 0.75),
                    self.esdu_w.ln_chi(w2, 0.65, 0.65),
                )
            }
        }
    }
}

/// Every pair (a ≤ b, the diagonal included) of load nodes that is not inside one member of
/// the semiseparable representation (`in_line[member]`), with its geometry: separation, the gap
/// between the two loaded (tributary) intervals along one member, the mean speed and ESDU
/// 86010 constants at the pair's mean height, and with `fast` the frequency above which it is
/// negligible ([`dead_omega`]). O(N²): the dense representation and the tabulated entries of
/// the hierarchical one (ESDU 86010) use it.
#[allow(clippy::too_many_arguments)]
pub(crate) fn enumerate(
    model: &crate::structure::Model,
    site: &crate::wind::Site,
    speed: f64,
    nodes: &[LoadNode],
    heights: &[f64],
    speed_a: &[f64],
    in_line: &[bool],
    fast: bool,
) -> Vec<Pair> {
    use crate::structure::lumping::tributary_gap;
    let frame = &model.frame;
    let nl = nodes.len();
    let mut pairs = Vec::new();
    // The turbulence at each distinct mean height of a pair (a deck repeats them).
    let mut at_height: std::collections::HashMap<u64, crate::wind::PointTurbulence> =
        std::collections::HashMap::new();
    for a in 0..nl {
        for b in a..nl {
            let same = nodes[a].member == nodes[b].member;
            if same && in_line[nodes[a].member] {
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
            if fast {
                let dead = dead_omega(&pair, &site.coherence, gap_ratio);
                // (A NaN bound would sort first and hide every pair: keep such a pair.)
                pair.omega_dead = if dead >= 0.0 { dead } else { f64::INFINITY };
            }
            pairs.push(pair);
        }
    }
    pairs
}
