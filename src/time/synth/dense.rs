//! The dense factor of the 2N × 2N bin covariance (Eq. 42, 48 with Eq. 47; any coherence model
//! and member layout), by Cholesky; where the matrix is not positive definite (the joint u-w
//! matrix can be indefinite at low frequency, SPEC-NOTES §4) its negative eigenvalues are
//! clipped to zero and the relative change (Frobenius) is reported.

use super::SynthPoint;
use crate::freq::loads::LoadState;
use crate::structure::Model;
use crate::wind::coherence::cross_uw;
use crate::wind::cross::root_coherences;
use crate::wind::{PointTurbulence, Separation, Site};
use nalgebra::DMatrix;

/// Pair geometry of the target.
pub struct DenseTarget<'a> {
    site: &'a Site,
    pts: Vec<PointTurbulence>,
    mid: Vec<Vec<PointTurbulence>>,
    sep: Vec<Vec<Separation>>,
    /// App. A in time: the points are this state's load nodes, and their target is the lumped
    /// turbulence whose loads have the frequency domain's cross-spectra.
    lumped: Option<LoadState<'a>>,
}

impl<'a> DenseTarget<'a> {
    pub fn new(model: &Model, site: &'a Site, pts: &[SynthPoint], speed: f64) -> Self {
        let n = pts.len();
        let pos: Vec<[f64; 3]> = pts.iter().map(|p| model.nodes[p.node].position).collect();
        let mut mid = vec![Vec::with_capacity(n); n];
        let mut sep = vec![Vec::with_capacity(n); n];
        for i in 0..n {
            for j in 0..n {
                mid[i].push(site.point(0.5 * (pts[i].height_m + pts[j].height_m), speed));
                sep[i].push(model.frame.separation(&pos[i], &pos[j]));
            }
        }
        DenseTarget {
            site,
            pts: pts.iter().map(|p| p.turbulence).collect(),
            mid,
            sep,
            lumped: None,
        }
    }

    /// The lumped turbulence of the load nodes of `loads` (built with
    /// [`crate::freq::loads::CoherencePath::Dense`]): at load node a the average of u and w over
    /// its loaded length, so that the point-wise load of Eq. 49 with it has the cross-spectra of
    /// the app. A lumping (the coherences of [`LoadState::coherence_matrices`], J_ii on the
    /// diagonal). Points in the order of [`super::load_node_points`].
    pub fn lumped(site: &'a Site, loads: LoadState<'a>) -> Self {
        DenseTarget {
            site,
            pts: (0..loads.len())
                .map(|a| *loads.point_turbulence(a))
                .collect(),
            mid: Vec::new(),
            sep: Vec::new(),
            lumped: Some(loads),
        }
    }

    /// The target covariance of bin l (record length t), ordered (u_1, w_1, u_2, w_2, ...):
    /// Eq. 42/48 with Eq. 47 (θ_uw = π), the one-point spectra evaluated once per point.
    pub fn covariance(&self, l: usize, t: f64) -> DMatrix<f64> {
        let n = self.pts.len();
        let n_hz = (l as f64 + 0.5) / t;
        let amp: Vec<[f64; 3]> = self
            .pts
            .iter()
            .map(|p| {
                [
                    p.s_uu(n_hz).sqrt(),
                    p.s_ww(n_hz).sqrt(),
                    p.s_uw(n_hz).abs().sqrt(),
                ]
            })
            .collect();
        let mut g = DMatrix::zeros(2 * n, 2 * n);
        let lumped = self.lumped.as_ref().map(|l| l.coherence_matrices(n_hz));
        for i in 0..n {
            for j in 0..=i {
                let (cu, cw, cuw) = if let Some([mu, mw, muw]) = &lumped {
                    (mu[(i, j)], mw[(i, j)], muw[(i, j)])
                } else if i == j {
                    (1.0, 1.0, 1.0)
                } else {
                    let (cu, cw) = root_coherences(
                        &self.site.coherence,
                        &self.pts[i],
                        &self.pts[j],
                        &self.mid[i][j],
                        self.sep[i][j],
                        n_hz,
                    );
                    (cu, cw, cross_uw(cu, cw))
                };
                let (ai, aj) = (amp[i], amp[j]);
                let s = [
                    [ai[0] * aj[0] * cu, -ai[2] * aj[2] * cuw],
                    [-ai[2] * aj[2] * cuw, ai[1] * aj[1] * cw],
                ];
                for a in 0..2 {
                    for b in 0..2 {
                        let v = s[a][b] / t;
                        g[(2 * i + a, 2 * j + b)] = v;
                        g[(2 * j + b, 2 * i + a)] = v;
                    }
                }
            }
        }
        g
    }

    /// Lower-triangular H with H Hᵀ = G (repaired if needed) and the relative repair.
    pub fn factor(&self, l: usize, t: f64) -> (DMatrix<f64>, f64) {
        let g = self.covariance(l, t);
        factor_repaired(g)
    }
}

/// Cholesky of a symmetric matrix; if it fails, eigenvalue clipping (negative eigenvalues to a
/// tiny positive floor) and Cholesky of the repaired matrix. Returns (L, ‖G' − G‖_F/‖G‖_F).
/// Rows with a zero diagonal (a component without variance: one-component turbulence) are
/// left out and their rows of L are zero, so that the floor does not give them a variance
/// (a positive semi-definite G has nothing else in those rows).
pub fn factor_repaired(g: DMatrix<f64>) -> (DMatrix<f64>, f64) {
    let live: Vec<usize> = (0..g.nrows()).filter(|&i| g[(i, i)] > 0.0).collect();
    if live.len() < g.nrows() {
        let sub = DMatrix::from_fn(live.len(), live.len(), |i, j| g[(live[i], live[j])]);
        let sub_norm2 = sub.norm_squared();
        let (ls, change) = factor_repaired(sub);
        let mut l = DMatrix::zeros(g.nrows(), g.ncols());
        for (i, &a) in live.iter().enumerate() {
            for (j, &b) in live.iter().enumerate() {
                l[(a, b)] = ls[(i, j)];
            }
        }
        // What was left out (the dead rows' entries) and the live block's own repair.
        let dropped2 = g.norm_squared() - sub_norm2;
        let change2 = dropped2.max(0.0) + change * change * sub_norm2;
        return (l, change2.sqrt() / g.norm().max(f64::MIN_POSITIVE));
    }
    if let Some(c) = g.clone().cholesky() {
        return (c.l(), 0.0);
    }
    let norm = g.norm();
    let eig = g.clone().symmetric_eigen();
    let floor = 1e-12 * eig.eigenvalues.amax().max(f64::MIN_POSITIVE);
    let vals = eig.eigenvalues.map(|v| v.max(floor));
    let fixed = &eig.eigenvectors * DMatrix::from_diagonal(&vals) * eig.eigenvectors.transpose();
    let fixed = 0.5 * (&fixed + fixed.transpose());
    let change = (&fixed - &g).norm() / norm.max(f64::MIN_POSITIVE);
    let l = fixed
        .clone()
        .cholesky()
        .map(|c| c.l())
        .unwrap_or_else(|| DMatrix::zeros(g.nrows(), g.ncols()));
    (l, change)
}
