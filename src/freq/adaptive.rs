//! Adaptive integration of the buffeting response spectra (Eq. 57, 59): the covariances
//! σ²_(γ) = ∫ ω^(2γ) Re S_q(n) dn, γ = 0…3, by globally adaptive Gauss–Kronrod quadrature
//! (the 7-point Gauss rule and its 15-point Kronrod extension on every panel, as QUADPACK's
//! QAG does), instead of a fixed grid of some 5000 frequencies.
//!
//! The panels start from breakpoints at each in-wind resonance n_i ± 3 ζ_i n_i (from the in-wind
//! eigenvalues, so that every peak is a panel of its own) and a geometric background between
//! the frequency limits. Each panel's error is |K15 − G7| of its
//! contribution to every modal variance σ²_ii,(γ), relative to that variance's total; the
//! panels holding the largest errors are halved until the sum of the relative errors is below
//! the tolerance. The Kronrod error estimate is pessimistic on smooth integrands (the K15 value
//! is far more accurate than |K15 − G7|), so the stated tolerance bounds the error of every
//! modal variance with a wide margin; tests check RMS values against a 4× refined fixed grid.
//!
//! S_Q at the nodes comes from its interpolant in ln n ([`super::load_interp`]) unless
//! `load_tolerance` is 0: the nodes cluster at the resonances of H̃, S_Q does not need them.

use super::grid::Grid;
use super::impedance::Aeroelastic;
use super::load_interp::{LoadInterpolant, MIN_LOAD_TOLERANCE};
use super::loads::LoadState;
use super::response::{quad, Buffeting, Transfer};
use nalgebra::DMatrix;
use num_complex::Complex64;
use std::f64::consts::PI;

/// Abscissae of the 15-point Kronrod rule on [−1, 1] (the positive half and 0; odd indices
/// are the 7-point Gauss abscissae).
const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
/// Weights of the 15-point Kronrod rule, matching [`XGK`].
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
/// Weights of the 7-point Gauss rule at XGK[1], XGK[3], XGK[5], XGK[7].
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// The 15 Kronrod nodes on [a, b] (ascending) with their Kronrod weights and, for the Gauss
/// nodes, the Gauss weights (0 elsewhere).
pub fn kronrod_nodes(a: f64, b: f64) -> [(f64, f64, f64); 15] {
    let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
    let mut out = [(0.0, 0.0, 0.0); 15];
    for k in 0..7 {
        let wg = if k % 2 == 1 { WG[k / 2] } else { 0.0 };
        out[k] = (c - h * XGK[k], h * WGK[k], h * wg);
        out[14 - k] = (c + h * XGK[k], h * WGK[k], h * wg);
    }
    out[7] = (c, h * WGK[7], h * WG[3]);
    out
}

/// Options of the adaptive integration.
#[derive(Clone, Copy, Debug)]
pub struct AdaptiveOptions {
    /// The bound on Σ over panels of the relative error estimate of every modal variance
    /// σ²_ii,(γ), γ = 0…3 (the RMS values follow with half of it).
    pub tolerance: f64,
    /// At most this many frequencies (a bound on the work, never reached on a sound case).
    pub max_points: usize,
    /// Relative tolerance of the interpolant of the modal load spectrum S_Q
    /// ([`super::load_interp`]); 0 evaluates S_Q directly at every node (the oracle).
    pub load_tolerance: f64,
}

impl Default for AdaptiveOptions {
    fn default() -> Self {
        AdaptiveOptions::for_tolerance(DEFAULT_TOLERANCE)
    }
}

impl AdaptiveOptions {
    /// The options for a bound `tolerance` on the modal variances: S_Q interpolated to a tenth
    /// of it ([`super::load_interp`]), or evaluated at every node where that would be tighter
    /// than [`MIN_LOAD_TOLERANCE`] (there the interpolant no longer saves evaluations).
    pub fn for_tolerance(tolerance: f64) -> Self {
        let load = tolerance / 10.0;
        AdaptiveOptions {
            tolerance,
            max_points: MAX_POINTS,
            load_tolerance: if load >= MIN_LOAD_TOLERANCE {
                load
            } else {
                0.0
            },
        }
    }
}

/// The most frequencies one adaptive integration evaluates (each keeps Re S_q, M × M).
pub const MAX_POINTS: usize = 50_000;

/// The default tolerance on the modal variances (an option of the case's analysis).
pub use crate::case::DEFAULT_TOLERANCE;

pub use super::response::AdaptiveReport;

/// One evaluated frequency: Re S_q (M × M, column-major) and the kept DOF spectra.
struct Sample {
    re: Vec<f64>,
    spectra: Vec<f64>,
}

/// A panel: its limits, the indices of its 15 samples, and its relative error.
struct Panel {
    a: f64,
    b: f64,
    samples: [usize; 15],
    /// Per γ and mode, |K15 − G7| of the contribution to σ²_ii,(γ).
    err: Vec<[f64; 4]>,
    /// Per γ and mode, the K15 contribution.
    val: Vec<[f64; 4]>,
}

/// The initial breakpoints on [f_min, f_max] (Hz): 10 geometric background panels and, per
/// in-wind mode (frequency Hz, damping ratio) inside the limits, n ± 3ζn (ζ at least 2e-4, as
/// the fixed grid takes it; the band at most ± 0.3 n): the half-power band of every peak lies
/// inside one panel.
pub fn breakpoints(f_min: f64, f_max: f64, resonances: &[(f64, f64)]) -> Vec<f64> {
    let mut pts = vec![f_min, f_max];
    let lo = f_min.max(1e-4 * f_max);
    if lo > f_min {
        pts.push(lo);
    }
    for k in 1..10 {
        pts.push(lo * (f_max / lo).powf(k as f64 / 10.0));
    }
    for &(n, z) in resonances {
        if !(n > f_min && n < f_max && z.is_finite()) {
            continue;
        }
        let w = z.abs().max(2e-4) * n;
        for d in [-3.0, 3.0] {
            let x = n + d * w.min(0.1 * n);
            if x > f_min && x < f_max {
                pts.push(x);
            }
        }
    }
    pts.sort_by(|a, b| a.total_cmp(b));
    pts.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs().max(1e-300));
    pts
}

/// The buffeting response (Eq. 55-59) integrated adaptively (see the module notes) on
/// [`f_min`, `f_max`] Hz with breakpoints at the in-wind `resonances` (frequency Hz, damping
/// ratio). Returns the evaluated frequencies with their quadrature weights (as a [`Grid`]: the
/// covariances are Σ weight · ω^(2γ) Re S_q), the response, and what the integration did.
/// `rows` are the mode-shape rows whose spectra are kept.
#[allow(clippy::too_many_arguments)]
pub fn buffeting_adaptive(
    loads: &LoadState,
    aero: &Aeroelastic,
    shapes: &DMatrix<f64>,
    f_min: f64,
    f_max: f64,
    resonances: &[(f64, f64)],
    rows: &[usize],
    opt: &AdaptiveOptions,
) -> (Grid, Buffeting, AdaptiveReport) {
    let m = shapes.ncols();
    let mut store: Vec<Sample> = Vec::new();
    let mut freqs: Vec<f64> = Vec::new();
    // S_Q from its interpolant in ln n where it is smooth enough to pay (see `load_interp`).
    let interp = (opt.load_tolerance > 0.0 && f_min > 0.0 && f_max > f_min).then(|| {
        LoadInterpolant::build(
            loads,
            m,
            f_min,
            f_max,
            opt.load_tolerance,
            opt.max_points / 4,
        )
    });
    let bp = breakpoints(f_min, f_max, resonances);
    let mut pending: Vec<(f64, f64)> = bp.windows(2).map(|w| (w[0], w[1])).collect();
    let mut panels: Vec<Panel> = Vec::new();
    let mut report;
    loop {
        // Evaluate the new panels' nodes in parallel.
        let nodes: Vec<f64> = pending
            .iter()
            .flat_map(|&(a, b)| kronrod_nodes(a, b).map(|x| x.0))
            .collect();
        let samples = evaluate(
            loads,
            interp.as_ref().map(|i| &i.0),
            aero,
            shapes,
            &nodes,
            rows,
        );
        let base = store.len();
        freqs.extend_from_slice(&nodes);
        store.extend(samples);
        for (p, &(a, b)) in pending.iter().enumerate() {
            let idx: [usize; 15] = std::array::from_fn(|k| base + 15 * p + k);
            panels.push(panel(a, b, idx, &store, m));
        }
        pending.clear();
        // Totals and relative errors.
        let mut total = vec![[0.0f64; 4]; m];
        for p in &panels {
            for i in 0..m {
                for g in 0..4 {
                    total[i][g] += p.val[i][g];
                }
            }
        }
        let rel = |p: &Panel| -> f64 {
            let mut e = 0.0f64;
            for i in 0..m {
                for g in 0..4 {
                    if total[i][g] > 0.0 {
                        e = e.max(p.err[i][g] / total[i][g]);
                    }
                }
            }
            e
        };
        let errs: Vec<f64> = panels.iter().map(rel).collect();
        let sum: f64 = errs.iter().sum();
        report = AdaptiveReport {
            error_estimate: sum,
            converged: sum <= opt.tolerance,
            panels: panels.len(),
            load_evaluations: interp.as_ref().map_or(store.len(), |i| i.1.evaluations),
            load_error_estimate: interp.as_ref().map_or(0.0, |i| i.1.error_estimate),
            load_converged: interp.as_ref().is_none_or(|i| i.1.converged),
        };
        if report.converged || !sum.is_finite() || store.len() + 30 > opt.max_points {
            break;
        }
        // Halve the panels holding the largest errors until they hold half of the excess.
        let mut order: Vec<usize> = (0..panels.len()).collect();
        order.sort_by(|a, b| errs[*b].total_cmp(&errs[*a]));
        let mut taken = 0.0;
        let mut split = Vec::new();
        for &p in &order {
            if taken >= 0.5 * (sum - 0.5 * opt.tolerance) && !split.is_empty() {
                break;
            }
            if store.len() + 30 * (split.len() + 1) > opt.max_points {
                break;
            }
            taken += errs[p];
            split.push(p);
        }
        split.sort_unstable_by(|a, b| b.cmp(a));
        for p in split {
            let old = panels.swap_remove(p);
            let c = 0.5 * (old.a + old.b);
            pending.push((old.a, c));
            pending.push((c, old.b));
        }
    }
    // The grid: the leaf panels' nodes, ascending, with their Kronrod weights.
    let mut pts: Vec<(f64, f64, usize)> = Vec::with_capacity(15 * panels.len());
    for p in &panels {
        for (k, (x, w, _)) in kronrod_nodes(p.a, p.b).iter().enumerate() {
            pts.push((*x, *w, p.samples[k]));
        }
    }
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut cov: [DMatrix<f64>; 4] = std::array::from_fn(|_| DMatrix::zeros(m, m));
    let mut spectra = vec![Vec::with_capacity(pts.len()); rows.len()];
    for &(x, w, s) in &pts {
        let omega2 = (2.0 * PI * x).powi(2);
        let mut p = w;
        for g in cov.iter_mut() {
            for (gv, sv) in g.as_mut_slice().iter_mut().zip(&store[s].re) {
                *gv += p * sv;
            }
            p *= omega2;
        }
        for (r, v) in spectra.iter_mut().zip(&store[s].spectra) {
            r.push(*v);
        }
    }
    for g in cov.iter_mut() {
        let t = g.transpose();
        *g = 0.5 * (&*g + t);
    }
    let grid = Grid {
        n_hz: pts.iter().map(|p| p.0).collect(),
        weight_hz: pts.iter().map(|p| p.1).collect(),
    };
    let b = Buffeting {
        cov,
        spectra,
        integration: Some(report),
    };
    (grid, b, report)
}

/// A panel's Kronrod value and |Kronrod − Gauss| per mode and γ.
fn panel(a: f64, b: f64, samples: [usize; 15], store: &[Sample], m: usize) -> Panel {
    let nodes = kronrod_nodes(a, b);
    let mut val = vec![[0.0; 4]; m];
    let mut gauss = vec![[0.0; 4]; m];
    for (k, (x, wk, wg)) in nodes.iter().enumerate() {
        let re = &store[samples[k]].re;
        let omega2 = (2.0 * PI * x).powi(2);
        for i in 0..m {
            let mut f = re[i + m * i];
            for g in 0..4 {
                val[i][g] += wk * f;
                gauss[i][g] += wg * f;
                f *= omega2;
            }
        }
    }
    let err = val
        .iter()
        .zip(&gauss)
        .map(|(v, g)| std::array::from_fn(|k| (v[k] - g[k]).abs()))
        .collect();
    Panel {
        a,
        b,
        samples,
        err,
        val,
    }
}

/// Re S_q (Eq. 58) and the kept DOF spectra at each frequency of `nodes` (Hz), in parallel;
/// S_Q from `interp` when given, else evaluated.
fn evaluate(
    loads: &LoadState,
    interp: Option<&LoadInterpolant>,
    aero: &Aeroelastic,
    shapes: &DMatrix<f64>,
    nodes: &[f64],
    rows: &[usize],
) -> Vec<Sample> {
    let m = shapes.ncols();
    struct Work {
        ws: Option<super::loads::Workspace>,
        sq: DMatrix<Complex64>,
        b: DMatrix<Complex64>,
        c: DMatrix<f64>,
        k: DMatrix<f64>,
        rt: Transfer,
    }
    let init = || Work {
        ws: interp.is_none().then(|| loads.workspace()),
        sq: DMatrix::zeros(m, m),
        b: DMatrix::zeros(m, m),
        c: DMatrix::zeros(m, m),
        k: DMatrix::zeros(m, m),
        rt: Transfer::new(m),
    };
    let one = |w: &mut Work, n: &f64| {
        match (interp, w.ws.as_mut()) {
            (Some(i), _) => i.at(*n, &mut w.sq),
            (None, Some(ws)) => loads.modal_spectrum(*n, ws, &mut w.sq),
            (None, None) => unreachable!("a workspace is made when S_Q is evaluated"),
        }
        aero.impedance(2.0 * PI * n, &mut w.b, &mut w.c, &mut w.k);
        let s = w.rt.apply(&w.b, &w.sq);
        Sample {
            re: s.iter().map(|x| x.re).collect(),
            spectra: rows.iter().map(|r| quad(shapes, *r, s)).collect(),
        }
    };
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        nodes.par_iter().map_init(init, one).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        let mut w = init();
        nodes.iter().map(|n| one(&mut w, n)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rules_integrate_polynomials_exactly() {
        // K15 is exact to degree 22, G7 to degree 13 (on [−1, 3]: ∫ x^k = (3^(k+1) − 1)/(k+1)
        // for even and odd k).
        let (a, b) = (-1.0f64, 3.0f64);
        let nodes = kronrod_nodes(a, b);
        for k in 0..=22 {
            let exact = (b.powi(k + 1) - a.powi(k + 1)) / (k + 1) as f64;
            let kr: f64 = nodes.iter().map(|(x, w, _)| w * x.powi(k)).sum();
            assert!(
                (kr - exact).abs() < 1e-12 * exact.abs().max(1.0),
                "K15 degree {k}"
            );
            if k <= 13 {
                let g: f64 = nodes.iter().map(|(x, _, w)| w * x.powi(k)).sum();
                assert!(
                    (g - exact).abs() < 1e-12 * exact.abs().max(1.0),
                    "G7 degree {k}"
                );
            }
        }
    }

    #[test]
    fn a_bound_on_the_work_is_reported_as_not_converged() {
        use crate::case;
        use crate::freq::loads::{CoherencePath, LoadState};
        let c = case::load(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/data/suspension-12-modes/uniform.toml"
        )))
        .unwrap();
        let zero = vec![0.0; c.model.nodes.len()];
        let loads = LoadState::new(&c.model, &c.site, 30.0, &zero, CoherencePath::Fast);
        let aero = Aeroelastic::new(&c.model, &c.site, 30.0);
        let res: Vec<(f64, f64)> = c
            .model
            .modes
            .frequencies_hz
            .iter()
            .map(|f| (*f, 0.01))
            .collect();
        let run = |tolerance: f64, max_points: usize| {
            let o = AdaptiveOptions {
                tolerance,
                max_points,
                ..Default::default()
            };
            buffeting_adaptive(
                &loads,
                &aero,
                &c.model.modes.shapes,
                0.001,
                1.0,
                &res,
                &[],
                &o,
            )
            .2
        };
        let tight = run(1e-12, 1000);
        assert!(
            !tight.converged && tight.error_estimate > 1e-12,
            "{tight:?}"
        );
        let loose = run(1e-3, MAX_POINTS);
        assert!(loose.converged && loose.error_estimate <= 1e-3, "{loose:?}");
    }

    #[test]
    fn breakpoints_bracket_every_resonance() {
        let bp = breakpoints(0.001, 2.0, &[(0.2, 0.01), (0.5, -0.002), (3.0, 0.01)]);
        for w in bp.windows(2) {
            assert!(w[1] > w[0]);
        }
        assert_eq!((bp[0], *bp.last().unwrap()), (0.001, 2.0));
        for (n, z) in [(0.2f64, 0.01f64), (0.5, 0.002)] {
            for d in [-3.0, 3.0] {
                let x = n + d * z * n;
                assert!(bp.iter().any(|p| (p - x).abs() < 1e-12), "{x}");
            }
        }
    }
}
