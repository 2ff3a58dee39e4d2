//! `spanwind identify`: the eight flutter derivatives from a folder of rig records.

use super::CliError;
use clap::Args;
use spanwind::ident::{identify, IdentOptions, Identified, Method};
use spanwind::report::plot::{line_chart, Chart, Scale, Series};
use spanwind::report::write_atomic;
use spanwind::rig::truth::{uses_heave_frequency, NAMES};
use spanwind::rig::Record;
use std::path::PathBuf;

/// Identify H1*-H4*, A1*-A4* from every record_*.csv in DIR by the instrumental-variable method
/// of thesis §4.1.3 (or ordinary least squares): heave and torsion from the two channels, the
/// ARMA model (Eq. 104-107), OLS (Eq. 111), IV iterations (Eq. 115) with initial conditions
/// consistent with the trigger (Eq. 116), the matrix logarithm and Eq. 110, then Eq. 100.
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
    /// Estimator.
    #[arg(long, value_enum, default_value_t = M::Iv)]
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
        let text = std::fs::read_to_string(f)
            .map_err(|e| CliError::Input(format!("{}: {e}", f.display())))?;
        let rec = Record::from_csv(&text)
            .map_err(|e| CliError::Input(format!("{}: {e}", f.display())))?;
        match identify(&rec, &opt) {
            Ok(id) if !id.converged => eprintln!(
                "warning: {}: the IV iterations did not converge; left out",
                f.display()
            ),
            Ok(id) => results.push((rec, id)),
            Err(e) => eprintln!("warning: {}: not identified: {e}", f.display()),
        }
    }
    if results.is_empty() {
        return Err(CliError::Input("no record could be identified".into()));
    }
    let io = |e: spanwind::report::ReportError| CliError::Input(e.to_string());
    spanwind::report::begin_output(&a.dir, "spanwind identify").map_err(io)?;
    // Every record.
    let mut csv = String::from("speed_m_s,seed,simulator,method,vr_heave,vr_torsion");
    for n in NAMES {
        csv += &format!(",{n},{n}_true");
    }
    csv += ",damping_heave,damping_torsion,aero_damping_heave,aero_damping_torsion,iterations,converged\n";
    for (r, id) in &results {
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
            ",{:.6},{:.6},{:.6},{:.6},{},{}\n",
            id.damping[0],
            id.damping[1],
            id.aerodynamic_damping[0],
            id.aerodynamic_damping[1],
            id.iterations,
            id.converged
        );
    }
    write_atomic(&a.dir.join("identified.csv"), csv.as_bytes()).map_err(io)?;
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
    write_atomic(&a.dir.join("derivatives.csv"), csv.as_bytes()).map_err(io)?;
    // Accuracy against the truth, relative to each derivative's range over the test (the
    // issue's measure): the largest error of a speed's mean, and the mean scatter.
    let mut acc = String::from(
        "derivative,range,max_error_of_mean,max_error_of_mean_rel_range,mean_sd_rel_range\n",
    );
    table += "\naccuracy (relative to each derivative's true range over the speeds):\n";
    let pairs: Vec<([f64; 8], [f64; 8])> = rows.iter().map(|r| (r.truth, r.mean)).collect();
    for (k, (range, err)) in spanwind::ident::range_errors(&pairs)
        .into_iter()
        .enumerate()
    {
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
    write_atomic(&a.dir.join("accuracy.csv"), acc.as_bytes()).map_err(io)?;
    write_atomic(
        &a.dir.join("identify.json"),
        serde_json::to_string_pretty(&results.iter().map(|r| &r.1).collect::<Vec<_>>())
            .unwrap_or_default()
            .as_bytes(),
    )
    .map_err(io)?;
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
            &a.dir.join(file),
            &Chart {
                title,
                x_label: "reduced velocity U/(nB) of the derivative's mode",
                y_label: "derivative",
                x_scale: Scale::Linear,
                y_scale: Scale::Linear,
                series,
            },
        )
        .map_err(io)?;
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
        &a.dir.join("damping.png"),
        &Chart {
            title: "In-wind damping ratios (Fig. 16)",
            x_label: "flow speed U (m/s)",
            y_label: "damping ratio",
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            series,
        },
    )
    .map_err(io)?;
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
            &a.dir.join(file),
            &Chart {
                title: &title,
                x_label: "time after the trigger (s)",
                y_label: &y,
                x_scale: Scale::Linear,
                y_scale: Scale::Linear,
                series,
            },
        )
        .map_err(io)?;
    }
    spanwind::report::finish_output(&a.dir).map_err(io)?;
    super::print_stdout(&table);
    Ok(())
}

/// A CSV cell with six decimals; empty for an undefined (non-finite) value.
fn c6(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.6}")
    } else {
        String::new()
    }
}
