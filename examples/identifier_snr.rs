//! The identifier's error against the signal-to-noise ratio (issue 14 §7): for each SNR, 32
//! state-space records of the Kärkinen rig at 8 m/s (flat-plate truth), identified by IV alone
//! (thesis Eq. 115) and by the output-error refinement (the default). Writes
//! `OUT/bias_vs_snr.csv`, `OUT/bias_vs_snr.png` (the mean error of the 32 records with its
//! standard error, % of the true value) and `OUT/scatter_vs_snr.png` (one record's scatter,
//! with the Cramér–Rao bound the output-error fits report).
//!
//! `cargo run --release --example identifier_snr -- validation/identifier` (about 1 min).

use spanwind::ident::{identify, IdentOptions, Method};
use spanwind::report::plot::{line_chart, Chart, Scale, Series};
use spanwind::rig::{run, Instruments, Rig, Simulator};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    std::fs::create_dir_all(&out)?;
    let rig = Rig::karkinen();
    let (u, seeds) = (8.0, 1..=32u64);
    let picks = [(0usize, "H1*"), (5, "A2*"), (1, "H2*"), (4, "A1*")];
    let mut csv = String::from(
        "snr_db,method,derivative,true,mean,standard_error_of_mean,scatter,cramer_rao\n",
    );
    let mut bias: Vec<Series> = Vec::new();
    let mut scatter: Vec<Series> = Vec::new();
    for (method, mname) in [(Method::Iv, "IV"), (Method::OutputError, "output error")] {
        let mut b: Vec<Vec<(f64, f64)>> = vec![Vec::new(); picks.len()];
        let mut s: Vec<Vec<(f64, f64)>> = vec![Vec::new(); picks.len()];
        let mut c: Vec<Vec<(f64, f64)>> = vec![Vec::new(); picks.len()];
        for snr in [10.0, 15.0, 20.0, 25.0, 30.0, 40.0] {
            let inst = Instruments {
                snr_db: Some(snr),
                ..Default::default()
            };
            let mut est = Vec::new();
            let mut truth = [0.0; 8];
            for seed in seeds.clone() {
                let r = run(&rig, &inst, u, seed, Simulator::StateSpace, None, 6.0)
                    .ok_or("at flutter")?;
                truth = r.meta.truth.derivatives;
                let opt = IdentOptions {
                    method,
                    ..Default::default()
                };
                if let Ok(id) = identify(&r, &opt) {
                    est.push((id.derivatives, id.standard_error));
                }
            }
            let n = est.len() as f64;
            for (j, &(k, name)) in picks.iter().enumerate() {
                let m = est.iter().map(|e| e.0[k]).sum::<f64>() / n;
                let sd = (est.iter().map(|e| (e.0[k] - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
                let crb = est.iter().filter_map(|e| e.1.map(|s| s[k])).sum::<f64>() / n;
                let t = truth[k].abs();
                csv += &format!(
                    "{snr},{mname},{name},{:.6},{m:.6},{:.6},{sd:.6},{}\n",
                    truth[k],
                    sd / n.sqrt(),
                    if crb > 0.0 {
                        format!("{crb:.6}")
                    } else {
                        String::new()
                    }
                );
                b[j].push((snr, 100.0 * (m - truth[k]) / t));
                s[j].push((snr, 100.0 * sd / t));
                if crb > 0.0 {
                    c[j].push((snr, 100.0 * crb / t));
                }
            }
        }
        for (j, &(_, name)) in picks.iter().enumerate().take(2) {
            bias.push(Series {
                label: format!("{name} {mname}: mean of 32 − true"),
                points: b[j].clone(),
            });
        }
        for (j, &(_, name)) in picks.iter().enumerate().filter(|(j, _)| *j != 2) {
            scatter.push(Series {
                label: format!("{name} {mname}: scatter of one record"),
                points: s[j].clone(),
            });
            if !c[j].is_empty() {
                scatter.push(Series {
                    label: format!("{name} Cramér–Rao bound"),
                    points: c[j].clone(),
                });
            }
        }
    }
    std::fs::write(out.join("bias_vs_snr.csv"), csv)?;
    line_chart(
        &out.join("bias_vs_snr.png"),
        &Chart {
            title: "Kärkinen rig, 8 m/s: mean error of 32 records (% of the true value)",
            x_label: "SNR (dB)",
            y_label: "mean − true (%)",
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            series: bias,
        },
    )?;
    line_chart(
        &out.join("scatter_vs_snr.png"),
        &Chart {
            title: "Kärkinen rig, 8 m/s: standard deviation of one record (% of the true value)",
            x_label: "SNR (dB)",
            y_label: "standard deviation (%)",
            x_scale: Scale::Linear,
            y_scale: Scale::Log,
            series: scatter,
        },
    )?;
    print!("{}", std::fs::read_to_string(out.join("bias_vs_snr.csv"))?);
    Ok(())
}
