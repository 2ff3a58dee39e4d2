//! Stationary Gaussian u and w at many points by Deodatis' spectral representation with
//! double-indexed frequencies (SPEC-NOTES §9; Deodatis 1996), evaluated with FFTs.
//!
//! The target is the 2N × 2N one-sided cross-spectral matrix of Eq. 42/48 (u, w at N points,
//! the u-w co-spectrum with its phase π, the case's coherence). In frequency bin l of width
//! Δn = 1/T (T the record length), the bin's covariance G_l = S(n_l) Δn (n_l the bin centre) is
//! factored G_l = H Hᵀ, and source m of the P = 2N sources is placed at its own frequency
//! ω_ml = lΔω + (m + 1)Δω/P (double indexing): each record is then ergodic in mean and
//! cross-correlation over the period P·T, and any window of it has the target statistics in the
//! ensemble.
//!
//! f_j(t) = √2 Σ_l Σ_m H_jm(l) cos(ω_ml t + Φ_ml) is evaluated in O(P·R) FFTs of length T/Δt:
//! the in-bin shift e^{iδ_m t} (|δ_m (t − T/2)| ≤ π/2) is expanded in R = 16 Taylor terms
//! (relative error below 1e-10), each term one FFT over the bins. Factorisations:
//! [`markov`] for exponential coherence along one level line (O(N) per bin, exact for u-u and
//! w-w), [`dense`] otherwise (Cholesky per bin, repaired when the joint u-w matrix is not
//! positive definite).

pub mod dense;
pub mod markov;
mod taylor;

use crate::freq::loads::{CoherencePath, LoadState};
use crate::structure::lumping::LoadLumping;
use crate::structure::{MemberKind, Model};
use crate::wind::{CoherenceModel, PointTurbulence, Site};
use serde::Serialize;

/// Which factorisation to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum SynthPath {
    /// The O(N) Markov factor where the points qualify, dense otherwise.
    Auto,
    /// Dense Cholesky everywhere.
    Dense,
}

/// Options of a synthesis.
#[derive(Clone, Copy, Debug)]
pub struct SynthOptions {
    pub duration_s: f64,
    pub dt_s: f64,
    pub seed: u64,
    pub path: SynthPath,
}

/// One synthesis point: a model node, its lateral and vertical coordinates in the wind frame
/// (m), and its one-point turbulence.
#[derive(Clone, Debug)]
pub struct SynthPoint {
    pub node: usize,
    pub lateral_m: f64,
    pub height_m: f64,
    pub turbulence: PointTurbulence,
    /// The share of the node's loaded length this point stands for (1: the whole of it), and
    /// the member whose loaded length it is (`None`: every member at the node).
    pub share: f64,
    pub member: Option<usize>,
}

/// A synthesised field: `u[k][i]` and `w[k][i]` are the fluctuations (m/s) at point k and time
/// i·dt.
#[derive(Clone, Debug)]
pub struct Field {
    pub dt_s: f64,
    pub points: Vec<SynthPoint>,
    pub u: Vec<Vec<f64>>,
    pub w: Vec<Vec<f64>>,
    pub report: SynthReport,
}

/// What was done, for the output header.
#[derive(Clone, Debug, Serialize)]
pub struct SynthReport {
    pub seed: u64,
    pub path: &'static str,
    pub points: usize,
    pub steps: usize,
    pub bins: usize,
    pub taylor_terms: usize,
    /// Bins whose covariance was repaired (not positive definite) and the largest relative
    /// change of the repair (Frobenius norm, or of the u-w covariance on the Markov path).
    pub repaired_bins: usize,
    pub max_repair: f64,
    /// The frequency of the worst repair, Hz.
    pub worst_repair_hz: f64,
}

/// Why a synthesis could not run.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SynthError {
    #[error("duration {0} s: expected a positive record length")]
    Duration(f64),
    #[error("dt {0} s: expected a positive time step shorter than half the record")]
    Step(f64),
    #[error("the case has no loaded nodes to synthesise at")]
    NoPoints,
    #[error("mean speed {0} m/s at a point: expected a speed of 0.001 to 1000 m/s")]
    Speed(f64),
    #[error("{points} points × {steps} steps need about {:.2} GiB, above the limit of {:.2} GiB; expected a shorter record or a larger time step (or raise --max-memory)", *bytes as f64 / GIB, *limit as f64 / GIB)]
    TooLarge {
        points: usize,
        steps: usize,
        bytes: u64,
        limit: u64,
    },
}

const GIB: f64 = 1024.0 * 1024.0 * 1024.0;

/// A synthesis as a user asks for it, checked once here for the command line and Python alike
/// (`spanwind synth`, `spanwind.synth`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SynthRequest {
    /// Mean wind speed at the case's reference height, m/s.
    pub speed_m_s: f64,
    /// Record length, s.
    pub duration_s: f64,
    /// Time step, s (the field holds frequencies up to 1/(2 dt)).
    pub dt_s: f64,
    pub seed: u64,
    /// The dense factor everywhere (the Markov factor's oracle).
    pub dense: bool,
    /// The memory a field may take, GiB ([`memory_estimate_bytes`]).
    pub max_memory_gib: f64,
}

impl Default for SynthRequest {
    fn default() -> Self {
        SynthRequest {
            speed_m_s: 20.0,
            duration_s: 600.0,
            dt_s: 0.1,
            seed: 1,
            dense: false,
            max_memory_gib: DEFAULT_MAX_MEMORY_BYTES as f64 / GIB,
        }
    }
}

impl SynthRequest {
    /// Every field against its plausible range.
    pub fn check(&self) -> Result<(), crate::request::FieldProblem> {
        use crate::request::in_range;
        in_range(
            "speed_m_s",
            self.speed_m_s,
            0.1,
            300.0,
            "m/s (mean wind speed)",
        )?;
        in_range("duration_s", self.duration_s, 1.0, 1e7, "s")?;
        in_range("dt_s", self.dt_s, 1e-3, 10.0, "s")?;
        in_range("max_memory_gib", self.max_memory_gib, 1e-3, 1e4, "GiB")?;
        Ok(())
    }

    /// The options of [`synthesize`] and the memory limit in bytes, after [`SynthRequest::check`].
    pub fn options(&self) -> Result<(SynthOptions, u64), crate::request::FieldProblem> {
        self.check()?;
        Ok((
            SynthOptions {
                duration_s: self.duration_s,
                dt_s: self.dt_s,
                seed: self.seed,
                path: if self.dense {
                    SynthPath::Dense
                } else {
                    SynthPath::Auto
                },
            },
            (self.max_memory_gib * GIB).min(u64::MAX as f64) as u64,
        ))
    }
}

/// The default memory limit of a synthesis, bytes (8 GiB: a third of the 24 GiB machines this
/// tool is built for).
pub const DEFAULT_MAX_MEMORY_BYTES: u64 = 8 << 30;

/// Memory a synthesis of `points` points and `steps` time steps needs, bytes, bounding the
/// peak of either factor path (measured: 0.87 GB for 2 points × 800 000 steps on the Markov
/// path, 0.26 GB for 71 points × 12 000 steps on the dense one, each under this estimate):
/// the u and w records, the random phasors and the written text (80 bytes a point and step);
/// the 16 Chebyshev terms' sampled cosines (128 bytes a step); the larger of the dense path's
/// 16 spectral layers of every process (256 bytes a point and step) and the Markov chain's
/// states (256 bytes a step for each of at most 16 nodes in flight, plus the carried chain);
/// every thread's FFT work (48 bytes a step); the dense factor of the bins in flight; and a
/// margin of 25 %.
pub fn memory_estimate_bytes(points: usize, steps: usize) -> u64 {
    let (n, s) = (points as f64, steps as f64);
    let records_phasors_text = 80.0 * n * s;
    let cosines = 128.0 * s;
    let layers = (256.0 * n * s).max(256.0 * n.min(16.0) * s + 256.0 * s);
    let fft = 48.0 * s * worker_threads() as f64;
    let factor = 16.0 * (2.0 * n) * (2.0 * n) * 8.0 * 4.0;
    (1.25 * (records_phasors_text + cosines + layers + fft + factor)).min(u64::MAX as f64) as u64
}

fn worker_threads() -> usize {
    #[cfg(feature = "parallel")]
    {
        rayon::current_num_threads()
    }
    #[cfg(not(feature = "parallel"))]
    {
        1
    }
}

/// The synthesis points of a case: every node of a member, once, in member order.
pub fn points(model: &Model, site: &Site, speed: f64) -> Vec<SynthPoint> {
    let frame = &model.frame;
    let lat = 1 - frame.along_axis;
    let mut seen = vec![false; model.nodes.len()];
    let mut out = Vec::new();
    for m in &model.members {
        for &k in &m.nodes {
            if seen[k] {
                continue;
            }
            seen[k] = true;
            let p = model.nodes[k].position;
            let z = frame.height(&p);
            out.push(SynthPoint {
                node: k,
                lateral_m: p[lat],
                height_m: z,
                turbulence: site.point(z, speed),
                share: 1.0,
                member: None,
            });
        }
    }
    out
}

/// Synthesis points that integrate each node's load over its loaded length (app. A in the time
/// domain): a deck member along one lateral line gets, per node, `k` points evenly over the
/// node's interval between the midpoints to its neighbours (the deck ends' intervals end at the
/// end nodes, as App. A's loaded lengths do), each carrying 1/k of the node's load. With
/// a = c n_max/Ū (the larger of c_u, c_w across the wind, at the highest mode frequency
/// `n_max_hz`) and l the interval, k points average e^(−a|Δy|) over the interval low by about
/// (al/3)/k² against App. A's integral (Eq. A-1), so k is the larger of 2al (a sub-interval at
/// most half the coherence length) and √(al/3 / 10⁻²) (1 % of the interval's own term at the
/// highest mode frequency, much less at the lower ones that carry most of the response), 1 to
/// 8. A node whose interval takes one
/// point has it at the interval's centre, which is the node itself only between equal
/// elements. Members that are not such lines (pylons, stays, sagging or cambered lines, where
/// the synthesis would take the dense path) keep one point per node: `None`.
pub fn lumped_points(
    model: &Model,
    site: &Site,
    speed: f64,
    n_max_hz: f64,
) -> Option<Vec<SynthPoint>> {
    let CoherenceModel::Exponential { cu, cw } = site.coherence else {
        return None;
    };
    let c = cu[1].max(cw[1]);
    if !(c > 0.0 && n_max_hz > 0.0) || model.members.len() != 1 {
        return None;
    }
    let m = &model.members[0];
    if m.kind != MemberKind::Deck || m.nodes.len() < 2 {
        return None;
    }
    let frame = &model.frame;
    let lat = 1 - frame.along_axis;
    let pos: Vec<[f64; 3]> = m.nodes.iter().map(|k| model.nodes[*k].position).collect();
    let across = pos
        .iter()
        .all(|p| (p[frame.along_axis] - pos[0][frame.along_axis]).abs() < 1e-6);
    if !across {
        return None;
    }
    let mut order: Vec<usize> = (0..m.nodes.len()).collect();
    order.sort_by(|a, b| pos[*a][lat].total_cmp(&pos[*b][lat]));
    let s: Vec<f64> = order.iter().map(|&i| pos[i][lat]).collect();
    let zs: Vec<f64> = order.iter().map(|&i| frame.height(&pos[i])).collect();
    // A level or gently curved line (camber, sag), as the O(N) synthesis needs.
    if s.windows(2).any(|w| w[1] <= w[0])
        || (1..s.len()).any(|r| (zs[r] - zs[r - 1]).abs() > 0.1 * (s[r] - s[r - 1]))
    {
        return None;
    }
    // Heights along the line between the nodes (linear).
    let height_at = |y: f64| {
        let r = s.partition_point(|v| *v <= y).clamp(1, s.len() - 1);
        let t = ((y - s[r - 1]) / (s[r] - s[r - 1])).clamp(0.0, 1.0);
        zs[r - 1] + t * (zs[r] - zs[r - 1])
    };
    let mut out = Vec::new();
    for (r, &i) in order.iter().enumerate() {
        let k = m.nodes[i];
        let lo = if r == 0 {
            s[0]
        } else {
            0.5 * (s[r - 1] + s[r])
        };
        let hi = if r + 1 == s.len() {
            s[r]
        } else {
            0.5 * (s[r] + s[r + 1])
        };
        let a = c * n_max_hz / site.point(zs[r], speed).mean_speed;
        let al = a * (hi - lo);
        let parts = (2.0 * al)
            .max((al / 3.0 / 1e-2).sqrt())
            .ceil()
            .clamp(1.0, 8.0) as usize;
        for j in 0..parts {
            let y = lo + (hi - lo) * (j as f64 + 0.5) / parts as f64;
            let z = height_at(y);
            out.push(SynthPoint {
                node: k,
                lateral_m: y,
                height_m: z,
                turbulence: site.point(z, speed),
                share: 1.0 / parts as f64,
                member: Some(0),
            });
        }
    }
    Some(out)
}

/// One synthesis point per load node of the frequency domain (per member and node, in the
/// order of [`LoadState`] built with [`CoherencePath::Dense`]), each carrying its member's whole
/// loaded length: the points of [`synthesize_lumped`].
pub fn load_node_points(loads: &LoadState, model: &Model) -> Vec<SynthPoint> {
    let frame = &model.frame;
    let lat = 1 - frame.along_axis;
    loads
        .load_nodes()
        .iter()
        .enumerate()
        .map(|(a, ln)| {
            let p = model.nodes[ln.node].position;
            SynthPoint {
                node: ln.node,
                lateral_m: p[lat],
                height_m: frame.height(&p),
                turbulence: *loads.point_turbulence(a),
                share: 1.0,
                member: Some(ln.member),
            }
        })
        .collect()
}

/// App. A in time on any layout (ESDU coherence, pylons and stays, curved or inclined members,
/// profiles): u and w at every load node as the averages over its loaded length, synthesised
/// from the 2N × 2N bin covariance with the app. A coherences of the frequency domain
/// ([`dense::DenseTarget::lumped`]), so that the time-domain loads have the frequency domain's
/// load cross-spectra (Eq. 42-48, app. A) without sub-points (whose dense factor would grow with
/// the cube of their number). The nodal synthesis with point coherences is [`synthesize`].
pub fn synthesize_lumped(
    model: &Model,
    site: &Site,
    speed: f64,
    opt: &SynthOptions,
    max_bytes: u64,
    progress: impl FnMut(usize, usize),
) -> Result<Field, SynthError> {
    let zero = vec![0.0; model.nodes.len()];
    let loads = LoadState::with_lumping(
        model,
        site,
        speed,
        &zero,
        CoherencePath::Dense,
        LoadLumping::AppA,
    );
    let pts = load_node_points(&loads, model);
    synthesize_target(
        model,
        site,
        speed,
        opt,
        pts,
        Some(loads),
        max_bytes,
        progress,
    )
}

/// Whether the O(N) Markov factor applies: exponential coherence without an along-wind term,
/// every point on one line across the wind with distinct lateral positions and one set of
/// one-point spectra (one height, or a uniform profile), and the line level or gently curved
/// (|Δz| ≤ 0.1 |Δy| between lateral neighbours: a cambered or sagging deck; see
/// [`markov::Chain::new`]).
pub fn markov_applies(model: &Model, site: &Site, pts: &[SynthPoint]) -> bool {
    let CoherenceModel::Exponential { cu, cw } = site.coherence else {
        return false;
    };
    if pts.len() < 2 || cu[0] != 0.0 || cw[0] != 0.0 {
        return false;
    }
    let frame = &model.frame;
    let along = frame.along_axis;
    let p0 = model.nodes[pts[0].node].position;
    let same_spectra = |p: &SynthPoint| {
        let (a, b) = (&p.turbulence, &pts[0].turbulence);
        a.mean_speed == b.mean_speed
            && a.sigma_u == b.sigma_u
            && a.sigma_w == b.sigma_w
            && a.xlu == b.xlu
            && a.xlw == b.xlw
            && a.shape == b.shape
            && a.ustar == b.ustar
            && a.uw_cospectrum == b.uw_cospectrum
    };
    let one_line = pts.iter().all(|p| {
        let q = model.nodes[p.node].position;
        (q[along] - p0[along]).abs() < 1e-6 && same_spectra(p)
    });
    let deck_only = model.members.iter().all(|m| m.kind == MemberKind::Deck);
    let mut line: Vec<(f64, f64)> = pts.iter().map(|p| (p.lateral_m, p.height_m)).collect();
    line.sort_by(|a, b| a.0.total_cmp(&b.0));
    one_line
        && deck_only
        && line
            .windows(2)
            .all(|w| w[1].0 > w[0].0 && (w[1].1 - w[0].1).abs() <= 0.1 * (w[1].0 - w[0].0))
}

/// Synthesises u and w at the case's loaded nodes for reference speed `speed` (m/s).
/// `progress(done, total)` is called as the work proceeds.
pub fn synthesize(
    model: &Model,
    site: &Site,
    speed: f64,
    opt: &SynthOptions,
    progress: impl FnMut(usize, usize),
) -> Result<Field, SynthError> {
    synthesize_within(model, site, speed, opt, DEFAULT_MAX_MEMORY_BYTES, progress)
}

/// [`synthesize`] that refuses, before allocating, a field whose [`memory_estimate_bytes`]
/// exceeds `max_bytes`.
pub fn synthesize_within(
    model: &Model,
    site: &Site,
    speed: f64,
    opt: &SynthOptions,
    max_bytes: u64,
    progress: impl FnMut(usize, usize),
) -> Result<Field, SynthError> {
    synthesize_points(
        model,
        site,
        speed,
        opt,
        points(model, site, speed),
        max_bytes,
        progress,
    )
}

/// [`synthesize_within`] at the given points (e.g. [`lumped_points`]).
pub fn synthesize_points(
    model: &Model,
    site: &Site,
    speed: f64,
    opt: &SynthOptions,
    pts: Vec<SynthPoint>,
    max_bytes: u64,
    progress: impl FnMut(usize, usize),
) -> Result<Field, SynthError> {
    synthesize_target(model, site, speed, opt, pts, None, max_bytes, progress)
}

/// The synthesis at `pts` of point turbulence, or of the lumped turbulence of `lumped`'s load
/// nodes (then `pts` are [`load_node_points`] and the factor is dense).
#[allow(clippy::too_many_arguments)]
fn synthesize_target(
    model: &Model,
    site: &Site,
    speed: f64,
    opt: &SynthOptions,
    mut pts: Vec<SynthPoint>,
    lumped: Option<LoadState>,
    max_bytes: u64,
    mut progress: impl FnMut(usize, usize),
) -> Result<Field, SynthError> {
    if !(opt.duration_s.is_finite() && opt.duration_s > 0.0) {
        return Err(SynthError::Duration(opt.duration_s));
    }
    if !(opt.dt_s.is_finite() && opt.dt_s > 0.0) {
        return Err(SynthError::Step(opt.dt_s));
    }
    let steps_f = (opt.duration_s / opt.dt_s).round();
    if steps_f < 4.0 {
        return Err(SynthError::Step(opt.dt_s));
    }
    if pts.is_empty() {
        return Err(SynthError::NoPoints);
    }
    let bytes = memory_estimate_bytes(pts.len(), steps_f.min(1e18) as usize);
    if steps_f > 1e12 || bytes > max_bytes {
        return Err(SynthError::TooLarge {
            points: pts.len(),
            steps: steps_f.min(1e18) as usize,
            bytes,
            limit: max_bytes,
        });
    }
    let steps = steps_f as usize;
    if let Some(p) = pts
        .iter()
        .find(|p| !(p.turbulence.mean_speed >= 1e-3 && p.turbulence.mean_speed <= 1e3))
    {
        return Err(SynthError::Speed(p.turbulence.mean_speed));
    }
    let t = steps as f64 * opt.dt_s;
    // Bins up to the Nyquist frequency (the last one is left empty so nothing aliases).
    let bins = steps / 2;
    let markov =
        lumped.is_none() && opt.path == SynthPath::Auto && markov_applies(model, site, &pts);
    let lumped_path = lumped.is_some();
    if markov {
        pts.sort_by(|a, b| a.lateral_m.total_cmp(&b.lateral_m));
    }
    let phases = taylor::phasors(opt.seed, bins, 2 * pts.len());
    let (rows, repair) = if markov {
        let CoherenceModel::Exponential { cu, cw } = site.coherence else {
            unreachable!()
        };
        let chain = markov::Chain::new(&pts, cu, cw);
        chain.synthesize(bins, steps, t, &phases, &mut progress)
    } else {
        let d = match lumped {
            Some(l) => dense::DenseTarget::lumped(site, l),
            None => dense::DenseTarget::new(model, site, &pts, speed),
        };
        taylor::assemble_dense(
            2 * pts.len(),
            steps,
            bins,
            |l| d.factor(l, t),
            &phases,
            &mut progress,
        )
    };
    let n = pts.len();
    let mut u = Vec::with_capacity(n);
    let mut w = Vec::with_capacity(n);
    for (k, r) in rows.into_iter().enumerate() {
        if k % 2 == 0 {
            u.push(r);
        } else {
            w.push(r);
        }
    }
    Ok(Field {
        dt_s: opt.dt_s,
        report: SynthReport {
            seed: opt.seed,
            path: if markov {
                "markov"
            } else if lumped_path {
                "dense-app-a"
            } else {
                "dense"
            },
            points: n,
            steps,
            bins,
            taylor_terms: taylor::TERMS,
            repaired_bins: repair.count,
            max_repair: repair.max,
            worst_repair_hz: (repair.worst_bin as f64 + 0.5) / t,
        },
        points: pts,
        u,
        w,
    })
}

/// Repairs of non-positive-definite bins.
#[derive(Clone, Copy, Debug, Default)]
pub struct Repair {
    pub count: usize,
    pub max: f64,
    pub worst_bin: usize,
}

impl Repair {
    fn merge(&mut self, bin: usize, change: f64) {
        if change > 0.0 {
            self.count += 1;
            if change > self.max {
                self.max = change;
                self.worst_bin = bin;
            }
        }
    }
}
