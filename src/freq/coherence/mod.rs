//! The coherence operator of the buffeting loads (thesis Eq. 42-48, appendix A).
//!
//! The modal load spectrum is S_Q = Xᵀ C X̄ ([`crate::freq::loads`]), where X stacks every load
//! node's u and w loads (its rows of the load coefficients times the root spectra, projected
//! on the mode shapes) and C is the real symmetric 2N × 2N operator
//! [[C_uu, −K], [−Kᵀ, C_ww]]: C_uu and C_ww the two-point coherences of u and w with the
//! load-lumping correction of app. A, K_ab = r_u,a C_uw,ab r_w,b the u-w cross term (Eq. 42 and
//! 47, r the ratios √|S_uw|/√S_uu and √|S_uw|/√S_ww at each node). This module applies C to X
//! in one of three representations, each applied to the same load blocks:
//!
//! - [`semiseparable`]: the pairs inside one straight, level member with exponential
//!   coherence, by an exact O(N) recursion;
//! - [`dense`]: every other pair, as three N × N matrices (O(N²) per frequency; the oracle);
//! - [`hierarchical`]: the same pairs in a cluster tree with low-rank far blocks by adaptive
//!   cross approximation (O(N log N) per frequency), for meshes of many nodes.
//!
//! Where the entries come from is [`kernel`] (the coherences of one pair, Eq. 43-47 with
//! app. A) and [`pairs`] (the pair geometry and the e^(−60) bound above which a pair is
//! negligible).

pub mod cluster;
pub(crate) mod dense;
pub(crate) mod hierarchical;
pub(crate) mod kernel;
pub(crate) mod pairs;
pub mod semiseparable;

use dense::{Dense, DenseScratch};
use hierarchical::{HierScratch, Hierarchical};
use kernel::PairKernel;
use pairs::Pair;
use semiseparable::{lumped_uw_apply_line, uw_scratch_len, LineGeometry};
use std::f64::consts::PI;

/// The representation that carries the node pairs outside the semiseparable members.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Representation {
    /// No such pairs: every member is on the O(N) recursion.
    None,
    /// Three dense N × N matrices.
    Dense,
    /// The cluster tree with low-rank far blocks.
    Hierarchical,
}

/// One member on the semiseparable representation: its load nodes `start..end` (sorted along
/// the member) and their line geometry.
pub(crate) struct LineMember {
    pub(crate) start: usize,
    pub(crate) end: usize,
    pub(crate) geometry: LineGeometry,
}

/// The pairs outside the semiseparable members.
pub(crate) enum PairPart {
    None,
    Dense(Dense),
    Hierarchical(Box<Hierarchical>),
}

/// The coherence operator C of one load state (see the module documentation).
pub struct CoherenceOperator {
    pub(crate) kernel: PairKernel,
    pub(crate) lines: Vec<LineMember>,
    pub(crate) pairs: PairPart,
}

/// Per-thread scratch of [`CoherenceOperator::apply`].
pub struct Scratch {
    dense: Option<DenseScratch>,
    hier: HierScratch,
    line: Vec<f64>,
}

impl Scratch {
    /// Node pairs whose coherences the hierarchical representation evaluated through this
    /// scratch so far (each pair's u, w and u-w coherences counted once; 0 on the other
    /// representations): the work of [`CoherenceOperator::apply`], deterministic, for measuring
    /// its growth with the mesh.
    pub fn pairs_evaluated(&self) -> u64 {
        self.hier.pairs_evaluated
    }
}

impl CoherenceOperator {
    /// The representation of the pairs outside the semiseparable members.
    pub fn representation(&self) -> Representation {
        match self.pairs {
            PairPart::None => Representation::None,
            PairPart::Dense(_) => Representation::Dense,
            PairPart::Hierarchical(_) => Representation::Hierarchical,
        }
    }

    /// The dense pairs (empty unless the representation is dense).
    pub(crate) fn dense_pairs(&self) -> &[Pair] {
        match &self.pairs {
            PairPart::Dense(d) => &d.pairs,
            _ => &[],
        }
    }

    /// The dense representation's distinct pair geometries (0 otherwise).
    pub(crate) fn dense_classes(&self) -> usize {
        match &self.pairs {
            PairPart::Dense(d) => d.classes.len(),
            _ => 0,
        }
    }

    /// Scratch for `nl` load nodes and `m` (padded) modes.
    pub fn scratch(&self, nl: usize, m: usize) -> Scratch {
        let longest = self
            .lines
            .iter()
            .map(|l| l.end - l.start)
            .max()
            .unwrap_or(0);
        Scratch {
            dense: match &self.pairs {
                PairPart::Dense(d) => Some(d.scratch(nl, m)),
                _ => None,
            },
            hier: HierScratch::default(),
            line: vec![0.0; uw_scratch_len(longest.max(1), 2 * m)],
        }
    }

    /// Y = C X at `omega` (rad/s) for the loads `x` (node-major rows [Re U | Im U | Re W |
    /// Im W] over the `m` padded modes) with the u-w ratios `ru`, `rw` per node; overwrites Y.
    /// With the dense representation the term −Kᵀ X_u of the w half is left to
    /// [`CoherenceOperator::correct`] (one product less).
    #[allow(clippy::too_many_arguments)]
    pub fn apply(
        &self,
        omega: f64,
        x: &[f64],
        ru: &[f64],
        rw: &[f64],
        y: &mut [f64],
        m: usize,
        s: &mut Scratch,
    ) {
        let nl = ru.len();
        let mut first = true;
        match &self.pairs {
            PairPart::None => {}
            PairPart::Dense(d) => {
                let ds = s.dense.as_mut().expect("dense scratch");
                d.apply(&self.kernel, omega, x, ru, rw, y, nl, m, ds);
                first = false;
            }
            PairPart::Hierarchical(h) => {
                h.apply(omega, x, ru, rw, y, 2 * m, &mut s.hier);
                first = false;
            }
        }
        if first {
            // Nothing written yet: every node is on a line; a node of no member stays zero.
            y[..nl * 4 * m].fill(0.0);
        }
        for line in &self.lines {
            self.apply_line(line, omega, x, ru, rw, y, m, &mut s.line, !first);
            first = false;
        }
    }

    /// The dense representation's deferred term (see [`Dense::correct`]) on the real parts
    /// `re`, `a` of S_Q; nothing for the other representations.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn correct(
        &self,
        x: &[f64],
        nl: usize,
        m: usize,
        mr: usize,
        re: &mut nalgebra::DMatrix<f64>,
        a: &mut nalgebra::DMatrix<f64>,
        s: &mut Scratch,
    ) {
        if let (PairPart::Dense(d), Some(ds)) = (&self.pairs, s.dense.as_mut()) {
            d.correct(x, nl, m, mr, re, a, ds);
        }
    }

    /// The O(N) product for one straight, level member with exponential coherence: the kernel
    /// e^(−a|Δs|) J_AB off the diagonal and J_ii on it. `accumulate` false overwrites Y.
    #[allow(clippy::too_many_arguments)]
    fn apply_line(
        &self,
        line: &LineMember,
        omega: f64,
        x: &[f64],
        ru: &[f64],
        rw: &[f64],
        y: &mut [f64],
        m: usize,
        scratch: &mut [f64],
        accumulate: bool,
    ) {
        let crate::wind::CoherenceModel::Exponential { cu, cw } = self.kernel.coherence else {
            return;
        };
        let w4 = 4 * m;
        let u = self.kernel.speed[line.start];
        let f = omega / (2.0 * PI * u);
        let (au, aw) = (f * cu[1], f * cw[1]);
        // A level member has one height, so r_u r_w (the u-w coherence magnitude) is constant.
        let rr = ru[line.start] * rw[line.start];
        let base = line.start * w4;
        let n = line.end - line.start;
        lumped_uw_apply_line(
            &line.geometry,
            [au, aw, 0.5 * (au + aw)], // Eq. 47 for the u-w decay
            rr,
            &x[base..],
            &mut y[base..],
            (2 * m, w4),
            if accumulate { 1.0 } else { 0.0 },
            &mut scratch[..uw_scratch_len(n, 2 * m)],
        );
    }
}
