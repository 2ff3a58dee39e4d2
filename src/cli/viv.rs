//! `spanwind viv`: a section model's vortex-induced and signature-turbulence response against
//! flow speed (thesis Eq. 68, 78-84, 92), as in the wind-tunnel tests of thesis §4.

use super::to_stderr;
use super::{print_stdout, CliError};
use clap::Args;
use spanwind::case::viv::load_section;
use spanwind::viv::section_model::SectionPoint;
use std::path::PathBuf;

/// Section-model response against flow speed: the harmonic response (Eq. 68), the band-limited
/// response with turbulence and amplitude effects solved by fixed-point iteration (Eq. 76-80),
/// its peak factor (Eq. 84) and the signature-turbulence response (Eq. 92), heave and torsion.
///
/// Prints a table; with --out writes DIR/viv.csv, DIR/viv.json and the PNG charts
/// rms_vs_speed.png (Fig. 18 style), peak_factors.png (Fig. 20), exciting_coefficients.png
/// (Fig. 19) and signature_spectra.png (Fig. 21). Heave is σ_η/h, torsion σ_θ in rad.
#[derive(Args, Debug)]
pub struct VivArgs {
    /// The section-model file (TOML; see the README's "Section-model files").
    section: PathBuf,
    /// Output folder (created if missing).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print JSON instead of the table.
    #[arg(long)]
    json: bool,
}

pub fn run(a: VivArgs) -> Result<(), CliError> {
    let sc = load_section(&a.section)?;
    let pts: Vec<SectionPoint> = sc.speeds_m_s.iter().map(|u| sc.model.at(*u)).collect();
    let mut warnings = Vec::new();
    for p in &pts {
        for (name, d) in [("heave", &p.heave), ("torsion", &p.torsion)] {
            if !d.converged {
                warnings.push(format!(
                    "U = {:.3} m/s, {name}: the fixed-point iteration did not converge in {} steps",
                    p.speed_m_s, d.iterations
                ));
            }
            if d.solutions.len() > 1 {
                let which = match sc.model.section.branch {
                    spanwind::viv::Branch::Upper => "the largest (branch = \"upper\", the default; \"from_rest\" reports the smallest)",
                    spanwind::viv::Branch::FromRest => "the smallest, reached from rest (branch = \"from_rest\")",
                };
                warnings.push(format!("U = {:.3} m/s, {name}: the amplitude law allows {} stable responses {:?}; {which} is reported: {}", p.speed_m_s, d.solutions.len(), d.solutions, d.vortex));
            }
        }
    }
    for w in &warnings {
        to_stderr!("warning: {w}");
    }
    let json = spanwind::report::viv::json(&sc.title, &pts, &warnings);
    let json_text =
        serde_json::to_string_pretty(&json).map_err(|e| CliError::Input(e.to_string()))?;
    if a.json {
        print_stdout(&(json_text.clone() + "\n"));
    } else {
        let mut t = format!(
            "{}\n{:>9} {:>7} {:>11} {:>11} {:>11} {:>6} {:>7} {:>11} {:>11} {:>11} {:>6}\n",
            sc.title,
            "U (m/s)",
            "U/hn_η",
            "η harm",
            "η vortex",
            "η signat.",
            "g_η",
            "U/hn_θ",
            "θ harm",
            "θ vortex",
            "θ signat.",
            "g_θ"
        );
        for p in &pts {
            t += &format!("{:>9.3} {:>7.3} {:>11.4e} {:>11.4e} {:>11.4e} {:>6.3} {:>7.3} {:>11.4e} {:>11.4e} {:>11.4e} {:>6.3}\n",
                p.speed_m_s, p.heave.reduced_velocity, p.heave.harmonic, p.heave.vortex, p.heave.signature, p.heave.vortex_peak_factor,
                p.torsion.reduced_velocity, p.torsion.harmonic, p.torsion.vortex, p.torsion.signature, p.torsion.vortex_peak_factor);
        }
        print_stdout(&t);
    }
    if let Some(out) = &a.out {
        spanwind::report::viv::write(out, &sc.title, &pts, &warnings)
            .map_err(|e| CliError::Input(e.to_string()))?;
    }
    Ok(())
}
