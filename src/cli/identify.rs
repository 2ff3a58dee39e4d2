//! `spanwind identify`: the eight flutter derivatives from a folder of rig records.

use super::to_stderr;
use super::CliError;
use clap::Args;
use spanwind::ident::{identify, IdentOptions, Identified, Method};
use spanwind::rig::Record;
use std::path::PathBuf;

/// Identify H1*-H4*, A1*-A4* from every record_*.csv in DIR by the instrumental-variable method
/// of thesis §4.1.3 refined by output error (or IV alone, or ordinary least squares): heave and
/// torsion from the two channels, the ARMA model (Eq. 104-107), OLS (Eq. 111), IV iterations
/// (Eq. 115) with initial conditions consistent with the trigger (Eq. 116), the output-error fit
/// of the model's noise-free response, the matrix logarithm and Eq. 110, then Eq. 100.
///
/// Writes DIR/identified.csv (every record), DIR/derivatives.csv (mean and standard deviation
/// over the repeats per speed, with the truth), DIR/accuracy.csv (errors relative to each
/// derivative's range over the speeds), DIR/identify.json, DIR/derivatives_h.png,
/// DIR/derivatives_a.png (against U/(nB)), DIR/damping.png (Fig. 16), DIR/fit_heave.png and DIR/fit_torsion.png (Fig. 17: the
/// first 2 s of the record at the highest speed).
#[derive(Args, Debug)]
pub struct IdentifyArgs {
    /// Folder written by `spanwind rig`.
    dir: PathBuf,
    /// Estimator: output-error (the IV estimate of Eq. 115 refined to the maximum-likelihood
    /// fit of the noise-free ARMA response; it reaches the Cramér–Rao bound under white
    /// measurement noise), iv (the thesis's Eq. 115 alone) or ols (Eq. 111).
    #[arg(long, value_enum, default_value_t = M::OutputError)]
    method: M,
    /// Time-origin shift past the trigger, s (Table 2).
    #[arg(long, default_value_t = 0.0)]
    shift: f64,
    /// Samples per record after the shift (default: all).
    #[arg(long)]
    samples: Option<usize>,
    /// Ideal FFT band-pass "lo:hi" in Hz (default: none; see the README on why).
    #[arg(long)]
    band: Option<String>,
    /// Average blocks of this many samples first (keeps Eq. 104 exact, divides white-noise
    /// variance by it). 3 takes the thesis's 300 Hz to 100 Hz, still 7.7 samples per period of
    /// a 13 Hz torsion mode.
    #[arg(long, default_value_t = 3)]
    decimate: usize,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum M {
    #[value(alias = "oe")]
    OutputError,
    Iv,
    Ols,
}

pub fn run(a: IdentifyArgs) -> Result<(), CliError> {
    super::flag_range("shift", a.shift, 0.0, 600.0, "s past the trigger")?;
    super::flag_range(
        "decimate",
        a.decimate as f64,
        1.0,
        1000.0,
        "samples per block",
    )?;
    if let Some(n) = a.samples {
        super::flag_range("samples", n as f64, 16.0, 1e8, "samples")?;
    }
    let band = match &a.band {
        None => None,
        Some(s) => {
            let p: Vec<f64> = s.split(':').filter_map(|x| x.trim().parse().ok()).collect();
            if p.len() != 2 || !(p[0] >= 0.0 && p[1] > p[0]) {
                return Err(CliError::Input(format!(
                    "--band: '{s}'; expected \"lo:hi\" in Hz with 0 ≤ lo < hi"
                )));
            }
            Some((p[0], p[1]))
        }
    };
    let opt = IdentOptions {
        method: match a.method {
            M::OutputError => Method::OutputError,
            M::Iv => Method::Iv,
            M::Ols => Method::Ols,
        },
        band_hz: band,
        shift_s: a.shift.max(0.0),
        samples: a.samples,
        decimate: a.decimate.max(1),
        ..Default::default()
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(&a.dir)
        .map_err(|e| CliError::Input(format!("{}: cannot read the folder ({e})", a.dir.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("record_") && n.ends_with(".csv"))
        })
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(CliError::Input(format!(
            "{}: no record_*.csv files; expected the output of `spanwind rig`",
            a.dir.display()
        )));
    }
    let mut results: Vec<(Record, Identified)> = Vec::new();
    for f in &files {
        let text = spanwind::case::files::read_text(f, "a record written by `spanwind rig`")?;
        let rec = Record::from_csv(&text)
            .map_err(|e| CliError::Input(format!("{}: {e}", f.display())))?;
        match identify(&rec, &opt) {
            Ok(id) if !id.converged => to_stderr!(
                "warning: {}: the IV iterations did not converge; left out",
                f.display()
            ),
            Ok(id) => results.push((rec, id)),
            Err(e) => to_stderr!("warning: {}: not identified: {e}", f.display()),
        }
    }
    if results.is_empty() {
        return Err(CliError::Input("no record could be identified".into()));
    }
    let table = spanwind::report::identify::write(&results, &a.dir)
        .map_err(|e| CliError::Input(e.to_string()))?;
    super::print_stdout(&table);
    Ok(())
}
