//! Buffeting response: S_q = H̃ S_Q H̃ᴴ (Eq. 58), covariances of displacement, velocity,
//! acceleration (Eq. 57, 59), modal correlation (Eq. 60), nodal RMS (Eq. 61-62), zero
//! up-crossing rates and peak factors (Eq. 63-64).

use super::grid::Grid;
use super::impedance::Aeroelastic;
use super::loads::LoadState;
use nalgebra::DMatrix;
use num_complex::Complex64;
use std::f64::consts::PI;

/// Covariances of the modal coordinates and their derivatives, and the response spectra of the
/// requested DOFs.
#[derive(Clone, Debug)]
pub struct Buffeting {
    /// σ²_(γ) for γ = 0, 1, 2, 3 (displacement, velocity, acceleration, jerk), M × M (Eq. 57,
    /// 59), from one-sided spectra: σ² = ∫₀^∞ ω^(2γ) Re S_q(n) dn.
    pub cov: [DMatrix<f64>; 4],
    /// One-sided displacement spectra S_x(n) (unit²/Hz) of the requested DOF rows, on the grid.
    pub spectra: Vec<Vec<f64>>,
    /// What the adaptive integration did (`None` on the fixed grid).
    pub integration: Option<AdaptiveReport>,
}

/// Integrates the buffeting response over the grid (Eq. 55-59), in parallel over frequencies.
/// `rows` are the mode-shape rows (3·node + dof) whose spectra are kept.
pub fn buffeting(
    loads: &LoadState,
    aero: &Aeroelastic,
    shapes: &DMatrix<f64>,
    grid: &Grid,
    rows: &[usize],
) -> Buffeting {
    let m = shapes.ncols();
    let impedance = || {
        let (mut c, mut k) = (DMatrix::zeros(m, m), DMatrix::zeros(m, m));
        move |omega: f64, b: &mut DMatrix<Complex64>| aero.impedance(omega, b, &mut c, &mut k)
    };
    buffeting_with(loads, &impedance, shapes, grid, rows)
}

/// [`buffeting`] with another modal impedance: `impedance()` makes, once per worker, the
/// function that writes B̃(ω) (M × M, ω in rad/s) into its second argument. The time-domain
/// model's own transfer function ([`crate::time::statespace::Impedance`]) goes through here.
pub fn buffeting_with<F: FnMut(f64, &mut DMatrix<Complex64>)>(
    loads: &LoadState,
    impedance: &(impl Fn() -> F + Sync),
    shapes: &DMatrix<f64>,
    grid: &Grid,
    rows: &[usize],
) -> Buffeting {
    let m = shapes.ncols();
    let nf = grid.n_hz.len();
    let chunk = 32;
    let chunks: Vec<usize> = (0..nf.div_ceil(chunk)).collect();
    let work = |ci: &usize| {
        let mut ws = loads.workspace();
        let mut sq = DMatrix::<Complex64>::zeros(m, m);
        let mut b = DMatrix::<Complex64>::zeros(m, m);
        let mut imp = impedance();
        let mut rt = Transfer::new(m);
        let mut cov: [DMatrix<f64>; 4] = std::array::from_fn(|_| DMatrix::zeros(m, m));
        let range = ci * chunk..((ci + 1) * chunk).min(nf);
        let mut spec = Vec::with_capacity(range.len() * rows.len());
        for f in range {
            let n = grid.n_hz[f];
            let omega = 2.0 * PI * n;
            loads.modal_spectrum(n, &mut ws, &mut sq);
            imp(omega, &mut b);
            let s = rt.apply(&b, &sq);
            let w = grid.weight_hz[f];
            let mut p = w;
            for g in cov.iter_mut() {
                for (gv, sv) in g.as_mut_slice().iter_mut().zip(s.as_slice()) {
                    *gv += p * sv.re;
                }
                p *= omega * omega;
            }
            spec.extend(rows.iter().map(|r| quad(shapes, *r, s)));
        }
        (ci * chunk, cov, spec)
    };
    #[cfg(feature = "parallel")]
    let parts: Vec<_> = {
        use rayon::prelude::*;
        chunks.par_iter().map(work).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let parts: Vec<_> = chunks.iter().map(work).collect();
    let mut cov: [DMatrix<f64>; 4] = std::array::from_fn(|_| DMatrix::zeros(m, m));
    let mut spectra = vec![vec![0.0; nf]; rows.len()];
    for (f0, c, s) in parts {
        for g in 0..4 {
            cov[g] += &c[g];
        }
        for (df, vals) in s.chunks_exact(rows.len().max(1)).enumerate() {
            for (r, v) in vals.iter().enumerate() {
                spectra[r][f0 + df] = *v;
            }
        }
    }
    for g in cov.iter_mut() {
        let t = g.transpose();
        *g = 0.5 * (&*g + t);
    }
    Buffeting {
        cov,
        spectra,
        integration: None,
    }
}

/// S_q = B⁻¹ S_Q B⁻ᴴ (Eq. 58 with H̃ = B̃⁻¹, Eq. 53).
pub fn response_spectrum(b: &DMatrix<Complex64>, sq: &DMatrix<Complex64>) -> DMatrix<Complex64> {
    Transfer::new(b.nrows()).apply(b, sq).clone()
}

/// Allocation-free evaluation of Eq. 58 for one frequency after another.
pub(super) struct Transfer {
    lu: super::clu::ComplexLu,
    x: DMatrix<Complex64>,
    z: DMatrix<Complex64>,
    work: super::clu::SolveWork,
}

impl Transfer {
    pub(super) fn new(m: usize) -> Self {
        Transfer {
            lu: super::clu::ComplexLu::new(m),
            x: DMatrix::zeros(m, m),
            z: DMatrix::zeros(m, m),
            work: Default::default(),
        }
    }

    /// S_q = B⁻¹ S_Q B⁻ᴴ as B⁻¹ (B⁻¹ S_Q)ᴴ (S_q is Hermitian); infinite where B is singular.
    pub(super) fn apply(
        &mut self,
        b: &DMatrix<Complex64>,
        sq: &DMatrix<Complex64>,
    ) -> &DMatrix<Complex64> {
        self.lu.factor(b);
        self.lu
            .solve_into(|i, j| sq[(i, j)], &mut self.x, &mut self.work);
        let x = &self.x;
        self.lu
            .solve_into(|i, j| x[(j, i)].conj(), &mut self.z, &mut self.work);
        &self.z
    }
}

/// φ_rᵀ Re(S) φ_r for mode-shape row `r`.
pub(super) fn quad(shapes: &DMatrix<f64>, r: usize, s: &DMatrix<Complex64>) -> f64 {
    let m = shapes.ncols();
    let mut acc = 0.0;
    for i in 0..m {
        let pi = shapes[(r, i)];
        if pi == 0.0 {
            continue;
        }
        for j in 0..m {
            acc += pi * shapes[(r, j)] * s[(i, j)].re;
        }
    }
    acc
}

/// Modal correlation coefficients μ_ij = σ²_ij/√(σ²_ii σ²_jj) (Eq. 60).
pub fn correlation(cov: &DMatrix<f64>) -> DMatrix<f64> {
    let m = cov.nrows();
    DMatrix::from_fn(m, m, |i, j| {
        let d = (cov[(i, i)] * cov[(j, j)]).sqrt();
        if d > 0.0 {
            cov[(i, j)] / d
        } else if i == j {
            1.0
        } else {
            0.0
        }
    })
}

/// Variance of a DOF by Eq. 61-62: σ²_x = Σ_i Σ_j sign(φ_xi φ_xj) μ_ij σ_xi σ_xj with
/// σ_xi = √(φ_xi² σ²_ii). Identical to φᵀ σ² φ; kept as the thesis writes it.
pub fn nodal_variance_eq61(phi: &[f64], cov: &DMatrix<f64>) -> f64 {
    let mu = correlation(cov);
    let m = phi.len();
    let sx: Vec<f64> = (0..m)
        .map(|i| (phi[i] * phi[i] * cov[(i, i)]).sqrt())
        .collect();
    let mut v = 0.0;
    for i in 0..m {
        for j in 0..m {
            v += (phi[i] * phi[j]).signum() * mu[(i, j)] * sx[i] * sx[j];
        }
    }
    v
}

pub use crate::stats::peak_factor;

/// Statistics of one DOF: RMS of displacement, velocity and acceleration, their zero
/// up-crossing rates (Rice, Eq. 64) and peak factors (Eq. 63).
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct DofStats {
    /// σ_(γ), γ = 0, 1, 2: m (or rad), m/s, m/s².
    pub rms: [f64; 3],
    /// ν_(γ) in Hz.
    pub upcrossing_hz: [f64; 3],
    /// g_(γ).
    pub peak_factor: [f64; 3],
    /// g_(γ) σ_(γ): the dynamic peak.
    pub peak: [f64; 3],
}

/// [`DofStats`] of the DOF whose modal shape row is `phi`.
pub fn dof_stats(phi: &[f64], cov: &[DMatrix<f64>; 4], t_s: f64) -> DofStats {
    let sig: Vec<f64> = cov
        .iter()
        .map(|c| {
            let v = nalgebra::DVector::from_column_slice(phi);
            let var = v.dot(&(c * &v));
            // Round-off can leave a tiny negative variance; NaN stays NaN (never hidden).
            if var < 0.0 {
                0.0
            } else {
                var.sqrt()
            }
        })
        .collect();
    let mut s = DofStats::default();
    for g in 0..3 {
        s.rms[g] = sig[g];
        s.upcrossing_hz[g] = if sig[g] > 0.0 {
            sig[g + 1] / (2.0 * PI * sig[g])
        } else {
            0.0
        };
        s.peak_factor[g] = peak_factor(s.upcrossing_hz[g], t_s);
        s.peak[g] = s.peak_factor[g] * sig[g];
    }
    s
}

/// What the adaptive integration (`freq::adaptive`) did: the report a [`Buffeting`] carries.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct AdaptiveReport {
    /// The final sum of relative error estimates (≤ tolerance when converged).
    pub error_estimate: f64,
    pub converged: bool,
    pub panels: usize,
    /// Evaluations of the modal load spectrum S_Q (the costly part; equal to the number of
    /// frequencies when S_Q is evaluated directly).
    pub load_evaluations: usize,
    /// The interpolant's largest relative error estimate (0 when S_Q is evaluated directly).
    pub load_error_estimate: f64,
    /// Whether the interpolant met its tolerance (always true when evaluated directly).
    pub load_converged: bool,
}
