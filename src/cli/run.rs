//! `spanwind run`: the whole wind-speed sweep of a case, written as JSON, CSV and PNG.

use super::progress::Progress;
use super::say;
use super::to_stderr;
use super::CliError;
use clap::Args;
use spanwind::freq::loads::CoherencePath;
use spanwind::freq::sweep::{near_flutter_spectra, run as sweep, SweepOptions};
use std::path::PathBuf;

/// Sweep a case's wind speeds (ascending): static response and divergence, in-wind modes,
/// coupled buffeting with all 18 flutter derivatives, and the flutter onset by both methods.
///
/// Writes to DIR: summary.json (schema in the README), rms.csv, static.csv, modes.csv,
/// spectra.csv, and the PNG charts rms_vs_speed.png, peak_vs_speed.png, modes_frequency.png,
/// modes_damping.png and, when the case flutters below its top speed, spectra_near_flutter.png.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// The case file (TOML).
    case: PathBuf,
    /// Output folder (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// Use the plain dense coherence products everywhere: no O(N) recursion, every pair's
    /// coherence computed (the test oracle of the fast paths; slower).
    #[arg(long)]
    dense: bool,
    /// A convergence check, 1-16: the fixed grid's spacings are divided by this factor (2
    /// halves them); the adaptive grid's variance tolerance by its square.
    #[arg(long, default_value_t = 1.0)]
    grid_refine: f64,
    /// Refuse a sweep that needs more memory than this, GiB (estimated before allocating: on
    /// the dense coherence representation the N(N + 1)/2 node pairs and three N × N matrices
    /// per thread for N loaded nodes, none of it on the hierarchical one; the kept spectra).
    #[arg(long, default_value_t = 8.0)]
    max_memory: f64,
}

pub fn run(a: RunArgs) -> Result<(), CliError> {
    let c = super::load_with_speeds(&a.case)?;
    if c.analysis.output_nodes.is_empty() {
        return Err(CliError::Input(format!(
            "{}: analysis.output_nodes: empty; expected at least one node id to report",
            a.case.display()
        )));
    }
    if !(a.grid_refine >= 1.0 && a.grid_refine <= 16.0) {
        return Err(CliError::Input(format!(
            "--grid-refine: {} is out of range; expected a factor from 1 to 16",
            a.grid_refine
        )));
    }
    super::flag_range("max-memory", a.max_memory, 1e-3, 1e4, "GiB")?;
    let path = if a.dense {
        CoherencePath::Dense
    } else {
        CoherencePath::Fast
    };
    let need = spanwind::freq::sweep::memory_estimate_bytes(&c, a.grid_refine, path);
    let gib = (1u64 << 30) as f64;
    if need as f64 > a.max_memory * gib {
        return Err(CliError::Input(format!(
            "{}: the sweep needs about {:.2} GiB ({} loaded nodes, {} speeds, the frequency grid × --grid-refine {}), above --max-memory {} GiB; expected fewer nodes or speeds, coarser frequency steps, or a larger --max-memory",
            a.case.display(),
            need as f64 / gib,
            c.model.members.iter().map(|m| m.nodes.len()).sum::<usize>(),
            c.analysis.wind_speeds_m_s.len(),
            a.grid_refine,
            a.max_memory
        )));
    }
    std::fs::create_dir_all(&a.out).map_err(|e| {
        CliError::Input(format!(
            "{}: cannot create the output folder ({e})",
            a.out.display()
        ))
    })?;
    let opt = SweepOptions {
        path: if a.dense {
            CoherencePath::Dense
        } else {
            CoherencePath::Fast
        },
        grid_refine: a.grid_refine,
        ..Default::default()
    };
    let mut bar = Progress::new();
    let s = sweep(&c, &opt, |stage, i, n| bar.set(stage, i, n));
    let near = near_flutter_spectra(&c, &s, &opt);
    bar.finish();
    for w in &s.warnings {
        to_stderr!("warning: {w}");
    }
    // A non-finite response is never written as a result: name where it arose and stop before
    // any file is written.
    if let Some(at) = spanwind::report::run::first_non_finite(&s) {
        return Err(CliError::Input(format!(
            "{}: the response {at} is not a finite number; check the case's loaded nodes (heights, interference lengths, coefficients)",
            a.case.display()
        )));
    }
    spanwind::report::run::write(&c, &s, &near, &a.out)
        .map_err(|e| CliError::Input(e.to_string()))?;
    let fl = &s.flutter;
    match (fl.speed_m_s, fl.frequency_hz, fl.mode) {
        (Some(u), Some(f), Some(m)) => say!("flutter: {u:.3} m/s, {f:.4} Hz, mode {m}"),
        _ => say!(
            "flutter: none below {:.1} m/s",
            c.analysis.wind_speeds_m_s.last().copied().unwrap_or(0.0)
        ),
    }
    match s.divergence_speed_m_s {
        Some(u) => say!("divergence: {u:.3} m/s"),
        None => say!("divergence: none below the top speed"),
    }
    say!("results in {}", a.out.display());
    Ok(())
}
