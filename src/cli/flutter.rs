//! `spanwind flutter`: the flutter onset only, by both methods.

use super::progress::Progress;
use super::CliError;
use clap::Args;
use spanwind::freq::sweep::{flutter, SweepOptions};
use std::fmt::Write as _;
use std::path::PathBuf;

macro_rules! outln {
    ($o:expr) => {{ let _ = writeln!($o); }};
    ($o:expr, $($t:tt)*) => {{ let _ = writeln!($o, $($t)*); }};
}
macro_rules! out {
    ($o:expr, $($t:tt)*) => {{ let _ = write!($o, $($t)*); }};
}

/// Flutter onset of a case by two independent methods: (a) the thesis's spectral-peak method
/// (the half-power width of each modal response peak goes to zero as U rises) and (b) a p-k
/// complex-eigenvalue iteration with modes tracked by eigenvector continuity. Prints the flutter
/// speed, frequency and mode, and every mode's in-wind frequency and damping ratio at each of
/// the case's wind speeds.
#[derive(Args, Debug)]
pub struct FlutterArgs {
    /// The case file (TOML).
    case: PathBuf,
    /// Print one JSON object: speed_m_s, frequency_hz, mode (1-based), method (both results),
    /// agreement_percent and modes (per mode the in-wind frequency and damping at each speed).
    #[arg(long)]
    json: bool,
    /// Largest speed step of the p-k mode tracking, m/s (0.001-10). Each branch is continued by
    /// Newton's method on its eigenpair; the step halves (down to 1/64 of this) wherever a
    /// branch's eigenvector or eigenvalue changes too much in one step, and full eigenvalue
    /// solves take over below that.
    #[arg(long, default_value_t = spanwind::freq::sweep::PK_STEP_M_S)]
    pk_step: f64,
    /// Skip the spectral-peak method (a) and report the p-k result only (faster).
    #[arg(long)]
    pk_only: bool,
}

pub fn run(a: FlutterArgs) -> Result<(), CliError> {
    let c = super::load_with_speeds(&a.case)?;
    super::flag_range("pk-step", a.pk_step, 1e-3, 10.0, "m/s")?;
    let opt = SweepOptions {
        pk_step_m_s: a.pk_step,
        spectral_peak: !a.pk_only,
        ..Default::default()
    };
    let mut bar = Progress::new();
    let (pk, fl) = flutter(&c, &opt, |stage, i, n| bar.set(stage, i, n));
    bar.finish();
    let m = c.model.modes.len();
    let modes: Vec<serde_json::Value> = (0..m)
        .map(|i| {
            serde_json::json!({
                "mode": i + 1,
                "still_air_frequency_hz": c.model.modes.frequencies_hz[i],
                "speeds_m_s": pk.speeds_m_s,
                "frequency_hz": pk.frequency_hz.iter().map(|r| r[i]).collect::<Vec<_>>(),
                "damping_ratio": pk.damping.iter().map(|r| r[i]).collect::<Vec<_>>(),
                "branch_ended_m_s": pk.branch_ended_m_s.get(i).copied().flatten(),
            })
        })
        .collect();
    let obj = serde_json::json!({
        "title": c.title,
        "speed_m_s": fl.speed_m_s,
        "frequency_hz": fl.frequency_hz,
        "mode": fl.mode,
        "method": fl.method,
        "agreement_percent": fl.agreement_percent,
        "searched_to_m_s": fl.searched_to_m_s,
        "modes": modes,
    });
    if a.json {
        super::print_stdout(&format!("{obj}\n"));
        return Ok(());
    }
    let mut o = String::new();
    outln!(o, "{}", c.title);
    match (fl.speed_m_s, fl.frequency_hz, fl.mode) {
        (Some(u), Some(f), Some(md)) => {
            outln!(
                o,
                "  flutter onset: U = {u:.3} m/s, n = {f:.4} Hz, mode {md}"
            )
        }
        _ => outln!(
            o,
            "  no flutter below {:.1} m/s",
            fl.searched_to_m_s.unwrap_or(0.0)
        ),
    }
    for (name, onset) in [
        ("spectral peak (a)", fl.method.spectral_peak),
        ("p-k eigenvalue (b)", fl.method.pk_eigen),
    ] {
        match onset {
            Some(x) => outln!(
                o,
                "    {name:<20} U = {:.3} m/s, n = {:.4} Hz, mode {}",
                x.speed_m_s,
                x.frequency_hz,
                x.mode
            ),
            None => outln!(
                o,
                "    {name:<20} none below {:.1} m/s",
                fl.searched_to_m_s.unwrap_or(0.0)
            ),
        }
    }
    for (i, u) in pk.branch_ended_m_s.iter().enumerate() {
        if let Some(u) = u {
            outln!(o, "  the p-k branch of mode {} ends at {u:.2} m/s (no root of its own: it became non-oscillatory or met another branch's root)", i + 1);
        }
    }
    if let Some(p) = fl.agreement_percent {
        outln!(o, "    agreement {p:.2e} %");
    }
    outln!(o, "  in-wind frequency (Hz) / damping ratio:");
    out!(o, "    {:>7}", "U m/s");
    for i in 0..m {
        out!(o, " {:>16}", format!("mode {}", i + 1));
    }
    outln!(o);
    for (s, u) in pk.speeds_m_s.iter().enumerate() {
        out!(o, "    {u:>7.2}");
        for i in 0..m {
            let (f, z) = (pk.frequency_hz[s][i], pk.damping[s][i]);
            if f.is_finite() && z.is_finite() {
                out!(o, " {f:>8.4}/{z:<7.4}");
            } else {
                out!(o, " {:>16}", "ended");
            }
        }
        outln!(o);
    }
    super::print_stdout(&o);
    Ok(())
}
