//! The files of `spanwind run` (and `SweepResult.write` in Python): summary.json, rms.csv,
//! static.csv, modes.csv, spectra.csv, mechanisms.csv and the PNG charts. One writer for every
//! front end, so a library user produces the same report as the command line.

use super::plot::{line_chart, Chart, Scale, Series};
use super::{cell, write_atomic, ReportError};
use crate::case::Case;
use crate::freq::sweep::{NearSpectrum, Sweep};
use std::path::Path;

/// The first response of a stable speed that is not a finite number, as "at U m/s, node N,
/// dof": a result that must never be written (the caller names the case).
pub fn first_non_finite(s: &Sweep) -> Option<String> {
    for sp in s.speeds.iter().filter(|sp| sp.stable) {
        for n in &sp.nodes {
            for (dof, st) in [("xi", &n.xi), ("eta", &n.eta), ("theta", &n.theta)] {
                if st.rms.iter().any(|v| !v.is_finite()) {
                    return Some(format!("at {} m/s, node {}, {dof}", sp.speed_m_s, n.node));
                }
            }
        }
    }
    None
}

/// Writes the whole report of a sweep into `out` (created if missing), marked incomplete until
/// the last file is written ([`super::begin_output`]). `near` are the spectra near flutter of
/// [`crate::freq::sweep::near_flutter_spectra`] (empty: no chart of them).
pub fn write(c: &Case, s: &Sweep, near: &[NearSpectrum], out: &Path) -> Result<(), ReportError> {
    std::fs::create_dir_all(out).map_err(|e| ReportError::Io {
        path: out.display().to_string(),
        source: e,
    })?;
    let guard = super::begin_output(out, "spanwind run")?;
    write_outputs(c, s, near, out)?;
    super::finish_output(guard)
}

fn write_outputs(
    c: &Case,
    s: &Sweep,
    near: &[NearSpectrum],
    out: &Path,
) -> Result<(), ReportError> {
    let json = serde_json::to_string_pretty(s).unwrap_or_default();
    write_atomic(&out.join("summary.json"), json.as_bytes())?;
    let dofs = ["xi", "eta", "theta"];
    // rms.csv
    let mut t = String::from("speed_m_s,node,dof,rms_disp,rms_vel,rms_acc,peak_factor_disp,peak_factor_vel,peak_factor_acc,peak_disp,peak_vel,peak_acc,upcrossing_disp_hz\n");
    for sp in &s.speeds {
        for n in &sp.nodes {
            for (d, st) in [(0, &n.xi), (1, &n.eta), (2, &n.theta)] {
                t += &format!(
                    "{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                    sp.speed_m_s,
                    n.node,
                    dofs[d],
                    cell(st.rms[0]),
                    cell(st.rms[1]),
                    cell(st.rms[2]),
                    cell(st.peak_factor[0]),
                    cell(st.peak_factor[1]),
                    cell(st.peak_factor[2]),
                    cell(st.peak[0]),
                    cell(st.peak[1]),
                    cell(st.peak[2]),
                    cell(st.upcrossing_hz[0])
                );
            }
        }
    }
    write_atomic(&out.join("rms.csv"), t.as_bytes())?;
    // static.csv
    let mut t = String::from("speed_m_s,node,xi_m,eta_m,theta_rad\n");
    for sp in &s.speeds {
        for n in &sp.static_response {
            t += &format!(
                "{},{},{},{},{}\n",
                sp.speed_m_s,
                n.node,
                cell(n.xi),
                cell(n.eta),
                cell(n.theta)
            );
        }
    }
    write_atomic(&out.join("static.csv"), t.as_bytes())?;
    // modes.csv
    let mut t = String::from("speed_m_s,mode,frequency_hz,damping_ratio\n");
    for (k, u) in s.modes.speeds_m_s.iter().enumerate() {
        for i in 0..s.modes.frequency_hz[k].len() {
            t += &format!(
                "{},{},{},{}\n",
                u,
                i + 1,
                cell(s.modes.frequency_hz[k][i]),
                cell(s.modes.damping[k][i])
            );
        }
    }
    write_atomic(&out.join("modes.csv"), t.as_bytes())?;
    // spectra.csv
    let mut t = String::from("speed_m_s,frequency_hz,node,dof,spectrum_per_hz\n");
    for sp in &s.speeds {
        for (r, spec) in sp.spectra.iter().enumerate() {
            let node = c.model.nodes[c.analysis.output_nodes[r / 3]].id;
            for (n, v) in sp.grid_hz.iter().zip(spec) {
                t += &format!(
                    "{},{},{},{},{}\n",
                    sp.speed_m_s,
                    n,
                    node,
                    dofs[r % 3],
                    cell(*v)
                );
            }
        }
    }
    write_atomic(&out.join("spectra.csv"), t.as_bytes())?;
    write_mechanisms(c, s, out)?;
    // Charts.
    let first = c.analysis.output_nodes[0];
    let id = c.model.nodes[first].id;
    let by_speed = |d: usize, g: usize, peak: bool| -> Vec<(f64, f64)> {
        s.speeds
            .iter()
            .filter(|sp| !sp.nodes.is_empty())
            .map(|sp| {
                let st = [&sp.nodes[0].xi, &sp.nodes[0].eta, &sp.nodes[0].theta][d];
                (sp.speed_m_s, if peak { st.peak[g] } else { st.rms[g] })
            })
            .collect()
    };
    let names = ["ξ (m)", "η (m)", "θ (rad)"];
    for (file, peak, title) in [
        ("rms_vs_speed.png", false, "RMS displacement"),
        ("peak_vs_speed.png", true, "Peak (g σ) displacement"),
    ] {
        let series = (0..3)
            .map(|d| Series {
                label: names[d].to_string(),
                points: by_speed(d, 0, peak),
            })
            .collect();
        let ch = Chart {
            title: &format!("{title} at node {id}"),
            x_label: "mean wind speed U (m/s)",
            y_label: "response",
            x_scale: Scale::Linear,
            y_scale: Scale::Log,
            series,
        };
        line_chart(&out.join(file), &ch)?;
    }
    let m = s.modes.frequency_hz.first().map_or(0, |r| r.len());
    for (file, freq, ylab) in [
        ("modes_frequency.png", true, "in-wind frequency (Hz)"),
        ("modes_damping.png", false, "damping ratio"),
    ] {
        let series = (0..m)
            .map(|i| Series {
                label: format!("mode {}", i + 1),
                points: s
                    .modes
                    .speeds_m_s
                    .iter()
                    .enumerate()
                    .map(|(k, u)| {
                        (
                            *u,
                            if freq {
                                s.modes.frequency_hz[k][i]
                            } else {
                                s.modes.damping[k][i]
                            },
                        )
                    })
                    .collect(),
            })
            .collect();
        let ch = Chart {
            title: "In-wind modes (p-k)",
            x_label: "mean wind speed U (m/s)",
            y_label: ylab,
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            series,
        };
        line_chart(&out.join(file), &ch)?;
    }
    if !near.is_empty() {
        let mut series = Vec::new();
        for NearSpectrum {
            speed_m_s: u,
            grid_hz: g,
            spectra: spec,
        } in near
        {
            for d in [1usize, 2] {
                series.push(Series {
                    label: format!("{} at {:.1} m/s", ["ξ", "η", "θ"][d], u),
                    points: g.iter().copied().zip(spec[d].iter().copied()).collect(),
                });
            }
        }
        let ch = Chart {
            title: &format!("Response spectra near flutter, node {id}"),
            x_label: "frequency (Hz)",
            y_label: "S(n) (unit²/Hz)",
            x_scale: Scale::Log,
            y_scale: Scale::Log,
            series,
        };
        line_chart(&out.join("spectra_near_flutter.png"), &ch)?;
    }
    Ok(())
}

/// mechanisms.csv and the Fig. 33/34-style charts: RMS and peak factor by mechanism (buffeting,
/// signature turbulence, vortex shedding, combined by Eq. 119) against wind speed, first output
/// node, vertical η and torsion θ, displacement and acceleration.
fn write_mechanisms(c: &Case, s: &Sweep, out: &Path) -> Result<(), ReportError> {
    let mut t = String::from("speed_m_s,node,dof,mechanism,rms_disp,rms_vel,rms_acc,g_disp,g_vel,g_acc,peak_disp,peak_vel,peak_acc\n");
    for sp in &s.speeds {
        for nm in &sp.mechanisms {
            for (dn, d) in [("xi", &nm.xi), ("eta", &nm.eta), ("theta", &nm.theta)] {
                for (mn, m) in [
                    ("buffeting", &d.buffeting),
                    ("signature", &d.signature),
                    ("vortex", &d.vortex),
                    ("combined", &d.combined),
                ] {
                    t += &format!("{},{},{dn},{mn}", sp.speed_m_s, nm.node);
                    for v in m.rms.iter().chain(&m.peak_factor).chain(&m.peak) {
                        t += &format!(",{}", cell(*v));
                    }
                    t.push('\n');
                }
            }
        }
    }
    write_atomic(&out.join("mechanisms.csv"), t.as_bytes())?;
    let id = c.model.nodes[c.analysis.output_nodes[0]].id;
    type Pick = fn(&crate::freq::sweep::DofMechanisms) -> &crate::freq::sweep::MechanismStats;
    let mechs: [(&str, Pick); 4] = [
        ("buffeting", |d| &d.buffeting),
        ("signature", |d| &d.signature),
        ("vortex", |d| &d.vortex),
        ("combined", |d| &d.combined),
    ];
    for (file, g, pf, ylab) in [
        ("rms_by_mechanism.png", 0usize, false, "σ (m, rad)"),
        (
            "acceleration_by_mechanism.png",
            2,
            false,
            "σ of acceleration (m/s², rad/s²)",
        ),
        ("peak_factors.png", 0, true, "peak factor g of displacement"),
    ] {
        let mut series = Vec::new();
        for (dn, di) in [("η", 1usize), ("θ", 2)] {
            for (mn, pick) in mechs {
                let pts: Vec<(f64, f64)> = s
                    .speeds
                    .iter()
                    .filter_map(|sp| sp.mechanisms.first().map(|nm| (sp.speed_m_s, nm)))
                    .map(|(u, nm)| {
                        let d = [&nm.xi, &nm.eta, &nm.theta][di];
                        let st = pick(d);
                        (u, if pf { st.peak_factor[g] } else { st.rms[g] })
                    })
                    .filter(|(_, v)| *v > 0.0)
                    .collect();
                if !pts.is_empty() {
                    series.push(Series {
                        label: format!("{dn} {mn}"),
                        points: pts,
                    });
                }
            }
        }
        if series.is_empty() {
            continue;
        }
        let title = if pf {
            format!("Peak factors by mechanism, node {id} (Fig. 34 style)")
        } else {
            format!("Response by mechanism, node {id} (Fig. 33 style)")
        };
        line_chart(
            &out.join(file),
            &Chart {
                title: &title,
                x_label: "mean wind speed U (m/s)",
                y_label: ylab,
                x_scale: Scale::Linear,
                y_scale: if pf { Scale::Linear } else { Scale::Log },
                series,
            },
        )?;
    }
    Ok(())
}
