//! How well the time domain's model carries the frequency domain's aerodynamics: at each speed
//! the σ of the time-domain model itself (its transfer function, `statespace::Impedance`,
//! driven by the frequency domain's load spectra) against the frequency-domain σ at the output
//! nodes, with the section fit (one 3 × 3 Roger fit per member over the table's measured range)
//! and with the modal fit of that speed (`time::modal_fit`, what `spanwind verify` uses), and
//! the largest difference |δζ/ζ| + 3|δf/f| between the state matrix's modes and p-k.
//!
//! `cargo run --release --example time_domain_model -- [CASE] [LAGS] [SPEEDS]`, e.g.
//! `-- data/suspension-12-modes/uniform.toml 4 30,45,60` (the README's numbers).
use nalgebra::DMatrix;
use num_complex::Complex64;
use spanwind::freq::loads::LoadState;
use spanwind::freq::response::buffeting_with;
use spanwind::freq::sweep::{buffeting_at, SweepOptions};
use spanwind::time::statespace::{inwind_modes, Fits, Impedance};
use spanwind::time::verify::speed_setup;

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or("data/suspension-12-modes/uniform.toml".into());
    let lags: usize = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(4);
    let speeds: Vec<f64> = std::env::args()
        .nth(3)
        .map(|s| s.split(',').map(|x| x.parse().unwrap()).collect())
        .unwrap_or(vec![30.0, 45.0, 60.0]);
    let mut case = spanwind::case::load(std::path::Path::new(&path)).unwrap();
    case.analysis.frequency_grid = spanwind::case::FrequencyGrid::Fixed;
    let top = speeds.iter().cloned().fold(0.0, f64::max);
    let fits = Fits::new(&case.model, top, lags);
    let model = &case.model;
    let m = model.modes.len();
    for u in speeds {
        let sp = speed_setup(&case, u).unwrap();
        let t0 = std::time::Instant::now();
        let fm = fits
            .clone()
            .with_modal(model, &case.site, u, &sp.inwind, lags);
        let mf = fm.modal.as_ref().unwrap();
        println!(
            "U = {u}: modal fit {:.2} s, {} groups, error {:.4}, lags {:?}",
            t0.elapsed().as_secs_f64(),
            mf.groups.len(),
            mf.error,
            mf.groups[0].lags
        );
        for (name, f) in [("section", &fits), ("modal", &fm)] {
            let ss = inwind_modes(model, &case.site, u, f).unwrap();
            let mut worst = (0, 0.0);
            for i in 0..m {
                let (fq, z) = sp.inwind[i];
                let &(fs, zs) = ss
                    .iter()
                    .min_by(|a, b| (a.0 - fq).abs().total_cmp(&(b.0 - fq).abs()))
                    .unwrap();
                let met = (zs / z - 1.0).abs() + 3.0 * (fs / fq - 1.0).abs();
                if met > worst.1 {
                    worst = (i + 1, met);
                }
            }
            println!(
                "  {name}: worst mode metric vs p-k: mode {} {:.2}%",
                worst.0,
                100.0 * worst.1
            );
        }
        let twist = vec![0.0; model.nodes.len()];
        let (g, b) = buffeting_at(&case, u, &twist, &sp.inwind, &SweepOptions::default());
        let loads = LoadState::with_lumping(
            model,
            &case.site,
            u,
            &twist,
            spanwind::freq::loads::CoherencePath::Fast,
            case.analysis.load_lumping,
        );
        let rows: Vec<usize> = case
            .analysis
            .output_nodes
            .iter()
            .flat_map(|k| [3 * k, 3 * k + 1, 3 * k + 2])
            .collect();
        let mut res = Vec::new();
        for f in [&fits, &fm] {
            let imp = Impedance::new(model, &case.site, u, f);
            let mk = || |w: f64, out: &mut DMatrix<Complex64>| imp.at(w, out);
            res.push(buffeting_with(&loads, &mk, &model.modes.shapes, &g, &rows));
        }
        for node in &case.analysis.output_nodes {
            for d in 0..3 {
                let phi = model.modes.shapes.row(3 * node + d).transpose();
                let v = |c: &DMatrix<f64>| (phi.transpose() * c * &phi)[(0, 0)].sqrt();
                let s0 = v(&b.cov[0]);
                println!("  node {} {} σ freq {:.5e} | section-fit model {:+.2}% | modal-fit model {:+.2}%", model.nodes[*node].id, ["xi","eta","theta"][d], s0, 100.0*(v(&res[0].cov[0])/s0-1.0), 100.0*(v(&res[1].cov[0])/s0-1.0));
            }
        }
    }
}
