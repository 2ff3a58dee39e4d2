//! `spanwind run`: the whole wind-speed sweep of a case, written as JSON, CSV and PNG.

use super::progress::Progress;
use super::say;
use super::CliError;
use clap::Args;
use spanwind::case::Case;
use spanwind::freq::flutter::pk_sweep;
use spanwind::freq::loads::CoherencePath;
use spanwind::freq::sweep::{buffeting_at, run as sweep, Sweep, SweepOptions};
use spanwind::report::plot::{line_chart, Chart, Scale, Series};
use spanwind::report::{cell, write_atomic};
use std::path::{Path, PathBuf};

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
    /// Refuse a sweep that needs more memory than this, GiB (estimated before allocating:
    /// the N × N coherence matrices of N loaded nodes, the kept spectra).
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
    let need = spanwind::freq::sweep::memory_estimate_bytes(&c, a.grid_refine);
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
    for w in spanwind::case::warnings(&c) {
        eprintln!("warning: {w}");
    }
    let mut bar = Progress::new();
    let s = sweep(&c, &opt, |stage, i, n| bar.set(stage, i, n));
    let near = near_flutter_spectra(&c, &s, &opt);
    bar.finish();
    for w in &s.warnings {
        eprintln!("warning: {w}");
    }
    // A non-finite response is never written as a result: name where it arose and stop before
    // any file is written.
    for sp in s.speeds.iter().filter(|sp| sp.stable) {
        for n in &sp.nodes {
            for (dof, st) in [("xi", &n.xi), ("eta", &n.eta), ("theta", &n.theta)] {
                if st.rms.iter().any(|v| !v.is_finite()) {
                    return Err(CliError::Input(format!(
                        "{}: the response at {} m/s, node {}, {dof} is not a finite number; check the case's loaded nodes (heights, interference lengths, coefficients)",
                        a.case.display(),
                        sp.speed_m_s,
                        n.node
                    )));
                }
            }
        }
    }
    let io = |e: spanwind::report::ReportError| CliError::Input(e.to_string());
    spanwind::report::begin_output(&a.out, "spanwind run").map_err(io)?;
    write_outputs(&c, &s, &near, &a.out)?;
    spanwind::report::finish_output(&a.out).map_err(io)?;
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

/// (speed m/s, grid Hz, spectra of the output DOFs).
type NearSpectra = (f64, Vec<f64>, Vec<Vec<f64>>);

/// Spectra of the output DOFs at 90, 95 and 98 % of the flutter speed (Fig. 30 style).
fn near_flutter_spectra(
    c: &Case,
    s: &Sweep,
    opt: &SweepOptions,
) -> Vec<(f64, Vec<f64>, Vec<Vec<f64>>)> {
    let Some(uf) = s.flutter.speed_m_s else {
        return vec![];
    };
    let speeds: Vec<f64> = [0.90, 0.95, 0.98].iter().map(|f| f * uf).collect();
    let (pk, _) = pk_sweep(&c.model, &c.site, &speeds, opt.pk_step_m_s, |_| ());
    let m = c.model.modes.len();
    speeds
        .iter()
        .enumerate()
        .map(|(si, &u)| {
            let inwind: Vec<(f64, f64)> = (0..m)
                .map(|i| (pk.frequency_hz[si][i], pk.damping[si][i]))
                .collect();
            let twist = spanwind::freq::sweep::static_twist(c, u);
            let (g, b) = buffeting_at(c, u, &twist, &inwind, opt);
            (u, g.n_hz, b.spectra)
        })
        .collect()
}

fn write_outputs(c: &Case, s: &Sweep, near: &[NearSpectra], out: &Path) -> Result<(), CliError> {
    let io = |e: spanwind::report::ReportError| CliError::Input(e.to_string());
    let json = serde_json::to_string_pretty(s)
        .map_err(|e| CliError::Input(format!("summary.json: {e}")))?;
    write_atomic(&out.join("summary.json"), json.as_bytes()).map_err(io)?;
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
    write_atomic(&out.join("rms.csv"), t.as_bytes()).map_err(io)?;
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
    write_atomic(&out.join("static.csv"), t.as_bytes()).map_err(io)?;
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
    write_atomic(&out.join("modes.csv"), t.as_bytes()).map_err(io)?;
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
    write_atomic(&out.join("spectra.csv"), t.as_bytes()).map_err(io)?;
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
        line_chart(&out.join(file), &ch).map_err(io)?;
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
        line_chart(&out.join(file), &ch).map_err(io)?;
    }
    if !near.is_empty() {
        let mut series = Vec::new();
        for (u, g, spec) in near {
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
        line_chart(&out.join("spectra_near_flutter.png"), &ch).map_err(io)?;
    }
    Ok(())
}

/// mechanisms.csv and the Fig. 33/34-style charts: RMS and peak factor by mechanism (buffeting,
/// signature turbulence, vortex shedding, combined by Eq. 119) against wind speed, first output
/// node, vertical η and torsion θ, displacement and acceleration.
fn write_mechanisms(c: &Case, s: &Sweep, out: &Path) -> Result<(), CliError> {
    let io = |e: spanwind::report::ReportError| CliError::Input(e.to_string());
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
    write_atomic(&out.join("mechanisms.csv"), t.as_bytes()).map_err(io)?;
    let id = c.model.nodes[c.analysis.output_nodes[0]].id;
    type Pick = fn(&spanwind::freq::sweep::DofMechanisms) -> &spanwind::freq::sweep::MechanismStats;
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
        )
        .map_err(io)?;
    }
    Ok(())
}
