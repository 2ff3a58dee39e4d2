//! Verification of one synthesised record against its targets (`spanwind synth --check`), with
//! tolerances from the sampling error of a single record.

use super::stats::{moments, octave_bands, welch_cross};
use super::synth::Field;
use crate::wind::CoherenceModel;
use serde::Serialize;

/// One compared quantity.
#[derive(Clone, Debug, Serialize)]
pub struct Line {
    pub what: String,
    pub estimate: f64,
    pub target: f64,
    /// The allowed |estimate − target|: 4 sampling standard deviations of one record (with about 30
    /// checks a correct field then fails one in roughly 500 runs), or the stated bound.
    pub tolerance: f64,
    pub pass: bool,
}

fn line(what: String, estimate: f64, target: f64, tolerance: f64) -> Line {
    Line {
        pass: (estimate - target).abs() <= tolerance && estimate.is_finite(),
        what,
        estimate,
        target,
        tolerance,
    }
}

/// Checks of the record: variance, skewness, kurtosis (point in the middle), spectra in octave
/// bands, co-coherence at up to three separations along the first member (exponential
/// coherence only), and the u-w co-spectrum. A component without variance (one-component
/// turbulence) is checked for its variance, zero, only.
pub fn verify(f: &Field, coherence: &CoherenceModel) -> Vec<Line> {
    let mut out = Vec::new();
    let n = f.points.len();
    let k = n / 2;
    let pt = f.points[k].turbulence;
    let t = f.report.steps as f64 * f.dt_s;
    let seg = (f.report.steps / 8).max(16);
    let segs = (2 * f.report.steps / seg).saturating_sub(1).max(1) as f64;
    for (c, name) in [(0, "u"), (1, "w")] {
        let x = if c == 0 { &f.u[k] } else { &f.w[k] };
        let s = |nn: f64| if c == 0 { pt.s_uu(nn) } else { pt.s_ww(nn) };
        let var: f64 = (0..f.report.bins)
            .map(|l| s((l as f64 + 0.5) / t) / t)
            .sum();
        let s2: f64 = (0..f.report.bins)
            .map(|l| s((l as f64 + 0.5) / t).powi(2) / t)
            .sum();
        let m = moments(x);
        out.push(line(
            format!("variance of {name} at point {k} (m²/s²)"),
            m[1],
            var,
            // A component without variance: zero to rounding (1e-20 m²/s²).
            if var > 0.0 {
                4.0 * (s2 / t).sqrt()
            } else {
                1e-20
            },
        ));
        if var <= 0.0 {
            // A component without variance (one-component turbulence): its record is checked
            // to be zero by the line above; its moments and spectra have no target.
            continue;
        }
        let xl = if c == 0 { pt.xlu } else { pt.xlw };
        let n_eff = t / (2.0 * xl / pt.mean_speed);
        out.push(line(
            format!("skewness of {name}"),
            m[2],
            0.0,
            4.0 * (6.0 / n_eff).sqrt(),
        ));
        out.push(line(
            format!("kurtosis of {name}"),
            m[3],
            3.0,
            4.0 * (24.0 / n_eff).sqrt(),
        ));
        let (fr, sxx) = welch_cross(x, x, f.dt_s, seg);
        let est: Vec<f64> = sxx.iter().map(|v| v.re).collect();
        let tgt: Vec<f64> = fr.iter().map(|nn| s(*nn)).collect();
        let lowest = 4.0 / (seg as f64 * f.dt_s);
        let nyq = 0.5 / f.dt_s;
        for ((fc, e), (_, tv)) in octave_bands(&fr, &est, lowest, 4)
            .into_iter()
            .zip(octave_bands(&fr, &tgt, lowest, 4))
            .filter(|((fc, _), _)| *fc < 0.4 * nyq)
        {
            let bins = fr
                .iter()
                .filter(|x| **x >= fc / 2f64.sqrt() && **x < fc * 2f64.sqrt())
                .count()
                .max(1);
            let rel = 4.0 / (segs * 0.9 * bins as f64).sqrt();
            out.push(line(
                format!("S_{name}{name} octave at {fc:.4} Hz (relative)"),
                e / tv,
                1.0,
                rel,
            ));
        }
    }
    if let (CoherenceModel::Exponential { cu, .. }, true) = (coherence, n >= 4 && pt.sigma_u > 0.0)
    {
        let a = 0;
        for b in [1, n / 4, n / 2].into_iter().filter(|b| *b > 0 && *b < n) {
            let dy = (f.points[b].lateral_m - f.points[a].lateral_m).abs();
            let (fr, sab) = welch_cross(&f.u[a], &f.u[b], f.dt_s, seg);
            let (_, saa) = welch_cross(&f.u[a], &f.u[a], f.dt_s, seg);
            let (_, sbb) = welch_cross(&f.u[b], &f.u[b], f.dt_s, seg);
            let coh: Vec<f64> = (0..fr.len())
                .map(|i| sab[i].re / (saa[i].re * sbb[i].re).sqrt())
                .collect();
            let tgt: Vec<f64> = fr
                .iter()
                .map(|nn| (-cu[1] * nn * dy / pt.mean_speed).exp())
                .collect();
            let lowest = 4.0 / (seg as f64 * f.dt_s);
            for ((fc, e), (_, tv)) in octave_bands(&fr, &coh, lowest, 4)
                .into_iter()
                .zip(octave_bands(&fr, &tgt, lowest, 4))
                .take(3)
            {
                let bins = fr
                    .iter()
                    .filter(|x| **x >= fc / 2f64.sqrt() && **x < fc * 2f64.sqrt())
                    .count()
                    .max(1);
                // Co-coherence of a Welch estimate: standard error ≈ (1 − γ²)/√(2 × averages).
                let sd = (1.0 - tv * tv).max(0.05) / (2.0 * segs * 0.9 * bins as f64).sqrt();
                out.push(line(
                    format!("co-coherence of u, Δy = {dy:.1} m, octave at {fc:.4} Hz"),
                    e,
                    tv,
                    (4.0 * sd).max(0.05),
                ));
            }
        }
    }
    let (fr, suw) = welch_cross(&f.u[k], &f.w[k], f.dt_s, seg);
    let est: Vec<f64> = suw.iter().map(|v| v.re).collect();
    let tgt: Vec<f64> = fr.iter().map(|nn| -pt.s_uw(*nn).abs()).collect();
    if tgt.iter().any(|v| *v != 0.0) {
        let lowest = 4.0 / (seg as f64 * f.dt_s);
        for ((fc, e), (_, tv)) in octave_bands(&fr, &est, lowest, 4)
            .into_iter()
            .zip(octave_bands(&fr, &tgt, lowest, 4))
            .take(4)
        {
            let bins = fr
                .iter()
                .filter(|x| **x >= fc / 2f64.sqrt() && **x < fc * 2f64.sqrt())
                .count()
                .max(1);
            // Var(Ŝ_uw)/S_uw² = (1 + S_uu S_ww/S_uw²)/(2 × averages) for Gaussian records.
            let r2 = pt.s_uw(fc).powi(2) / (pt.s_uu(fc) * pt.s_ww(fc));
            let rel = 4.0 * ((1.0 + 1.0 / r2.max(1e-6)) / (2.0 * segs * 0.9 * bins as f64)).sqrt();
            out.push(line(
                format!("S_uw octave at {fc:.4} Hz (relative)"),
                e / tv,
                1.0,
                rel.max(0.10),
            ));
        }
    }
    out
}
