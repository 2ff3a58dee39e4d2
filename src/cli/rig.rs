//! `spanwind rig`: synthetic trigger-release records of the section-model rig.

use super::progress::Progress;
use super::say;
use super::to_stderr;
use super::verify::parse_speeds;
use super::CliError;
use clap::Args;
use spanwind::report::write_atomic;
use spanwind::rig::file::load_rig;
use spanwind::rig::{run as run_test, Simulator};
use std::path::PathBuf;

/// Simulate the section-model rig of thesis §4.1 (rapier3d rigid body on eight inclined springs,
/// own spring/damper/self-excited forces, one solver iteration per step): for every flow speed
/// and repeat, lift the leeward edge, release, and record the two accelerometers through the
/// measuring chain (averaging, sampling, 16-bit quantisation, noise, gain error).
///
/// Writes DIR/record_<U>ms_<repeat>.csv (metadata with the true derivatives in its '#' lines)
/// for `spanwind identify DIR`. Repeat k at the i-th speed uses seed SEED + i·REPEATS + k
/// (noise and excitation streams; written in each record's metadata).
#[derive(Args, Debug)]
pub struct RigArgs {
    /// The rig file (TOML): `preset = "karkinen"` and optional tables [rig] (length_m, width_m,
    /// mass_kg_m, inertia_kg_m2_m, frequency_hz, damping, trigger_lift_m, spring_angle_deg),
    /// [instruments] (offset_m, averaging, sample_rate_hz, bits, range_m_s2, snr_db, gain_error)
    /// [excitation] (turbulence_intensity_w, turbulence_scale_m, vortex_c_rms, strouhal) and
    /// [flutter] (source = "flat_plate" | "table" | "rational_fit", file, lags);
    /// see data/karkinen-rig/rig.toml and the README.
    rig: PathBuf,
    /// Flow speeds, m/s: "a:b:step" or "u1,u2,...".
    #[arg(long)]
    speeds: String,
    /// Repeats per speed.
    #[arg(long, default_value_t = 5)]
    repeats: u64,
    /// Record length after the release, s.
    #[arg(long, default_value_t = 6.0)]
    record: f64,
    /// Simulator: rapier (the rig) or state-space (the exact linear reference).
    #[arg(long, value_enum, default_value_t = Sim::Rapier)]
    simulator: Sim,
    /// First seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum Sim {
    Rapier,
    StateSpace,
}

pub fn run(a: RigArgs) -> Result<(), CliError> {
    let (rig, inst, excitation) = load_rig(&a.rig).map_err(|e| CliError::Input(e.0))?;
    let speeds = parse_speeds(&a.speeds)
        .filter(|v| !v.is_empty() && v.iter().all(|u| u.is_finite() && *u >= 0.0))
        .ok_or_else(|| {
            CliError::Input(format!(
                "--speeds: '{}'; expected \"a:b:step\" or a comma list of speeds ≥ 0 in m/s",
                a.speeds
            ))
        })?;
    super::flag_range("record", a.record, 0.1, 600.0, "s")?;
    super::flag_range(
        "repeats",
        a.repeats as f64,
        1.0,
        1000.0,
        "releases per speed",
    )?;
    if speeds.len() > 1000 || speeds.iter().any(|u| *u > 300.0) {
        return Err(CliError::Input(format!(
            "--speeds: '{}' gives {} speeds up to {} m/s; expected at most 1000 speeds of 0 to 300 m/s",
            a.speeds,
            speeds.len(),
            speeds.iter().cloned().fold(0.0, f64::max)
        )));
    }
    // The simulation runs at sample_rate × averaging steps a second.
    let steps = speeds.len() as f64
        * a.repeats as f64
        * a.record
        * inst.sample_rate_hz
        * inst.averaging as f64;
    if steps > 2e10 {
        return Err(CliError::Input(format!(
            "--speeds/--repeats/--record: {steps:.2e} simulation steps (speeds × repeats × record × sample_rate_hz × averaging); expected at most 2e10 (hours of work): fewer speeds, repeats or a shorter record"
        )));
    }
    std::fs::create_dir_all(&a.out).map_err(|e| {
        CliError::Input(format!(
            "{}: cannot create the output folder ({e})",
            a.out.display()
        ))
    })?;
    let guard = spanwind::report::begin_output(&a.out, "spanwind rig")
        .map_err(|e| CliError::Input(e.to_string()))?;
    let sim = match a.simulator {
        Sim::Rapier => Simulator::Rapier,
        Sim::StateSpace => Simulator::StateSpace,
    };
    let mut bar = Progress::new();
    let total = speeds.len() * a.repeats as usize;
    let mut done = 0;
    let mut skipped = Vec::new();
    for (i, &u) in speeds.iter().enumerate() {
        for k in 0..a.repeats {
            let seed = spanwind::rig::record_seed(a.seed, i, a.repeats, k);
            match run_test(&rig, &inst, u, seed, sim, excitation.as_ref(), a.record) {
                Some(r) => {
                    let name = format!("record_{u:05.1}ms_{k:02}.csv");
                    write_atomic(&a.out.join(name), r.to_csv().as_bytes())
                        .map_err(|e| CliError::Input(e.to_string()))?;
                }
                None => {
                    skipped.push(u);
                    break;
                }
            }
            done += 1;
            bar.set("records", done, total);
        }
    }
    bar.finish();
    for u in skipped {
        to_stderr!("warning: {u} m/s is at or beyond flutter of the rig: no free decay, no record");
    }
    spanwind::report::finish_output(guard).map_err(|e| CliError::Input(e.to_string()))?;
    say!("records in {}", a.out.display());
    Ok(())
}
