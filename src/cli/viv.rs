//! `spanwind viv`: a section model's vortex-induced and signature-turbulence response against
//! flow speed (thesis Eq. 68, 78-84, 92), as in the wind-tunnel tests of thesis §4.

use super::{print_stdout, CliError};
use clap::Args;
use spanwind::case::viv::load_section;
use spanwind::report::plot::{line_chart, Chart, Scale, Series};
use spanwind::report::write_atomic;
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
                warnings.push(format!("U = {:.3} m/s, {name}: the amplitude law allows {} stable responses {:?}; the one reached from rest is reported", p.speed_m_s, d.solutions.len(), d.solutions));
            }
        }
    }
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let json = serde_json::json!({
        "title": sc.title,
        "units": {"heave": "sigma_eta/h (dimensionless)", "torsion": "sigma_theta (rad)"},
        "warnings": warnings,
        "points": pts,
    });
    let json_text =
        serde_json::to_string_pretty(&json).map_err(|e| CliError::Input(e.to_string()))?;
    let mut csv = String::from("speed_m_s");
    for d in ["heave", "torsion"] {
        for c in [
            "reduced_velocity",
            "c_rms",
            "harmonic",
            "vortex",
            "bandwidth",
            "vortex_peak_factor",
            "iterations",
            "converged",
            "stable_solutions",
            "signature_spectrum",
            "signature",
            "signature_peak_factor",
        ] {
            csv += &format!(",{d}_{c}");
        }
    }
    csv.push('\n');
    for p in &pts {
        csv += &format!("{}", p.speed_m_s);
        for d in [&p.heave, &p.torsion] {
            csv += &format!(
                ",{},{},{},{},{},{},{},{},{},{},{},{}",
                d.reduced_velocity,
                d.c_rms,
                d.harmonic,
                d.vortex,
                d.bandwidth,
                d.vortex_peak_factor,
                d.iterations,
                d.converged,
                d.solutions.len(),
                d.signature_spectrum,
                d.signature,
                d.signature_peak_factor
            );
        }
        csv.push('\n');
    }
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
        std::fs::create_dir_all(out).map_err(|e| {
            CliError::Input(format!(
                "{}: cannot create the output folder ({e})",
                out.display()
            ))
        })?;
        let io = |e: spanwind::report::ReportError| CliError::Input(e.to_string());
        spanwind::report::begin_output(out, "spanwind viv").map_err(io)?;
        write_atomic(&out.join("viv.json"), json_text.as_bytes()).map_err(io)?;
        write_atomic(&out.join("viv.csv"), csv.as_bytes()).map_err(io)?;
        let u: Vec<f64> = pts.iter().map(|p| p.speed_m_s).collect();
        let ser = |label: &str, f: &dyn Fn(&SectionPoint) -> f64| Series {
            label: label.into(),
            points: u.iter().copied().zip(pts.iter().map(f)).collect(),
        };
        line_chart(
            &out.join("rms_vs_speed.png"),
            &Chart {
                title: "Section model: standard deviation responses (Fig. 18 style)",
                x_label: "flow speed U (m/s)",
                y_label: "σ_η/h, σ_θ (rad)",
                x_scale: Scale::Linear,
                y_scale: Scale::Log,
                series: vec![
                    ser("η vortex (Eq. 80)", &|p| p.heave.vortex),
                    ser("η harmonic (Eq. 68)", &|p| p.heave.harmonic),
                    ser("η signature (Eq. 92)", &|p| p.heave.signature),
                    ser("θ vortex (Eq. 80)", &|p| p.torsion.vortex),
                    ser("θ harmonic (Eq. 68)", &|p| p.torsion.harmonic),
                    ser("θ signature (Eq. 92)", &|p| p.torsion.signature),
                ],
            },
        )
        .map_err(io)?;
        line_chart(
            &out.join("peak_factors.png"),
            &Chart {
                title: "Peak factors (Eq. 84 in lock-in, Eq. 63 outside; Fig. 20 style)",
                x_label: "flow speed U (m/s)",
                y_label: "peak factor g",
                x_scale: Scale::Linear,
                y_scale: Scale::Linear,
                series: vec![
                    ser("η", &|p| {
                        if p.heave.vortex > 0.0 {
                            p.heave.vortex_peak_factor
                        } else {
                            p.heave.signature_peak_factor
                        }
                    }),
                    ser("θ", &|p| {
                        if p.torsion.vortex > 0.0 {
                            p.torsion.vortex_peak_factor
                        } else {
                            p.torsion.signature_peak_factor
                        }
                    }),
                ],
            },
        )
        .map_err(io)?;
        let ur = |p: &SectionPoint, d: usize| {
            if d == 0 {
                p.heave.reduced_velocity
            } else {
                p.torsion.reduced_velocity
            }
        };
        let by_ur = |label: &str, d: usize, f: &dyn Fn(&SectionPoint) -> f64| Series {
            label: label.into(),
            points: pts
                .iter()
                .map(|p| (ur(p, d), f(p)))
                .filter(|(_, y)| *y > 0.0)
                .collect(),
        };
        line_chart(
            &out.join("exciting_coefficients.png"),
            &Chart {
                title: "RMS exciting coefficients (Eq. 117; Fig. 19 style)",
                x_label: "reduced velocity U/(h n)",
                y_label: "C̃",
                x_scale: Scale::Linear,
                y_scale: Scale::Linear,
                series: vec![
                    by_ur("C̃_η", 0, &|p| p.heave.c_rms),
                    by_ur("C̃_θ", 1, &|p| p.torsion.c_rms),
                ],
            },
        )
        .map_err(io)?;
        line_chart(
            &out.join("signature_spectra.png"),
            &Chart {
                title: "Normalised signature-turbulence spectra (Eq. 93, 118; Fig. 21 style)",
                x_label: "reduced velocity U/(h n)",
                y_label: "S̃",
                x_scale: Scale::Linear,
                y_scale: Scale::Log,
                series: vec![
                    by_ur("S̃_VS", 0, &|p| p.heave.signature_spectrum),
                    by_ur("S̃_MS", 1, &|p| p.torsion.signature_spectrum),
                ],
            },
        )
        .map_err(io)?;
        spanwind::report::finish_output(out).map_err(io)?;
    }
    Ok(())
}
