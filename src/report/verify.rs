//! The files of `spanwind verify` (and `VerifyResult.write` in Python): verify.md, verify.json
//! and the PNG charts of the time-domain cross-check.

use super::plot::{line_chart, Chart, Scale, Series};
use super::{write_atomic, ReportError};
use crate::case::Case;
use crate::time::verify::Verification;
use std::path::Path;

/// The seeds as the report names them: "1-110" for a run of consecutive seeds, else the list.
fn seed_list(seeds: &[u64]) -> String {
    let consecutive = seeds.windows(2).all(|w| w[1] == w[0] + 1);
    match (seeds.first(), seeds.last()) {
        (Some(a), Some(b)) if consecutive && seeds.len() > 2 => format!("{a}-{b}"),
        _ => format!("{seeds:?}"),
    }
}

/// Writes the cross-check's report into `out` (created if missing): verify.md (the tables and
/// verdicts), verify.json (every number), rms_check.png, spectra_overlay.png,
/// flutter_decays.png and, with vortex data, vortex_check.png and vortex_running.png. The folder
/// is marked incomplete until the last file is written. `buffeting_asked` says whether the
/// buffeting check (a) was asked for (the report says "not asked for" otherwise).
pub fn write(
    c: &Case,
    v: &Verification,
    buffeting_asked: bool,
    out: &Path,
) -> Result<(), ReportError> {
    std::fs::create_dir_all(out).map_err(|e| ReportError::Io {
        path: out.display().to_string(),
        source: e,
    })?;
    let guard = super::begin_output(out, "spanwind verify")?;
    let mut md = format!("# Time-domain cross-check: {}\n\nSeeds {}, records of {} s after a start-up of three decay times of the lightest-damped mode (at least 100 s; per speed in the table), Δt = {} s. Self-excited forces by Roger's form with {} lags, fitted at every speed to the frequency domain's modal forces (Eq. 17-20, 52) and weighted by the relative error of the modal impedance{}.\n\n", c.title, seed_list(&v.seeds), v.record_s, v.dt_s, crate::time::verify::VERIFY_LAGS, if v.rfa_errors.is_empty() { String::new() } else { format!(" (weighted relative error by buffeting speed: {})", v.rfa_errors.iter().map(|e| format!("{e:.4}")).collect::<Vec<_>>().join(", ")) });
    if !buffeting_asked {
        md += "## (a) Buffeting RMS\n\nNot asked for (--checks).\n\n";
    } else {
        let judged = v.buffeting.iter().filter(|r| r.judged).count();
        md += &format!("## (a) Buffeting RMS\n\nσ is the frequency domain's RMS. A record of length T measures its RMS about its own mean, which for a mode whose decay time 1/(ζω) is not small against T is below σ: the expected record RMS E σ̂ and its spread follow from the spectrum (finite-record statistics of a Gaussian process: the variance of the record mean and of the sample variance from R(τ) = ∫S cos 2πnτ dn). The time-domain mean of the {} records' RMS must lie within ± z·sd/√records of E σ̂, with z = {:.3} the Šidák quantile for {judged} judged lines, so that the whole report fails by chance in at most one run in twenty. \"Model\" is the σ of the time-domain model itself (the state matrix's transfer function with the frequency domain's load spectra), relative to σ: the rational fit's share of any difference, before synthesis and sampling. \"Resolution\" is the smallest relative difference between the records and E σ̂ that the line detects with probability {:.0} % at that level, (z + Φ⁻¹({:.1})) · sd/√records / E σ̂: a pass says the two agree to about that, and no closer{}. Peak factors (informative): Eq. 63 over one record and the records' mean max|x − x̄|/σ.\n\n| U (m/s) | node | DOF | start-up (s) | decay time (s) | σ frequency domain | model | E σ̂ (record of T) | ± | time domain (mean) | difference | resolution | g freq. | g time | verdict |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n", v.seeds.len(), crate::time::verify::sidak_z(crate::time::verify::FAMILY_ALPHA, judged.max(1)), 100.0 * crate::time::verify::RESOLUTION_POWER, crate::time::verify::RESOLUTION_POWER, match &v.resolve { Some(r) => format!(". The seeds and the record length were chosen for a resolution of {:.2} % on every judged line (`--resolve`); the worst, {}, reaches {:.2} %", 100.0 * r.target, r.worst_line, 100.0 * r.worst_resolution), None => String::new() });
        for r in &v.buffeting {
            md += &format!(
                "| {:.2} | {} | {} | {:.0} | {:.0} | {:.5e} | {:+.2} % | {:.5e} | {:.2e} | {:.5e} | {:+.2} % | {:.2} % | {:.2} | {:.2} | {} |\n",
                r.speed_m_s,
                r.node,
                r.dof,
                r.start_up_s,
                r.decay_time_s,
                r.frequency_domain,
                100.0 * (r.time_domain_model / r.frequency_domain - 1.0),
                r.expected_record_rms,
                r.interval,
                r.time_domain_mean,
                100.0 * (r.time_domain_mean / r.expected_record_rms - 1.0),
                100.0 * r.resolution,
                r.peak_factor_frequency_domain,
                r.peak_factor_time_domain,
                if !r.judged { "not judged" } else if r.pass { "pass" } else { "FAIL" }
            );
        }
        if !v.loads.is_empty() {
            md += "### Where a difference comes from: the loads\n\nThe records' modal buffeting loads against the frequency domain's, before the structure: the variance of each mode's load Q_i in the band where the response takes its loads (half the lowest to 1.5 × the highest in-wind frequency), the records' periodogram against ∫S_Q,ii dn (Eq. 24-25, 42-48, App. A as the case lumps); ± is twice the standard error of the records' mean. Together with the \"model\" column (the rational fit's share) and the resolution (the sampling's), this decomposes a line's difference.\n\n| U (m/s) | mode | band (Hz) | frequency domain | time domain (mean) | difference | ± |\n|---|---|---|---|---|---|---|\n";
            for l in &v.loads {
                md += &format!(
                    "| {:.2} | {} | {:.4}-{:.4} | {:.5e} | {:.5e} | {:+.2} % | {:.2} % |\n",
                    l.speed_m_s,
                    l.mode,
                    l.band_hz.0,
                    l.band_hz.1,
                    l.frequency_domain,
                    l.time_domain_mean,
                    100.0 * (l.time_domain_mean / l.frequency_domain - 1.0),
                    200.0 * l.standard_error / l.frequency_domain
                );
            }
            md += "\n";
        }
        md += "\n![RMS](rms_check.png)\n\nResponse spectra of the first output node at the highest speed: the records' Welch estimate over the frequency-domain S_x(n).\n\n![spectra](spectra_overlay.png)\n\n";
    }
    md += "## (b) Flutter onset\n\n";
    if !v.flutter.run {
        md += "Not asked for (--checks).\n\n";
    } else {
        match (v.flutter.frequency_domain_m_s, v.flutter.time_domain_m_s) {
            (Some(f), Some(t)) => md += &format!("Frequency domain {f:.3} m/s; zero crossing of the free-decay damping {t:.3} m/s ({:+.2} %). Verdict: {}.\n\n", 100.0 * (t - f) / f, if v.flutter.pass { "pass" } else { "FAIL" }),
            (Some(f), None) => md += &format!("Frequency domain {f:.3} m/s; the free-decay damping did not cross zero between 0.9 and 1.1 of it. Verdict: FAIL.\n\n"),
            (None, _) => md += "No frequency-domain flutter below 1.3 × the top speed: nothing to compare. Verdict: pass.\n\n",
        }
        md += "| U (m/s) | identified damping ratio |\n|---|---|\n";
        for (u, z) in &v.flutter.decays {
            md += &format!("| {u:.3} | {z:.5} |\n");
        }
        if !v.flutter.decays.is_empty() {
            md += "\n![decays](flutter_decays.png)\n";
        }
        md += "\n";
    }
    md += "## (c) Vortex lock-in\n\n";
    match &v.vortex {
        None => md += "Not run: the case has no vortex data (`[members.viv]`) or the check was not asked for.\n",
        Some(vx) => {
            md += &format!("Each mode's vortex-induced response simulated in time (`time/vortex.rs`): band-limited loads (Eq. 79) whose bandwidth (Eq. 78) and Ehsan & Bosch spanwise correlation (Eq. 86-87) follow the running RMS amplitude (moving average, τ = {:.0} s), integrated exactly; {:.0} s kept after a {:.0} s warm-up, started {}. The mean over the records must be within 10 % of the frequency-domain fixed point (Eq. 86-91); ± is the 95 % interval of that mean from the records' scatter (Student's t).\n\n| U (m/s) | mode | n (Hz) | U/(h n) | frequency domain σ_q | time domain σ_q (mean) | ± 95 % | difference | at node (m, rad): freq. / time | verdict |\n|---|---|---|---|---|---|---|---|---|---|\n", vx.tau_s, vx.record_s, vx.warmup_s, match vx.start { crate::time::vortex::VortexStart::Above => "above the largest possible response (the upper branch)", crate::time::vortex::VortexStart::Rest => "at rest" });
            let h = c.model.members.iter().find_map(|m| m.viv.as_ref().map(|s| s.height_m)).unwrap_or(1.0);
            for k in &vx.checks {
                md += &format!(
                    "| {:.2} | {} | {:.4} | {:.2} | {:.4e} | {:.4e} | {:.2e} | {:+.1} % | {} | {} |\n",
                    k.speed_m_s, k.mode, k.frequency_hz, k.speed_m_s / (h * k.frequency_hz),
                    k.frequency_domain, k.time_domain_mean, k.interval, 100.0 * k.relative_error,
                    k.at_node.as_ref().map_or("–".to_string(), |(n, d, f, t)| format!("{d} {n}: {f:.3e} / {t:.3e}")),
                    if k.pass { "pass" } else { "FAIL" }
                );
            }
            md += "\n![vortex](vortex_check.png)\n\nRunning RMS of the first record at each speed (the amplitude the loads follow), from t = 0:\n\n![running](vortex_running.png)\n";
        }
    }
    md += &format!(
        "\n**Overall: {}**\n",
        if v.pass() { "pass" } else { "FAIL" }
    );
    write_atomic(&out.join("verify.md"), md.as_bytes())?;
    write_atomic(
        &out.join("verify.json"),
        serde_json::to_string_pretty(&v)
            .unwrap_or_default()
            .as_bytes(),
    )?;
    let mut series = Vec::new();
    for dof in ["eta", "theta", "xi"] {
        let sel: Vec<_> = v
            .buffeting
            .iter()
            .filter(|r| r.dof == dof && r.node == c.model.nodes[c.analysis.output_nodes[0]].id)
            .collect();
        if sel.is_empty() {
            continue;
        }
        series.push(Series {
            label: format!("{dof} frequency domain"),
            points: sel
                .iter()
                .map(|r| (r.speed_m_s, r.frequency_domain))
                .collect(),
        });
        series.push(Series {
            label: format!("{dof} frequency domain, as a record of T measures it"),
            points: sel
                .iter()
                .map(|r| (r.speed_m_s, r.expected_record_rms))
                .collect(),
        });
        series.push(Series {
            label: format!("{dof} time domain"),
            points: sel
                .iter()
                .map(|r| (r.speed_m_s, r.time_domain_mean))
                .collect(),
        });
    }
    if !series.is_empty() {
        line_chart(
            &out.join("rms_check.png"),
            &Chart {
                title: "Buffeting RMS: time domain (mean of records) and frequency domain",
                x_label: "mean wind speed U (m/s)",
                y_label: "σ (m, rad)",
                x_scale: Scale::Linear,
                y_scale: Scale::Log,
                series,
            },
        )?;
    }
    if let Some(top) = v.spectra.iter().map(|s| s.speed_m_s).reduce(f64::max) {
        let mut series = Vec::new();
        for s in v.spectra.iter().filter(|s| s.speed_m_s == top) {
            series.push(Series {
                label: format!("{} time domain", s.dof),
                points: s.time_domain.clone(),
            });
            series.push(Series {
                label: format!("{} frequency domain", s.dof),
                points: s.frequency_domain.clone(),
            });
        }
        let title = format!("Response spectra at {top} m/s: time domain (Welch, mean of records) and frequency domain");
        line_chart(
            &out.join("spectra_overlay.png"),
            &Chart {
                title: &title,
                x_label: "frequency n (Hz)",
                y_label: "S_x(n) (unit²/Hz)",
                x_scale: Scale::Log,
                y_scale: Scale::Log,
                series,
            },
        )?;
    }
    if !v.flutter.decays.is_empty() {
        line_chart(
            &out.join("flutter_decays.png"),
            &Chart {
                title: "Damping of the flutter mode from simulated free decays",
                x_label: "mean wind speed U (m/s)",
                y_label: "damping ratio",
                x_scale: Scale::Linear,
                y_scale: Scale::Linear,
                series: vec![Series {
                    label: "free decays".into(),
                    points: v.flutter.decays.clone(),
                }],
            },
        )?;
    }
    if let Some(vx) = &v.vortex {
        let mut modes: Vec<usize> = vx.checks.iter().map(|k| k.mode).collect();
        modes.sort();
        modes.dedup();
        let mut series = Vec::new();
        for &m in &modes {
            let sel: Vec<_> = vx.checks.iter().filter(|k| k.mode == m).collect();
            series.push(Series {
                label: format!("mode {m} frequency domain"),
                points: sel
                    .iter()
                    .map(|k| (k.speed_m_s, k.frequency_domain))
                    .collect(),
            });
            series.push(Series {
                label: format!("mode {m} time domain"),
                points: sel
                    .iter()
                    .map(|k| (k.speed_m_s, k.time_domain_mean))
                    .collect(),
            });
        }
        if !series.is_empty() {
            line_chart(
                &out.join("vortex_check.png"),
                &Chart {
                    title:
                        "Vortex-induced modal RMS: time domain (mean of records) and fixed point",
                    x_label: "mean wind speed U (m/s)",
                    y_label: "σ_q (modal units)",
                    x_scale: Scale::Linear,
                    y_scale: Scale::Linear,
                    series,
                },
            )?;
            let series = vx
                .running
                .iter()
                .map(|(u, m, period, r)| Series {
                    label: format!("mode {m}, {u:.2} m/s"),
                    points: r
                        .iter()
                        .enumerate()
                        .map(|(i, s)| (i as f64 * period, *s))
                        .collect(),
                })
                .collect();
            line_chart(
                &out.join("vortex_running.png"),
                &Chart {
                    title: "Running RMS amplitude of the vortex-induced response (first record)",
                    x_label: "time t (s)",
                    y_label: "running σ_q (modal units)",
                    x_scale: Scale::Linear,
                    y_scale: Scale::Linear,
                    series,
                },
            )?;
        }
    }
    super::finish_output(guard)
}
