//! The files of `spanwind viv`: viv.json, viv.csv and the charts of thesis Figs. 18-21 for a
//! section model against flow speed.

use super::plot::{line_chart, Chart, Scale, Series};
use super::{write_atomic, ReportError};
use crate::viv::section_model::SectionPoint;
use std::path::Path;

/// The JSON object of `spanwind viv --json`: title, units, warnings and every point.
pub fn json(title: &str, pts: &[SectionPoint], warnings: &[String]) -> serde_json::Value {
    serde_json::json!({
        "title": title,
        "units": {"heave": "sigma_eta/h (dimensionless)", "torsion": "sigma_theta (rad)"},
        "warnings": warnings,
        "points": pts,
    })
}

/// viv.csv: per speed, heave and torsion reduced velocity, C̃, harmonic, vortex and signature
/// responses, bandwidth, peak factors and the fixed-point's convergence.
pub fn csv(pts: &[SectionPoint]) -> String {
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
    for p in pts {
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
    csv
}

/// Writes viv.json, viv.csv, rms_vs_speed.png (Fig. 18), peak_factors.png (Fig. 20),
/// exciting_coefficients.png (Fig. 19) and signature_spectra.png (Fig. 21) into `out`.
pub fn write(
    out: &Path,
    title: &str,
    pts: &[SectionPoint],
    warnings: &[String],
) -> Result<(), ReportError> {
    std::fs::create_dir_all(out).map_err(|e| ReportError::Io {
        path: out.display().to_string(),
        source: e,
    })?;
    let guard = super::begin_output(out, "spanwind viv")?;
    let text = serde_json::to_string_pretty(&json(title, pts, warnings)).unwrap_or_default();
    write_atomic(&out.join("viv.json"), text.as_bytes())?;
    write_atomic(&out.join("viv.csv"), csv(pts).as_bytes())?;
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
    )?;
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
    )?;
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
    )?;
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
    )?;
    super::finish_output(guard)
}
