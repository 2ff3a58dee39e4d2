//! `spanwind verify`: the time-domain cross-check of the frequency domain, as a Markdown report.

use super::progress::Progress;
use super::CliError;
use clap::Args;
use spanwind::report::plot::{line_chart, Chart, Scale, Series};
use spanwind::report::write_atomic;
use spanwind::time::verify::verify;
use std::path::PathBuf;

/// Cross-check the frequency-domain solver with the independent time-domain one: (a) buffeting
/// RMS of every output DOF at each speed (seeded records from `spanwind synth`'s field, loads of
/// Eq. 24-25 with admittance filters, Roger's self-excited forces, exact integration) against the
/// frequency-domain RMS and its 95 % sampling interval; (b) the flutter onset from the damping of
/// simulated free decays against the frequency-domain onset (within 2 %). (c), vortex lock-in in
/// time, is not built yet and is reported as such.
///
/// Writes DIR/verify.md, DIR/verify.json, DIR/rms_check.png, DIR/spectra_overlay.png and
/// DIR/flutter_decays.png; exits 1 if
/// a check fails.
#[derive(Args, Debug)]
pub struct VerifyArgs {
    /// The case file (TOML).
    case: PathBuf,
    /// Mean wind speeds for the buffeting check: "a:b:step" or "u1,u2,...".
    #[arg(long)]
    speeds: String,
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

fn parse_speeds(s: &str) -> Option<Vec<f64>> {
    if s.contains(':') {
        let p: Vec<f64> = s
            .split(':')
            .map(|x| x.trim().parse().ok())
            .collect::<Option<_>>()?;
        if p.len() != 3 || p[2].is_nan() || p[2] <= 0.0 || p[1] < p[0] {
            return None;
        }
        let n = ((p[1] - p[0]) / p[2] + 1e-9).floor() as usize;
        Some((0..=n).map(|i| p[0] + p[2] * i as f64).collect())
    } else {
        s.split(',').map(|x| x.trim().parse().ok()).collect()
    }
}

pub fn run(a: VerifyArgs) -> Result<i32, CliError> {
    let c = spanwind::case::load(&a.case)?;
    let speeds = parse_speeds(&a.speeds)
        .filter(|v| !v.is_empty() && v.iter().all(|u| u.is_finite() && *u > 0.0))
        .ok_or_else(|| {
            CliError::Input(format!(
                "--speeds: '{}'; expected \"a:b:step\" or a comma list of positive speeds in m/s",
                a.speeds
            ))
        })?;
    if c.analysis.output_nodes.is_empty() {
        return Err(CliError::Input(format!(
            "{}: analysis.output_nodes: empty; expected at least one node id",
            a.case.display()
        )));
    }
    if !(a.seeds >= 2 && a.record > 0.0 && a.dt > 0.0) {
        return Err(CliError::Input(
            "--seeds ≥ 2, --record > 0 and --dt > 0 are expected".into(),
        ));
    }
    std::fs::create_dir_all(&a.out).map_err(|e| {
        CliError::Input(format!(
            "{}: cannot create the output folder ({e})",
            a.out.display()
        ))
    })?;
    let seeds: Vec<u64> = (1..=a.seeds).collect();
    let mut bar = Progress::new();
    let v = verify(&c, &speeds, &seeds, a.record, a.dt, |i, n| {
        bar.set("records", i, n)
    });
    bar.finish();
    let io = |e: spanwind::report::ReportError| CliError::Input(e.to_string());
    let mut md = format!("# Time-domain cross-check: {}\n\nSeeds {:?}, records of {} s (100 s start-up dropped), Δt = {} s. Roger fits (3 lags), relative errors {:?}.\n\n", c.title, v.seeds, v.record_s, v.dt_s, v.rfa_errors.iter().map(|e| format!("{e:.4}")).collect::<Vec<_>>());
    md += "## (a) Buffeting RMS\n\nThe time-domain mean of the record RMS values must lie within the 95 % sampling interval of the frequency-domain value (Var σ̂² = (1/T)∫S_x² dn per record). Peak factors (informative): Eq. 63 over one record and the records' mean max|x − x̄|/σ.\n\n| U (m/s) | node | DOF | frequency domain | ± 95 % | time domain (mean) | g freq. | g time | verdict |\n|---|---|---|---|---|---|---|---|---|\n";
    for r in &v.buffeting {
        md += &format!(
            "| {:.2} | {} | {} | {:.5e} | {:.2e} | {:.5e} | {:.2} | {:.2} | {} |\n",
            r.speed_m_s,
            r.node,
            r.dof,
            r.frequency_domain,
            r.interval,
            r.time_domain_mean,
            r.peak_factor_frequency_domain,
            r.peak_factor_time_domain,
            if r.pass { "pass" } else { "FAIL" }
        );
    }
    md += "\n![RMS](rms_check.png)\n\nResponse spectra of the first output node at the highest speed: the records' Welch estimate over the frequency-domain S_x(n).\n\n![spectra](spectra_overlay.png)\n\n## (b) Flutter onset\n\n";
    match (v.flutter.frequency_domain_m_s, v.flutter.time_domain_m_s) {
        (Some(f), Some(t)) => md += &format!("Frequency domain {f:.3} m/s; zero crossing of the free-decay damping {t:.3} m/s ({:+.2} %). Verdict: {}.\n\n", 100.0 * (t - f) / f, if v.flutter.pass { "pass" } else { "FAIL" }),
        (Some(f), None) => md += &format!("Frequency domain {f:.3} m/s; the free-decay damping did not cross zero between 0.9 and 1.1 of it. Verdict: FAIL.\n\n"),
        (None, _) => md += "No frequency-domain flutter below 1.3 × the top speed: nothing to compare. Verdict: pass.\n\n",
    }
    md += "| U (m/s) | identified damping ratio |\n|---|---|\n";
    for (u, z) in &v.flutter.decays {
        md += &format!("| {u:.3} | {z:.5} |\n");
    }
    md += "\n![decays](flutter_decays.png)\n\n## (c) Vortex lock-in\n\nNot built yet (vortex shedding in time, issue 6 item 4): not run.\n";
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
    if let Some(top) = v
        .spectra
        .iter()
        .map(|s| s.speed_m_s)
        .fold(None, |a: Option<f64>, u| Some(a.map_or(u, |a| a.max(u))))
    {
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
        line_chart(&a.out.join("spectra_overlay.png"), &Chart { title: &format!("Response spectra at {top} m/s: time domain (Welch, mean of records) and frequency domain"), x_label: "frequency n (Hz)", y_label: "S_x(n) (unit²/Hz)", x_scale: Scale::Log, y_scale: Scale::Log, series }).map_err(io)?;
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
    println!(
        "{}",
        if v.pass() {
            "verify: pass"
        } else {
            "verify: FAIL"
        }
    );
    println!("report in {}", a.out.join("verify.md").display());
    Ok(if v.pass() { 0 } else { 1 })
}
