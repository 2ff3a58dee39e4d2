//! The cross-check of the frequency domain by the time domain (issue 6, item 6): (a) buffeting
//! RMS of every output DOF against the frequency-domain value and its 95 % sampling interval,
//! (b) the flutter onset from damping identified on simulated free decays, (c) the vortex-induced
//! response simulated with the amplitude-dependent band-limited loads of [`super::vortex`]
//! against the frequency-domain fixed point. The time-domain side uses only `time/` (and the
//! section data of `viv::section`); the frequency-domain values come from `freq/` and
//! `viv::bridge` for the comparison.

use super::buffeting::{simulate_with_loads, LoadFilters};
use super::integrator::Discrete;
use super::statespace::{state_matrix, Fits};
use super::stats::{moments, welch_cross};
use super::synth::{
    lumped_points, markov_applies, points, synthesize, synthesize_lumped, synthesize_points,
    SynthOptions, SynthPath, DEFAULT_MAX_MEMORY_BYTES,
};
use super::vortex::{simulate as simulate_vortex, VortexOptions, VortexStart};
use crate::case::Case;
use crate::freq::flutter::pk_sweep;
use crate::freq::response::dof_stats;
use crate::freq::sweep::{buffeting_at, SweepOptions};
use crate::structure::lumping::LoadLumping;
use crate::viv::bridge::vortex_modes;
use crate::viv::Branch;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use serde::Serialize;
use std::f64::consts::PI;

/// One buffeting comparison.
#[derive(Clone, Debug, Serialize)]
pub struct RmsCheck {
    pub speed_m_s: f64,
    pub node: i64,
    pub dof: &'static str,
    pub frequency_domain: f64,
    /// The mean RMS a record of length T (about its own mean) has by the frequency domain:
    /// below σ when the record is not much longer than the correlation time
    /// ([`finite_record_rms`]).
    pub expected_record_rms: f64,
    /// Half-width of the interval of the mean of `records` record RMS values predicted by the
    /// frequency domain, at the Šidák level that keeps the family-wise error of the whole
    /// verification at 5 %; 0 for lines left out of the verdict.
    pub interval: f64,
    /// The start-up dropped from every record, s (3 decay times, at least 100 s).
    pub start_up_s: f64,
    /// The decay time 1/(ζω) of the lightest-damped mode at this speed, s.
    pub decay_time_s: f64,
    pub time_domain_mean: f64,
    /// Every record's RMS.
    pub records: Vec<f64>,
    /// Peak factors: the frequency domain's (Eq. 63 over one record) and the mean over the
    /// records of max|x − x̄|/σ (informative; no verdict).
    pub peak_factor_frequency_domain: f64,
    pub peak_factor_time_domain: f64,
    /// σ of the time-domain model itself: its transfer function (the state matrix with the
    /// rational forces, [`crate::time::statespace::Impedance`]) with the frequency domain's load
    /// spectra — what the records estimate before any synthesis or sampling error. Its
    /// difference from `frequency_domain` is the rational fit's share of any disagreement.
    pub time_domain_model: f64,
    /// Whether the line is judged (its DOF is among the plan's `judged_dofs`): a line left out
    /// is reported with its numbers, passes, and does not count in the Šidák level.
    pub judged: bool,
    /// The line's resolution: the smallest relative difference between the records' expected
    /// RMS and E σ̂ that it detects with probability [`RESOLUTION_POWER`] at the report's
    /// Šidák level ([`resolution`]); for a line left out, what it would resolve if judged.
    pub resolution: f64,
    pub pass: bool,
}

/// The probability with which a line detects a relative difference of its resolution.
pub const RESOLUTION_POWER: f64 = 0.8;

/// Φ⁻¹(0.8), the one-sided normal quantile of [`RESOLUTION_POWER`].
const Z_POWER: f64 = 0.841_621_233_572_914_3;

/// The resolution of a line (a relative difference): with the mean of the records' RMS normal
/// about E σ̂ (1 + δ) with standard error `se`, the two-sided test at the Šidák quantile `z`
/// finds δ with probability Φ(|δ| E σ̂/se − z) (the far tail left out); that is 0.8 at
/// |δ| = (z + Φ⁻¹(0.8)) se/E σ̂.
pub fn resolution(z: f64, se: f64, expected_record_rms: f64) -> f64 {
    if expected_record_rms > 0.0 {
        (z + Z_POWER) * se / expected_record_rms
    } else {
        f64::INFINITY
    }
}

/// Response spectra of one DOF at one speed: the Welch estimate averaged over the records and the
/// frequency-domain S_x(n) (one-sided, unit²/Hz).
#[derive(Clone, Debug, Serialize)]
pub struct SpectrumOverlay {
    pub speed_m_s: f64,
    pub node: i64,
    pub dof: &'static str,
    pub time_domain: Vec<(f64, f64)>,
    pub frequency_domain: Vec<(f64, f64)>,
}

/// The loads' part of the decomposition: one mode's buffeting load at one speed, the records'
/// variance in the band where the response takes its loads ([`load_band_hz`]) against the
/// frequency domain's ∫S_Q,ii dn over the band (Eq. 24-25, 42-48, App. A as the case lumps).
/// A difference here is the field's or the loads', before the structure; the "model" column of
/// the RMS lines is the fit's, and the resolution the sampling's.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct LoadCheck {
    pub speed_m_s: f64,
    /// 1-based.
    pub mode: usize,
    pub band_hz: (f64, f64),
    pub frequency_domain: f64,
    pub time_domain_mean: f64,
    /// The standard error of the records' mean (their scatter).
    pub standard_error: f64,
}

/// The flutter comparison.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct FlutterCheck {
    /// Whether check (b) was asked for.
    pub run: bool,
    pub frequency_domain_m_s: Option<f64>,
    /// (speed, identified damping ratio) of the flutter mode's free decays.
    pub decays: Vec<(f64, f64)>,
    pub time_domain_m_s: Option<f64>,
    pub pass: bool,
}

/// All checks.
#[derive(Clone, Debug, Serialize)]
pub struct Verification {
    pub seeds: Vec<u64>,
    pub record_s: f64,
    pub dt_s: f64,
    /// The weighted relative error of the modal fit ([`crate::time::modal_fit::ModalFit`])
    /// at every buffeting speed.
    pub rfa_errors: Vec<f64>,
    pub buffeting: Vec<RmsCheck>,
    /// The loads' part of the decomposition (informative; no verdict).
    pub loads: Vec<LoadCheck>,
    pub spectra: Vec<SpectrumOverlay>,
    pub flutter: FlutterCheck,
    /// Vortex lock-in (none when the case has no vortex data or the check was not asked for).
    pub vortex: Option<VortexVerification>,
    /// How the seeds and record length were chosen, when they were sized by [`resolve`].
    pub resolve: Option<ResolveChoice>,
}

impl Verification {
    pub fn pass(&self) -> bool {
        self.buffeting.iter().all(|c| c.pass)
            && self.flutter.pass
            && self
                .vortex
                .as_ref()
                .is_none_or(|v| v.checks.iter().all(|c| c.pass))
    }
}

/// One vortex lock-in comparison: a mode at a speed inside its lock-in band.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct VortexCheck {
    pub speed_m_s: f64,
    /// 1-based.
    pub mode: usize,
    pub frequency_hz: f64,
    /// σ_q of the frequency-domain fixed point (Eq. 86-91) on the section's branch.
    pub frequency_domain: f64,
    /// Every stable frequency-domain solution.
    pub stable_solutions: Vec<f64>,
    /// Mean over the records of the simulated σ_q, and every record's.
    pub time_domain_mean: f64,
    pub records: Vec<f64>,
    /// Half-width of the 95 % interval of the mean from the records' scatter (t-quantile).
    pub interval: f64,
    /// (time − frequency)/frequency.
    pub relative_error: f64,
    /// |relative error| ≤ 10 % (the tolerance).
    pub pass: bool,
    /// The same at the first output node, in the mode's larger deck DOF there (η in m or θ in
    /// rad): (node id, DOF, frequency domain, time domain mean) = |φ| × σ_q.
    pub at_node: Option<(i64, String, f64, f64)>,
}

/// The vortex lock-in check (c).
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct VortexVerification {
    pub record_s: f64,
    pub warmup_s: f64,
    pub tau_s: f64,
    pub start: VortexStart,
    pub checks: Vec<VortexCheck>,
    /// Running σ_q of the first seed per (speed, mode), once per period from t = 0, and that
    /// record's period, s.
    pub running: Vec<(f64, usize, f64, Vec<f64>)>,
}

/// What [`verify`] runs.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct VerifyPlan {
    /// Speeds of the buffeting check (a); empty: no check (a).
    pub buffeting_speeds: Vec<f64>,
    /// Run check (b).
    pub flutter: bool,
    /// Run check (c) when the case has vortex data; its speeds (`None`: up to 4 per mode across
    /// the lock-in band found on the case's wind speeds).
    pub vortex: bool,
    pub vortex_speeds: Option<Vec<f64>>,
    pub seeds: Vec<u64>,
    /// Buffeting record length (after 100 s dropped) and time step, s.
    pub record_s: f64,
    pub dt_s: f64,
    /// Vortex record length, s (after the warm-up of [`VortexOptions`]).
    pub vortex_record_s: f64,
    /// The DOFs (ξ, η, θ) whose buffeting lines are judged; the others are reported only.
    #[serde(default = "all_dofs")]
    pub judged_dofs: [bool; 3],
}

fn all_dofs() -> [bool; 3] {
    [true; 3]
}

/// The speeds of check (c): per mode, the case's wind speeds where the frequency-domain
/// response exceeds 5 % of that mode's largest, thinned to at most 4 spread over the band.
pub fn vortex_band_speeds(case: &Case) -> Vec<f64> {
    let speeds = &case.analysis.wind_speeds_m_s;
    let avg = case.analysis.averaging_time_s;
    let resp: Vec<Vec<f64>> = speeds
        .iter()
        .map(|&u| {
            vortex_modes(&case.model, &case.site, u, avg)
                .iter()
                .map(|m| m.sigma_q)
                .collect()
        })
        .collect();
    let mut out: Vec<f64> = Vec::new();
    for i in 0..case.model.modes.len() {
        let top = resp.iter().map(|r| r[i]).fold(0.0, f64::max);
        if top <= 0.0 {
            continue;
        }
        let band: Vec<f64> = speeds
            .iter()
            .zip(&resp)
            .filter(|(_, r)| r[i] > 0.05 * top)
            .map(|(u, _)| *u)
            .collect();
        let k = band.len().min(4);
        for j in 0..k {
            let idx = if k == 1 {
                0
            } else {
                j * (band.len() - 1) / (k - 1)
            };
            out.push(band[idx]);
        }
    }
    out.sort_by(f64::total_cmp);
    out.dedup();
    out
}

/// Check (c): at each speed, every mode with a frequency-domain response above 1 % of its
/// largest over `speeds` is simulated with each seed and compared (Eq. 78-91 in time and in
/// frequency).
pub fn vortex_check(
    case: &Case,
    speeds: &[f64],
    seeds: &[u64],
    record_s: f64,
    mut progress: impl FnMut(),
) -> Option<VortexVerification> {
    let model = &case.model;
    if !model.members.iter().any(|m| m.viv.is_some()) {
        return None;
    }
    let avg = case.analysis.averaging_time_s;
    let upper = model
        .members
        .iter()
        .filter_map(|m| m.viv.as_ref())
        .any(|s| s.branch == Branch::Upper);
    let start = if upper {
        VortexStart::Above
    } else {
        VortexStart::Rest
    };
    let fd: Vec<_> = speeds
        .iter()
        .map(|&u| vortex_modes(model, &case.site, u, avg))
        .collect();
    let top: Vec<f64> = (0..model.modes.len())
        .map(|i| fd.iter().map(|f| f[i].sigma_q).fold(0.0, f64::max))
        .collect();
    let mut out = VortexVerification {
        record_s,
        warmup_s: 0.0,
        tau_s: 0.0,
        start,
        checks: vec![],
        running: vec![],
    };
    for (&u, f) in speeds.iter().zip(&fd) {
        let mut recs: Vec<Vec<super::vortex::VortexRecord>> = Vec::new();
        for &s in seeds {
            let opt = VortexOptions {
                record_s,
                seed: s,
                start,
                ..Default::default()
            };
            recs.push(simulate_vortex(model, &case.site, u, &opt));
            progress();
        }
        for (k, r0) in recs[0].iter().enumerate() {
            let i = r0.mode - 1;
            let fm = &f[i];
            if top[i] <= 0.0 || fm.sigma_q < 0.01 * top[i] {
                continue;
            }
            out.warmup_s = out.warmup_s.max(r0.warmup_s);
            out.tau_s = out.tau_s.max(r0.tau_s);
            let records: Vec<f64> = recs.iter().map(|r| r[k].sigma_q).collect();
            let n = records.len() as f64;
            let mean = records.iter().sum::<f64>() / n;
            let sd = (records.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0))
                .sqrt();
            let rel = (mean - fm.sigma_q) / fm.sigma_q;
            out.running.push((
                u,
                r0.mode,
                1.0 / fm.frequency_hz, // the running σ is kept once per natural period
                r0.running.clone(),
            ));
            out.checks.push(VortexCheck {
                speed_m_s: u,
                mode: r0.mode,
                frequency_hz: fm.frequency_hz,
                frequency_domain: fm.sigma_q,
                stable_solutions: fm.stable_solutions.clone(),
                time_domain_mean: mean,
                records,
                interval: student_t95(seeds.len()) * sd / n.sqrt(),
                relative_error: rel,
                pass: rel.abs() <= 0.10,
                at_node: case.analysis.output_nodes.first().map(|&node| {
                    let phi = |d: usize| model.modes.shapes[(3 * node + d, i)].abs();
                    let d = if phi(2) > phi(1) { 2 } else { 1 };
                    (
                        model.nodes[node].id,
                        ["xi", "eta", "theta"][d].to_string(),
                        phi(d) * fm.sigma_q,
                        phi(d) * mean,
                    )
                }),
            });
        }
    }
    Some(out)
}

/// The family-wise error rate of a verification's RMS lines.
pub const FAMILY_ALPHA: f64 = 0.05;

/// The two-sided normal quantile z with P(|Z| > z) = 1 − (1 − `alpha`)^(1/`lines`) (Šidák): the
/// per-line level that keeps the probability of any false failure among `lines` independent
/// lines at `alpha`. By bisection on erfc (libm).
pub fn sidak_z(alpha: f64, lines: usize) -> f64 {
    let per_line = 1.0 - (1.0 - alpha).powf(1.0 / lines.max(1) as f64);
    let (mut lo, mut hi) = (0.0f64, 40.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if libm::erfc(mid / std::f64::consts::SQRT_2) > per_line {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The RMS of one record of length `t_s` about its own mean, for a stationary Gaussian process
/// with one-sided spectrum `s` on the grid `n_hz` (trapezoidal weights `w_hz`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FiniteRecord {
    /// E[σ̂], with E[σ̂²] = σ² − Var x̄ and Var(σ̂²) below ([`rms_of_gamma`]).
    pub mean: f64,
    /// Standard deviation of σ̂.
    pub sd: f64,
}

/// Finite-record statistics of the RMS about the record's own mean, s² = (1/T)∫x² − x̄², for
/// a stationary Gaussian process. With R(τ) = ∫S(n) cos 2πnτ dn and
/// g(t) = (1/T)∫₀ᵀ R(t − u) du = (C(t) + C(T − t))/T, C(t) = ∫₀ᵗ R:
/// Var x̄ = (1/T)∫₀ᵀ g, E s² = σ² − Var x̄,
/// Var s² = (4/T)∫₀ᵀ (1 − τ/T) R² dτ + 2 (Var x̄)² − (4/T)∫₀ᵀ g² dt
/// (the Isserlis expansion of the three terms). For T ≫ the correlation time these tend to
/// σ² and (1/T)∫S² dn, the long-record form.
///
/// R(τ) is not summed over the spectrum's own grid: a uniform background spacing δ makes that
/// sum periodic in τ with period 1/δ (1/0.002 Hz = 500 s, shorter than a 600 s record), and
/// its recurrence would count as correlation at lags the record holds. The spectrum is taken
/// as piecewise linear between its points (what the trapezoidal weights integrate), its energy
/// integrated exactly over cells of 1/(16 T) and R found by one FFT, at 8 points per period of
/// the highest frequency that holds energy (at most 2²³/16 lags).
pub fn finite_record_rms(n_hz: &[f64], w_hz: &[f64], s: &[f64], t_s: f64) -> FiniteRecord {
    let var: f64 = s.iter().zip(w_hz).map(|(a, w)| a * w).sum();
    if !(var > 0.0 && t_s > 0.0 && var.is_finite() && t_s.is_finite()) {
        return FiniteRecord { mean: 0.0, sd: 0.0 };
    }
    let mut pts: Vec<(f64, f64)> = n_hz
        .iter()
        .copied()
        .zip(s.iter().copied())
        .filter(|(n, a)| n.is_finite() && a.is_finite())
        .map(|(n, a)| (n, a.max(0.0)))
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    // The highest frequency that carries energy (the rest changes nothing at 1e-9).
    let f_top = n_hz
        .iter()
        .zip(s.iter().zip(w_hz))
        .filter(|(_, (a, w))| *a * *w > 1e-10 * var)
        .map(|(n, _)| *n)
        .fold(0.0, f64::max)
        .max(1e-9);
    let delta = 1.0 / (16.0 * t_s);
    // A multiple of 16, so that the lag step 1/(Lδ) = 16 T/L puts a lag on T.
    let len = 16
        * crate::numeric::smooth_len(
            ((8.0 * f_top / delta).ceil().min(8.4e6) as usize)
                .max(2 * ((f_top / delta).ceil().min(4.2e6) as usize) + 2)
                .max(16 * 1024)
                .div_ceil(16),
        );
    let kmax = ((f_top / delta).ceil() as usize + 1).min(len / 2);
    // F(n) = ∫ S_lin from the first point to n, at the cell edges (k ± ½)δ, by one walk.
    let mut energy = vec![Complex64::new(0.0, 0.0); len];
    {
        let mut seg = 0usize; // the segment [pts[seg], pts[seg + 1]] holding the walk
        let mut acc = 0.0; // ∫ up to pts[seg]
        let integral_to = |x: f64, seg: &mut usize, acc: &mut f64| -> f64 {
            if pts.len() < 2 || x <= pts[0].0 {
                return 0.0;
            }
            while *seg + 1 < pts.len() && pts[*seg + 1].0 <= x {
                let (a, b) = (pts[*seg], pts[*seg + 1]);
                *acc += 0.5 * (a.1 + b.1) * (b.0 - a.0);
                *seg += 1;
            }
            if *seg + 1 >= pts.len() {
                return *acc;
            }
            let (a, b) = (pts[*seg], pts[*seg + 1]);
            let h = x - a.0;
            let slope = if b.0 > a.0 {
                (b.1 - a.1) / (b.0 - a.0)
            } else {
                0.0
            };
            *acc + h * (a.1 + 0.5 * slope * h)
        };
        let mut prev = 0.0;
        for (k, e) in energy.iter_mut().enumerate().take(kmax + 1) {
            let edge = (k as f64 + 0.5) * delta;
            let f = integral_to(edge, &mut seg, &mut acc);
            *e = Complex64::new(f - prev, 0.0);
            prev = f;
        }
        // Whatever lies above the last cell (below 1e-10 of σ² a point) goes into it, so that
        // R(0) is the spectrum's σ².
        let total: f64 = energy.iter().map(|e| e.re).sum();
        if total > 0.0 {
            let scale = var / total;
            for e in energy.iter_mut().take(kmax + 1) {
                e.re *= scale;
            }
        }
    }
    crate::numeric::fftplan::forward(len).process(&mut energy);
    // R(jh) = Σ_k E_k cos(2π k δ j h), h = 1/(L δ): the real part of the forward transform.
    let nt = len / 16;
    let h = t_s / nt as f64; // = 1/(L δ)
    let r: Vec<f64> = energy[..=nt].iter().map(|e| e.re).collect();
    // C(t) by the trapezoidal rule.
    let mut c = vec![0.0; nt + 1];
    for k in 1..=nt {
        c[k] = c[k - 1] + 0.5 * h * (r[k - 1] + r[k]);
    }
    let trap = |f: &dyn Fn(usize) -> f64| {
        (0..=nt)
            .map(|k| f(k) * if k == 0 || k == nt { 0.5 } else { 1.0 })
            .sum::<f64>()
            * h
    };
    let g = |k: usize| (c[k] + c[nt - k]) / t_s;
    let var_mean = (trap(&|k| g(k)) / t_s).clamp(0.0, var);
    let a = 4.0 / t_s * trap(&|k| (1.0 - k as f64 * h / t_s) * r[k] * r[k]);
    let cov = 4.0 / t_s * trap(&|k| g(k) * g(k));
    let var_s2 = (a + 2.0 * var_mean * var_mean - cov).max(0.0);
    rms_of_gamma(var - var_mean, var_s2)
}

/// Mean and standard deviation of √X for X ≥ 0 with mean `m` and variance `v`, X taken as a
/// Gamma variable (a scaled χ², exact for a sum of squared Gaussians): shape k = m²/v,
/// E√X = √(v/m) Γ(k + ½)/Γ(k), Var √X = m − (E√X)².
pub fn rms_of_gamma(m: f64, v: f64) -> FiniteRecord {
    if !(m > 0.0) {
        return FiniteRecord { mean: 0.0, sd: 0.0 };
    }
    if !(v > 0.0) || m * m / v > 1e8 {
        // Effectively no scatter.
        return FiniteRecord {
            mean: m.sqrt(),
            sd: (v.max(0.0)).sqrt() / (2.0 * m.sqrt()),
        };
    }
    let k = m * m / v;
    let mean = (v / m).sqrt() * (libm::lgamma(k + 0.5) - libm::lgamma(k)).exp();
    FiniteRecord {
        mean,
        sd: (m - mean * mean).max(0.0).sqrt(),
    }
}

/// The two-sided 95 % quantile of Student's t with k − 1 degrees of freedom (k records).
fn student_t95(k: usize) -> f64 {
    const T: [f64; 10] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
    ];
    match k {
        0 | 1 => f64::INFINITY,
        k if k - 2 < T.len() => T[k - 2],
        k if k <= 31 => 2.045,
        _ => 1.96,
    }
}

/// Damping ratio identified from a free decay of mode `mode` at `speed`: the slope of ln of the
/// successive positive peaks of its modal coordinate, divided by the peak-spacing frequency.
pub fn free_decay_damping(case: &Case, fits: &Fits, speed: f64, mode: usize, periods: f64) -> f64 {
    let a = state_matrix(&case.model, &case.site, speed, fits);
    let n = a.nrows();
    let w = case.model.modes.omega(mode);
    let dt = 2.0 * PI / w / 40.0;
    let d = Discrete::new(&a, &DMatrix::zeros(n, 1), dt);
    let mut z = DVector::zeros(n);
    z[mode] = 1.0;
    let zero = DVector::zeros(1);
    let steps = (periods * 40.0) as usize;
    let mut x = Vec::with_capacity(steps);
    for _ in 0..steps {
        z = d.step(&z, &zero, &zero);
        x.push(z[mode]);
    }
    // Peaks after the first two periods (the other modes' transients).
    let peaks: Vec<(f64, f64)> = (81..x.len() - 1)
        .filter(|&i| x[i] > x[i - 1] && x[i] >= x[i + 1] && x[i] > 0.0)
        .map(|i| (i as f64 * dt, x[i].ln()))
        .collect();
    if peaks.len() < 3 {
        return f64::NAN;
    }
    let np = peaks.len() as f64;
    let (mt, my) = (
        peaks.iter().map(|p| p.0).sum::<f64>() / np,
        peaks.iter().map(|p| p.1).sum::<f64>() / np,
    );
    let slope = peaks.iter().map(|p| (p.0 - mt) * (p.1 - my)).sum::<f64>()
        / peaks.iter().map(|p| (p.0 - mt).powi(2)).sum::<f64>();
    let wd = 2.0 * PI * (np - 1.0) / (peaks[peaks.len() - 1].0 - peaks[0].0);
    -slope / wd
}

/// Lags of the rational fits the time domain's self-excited forces use (per node group; the
/// state carries M states per lag).
pub const VERIFY_LAGS: usize = 4;

/// What every part of a verification shares: the case the frequency domain is evaluated on
/// (whole band, fixed grid) and the speeds of check (c); the rational fits belong to each speed
/// ([`SpeedSetup::fits`]). Built once by
/// [`setup`]; a distributed campaign builds it on every worker from the same case and plan,
/// and gets the same numbers.
pub struct VerifySetup {
    /// The frequency-domain case: the band widened to what a record resolves, the fixed grid
    /// (the finite-record statistics sum R(τ) over it up to τ = T, which needs spacings below
    /// 1/T everywhere).
    pub frequency_case: Case,
    pub vortex_speeds: Vec<f64>,
    pub top_speed_m_s: f64,
}

/// The shared part of a verification of `case` by `plan`.
pub fn setup(case: &Case, plan: &VerifyPlan) -> VerifySetup {
    let has_viv = case.model.members.iter().any(|m| m.viv.is_some());
    let vortex_speeds = if plan.vortex && has_viv {
        plan.vortex_speeds
            .clone()
            .unwrap_or_else(|| vortex_band_speeds(case))
    } else {
        vec![]
    };
    let top = plan
        .buffeting_speeds
        .iter()
        .cloned()
        .fold(0.0, f64::max)
        .max(case.analysis.wind_speeds_m_s.last().copied().unwrap_or(0.0));
    let mut fc = case.clone();
    fc.analysis.frequency_min_hz = fc.analysis.frequency_min_hz.min(0.05 / plan.record_s);
    fc.analysis.frequency_max_hz = fc.analysis.frequency_max_hz.max(0.3 / plan.dt_s);
    fc.analysis.frequency_grid = crate::case::FrequencyGrid::Fixed;
    VerifySetup {
        frequency_case: fc,
        vortex_speeds,
        top_speed_m_s: top,
    }
}

/// The time-domain settings of one buffeting speed: the in-wind modes (p-k, Eq. 17-20), the
/// decay time τ = 1/(ζω) of the lightest-damped mode and the start-up dropped from every record
/// (3τ, at least 100 s, which leaves the variance within e^(−6) ≈ 0.25 % of its stationary
/// value). `None` at or past flutter: no stationary buffeting.
#[derive(Clone, Debug)]
pub struct SpeedSetup {
    pub speed_m_s: f64,
    pub inwind: Vec<(f64, f64)>,
    pub decay_time_s: f64,
    pub start_up_s: f64,
    /// The rational fits the records at this speed use: the modal fit of this speed
    /// ([`crate::time::modal_fit`], weighted by `inwind`), the section fits beside it.
    pub fits: Fits,
    /// The load filters of this speed's records, built by the first record and shared by the
    /// others (a memo: every record gets the filters it would build itself).
    pub load_filters: std::sync::Arc<std::sync::Mutex<Option<std::sync::Arc<LoadFilters>>>>,
}

impl SpeedSetup {
    /// The load filters of `field` (a record at this speed), built once and shared.
    pub fn filters_for(
        &self,
        case: &Case,
        field: &super::synth::Field,
    ) -> std::sync::Arc<LoadFilters> {
        let mut memo = self.load_filters.lock().unwrap_or_else(|e| e.into_inner());
        match memo.as_ref() {
            Some(f) if f.matches(&case.model, &case.site, field) => f.clone(),
            _ => {
                let f = std::sync::Arc::new(LoadFilters::new(&case.model, &case.site, field));
                *memo = Some(f.clone());
                f
            }
        }
    }
}

/// The in-wind modes (frequency Hz, damping ratio) of `case` at speed `u` (m/s) by p-k
/// (Eq. 17-20).
pub fn inwind_at(case: &Case, u: f64) -> Vec<(f64, f64)> {
    let (pk, _) = pk_sweep(
        &case.model,
        &case.site,
        &[u],
        crate::freq::sweep::PK_STEP_M_S,
        |_| (),
    );
    (0..case.model.modes.len())
        .map(|i| (pk.frequency_hz[0][i], pk.damping[0][i]))
        .collect()
}

/// [`SpeedSetup`] at speed `u`, m/s.
pub fn speed_setup(case: &Case, u: f64) -> Option<SpeedSetup> {
    let inwind = inwind_at(case, u);
    if inwind.iter().any(|x| x.1 <= 0.0) {
        return None;
    }
    let tau = inwind
        .iter()
        .map(|(f, z)| 1.0 / (z * 2.0 * PI * f))
        .filter(|t| t.is_finite())
        .fold(0.0, f64::max);
    let fits = Fits::at_speed(&case.model, &case.site, u, &inwind, VERIFY_LAGS);
    Some(SpeedSetup {
        speed_m_s: u,
        inwind,
        decay_time_s: tau,
        start_up_s: (3.0 * tau).max(100.0),
        fits,
        load_filters: Default::default(),
    })
}

/// The start-up a record drops (s): at least `start_up_s`, lengthened by the few steps (well
/// under 1 % of the record at the step counts of a verification) that give the whole record,
/// start-up and `record_s`, a 7-smooth number of steps of `dt_s` ([`crate::numeric::smooth_len`]): its synthesis and admittance filters then
/// take mixed-radix FFTs instead of Bluestein's (2-3× faster for a step count with a large prime
/// factor). Only the dropped part grows; the judged record keeps its length.
pub fn smooth_start_up(start_up_s: f64, record_s: f64, dt_s: f64) -> f64 {
    let steps = ((start_up_s + record_s) / dt_s).round();
    if !(steps.is_finite() && steps >= 1.0 && steps < 1e12) {
        return start_up_s;
    }
    let smooth = crate::numeric::smooth_len(steps as usize) as f64;
    start_up_s + (smooth - steps) * dt_s
}

/// What one buffeting record gives: per output DOF (node-major ξ, η, θ) its RMS about its own
/// mean and its peak factor max|x − x̄|/σ, and the Welch spectra of the first output node's
/// three DOFs. `ok` is false when the field could not be synthesised (the record is left out,
/// as the serial run leaves it out).
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct RecordStats {
    pub speed_m_s: f64,
    pub seed: u64,
    pub ok: bool,
    pub rms: Vec<f64>,
    pub peak_factor: Vec<f64>,
    /// (frequency Hz, one-sided S_x) of ξ, η, θ at the first output node.
    pub welch: Vec<Vec<(f64, f64)>>,
    /// Per mode, the variance of the record's modal load Q_i in the band of
    /// [`load_band_hz`] (after the start-up, its periodogram summed over the band, the
    /// integrator's hold compensation divided out): what the frequency domain's ∫S_Q,ii dn over
    /// the band predicts.
    #[serde(default)]
    pub load_band_variance: Vec<f64>,
}

/// The band of the loads' check at a speed: from half the lowest to 1.5 × the highest in-wind
/// frequency (Hz), where the response takes its loads.
pub fn load_band_hz(sp: &SpeedSetup) -> (f64, f64) {
    let lo = sp.inwind.iter().map(|m| m.0).fold(f64::INFINITY, f64::min);
    let hi = sp.inwind.iter().map(|m| m.0).fold(0.0, f64::max);
    (0.5 * lo, 1.5 * hi)
}

/// The variance of `x` in the band `band` (Hz) at the step `dt_s`: its one-sided periodogram
/// 2|X_k|²/N² summed over the bins in the band, each divided by the hold compensation² of its
/// frequency (so that hold-compensated loads read as the sampled loads).
fn band_variance(x: &[f64], dt_s: f64, band: (f64, f64)) -> f64 {
    let n = x.len();
    if n < 4 {
        return 0.0;
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let mut buf: Vec<Complex64> = x.iter().map(|v| Complex64::new(v - mean, 0.0)).collect();
    crate::numeric::fftplan::forward(n).process(&mut buf);
    let mut acc = 0.0;
    for (k, v) in buf.iter().enumerate().take(n / 2).skip(1) {
        let f = k as f64 / (n as f64 * dt_s);
        if f >= band.0 && f < band.1 {
            let c = super::integrator::hold_compensation(k as f64 / n as f64);
            acc += 2.0 * v.norm_sqr() / (n as f64 * n as f64) / (c * c);
        }
    }
    acc
}

/// One seeded buffeting record of check (a) at the speed of `sp`: the field synthesised
/// (Eq. 42-48; at sub-points of the loaded lengths where the case lumps by App. A), the loads of
/// Eq. 24-25 with Roger's self-excited forces, exact integration, the start-up dropped.
/// Independent of every other record: the unit of work of a distributed campaign.
pub fn buffeting_record(case: &Case, sp: &SpeedSetup, seed: u64, plan: &VerifyPlan) -> RecordStats {
    let model = &case.model;
    let m = model.modes.len();
    let (u, record_s, dt_s) = (sp.speed_m_s, plan.record_s, plan.dt_s);
    let drop_s = smooth_start_up(sp.start_up_s, record_s, dt_s);
    let no = case.analysis.output_nodes.len();
    let seg = ((record_s / dt_s) as usize / 8).max(64);
    let mut out = RecordStats {
        speed_m_s: u,
        seed,
        ok: false,
        rms: Vec::with_capacity(3 * no),
        peak_factor: Vec::with_capacity(3 * no),
        welch: Vec::new(),
        load_band_variance: Vec::new(),
    };
    let opt = SynthOptions {
        duration_s: record_s + drop_s,
        dt_s,
        seed,
        path: SynthPath::Auto,
    };
    // App. A sub-points where the deck takes them ([`app_a_points`]). Elsewhere (ESDU
    // coherence, pylons and stays, lines the O(N) factor does not take) the lumped turbulence
    // of every load node is synthesised with the app. A coherences, unless the nodal field
    // would take the O(N) factor anyway.
    let app_a = case.analysis.load_lumping == LoadLumping::AppA;
    let sub = app_a_points(case, u);
    let nodal_markov = || markov_applies(model, &case.site, &points(model, &case.site, u));
    let field = match sub {
        Some(pts) => synthesize_points(
            model,
            &case.site,
            u,
            &opt,
            pts,
            DEFAULT_MAX_MEMORY_BYTES,
            |_, _| (),
        ),
        None if app_a && !nodal_markov() => synthesize_lumped(
            model,
            &case.site,
            u,
            &opt,
            DEFAULT_MAX_MEMORY_BYTES,
            |_, _| (),
        ),
        None => synthesize(model, &case.site, u, &opt, |_, _| ()),
    };
    let Ok(field) = field else {
        return out;
    };
    out.ok = true;
    let filters = sp.filters_for(case, &field);
    let (q, loads) = simulate_with_loads(model, &case.site, u, &sp.fits, &field, &filters);
    let skip = (drop_s / dt_s) as usize;
    let band = load_band_hz(sp);
    out.load_band_variance = loads
        .iter()
        .map(|l| band_variance(&l[skip.min(l.len())..], dt_s, band))
        .collect();
    for (k, &node) in case.analysis.output_nodes.iter().enumerate() {
        for d in 0..3 {
            let x: Vec<f64> = (skip..q[0].len())
                .map(|t| {
                    (0..m)
                        .map(|i| model.modes.shapes[(3 * node + d, i)] * q[i][t])
                        .sum()
                })
                .collect();
            let mo = moments(&x);
            let sd = mo[1].sqrt();
            out.rms.push(sd);
            let peak = x.iter().map(|v| (v - mo[0]).abs()).fold(0.0, f64::max);
            out.peak_factor.push(if sd > 0.0 { peak / sd } else { 0.0 });
            if k == 0 {
                let (fr, sx) = welch_cross(&x, &x, dt_s, seg);
                out.welch
                    .push(fr.into_iter().zip(sx.iter().map(|c| c.re)).collect());
            }
        }
    }
    out
}

/// The modal displacement covariance (M × M) of the time-domain model at speed `u`: its
/// transfer function ([`crate::time::statespace::Impedance`] of `fits`) with the load spectra
/// of `case` (Eq. 24-25, 42-48, App. A as the case lumps) on the grid `g` (Eq. 57).
pub fn time_domain_model_covariance(
    case: &Case,
    u: f64,
    twist: &[f64],
    fits: &Fits,
    g: &crate::freq::grid::Grid,
) -> DMatrix<f64> {
    let model = &case.model;
    let loads = crate::freq::loads::LoadState::with_lumping(
        model,
        &case.site,
        u,
        twist,
        crate::freq::loads::CoherencePath::Fast,
        case.analysis.load_lumping,
    );
    let imp = crate::time::statespace::Impedance::new(model, &case.site, u, fits);
    let make = || |w: f64, out: &mut DMatrix<num_complex::Complex64>| imp.at(w, out);
    let b = crate::freq::response::buffeting_with(&loads, &make, &model.modes.shapes, g, &[]);
    let [c, ..] = b.cov;
    c
}

/// One buffeting line as the frequency domain predicts it, before any record: the speed, the
/// output node (index into `analysis.output_nodes`) and DOF, σ and the peak factor (Eq. 57-63),
/// and the response spectrum on its grid (for the finite-record statistics of any record
/// length, [`finite_record_rms`]).
#[derive(Clone, Debug)]
pub struct LinePrediction {
    pub speed_m_s: f64,
    /// Index of the speed in the plan's `buffeting_speeds`.
    pub speed_index: usize,
    pub output: usize,
    pub dof: usize,
    pub sigma: f64,
    pub peak_factor: f64,
    /// σ of the time-domain model (its transfer function with the frequency domain's load
    /// spectra); 0 when not asked for.
    pub model_sigma: f64,
    pub n_hz: std::sync::Arc<Vec<f64>>,
    pub w_hz: std::sync::Arc<Vec<f64>>,
    pub spectrum: Vec<f64>,
    pub judged: bool,
}

impl LinePrediction {
    /// "eta at node 36, 60 m/s".
    pub fn label(&self, case: &Case) -> String {
        format!(
            "{} at node {}, {} m/s",
            ["xi", "eta", "theta"][self.dof],
            case.model.nodes[case.analysis.output_nodes[self.output]].id,
            self.speed_m_s
        )
    }

    /// The finite-record statistics of one record of `record_s` seconds (after its start-up).
    pub fn record(&self, record_s: f64) -> FiniteRecord {
        finite_record_rms(&self.n_hz, &self.w_hz, &self.spectrum, record_s)
    }
}

/// Every buffeting line of `plan` as the frequency domain predicts it (speeds at or past
/// flutter, `None` in `setups`, and DOFs with σ = 0 have none), in the report's order: speed,
/// output node, ξ η θ. `with_model`: also the σ of the time-domain model of each speed.
pub fn predict_lines(
    case: &Case,
    vs: &VerifySetup,
    plan: &VerifyPlan,
    setups: &[Option<SpeedSetup>],
    with_model: bool,
) -> Vec<LinePrediction> {
    let model = &case.model;
    let m = model.modes.len();
    assert_eq!(
        setups.len(),
        plan.buffeting_speeds.len(),
        "one setup per speed"
    );
    let mut out = Vec::new();
    for (si, (&u, sp)) in plan.buffeting_speeds.iter().zip(setups).enumerate() {
        let Some(sp) = sp else {
            continue; // at or past flutter: no stationary buffeting
        };
        let twist = vec![0.0; model.nodes.len()];
        let (g, b) = buffeting_at(
            &vs.frequency_case,
            u,
            &twist,
            &sp.inwind,
            &SweepOptions::default(),
        );
        let model_cov = with_model
            .then(|| time_domain_model_covariance(&vs.frequency_case, u, &twist, &sp.fits, &g));
        let n_hz = std::sync::Arc::new(g.n_hz.clone());
        let w_hz = std::sync::Arc::new(g.weight_hz.clone());
        for (k, &node) in case.analysis.output_nodes.iter().enumerate() {
            for d in 0..3 {
                let phi: Vec<f64> = model
                    .modes
                    .shapes
                    .row(3 * node + d)
                    .iter()
                    .copied()
                    .collect();
                let st = dof_stats(&phi, &b.cov, plan.record_s);
                let sf = st.rms[0];
                if sf <= 0.0 {
                    continue;
                }
                let model_sigma = model_cov.as_ref().map_or(0.0, |mc| {
                    (phi.iter().enumerate())
                        .map(|(i, pi)| (0..m).map(|j| pi * mc[(i, j)] * phi[j]).sum::<f64>())
                        .sum::<f64>()
                        .max(0.0)
                        .sqrt()
                });
                out.push(LinePrediction {
                    speed_m_s: u,
                    speed_index: si,
                    output: k,
                    dof: d,
                    sigma: sf,
                    peak_factor: st.peak_factor[0],
                    model_sigma,
                    n_hz: n_hz.clone(),
                    w_hz: w_hz.clone(),
                    spectrum: b.spectra[3 * k + d].clone(),
                    judged: plan.judged_dofs[d],
                });
            }
        }
    }
    out
}

/// Check (a) from its records: at every speed of the plan, the frequency-domain σ, the
/// expected record RMS and its spread (finite-record statistics), the records' mean and the
/// verdict at the Šidák level of the whole family of judged lines, and every line's
/// [`resolution`]. `records` may come in any order and from anywhere (a distributed campaign);
/// they are taken in the plan's seed order, so the result is the serial run's to the last bit.
///
/// `setups`: [`speed_setups`] of the plan (one per buffeting speed, in the plan's order).
pub fn buffeting_check(
    case: &Case,
    vs: &VerifySetup,
    plan: &VerifyPlan,
    setups: &[Option<SpeedSetup>],
    records: &[RecordStats],
) -> (Vec<RmsCheck>, Vec<SpectrumOverlay>, Vec<f64>) {
    let model = &case.model;
    let seeds = &plan.seeds[..];
    let record_s = plan.record_s;
    let no = case.analysis.output_nodes.len();
    let lines = predict_lines(case, vs, plan, setups, true);
    let fit_errors: Vec<f64> = setups
        .iter()
        .flatten()
        .filter_map(|sp| sp.fits.modal.as_ref().map(|mf| mf.error))
        .collect();
    // The records of every speed, in the plan's seed order.
    let per_speed: Vec<(Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<Vec<(f64, f64)>>)> = plan
        .buffeting_speeds
        .iter()
        .map(|&u| {
            let mut td: Vec<Vec<f64>> = vec![Vec::new(); 3 * no];
            let mut pf: Vec<Vec<f64>> = vec![Vec::new(); 3 * no];
            let mut welch: Vec<Vec<(f64, f64)>> = vec![Vec::new(); 3 * no];
            for &s in seeds {
                let Some(r) = records
                    .iter()
                    .find(|r| r.seed == s && r.speed_m_s.to_bits() == u.to_bits())
                else {
                    continue;
                };
                if !r.ok {
                    continue;
                }
                for j in 0..3 * no {
                    td[j].push(r.rms[j]);
                    pf[j].push(r.peak_factor[j]);
                }
                for (d, sx) in r.welch.iter().enumerate() {
                    let w = &mut welch[d];
                    if w.is_empty() {
                        *w = sx.iter().map(|(f, _)| (*f, 0.0)).collect();
                    }
                    for (a, b) in w.iter_mut().zip(sx) {
                        a.1 += b.1 / seeds.len() as f64;
                    }
                }
            }
            (td, pf, welch)
        })
        .collect();
    let mut buffeting = Vec::new();
    let mut spectra = Vec::new();
    let mut ses = Vec::new();
    for line in &lines {
        let (td, pf, welch) = &per_speed[line.speed_index];
        let sp = setups[line.speed_index]
            .as_ref()
            .expect("a line has a setup");
        let j = 3 * line.output + line.dof;
        // What one record of length T gives: the mean and the spread of its RMS about its own
        // mean, from the spectrum (finite-record statistics, exact for a Gaussian process at
        // any T against the correlation time).
        let fr = line.record(record_s);
        let se = fr.sd / (seeds.len() as f64).sqrt();
        let rec = td[j].clone();
        let mean = rec.iter().sum::<f64>() / rec.len().max(1) as f64;
        ses.push(se);
        let node = case.analysis.output_nodes[line.output];
        buffeting.push(RmsCheck {
            speed_m_s: line.speed_m_s,
            node: model.nodes[node].id,
            dof: ["xi", "eta", "theta"][line.dof],
            frequency_domain: line.sigma,
            expected_record_rms: fr.mean,
            interval: 0.0,
            start_up_s: smooth_start_up(sp.start_up_s, record_s, plan.dt_s),
            decay_time_s: sp.decay_time_s,
            time_domain_mean: mean,
            records: rec,
            peak_factor_frequency_domain: line.peak_factor,
            peak_factor_time_domain: pf[j].iter().sum::<f64>() / pf[j].len().max(1) as f64,
            time_domain_model: line.model_sigma,
            judged: line.judged,
            resolution: 0.0,
            pass: false,
        });
        if line.output == 0 {
            spectra.push(SpectrumOverlay {
                speed_m_s: line.speed_m_s,
                node: model.nodes[node].id,
                dof: ["xi", "eta", "theta"][line.dof],
                time_domain: welch[j].clone(),
                frequency_domain: line
                    .n_hz
                    .iter()
                    .copied()
                    .zip(line.spectrum.iter().copied())
                    .collect(),
            });
        }
    }
    // Family-wise control: with L judged lines, each interval is the two-sided Šidák quantile
    // at 1 − (1 − 0.05)^(1/L), so that a verification whose records agree with the frequency
    // domain fails by chance in at most one run in twenty, however many lines it has.
    let judged = buffeting.iter().filter(|r| r.judged).count();
    let z = sidak_z(FAMILY_ALPHA, judged.max(1));
    for (r, se) in buffeting.iter_mut().zip(&ses) {
        r.resolution = resolution(z, *se, r.expected_record_rms);
        if r.judged {
            r.interval = z * se;
            r.pass = (r.time_domain_mean - r.expected_record_rms).abs() <= r.interval;
        } else {
            r.pass = true;
        }
    }
    (buffeting, spectra, fit_errors)
}

/// The loads' part of the decomposition ([`LoadCheck`]) from the records, at every stationary
/// speed of the plan, for every mode: ∫S_Q,ii dn by the midpoint rule on 400 points of the band.
pub fn load_check(
    vs: &VerifySetup,
    plan: &VerifyPlan,
    setups: &[Option<SpeedSetup>],
    records: &[RecordStats],
) -> Vec<LoadCheck> {
    let case = &vs.frequency_case;
    let model = &case.model;
    let m = model.modes.len();
    let mut out = Vec::new();
    for (&u, sp) in plan.buffeting_speeds.iter().zip(setups) {
        let Some(sp) = sp else { continue };
        let recs: Vec<&RecordStats> = plan
            .seeds
            .iter()
            .filter_map(|&s| {
                records.iter().find(|r| {
                    r.seed == s
                        && r.speed_m_s.to_bits() == u.to_bits()
                        && r.ok
                        && r.load_band_variance.len() == m
                })
            })
            .collect();
        if recs.is_empty() {
            continue;
        }
        let band = load_band_hz(sp);
        let twist = vec![0.0; model.nodes.len()];
        let loads = crate::freq::loads::LoadState::with_lumping(
            model,
            &case.site,
            u,
            &twist,
            crate::freq::loads::CoherencePath::Fast,
            case.analysis.load_lumping,
        );
        let mut ws = loads.workspace();
        let mut sq = DMatrix::<Complex64>::zeros(m, m);
        let nf = 400;
        let dn = (band.1 - band.0) / nf as f64;
        let mut fd = vec![0.0; m];
        for k in 0..nf {
            loads.modal_spectrum(band.0 + (k as f64 + 0.5) * dn, &mut ws, &mut sq);
            for (i, v) in fd.iter_mut().enumerate() {
                *v += sq[(i, i)].re * dn;
            }
        }
        let n = recs.len() as f64;
        for (i, f) in fd.iter().enumerate() {
            if !(*f > 0.0 && f.is_finite()) {
                continue; // a mode the buffeting loads do not reach
            }
            let x: Vec<f64> = recs.iter().map(|r| r.load_band_variance[i]).collect();
            let mean = x.iter().sum::<f64>() / n;
            let sd =
                (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
            out.push(LoadCheck {
                speed_m_s: u,
                mode: i + 1,
                band_hz: band,
                frequency_domain: *f,
                time_domain_mean: mean,
                standard_error: sd / n.sqrt(),
            });
        }
    }
    out
}

/// Fewest records per speed [`resolve`] chooses: the verdict takes the mean of the records'
/// RMS as normal, which for RMS values of a few independent records is close enough from about
/// eight on.
pub const MIN_RESOLVE_SEEDS: usize = 8;

/// The limits within which [`resolve`] chooses seeds and record length.
#[derive(Clone, Copy, Debug)]
pub struct ResolveLimits {
    pub max_seeds: usize,
    /// The longest record (after its start-up), s.
    pub max_record_s: f64,
    /// Memory one record may take ([`crate::time::synth::memory_estimate_bytes`]).
    pub max_memory_bytes: u64,
}

impl Default for ResolveLimits {
    fn default() -> Self {
        ResolveLimits {
            max_seeds: 1000,
            max_record_s: 1e6,
            max_memory_bytes: DEFAULT_MAX_MEMORY_BYTES,
        }
    }
}

/// What [`resolve`] chose and why.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct ResolveChoice {
    /// The resolution asked for (relative, 0.01 = 1 %).
    pub target: f64,
    pub seeds: usize,
    pub record_s: f64,
    /// Judged lines and the Šidák quantile over them.
    pub judged_lines: usize,
    pub sidak_z: f64,
    /// The line that needs the most records, and its resolution with the choice.
    pub worst_line: String,
    pub worst_resolution: f64,
    /// Time steps of all the buffeting records (start-ups included) and the synthesis points of
    /// one record, to estimate the run time from.
    pub total_steps: u64,
    pub points: usize,
    /// The memory estimate of the largest record, bytes.
    pub record_memory_bytes: u64,
    /// Every record length tried: (record s, seeds the worst line needs, total steps, memory of
    /// the longest record in bytes).
    pub considered: Vec<(f64, usize, u64, u64)>,
}

/// Why [`resolve`] could not reach its target.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ResolveError {
    #[error("resolution {0}: expected a relative resolution between 1e-4 and 1 (0.01 = 1 %)")]
    Target(f64),
    #[error("no buffeting line is judged (every DOF left out, or every speed at or past flutter): nothing to resolve")]
    NoLines,
    #[error("resolving {:.2} % needs {records} records of {record_s:.0} s ({steps} steps of {points} points), estimated {:.2} min, above the limit of {:.2} min; expected a coarser resolution, fewer judged DOFs (--dofs), or a longer time limit", 100.0 * target, estimated_s / 60.0, limit_s / 60.0)]
    TooLong {
        target: f64,
        records: usize,
        record_s: f64,
        steps: u64,
        points: usize,
        estimated_s: f64,
        limit_s: f64,
    },
    #[error("{line}: resolving {:.2} % needs {needed} records of {record_s:.0} s, and the longest record within the memory limit ({:.2} GiB, {points} points), {longest_s:.0} s, still needs {needed_longest}, above the limit of {max_seeds} seeds; the best resolution within the limits is {:.2} %. Expected a coarser resolution, fewer judged DOFs (--dofs), or a larger memory limit", 100.0 * target, *max_memory_bytes as f64 / (1u64 << 30) as f64, 100.0 * best)]
    Unreachable {
        line: String,
        target: f64,
        record_s: f64,
        needed: usize,
        longest_s: f64,
        needed_longest: usize,
        max_seeds: usize,
        max_memory_bytes: u64,
        points: usize,
        best: f64,
    },
}

/// The synthesis points of one buffeting record of `case` at speed `u` (as
/// [`buffeting_record`] chooses them: App. A sub-points where the case lumps by App. A and the
/// deck takes them, one point per node otherwise).
pub fn record_points(case: &Case, u: f64) -> usize {
    app_a_points(case, u).map_or_else(|| points(&case.model, &case.site, u).len(), |p| p.len())
}

/// App. A in time: where the case lumps by app. A and the deck is one level line, the field is
/// synthesised at sub-points of every node's loaded length ([`lumped_points`] at the highest
/// mode frequency), so the loads integrate the wind's partial coherence as the frequency
/// domain does; `None` elsewhere.
pub fn app_a_points(case: &Case, u: f64) -> Option<Vec<super::synth::SynthPoint>> {
    let model = &case.model;
    let n_max = model
        .modes
        .frequencies_hz
        .iter()
        .cloned()
        .fold(0.0, f64::max);
    (case.analysis.load_lumping == LoadLumping::AppA)
        .then(|| lumped_points(model, &case.site, u, n_max))
        .flatten()
}

/// The wall-clock time per time step of a buffeting record of `case` at the setup `sp` with
/// the plan's time step (s), as records run in a campaign (one per thread at once): records of
/// the plan's length (at most 2^16 steps, a 100 s start-up) are made and timed.
/// For the estimate a campaign prints before it starts; nothing else depends on it.
pub fn record_seconds_per_step(case: &Case, sp: &SpeedSetup, plan: &VerifyPlan) -> f64 {
    // Records as long as the plan's (start-up and record), up to 2^16 steps: a record's cost
    // per step grows with its length (memory traffic), so a short one underestimates a long
    // one (by 1.8× from 3000 to 108 000 steps on the 12-mode deck).
    let mut short = plan.clone();
    let total_s = (plan.record_s + sp.start_up_s).min(65536.0 * plan.dt_s);
    short.record_s = (total_s - 100.0).max(20.0 * plan.dt_s);
    let mut s = sp.clone();
    s.start_up_s = 100.0;
    s.load_filters = Default::default(); // the speed's own memo keeps its full-length filters
    let steps = (smooth_start_up(100.0, short.record_s, plan.dt_s) + short.record_s) / plan.dt_s;
    // As the campaign runs them, a record per thread at once; short ones twice, the faster
    // counted: the first pays for the FFT plans and the filters, which the campaign's records
    // share.
    #[cfg(feature = "parallel")]
    let at_once = rayon::current_num_threads().max(1);
    #[cfg(not(feature = "parallel"))]
    let at_once = 1;
    let time = || {
        let t0 = std::time::Instant::now();
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            (0..at_once as u64).into_par_iter().for_each(|k| {
                let _ = buffeting_record(case, &s, k, &short);
            });
        }
        #[cfg(not(feature = "parallel"))]
        let _ = buffeting_record(case, &s, 0, &short);
        t0.elapsed().as_secs_f64() / at_once as f64
    };
    let first = time();
    let t = if steps < 16384.0 {
        first.min(time())
    } else {
        first
    };
    t / steps.max(1.0)
}

/// Sizes a verification so that every judged line resolves `target` ([`resolution`]): the
/// number of seeds and the record length, from the frequency domain's own finite-record
/// statistics of each line ([`predict_lines`]) before any record is made. Record lengths of
/// `plan.record_s` × 2^k, k ≤ 4, are tried; for each, the seeds the worst line needs (at least
/// [`MIN_RESOLVE_SEEDS`]); the choice is the one with the fewest time steps in all (start-ups
/// included) within `limits`. Returns the plan with its seeds (1..=N) and record length set.
pub fn resolve(
    case: &Case,
    vs: &VerifySetup,
    plan: &VerifyPlan,
    setups: &[Option<SpeedSetup>],
    target: f64,
    limits: &ResolveLimits,
) -> Result<(VerifyPlan, ResolveChoice), ResolveError> {
    if !(target.is_finite() && (1e-4..=1.0).contains(&target)) {
        return Err(ResolveError::Target(target));
    }
    let lines: Vec<LinePrediction> = predict_lines(case, vs, plan, setups, false)
        .into_iter()
        .filter(|l| l.judged)
        .collect();
    if lines.is_empty() {
        return Err(ResolveError::NoLines);
    }
    let z = sidak_z(FAMILY_ALPHA, lines.len());
    let points = plan
        .buffeting_speeds
        .iter()
        .map(|&u| record_points(case, u))
        .max()
        .unwrap_or(1);
    let starts: Vec<f64> = setups.iter().flatten().map(|sp| sp.start_up_s).collect();
    let steps_of = |t: f64, start: f64| {
        ((smooth_start_up(start, t, plan.dt_s) + t) / plan.dt_s).round() as u64
    };
    // (record length, seeds, worst line, total steps, memory of the longest record)
    struct Option_ {
        t: f64,
        seeds: usize,
        worst: usize,
        total: u64,
        memory: u64,
    }
    let mut options: Vec<Option_> = Vec::new();
    let mut t = plan.record_s;
    // Up to 16 × the shortest record: a longer one saves at most the share of the start-up in
    // the steps (which at 16 × is small), and the finite-record statistics of every line cost
    // in proportion to the record length.
    while t <= limits.max_record_s.min(16.0 * plan.record_s) {
        let need_of = |l: &LinePrediction| -> usize {
            let fr = l.record(t);
            let n = ((z + Z_POWER) * fr.sd / (target * fr.mean)).powi(2);
            if n.is_finite() {
                n.ceil().min(1e12) as usize
            } else {
                usize::MAX
            }
        };
        #[cfg(feature = "parallel")]
        let need: Vec<usize> = {
            use rayon::prelude::*;
            lines.par_iter().map(need_of).collect()
        };
        #[cfg(not(feature = "parallel"))]
        let need: Vec<usize> = lines.iter().map(need_of).collect();
        let (worst, &n) = need
            .iter()
            .enumerate()
            .max_by_key(|(_, n)| **n)
            .expect("lines");
        let longest = starts.iter().map(|s| steps_of(t, *s)).max().unwrap_or(0);
        let memory =
            crate::time::synth::memory_estimate_bytes(points, longest.min(1 << 40) as usize);
        let seeds = n.max(MIN_RESOLVE_SEEDS);
        let total = starts
            .iter()
            .map(|s| steps_of(t, *s))
            .sum::<u64>()
            .saturating_mul(seeds as u64);
        options.push(Option_ {
            t,
            seeds,
            worst,
            total,
            memory,
        });
        // Past the memory limit nothing longer fits; at the fewest seeds a longer record only
        // adds steps.
        if memory > limits.max_memory_bytes || seeds == MIN_RESOLVE_SEEDS {
            break;
        }
        t *= 2.0;
    }
    // The worst line's resolution with `seeds` records of `t` seconds.
    let worst_at = |t: f64, seeds: usize| {
        lines
            .iter()
            .map(|l| {
                let fr = l.record(t);
                resolution(z, fr.sd / (seeds as f64).sqrt(), fr.mean)
            })
            .fold(0.0, f64::max)
    };
    let feasible =
        |o: &&Option_| o.seeds <= limits.max_seeds && o.memory <= limits.max_memory_bytes;
    let Some(best) = options.iter().filter(feasible).min_by_key(|o| o.total) else {
        // The longest record within memory, with the most seeds allowed.
        let first = &options[0];
        let longest = options
            .iter()
            .filter(|o| o.memory <= limits.max_memory_bytes)
            .last()
            .unwrap_or(first);
        let best_res = worst_at(longest.t, limits.max_seeds);
        return Err(ResolveError::Unreachable {
            line: lines[first.worst].label(case),
            target,
            record_s: first.t,
            needed: first.seeds,
            longest_s: longest.t,
            needed_longest: longest.seeds,
            max_seeds: limits.max_seeds,
            max_memory_bytes: limits.max_memory_bytes,
            points,
            best: best_res,
        });
    };
    let worst_resolution = worst_at(best.t, best.seeds);
    let mut out = plan.clone();
    out.seeds = (1..=best.seeds as u64).collect();
    out.record_s = best.t;
    Ok((
        out,
        ResolveChoice {
            target,
            seeds: best.seeds,
            record_s: best.t,
            judged_lines: lines.len(),
            sidak_z: z,
            worst_line: lines[best.worst].label(case),
            worst_resolution,
            total_steps: best.total,
            points,
            record_memory_bytes: best.memory,
            considered: options
                .iter()
                .map(|o| (o.t, o.seeds, o.total, o.memory))
                .collect(),
        },
    ))
}

/// Check (b): the frequency-domain onset (p-k to 1.3 × the top speed), then the damping of
/// simulated free decays of the flutter mode from 0.9 to 1.1 of it; the time-domain onset is
/// the zero crossing, within 2 % to pass.
pub fn flutter_check(case: &Case, vs: &VerifySetup, plan: &VerifyPlan) -> FlutterCheck {
    let top = vs.top_speed_m_s;
    let grid: Vec<f64> = (1..=40).map(|i| 1.3 * top * i as f64 / 40.0).collect();
    let onset = if plan.flutter {
        pk_sweep(
            &case.model,
            &case.site,
            &grid,
            crate::freq::sweep::PK_STEP_M_S,
            |_| (),
        )
        .1
    } else {
        None
    };
    let mut flutter = FlutterCheck {
        run: plan.flutter,
        frequency_domain_m_s: onset.map(|o| o.speed_m_s),
        decays: vec![],
        time_domain_m_s: None,
        pass: false,
    };
    if !plan.flutter {
        flutter.pass = true;
    } else if let Some(o) = onset {
        // The time-domain model of every speed is fitted at that speed (as the buffeting
        // records' are), weighted by its p-k modes.
        for k in 0..=8 {
            let u = o.speed_m_s * (0.9 + 0.025 * k as f64);
            let inwind = inwind_at(case, u);
            let fits = Fits::at_speed(&case.model, &case.site, u, &inwind, VERIFY_LAGS);
            let z = free_decay_damping(case, &fits, u, o.mode, 60.0);
            flutter.decays.push((u, z));
        }
        for w in flutter.decays.windows(2) {
            let ((u0, z0), (u1, z1)) = (w[0], w[1]);
            if z0 > 0.0 && z1 <= 0.0 {
                flutter.time_domain_m_s = Some(u0 + (u1 - u0) * z0 / (z0 - z1));
                break;
            }
        }
        flutter.pass = flutter
            .time_domain_m_s
            .is_some_and(|ut| (ut - o.speed_m_s).abs() <= 0.02 * o.speed_m_s);
    } else {
        flutter.pass = true; // nothing to compare below the top speed
    }
    flutter
}

/// [`speed_setup`] at every buffeting speed of `plan`, in its order (the p-k modes and the
/// modal fit of each: 1-5 s per speed on the 12-mode model), in parallel.
pub fn speed_setups(case: &Case, plan: &VerifyPlan) -> Vec<Option<SpeedSetup>> {
    #[cfg(feature = "parallel")]
    use rayon::prelude::*;
    #[cfg(feature = "parallel")]
    let speeds = plan.buffeting_speeds.par_iter();
    #[cfg(not(feature = "parallel"))]
    let speeds = plan.buffeting_speeds.iter();
    speeds.map(|&u| speed_setup(case, u)).collect()
}

/// The whole verification from its parts: check (a) from `records` ([`buffeting_check`]),
/// check (b) and (c) as run. Computes the speeds' setups again ([`assemble_with`] takes them).
pub fn assemble(
    case: &Case,
    vs: &VerifySetup,
    plan: &VerifyPlan,
    records: &[RecordStats],
    flutter: FlutterCheck,
    vortex: Option<VortexVerification>,
) -> Verification {
    let setups = speed_setups(case, plan);
    assemble_with(case, vs, plan, &setups, records, flutter, vortex)
}

/// [`assemble`] with the speeds' setups the records were made with ([`speed_setups`]).
pub fn assemble_with(
    case: &Case,
    vs: &VerifySetup,
    plan: &VerifyPlan,
    setups: &[Option<SpeedSetup>],
    records: &[RecordStats],
    flutter: FlutterCheck,
    vortex: Option<VortexVerification>,
) -> Verification {
    let (buffeting, spectra, rfa_errors) = buffeting_check(case, vs, plan, setups, records);
    let loads = load_check(vs, plan, setups, records);
    Verification {
        seeds: plan.seeds.clone(),
        record_s: plan.record_s,
        dt_s: plan.dt_s,
        rfa_errors,
        buffeting,
        loads,
        spectra,
        flutter,
        vortex,
        resolve: None,
    }
}

/// Runs the checks of `plan`; `progress(done, total)` counts records. The records of check (a)
/// run in parallel (each is independent and seeded); the result does not depend on the order.
pub fn verify(case: &Case, plan: &VerifyPlan, progress: impl FnMut(usize, usize)) -> Verification {
    let vs = setup(case, plan);
    let setups = speed_setups(case, plan);
    verify_prepared(case, plan, &vs, &setups, progress)
}

/// A verification sized for a resolution ([`size_for_resolution`]): the plan with its seeds
/// and record length, the shared setup and the speeds' setups (reused by
/// [`verify_prepared`]), what was chosen, and the estimated time of the buffeting records.
pub struct SizedVerification {
    pub plan: VerifyPlan,
    pub setup: VerifySetup,
    pub setups: Vec<Option<SpeedSetup>>,
    pub choice: ResolveChoice,
    pub estimated_s: f64,
}

/// Sizes `plan` so that every judged buffeting line resolves `target` ([`resolve`]), and
/// estimates the records' time ([`record_seconds_per_step`] at the first stationary speed);
/// refuses when the estimate passes `max_seconds`. The one place every front end (CLI, Python,
/// campaigns) sizes a verification.
pub fn size_for_resolution(
    case: &Case,
    plan: &VerifyPlan,
    target: f64,
    limits: &ResolveLimits,
    max_seconds: f64,
) -> Result<SizedVerification, ResolveError> {
    if !(target.is_finite() && (1e-4..=1.0).contains(&target)) {
        return Err(ResolveError::Target(target));
    }
    let vs = setup(case, plan);
    let setups = speed_setups(case, plan);
    let (p, choice) = resolve(case, &vs, plan, &setups, target, limits)?;
    let estimated_s = setups
        .iter()
        .flatten()
        .next()
        .map(|sp| record_seconds_per_step(case, sp, &p) * choice.total_steps as f64)
        .unwrap_or(0.0);
    if estimated_s > max_seconds {
        return Err(ResolveError::TooLong {
            target,
            records: choice.seeds * setups.iter().flatten().count(),
            record_s: choice.record_s,
            steps: choice.total_steps,
            points: choice.points,
            estimated_s,
            limit_s: max_seconds,
        });
    }
    Ok(SizedVerification {
        plan: p,
        setup: vs,
        setups,
        choice,
        estimated_s,
    })
}

/// [`verify`] with its shared setup and the speeds' setups made beforehand ([`setup`],
/// [`speed_setups`] of the same plan).
pub fn verify_prepared(
    case: &Case,
    plan: &VerifyPlan,
    vs: &VerifySetup,
    setups: &[Option<SpeedSetup>],
    mut progress: impl FnMut(usize, usize),
) -> Verification {
    let seeds = &plan.seeds[..];
    let total = (plan.buffeting_speeds.len() + vs.vortex_speeds.len()) * seeds.len() + 1;
    let mut done = 0;
    let mut records = Vec::new();
    // The records run several at a time (each is seeded and computed the same on any thread,
    // so the result does not depend on how they are spread); progress is counted per batch.
    let jobs: Vec<(&SpeedSetup, u64)> = setups
        .iter()
        .flatten()
        .flat_map(|sp| seeds.iter().map(move |&s| (sp, s)))
        .collect();
    #[cfg(feature = "parallel")]
    let batch = 2 * rayon::current_num_threads().max(1);
    #[cfg(not(feature = "parallel"))]
    let batch = 1;
    for chunk in jobs.chunks(batch) {
        #[cfg(feature = "parallel")]
        let made: Vec<RecordStats> = {
            use rayon::prelude::*;
            chunk
                .par_iter()
                .map(|(sp, s)| buffeting_record(case, sp, *s, plan))
                .collect()
        };
        #[cfg(not(feature = "parallel"))]
        let made: Vec<RecordStats> = chunk
            .iter()
            .map(|(sp, s)| buffeting_record(case, sp, *s, plan))
            .collect();
        done += made.len();
        records.extend(made);
        progress(done, total);
    }
    let flutter = flutter_check(case, vs, plan);
    let vortex = if vs.vortex_speeds.is_empty() {
        None
    } else {
        vortex_check(case, &vs.vortex_speeds, seeds, plan.vortex_record_s, || {
            done += 1;
            progress(done, total)
        })
    };
    progress(total, total);
    assemble_with(case, vs, plan, setups, &records, flutter, vortex)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The quadratures of [`finite_record_rms`] written out again with R(τ) by a cosine per
    /// grid point (the slow path, right where the grid is fine enough that the sum does not
    /// recur within the record).
    fn direct(n: &[f64], w: &[f64], s: &[f64], t_s: f64, f_top: f64) -> FiniteRecord {
        let var: f64 = s.iter().zip(w).map(|(a, b)| a * b).sum();
        let nt = ((8.0 * t_s * f_top).ceil() as usize).max(1024);
        let h = t_s / nt as f64;
        let r: Vec<f64> = (0..=nt)
            .map(|k| {
                n.iter()
                    .zip(s.iter().zip(w))
                    .map(|(f, (a, b))| a * b * (2.0 * PI * f * k as f64 * h).cos())
                    .sum()
            })
            .collect();
        let mut c = vec![0.0; nt + 1];
        for k in 1..=nt {
            c[k] = c[k - 1] + 0.5 * h * (r[k - 1] + r[k]);
        }
        let trap = |f: &dyn Fn(usize) -> f64| {
            (0..=nt)
                .map(|k| f(k) * if k == 0 || k == nt { 0.5 } else { 1.0 })
                .sum::<f64>()
                * h
        };
        let g = |k: usize| (c[k] + c[nt - k]) / t_s;
        let var_mean = (trap(&|k| g(k)) / t_s).clamp(0.0, var);
        let a = 4.0 / t_s * trap(&|k| (1.0 - k as f64 * h / t_s) * r[k] * r[k]);
        let cov = 4.0 / t_s * trap(&|k| g(k) * g(k));
        rms_of_gamma(
            var - var_mean,
            (a + 2.0 * var_mean * var_mean - cov).max(0.0),
        )
    }

    /// A resonant spectrum on a uniform grid of `step` Hz to 2 Hz.
    fn resonant(step: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let k = (2.0 / step).round() as usize;
        let n: Vec<f64> = (1..=k).map(|i| step * i as f64).collect();
        let mut w = vec![step; n.len()];
        w[n.len() - 1] = 0.5 * step;
        let s = n
            .iter()
            .map(|f| 1.0 / ((1.0 - (f / 0.3f64).powi(2)).powi(2) + (0.1 * f / 0.3f64).powi(2)))
            .collect();
        (n, w, s)
    }

    #[test]
    fn finite_record_statistics_equal_the_direct_cosine_sum_on_a_fine_grid() {
        // Spacing 1/(20 T): the direct sum does not recur within the record.
        let t_s = 300.0;
        let (n, w, s) = resonant(1.0 / (20.0 * t_s));
        let fast = finite_record_rms(&n, &w, &s, t_s);
        let slow = direct(&n, &w, &s, t_s, 2.0);
        assert!(
            (fast.mean / slow.mean - 1.0).abs() < 1e-4,
            "{fast:?} vs {slow:?}"
        );
        assert!(
            (fast.sd / slow.sd - 1.0).abs() < 5e-3,
            "{fast:?} vs {slow:?}"
        );
    }

    #[test]
    fn a_coarse_uniform_grid_does_not_count_its_recurrence_as_correlation() {
        // An OU process (θ = 20 s, R(τ) = σ² e^(−τ/θ)) on a uniform 0.002 Hz grid, whose
        // cosine sum recurs at 500 s, inside a 600 s record: Var x̄ must still be the closed
        // form (2σ²θ/T)(1 − (θ/T)(1 − e^(−T/θ))) (the recurrence adds about half of it again),
        // and the finer grid's result is the coarse one's.
        let (sigma, theta, t) = (1.0f64, 20.0f64, 600.0f64);
        let spec = |f: f64| 4.0 * sigma * sigma * theta / (1.0 + (2.0 * PI * f * theta).powi(2));
        let grid = |step: f64| {
            let k = (5.0 / step).round() as usize;
            let n: Vec<f64> = (0..=k).map(|i| step * i as f64).collect();
            let mut w = vec![step; n.len()];
            w[0] = 0.5 * step;
            w[k] = 0.5 * step;
            let s: Vec<f64> = n.iter().map(|f| spec(*f)).collect();
            (n, w, s)
        };
        let a = t / theta;
        let var_mean = 2.0 * sigma * sigma / a * (1.0 - (1.0 - (-a).exp()) / a);
        let (n, w, s) = grid(0.002);
        let var: f64 = s.iter().zip(&w).map(|(a, w)| a * w).sum();
        let r = finite_record_rms(&n, &w, &s, t);
        let m = r.mean * r.mean + r.sd * r.sd;
        assert!(
            ((var - m) / var_mean - 1.0).abs() < 0.02,
            "Var x̄ {} against {var_mean}",
            var - m
        );
        let slow = direct(&n, &w, &s, t, 5.0);
        let ms = slow.mean * slow.mean + slow.sd * slow.sd;
        assert!(
            (var - ms) / var_mean > 1.2,
            "the direct sum recurs: Var x̄ {} against {var_mean}",
            var - ms
        );
        let (n2, w2, s2) = grid(0.0002);
        let fine = finite_record_rms(&n2, &w2, &s2, t);
        assert!((fine.mean / r.mean - 1.0).abs() < 1e-3 && (fine.sd / r.sd - 1.0).abs() < 0.01);
    }

    #[test]
    fn sidak_quantiles() {
        // One line: the familiar 1.95996; 18 lines: per-line level 1 − 0.95^(1/18) = 0.00285.
        assert!((sidak_z(0.05, 1) - 1.959964).abs() < 1e-5);
        let z = sidak_z(0.05, 18);
        let p = libm::erfc(z / std::f64::consts::SQRT_2);
        assert!((p - (1.0 - 0.95f64.powf(1.0 / 18.0))).abs() < 1e-12);
        assert!(z > 2.9 && z < 3.1, "{z}");
    }

    /// An Ornstein-Uhlenbeck process, R(τ) = σ² e^(−|τ|/θ), S(n) = 4σ²θ/(1 + (2πnθ)²), on a
    /// fine grid.
    fn ou(sigma: f64, theta: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        // Log-spaced grid to 20/θ with trapezoidal weights.
        let n = 3000;
        let (lo, hi) = (1e-6f64 / theta, 20.0 / theta);
        let f: Vec<f64> = (0..n)
            .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
            .collect();
        let mut w = vec![0.0; n];
        for i in 0..n {
            let a = if i > 0 { f[i] - f[i - 1] } else { f[0] };
            let b = if i + 1 < n { f[i + 1] - f[i] } else { 0.0 };
            w[i] = 0.5 * (a + b);
        }
        let s = f
            .iter()
            .map(|n| 4.0 * sigma * sigma * theta / (1.0 + (2.0 * PI * n * theta).powi(2)))
            .collect();
        (f, w, s)
    }

    #[test]
    fn finite_record_statistics_match_the_closed_forms_of_an_ou_process() {
        let (sigma, theta) = (0.2f64, 500.0f64);
        let (f, w, s) = ou(sigma, theta);
        for t in [600.0f64, 6000.0] {
            let r = finite_record_rms(&f, &w, &s, t);
            // E s² = σ² − Var x̄, Var x̄ = (2σ²θ/T)(1 − (θ/T)(1 − e^(−T/θ))).
            let a = t / theta;
            let var_mean = 2.0 * sigma * sigma / a * (1.0 - (1.0 - (-a).exp()) / a);
            let m = r.mean * r.mean + r.sd * r.sd;
            // (σ² of the grid: the truncated 1/n² tail holds 0.5 % of it, all above 1/T.)
            let var: f64 = s.iter().zip(&w).map(|(a, w)| a * w).sum();
            assert!((m / (var - var_mean) - 1.0).abs() < 2e-3, "T = {t}: {m}");
        }
        // The long-record limit: sd → √((1/T)∫S²dn)/(2σ) = σ√(θ/T)/... for T ≫ θ.
        let t = 200.0 * theta;
        let r = finite_record_rms(&f, &w, &s, t);
        let s2: f64 = s.iter().zip(&w).map(|(a, w)| a * a * w).sum();
        let long = (s2 / t).sqrt() / (2.0 * sigma);
        assert!((r.sd / long - 1.0).abs() < 0.03, "{} vs {long}", r.sd);
        assert!((r.mean / sigma - 1.0).abs() < 0.01, "{}", r.mean);
        // A record as long as the correlation time reads well below σ.
        let short = finite_record_rms(&f, &w, &s, 500.0);
        assert!(short.mean < 0.8 * sigma, "{}", short.mean);
    }

    #[test]
    fn rms_of_gamma_is_exact_for_chi_square() {
        // X = χ²_k / k (mean 1, variance 2/k): E√X = √(2/k) Γ((k+1)/2)/Γ(k/2).
        for k in [1.0f64, 2.0, 5.0, 40.0] {
            let r = rms_of_gamma(1.0, 2.0 / k);
            let want =
                (2.0 / k).sqrt() * (libm::lgamma((k + 1.0) / 2.0) - libm::lgamma(k / 2.0)).exp();
            assert!((r.mean - want).abs() < 1e-12, "{k}");
            assert!((r.sd * r.sd + r.mean * r.mean - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn finite_record_rms_agrees_with_simulated_ou_records() {
        // Monte Carlo: 400 AR(1) records of an OU process, T = 600 s, θ = 500 s.
        use rand::SeedableRng;
        use rand_distr::{Distribution, StandardNormal};
        let (sigma, theta, dt, t) = (1.0f64, 500.0f64, 1.0f64, 600.0f64);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let a = (-dt / theta).exp();
        let b = sigma * (1.0 - a * a).sqrt();
        let n = (t / dt) as usize;
        let rms: Vec<f64> = (0..400)
            .map(|_| {
                let z0: f64 = StandardNormal.sample(&mut rng);
                let mut x = sigma * z0;
                let mut v = Vec::with_capacity(n);
                for _ in 0..n {
                    let e: f64 = StandardNormal.sample(&mut rng);
                    x = a * x + b * e;
                    v.push(x);
                }
                let m = v.iter().sum::<f64>() / n as f64;
                (v.iter().map(|y| (y - m).powi(2)).sum::<f64>() / n as f64).sqrt()
            })
            .collect();
        let mean = rms.iter().sum::<f64>() / rms.len() as f64;
        let sd =
            (rms.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (rms.len() - 1) as f64).sqrt();
        let (f, w, s) = ou(sigma, theta);
        let r = finite_record_rms(&f, &w, &s, t);
        // The long-record view would say mean σ = 1 and sd √(θ/T)·… ; the records say otherwise.
        let se = sd / (rms.len() as f64).sqrt();
        assert!(
            (mean - r.mean).abs() < 4.0 * se + 0.01,
            "{mean} vs {}",
            r.mean
        );
        assert!((sd / r.sd - 1.0).abs() < 0.2, "{sd} vs {}", r.sd);
        assert!(mean < 0.85, "{mean}");
    }
}
