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
