//! `spanwind flutter`: the flutter onset only, by both methods.

use super::progress::Progress;
use super::to_stderr;
use super::CliError;
use clap::Args;
use spanwind::freq::sweep::{flutter, FlutterRequest};
use std::path::PathBuf;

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
    let opt = FlutterRequest {
        pk_step_m_s: a.pk_step,
        pk_only: a.pk_only,
    }
    .options()
    .map_err(|p| CliError::Input(p.message("--pk-step")))?;
    let mut bar = Progress::new();
    let (pk, fl) = flutter(&c, &opt, |stage, i, n| bar.set(stage, i, n));
    bar.finish();
    if a.json {
        for w in &fl.warnings {
            to_stderr!("warning: {w}");
        }
        let obj = spanwind::report::flutter::json(&c, &pk, &fl);
        super::print_stdout(&format!("{obj}\n"));
        return Ok(());
    }
    super::print_stdout(&spanwind::report::flutter::text(&c, &pk, &fl));
    Ok(())
}
