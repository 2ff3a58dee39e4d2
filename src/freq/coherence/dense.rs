//! The dense representation of the coherence operator: the three N × N matrices C_uu, C_ww
//! and K (K_ab = r_u,a C_uw,ab r_w,b) filled pair by pair and applied by matrix products
//! (O(N²) per frequency). With `fast`, one coherence per distinct pair geometry
//! ([`super::pairs::coherence_classes`]) and the pairs provably below e^(−60) left out; without,
//! every pair computed on its own: the oracle every other representation is tested against.

use super::kernel::{ExpClasses, PairKernel};
use super::pairs::{coherence_classes, live_prefix, Pair};
use crate::freq::strided::{gemm, View, ViewMut};
use crate::structure::lumping::LoadNode;
use crate::wind::CoherenceModel;
use nalgebra::DMatrix;

/// The dense pairs, their coherence classes, and the classes' exponential coherences in batch
/// form (fast path, exponential model).
pub(crate) struct Dense {
    pub(crate) pairs: Vec<Pair>,
    /// Distinct coherence inputs among the pairs (a uniform member repeats each separation many
    /// times): one representative pair each, and the largest `omega_dead` of the pairs that
    /// use it. `Pair::coh` indexes this.
    pub(crate) classes: Vec<(Pair, f64)>,
    exp: Option<ExpClasses>,
}

/// Per-thread scratch of the dense representation.
pub(crate) struct DenseScratch {
    cuu: DMatrix<f64>,
    cww: DMatrix<f64>,
    kuw: DMatrix<f64>,
    /// T = K X_w (N × 2M, row-major) and the M × M products P, Q of [`Dense::correct`].
    t: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
    vals: Vec<[f64; 3]>,
}

impl Dense {
    pub(crate) fn new(
        mut pairs: Vec<Pair>,
        nodes: &[LoadNode],
        kernel: &PairKernel,
        fast: bool,
    ) -> Self {
        let classes = coherence_classes(&mut pairs, nodes, fast);
        let exp = match (fast, kernel.coherence) {
            (true, CoherenceModel::Exponential { cu, cw }) => {
                Some(ExpClasses::new(&classes, &kernel.l, cu, cw, kernel.lumping))
            }
            _ => None,
        };
        Dense {
            pairs,
            classes,
            exp,
        }
    }

    pub(crate) fn scratch(&self, nl: usize, m: usize) -> DenseScratch {
        DenseScratch {
            cuu: DMatrix::zeros(nl, nl),
            cww: DMatrix::zeros(nl, nl),
            kuw: DMatrix::zeros(nl, nl),
            t: vec![0.0; 2 * m * nl],
            p: vec![0.0; m * m],
            q: vec![0.0; m * m],
            vals: Vec::with_capacity(self.classes.len()),
        }
    }

    /// Y = C X on the stacked loads (rows of [U | W], 2M values each, `m` the padded mode
    /// count), except the cross term −Kᵀ X_u of the w half, which [`Dense::correct`] adds
    /// after the projection: Y_u = C_uu X_u − K X_w and Y_w = C_ww X_w (three products of
    /// N² × 2M instead of four). Overwrites Y.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn apply(
        &self,
        kernel: &PairKernel,
        omega: f64,
        x: &[f64],
        ru: &[f64],
        rw: &[f64],
        y: &mut [f64],
        nl: usize,
        m: usize,
        s: &mut DenseScratch,
    ) {
        let w4 = 4 * m;
        for c in [&mut s.cuu, &mut s.cww, &mut s.kuw] {
            c.as_mut_slice().fill(0.0);
        }
        // The coherences (the costly part: powers and exponentials) once per distinct pair
        // geometry; the diagonal terms per node. Classes and pairs are sorted so that the
        // live ones (coherence not provably below e^(−60)) come first; the rest stay zero.
        let live_classes = live_prefix(&self.classes, omega, |c| c.1);
        let live_pairs = live_prefix(&self.pairs, omega, |p| p.omega_dead);
        let mut vals = std::mem::take(&mut s.vals);
        vals.clear();
        match &self.exp {
            Some(e) => e.eval(omega, live_classes, &mut vals),
            None => vals.extend(
                self.classes[..live_classes]
                    .iter()
                    .map(|(rep, _)| kernel.pair(rep, omega)),
            ),
        }
        for p in &self.pairs[..live_pairs] {
            let [vu, vw, vuw] = if p.a == p.b {
                kernel.pair(p, omega)
            } else {
                vals[p.coh as usize]
            };
            for (mat, v) in [(&mut s.cuu, vu), (&mut s.cww, vw)] {
                mat[(p.a, p.b)] = v;
                mat[(p.b, p.a)] = v;
            }
            s.kuw[(p.a, p.b)] = ru[p.a] * vuw * rw[p.b];
            s.kuw[(p.b, p.a)] = ru[p.b] * vuw * rw[p.a];
        }
        s.vals = vals;
        let sq = (nl, nl);
        let k_mat = View::new(s.kuw.as_slice(), sq, (1, nl));
        let xu = View::new(x, (nl, 2 * m), (w4, 1));
        let xw = View::new(&x[2 * m..], (nl, 2 * m), (w4, 1));
        // Y_u = C_uu X_u − T with T = K X_w, and Y_w = C_ww X_w: the cross term of Y_w,
        // −Kᵀ X_u, adds the transpose of T's contribution to S_Q (see `correct`).
        gemm(
            1.0,
            k_mat,
            xw,
            0.0,
            ViewMut::new(&mut s.t, (nl, 2 * m), (2 * m, 1)),
        );
        for (off, c, own) in [(0, &s.cuu, xu), (2 * m, &s.cww, xw)] {
            let c = View::new(c.as_slice(), sq, (1, nl));
            gemm(
                1.0,
                c,
                own,
                0.0,
                ViewMut::new(&mut y[off..], (nl, 2 * m), (w4, 1)),
            );
        }
        for a in 0..nl {
            let (ya, ta) = (
                &mut y[a * w4..a * w4 + 2 * m],
                &s.t[a * 2 * m..(a + 1) * 2 * m],
            );
            for (yv, tv) in ya.iter_mut().zip(ta) {
                *yv -= tv;
            }
        }
    }

    /// The contribution of −Kᵀ X_u to Y_w, which [`Dense::apply`] leaves out of Y: it is the
    /// transpose of the contribution of −T = −K X_w to Y_u. In the real parts of
    /// [`crate::freq::project::hermitian_products`] (`re` column-major M × M upper triangle,
    /// `a` = Xiᵀ Yr), with X_u = [U_r | U_i] and T = [T_r | T_i]: Re S_Q gains −Pᵀ with
    /// P = U_rᵀ T_r + U_iᵀ T_i, and A gains −Qᵀ with Q = U_rᵀ T_i.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn correct(
        &self,
        x: &[f64],
        nl: usize,
        m: usize,
        mr: usize,
        re: &mut DMatrix<f64>,
        a: &mut DMatrix<f64>,
        s: &mut DenseScratch,
    ) {
        let w4 = 4 * m;
        let w2 = 2 * m;
        let ur = View::new(x, (m, nl), (1, w4));
        let ui = View::new(&x[m..], (m, nl), (1, w4));
        let tr = View::new(&s.t, (nl, m), (w2, 1));
        let ti = View::new(&s.t[m..], (nl, m), (w2, 1));
        let mm = (m, m);
        gemm(1.0, ur, tr, 0.0, ViewMut::new(&mut s.p, mm, (m, 1)));
        gemm(1.0, ui, ti, 1.0, ViewMut::new(&mut s.p, mm, (m, 1)));
        gemm(1.0, ur, ti, 0.0, ViewMut::new(&mut s.q, mm, (m, 1)));
        // p, q row-major (i, j) at i·m + j; re, a column-major.
        for j in 0..mr {
            for i in 0..mr {
                if i <= j {
                    re[(i, j)] -= s.p[j * m + i];
                }
                a[(i, j)] -= s.q[j * m + i];
            }
        }
    }
}
