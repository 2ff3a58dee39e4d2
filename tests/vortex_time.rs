//! Vortex shedding in time (`time/vortex.rs`) against closed forms and the frequency-domain
//! fixed point. The simulation never evaluates the band integral or Eq. 88-90; these tests do.

use spanwind::case::load;
use spanwind::time::verify::{vortex_band_speeds, vortex_check};
use spanwind::time::vortex::{simulate, VortexOptions, VortexStart};
use spanwind::viv::band::band_integral;
use spanwind::viv::VivCorrelation;
use std::f64::consts::PI;
use std::path::Path;

/// The Kärkinen-span case with a fixed bandwidth δ (γ = 0 makes Eq. 78 constant) and fully
/// correlated loads: the stationary modal variance is A² I(δ)/(δ ω⁴) (Eq. 79-81) with
/// A = Σ ½ρU²C̃h|φ|l, the fully correlated modal load RMS.
fn fixed_band(delta: f64, speed: f64) {
    let mut c = load(Path::new("data/karkinen-viv/case.toml")).unwrap();
    for m in c.model.members.iter_mut() {
        if let Some(s) = m.viv.as_mut() {
            s.gamma = [0.0; 2];
            s.delta0 = [delta; 2];
            s.delta_min = [0.0; 2];
            s.correlation = VivCorrelation::Full;
        }
    }
    let model = &c.model;
    let m = &model.members[0];
    let sec = m.viv.as_ref().unwrap();
    let (n1, zeta) = (model.modes.frequencies_hz[0], model.modes.damping[0]);
    let h = sec.height_m;
    let mut a = 0.0;
    for (k, &node) in m.nodes.iter().enumerate() {
        let z = model.frame.height(&model.nodes[node].position);
        let u = c.site.point(z, speed).mean_speed;
        a += 0.5
            * c.site.air_density
            * u
            * u
            * sec.c_rms[0].at(u / (h * n1))
            * h
            * model.modes.shapes[(3 * node + 1, 0)].abs()
            * m.interference_m[k];
    }
    let w = 2.0 * PI * n1;
    let exact = (a * a * band_integral(delta, zeta) / delta / w.powi(4)).sqrt();
    let sig: Vec<f64> = (1..=6u64)
        .map(|seed| {
            let opt = VortexOptions {
                seed,
                record_s: 3600.0,
                start: VortexStart::Rest,
                ..Default::default()
            };
            let r = simulate(model, &c.site, speed, &opt);
            assert_eq!(
                r.len(),
                1,
                "only the heave mode has heave vortex loads at {speed} m/s"
            );
            r[0].sigma_q
        })
        .collect();
    let n = sig.len() as f64;
    let mean = sig.iter().sum::<f64>() / n;
    let sd = (sig.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    eprintln!(
        "δ {delta}: simulated {mean:.4} ± {:.4} (sd of mean), Eq. 80 {exact:.4}",
        sd / n.sqrt()
    );
    // 4 standard errors of the mean (the records' own scatter) plus 1 % for the finite line set.
    assert!(
        (mean - exact).abs() <= 4.0 * sd / n.sqrt() + 0.01 * exact,
        "δ {delta}: simulated σ_q {mean} vs Eq. 80 {exact}"
    );
}

#[test]
fn a_fixed_narrow_band_gives_the_band_integral_response() {
    fixed_band(0.08, 9.0);
}

#[test]
fn a_fixed_wide_band_gives_the_band_integral_response() {
    fixed_band(0.6, 9.0);
}

#[test]
fn the_amplitude_dependent_response_matches_the_frequency_domain_fixed_point() {
    // Check (c) of `spanwind verify` on the idealised Kärkinen span, over both lock-in bands.
    let c = load(Path::new("data/karkinen-viv/case.toml")).unwrap();
    let speeds = vortex_band_speeds(&c);
    assert!(speeds.iter().any(|&u| u < 11.0) && speeds.iter().any(|&u| u > 13.0));
    let v = vortex_check(&c, &speeds, &[1, 2, 3, 4], 3600.0, || ()).unwrap();
    let modes: std::collections::BTreeSet<usize> = v.checks.iter().map(|k| k.mode).collect();
    assert_eq!(modes.into_iter().collect::<Vec<_>>(), vec![1, 2]);
    for k in &v.checks {
        eprintln!(
            "{} m/s mode {}: time {:.4} frequency {:.4} ({:+.1} %)",
            k.speed_m_s,
            k.mode,
            k.time_domain_mean,
            k.frequency_domain,
            100.0 * k.relative_error
        );
        assert!(k.pass, "{k:?}");
    }
}

#[test]
fn no_vortex_data_means_no_vortex_check() {
    let c = load(Path::new("data/flat-plate/case.toml")).unwrap();
    assert!(vortex_check(&c, &[10.0], &[1, 2], 600.0, || ()).is_none());
}
