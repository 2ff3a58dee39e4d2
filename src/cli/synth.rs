//! `spanwind synth`: the turbulence field of a case at its loaded nodes.

use super::progress::Progress;
use super::{print_stdout, CliError};
use clap::{Args, ValueEnum};
use spanwind::report::write_atomic;
use spanwind::time::check::verify;
use spanwind::time::synth::{synthesize, Field, SynthOptions, SynthPath};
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
}

pub fn run(a: SynthArgs) -> Result<i32, CliError> {
    let c = spanwind::case::load(&a.case)?;
    if !(a.speed.is_finite() && a.speed > 0.0) {
        return Err(CliError::Input(format!(
            "--speed: {}; expected a positive mean wind speed in m/s",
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
    let mut bar = Progress::new();
    let f = synthesize(&c.model, &c.site, a.speed, &opt, |i, n| {
        bar.set("synthesis", i, n)
    })
    .map_err(|e| CliError::Input(format!("{}: {e}", a.case.display())))?;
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
    println!(
        "{} points × (u, w), {} steps of {} s, seed {}, {} factor; written to {}",
        f.points.len(),
        f.report.steps,
        f.dt_s,
        f.report.seed,
        f.report.path,
        a.out.display()
    );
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
