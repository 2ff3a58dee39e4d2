//! The files of `spanwind synth` (and `Field.write` in Python): the field as CSV (six
//! decimals) or as the little-endian binary "SPWF" format, the JSON side file with the seed
//! and every point's mean speed and standard deviations, and the check charts (Welch spectra,
//! u-w co-spectrum, co-coherence against their targets).

use super::plot::{line_chart, Chart, Scale, Series};
use super::ReportError;
use crate::case::Case;
use crate::time::synth::Field;
use std::path::Path;

/// The side file's JSON: case, speed, dt, duration, the synthesis report (seed, path, bins,
/// repairs) and per point its node, position, mean speed and σ_u, σ_w.
pub fn meta_json(c: &Case, case_name: &str, speed_m_s: f64, f: &Field) -> serde_json::Value {
    serde_json::json!({
        "case": case_name,
        "speed_m_s": speed_m_s,
        "dt_s": f.dt_s,
        "duration_s": f.report.steps as f64 * f.dt_s,
        "report": f.report,
        "points": f.points.iter().map(|p| serde_json::json!({
            "node": c.model.nodes[p.node].id,
            "lateral_m": p.lateral_m,
            "height_m": p.height_m,
            "mean_speed_m_s": p.turbulence.mean_speed,
            "sigma_u_m_s": p.turbulence.sigma_u,
            "sigma_w_m_s": p.turbulence.sigma_w,
        })).collect::<Vec<_>>(),
    })
}

/// The field as CSV: time_s, then u and w of every point (m/s, six decimals).
pub fn csv(c: &Case, f: &Field) -> String {
    let mut s = String::from("time_s");
    for p in &f.points {
        s += &format!(",u_{}", c.model.nodes[p.node].id);
    }
    for p in &f.points {
        s += &format!(",w_{}", c.model.nodes[p.node].id);
    }
    s.push('\n');
    for i in 0..f.report.steps {
        s += &format!("{}", i as f64 * f.dt_s);
        for r in f.u.iter().chain(&f.w) {
            s += &format!(",{:.6}", r[i]);
        }
        s.push('\n');
    }
    s
}

/// "SPWF" | version u32 = 1 | points u32 | steps u32 | dt f64 | seed u64 | node ids i64 × points |
/// u f32 × points × steps (point-major) | w f32 × points × steps. Little endian.
pub fn binary(c: &Case, f: &Field) -> Vec<u8> {
    let mut b = Vec::with_capacity(32 + 8 * f.points.len() * (1 + f.report.steps));
    b.extend_from_slice(b"SPWF");
    b.extend_from_slice(&1u32.to_le_bytes());
    b.extend_from_slice(&(f.points.len() as u32).to_le_bytes());
    b.extend_from_slice(&(f.report.steps as u32).to_le_bytes());
    b.extend_from_slice(&f.dt_s.to_le_bytes());
    b.extend_from_slice(&f.report.seed.to_le_bytes());
    for p in &f.points {
        b.extend_from_slice(&c.model.nodes[p.node].id.to_le_bytes());
    }
    for r in f.u.iter().chain(&f.w) {
        for v in r {
            b.extend_from_slice(&(*v as f32).to_le_bytes());
        }
    }
    b
}

/// Welch spectra (u, w) of the middle point, co-coherence of u at three separations and the u-w
/// co-spectrum, each against its target.
pub fn plots(
    fields: &[Field],
    coh: &crate::wind::CoherenceModel,
    dir: &Path,
) -> Result<(), ReportError> {
    use num_complex::Complex64;
    let f = &fields[0];
    // Welch estimates averaged over the ensemble.
    let welch_cross =
        |x: &dyn Fn(&Field) -> &Vec<f64>, y: &dyn Fn(&Field) -> &Vec<f64>, dt: f64, seg: usize| {
            let mut fr = Vec::new();
            let mut acc: Vec<Complex64> = Vec::new();
            for g in fields {
                let (f0, s) = crate::time::stats::welch_cross(x(g), y(g), dt, seg);
                if acc.is_empty() {
                    acc = vec![Complex64::new(0.0, 0.0); s.len()];
                    fr = f0;
                }
                for (a, b) in acc.iter_mut().zip(&s) {
                    *a += b / fields.len() as f64;
                }
            }
            (fr, acc)
        };
    std::fs::create_dir_all(dir).map_err(|e| ReportError::Io {
        path: dir.display().to_string(),
        source: e,
    })?;
    let k = f.points.len() / 2;
    let pt = f.points[k].turbulence;
    let seg = (f.report.steps / 16).max(64);
    let (fr, suu) = welch_cross(&|g| &g.u[k], &|g| &g.u[k], f.dt_s, seg);
    let (_, sww) = welch_cross(&|g| &g.w[k], &|g| &g.w[k], f.dt_s, seg);
    let (_, suw) = welch_cross(&|g| &g.u[k], &|g| &g.w[k], f.dt_s, seg);
    let ser = |label: &str, ys: Vec<f64>| Series {
        label: label.into(),
        points: fr.iter().copied().zip(ys).collect(),
    };
    line_chart(
        &dir.join("spectra.png"),
        &Chart {
            title: &format!(
                "One-point spectra at point {k}: Welch estimate ({} records) and target",
                fields.len()
            ),
            x_label: "frequency n (Hz)",
            y_label: "S(n) (m²/s)",
            x_scale: Scale::Log,
            y_scale: Scale::Log,
            series: vec![
                ser("S_uu record", suu.iter().map(|v| v.re).collect()),
                ser("S_uu target", fr.iter().map(|n| pt.s_uu(*n)).collect()),
                ser("S_ww record", sww.iter().map(|v| v.re).collect()),
                ser("S_ww target", fr.iter().map(|n| pt.s_ww(*n)).collect()),
            ],
        },
    )?;
    line_chart(
        &dir.join("uw_cospectrum.png"),
        &Chart {
            title: "u-w co-spectrum (−S_uw; Eq. 41): Welch estimate and target",
            x_label: "frequency n (Hz)",
            y_label: "−S_uw(n) (m²/s)",
            x_scale: Scale::Log,
            y_scale: Scale::Log,
            series: vec![
                ser("record", suw.iter().map(|v| -v.re).collect()),
                ser("target", fr.iter().map(|n| pt.s_uw(*n).abs()).collect()),
            ],
        },
    )?;
    let n = f.points.len();
    if n >= 4 {
        let mut series = Vec::new();
        for b in [1, n / 4, n / 2] {
            let dy = (f.points[b].lateral_m - f.points[0].lateral_m).abs();
            let (_, sab) = welch_cross(&|g| &g.u[0], &|g| &g.u[b], f.dt_s, seg);
            let (_, saa) = welch_cross(&|g| &g.u[0], &|g| &g.u[0], f.dt_s, seg);
            let (_, sbb) = welch_cross(&|g| &g.u[b], &|g| &g.u[b], f.dt_s, seg);
            series.push(ser(
                &format!("record Δy = {dy:.0} m"),
                (0..fr.len())
                    .map(|i| sab[i].re / (saa[i].re * sbb[i].re).sqrt())
                    .collect(),
            ));
            if let crate::wind::CoherenceModel::Exponential { cu, .. } = coh {
                series.push(ser(
                    &format!("target Δy = {dy:.0} m"),
                    fr.iter()
                        .map(|nn| (-cu[1] * nn * dy / pt.mean_speed).exp())
                        .collect(),
                ));
            }
        }
        line_chart(
            &dir.join("coherence.png"),
            &Chart {
                title: "Co-coherence of u between point 0 and three others",
                x_label: "frequency n (Hz)",
                y_label: "co-coherence",
                x_scale: Scale::Log,
                y_scale: Scale::Linear,
                series,
            },
        )?;
    }
    Ok(())
}
