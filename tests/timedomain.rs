//! Time domain: Roger's approximation and the state-space flutter speed against the
//! frequency-domain one (the only use of `freq/` here is that comparison).

use spanwind::case::load;
use spanwind::freq::flutter::pk_sweep;
use spanwind::time::statespace::{flutter_speed, Fits};
use std::path::Path;

fn check(case: &str, top: f64, tol_percent: f64) {
    let c = load(Path::new(case)).unwrap();
    let speeds: Vec<f64> = (1..=40).map(|i| top * i as f64 / 40.0).collect();
    let (_, onset) = pk_sweep(&c.model, &c.site, &speeds, 0.25, |_| ());
    let uf = onset.expect("frequency-domain flutter").speed_m_s;
    let fits = Fits::new(&c.model, top, 3);
    for r in fits.rfa.iter().flatten() {
        eprintln!("{case}: RFA fit error {:.4}, lags {:?}", r.error, r.lags);
        assert!(r.error < 0.10, "fit error {}", r.error);
    }
    let us = flutter_speed(&c.model, &c.site, &speeds, &fits, 0.01).expect("state-space flutter");
    eprintln!("{case}: state space {us:.3} m/s, frequency domain (p-k) {uf:.3} m/s");
    assert!(
        ((us - uf) / uf).abs() * 100.0 < tol_percent,
        "{case}: state space {us} m/s vs frequency domain {uf} m/s"
    );
}

#[test]
fn state_space_flutter_of_the_flat_plate_matches_the_frequency_domain() {
    check("data/flat-plate/case.toml", 100.0, 1.0);
}

#[test]
fn state_space_flutter_of_the_twelve_mode_bridge_matches_the_frequency_domain() {
    check("data/suspension-12-modes/case.toml", 80.0, 1.0);
}

#[test]
fn time_domain_free_decays_change_from_decay_to_growth_across_the_flutter_speed() {
    use nalgebra::{DMatrix, DVector};
    use spanwind::time::integrator::Discrete;
    use spanwind::time::statespace::{max_growth, state_matrix};
    let c = load(Path::new("data/flat-plate/case.toml")).unwrap();
    let fits = Fits::new(&c.model, 100.0, 3);
    let grid: Vec<f64> = (1..=40).map(|i| 2.5 * i as f64).collect();
    let uf = flutter_speed(&c.model, &c.site, &grid, &fits, 0.01).unwrap();
    for (f, grows) in [(0.97, false), (1.03, true)] {
        let u = f * uf;
        let a = state_matrix(&c.model, &c.site, u, &fits);
        let n = a.nrows();
        let d = Discrete::new(&a, &DMatrix::zeros(n, 1), 0.05);
        let mut z = DVector::zeros(n);
        z[1] = 1e-3; // torsion mode displaced
        let zero = DVector::zeros(1);
        let norm = |z: &DVector<f64>| (z[0] * z[0] + z[1] * z[1]).sqrt();
        // Envelope growth over the last 40 s of 80 s against the eigenvalue growth rate.
        let mut env = [0.0f64; 2];
        for k in 0..1600 {
            z = d.step(&z, &zero, &zero);
            let t = (k + 1) as f64 * 0.05;
            if (38.0..40.0).contains(&t) {
                env[0] = env[0].max(norm(&z));
            }
            if (78.0..80.0).contains(&t) {
                env[1] = env[1].max(norm(&z));
            }
        }
        let rate = (env[1] / env[0]).ln() / 40.0;
        let sigma = max_growth(&c.model, &c.site, u, &fits);
        assert_eq!(rate > 0.0, grows, "U = {u}: rate {rate}");
        assert!(
            (rate - sigma).abs() < 0.2 * sigma.abs() + 1e-3,
            "U = {u}: simulated {rate} vs eigenvalue {sigma}"
        );
    }
}
