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

#[test]
fn time_domain_buffeting_rms_lies_in_the_sampling_interval_of_the_frequency_domain() {
    use spanwind::freq::response::dof_stats;
    use spanwind::freq::sweep::{buffeting_at, SweepOptions};
    use spanwind::time::buffeting::simulate;
    use spanwind::time::stats::moments;
    use spanwind::time::synth::{synthesize, SynthOptions, SynthPath};
    let mut c = load(Path::new("data/flat-plate/case.toml")).unwrap();
    let u = 40.0;
    // Frequency domain (the comparison only), over the band the records hold: from their lowest
    // bin (0.5/700 Hz) to 3 Hz.
    c.analysis.frequency_min_hz = 0.5 / 700.0;
    c.analysis.frequency_max_hz = 3.0;
    let (pk, _) = pk_sweep(&c.model, &c.site, &[u], 0.25, |_| ());
    let inwind: Vec<(f64, f64)> = (0..2)
        .map(|i| (pk.frequency_hz[0][i], pk.damping[0][i]))
        .collect();
    let twist = vec![0.0; c.model.nodes.len()];
    let (_, b) = buffeting_at(&c, u, &twist, &inwind, &SweepOptions::default());
    let node = c.analysis.output_nodes[0];
    let freq_rms: Vec<f64> = (1..3)
        .map(|d| {
            let phi: Vec<f64> = c
                .model
                .modes
                .shapes
                .row(3 * node + d)
                .iter()
                .copied()
                .collect();
            dof_stats(&phi, &b.cov, 600.0).rms[0]
        })
        .collect();
    // Time domain: 8 records of 700 s (the first 100 s dropped).
    let fits = Fits::new(&c.model, 100.0, 3);
    let seeds = 8;
    let mut rms = vec![Vec::new(); 2];
    for s in 0..seeds {
        let opt = SynthOptions {
            duration_s: 700.0,
            dt_s: 0.1,
            seed: 40 + s,
            path: SynthPath::Auto,
        };
        let field = synthesize(&c.model, &c.site, u, &opt, |_, _| ()).unwrap();
        let q = simulate(&c.model, &c.site, u, &fits, &field);
        for (k, d) in [1usize, 2].iter().enumerate() {
            let x: Vec<f64> = (1000..q[0].len())
                .map(|t| {
                    (0..2)
                        .map(|i| c.model.modes.shapes[(3 * node + d, i)] * q[i][t])
                        .sum()
                })
                .collect();
            rms[k].push(moments(&x)[1].sqrt());
        }
    }
    for k in 0..2 {
        let m = rms[k].iter().sum::<f64>() / seeds as f64;
        let sd = (rms[k].iter().map(|r| (r - m).powi(2)).sum::<f64>() / (seeds - 1) as f64).sqrt();
        let half = 2.365 * sd / (seeds as f64).sqrt(); // 95 %, t with 7 degrees of freedom
        eprintln!(
            "DOF {}: time domain {m:.5e} ± {half:.2e}, frequency domain {:.5e}",
            k + 1,
            freq_rms[k]
        );
        assert!(
            (m - freq_rms[k]).abs() <= half,
            "DOF {}: {m} ± {half} vs {}",
            k + 1,
            freq_rms[k]
        );
    }
}

/// A level 600 m deck of `n` nodes (uniform mesh) with a vertical and a torsion mode (one
/// half-wave each) at 0.25 and 0.4 Hz, exponential coherence, quasi-steady derivatives.
fn level_deck(dir: &std::path::Path, n: usize, lumping: &str) -> spanwind::case::Case {
    use std::f64::consts::PI;
    let mut csv = String::from("node,x,y,z,mode1_eta,mode1_theta,mode2_eta,mode2_theta\n");
    for k in 0..n {
        let x = 600.0 * k as f64 / (n - 1) as f64;
        let s = (PI * x / 600.0).sin();
        csv += &format!("{},{x},0,40,{s},0,0,{}\n", k + 1, 0.05 * s);
    }
    std::fs::write(dir.join("deck.csv"), csv).unwrap();
    let text = format!(
        r#"title = "level deck"
[site]
latitude_deg = 60.0
reference_height_m = 40.0
wind_along = "y"
uw_cospectrum = "none"
[site.turbulence]
model = "von_karman"
iu = 0.12
iw = 0.08
xlu_m = 150.0
xlw_m = 15.0
[site.coherence]
model = "exponential"
cu = [0.0, 10.0, 10.0]
cw = [0.0, 8.0, 8.0]
[nodes]
file = "deck.csv"
[[members]]
kind = "deck"
node_range = [1, {n}]
width_m = 20.0
mass_kg_m = 12000.0
inertia_kg_m2_m = 6.0e5
[members.coefficients]
cd = 0.08
dcl = 4.5
dcm = 1.1
[modes]
shapes = "deck.csv"
node_column = "node"
column = "mode{{mode}}_{{dof}}"
xi = "0"
eta = "eta"
theta = "theta"
frequencies_hz = [0.25, 0.4]
damping_ratio = 0.005
modal_mass = "from-members"
[analysis]
wind_speeds_m_s = [20.0]
frequency_max_hz = 2.0
output_nodes = [{}]
load_lumping = "{lumping}"
static_twist = false
"#,
        n / 2 + 1
    );
    let p = dir.join("case.toml");
    std::fs::write(&p, text).unwrap();
    load(&p).unwrap()
}

#[test]
fn time_domain_loads_follow_the_case_lumping_on_long_elements() {
    use spanwind::time::verify::{verify, VerifyPlan};
    // 11 nodes: 60 m elements against a w-coherence length of about 20/(8 × 0.4) ≈ 6 m.
    let plan = VerifyPlan {
        buffeting_speeds: vec![20.0],
        flutter: false,
        vortex: false,
        vortex_speeds: None,
        seeds: (1..=8).collect(),
        record_s: 600.0,
        dt_s: 0.1,
        vortex_record_s: 600.0,
        judged_dofs: [true; 3],
    };
    let d = tempfile::tempdir().unwrap();
    let app_a = level_deck(d.path(), 11, "app_a");
    let va = verify(&app_a, &plan, |_, _| ());
    let d2 = tempfile::tempdir().unwrap();
    let nodal = level_deck(d2.path(), 11, "nodal");
    let vn = verify(&nodal, &plan, |_, _| ());
    for (a, n) in va.buffeting.iter().zip(&vn.buffeting) {
        if a.frequency_domain <= 0.0 || a.dof == "xi" {
            continue;
        }
        eprintln!(
            "{}: app. A freq {:.4e} time {:.4e} ± {:.2e}; nodal freq {:.4e} time {:.4e} ± {:.2e}",
            a.dof,
            a.expected_record_rms,
            a.time_domain_mean,
            a.interval,
            n.expected_record_rms,
            n.time_domain_mean,
            n.interval
        );
        // Each lumping agrees with itself across the two domains.
        assert!(a.pass, "app. A {}: {a:?}", a.dof);
        assert!(n.pass, "nodal {}: {n:?}", n.dof);
    }
    // And the two lumpings differ measurably in torsion here: nodal time-domain loads against
    // the app. A frequency domain (the old mismatch) would not pass.
    let theta = |v: &spanwind::time::verify::Verification| {
        v.buffeting
            .iter()
            .find(|r| r.dof == "theta")
            .cloned()
            .unwrap()
    };
    let (a, n) = (theta(&va), theta(&vn));
    assert!(
        (n.time_domain_mean - a.expected_record_rms).abs() > a.interval,
        "nodal {} vs app. A {} ± {}",
        n.time_domain_mean,
        a.expected_record_rms,
        a.interval
    );
}

#[test]
fn a_verification_assembled_from_records_in_any_order_is_the_serial_one() {
    // The unit of work of a distributed campaign is one seeded record; the assembly takes the
    // records in the plan's seed order whatever order they arrive in, so the report is the
    // serial run's to the last bit (compared as JSON text).
    use spanwind::time::verify::{
        assemble, buffeting_record, flutter_check, setup, speed_setup, verify, VerifyPlan,
    };
    let d = tempfile::tempdir().unwrap();
    let case = level_deck(d.path(), 11, "app_a");
    let plan = VerifyPlan {
        buffeting_speeds: vec![15.0, 25.0],
        flutter: true,
        vortex: false,
        vortex_speeds: None,
        seeds: vec![3, 1, 2],
        record_s: 200.0,
        dt_s: 0.2,
        vortex_record_s: 600.0,
        judged_dofs: [true; 3],
    };
    let serial = verify(&case, &plan, |_, _| ());
    let vs = setup(&case, &plan);
    let mut records = Vec::new();
    for &u in plan.buffeting_speeds.iter().rev() {
        let sp = speed_setup(&case, u).expect("stable");
        for &s in &[2u64, 3, 1] {
            // Through JSON, as the records travel between processes.
            let r = buffeting_record(&case, &sp, s, &plan);
            let text = serde_json::to_string(&r).unwrap();
            records.push(serde_json::from_str(&text).unwrap());
        }
    }
    let flutter = flutter_check(&case, &vs, &plan);
    let merged = assemble(&case, &vs, &plan, &records, flutter, None);
    assert_eq!(
        serde_json::to_string(&serial).unwrap(),
        serde_json::to_string(&merged).unwrap()
    );
    assert_eq!(merged.buffeting.len(), 2 * 2); // η and θ (the deck has no lateral mode)
    assert!(merged.buffeting.iter().all(|r| r.records.len() == 3));
}

/// The time-domain model carries the frequency domain's aerodynamics: the σ of its own
/// transfer function (the state matrix with the rational forces, driven by the frequency
/// domain's load spectra) against the frequency-domain σ, on the 12-mode benchmark with the
/// table cut where its measurements end (U/(nB) = 17, so that the extrapolation rule decides
/// beyond: the vertical modes 2-3 reach U/(nB) = 23 at 60 m/s) under both rules, and on the
/// ESDU-profile case with its several speed groups. The section fit (one 3 × 3 fit over the
/// measured range, the time domain's model until session 16) misses the mid-span vertical at
/// 60 m/s by more than 3 %, so the comparison can fail; the modal fit of each speed stays
/// within 2 % on every DOF.
#[test]
fn the_time_domain_model_carries_the_frequency_domain_aerodynamics() {
    use spanwind::freq::sweep::{buffeting_at, SweepOptions};
    use spanwind::time::statespace::Fits;
    use spanwind::time::verify::{speed_setup, time_domain_model_covariance, VERIFY_LAGS};
    let dir = tempfile::tempdir().unwrap();
    let src = Path::new("data/suspension-12-modes");
    for f in ["uniform.toml", "case.toml", "mode_shapes.csv", "modes.csv"] {
        std::fs::copy(src.join(f), dir.path().join(f)).unwrap();
    }
    let table = std::fs::read_to_string(src.join("flutter_derivatives.csv")).unwrap();
    let cut: Vec<&str> = table
        .lines()
        .filter(|l| {
            l.split(',')
                .next()
                .and_then(|v| v.parse::<f64>().ok())
                .is_none_or(|vr| vr <= 17.0)
        })
        .collect();
    std::fs::write(dir.path().join("flutter_derivatives.csv"), cut.join("\n")).unwrap();
    let uniform = dir.path().join("uniform.toml");
    let text = std::fs::read_to_string(&uniform).unwrap();
    let hold = text.replace("extrapolate = \"quasi_steady\"", "extrapolate = \"hold\"");
    let esdu = dir.path().join("case.toml");
    let cases = [
        (
            spanwind::case::load_str(&text, &uniform).unwrap(),
            vec![30.0, 45.0, 60.0],
        ),
        (
            spanwind::case::load_str(&hold, &uniform).unwrap(),
            vec![60.0],
        ),
        (spanwind::case::load(&esdu).unwrap(), vec![60.0]),
    ];
    let mut section_worst = 0.0f64;
    for (mut case, speeds) in cases {
        case.analysis.frequency_grid = spanwind::case::FrequencyGrid::Fixed;
        let model = &case.model;
        let twist = vec![0.0; model.nodes.len()];
        for u in speeds {
            let sp = speed_setup(&case, u).expect("below flutter");
            let (g, b) = buffeting_at(&case, u, &twist, &sp.inwind, &SweepOptions::default());
            let modal = time_domain_model_covariance(&case, u, &twist, &sp.fits, &g);
            let section = Fits::new(model, u, VERIFY_LAGS);
            let section = time_domain_model_covariance(&case, u, &twist, &section, &g);
            for &node in &case.analysis.output_nodes {
                for d in 0..3 {
                    let phi = model.modes.shapes.row(3 * node + d).transpose();
                    let s =
                        |c: &nalgebra::DMatrix<f64>| (phi.transpose() * c * &phi)[(0, 0)].sqrt();
                    let (fd, tm, ts) = (s(&b.cov[0]), s(&modal), s(&section));
                    let e = tm / fd - 1.0;
                    assert!(
                        e.abs() <= 0.02,
                        "{}: {u} m/s DOF {d}: model {tm:.5e} vs frequency domain {fd:.5e} ({:+.2} %)",
                        case.title,
                        100.0 * e
                    );
                    section_worst = section_worst.max((ts / fd - 1.0).abs());
                }
            }
        }
    }
    assert!(
        section_worst > 0.03,
        "the section fit's worst {section_worst}"
    );
}
