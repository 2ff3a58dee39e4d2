//! `spanwind verify`: the time-domain cross-check of the frequency domain, as a Markdown report.

use super::progress::Progress;
use super::say;
use super::CliError;
use clap::Args;
use spanwind::time::verify::{
    size_for_resolution, verify, verify_prepared, ResolveLimits, VerifyPlan,
};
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
    /// The resolution every judged buffeting line must reach: the smallest relative difference
    /// between the time domain and the frequency domain it detects (with 80 % probability, at
    /// the report's Šidák level), e.g. "2%" or "0.02". The seeds and, where the lightest-damped
    /// mode needs it, the record length (--record × 2^k) are chosen for it from the frequency
    /// domain's finite-record statistics before any record is made; what was chosen and the
    /// estimated time are printed first. Refused, with the numbers, when the memory limit or
    /// --max-minutes would be passed.
    #[arg(long, default_value = "2%", conflicts_with = "seeds")]
    resolve: String,
    /// A fixed number of records per speed (seeds 1..N) instead of --resolve; every line then
    /// states the resolution it reached.
    #[arg(long)]
    seeds: Option<u64>,
    /// The DOFs whose buffeting lines are judged, comma-separated (xi, eta, theta); the others are
    /// reported with their resolution but take no verdict.
    #[arg(long, value_delimiter = ',', default_value = "xi,eta,theta")]
    dofs: Vec<Dof>,
    /// Refuse a verification whose buffeting records are estimated (from a short calibration
    /// record) to take longer than this, minutes.
    #[arg(long, default_value_t = 120.0)]
    max_minutes: f64,
    /// Record length after the start-up that is dropped (three decay times of the
    /// lightest-damped mode, at least 100 s), s; with --resolve the shortest record tried.
    #[arg(long, default_value_t = 600.0)]
    record: f64,
    /// Time step, s.
    #[arg(long, default_value_t = 0.1)]
    dt: f64,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

/// A DOF of the deck's buffeting lines.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dof {
    Xi,
    Eta,
    Theta,
}

/// "2%" or "0.02" as a relative resolution.
fn parse_resolution(s: &str) -> Option<f64> {
    let t = s.trim();
    let v = match t.strip_suffix('%') {
        Some(p) => p.trim().parse::<f64>().ok()? / 100.0,
        None => t.parse::<f64>().ok()?,
    };
    (v.is_finite() && (1e-4..=1.0).contains(&v)).then_some(v)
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
    let c = super::load_case(&a.case)?;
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
    if let Some(n) = a.seeds {
        super::flag_range(
            "seeds",
            n as f64,
            2.0,
            1000.0,
            "records per speed (the sampling interval needs at least two)",
        )?;
    }
    let target = match a.seeds {
        Some(_) => None,
        None => Some(parse_resolution(&a.resolve).ok_or_else(|| {
            CliError::Input(format!(
                "--resolve: '{}'; expected a resolution such as \"2%\" or 0.02, from 0.01 % to 100 %",
                a.resolve
            ))
        })?),
    };
    super::flag_range("max-minutes", a.max_minutes, 0.01, 1e6, "minutes")?;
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
    let seeds: Vec<u64> = (1..=a.seeds.unwrap_or(8)).collect();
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
        judged_dofs: [Dof::Xi, Dof::Eta, Dof::Theta].map(|d| a.dofs.contains(&d)),
    };
    let (v, choice) = match target {
        Some(t) if !plan.buffeting_speeds.is_empty() => {
            say!("verify: sizing the records for a resolution of {:.2} % (frequency domain at every speed)", 100.0 * t);
            let limits = ResolveLimits {
                max_seeds: 1000,
                max_record_s: 1e6,
                max_memory_bytes: limit,
            };
            let sized = size_for_resolution(&c, &plan, t, &limits, 60.0 * a.max_minutes)
                .map_err(|e| CliError::Input(format!("--resolve: {e}")))?;
            let ch = &sized.choice;
            say!(
                "verify: {} seeds × records of {:.0} s at {} speeds ({} judged lines, worst {} at {:.2} %); {} steps of {} points, estimated {:.1} min",
                ch.seeds,
                ch.record_s,
                sized.setups.iter().flatten().count(),
                ch.judged_lines,
                ch.worst_line,
                100.0 * ch.worst_resolution,
                ch.total_steps,
                ch.points,
                sized.estimated_s / 60.0
            );
            for (t, n, steps, mem) in &ch.considered {
                say!(
                    "  record {t:.0} s: {n} seeds, {steps} steps, {:.2} GiB a record",
                    *mem as f64 / (1u64 << 30) as f64
                );
            }
            std::fs::create_dir_all(&a.out).map_err(|e| {
                CliError::Input(format!(
                    "{}: cannot create the output folder ({e})",
                    a.out.display()
                ))
            })?;
            let v = verify_prepared(&c, &sized.plan, &sized.setup, &sized.setups, |i, n| {
                bar.set("records", i, n)
            });
            (v, Some(sized.choice))
        }
        _ => {
            std::fs::create_dir_all(&a.out).map_err(|e| {
                CliError::Input(format!(
                    "{}: cannot create the output folder ({e})",
                    a.out.display()
                ))
            })?;
            (verify(&c, &plan, |i, n| bar.set("records", i, n)), None)
        }
    };
    let mut v = v;
    v.resolve = choice;
    bar.finish();
    spanwind::report::verify::write(&c, &v, !plan.buffeting_speeds.is_empty(), &a.out)
        .map_err(|e| CliError::Input(e.to_string()))?;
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
