//! Pylon and cable members: drag-only loads, vertical separations, lumping of cable drag to the
//! end nodes, and the quasi-steady along-wind aerodynamic damping, against closed forms.

use nalgebra::DMatrix;
use num_complex::Complex64;
use spanwind::case::{load_str, Case};
use spanwind::freq::flutter::pk_sweep;
use spanwind::freq::loads::{CoherencePath, LoadState};
use std::f64::consts::PI;
use std::path::Path;

/// A 100 m pylon (nodes every 10 m from z = 10 m) and a cable from its top to a ground anchor
/// 100 m away across the wind; one along-wind mode ξ = z/100 on the pylon (the anchor, node 20,
/// does not move).
fn pylon_case(dir: &Path, profile: &str) -> Case {
    let mut csv = String::from("node,x,y,z,mode1_xi,mode1_eta,mode1_theta\n");
    for k in 1..=10 {
        let z = 10.0 * k as f64;
        csv += &format!("{k},0,0,{z},{},0,0\n", z / 100.0);
    }
    csv += "20,100,0,0,0,0,0\n";
    std::fs::write(dir.join("pylon.csv"), csv).unwrap();
    let text = format!(
        r#"
[site]
latitude_deg = 60.0
{profile}
reference_height_m = 50.0
wind_along = "y"
uw_cospectrum = "none"
[site.turbulence]
model = "von_karman"
iu = 0.1
iw = 0.05
xlu_m = 150.0
xlw_m = 15.0
[site.coherence]
model = "exponential"
cu = [0.0, 10.0, 10.0]
cw = [0.0, 8.0, 8.0]
[nodes]
file = "pylon.csv"
[[members]]
name = "pylon"
kind = "pylon"
node_range = [1, 10]
width_m = 4.0
mass_kg_m = 50000.0
[members.coefficients]
cd = 1.2
[[members]]
name = "stay"
kind = "cable"
nodes = [10, 20]
width_m = 0.1
[members.coefficients]
cd = 1.0
[modes]
shapes = "pylon.csv"
frequencies_hz = [0.5]
damping_ratio = 0.01
modal_mass = [2.0e6]
[analysis]
output_nodes = [10]
"#
    );
    load_str(&text, &dir.join("case.toml")).unwrap()
}

#[test]
fn drag_loads_of_pylon_and_cable_at_full_correlation() {
    // At n → 0 the coherence and the lumping correction are 1, the admittance is unity and the
    // modal load spectrum is (Σ_a φ_a ρ Ū_a C_D d l_a √S_uu,a)² (Eq. 24-25 for the drag alone).
    let dir = tempfile::tempdir().unwrap();
    let c = pylon_case(dir.path(), "");
    let u = 30.0;
    let zero = vec![0.0; c.model.nodes.len()];
    let loads = LoadState::new(&c.model, &c.site, u, &zero, CoherencePath::Dense);
    let mut ws = loads.workspace();
    let mut sq = DMatrix::<Complex64>::zeros(1, 1);
    let n = 1e-7;
    loads.modal_spectrum(n, &mut ws, &mut sq);
    let p = c.site.point(50.0, u);
    let rho = 1.25;
    let phi_scale = 1.0 / (2.0e6f64).sqrt();
    // Pylon: l = 10 m inside, 5 m at the ends (z = 10 and 100).
    let mut amp = 0.0;
    for k in 1..=10 {
        let z = 10.0 * k as f64;
        let l = if k == 1 || k == 10 { 5.0 } else { 10.0 };
        amp += phi_scale * z / 100.0 * rho * u * 1.2 * 4.0 * l;
    }
    // Cable: projected length normal to the wind √(100² + 100²), half to the pylon top.
    let half = 0.5 * (2.0f64).sqrt() * 100.0;
    amp += phi_scale * 1.0 * rho * u * 1.0 * 0.1 * half;
    let want = amp * amp * p.s_uu(n);
    assert!(
        (sq[(0, 0)].re / want - 1.0).abs() < 1e-5,
        "{} vs {want}",
        sq[(0, 0)].re
    );
}

#[test]
fn quasi_steady_drag_damps_the_along_wind_mode() {
    // P1* = −2C_H/K gives c_ξξ = −ρ d Ū C_D per length, so the along-wind mode gains
    // ζ_a = Σ_a ρ d Ū_a C_D l_a φ_a²/(2ω) (uniform flow).
    let dir = tempfile::tempdir().unwrap();
    let c = pylon_case(dir.path(), "");
    let u = 40.0;
    let (pk, _) = pk_sweep(&c.model, &c.site, &[u], 0.5, |_| ());
    let w = 2.0 * PI * 0.5;
    let mut s = 0.0;
    for k in 1..=10 {
        let z = 10.0 * k as f64;
        let l = if k == 1 || k == 10 { 5.0 } else { 10.0 };
        s += 1.25 * 4.0 * u * 1.2 * l * (z / 100.0).powi(2) / 2.0e6;
    }
    s += 1.25 * 0.1 * u * 1.0 * 0.5 * (2.0f64).sqrt() * 100.0 / 2.0e6;
    let zeta_a = s / (2.0 * w);
    let got = pk.damping[0][0];
    assert!(
        (got - (0.01 + zeta_a)).abs() < 2e-4 * (0.01 + zeta_a),
        "{got} vs {}",
        0.01 + zeta_a
    );
}

#[test]
fn pylon_heights_follow_the_log_profile() {
    // With a log profile each pylon node sees its own Ū(z) (Eq. 22) and its own spectrum.
    let dir = tempfile::tempdir().unwrap();
    let c = pylon_case(dir.path(), "z0_m = 0.05");
    let zero = vec![0.0; c.model.nodes.len()];
    let loads = LoadState::new(&c.model, &c.site, 30.0, &zero, CoherencePath::Fast);
    let us = c.site.ustar(30.0).unwrap();
    let f = c.site.coriolis();
    for (a, n) in loads.nodes.iter().enumerate() {
        let z = c.model.nodes[n.node].position[2];
        if z <= 0.0 {
            continue;
        }
        let want = us / 0.4 * ((z / 0.05).ln() + 34.5 * f * z / us);
        assert!((loads.speed[a] - want).abs() < 1e-9, "z = {z}");
    }
}
