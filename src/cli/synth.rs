//! `spanwind synth`: the turbulence field of a case at its loaded nodes.

use super::progress::Progress;
use super::say;
use super::{print_stdout, CliError};
use clap::{Args, ValueEnum};
use spanwind::report::write_atomic;
use spanwind::time::check::verify;
use spanwind::time::synth::{synthesize, synthesize_within, Field, SynthOptions, SynthPath};
use std::path::PathBuf;

/// Output format of the field.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Format {
    /// time_s, then u_<node id> and w_<node id> for every point (m/s fluctuations).
    Csv,
    /// The compact little-endian binary of the README ("SPWF" header, f32 samples).
    Bin,
}

/// Synthesise u and w (fluctuations about the mean, m/s) at every loaded node of a case by the
/// double-indexed spectral representation (ESDU or the case's spectra, the u-w co-spectrum and
/// the case's coherence). Seeded: the same seed gives the same field on any number of threads.
///
/// Writes FILE (CSV or binary) and FILE.json (seed, time step, points with node ids, lateral
/// and vertical positions and mean speeds, the factorisation used and any repair of a bin whose
/// target was not positive definite).
#[derive(Args, Debug)]
pub struct SynthArgs {
    /// The case file (TOML).
    case: PathBuf,
    /// Mean wind speed at the case's reference height, m/s.
    #[arg(long)]
    speed: f64,
    /// Record length, s.
    #[arg(long, default_value_t = 600.0)]
    duration: f64,
    /// Time step, s (the field holds frequencies up to 1/(2 dt)).
    #[arg(long, default_value_t = 0.1)]
    dt: f64,
    /// Seed of the random phases (ChaCha8).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output file.
    #[arg(long)]
    out: PathBuf,
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    format: Format,
    /// Dense Cholesky factor everywhere (the O(N) Markov factor's oracle; slower).
    #[arg(long)]
    dense: bool,
    /// Print the verification of the produced record against its targets (variance, skewness,
    /// kurtosis, octave-band spectra, co-coherence, u-w co-spectrum) with tolerances from the
    /// sampling error; exits 1 if a check fails.
    #[arg(long)]
    check: bool,
    /// Write PNG charts of the record's Welch spectra, co-coherence and u-w co-spectrum
    /// against their targets to this folder.
    #[arg(long)]
    plots: Option<PathBuf>,
    /// With --plots: average the charts' Welch estimates over this many records (seeds SEED,
    /// SEED + 1, ...), the ensemble view of the validation report.
    #[arg(long, default_value_t = 1)]
    ensemble: u64,
    /// Refuse a field that needs more memory than this, GiB (estimated before allocating).
    #[arg(long, default_value_t = 8.0)]
    max_memory: f64,
}

pub fn run(a: SynthArgs) -> Result<i32, CliError> {
    let c = spanwind::case::load(&a.case)?;
    if !(a.speed.is_finite() && a.speed > 0.0 && a.speed <= 300.0) {
        return Err(CliError::Input(format!(
            "--speed: {} is out of range; expected a mean wind speed above 0 and at most 300 m/s",
            a.speed
        )));
    }
    let opt = SynthOptions {
        duration_s: a.duration,
        dt_s: a.dt,
        seed: a.seed,
        path: if a.dense {
            SynthPath::Dense
        } else {
            SynthPath::Auto
        },
    };
    super::flag_range("max-memory", a.max_memory, 1e-3, 1e4, "GiB")?;
    super::flag_range("ensemble", a.ensemble as f64, 1.0, 1000.0, "records")?;
    let max_bytes = (a.max_memory * 1024.0 * 1024.0 * 1024.0).min(u64::MAX as f64) as u64;
    let mut bar = Progress::new();
    let f = synthesize_within(&c.model, &c.site, a.speed, &opt, max_bytes, |i, n| {
        bar.set("synthesis", i, n)
    })
    .map_err(|e| {
        let flag = if matches!(e, spanwind::time::synth::SynthError::TooLarge { .. }) {
            "--duration/--dt: "
        } else {
            ""
        };
        CliError::Input(format!("{}: {flag}{e}", a.case.display()))
    })?;
    bar.finish();
    if f.report.repaired_bins > 0 {
        eprintln!(
            "warning: {} frequency bins had a target that was not positive definite (the joint u-w matrix); repaired, largest relative change {:.3e} at {:.4} Hz",
            f.report.repaired_bins, f.report.max_repair, f.report.worst_repair_hz
        );
    }
    let io = |e: spanwind::report::ReportError| CliError::Input(e.to_string());
    let bytes = match a.format {
        Format::Csv => csv(&c, &f).into_bytes(),
        Format::Bin => binary(&c, &f),
    };
    write_atomic(&a.out, &bytes).map_err(io)?;
    let meta = serde_json::json!({
        "case": a.case.display().to_string(),
        "speed_m_s": a.speed,
        "dt_s": f.dt_s,
        "duration_s": f.report.steps as f64 * f.dt_s,
        "report": f.report,
        "points": f.points.iter().map(|p| serde_json::json!({
            "node": c.model.nodes[p.node].id,
            "lateral_m": p.lateral_m,
            "height_m": p.height_m,
            "mean_speed_m_s": p.turbulence.mean_speed,
            "sigma_u_m_s": p.turbulence.sigma_u,
            "sigma_w_m_s": p.turbulence.sigma_w,
        })).collect::<Vec<_>>(),
    });
    let mut side = a.out.clone().into_os_string();
    side.push(".json");
    write_atomic(
        &PathBuf::from(side),
        serde_json::to_string_pretty(&meta)
            .unwrap_or_default()
            .as_bytes(),
    )
    .map_err(io)?;
    say!(
        "{} points × (u, w), {} steps of {} s, seed {}, {} factor; written to {}",
        f.points.len(),
        f.report.steps,
        f.dt_s,
        f.report.seed,
        f.report.path,
        a.out.display()
    );
    if let Some(dir) = &a.plots {
        let mut fields = vec![f.clone()];
        for e in 1..a.ensemble.max(1) {
            let o = SynthOptions {
                seed: a.seed + e,
                ..opt
            };
            fields.push(
                synthesize(&c.model, &c.site, a.speed, &o, |_, _| ())
                    .map_err(|e| CliError::Input(format!("{}: {e}", a.case.display())))?,
            );
        }
        plots(&fields, &c.site.coherence, dir)?;
    }
    if a.check {
        let lines = verify(&f, &c.site.coherence);
        let mut t = format!(
            "{:<58} {:>12} {:>12} {:>10}  result\n",
            "check", "estimate", "target", "± tol"
        );
        let mut ok = true;
        for l in &lines {
            ok &= l.pass;
            t += &format!(
                "{:<58} {:>12.5} {:>12.5} {:>10.4}  {}\n",
                l.what,
                l.estimate,
                l.target,
                l.tolerance,
                if l.pass { "pass" } else { "FAIL" }
            );
        }
        print_stdout(&t);
        return Ok(if ok { 0 } else { 1 });
    }
    Ok(0)
}

fn csv(c: &spanwind::case::Case, f: &Field) -> String {
    let mut s = String::from("time_s");
    for p in &f.points {
        s += &format!(",u_{}", c.model.nodes[p.node].id);
    }
    for p in &f.points {
        s += &format!(",w_{}", c.model.nodes[p.node].id);
    }
    s.push('\n');
    for i in 0..f.report.steps {
        s += &format!("{}", i as f64 * f.dt_s);
        for r in f.u.iter().chain(&f.w) {
            s += &format!(",{:.6}", r[i]);
        }
        s.push('\n');
    }
    s
}

/// "SPWF" | version u32 = 1 | points u32 | steps u32 | dt f64 | seed u64 | node ids i64 × points |
/// u f32 × points × steps (point-major) | w f32 × points × steps. Little endian.
fn binary(c: &spanwind::case::Case, f: &Field) -> Vec<u8> {
    let mut b = Vec::with_capacity(32 + 8 * f.points.len() * (1 + f.report.steps));
    b.extend_from_slice(b"SPWF");
    b.extend_from_slice(&1u32.to_le_bytes());
    b.extend_from_slice(&(f.points.len() as u32).to_le_bytes());
    b.extend_from_slice(&(f.report.steps as u32).to_le_bytes());
    b.extend_from_slice(&f.dt_s.to_le_bytes());
    b.extend_from_slice(&f.report.seed.to_le_bytes());
    for p in &f.points {
        b.extend_from_slice(&c.model.nodes[p.node].id.to_le_bytes());
    }
    for r in f.u.iter().chain(&f.w) {
        for v in r {
            b.extend_from_slice(&(*v as f32).to_le_bytes());
        }
    }
    b
}

/// Welch spectra (u, w) of the middle point, co-coherence of u at three separations and the u-w
/// co-spectrum, each against its target.
fn plots(
    fields: &[Field],
    coh: &spanwind::wind::CoherenceModel,
    dir: &std::path::Path,
) -> Result<(), CliError> {
    use num_complex::Complex64;
    use spanwind::report::plot::{line_chart, Chart, Scale, Series};
    let f = &fields[0];
    // Welch estimates averaged over the ensemble.
    let welch_cross =
        |x: &dyn Fn(&Field) -> &Vec<f64>, y: &dyn Fn(&Field) -> &Vec<f64>, dt: f64, seg: usize| {
            let mut fr = Vec::new();
            let mut acc: Vec<Complex64> = Vec::new();
            for g in fields {
                let (f0, s) = spanwind::time::stats::welch_cross(x(g), y(g), dt, seg);
                if acc.is_empty() {
                    acc = vec![Complex64::new(0.0, 0.0); s.len()];
                    fr = f0;
                }
                for (a, b) in acc.iter_mut().zip(&s) {
                    *a += b / fields.len() as f64;
                }
            }
            (fr, acc)
        };
    std::fs::create_dir_all(dir).map_err(|e| {
        CliError::Input(format!("{}: cannot create the folder ({e})", dir.display()))
    })?;
    let io = |e: spanwind::report::ReportError| CliError::Input(e.to_string());
    let k = f.points.len() / 2;
    let pt = f.points[k].turbulence;
    let seg = (f.report.steps / 16).max(64);
    let (fr, suu) = welch_cross(&|g| &g.u[k], &|g| &g.u[k], f.dt_s, seg);
    let (_, sww) = welch_cross(&|g| &g.w[k], &|g| &g.w[k], f.dt_s, seg);
    let (_, suw) = welch_cross(&|g| &g.u[k], &|g| &g.w[k], f.dt_s, seg);
    let ser = |label: &str, ys: Vec<f64>| Series {
        label: label.into(),
        points: fr.iter().copied().zip(ys).collect(),
    };
    line_chart(
        &dir.join("spectra.png"),
        &Chart {
            title: &format!(
                "One-point spectra at point {k}: Welch estimate ({} records) and target",
                fields.len()
            ),
            x_label: "frequency n (Hz)",
            y_label: "S(n) (m²/s)",
            x_scale: Scale::Log,
            y_scale: Scale::Log,
            series: vec![
                ser("S_uu record", suu.iter().map(|v| v.re).collect()),
                ser("S_uu target", fr.iter().map(|n| pt.s_uu(*n)).collect()),
                ser("S_ww record", sww.iter().map(|v| v.re).collect()),
                ser("S_ww target", fr.iter().map(|n| pt.s_ww(*n)).collect()),
            ],
        },
    )
    .map_err(io)?;
    line_chart(
        &dir.join("uw_cospectrum.png"),
        &Chart {
            title: "u-w co-spectrum (−S_uw; Eq. 41): Welch estimate and target",
            x_label: "frequency n (Hz)",
            y_label: "−S_uw(n) (m²/s)",
            x_scale: Scale::Log,
            y_scale: Scale::Log,
            series: vec![
                ser("record", suw.iter().map(|v| -v.re).collect()),
                ser("target", fr.iter().map(|n| pt.s_uw(*n).abs()).collect()),
            ],
        },
    )
    .map_err(io)?;
    let n = f.points.len();
    if n >= 4 {
        let mut series = Vec::new();
        for b in [1, n / 4, n / 2] {
            let dy = (f.points[b].lateral_m - f.points[0].lateral_m).abs();
            let (_, sab) = welch_cross(&|g| &g.u[0], &|g| &g.u[b], f.dt_s, seg);
            let (_, saa) = welch_cross(&|g| &g.u[0], &|g| &g.u[0], f.dt_s, seg);
            let (_, sbb) = welch_cross(&|g| &g.u[b], &|g| &g.u[b], f.dt_s, seg);
            series.push(ser(
                &format!("record Δy = {dy:.0} m"),
                (0..fr.len())
                    .map(|i| sab[i].re / (saa[i].re * sbb[i].re).sqrt())
                    .collect(),
            ));
            if let spanwind::wind::CoherenceModel::Exponential { cu, .. } = coh {
                series.push(ser(
                    &format!("target Δy = {dy:.0} m"),
                    fr.iter()
                        .map(|nn| (-cu[1] * nn * dy / pt.mean_speed).exp())
                        .collect(),
                ));
            }
        }
        line_chart(
            &dir.join("coherence.png"),
            &Chart {
                title: "Co-coherence of u between point 0 and three others",
                x_label: "frequency n (Hz)",
                y_label: "co-coherence",
                x_scale: Scale::Log,
                y_scale: Scale::Linear,
                series,
            },
        )
        .map_err(io)?;
    }
    Ok(())
}
