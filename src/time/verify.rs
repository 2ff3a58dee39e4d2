//! The cross-check of the frequency domain by the time domain (issue 6, item 6): (a) buffeting
//! RMS of every output DOF against the frequency-domain value and its 95 % sampling interval,
//! (b) the flutter onset from damping identified on simulated free decays, (c) the vortex-induced
//! response simulated with the amplitude-dependent band-limited loads of [`super::vortex`]
//! against the frequency-domain fixed point. The time-domain side uses only `time/` (and the
//! section data of `viv::section`); the frequency-domain values come from `freq/` and
//! `viv::bridge` for the comparison.

use super::buffeting::simulate;
use super::integrator::Discrete;
use super::statespace::{state_matrix, Fits};
use super::stats::{moments, welch_cross};
use super::synth::{synthesize, SynthOptions, SynthPath};
use super::vortex::{simulate as simulate_vortex, VortexOptions, VortexStart};
use crate::case::Case;
use crate::freq::flutter::pk_sweep;
use crate::freq::response::dof_stats;
use crate::freq::sweep::{buffeting_at, SweepOptions};
use crate::viv::bridge::vortex_modes;
use crate::viv::Branch;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use std::f64::consts::PI;

/// One buffeting comparison.
#[derive(Clone, Debug, Serialize)]
pub struct RmsCheck {
    pub speed_m_s: f64,
    pub node: i64,
    pub dof: &'static str,
    pub frequency_domain: f64,
    /// Half-width of the 95 % interval of the mean of `records` record RMS values predicted by
    /// the frequency domain (Var σ̂² = (1/T)∫S_x² dn per record).
    pub interval: f64,
    pub time_domain_mean: f64,
    /// Every record's RMS.
    pub records: Vec<f64>,
    /// Peak factors: the frequency domain's (Eq. 63 over one record) and the mean over the
    /// records of max|x − x̄|/σ (informative; no verdict).
    pub peak_factor_frequency_domain: f64,
    pub peak_factor_time_domain: f64,
    /// Modes (1-based) that carry more than 10 % of this DOF's variance and whose reduced
    /// velocity U/(nB) at this speed lies outside a member's derivative table. There the frequency domain holds the table's end values (as the data
    /// prescribe) while the rational fit extrapolates its own way, so the two domains solve
    /// different aerodynamics: such a line is shown but does not enter the verdict.
    pub outside_table: Vec<usize>,
    pub pass: bool,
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

/// The flutter comparison.
#[derive(Clone, Debug, Serialize)]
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
    pub rfa_errors: Vec<f64>,
    pub buffeting: Vec<RmsCheck>,
    pub spectra: Vec<SpectrumOverlay>,
    pub flutter: FlutterCheck,
    /// Vortex lock-in (none when the case has no vortex data or the check was not asked for).
    pub vortex: Option<VortexVerification>,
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
#[derive(Clone, Debug, Serialize)]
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
    pub at_node: Option<(i64, &'static str, f64, f64)>,
}

/// The vortex lock-in check (c).
#[derive(Clone, Debug, Serialize)]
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
#[derive(Clone, Debug)]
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
                        ["xi", "eta", "theta"][d],
                        phi(d) * fm.sigma_q,
                        phi(d) * mean,
                    )
                }),
            });
        }
    }
    Some(out)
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

/// Modes (1-based) whose reduced velocity U/(n B) at reference speed `u` lies outside the
/// measured range of some member's derivative table (the member's mean deck speed).
pub fn modes_outside_tables(case: &Case, u: f64) -> Vec<usize> {
    let model = &case.model;
    let mut out = Vec::new();
    for m in &model.members {
        // The rational fit covers the table's measured range (`statespace::Fits`); beyond it
        // the two domains solve different aerodynamics.
        let Some(t) = m.aero.derivatives.table() else {
            continue;
        };
        let [vr_lo, vr_hi] = t.measured_range();
        let z = m
            .nodes
            .iter()
            .map(|&n| model.frame.height(&model.nodes[n].position))
            .sum::<f64>()
            / m.nodes.len().max(1) as f64;
        let um = case.site.point(z, u).mean_speed;
        for i in 0..model.modes.len() {
            let vr = um / (model.modes.frequencies_hz[i] * m.aero.width_m);
            if !(vr_lo..=vr_hi).contains(&vr) && !out.contains(&(i + 1)) {
                out.push(i + 1);
            }
        }
    }
    out.sort();
    out
}

/// Runs the checks of `plan`; `progress(done, total)` counts records.
pub fn verify(
    case: &Case,
    plan: &VerifyPlan,
    mut progress: impl FnMut(usize, usize),
) -> Verification {
    let speeds = &plan.buffeting_speeds[..];
    let seeds = &plan.seeds[..];
    let (record_s, dt_s) = (plan.record_s, plan.dt_s);
    let has_viv = case.model.members.iter().any(|m| m.viv.is_some());
    let vortex_speeds = if plan.vortex && has_viv {
        plan.vortex_speeds
            .clone()
            .unwrap_or_else(|| vortex_band_speeds(case))
    } else {
        vec![]
    };
    let top = speeds
        .iter()
        .cloned()
        .fold(0.0, f64::max)
        .max(case.analysis.wind_speeds_m_s.last().copied().unwrap_or(0.0));
    let fits = Fits::new(&case.model, top, 3);
    let model = &case.model;
    let m = model.modes.len();
    let drop_s = 100.0;
    let total = (speeds.len() + vortex_speeds.len()) * seeds.len() + 1;
    let mut done = 0;
    // Frequency domain over the band the records hold.
    let mut fc = case.clone();
    fc.analysis.frequency_min_hz = 0.5 / (record_s + drop_s);
    fc.analysis.frequency_max_hz = fc.analysis.frequency_max_hz.max(0.3 / dt_s);
    let mut buffeting = Vec::new();
    let mut spectra = Vec::new();
    for &u in speeds {
        let outside = modes_outside_tables(case, u);
        let (pk, _) = pk_sweep(model, &case.site, &[u], 0.25, |_| ());
        let inwind: Vec<(f64, f64)> = (0..m)
            .map(|i| (pk.frequency_hz[0][i], pk.damping[0][i]))
            .collect();
        if inwind.iter().any(|x| x.1 <= 0.0) {
            continue; // at or past flutter: no stationary buffeting
        }
        let twist = vec![0.0; model.nodes.len()];
        let (g, b) = buffeting_at(&fc, u, &twist, &inwind, &SweepOptions::default());
        let no = case.analysis.output_nodes.len();
        let mut td: Vec<Vec<f64>> = vec![Vec::new(); 3 * no];
        let mut pf: Vec<Vec<f64>> = vec![Vec::new(); 3 * no];
        let seg = ((record_s / dt_s) as usize / 8).max(64);
        let mut welch: Vec<Vec<(f64, f64)>> = vec![Vec::new(); 3 * no];
        for &s in seeds {
            let opt = SynthOptions {
                duration_s: record_s + drop_s,
                dt_s,
                seed: s,
                path: SynthPath::Auto,
            };
            if let Ok(field) = synthesize(model, &case.site, u, &opt, |_, _| ()) {
                let q = simulate(model, &case.site, u, &fits, &field);
                let skip = (drop_s / dt_s) as usize;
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
                        td[3 * k + d].push(sd);
                        let peak = x.iter().map(|v| (v - mo[0]).abs()).fold(0.0, f64::max);
                        pf[3 * k + d].push(if sd > 0.0 { peak / sd } else { 0.0 });
                        if k == 0 {
                            let (fr, sx) = welch_cross(&x, &x, dt_s, seg);
                            let w = &mut welch[3 * k + d];
                            if w.is_empty() {
                                *w = fr.iter().map(|f| (*f, 0.0)).collect();
                            }
                            for (a, b) in w.iter_mut().zip(&sx) {
                                a.1 += b.re / seeds.len() as f64;
                            }
                        }
                    }
                }
            }
            done += 1;
            progress(done, total);
        }
        for (k, &node) in case.analysis.output_nodes.iter().enumerate() {
            for d in 0..3 {
                let phi: Vec<f64> = model
                    .modes
                    .shapes
                    .row(3 * node + d)
                    .iter()
                    .copied()
                    .collect();
                let st = dof_stats(&phi, &b.cov, record_s);
                let sf = st.rms[0];
                if sf <= 0.0 {
                    continue;
                }
                // Modes outside a derivative table that carry more than 10 % of this DOF's
                // variance (diagonal shares φ_i² C_ii / Σ φ_j² C_jj).
                let share = |i: usize| phi[i] * phi[i] * b.cov[0][(i, i)];
                let total: f64 = (0..m).map(share).sum();
                let dominant_outside: Vec<usize> = outside
                    .iter()
                    .copied()
                    .filter(|&i| share(i - 1) > 0.1 * total)
                    .collect();
                // Sampling variance of one record's σ̂: Var(σ̂²)/(4σ²) with Var(σ̂²) = (1/T)∫S²dn.
                let spec = &b.spectra[3 * k + d];
                let s2: f64 = spec.iter().zip(&g.weight_hz).map(|(s, w)| s * s * w).sum();
                let se = ((s2 / record_s).sqrt() / (2.0 * sf)) / (seeds.len() as f64).sqrt();
                let rec = td[3 * k + d].clone();
                let mean = rec.iter().sum::<f64>() / rec.len().max(1) as f64;
                let half = 1.96 * se;
                buffeting.push(RmsCheck {
                    speed_m_s: u,
                    node: model.nodes[node].id,
                    dof: ["xi", "eta", "theta"][d],
                    frequency_domain: sf,
                    interval: half,
                    time_domain_mean: mean,
                    records: rec,
                    peak_factor_frequency_domain: st.peak_factor[0],
                    peak_factor_time_domain: pf[3 * k + d].iter().sum::<f64>()
                        / pf[3 * k + d].len().max(1) as f64,
                    outside_table: dominant_outside.clone(),
                    pass: (mean - sf).abs() <= half || !dominant_outside.is_empty(),
                });
                if k == 0 {
                    spectra.push(SpectrumOverlay {
                        speed_m_s: u,
                        node: model.nodes[node].id,
                        dof: ["xi", "eta", "theta"][d],
                        time_domain: welch[3 * k + d].clone(),
                        frequency_domain: g
                            .n_hz
                            .iter()
                            .copied()
                            .zip(spec.iter().copied())
                            .collect(),
                    });
                }
            }
        }
    }
    // Flutter: the frequency-domain onset, then free decays from 0.9 to 1.1 of it.
    let grid: Vec<f64> = (1..=40).map(|i| 1.3 * top * i as f64 / 40.0).collect();
    let onset = if plan.flutter {
        pk_sweep(model, &case.site, &grid, 0.25, |_| ()).1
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
        for k in 0..=8 {
            let u = o.speed_m_s * (0.9 + 0.025 * k as f64);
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
    let vortex = if vortex_speeds.is_empty() {
        None
    } else {
        vortex_check(case, &vortex_speeds, seeds, plan.vortex_record_s, || {
            done += 1;
            progress(done, total)
        })
    };
    progress(total, total);
    Verification {
        seeds: seeds.to_vec(),
        record_s,
        dt_s,
        rfa_errors: fits.rfa.iter().flatten().map(|r| r.error).collect(),
        buffeting,
        spectra,
        flutter,
        vortex,
    }
}
