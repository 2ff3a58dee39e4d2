//! `spanwind verify`: the time-domain cross-check of the frequency domain, as a Markdown report.

use super::progress::Progress;
use super::say;
use super::CliError;
use clap::Args;
use spanwind::report::plot::{line_chart, Chart, Scale, Series};
use spanwind::report::write_atomic;
use spanwind::time::verify::{verify, VerifyPlan};
use std::path::PathBuf;

/// Cross-check the frequency-domain solver with the independent time-domain one: (a) buffeting
/// RMS of every output DOF at each speed (seeded records from `spanwind synth`'s field, loads of
/// Eq. 24-25 with admittance filters, Roger's self-excited forces, exact integration) against the
/// frequency-domain RMS and its 95 % sampling interval; (b) the flutter onset from the damping of
/// simulated free decays against the frequency-domain onset (within 2 %); (c) for cases with
/// `[members.viv]` data, the vortex-induced modal RMS simulated with band-limited loads whose
/// bandwidth and spanwise correlation follow the running amplitude, against the frequency-domain
/// fixed point (within 10 %), over each mode's lock-in band.
///
/// Writes DIR/verify.md, DIR/verify.json, DIR/rms_check.png, DIR/spectra_overlay.png,
/// DIR/flutter_decays.png and (c) DIR/vortex_check.png, DIR/vortex_running.png; exits 1 if a
/// check fails.
#[derive(Args, Debug)]
pub struct VerifyArgs {
    /// The case file (TOML).
    case: PathBuf,
    /// Mean wind speeds for the buffeting check (a): "a:b:step" or "u1,u2,...". Needed when
    /// --checks includes buffeting.
    #[arg(long)]
    speeds: Option<String>,
    /// The checks to run, comma-separated: buffeting, flutter, vortex (vortex only does
    /// something for cases with vortex data).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "buffeting,flutter,vortex"
    )]
    checks: Vec<Check>,
    /// Speeds of the vortex check (c), as --speeds; default: up to 4 per mode across its
    /// lock-in band on the case's wind speeds.
    #[arg(long)]
    vortex_speeds: Option<String>,
    /// Vortex record length after the warm-up (6 (τ + 1/(ζω)), at least 600 s), s.
    #[arg(long, default_value_t = 3600.0)]
    vortex_record: f64,
    /// Refuse records that need more memory than this, GiB (estimated before allocating).
    #[arg(long, default_value_t = 8.0)]
    max_memory: f64,
    /// Records per speed (seeds 1..N).
    #[arg(long, default_value_t = 8)]
    seeds: u64,
    /// Record length after a 100 s start-up that is dropped, s.
    #[arg(long, default_value_t = 600.0)]
    record: f64,
    /// Time step, s.
    #[arg(long, default_value_t = 0.1)]
    dt: f64,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

/// A check of `spanwind verify`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Check {
    Buffeting,
    Flutter,
    Vortex,
}

pub fn parse_speeds(s: &str) -> Option<Vec<f64>> {
    if s.contains(':') {
        let p: Vec<f64> = s
            .split(':')
            .map(|x| x.trim().parse().ok())
            .collect::<Option<_>>()?;
        if p.len() != 3 || p[2].is_nan() || p[2] <= 0.0 || p[1] < p[0] {
            return None;
        }
        let n = ((p[1] - p[0]) / p[2] + 1e-9).floor();
        if !(n.is_finite() && n < 10_000.0) {
            return None; // more speeds than anyone means: refused, not allocated
        }
        Some((0..=n as usize).map(|i| p[0] + p[2] * i as f64).collect())
    } else {
        s.split(',').map(|x| x.trim().parse().ok()).collect()
    }
}

pub fn run(a: VerifyArgs) -> Result<i32, CliError> {
    let c = spanwind::case::load(&a.case)?;
    let speed_list = |flag: &str, s: &str| {
        parse_speeds(s)
            .filter(|v| {
                !v.is_empty()
                    && v.len() <= 1000
                    && v.iter().all(|u| u.is_finite() && *u > 0.0 && *u <= 300.0)
            })
            .ok_or_else(|| {
                CliError::Input(format!(
                    "{flag}: '{s}'; expected \"a:b:step\" or a comma list of at most 1000 speeds above 0 and at most 300 m/s"
                ))
            })
    };
    let speeds =
        match (&a.speeds, a.checks.contains(&Check::Buffeting)) {
            (Some(s), true) => speed_list("--speeds", s)?,
            (None, true) => return Err(CliError::Input(
                "--speeds is needed for the buffeting check (or leave buffeting out of --checks)"
                    .into(),
            )),
            _ => vec![],
        };
    let vortex_speeds = match &a.vortex_speeds {
        Some(s) => Some(speed_list("--vortex-speeds", s)?),
        None => None,
    };
    if !(a.vortex_record.is_finite() && a.vortex_record > 0.0) {
        return Err(CliError::Input(format!(
            "--vortex-record: {}; expected a positive length in s",
            a.vortex_record
        )));
    }
    if c.analysis.output_nodes.is_empty() {
        return Err(CliError::Input(format!(
            "{}: analysis.output_nodes: empty; expected at least one node id",
            a.case.display()
        )));
    }
    super::flag_range(
        "seeds",
        a.seeds as f64,
        2.0,
        1000.0,
        "records per speed (the sampling interval needs at least two)",
    )?;
    super::flag_range("dt", a.dt, 1e-3, 10.0, "s")?;
    if !(a.record.is_finite() && a.record >= 20.0 * a.dt && a.record <= 1e6) {
        return Err(CliError::Input(format!(
            "--record: {} is out of range; expected a record of 20 time steps ({} s) to 1e6 s",
            a.record,
            20.0 * a.dt
        )));
    }
    if !(a.vortex_record <= 1e6) {
        return Err(CliError::Input(format!(
            "--vortex-record: {} is out of range; expected at most 1e6 s",
            a.vortex_record
        )));
    }
    let n_points = spanwind::time::synth::points(&c.model, &c.site, 1.0).len();
    let need =
        spanwind::time::synth::memory_estimate_bytes(n_points, (a.record * 1.2 / a.dt) as usize);
    let limit = (a.max_memory * (1u64 << 30) as f64) as u64;
    super::flag_range("max-memory", a.max_memory, 1e-3, 1e4, "GiB")?;
    if need > limit {
        return Err(CliError::Input(format!(
            "--record/--dt: one record of {n_points} points × {:.0} steps needs about {:.2} GiB, above --max-memory {} GiB; expected a shorter record, a larger --dt or a larger --max-memory",
            a.record * 1.2 / a.dt,
            need as f64 / (1u64 << 30) as f64,
            a.max_memory
        )));
    }
    std::fs::create_dir_all(&a.out).map_err(|e| {
        CliError::Input(format!(
            "{}: cannot create the output folder ({e})",
            a.out.display()
        ))
    })?;
    spanwind::report::begin_output(&a.out, "spanwind verify")
        .map_err(|e| CliError::Input(e.to_string()))?;
    let seeds: Vec<u64> = (1..=a.seeds).collect();
    let mut bar = Progress::new();
    let plan = VerifyPlan {
        buffeting_speeds: speeds,
        flutter: a.checks.contains(&Check::Flutter),
        vortex: a.checks.contains(&Check::Vortex),
        vortex_speeds,
        seeds,
        record_s: a.record,
        dt_s: a.dt,
        vortex_record_s: a.vortex_record,
    };
    let v = verify(&c, &plan, |i, n| bar.set("records", i, n));
    bar.finish();
    let io = |e: spanwind::report::ReportError| CliError::Input(e.to_string());
    let mut md = format!("# Time-domain cross-check: {}\n\nSeeds {:?}, records of {} s after a start-up of three decay times of the lightest-damped mode (at least 100 s; per speed in the table), Δt = {} s. Roger fits (3 lags, over each table's measured range), relative errors {:?}.\n\n", c.title, v.seeds, v.record_s, v.dt_s, v.rfa_errors.iter().map(|e| format!("{e:.4}")).collect::<Vec<_>>());
    if plan.buffeting_speeds.is_empty() {
        md += "## (a) Buffeting RMS\n\nNot asked for (--checks).\n\n";
    } else {
        let judged = v
            .buffeting
            .iter()
            .filter(|r| r.outside_table.is_empty())
            .count();
        md += &format!("## (a) Buffeting RMS\n\nσ is the frequency domain's RMS. A record of length T measures its RMS about its own mean, which for a mode whose decay time 1/(ζω) is not small against T is below σ: the expected record RMS E σ̂ and its spread follow from the spectrum (finite-record statistics of a Gaussian process: the variance of the record mean and of the sample variance from R(τ) = ∫S cos 2πnτ dn). The time-domain mean of the {} records' RMS must lie within ± z·sd/√records of E σ̂, with z = {:.3} the Šidák quantile for {judged} judged lines, so that the whole report fails by chance in at most one run in twenty. Peak factors (informative): Eq. 63 over one record and the records' mean max|x − x̄|/σ.\n\n| U (m/s) | node | DOF | start-up (s) | decay time (s) | σ frequency domain | E σ̂ (record of T) | ± | time domain (mean) | g freq. | g time | verdict |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n", v.seeds.len(), spanwind::time::verify::sidak_z(spanwind::time::verify::FAMILY_ALPHA, judged));
        for r in &v.buffeting {
            md += &format!(
                "| {:.2} | {} | {} | {:.0} | {:.0} | {:.5e} | {:.5e} | {:.2e} | {:.5e} | {:.2} | {:.2} | {} |\n",
                r.speed_m_s,
                r.node,
                r.dof,
                r.start_up_s,
                r.decay_time_s,
                r.frequency_domain,
                r.expected_record_rms,
                r.interval,
                r.time_domain_mean,
                r.peak_factor_frequency_domain,
                r.peak_factor_time_domain,
                if !r.outside_table.is_empty() {
                    format!(
                        "n/a: modes {:?} outside the derivative table",
                        r.outside_table
                    )
                } else if r.pass {
                    "pass".into()
                } else {
                    "FAIL".into()
                }
            );
        }
        if v.buffeting.iter().any(|r| !r.outside_table.is_empty()) {
            md += "\nn/a: at that speed a mode carrying more than 10 % of the DOF's variance has a reduced velocity U/(nB) outside the measured range of a member's derivative table. The frequency domain extrapolates the table (quasi-steadily by default); the rational fit of the time domain covers the measured range and extrapolates its own way, so the two domains solve different aerodynamics and the line is informative only.\n";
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
            md += &format!("Each mode's vortex-induced response simulated in time (`time/vortex.rs`): band-limited loads (Eq. 79) whose bandwidth (Eq. 78) and Ehsan & Bosch spanwise correlation (Eq. 86-87) follow the running RMS amplitude (moving average, τ = {:.0} s), integrated exactly; {:.0} s kept after a {:.0} s warm-up, started {}. The mean over the records must be within 10 % of the frequency-domain fixed point (Eq. 86-91); ± is the 95 % interval of that mean from the records' scatter (Student's t).\n\n| U (m/s) | mode | n (Hz) | U/(h n) | frequency domain σ_q | time domain σ_q (mean) | ± 95 % | difference | at node (m, rad): freq. / time | verdict |\n|---|---|---|---|---|---|---|---|---|---|\n", vx.tau_s, vx.record_s, vx.warmup_s, match vx.start { spanwind::time::vortex::VortexStart::Above => "above the largest possible response (the upper branch)", spanwind::time::vortex::VortexStart::Rest => "at rest" });
            let h = c.model.members.iter().find_map(|m| m.viv.as_ref().map(|s| s.height_m)).unwrap_or(1.0);
            for k in &vx.checks {
                md += &format!(
                    "| {:.2} | {} | {:.4} | {:.2} | {:.4e} | {:.4e} | {:.2e} | {:+.1} % | {} | {} |\n",
                    k.speed_m_s, k.mode, k.frequency_hz, k.speed_m_s / (h * k.frequency_hz),
                    k.frequency_domain, k.time_domain_mean, k.interval, 100.0 * k.relative_error,
                    k.at_node.map_or("–".to_string(), |(n, d, f, t)| format!("{d} {n}: {f:.3e} / {t:.3e}")),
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
    write_atomic(&a.out.join("verify.md"), md.as_bytes()).map_err(io)?;
    write_atomic(
        &a.out.join("verify.json"),
        serde_json::to_string_pretty(&v)
            .unwrap_or_default()
            .as_bytes(),
    )
    .map_err(io)?;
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
            &a.out.join("rms_check.png"),
            &Chart {
                title: "Buffeting RMS: time domain (mean of records) and frequency domain",
                x_label: "mean wind speed U (m/s)",
                y_label: "σ (m, rad)",
                x_scale: Scale::Linear,
                y_scale: Scale::Log,
                series,
            },
        )
        .map_err(io)?;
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
            &a.out.join("spectra_overlay.png"),
            &Chart {
                title: &title,
                x_label: "frequency n (Hz)",
                y_label: "S_x(n) (unit²/Hz)",
                x_scale: Scale::Log,
                y_scale: Scale::Log,
                series,
            },
        )
        .map_err(io)?;
    }
    if !v.flutter.decays.is_empty() {
        line_chart(
            &a.out.join("flutter_decays.png"),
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
        )
        .map_err(io)?;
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
                &a.out.join("vortex_check.png"),
                &Chart {
                    title:
                        "Vortex-induced modal RMS: time domain (mean of records) and fixed point",
                    x_label: "mean wind speed U (m/s)",
                    y_label: "σ_q (modal units)",
                    x_scale: Scale::Linear,
                    y_scale: Scale::Linear,
                    series,
                },
            )
            .map_err(io)?;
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
                &a.out.join("vortex_running.png"),
                &Chart {
                    title: "Running RMS amplitude of the vortex-induced response (first record)",
                    x_label: "time t (s)",
                    y_label: "running σ_q (modal units)",
                    x_scale: Scale::Linear,
                    y_scale: Scale::Linear,
                    series,
                },
            )
            .map_err(io)?;
        }
    }
    spanwind::report::finish_output(&a.out).map_err(|e| CliError::Input(e.to_string()))?;
    say!(
        "{}",
        if v.pass() {
            "verify: pass"
        } else {
            "verify: FAIL"
        }
    );
    say!("report in {}", a.out.join("verify.md").display());
    Ok(if v.pass() { 0 } else { 1 })
}
