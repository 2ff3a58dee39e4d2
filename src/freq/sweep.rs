//! The wind-speed sweep of a case (thesis §2.4, Fig. 7): for each speed in ascending order the
//! static state (with twist feedback and the divergence check), the in-wind modes (p-k), the
//! frequency grid, and the buffeting response with its statistics; and the flutter onset by
//! both methods.

use super::adaptive::{buffeting_adaptive, AdaptiveOptions};
use super::flutter::{pk_sweep, spectral_peak_onset_with, Onset, PeakSearch, PkSweep};
use super::grid::{self, Grid};
use super::impedance::Aeroelastic;
use super::loads::{CoherencePath, LoadState};
use super::response::{buffeting, correlation, dof_stats, DofStats};
use super::static_resp::{divergence_speed, static_modal};
use crate::case::{Case, FrequencyGrid};
use crate::viv::bridge::{nodal, signature_modes, vortex_modes, ModeSignature, ModeVortex};
use crate::viv::combine::combine;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// The default largest speed step of the p-k tracking, m/s (the continuation shortens it
/// where the branches change fast).
pub const PK_STEP_M_S: f64 = 2.0;

/// Options of a sweep.
#[derive(Clone, Copy, Debug)]
pub struct SweepOptions {
    pub path: CoherencePath,
    /// Divides every spacing of the fixed grid, and the adaptive tolerance by its square (1 = as
    /// the case says; 2 for a convergence check).
    pub grid_refine: f64,
    /// Largest speed step of the p-k tracking, m/s.
    pub pk_step_m_s: f64,
    /// Whether to run the spectral-peak flutter method too.
    pub spectral_peak: bool,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            path: CoherencePath::Fast,
            grid_refine: 1.0,
            pk_step_m_s: PK_STEP_M_S,
            spectral_peak: true,
        }
    }
}

/// A flutter search as a user asks for it (`spanwind flutter`, `Case.flutter`), checked once
/// here for every front end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlutterRequest {
    /// The largest p-k continuation step, m/s.
    pub pk_step_m_s: f64,
    /// The p-k method only (no spectral-peak search).
    pub pk_only: bool,
}

impl FlutterRequest {
    /// The sweep options of [`flutter`], or the field out of its range.
    pub fn options(&self) -> Result<SweepOptions, crate::request::FieldProblem> {
        crate::request::in_range("pk_step_m_s", self.pk_step_m_s, 1e-3, 10.0, "m/s")?;
        Ok(SweepOptions {
            pk_step_m_s: self.pk_step_m_s,
            spectral_peak: !self.pk_only,
            ..Default::default()
        })
    }
}

/// Both flutter methods and their agreement.
#[derive(Clone, Debug, Serialize)]
pub struct FlutterSummary {
    /// The p-k onset (or the spectral-peak one if p-k found none): speed, frequency, mode
    /// (1-based in JSON).
    pub speed_m_s: Option<f64>,
    pub frequency_hz: Option<f64>,
    pub mode: Option<usize>,
    pub method: FlutterMethods,
    /// |U_a − U_b|/U_b in per cent, when both found an onset.
    pub agreement_percent: Option<f64>,
    /// The highest speed (m/s) both methods searched: 30 % above the case's top speed. With
    /// no onset, "none below this".
    pub searched_to_m_s: Option<f64>,
    /// What a user must know before taking the onset: the methods disagree by more than
    /// [`FLUTTER_AGREEMENT_PERCENT`], or only one of them found an onset.
    pub warnings: Vec<String>,
}

/// How far (per cent) the p-k and spectral-peak onsets may differ before the summary warns.
/// Both methods locate the zero of the same aeroelastic damping: on the bundled cases they
/// agree to 1e-5 % or better, so a difference of 1 % means that they found different things.
pub const FLUTTER_AGREEMENT_PERCENT: f64 = 1.0;

/// The onsets found by each method (mode 1-based).
#[derive(Clone, Debug, Serialize)]
pub struct FlutterMethods {
    pub spectral_peak: Option<Onset>,
    pub pk_eigen: Option<Onset>,
}

/// Static response of a node (m, m, rad).
#[derive(Clone, Debug, Serialize)]
pub struct NodeStatic {
    pub node: i64,
    pub xi: f64,
    pub eta: f64,
    pub theta: f64,
}

/// Buffeting statistics of a node: ξ, η, θ.
#[derive(Clone, Debug, Serialize)]
pub struct NodeResponse {
    pub node: i64,
    pub xi: DofStats,
    pub eta: DofStats,
    pub theta: DofStats,
}

/// σ and peak factor of displacement, velocity, acceleration for one DOF and one mechanism.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct MechanismStats {
    pub rms: [f64; 3],
    pub peak_factor: [f64; 3],
    pub peak: [f64; 3],
}

impl MechanismStats {
    fn new(rms: [f64; 3], g: [f64; 3]) -> Self {
        MechanismStats {
            rms,
            peak_factor: g,
            peak: [0, 1, 2].map(|k| rms[k] * g[k]),
        }
    }
}

/// One DOF's response by mechanism and combined (Eq. 119).
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct DofMechanisms {
    pub buffeting: MechanismStats,
    pub signature: MechanismStats,
    pub vortex: MechanismStats,
    pub combined: MechanismStats,
}

/// A node's response by mechanism (ξ, η, θ).
#[derive(Clone, Debug, Serialize)]
pub struct NodeMechanisms {
    pub node: i64,
    pub xi: DofMechanisms,
    pub eta: DofMechanisms,
    pub theta: DofMechanisms,
}

/// Results at one wind speed.
#[derive(Clone, Debug, Serialize)]
pub struct SpeedResult {
    pub speed_m_s: f64,
    /// False at or above the flutter or divergence speed: no buffeting response is computed.
    pub stable: bool,
    pub static_response: Vec<NodeStatic>,
    pub nodes: Vec<NodeResponse>,
    /// Modal correlation matrices μ_(γ) (Eq. 60) for displacement, velocity, acceleration.
    pub modal_correlation: Vec<Vec<Vec<f64>>>,
    /// RMS of each modal coordinate (Eq. 57).
    pub modal_rms: Vec<f64>,
    pub inwind_frequency_hz: Vec<f64>,
    pub inwind_damping: Vec<f64>,
    pub grid_points: usize,
    /// Vortex-induced response per mode (Eq. 86-91): σ_q, bandwidths, iterations, convergence and
    /// every stable solution. Empty when no member has vortex-shedding data.
    pub vortex_modes: Vec<ModeVortex>,
    /// Signature-turbulence response per mode (Eq. 95-96).
    pub signature_modes: Vec<ModeSignature>,
    /// Per output node: buffeting, signature turbulence, vortex shedding and combined (Eq. 119).
    pub mechanisms: Vec<NodeMechanisms>,
    /// Displacement spectra of the output DOFs (node-major ξ, η, θ), one-sided, on `grid_hz`.
    #[serde(skip)]
    pub spectra: Vec<Vec<f64>>,
    #[serde(skip)]
    pub grid_hz: Vec<f64>,
}

/// Results of a whole sweep.
#[derive(Clone, Debug, Serialize)]
pub struct Sweep {
    pub title: String,
    pub flutter: FlutterSummary,
    pub divergence_speed_m_s: Option<f64>,
    pub modes: PkSweep,
    pub speeds: Vec<SpeedResult>,
    /// Fixed points that did not converge or that have two stable solutions.
    pub warnings: Vec<String>,
}

/// The speeds (m/s) of the spectral-peak search of [`flutter`]: 41, evenly spaced from the
/// lower of the first case speed and a fifth of the top of the search to 30 % above the top
/// case speed (`speeds` ascending; empty for no speeds).
pub fn spectral_peak_grid(speeds: &[f64]) -> Vec<f64> {
    let Some(&last) = speeds.last() else {
        return Vec::new();
    };
    let k = 40;
    let top = last * 1.3;
    let lo = speeds[0].min(0.2 * top);
    (0..=k)
        .map(|i| lo + (top - lo) * i as f64 / k as f64)
        .collect()
}

/// The flutter onset by both methods over the case's speeds (extended by 30 % above the top
/// speed so that an onset at the top is bracketed).
pub fn flutter(
    case: &Case,
    opt: &SweepOptions,
    mut progress: impl FnMut(&str, usize, usize),
) -> (PkSweep, FlutterSummary) {
    let model = &case.model;
    let site = &case.site;
    let speeds = &case.analysis.wind_speeds_m_s;
    let n = speeds.len();
    // p-k over the case's speeds and on to 30 % above the top one (the range of the
    // spectral-peak search), so that an onset just above the top is found by both methods;
    // the branches are reported at the case's speeds only.
    let searched_to = speeds.last().map(|u| 1.3 * u);
    let mut extended = speeds.clone();
    extended.extend(searched_to);
    let grid = if opt.spectral_peak {
        spectral_peak_grid(speeds)
    } else {
        Vec::new()
    };
    let spectral = || {
        (!grid.is_empty())
            .then(|| {
                // The probe loads as the sweep takes them: the case's lumping and the
                // coherence representation asked for (`--dense`).
                let how = PeakSearch {
                    path: opt.path,
                    lumping: case.analysis.load_lumping,
                    ..PeakSearch::default()
                };
                spectral_peak_onset_with(model, site, &grid, how, |_| ()).1
            })
            .flatten()
    };
    // The two methods side by side (the p-k continuation is a chain of small parallel steps,
    // which leaves the cores idle between them; the spectral-peak search fills them).
    #[cfg(feature = "parallel")]
    let ((mut pk, pk_onset), sp) = {
        let mut sp = None;
        let pk = rayon::in_place_scope(|s| {
            s.spawn(|_| sp = spectral());
            pk_sweep(model, site, &extended, opt.pk_step_m_s, |i| {
                progress("p-k", (i + 1).min(n), n)
            })
        });
        (pk, sp)
    };
    #[cfg(not(feature = "parallel"))]
    let ((mut pk, pk_onset), sp) = (
        pk_sweep(model, site, &extended, opt.pk_step_m_s, |i| {
            progress("p-k", (i + 1).min(n), n)
        }),
        spectral(),
    );
    if !grid.is_empty() {
        progress("spectral peaks", grid.len(), grid.len());
    }
    if searched_to.is_some() {
        pk.speeds_m_s.pop();
        pk.frequency_hz.pop();
        pk.damping.pop();
    }
    let main = pk_onset.or(sp);
    let agreement = agreement_percent(pk_onset, sp);
    let one = |o: Option<Onset>| {
        o.map(|o| Onset {
            mode: o.mode + 1,
            ..o
        })
    };
    let warnings = flutter_warnings(
        pk_onset,
        sp,
        opt.spectral_peak
            .then(|| grid.last().copied().unwrap_or(0.0)),
        searched_to.unwrap_or(0.0),
    );
    let summary = FlutterSummary {
        speed_m_s: main.map(|o| o.speed_m_s),
        frequency_hz: main.map(|o| o.frequency_hz),
        mode: main.map(|o| o.mode + 1),
        method: FlutterMethods {
            spectral_peak: one(sp),
            pk_eigen: one(pk_onset),
        },
        agreement_percent: agreement,
        searched_to_m_s: searched_to,
        warnings,
    };
    (pk, summary)
}

/// |U_sp − U_pk|/U_pk in per cent, when both methods found an onset.
pub fn agreement_percent(pk: Option<Onset>, sp: Option<Onset>) -> Option<f64> {
    match (pk, sp) {
        (Some(a), Some(b)) => Some(100.0 * (b.speed_m_s - a.speed_m_s).abs() / a.speed_m_s),
        _ => None,
    }
}

/// What a user must be told about two flutter onsets (mode indices 0-based): that they
/// disagree by more than [`FLUTTER_AGREEMENT_PERCENT`], or that only one method found one.
/// `spectral_to` is the top of the spectral-peak search (None: not run), `pk_to` the p-k's.
pub fn flutter_warnings(
    pk: Option<Onset>,
    sp: Option<Onset>,
    spectral_to: Option<f64>,
    pk_to: f64,
) -> Vec<String> {
    let mut warnings = Vec::new();
    match (pk, sp, agreement_percent(pk, sp)) {
        (Some(a), Some(b), Some(p)) if p > FLUTTER_AGREEMENT_PERCENT => warnings.push(format!(
            "the two flutter methods disagree by {p:.1} % (p-k: {:.3} m/s, mode {}; spectral peak: {:.3} m/s, mode {}), more than the {FLUTTER_AGREEMENT_PERCENT} % they agree to on a well-posed model; the p-k onset is reported — check the model (a mode without damping, a derivative table's range) before using either",
            a.speed_m_s,
            a.mode + 1,
            b.speed_m_s,
            b.mode + 1
        )),
        (Some(a), None, _) if spectral_to.is_some() => warnings.push(format!(
            "only the p-k method found an onset ({:.3} m/s, mode {}); the spectral-peak search found none up to {:.1} m/s",
            a.speed_m_s,
            a.mode + 1,
            spectral_to.unwrap_or(0.0)
        )),
        (None, Some(b), _) => warnings.push(format!(
            "only the spectral-peak search found an onset ({:.3} m/s, mode {}); the p-k branches stay damped up to {pk_to:.1} m/s",
            b.speed_m_s,
            b.mode + 1,
        )),
        _ => {}
    }
    warnings
}

/// The response spectra of the output DOFs at one speed near flutter (Fig. 30 style).
#[derive(Clone, Debug, Serialize)]
pub struct NearSpectrum {
    pub speed_m_s: f64,
    /// The frequency grid, Hz.
    pub grid_hz: Vec<f64>,
    /// One spectrum per output DOF (ξ, η, θ of each output node in turn), unit²/Hz.
    pub spectra: Vec<Vec<f64>>,
}

/// Spectra of the output DOFs at 90, 95 and 98 % of the sweep's flutter speed (thesis Fig. 30:
/// the response peak of the flutter mode sharpens as its damping goes to zero); empty when the
/// case does not flutter. The in-wind modes at those speeds come from the p-k solution
/// (Eq. 17-20), the buffeting from [`buffeting_at`] (Eq. 49-56).
pub fn near_flutter_spectra(case: &Case, s: &Sweep, opt: &SweepOptions) -> Vec<NearSpectrum> {
    let Some(uf) = s.flutter.speed_m_s else {
        return vec![];
    };
    let speeds: Vec<f64> = [0.90, 0.95, 0.98].iter().map(|f| f * uf).collect();
    let (pk, _) = pk_sweep(&case.model, &case.site, &speeds, opt.pk_step_m_s, |_| ());
    let m = case.model.modes.len();
    speeds
        .iter()
        .enumerate()
        .map(|(si, &u)| {
            let inwind: Vec<(f64, f64)> = (0..m)
                .map(|i| (pk.frequency_hz[si][i], pk.damping[si][i]))
                .collect();
            let twist = static_twist(case, u);
            let (g, b) = buffeting_at(case, u, &twist, &inwind, opt);
            NearSpectrum {
                speed_m_s: u,
                grid_hz: g.n_hz,
                spectra: b.spectra,
            }
        })
        .collect()
}

/// Buffeting at one speed with the given in-wind modes (frequency Hz, damping ratio) and
/// static twist per model node.
pub fn buffeting_at(
    case: &Case,
    speed: f64,
    twist: &[f64],
    inwind: &[(f64, f64)],
    opt: &SweepOptions,
) -> (Grid, super::response::Buffeting) {
    let model = &case.model;
    let a = &case.analysis;
    let loads = LoadState::with_lumping(
        model,
        &case.site,
        speed,
        twist,
        opt.path,
        case.analysis.load_lumping,
    );
    let aero = Aeroelastic::new(model, &case.site, speed);
    let rows: Vec<usize> = a
        .output_nodes
        .iter()
        .flat_map(|k| [3 * k, 3 * k + 1, 3 * k + 2])
        .collect();
    match a.frequency_grid {
        FrequencyGrid::Adaptive { tolerance } => {
            let o = AdaptiveOptions::for_tolerance(tolerance / (opt.grid_refine * opt.grid_refine));
            let (g, b, _) = buffeting_adaptive(
                &loads,
                &aero,
                &model.modes.shapes,
                a.frequency_min_hz,
                a.frequency_max_hz,
                inwind,
                &rows,
                &o,
            );
            (g, b)
        }
        FrequencyGrid::Fixed => {
            let g = grid::build(
                a.frequency_min_hz,
                a.frequency_max_hz,
                a.frequency_step_hz,
                a.resonance_step_hz,
                inwind,
                opt.grid_refine,
            );
            let b = buffeting(&loads, &aero, &model.modes.shapes, &g, &rows);
            (g, b)
        }
    }
}

/// The static twist θ (rad) per model node fed into the loads (Eq. 65) from the static nodal
/// displacements `x_static`: zero where there is no static state or the case's
/// `static_twist` switch is off.
pub fn twist_of(case: &Case, x_static: Option<&DVector<f64>>) -> Vec<f64> {
    let n = case.model.nodes.len();
    match x_static {
        Some(x) if case.analysis.static_twist => (0..n).map(|k| x[3 * k + 2]).collect(),
        _ => vec![0.0; n],
    }
}

/// The static twist (rad) per model node at reference speed `speed` (m/s) for the loads:
/// [`static_modal`] (Eq. 65) through [`twist_of`].
pub fn static_twist(case: &Case, speed: f64) -> Vec<f64> {
    let x = static_modal(&case.model, &case.site, speed).map(|q| &case.model.modes.shapes * q);
    twist_of(case, x.as_ref())
}

/// Memory a sweep of `case` needs at most, bytes: on the dense representation of the coherence
/// operator the list of the N(N + 1)/2 node pairs and, per worker thread, the three N × N
/// coherence matrices (N loaded nodes; none of it where the case takes the hierarchical
/// representation for certain: exponential coherence or ESDU 86010 on a profile with the
/// verified interpolant over the nodes' heights, at least
/// [`super::loads::HMATRIX_MIN_NODES`] load nodes and no member that could be on the O(N)
/// recursion, and `path` not [`CoherencePath::Dense`]), the node-major load layout (4 rows of padded modes per node, twice, per
/// thread), the kept response spectra (speeds × grid points × output DOFs; the adaptive grid
/// at its bound), the adaptive integration's per-frequency modal spectra and the p-k state
/// matrices, with a margin of 25 %.
pub fn memory_estimate_bytes(case: &Case, grid_refine: f64, path: CoherencePath) -> u64 {
    let n: f64 = case
        .model
        .members
        .iter()
        .map(|m| m.nodes.len() as f64)
        .sum();
    let m = case.model.modes.len() as f64;
    let mp = (m / 4.0).ceil() * 4.0;
    let a = &case.analysis;
    let background = (a.frequency_max_hz - a.frequency_min_hz) / a.frequency_step_hz;
    let resonant = m * 0.6 / (a.resonance_step_hz.min(1.0)).max(1e-9) * a.frequency_max_hz.min(1.0);
    // The adaptive integration evaluates at most MAX_POINTS frequencies per speed and keeps
    // Re S_q (M × M) at each while it runs (one speed at a time).
    let (grid, store) = match a.frequency_grid {
        FrequencyGrid::Fixed => ((background + resonant.min(1e7)) * grid_refine, 0.0),
        FrequencyGrid::Adaptive { .. } => {
            let p = super::adaptive::MAX_POINTS as f64;
            (p, p * m * m * 8.0)
        }
    };
    let outputs = 3.0 * a.output_nodes.len() as f64;
    #[cfg(feature = "parallel")]
    let threads = rayon::current_num_threads() as f64;
    #[cfg(not(feature = "parallel"))]
    let threads = 1.0;
    // A member that may take the O(N) recursion leaves the other pairs dense.
    let model = &case.model;
    let could_be_line =
        |m| super::loads::may_take_line(model, m, a.load_lumping, &case.site.coherence);
    let fast = path != CoherencePath::Dense;
    // ESDU 86010 takes the hierarchical representation where the site's profile has the
    // verified interpolant over the nodes' heights (its relative accuracy does not depend on the
    // reference speed: the profile scales with it).
    let coherence_from_nodes = match case.site.coherence {
        crate::wind::CoherenceModel::Exponential { .. } => true,
        crate::wind::CoherenceModel::Esdu86010 => {
            let (lo, hi) = model
                .members
                .iter()
                .flat_map(|m| m.nodes.iter())
                .map(|&k| model.frame.height(&model.nodes[k].position))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), z| {
                    (a.min(z), b.max(z))
                });
            let top = a.wind_speeds_m_s.last().copied().unwrap_or(10.0).max(1.0);
            super::coherence::kernel::HeightProfile::new(&case.site, top, lo, hi).is_some()
        }
    };
    let hierarchical = fast
        && n >= super::loads::HMATRIX_MIN_NODES as f64
        && !model.members.iter().any(could_be_line)
        && coherence_from_nodes;
    let pair = std::mem::size_of::<super::coherence::pairs::Pair>() as f64;
    let dense = if hierarchical {
        0.0
    } else {
        0.5 * n * (n + 1.0) * pair + threads * 3.0 * 8.0 * n * n
    };
    let bytes = dense
        + threads * 2.0 * 4.0 * mp * n * 8.0
        + a.wind_speeds_m_s.len() as f64 * grid * outputs * 8.0
        + 4.0 * (2.0 * m) * (2.0 * m) * 16.0
        + store;
    (1.25 * bytes).min(u64::MAX as f64) as u64
}

/// Runs the whole sweep of a case.
pub fn run(case: &Case, opt: &SweepOptions, mut progress: impl FnMut(&str, usize, usize)) -> Sweep {
    let model = &case.model;
    let a = &case.analysis;
    let (pk, fl) = flutter(case, opt, &mut progress);
    let top = a.wind_speeds_m_s.last().copied().unwrap_or(0.0);
    let div = divergence_speed(model, &case.site, top);
    let limit = fl
        .speed_m_s
        .unwrap_or(f64::INFINITY)
        .min(div.unwrap_or(f64::INFINITY));
    let m = model.modes.len();
    let mut speeds = Vec::new();
    let mut warnings = Vec::new();
    for (si, &u) in a.wind_speeds_m_s.iter().enumerate() {
        progress("buffeting", si + 1, a.wind_speeds_m_s.len());
        let inwind: Vec<(f64, f64)> = (0..m)
            .map(|i| (pk.frequency_hz[si][i], pk.damping[si][i]))
            .collect();
        let stable = u < limit;
        let q = if stable {
            static_modal(model, &case.site, u)
        } else {
            None
        };
        let x_static = q.as_ref().map(|q| &model.modes.shapes * q);
        let twist = twist_of(case, x_static.as_ref());
        let static_response = a
            .output_nodes
            .iter()
            .map(|&k| {
                let x = |d: usize| x_static.as_ref().map_or(f64::NAN, |x| x[3 * k + d]);
                NodeStatic {
                    node: model.nodes[k].id,
                    xi: x(0),
                    eta: x(1),
                    theta: x(2),
                }
            })
            .collect();
        let mut res = SpeedResult {
            speed_m_s: u,
            stable,
            static_response,
            nodes: vec![],
            modal_correlation: vec![],
            modal_rms: vec![],
            inwind_frequency_hz: inwind.iter().map(|x| x.0).collect(),
            inwind_damping: inwind.iter().map(|x| x.1).collect(),
            grid_points: 0,
            vortex_modes: vec![],
            signature_modes: vec![],
            mechanisms: vec![],
            spectra: vec![],
            grid_hz: vec![],
        };
        if stable {
            let (g, b) = buffeting_at(case, u, &twist, &inwind, opt);
            res.nodes = a
                .output_nodes
                .iter()
                .map(|&k| {
                    let st = |d: usize| {
                        let phi: Vec<f64> =
                            model.modes.shapes.row(3 * k + d).iter().copied().collect();
                        dof_stats(&phi, &b.cov, a.averaging_time_s)
                    };
                    NodeResponse {
                        node: model.nodes[k].id,
                        xi: st(0),
                        eta: st(1),
                        theta: st(2),
                    }
                })
                .collect();
            res.modal_correlation = (0..3).map(|gm| to_rows(&correlation(&b.cov[gm]))).collect();
            res.modal_rms = (0..m).map(|i| b.cov[0][(i, i)].max(0.0).sqrt()).collect();
            res.grid_points = g.n_hz.len();
            if let Some(r) = b.integration.filter(|r| !r.load_converged) {
                warnings.push(format!("U = {u} m/s: the interpolant of the modal load spectrum stopped at {} evaluations with a relative error estimate of {:.2e}, above a tenth of the case's variance_tolerance (a load spectrum that is not smooth in frequency)", r.load_evaluations, r.load_error_estimate));
            }
            if let Some(r) = b.integration.filter(|r| !r.converged) {
                warnings.push(format!("U = {u} m/s: the adaptive frequency integration stopped at {} frequencies with a relative error estimate of {:.2e} on the modal variances, above the case's variance_tolerance (a response with no finite variance, or a tolerance too tight)", res.grid_points, r.error_estimate));
            }
            res.spectra = b.spectra;
            res.grid_hz = g.n_hz;
        }
        if stable {
            ch3(case, &mut res, &mut warnings);
        }
        speeds.push(res);
    }
    Sweep {
        title: case.title.clone(),
        flutter: fl,
        divergence_speed_m_s: div,
        modes: pk,
        speeds,
        warnings,
    }
}

/// Vortex shedding and signature turbulence at one speed (thesis ch. 3), and the combined
/// response of Eq. 119 with the buffeting already in `res`.
fn ch3(case: &Case, res: &mut SpeedResult, warnings: &mut Vec<String>) {
    let model = &case.model;
    let a = &case.analysis;
    let u = res.speed_m_s;
    let any = model.members.iter().any(|m| m.viv.is_some());
    if any {
        res.vortex_modes = vortex_modes(model, &case.site, u, a.averaging_time_s);
        res.signature_modes = signature_modes(model, &case.site, u, a.averaging_time_s);
        for v in &res.vortex_modes {
            if !v.converged {
                warnings.push(format!("U = {u} m/s, mode {}: the vortex-induced fixed point did not converge in {} iterations", v.mode, v.iterations));
            }
            if v.stable_solutions.len() > 1 {
                warnings.push(format!("U = {u} m/s, mode {}: the amplitude law allows {} stable vortex-induced responses σ_q = {:?}; the reported one is σ_q = {}", v.mode, v.stable_solutions.len(), v.stable_solutions, v.sigma_q));
            }
        }
    }
    let f = &model.modes.frequencies_hz;
    res.mechanisms = a
        .output_nodes
        .iter()
        .zip(&res.nodes)
        .map(|(&k, nr)| {
            let one = |d: usize, b: &DofStats| {
                let phi: Vec<f64> = model.modes.shapes.row(3 * k + d).iter().copied().collect();
                let buff = MechanismStats::new(b.rms, b.peak_factor);
                let (sig, vor) = if any {
                    let sq: Vec<f64> = res.signature_modes.iter().map(|x| x.sigma_q).collect();
                    let sg: Vec<f64> = res.signature_modes.iter().map(|x| x.peak_factor).collect();
                    let vq: Vec<f64> = res.vortex_modes.iter().map(|x| x.sigma_q).collect();
                    let vg: Vec<f64> = res.vortex_modes.iter().map(|x| x.peak_factor).collect();
                    let (sr, sgf) = nodal(&phi, f, &sq, &sg);
                    let (vr, vgf) = nodal(&phi, f, &vq, &vg);
                    (MechanismStats::new(sr, sgf), MechanismStats::new(vr, vgf))
                } else {
                    Default::default()
                };
                let comb = [0, 1, 2].map(|g| {
                    combine(&[
                        (buff.rms[g], buff.peak_factor[g]),
                        (sig.rms[g], sig.peak_factor[g]),
                        (vor.rms[g], vor.peak_factor[g]),
                    ])
                });
                DofMechanisms {
                    buffeting: buff,
                    signature: sig,
                    vortex: vor,
                    combined: MechanismStats::new(comb.map(|c| c.0), comb.map(|c| c.1)),
                }
            };
            NodeMechanisms {
                node: nr.node,
                xi: one(0, &nr.xi),
                eta: one(1, &nr.eta),
                theta: one(2, &nr.theta),
            }
        })
        .collect();
}

fn to_rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}
