//! `spanwind synth`: the turbulence field of a case at its loaded nodes.

use super::progress::Progress;
use super::say;
use super::to_stderr;
use super::{print_stdout, CliError};
use clap::{Args, ValueEnum};
use spanwind::report::write_atomic;
use spanwind::time::check::verify;
use spanwind::time::synth::{synthesize, synthesize_within, SynthOptions, SynthRequest};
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
    let c = super::load_case(&a.case)?;
    let req = SynthRequest {
        speed_m_s: a.speed,
        duration_s: a.duration,
        dt_s: a.dt,
        seed: a.seed,
        dense: a.dense,
        max_memory_gib: a.max_memory,
    };
    let (opt, max_bytes) = req
        .options()
        .map_err(|p| CliError::Input(p.message(flag(p.field))))?;
    super::flag_range("ensemble", a.ensemble as f64, 1.0, 1000.0, "records")?;
    // Every output checked, and the field's lock taken, before any work.
    let _lock = check_outputs(&a)?;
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
        to_stderr!(
            "warning: {} frequency bins had a target that was not positive definite (the joint u-w matrix); repaired, largest relative change {:.3e} at {:.4} Hz",
            f.report.repaired_bins, f.report.max_repair, f.report.worst_repair_hz
        );
    }
    let io = |e: spanwind::report::ReportError| CliError::Input(e.to_string());
    let bytes = match a.format {
        Format::Csv => spanwind::report::synth::csv(&c, &f).into_bytes(),
        Format::Bin => spanwind::report::synth::binary(&c, &f),
    };
    write_atomic(&a.out, &bytes).map_err(io)?;
    let meta = spanwind::report::synth::meta_json(&c, &a.case.display().to_string(), a.speed, &f);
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
        spanwind::report::synth::plots(&fields, &c.site.coherence, dir).map_err(io)?;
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

/// The outputs of `synth` before the work: `--out` a regular file (or new) in an existing
/// folder, never a device or a folder (its header is written beside it as OUT.json); the
/// `--plots` folder creatable and writable. Returns the lock of the field's file
/// (`.NAME.lock` beside it), held to the end of the run, so that two runs never mix a field
/// and another run's header.
fn check_outputs(a: &SynthArgs) -> Result<spanwind::report::OutputLock, CliError> {
    use spanwind::report::{path_kind, OutputLock, PathKind};
    let bad = |p: &std::path::Path, flag: &str, what: &str, expected: &str| {
        CliError::Input(format!(
            "--{flag}: {}: {what}; expected {expected}",
            p.display()
        ))
    };
    match path_kind(&a.out) {
        PathKind::Missing | PathKind::File => {}
        PathKind::Dir => {
            return Err(bad(
                &a.out,
                "out",
                "is a folder",
                "a file name for the field (its header goes beside it as NAME.json)",
            ))
        }
        PathKind::CharDevice | PathKind::Special => {
            return Err(bad(
                &a.out,
                "out",
                "is a device or special file",
                "a regular file name for the field (its header goes beside it as NAME.json)",
            ))
        }
    }
    let parent = a
        .out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    if path_kind(parent) != PathKind::Dir {
        return Err(bad(
            &a.out,
            "out",
            "its folder does not exist",
            "a file in an existing folder",
        ));
    }
    let name = a
        .out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let lock = OutputLock::acquire(&parent.join(format!(".{name}.lock")), "`spanwind synth`")
        .map_err(|e| CliError::Input(format!("--out: {e}")))?;
    if let Some(dir) = &a.plots {
        if !matches!(path_kind(dir), PathKind::Missing | PathKind::Dir) {
            return Err(bad(
                dir,
                "plots",
                "is not a folder",
                "a folder for the charts (created if missing)",
            ));
        }
        let probe = dir.join(".spanwind-probe");
        std::fs::create_dir_all(dir)
            .and_then(|_| std::fs::write(&probe, b""))
            .and_then(|_| std::fs::remove_file(&probe))
            .map_err(|e| {
                bad(
                    dir,
                    "plots",
                    &format!("cannot be written ({e})"),
                    "a writable folder for the charts",
                )
            })?;
    }
    Ok(lock)
}

/// The flag of a field of [`SynthRequest`].
fn flag(field: &str) -> &str {
    match field {
        "speed_m_s" => "--speed",
        "duration_s" => "--duration",
        "dt_s" => "--dt",
        "max_memory_gib" => "--max-memory",
        other => other,
    }
}
