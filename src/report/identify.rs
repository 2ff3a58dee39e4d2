//! The files of `spanwind identify` (and `identify(...).write` in Python): identified.csv,
//! derivatives.csv, accuracy.csv, identify.json and the charts of Figs. 16-17.

use super::plot::{line_chart, Chart, Scale, Series};
use super::{write_atomic, ReportError};
use crate::ident::Identified;
use crate::rig::truth::{uses_heave_frequency, NAMES};
use crate::rig::Record;
use std::path::Path;

/// Writes the identification report of `results` (each record with what was identified from
/// it, at least one) into `dir`: identified.csv (every record), derivatives.csv (mean and
/// standard deviation over the repeats per speed, with the truth), accuracy.csv (errors
/// relative to each derivative's range), identify.json, derivatives_h.png, derivatives_a.png,
/// damping.png (Fig. 16), fit_heave.png and fit_torsion.png (Fig. 17). Returns the plain-text
/// table the command line prints. The folder is marked incomplete until the last file is
/// written.
pub fn write(results: &[(Record, Identified)], dir: &Path) -> Result<String, ReportError> {
    if results.is_empty() {
        return Err(ReportError::Io {
            path: dir.display().to_string(),
            source: std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "no identified record to report",
            ),
        });
    }
    std::fs::create_dir_all(dir).map_err(|e| ReportError::Io {
        path: dir.display().to_string(),
        source: e,
    })?;
    let guard = super::begin_output(dir, "spanwind identify")?;
    // Every record.
    let mut csv = String::from("speed_m_s,seed,simulator,method,vr_heave,vr_torsion");
    for n in NAMES {
        csv += &format!(",{n},{n}_true");
    }
    csv += ",damping_heave,damping_torsion,aero_damping_heave,aero_damping_torsion,iterations,converged";
    for n in NAMES {
        csv += &format!(",{n}_se");
    }
    csv += "\n";
    for (r, id) in results {
        csv += &format!(
            "{},{},{},{:?},{:.5},{:.5}",
            id.speed_m_s,
            r.meta.seed,
            r.meta.simulator,
            id.method,
            id.reduced_velocity[0],
            id.reduced_velocity[1]
        );
        for k in 0..8 {
            csv += &format!(
                ",{:.6},{:.6}",
                id.derivatives[k], r.meta.truth.derivatives[k]
            );
        }
        csv += &format!(
            ",{:.6},{:.6},{:.6},{:.6},{},{}",
            id.damping[0],
            id.damping[1],
            id.aerodynamic_damping[0],
            id.aerodynamic_damping[1],
            id.iterations,
            id.converged
        );
        for k in 0..8 {
            // Empty where the estimator gives none (IV, OLS).
            match id.standard_error {
                Some(se) => csv += &format!(",{}", c6(se[k])),
                None => csv += ",",
            }
        }
        csv += "\n";
    }
    write_atomic(&dir.join("identified.csv"), csv.as_bytes())?;
    // Per speed: mean and standard deviation over the repeats.
    let mut speeds: Vec<f64> = results.iter().map(|r| r.1.speed_m_s).collect();
    speeds.sort_by(f64::total_cmp);
    speeds.dedup();
    struct Row {
        u: f64,
        vr: [f64; 2],
        mean: [f64; 8],
        sd: [f64; 8],
        truth: [f64; 8],
        zeta: [f64; 2],
        zeta_true: [f64; 2],
    }
    let rows: Vec<Row> = speeds
        .iter()
        .map(|&u| {
            let sel: Vec<&(Record, Identified)> =
                results.iter().filter(|r| r.1.speed_m_s == u).collect();
            let n = sel.len() as f64;
            let mean = [0, 1, 2, 3, 4, 5, 6, 7]
                .map(|k| sel.iter().map(|r| r.1.derivatives[k]).sum::<f64>() / n);
            let sd = [0, 1, 2, 3, 4, 5, 6, 7].map(|k| {
                (sel.iter()
                    .map(|r| (r.1.derivatives[k] - mean[k]).powi(2))
                    .sum::<f64>()
                    / (n - 1.0).max(1.0))
                .sqrt()
            });
            Row {
                u,
                vr: [0, 1].map(|d| sel.iter().map(|r| r.1.reduced_velocity[d]).sum::<f64>() / n),
                mean,
                sd,
                truth: sel[0].0.meta.truth.derivatives,
                zeta: [0, 1].map(|d| sel.iter().map(|r| r.1.damping[d]).sum::<f64>() / n),
                zeta_true: sel[0].0.meta.truth.damping,
            }
        })
        .collect();
    let mut csv = String::from("speed_m_s,vr_heave,vr_torsion");
    for n in NAMES {
        csv += &format!(",{n}_mean,{n}_sd,{n}_true");
    }
    csv += ",damping_heave,damping_torsion,damping_heave_true,damping_torsion_true\n";
    let mut table = format!("{:>8} {:>7} {:>7}", "U m/s", "Vr_eta", "Vr_th");
    for n in NAMES {
        table += &format!(" {:>16}", format!("{n}* (true)"));
    }
    table += "\n";
    for r in &rows {
        csv += &format!("{},{:.5},{:.5}", r.u, r.vr[0], r.vr[1]);
        table += &format!("{:>8.2} {:>7.3} {:>7.3}", r.u, r.vr[0], r.vr[1]);
        for k in 0..8 {
            csv += &format!(",{},{},{}", c6(r.mean[k]), c6(r.sd[k]), c6(r.truth[k]));
            table += &format!(" {:>16}", format!("{:.3} ({:.3})", r.mean[k], r.truth[k]));
        }
        csv += &format!(
            ",{},{},{},{}\n",
            c6(r.zeta[0]),
            c6(r.zeta[1]),
            c6(r.zeta_true[0]),
            c6(r.zeta_true[1])
        );
        table += "\n";
    }
    write_atomic(&dir.join("derivatives.csv"), csv.as_bytes())?;
    // Accuracy against the truth, relative to each derivative's range over the test (the
    // issue's measure): the largest error of a speed's mean, and the mean scatter.
    let mut acc = String::from(
        "derivative,range,max_error_of_mean,max_error_of_mean_rel_range,mean_sd_rel_range\n",
    );
    table += "\naccuracy (relative to each derivative's true range over the speeds):\n";
    let pairs: Vec<([f64; 8], [f64; 8])> = rows.iter().map(|r| (r.truth, r.mean)).collect();
    for (k, (range, err)) in crate::ident::range_errors(&pairs).into_iter().enumerate() {
        let sd = rows.iter().map(|r| r.sd[k]).sum::<f64>() / rows.len() as f64;
        // A derivative whose truth does not change over the speeds (one speed, say) has no
        // range: its relative errors are undefined, left empty in the CSV and said so.
        let rel = |v: f64| if range > 0.0 { v / range } else { f64::NAN };
        acc += &format!(
            "{},{},{},{},{}\n",
            NAMES[k],
            c6(range),
            c6(err),
            c6(rel(err)),
            c6(rel(sd))
        );
        if range > 0.0 {
            table += &format!(
                "  {}*: largest error of the mean {:.3} % of range, mean scatter {:.3} %\n",
                NAMES[k],
                100.0 * rel(err),
                100.0 * rel(sd)
            );
        } else {
            table += &format!(
                "  {}*: largest error of the mean {:.3e} (no range over the speeds: the relative errors are undefined)\n",
                NAMES[k], err
            );
        }
    }
    write_atomic(&dir.join("accuracy.csv"), acc.as_bytes())?;
    write_atomic(
        &dir.join("identify.json"),
        serde_json::to_string_pretty(&results.iter().map(|r| &r.1).collect::<Vec<_>>())
            .unwrap_or_default()
            .as_bytes(),
    )?;
    for (file, range, title) in [
        (
            "derivatives_h.png",
            0..4,
            "H1*-H4*: identified (mean of repeats) and true",
        ),
        (
            "derivatives_a.png",
            4..8,
            "A1*-A4*: identified (mean of repeats) and true",
        ),
    ] {
        let mut series = Vec::new();
        for k in range {
            let d = if uses_heave_frequency(k) { 0 } else { 1 };
            series.push(Series {
                label: format!("{}* identified", NAMES[k]),
                points: rows.iter().map(|r| (r.vr[d], r.mean[k])).collect(),
            });
            series.push(Series {
                label: format!("{}* true", NAMES[k]),
                points: rows.iter().map(|r| (r.vr[d], r.truth[k])).collect(),
            });
        }
        line_chart(
            &dir.join(file),
            &Chart {
                title,
                x_label: "reduced velocity U/(nB) of the derivative's mode",
                y_label: "derivative",
                x_scale: Scale::Linear,
                y_scale: Scale::Linear,
                series,
            },
        )?;
    }
    let series = vec![
        Series {
            label: "heave identified".into(),
            points: rows.iter().map(|r| (r.u, r.zeta[0])).collect(),
        },
        Series {
            label: "heave true".into(),
            points: rows.iter().map(|r| (r.u, r.zeta_true[0])).collect(),
        },
        Series {
            label: "torsion identified".into(),
            points: rows.iter().map(|r| (r.u, r.zeta[1])).collect(),
        },
        Series {
            label: "torsion true".into(),
            points: rows.iter().map(|r| (r.u, r.zeta_true[1])).collect(),
        },
    ];
    line_chart(
        &dir.join("damping.png"),
        &Chart {
            title: "In-wind damping ratios (Fig. 16)",
            x_label: "flow speed U (m/s)",
            y_label: "damping ratio",
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            series,
        },
    )?;
    let last = results
        .iter()
        .max_by(|x, y| x.1.speed_m_s.total_cmp(&y.1.speed_m_s))
        .unwrap();
    let id = &last.1;
    let pts = |v: &Vec<[f64; 2]>, d: usize| {
        let n = (2.0 / id.dt_s) as usize;
        v.iter()
            .enumerate()
            .take(n)
            .map(|(i, x)| (i as f64 * id.dt_s, x[d]))
            .collect::<Vec<_>>()
    };
    for (d, file, what, unit) in [
        (0, "fit_heave.png", "heave", "m/s²"),
        (1, "fit_torsion.png", "torsion", "rad/s²"),
    ] {
        let series = vec![
            Series {
                label: format!("{what} measured"),
                points: pts(&id.measured, d),
            },
            Series {
                label: format!("{what} fitted (IV model response)"),
                points: pts(&id.fitted, d),
            },
        ];
        let title = format!(
            "Measured and fitted {what} acceleration at {} m/s (Fig. 17)",
            id.speed_m_s
        );
        let y = format!("{what} acceleration ({unit})");
        line_chart(
            &dir.join(file),
            &Chart {
                title: &title,
                x_label: "time after the trigger (s)",
                y_label: &y,
                x_scale: Scale::Linear,
                y_scale: Scale::Linear,
                series,
            },
        )?;
    }
    super::finish_output(guard)?;
    Ok(table)
}

/// A CSV cell with six decimals; empty for an undefined (non-finite) value.
fn c6(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.6}")
    } else {
        String::new()
    }
}
