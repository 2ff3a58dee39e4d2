//! The frequency-domain solver against closed forms, published formulas and invariances.

use nalgebra::DMatrix;
use num_complex::Complex64;
use spanwind::case::{self, load_str, Case};
use spanwind::freq::flutter::{pk_sweep, pk_sweep_full};
use spanwind::freq::impedance::Aeroelastic;
use spanwind::freq::loads::{CoherencePath, LoadState};
use spanwind::freq::response::{dof_stats, nodal_variance_eq61, response_spectrum};
use spanwind::freq::static_resp::{divergence_speed, fixed_point, static_modal};
use spanwind::freq::sweep::{buffeting_at, flutter, SweepOptions};
use std::f64::consts::PI;
use std::path::Path;

/// A straight level deck of `n` nodes over `span` m (wind along y), modes given as
/// (frequency Hz, kind, half-waves) with kind 0 = lateral, 1 = vertical, 2 = torsion.
fn deck_case(
    dir: &Path,
    n: usize,
    span: f64,
    modes: &[(f64, usize, usize)],
    extra: &str,
    scale: f64,
) -> Case {
    let mut csv = String::from("node,x,y,z");
    for i in 0..modes.len() {
        csv += &format!(",mode{0}_xi,mode{0}_eta,mode{0}_theta", i + 1);
    }
    csv += "\n";
    for k in 0..n {
        let x = span * k as f64 / (n - 1) as f64;
        csv += &format!("{},{x},0,40", k + 1);
        for (_, kind, hw) in modes {
            let v = scale * (PI * *hw as f64 * x / span).sin();
            let mut c = [0.0; 3];
            c[*kind] = v;
            csv += &format!(",{},{},{}", c[0], c[1], c[2]);
        }
        csv += "\n";
    }
    std::fs::write(dir.join("shapes.csv"), csv).unwrap();
    let freqs: Vec<String> = modes.iter().map(|m| m.0.to_string()).collect();
    let text = format!(
        r#"
title = "test deck"
[site]
latitude_deg = 60.0
z0_m = 0.05
reference_height_m = 40.0
wind_along = "y"
[site.turbulence]
model = "von_karman"
iu = 0.12
iw = 0.06
xlu_m = 150.0
xlw_m = 15.0
[site.coherence]
model = "exponential"
cu = [0.0, 10.0, 10.0]
cw = [0.0, 8.0, 8.0]
[nodes]
file = "shapes.csv"
[[members]]
kind = "deck"
node_range = [1, {n}]
width_m = 20.0
mass_kg_m = 12000.0
inertia_kg_m2_m = 6.0e5
[members.coefficients]
cd = 0.08
dcd = 0.0
cl = 0.1
dcl = 4.5
cm = 0.02
dcm = 1.1
{extra}
[modes]
shapes = "shapes.csv"
frequencies_hz = [{}]
damping_ratio = 0.005
modal_mass = "from-members"
[analysis]
wind_speeds_m_s = [20.0]
frequency_min_hz = 0.001
frequency_max_hz = 2.0
frequency_step_hz = 0.002
resonance_step_hz = 0.0005
output_nodes = [{}]
"#,
        freqs.join(", "),
        n / 2 + 1
    );
    let p = dir.join("case.toml");
    std::fs::write(&p, &text).unwrap();
    case::load(&p).unwrap()
}

fn inwind(c: &Case, u: f64) -> Vec<(f64, f64)> {
    let (pk, _) = pk_sweep(&c.model, &c.site, &[u], 0.5, |_| ());
    (0..c.model.modes.len())
        .map(|i| (pk.frequency_hz[0][i], pk.damping[0][i]))
        .collect()
}

fn rms_eta(c: &Case, u: f64, refine: f64, path: CoherencePath) -> f64 {
    let twist = vec![0.0; c.model.nodes.len()];
    let opt = SweepOptions {
        path,
        grid_refine: refine,
        ..Default::default()
    };
    let (_, b) = buffeting_at(c, u, &twist, &inwind(c, u), &opt);
    let k = c.analysis.output_nodes[0];
    let phi: Vec<f64> = c
        .model
        .modes
        .shapes
        .row(3 * k + 1)
        .iter()
        .copied()
        .collect();
    dof_stats(&phi, &b.cov, 600.0).rms[0]
}

#[test]
fn one_mode_without_coupling_matches_davenport() {
    // Eq. 14-15: σ² ≈ ∫S_Q dn/K̃² + π n_i S_Q(n_i)/(4 ζ K̃²), K̃ = ω_i² for unit modal mass.
    let dir = tempfile::tempdir().unwrap();
    let extra = "[members.flutter]\nsource = \"none\"";
    let c = deck_case(dir.path(), 41, 400.0, &[(0.6, 1, 1)], extra, 1.0);
    let u = 20.0;
    let zero = vec![0.0; c.model.nodes.len()];
    let loads = LoadState::new(&c.model, &c.site, u, &zero, CoherencePath::Fast);
    let mut ws = loads.workspace();
    let mut sq = DMatrix::<Complex64>::zeros(1, 1);
    let mut s = |n: f64| {
        loads.modal_spectrum(n, &mut ws, &mut sq);
        sq[(0, 0)].re
    };
    // ∫ S_Q dn by Simpson on a fine logarithmic grid.
    let (a, b, m) = ((1e-4f64).ln(), (50.0f64).ln(), 4000);
    let h = (b - a) / m as f64;
    let mut bg = 0.0;
    for i in 0..=m {
        let t = a + i as f64 * h;
        let w = if i == 0 || i == m {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        bg += w * s(t.exp()) * t.exp();
    }
    bg *= h / 3.0;
    let (n1, z) = (0.6, 0.005);
    let k2 = (2.0 * PI * n1).powi(4);
    let davenport = (bg / k2 + PI * n1 * s(n1) / (4.0 * z * k2)).sqrt();
    let got =
        rms_eta(&c, u, 1.0, CoherencePath::Fast) / c.model.modes.shapes[(3 * 20 + 1, 0)].abs();
    assert!(
        (got / davenport - 1.0).abs() < 0.02,
        "modal RMS {got} vs Davenport {davenport}"
    );
}

#[test]
fn mode_shape_scaling_changes_no_physical_response() {
    let d1 = tempfile::tempdir().unwrap();
    let d2 = tempfile::tempdir().unwrap();
    let modes = [(0.2, 1, 1), (0.45, 2, 1), (0.5, 1, 2)];
    let a = deck_case(d1.path(), 21, 300.0, &modes, "", 1.0);
    let b = deck_case(d2.path(), 21, 300.0, &modes, "", -37.0);
    // The in-wind modes agree to round-off; the buffeting on one frequency grid (the grid
    // follows the in-wind damping, and a last-digit change may add a grid point) to 1e-10.
    let (wa, wb) = (inwind(&a, 30.0), inwind(&b, 30.0));
    for (x, y) in wa.iter().zip(&wb) {
        assert!(
            (x.0 - y.0).abs() < 1e-12 * x.0 && (x.1 - y.1).abs() < 1e-12,
            "{x:?} {y:?}"
        );
    }
    // η displacement RMS at the output node (the fourth value: ξ's three, then η's).
    let rms = |c: &Case| output_rms(c, 30.0, &wa, 1.0).0[3];
    let (ra, rb) = (rms(&a), rms(&b));
    assert!((ra / rb - 1.0).abs() < 1e-10, "{ra} vs {rb}");
}

#[test]
fn halving_every_frequency_spacing_changes_rms_by_less_than_half_a_percent() {
    let dir = tempfile::tempdir().unwrap();
    let c = three_mode_deck(dir.path());
    for u in [15.0, 40.0] {
        let (r1, r2) = (
            rms_eta(&c, u, 1.0, CoherencePath::Fast),
            rms_eta(&c, u, 2.0, CoherencePath::Fast),
        );
        assert!((r1 / r2 - 1.0).abs() < 0.005, "U = {u}: {r1} vs {r2}");
    }
    // The 12-mode model with ESDU coherence, at one speed, every output DOF.
    let c = case::load(Path::new("data/suspension-12-modes/case.toml")).unwrap();
    let u = 40.0;
    let iw = inwind(&c, u);
    let twist = vec![0.0; c.model.nodes.len()];
    let run = |refine: f64| {
        let opt = SweepOptions {
            grid_refine: refine,
            ..Default::default()
        };
        let (_, b) = buffeting_at(&c, u, &twist, &iw, &opt);
        let k = c.analysis.output_nodes[0];
        (0..3)
            .map(|d| {
                dof_stats(
                    &c.model
                        .modes
                        .shapes
                        .row(3 * k + d)
                        .iter()
                        .copied()
                        .collect::<Vec<_>>(),
                    &b.cov,
                    600.0,
                )
            })
            .collect::<Vec<_>>()
    };
    let (s1, s2) = (run(1.0), run(2.0));
    for d in 0..3 {
        for g in 0..3 {
            assert!(
                (s1[d].rms[g] / s2[d].rms[g] - 1.0).abs() < 0.005,
                "dof {d}, γ {g}: {} vs {}",
                s1[d].rms[g],
                s2[d].rms[g]
            );
        }
    }
}

#[test]
fn dense_and_semiseparable_coherence_agree() {
    let dir = tempfile::tempdir().unwrap();
    let c = deck_case(
        dir.path(),
        60,
        590.0,
        &[(0.2, 1, 1), (0.45, 2, 1), (0.3, 0, 1)],
        "",
        1.0,
    );
    let twist = vec![0.0; c.model.nodes.len()];
    let fast = LoadState::new(&c.model, &c.site, 25.0, &twist, CoherencePath::Fast);
    let dense = LoadState::new(&c.model, &c.site, 25.0, &twist, CoherencePath::Dense);
    let (mut w1, mut w2) = (fast.workspace(), dense.workspace());
    let (mut a, mut b) = (DMatrix::zeros(3, 3), DMatrix::zeros(3, 3));
    for n in [0.001, 0.05, 0.3, 1.5] {
        fast.modal_spectrum(n, &mut w1, &mut a);
        dense.modal_spectrum(n, &mut w2, &mut b);
        let scale = b.iter().map(|x: &Complex64| x.norm()).fold(0.0, f64::max);
        let diff = (&a - &b).iter().map(|x| x.norm()).fold(0.0, f64::max);
        assert!(diff <= 1e-10 * scale, "n = {n}: {diff} vs {scale}");
    }
    // The comparison above includes the u-w cross-spectrum (Kaimal, Eq. 41-42, the default
    // with a log profile): the dense path's cross terms (three products and the transposed
    // correction of `modal_spectrum`) against the O(N) recursion's own. Without it S_Q moves
    // by more than round-off, so the cross terms were there to be compared.
    let text = std::fs::read_to_string(dir.path().join("case.toml")).unwrap();
    let none = text.replace(
        "wind_along = \"y\"",
        "wind_along = \"y\"\nuw_cospectrum = \"none\"",
    );
    assert_ne!(none, text);
    let c0 = load_str(&none, &dir.path().join("case.toml")).unwrap();
    let plain = LoadState::new(&c0.model, &c0.site, 25.0, &twist, CoherencePath::Dense);
    let mut w3 = plain.workspace();
    let mut p = DMatrix::zeros(3, 3);
    for n in [0.001, 0.05, 0.3, 1.5] {
        dense.modal_spectrum(n, &mut w2, &mut b);
        plain.modal_spectrum(n, &mut w3, &mut p);
        let scale = b.iter().map(|x: &Complex64| x.norm()).fold(0.0, f64::max);
        let moved = (&b - &p).iter().map(|x| x.norm()).fold(0.0, f64::max);
        assert!(
            moved > 1e-4 * scale,
            "n = {n}: no u-w term ({moved} vs {scale})"
        );
    }
}

fn assert_hermitian_psd(s: &DMatrix<Complex64>, what: &str) {
    let m = s.nrows();
    let scale = s.iter().map(|x| x.norm()).fold(0.0, f64::max);
    for i in 0..m {
        for j in 0..m {
            assert!(
                (s[(i, j)] - s[(j, i)].conj()).norm() <= 1e-12 * scale,
                "{what} not Hermitian"
            );
        }
    }
    let eig = s.clone().symmetric_eigenvalues();
    assert!(
        eig.iter().all(|l| *l >= -1e-9 * scale),
        "{what} not PSD: {eig}"
    );
}

#[test]
fn load_and_response_spectra_are_hermitian_and_positive_semidefinite() {
    let c = case::load(Path::new("data/suspension-12-modes/case.toml")).unwrap();
    let twist = vec![0.0; c.model.nodes.len()];
    let loads = LoadState::new(&c.model, &c.site, 40.0, &twist, CoherencePath::Fast);
    let aero = Aeroelastic::new(&c.model, &c.site, 40.0);
    let mut ws = loads.workspace();
    let m = c.model.modes.len();
    let mut sq = DMatrix::zeros(m, m);
    let mut b = DMatrix::zeros(m, m);
    let (mut cc, mut kk) = (DMatrix::zeros(m, m), DMatrix::zeros(m, m));
    for n in [0.003, 0.1, 0.28, 0.9] {
        loads.modal_spectrum(n, &mut ws, &mut sq);
        assert_hermitian_psd(&sq, "S_Q");
        aero.impedance(2.0 * PI * n, &mut b, &mut cc, &mut kk);
        assert_hermitian_psd(&response_spectrum(&b, &sq), "S_q");
    }
}

#[test]
fn response_spectra_integrate_to_the_variances_and_eq61_holds() {
    let dir = tempfile::tempdir().unwrap();
    let c = three_mode_deck(dir.path());
    let u = 30.0;
    let twist = vec![0.0; c.model.nodes.len()];
    let (g, b) = buffeting_at(&c, u, &twist, &inwind(&c, u), &SweepOptions::default());
    let k = c.analysis.output_nodes[0];
    for d in 0..3 {
        let phi: Vec<f64> = c
            .model
            .modes
            .shapes
            .row(3 * k + d)
            .iter()
            .copied()
            .collect();
        let var = dof_stats(&phi, &b.cov, 600.0).rms[0].powi(2);
        let integral: f64 = b.spectra[d]
            .iter()
            .zip(&g.weight_hz)
            .map(|(s, w)| s * w)
            .sum();
        assert!((integral - var).abs() <= 1e-9 * var.max(1e-30), "dof {d}");
        let eq61 = nodal_variance_eq61(&phi, &b.cov[0]);
        assert!(
            (eq61 - var).abs() <= 1e-9 * var.max(1e-30),
            "Eq. 61, dof {d}: {eq61} vs {var}"
        );
    }
}

#[test]
fn uw_cospectrum_lowers_the_response_when_c_and_slope_share_a_sign() {
    // Thesis after Eq. 41: with C_i and dC_i/dα of equal signs the cross-spectrum decreases the
    // buffeting response, and vice versa. One vertical mode, vertical load only.
    let dir = tempfile::tempdir().unwrap();
    let rms = |cl: f64, dcl: f64, uw: &str| {
        let extra = "[members.flutter]\nsource = \"none\"";
        let mut c = deck_case(dir.path(), 21, 300.0, &[(0.4, 1, 1)], extra, 1.0);
        c.model.members[0].aero.coefficients = spanwind::aero::StaticCoefficients {
            cl,
            dcl,
            ..Default::default()
        };
        c.site.uw = if uw == "kaimal" {
            spanwind::wind::UwModel::Kaimal
        } else {
            spanwind::wind::UwModel::None
        };
        rms_eta(&c, 25.0, 1.0, CoherencePath::Fast)
    };
    // C_V = −C_L, dC_V/dα = −(C_L' + C_D): equal signs for C_L > 0, C_L' > 0.
    assert!(rms(0.3, 4.0, "kaimal") < rms(0.3, 4.0, "none"));
    assert!(rms(-0.3, 4.0, "kaimal") > rms(-0.3, 4.0, "none"));
}

fn flat_plate(f_eta: f64, f_theta: f64) -> Case {
    let text = std::fs::read_to_string("data/flat-plate/case.toml")
        .unwrap()
        .replace(
            "frequencies_hz = [0.15, 0.30]",
            &format!("frequencies_hz = [{f_eta}, {f_theta}]"),
        );
    load_str(&text, Path::new("data/flat-plate/case.toml")).unwrap()
}

#[test]
fn flat_plate_flutter_agrees_with_selberg_and_the_two_methods_agree() {
    let (b, m, j, rho) = (30.0f64, 20000.0f64, 2.5e6f64, 1.25f64);
    let r = (j / m).sqrt();
    for ratio in [1.5, 2.0, 2.5, 3.0] {
        let (fe, ft) = (0.15, 0.15 * ratio);
        let selberg =
            3.72 * b * ft * (m * r * (1.0 - (fe / ft).powi(2)) / (rho * b.powi(3))).sqrt();
        let mut c = flat_plate(fe, ft);
        c.analysis.wind_speeds_m_s = (1..=40).map(|i| 0.05 * selberg * i as f64).collect();
        let (_, fl) = flutter(&c, &SweepOptions::default(), |_, _, _| ());
        let (a, pk) = (
            fl.method.spectral_peak.unwrap(),
            fl.method.pk_eigen.unwrap(),
        );
        assert!(
            (pk.speed_m_s / selberg - 1.0).abs() < 0.03,
            "ratio {ratio}: p-k {} vs Selberg {selberg}",
            pk.speed_m_s
        );
        assert!(
            (a.speed_m_s / pk.speed_m_s - 1.0).abs() < 0.005,
            "ratio {ratio}: {} vs {}",
            a.speed_m_s,
            pk.speed_m_s
        );
        assert_eq!(pk.mode, 2, "the torsional branch goes unstable");
    }
}

#[test]
fn twelve_mode_model_methods_agree_and_the_torsion_mode_keeps_its_identity() {
    let c = case::load(Path::new("data/suspension-12-modes/case.toml")).unwrap();
    let (_, fl) = flutter(&c, &SweepOptions::default(), |_, _, _| ());
    let (a, pk) = (
        fl.method.spectral_peak.unwrap(),
        fl.method.pk_eigen.unwrap(),
    );
    assert!((a.speed_m_s / pk.speed_m_s - 1.0).abs() < 0.005);
    // modes.csv labels mode 9 (0.2784 Hz) torsion, beside the vertical mode 10 (0.2815 Hz).
    assert_eq!(pk.mode, 9);
    // Fine p-k sweep: branch 9 stays continuous and stays torsion-dominated.
    let speeds: Vec<f64> = (1..=130).map(|i| 0.5 * i as f64).collect();
    let (sw, _) = pk_sweep(&c.model, &c.site, &speeds, 0.25, |_| ());
    for (k, u) in speeds.iter().enumerate().skip(1) {
        let (z0, z1) = (sw.damping[k - 1][8], sw.damping[k][8]);
        let (f0, f1) = (sw.frequency_hz[k - 1][8], sw.frequency_hz[k][8]);
        assert!(
            (z1 - z0).abs() < 0.004,
            "damping jump at {} m/s: {z0} → {z1}",
            u
        );
        assert!(
            (f1 - f0).abs() < 0.003,
            "frequency jump at {} m/s: {f0} → {f1}",
            u
        );
        // The vertical mode 10 keeps a frequency above 0.275 Hz (it does not swap with 9).
        assert!(sw.frequency_hz[k][9] > 0.275);
    }
}

#[test]
fn static_twist_feedback_and_divergence_of_one_torsion_mode() {
    // One uniform torsion mode, uniform flow: A = q B² C_M'/J, divergence at
    // U_D = √(2 J ω²/(ρ B² C_M')).
    let mut c = flat_plate(0.15, 0.30);
    c.model.modes.frequencies_hz = vec![0.30];
    c.model.modes.damping = vec![0.0];
    let col = c.model.modes.shapes.column(1).into_owned();
    c.model.modes.shapes = DMatrix::from_column_slice(col.len(), 1, col.as_slice());
    c.model.members[0].aero.coefficients.cm = 0.05;
    let (j, b, rho, dcm) = (2.5e6, 30.0, 1.25, PI / 2.0);
    let w = 2.0 * PI * 0.30;
    let ud = (2.0 * j * w * w / (rho * b * b * dcm)).sqrt();
    let got = divergence_speed(&c.model, &c.site, 2.0 * ud).unwrap();
    assert!((got / ud - 1.0).abs() < 1e-6, "{got} vs {ud}");
    // Below divergence the thesis's sub-stepping converges to the direct solution, and the twist
    // is the linear-theory θ = θ₀/(1 − (U/U_D)²).
    let u = 0.6 * ud;
    let q = static_modal(&c.model, &c.site, u).unwrap();
    let it = fixed_point(&c.model, &c.site, u, &nalgebra::DVector::zeros(1), 400);
    assert!((q[0] - it[0]).abs() < 1e-10 * q[0].abs());
    let theta0 = 0.5 * rho * u * u * b * b * 0.05 / (j * w * w);
    let theta = q[0] * c.model.modes.shapes[(2, 0)];
    assert!((theta / (theta0 / (1.0 - 0.36)) - 1.0).abs() < 1e-9);
}

/// The dense pairs of the fast path (one coherence per distinct pair geometry, pairs whose
/// coherence is provably below e^(−60) left out) against the plain dense path, on models with
/// pylons and stays, ESDU 86010 and exponential coherence, up to frequencies where most pairs
/// are negligible.
#[test]
fn dense_pair_shortcuts_change_no_modal_load_spectrum() {
    use spanwind::wind::CoherenceModel;
    let karkinen = case::load(Path::new("data/karkinen-bridge/case.toml")).unwrap();
    let mut exponential = case::load(Path::new("data/karkinen-bridge/case.toml")).unwrap();
    exponential.site.coherence = CoherenceModel::Exponential {
        cu: [3.0, 10.0, 10.0],
        cw: [3.0, 6.5, 6.5],
    };
    let twelve = case::load(Path::new("data/suspension-12-modes/case.toml")).unwrap();
    for (name, c) in [
        ("Kärkinen, ESDU", &karkinen),
        ("Kärkinen, exponential", &exponential),
        ("12 modes, ESDU", &twelve),
    ] {
        let m = c.model.modes.len();
        let twist = vec![0.0; c.model.nodes.len()];
        for u in [12.0, 35.0] {
            let fast = LoadState::new(&c.model, &c.site, u, &twist, CoherencePath::Fast);
            let dense = LoadState::new(&c.model, &c.site, u, &twist, CoherencePath::Dense);
            let (pairs, classes, _) = fast.dense_pair_counts(0.0);
            assert!(
                pairs > 0 && classes < pairs,
                "{name}: {classes} classes of {pairs} pairs"
            );
            let (_, _, dead_hi) = fast.dense_pair_counts(3.0);
            assert!(dead_hi > 0, "{name}: no pair negligible at 3 Hz");
            assert_eq!(
                dense.dense_pair_counts(3.0).2,
                0,
                "the dense path drops nothing"
            );
            let (mut w1, mut w2) = (fast.workspace(), dense.workspace());
            let (mut a, mut b) = (DMatrix::zeros(m, m), DMatrix::zeros(m, m));
            for n in [0.002, 0.05, 0.3, 1.0, 3.0] {
                fast.modal_spectrum(n, &mut w1, &mut a);
                dense.modal_spectrum(n, &mut w2, &mut b);
                let scale = b.iter().map(|x: &Complex64| x.norm()).fold(0.0, f64::max);
                let diff = (&a - &b).iter().map(|x| x.norm()).fold(0.0, f64::max);
                assert!(
                    diff <= 1e-12 * scale,
                    "{name}, {u} m/s, {n} Hz: {diff} vs {scale}"
                );
            }
        }
    }
}

/// RMS of ξ, η, θ at the first output node at `u` (no static twist, p-k in-wind modes).
fn rms_xi_eta_theta(c: &Case, u: f64) -> Vec<f64> {
    // output_rms gives displacement, velocity, acceleration per DOF: every third value.
    output_rms(c, u, &inwind(c, u), 1.0)
        .0
        .into_iter()
        .step_by(3)
        .take(3)
        .collect()
}

/// The 12-mode case with its derivative table cut at U/(nB) = `cut` (a copy in `dir`).
fn twelve_modes_with_cut_table(dir: &Path, cut: f64) -> Case {
    let src = Path::new("data/suspension-12-modes");
    for f in ["mode_shapes.csv", "modes.csv"] {
        std::fs::copy(src.join(f), dir.join(f)).unwrap();
    }
    let table = std::fs::read_to_string(src.join("flutter_derivatives.csv")).unwrap();
    let kept: Vec<&str> = table
        .lines()
        .enumerate()
        .filter(|(i, l)| *i == 0 || l.split(',').next().unwrap().parse::<f64>().unwrap() <= cut)
        .map(|(_, l)| l)
        .collect();
    std::fs::write(dir.join("flutter_derivatives.csv"), kept.join("\n") + "\n").unwrap();
    let case = std::fs::read_to_string(src.join("uniform.toml")).unwrap();
    let p = dir.join("case.toml");
    std::fs::write(&p, case).unwrap();
    case::load(&p).unwrap()
}

#[test]
fn a_table_cut_at_17_extrapolates_to_the_full_table_and_the_same_response() {
    // The source states that its rows beyond the measured range (U/(nB) ≈ 17) follow the
    // quasi-steady rule; extrapolating the cut table must reproduce them.
    let dir = tempfile::tempdir().unwrap();
    let cut = twelve_modes_with_cut_table(dir.path(), 17.0);
    let full = case::load(Path::new("data/suspension-12-modes/uniform.toml")).unwrap();
    let (dc, df) = (
        &cut.model.members[0].aero.derivatives,
        &full.model.members[0].aero.derivatives,
    );
    let table = df.table().unwrap();
    let mut checked = 0;
    for &vr in table.table.x().iter().filter(|v| **v > 17.0) {
        let k = 2.0 * PI / vr;
        let (a, b) = (dc.at(k).to_array(), df.at(k).to_array());
        for c in 0..18 {
            let scale = b[c].abs().max(1e-12);
            assert!(
                (a[c] - b[c]).abs() <= 1e-9 * scale.max(1e-6),
                "column {c} at U/(nB) = {vr}: {} vs {}",
                a[c],
                b[c]
            );
        }
        checked += 1;
    }
    assert!(checked > 1000);
    // And the buffeting response at 45 m/s (modes 1-3 far outside the cut table) within 0.1 %.
    for u in [45.0, 60.0] {
        let r = |c: &Case| rms_xi_eta_theta(c, u);
        let (a, b) = (r(&cut), r(&full));
        for d in 0..3 {
            assert!(
                (a[d] / b[d] - 1.0).abs() < 1e-3,
                "{u} m/s, DOF {d}: {} vs {}",
                a[d],
                b[d]
            );
        }
    }
}

#[test]
fn holding_a_cut_table_freezes_the_lateral_damping() {
    // The reason for the default: held Scanlan-form values stop the aerodynamic damping of the
    // lateral mode (U/(nB) > 17 from about 27 m/s) from growing with U, as quasi-steady
    // theory says it must.
    let dir = tempfile::tempdir().unwrap();
    let mut held = twelve_modes_with_cut_table(dir.path(), 17.0);
    if let spanwind::aero::DerivativeSource::Table(t) = &mut held.model.members[0].aero.derivatives
    {
        t.extrapolate = spanwind::aero::Extrapolation::Hold;
    } else {
        panic!("expected a table");
    }
    let qs = case::load(Path::new("data/suspension-12-modes/uniform.toml")).unwrap();
    let z = |c: &Case, u: f64| inwind(c, u)[0].1 - 0.003;
    let (q45, q60) = (z(&qs, 45.0), z(&qs, 60.0));
    let (h45, h60) = (z(&held, 45.0), z(&held, 60.0));
    // Quasi-steady: the aerodynamic damping of the lateral mode grows with U. Held, it is
    // frozen: c = q̄BK/U·P1* = ½ρB²ω P1* does not depend on U once P1* is fixed.
    assert!(q60 > 1.1 * q45, "quasi-steady {q45} → {q60}");
    assert!((h60 / h45 - 1.0).abs() < 0.01, "held {h45} → {h60}");
    assert!(h60 < 0.9 * q60, "{h60} vs {q60}");
}

#[test]
fn bundled_tables_agree_with_their_static_coefficients() {
    use spanwind::aero::consistency::check_table;
    use spanwind::aero::{DerivativeTable, StaticCoefficients, Table1d};
    for p in [
        "data/suspension-12-modes/case.toml",
        "data/suspension-12-modes/uniform.toml",
    ] {
        let c = case::load(Path::new(p)).unwrap();
        assert!(c.model.members[0].aero.derivatives.table().is_some());
        let w = case::warnings(&c);
        assert!(w.is_empty(), "{p}: {w:?}");
    }
    // The box-girder section of data/box-girder-section (static coefficients of its SOURCE.md).
    let text = std::fs::read_to_string("data/box-girder-section/flutter_derivatives.csv").unwrap();
    let mut rows = text.lines();
    rows.next();
    let mut x = Vec::new();
    let mut cols = vec![Vec::new(); 18];
    for l in rows {
        let v: Vec<f64> = l.split(',').map(|s| s.parse().unwrap()).collect();
        x.push(v[0]);
        for c in 0..18 {
            cols[c].push(v[c + 1]);
        }
    }
    let t = DerivativeTable::new(Table1d::new(x, cols).unwrap());
    let s = StaticCoefficients {
        cd: 0.077,
        dcd: 0.27,
        cl: 0.067,
        dcl: 4.37,
        cm: 0.028,
        dcm: 1.17,
    };
    assert!(check_table(&t, &s).is_empty(), "{:?}", check_table(&t, &s));
    // The superseded sign convention (η up) is caught, naming the derivatives.
    let mut flipped = t.clone();
    let names = spanwind::aero::consistency::NAMES;
    let mut x = flipped.table.x().to_vec();
    let mut cols: Vec<Vec<f64>> = (0..18)
        .map(|c| x.iter().map(|&vr| flipped.table.at(c, vr)).collect())
        .collect();
    for c in [8usize, 12] {
        // H3*, A1*
        cols[c].iter_mut().for_each(|v| *v = -*v);
    }
    x.shrink_to_fit();
    flipped.table = Table1d::new(x, cols).unwrap();
    let found: Vec<&str> = check_table(&flipped, &s)
        .iter()
        .map(|w| names[w.column])
        .collect();
    assert_eq!(found, ["H3", "A1"]);
}

#[test]
fn twelve_mode_uniform_benchmark_flutter_matches_the_independent_reference() {
    // The issue's independent implementation with the corrected data: uniform wind, no static
    // twist: 69.85 m/s, 0.2175 Hz, mode 9. The case's top speed is 60 m/s: both methods must
    // search beyond it (to 1.3 × 60 = 78 m/s).
    let c = case::load(Path::new("data/suspension-12-modes/uniform.toml")).unwrap();
    let (_, fl) = flutter(&c, &SweepOptions::default(), |_, _, _| ());
    for o in [
        fl.method.spectral_peak.unwrap(),
        fl.method.pk_eigen.unwrap(),
    ] {
        assert!((o.speed_m_s - 69.85).abs() < 0.05, "{o:?}");
        assert!((o.frequency_hz - 0.2175).abs() < 0.0005, "{o:?}");
        assert_eq!(o.mode, 9);
    }
    assert_eq!(fl.searched_to_m_s, Some(78.0));
}

#[test]
fn pk_branches_never_share_a_root_and_the_torsional_branch_flutters() {
    // Flat plate, B = 31 m, 0.100 / 0.278 Hz: the heave branch becomes non-oscillatory near
    // 75 m/s; it must not take over the torsional root (the onset is mode 2, as the
    // spectral-peak method says).
    let speeds: Vec<f64> = (1..=20).map(|i| 5.0 * i as f64).collect();
    let c = plate_31(&speeds);
    let (pk, fl) = flutter(&c, &SweepOptions::default(), |_, _, _| ());
    assert_eq!(fl.method.pk_eigen.unwrap().mode, 2);
    assert_eq!(fl.method.spectral_peak.unwrap().mode, 2);
    for (s, f) in pk.frequency_hz.iter().enumerate() {
        let (a, b) = (f[0], f[1]);
        if a.is_finite() && b.is_finite() {
            let (za, zb) = (pk.damping[s][0], pk.damping[s][1]);
            assert!(
                (a - b).abs() > 1e-6 * b || (za - zb).abs() > 1e-6,
                "branches share a root at {} m/s",
                pk.speeds_m_s[s]
            );
        }
    }
}

#[test]
fn static_twist_switch_linearises_about_zero_angle() {
    use spanwind::freq::sweep::run;
    let mut c = case::load(Path::new("data/suspension-12-modes/uniform.toml")).unwrap();
    c.analysis.wind_speeds_m_s = vec![45.0];
    let opt = SweepOptions {
        spectral_peak: false,
        ..Default::default()
    };
    let off = run(&c, &opt, |_, _, _| ());
    // Independent path: the buffeting with an explicit zero twist.
    let direct = rms_eta(&c, 45.0, 1.0, CoherencePath::Fast);
    let got = off.speeds[0].nodes[0].eta.rms[0];
    // (the two in-wind mode sets differ in their p-k step: the grids differ by round-off)
    assert!((got / direct - 1.0).abs() < 1e-6, "{got} vs {direct}");
    // The static response is still reported, and with the twist fed back the response moves.
    assert!(off.speeds[0].static_response[0].theta.abs() > 0.0);
    c.analysis.static_twist = true;
    let on = run(&c, &opt, |_, _, _| ());
    let got_on = on.speeds[0].nodes[0].eta.rms[0];
    assert!((got_on / got - 1.0).abs() > 1e-4, "{got_on} vs {got}");
}

#[test]
fn the_automatic_lower_frequency_limit_keeps_the_low_band() {
    // 12-mode model, ESDU site, 15 m/s: the automatic limit leaves at most 0.1 % of the u and w
    // variance below it (an independent integration of the spectra, linear grid), and the
    // response matches a grid from 1e-6 Hz; 0.001 Hz loses a visible share of the lateral and
    // torsional response.
    let mut c = case::load(Path::new("data/suspension-12-modes/case.toml")).unwrap();
    c.analysis.wind_speeds_m_s = vec![15.0];
    let fmin = c.analysis.frequency_min_hz;
    assert!(fmin > 1e-6 && fmin < 1e-3, "{fmin}");
    let p = c.site.point(c.site.reference_height_m, 15.0);
    let n = 200_000;
    let (mut su, mut sw) = (0.0, 0.0);
    for k in 0..n {
        let f = (k as f64 + 0.5) * fmin / n as f64;
        su += p.s_uu(f) * fmin / n as f64;
        sw += p.s_ww(f) * fmin / n as f64;
    }
    let (su, sw) = (su / p.sigma_u.powi(2), sw / p.sigma_w.powi(2));
    assert!(su <= 1.05e-3 && sw <= 1.05e-3, "{su} {sw}");
    assert!(su.max(sw) > 0.5e-3, "not needlessly low: {su} {sw}");
    let rms = |c: &Case| rms_xi_eta_theta(c, 15.0);
    let auto = rms(&c);
    let mut wide = c.clone();
    wide.analysis.frequency_min_hz = 1e-6;
    let wide = rms(&wide);
    let mut cut = c.clone();
    cut.analysis.frequency_min_hz = 1e-3;
    let cut = rms(&cut);
    for d in 0..3 {
        assert!(
            (auto[d] / wide[d] - 1.0).abs() < 1e-3,
            "DOF {d}: {} vs {}",
            auto[d],
            wide[d]
        );
    }
    assert!(
        cut[0] < 0.998 * auto[0] && cut[2] < 0.998 * auto[2],
        "{cut:?} vs {auto:?}"
    );
    // And the explicit 0.001 Hz is warned about, with its share.
    let mut text = std::fs::read_to_string("data/suspension-12-modes/case.toml").unwrap();
    text = text.replace(
        "frequency_max_hz = 1.0",
        "frequency_min_hz = 0.001\nfrequency_max_hz = 1.0",
    );
    let warned = case::load_str(&text, Path::new("data/suspension-12-modes/case.toml")).unwrap();
    let w = case::warnings(&warned);
    assert!(
        w.iter()
            .any(|w| w.contains("analysis.frequency_min_hz") && w.contains('%')),
        "{w:?}"
    );
}

#[test]
fn app_a_lumping_is_mesh_converged_and_nodal_lumping_is_not() {
    // A 600 m deck, a torsion and a vertical mode (one half-wave), w-coherence length about
    // U/(c n) ≈ 20/(8 × 0.4) ≈ 6 m against elements of 60 m (11 nodes) and 7.5 m (81 nodes).
    let modes = [(0.4, 2, 1), (0.25, 1, 1)];
    let d1 = tempfile::tempdir().unwrap();
    let d2 = tempfile::tempdir().unwrap();
    let coarse = deck_case(d1.path(), 11, 600.0, &modes, "", 1.0);
    let fine = deck_case(d2.path(), 81, 600.0, &modes, "", 1.0);
    let mut nodal = coarse.clone();
    nodal.analysis.load_lumping = spanwind::structure::lumping::LoadLumping::Nodal;
    let mut nodal_fine = fine.clone();
    nodal_fine.analysis.load_lumping = spanwind::structure::lumping::LoadLumping::Nodal;
    let u = 20.0;
    let (a, f, n, nf) = (
        rms_xi_eta_theta(&coarse, u),
        rms_xi_eta_theta(&fine, u),
        rms_xi_eta_theta(&nodal, u),
        rms_xi_eta_theta(&nodal_fine, u),
    );
    for d in [1, 2] {
        // App. A on the coarse mesh reproduces the fine mesh.
        assert!(
            (a[d] / f[d] - 1.0).abs() < 0.01,
            "DOF {d}: {} vs {}",
            a[d],
            f[d]
        );
        // Nodal lumping over-correlates the long elements: high on the coarse mesh, and it
        // converges to the same answer as the mesh is refined.
        assert!(n[d] > 1.05 * f[d], "DOF {d}: nodal {} vs {}", n[d], f[d]);
        assert!(
            (nf[d] / f[d] - 1.0).abs() < (n[d] / f[d] - 1.0).abs() / 3.0,
            "DOF {d}"
        );
    }
    // The switch in a case file.
    let text = std::fs::read_to_string(d1.path().join("case.toml"))
        .unwrap()
        .replace("[analysis]", "[analysis]\nload_lumping = \"nodal\"");
    let c = load_str(&text, &d1.path().join("case.toml")).unwrap();
    assert_eq!(
        c.analysis.load_lumping,
        spanwind::structure::lumping::LoadLumping::Nodal
    );
    let bad = text.replace("\"nodal\"", "\"lumped\"");
    let e = load_str(&bad, &d1.path().join("case.toml")).unwrap_err();
    assert!(e.to_string().contains("analysis.load_lumping"), "{e}");
}

#[test]
fn box_girder_section_flutter_matches_the_independent_reference() {
    // The corrected box-girder derivatives on the 3-DOF section of their source (B = 31 m,
    // 0.052 / 0.100 / 0.278 Hz, ζ = 0.3 %): 72.21 m/s by an independent implementation.
    let c = case::load(Path::new("data/box-girder-section/section_case.toml")).unwrap();
    assert!(case::warnings(&c).is_empty(), "{:?}", case::warnings(&c));
    let (_, fl) = flutter(&c, &SweepOptions::default(), |_, _, _| ());
    for o in [
        fl.method.spectral_peak.unwrap(),
        fl.method.pk_eigen.unwrap(),
    ] {
        assert!((o.speed_m_s - 72.21).abs() < 0.05, "{o:?}");
        assert_eq!(o.mode, 3, "the torsional branch");
    }
}

#[test]
fn an_unknown_extrapolation_rule_is_named() {
    let p = Path::new("data/suspension-12-modes/uniform.toml");
    let text = std::fs::read_to_string(p)
        .unwrap()
        .replace("extrapolate = \"quasi_steady\"", "extrapolate = \"linear\"");
    let e = load_str(&text, p).unwrap_err().to_string();
    assert!(
        e.contains(
            "members[0].flutter.extrapolate: 'linear'; expected \"quasi_steady\" or \"hold\""
        ),
        "{e}"
    );
}

/// The flat plate of B = 31 m whose heave branch ends near 75 m/s.
fn plate_31(speeds: &[f64]) -> Case {
    let text = std::fs::read_to_string("data/flat-plate/case.toml")
        .unwrap()
        .replace(
            "frequencies_hz = [0.15, 0.30]",
            "frequencies_hz = [0.100, 0.278]",
        )
        .replace("width_m = 30.0", "width_m = 31.0")
        .replace("mass_kg_m = 20000.0", "mass_kg_m = 22740.0")
        .replace("inertia_kg_m2_m = 2.5e6", "inertia_kg_m2_m = 2.47e6")
        .replace("damping_ratio = 0.0", "damping_ratio = 0.003");
    let mut c = load_str(&text, Path::new("data/flat-plate/case.toml")).unwrap();
    c.analysis.wind_speeds_m_s = speeds.to_vec();
    c
}

#[test]
fn newton_continuation_finds_the_roots_of_full_eigenvalue_solves() {
    // The fast p-k path (Newton on each branch's eigenpair, adaptive steps up to 2 m/s) against
    // full 2M × 2M eigenvalue solves at every 0.25 m/s: the same fixed points at every
    // requested speed (1e-7), the same onset (1e-6), on the 12-mode model with its ESDU
    // profile, its uniform benchmark, the 3-DOF box girder and a plate whose heave branch ends.
    let speeds: Vec<f64> = (1..=19).map(|i| 5.0 * i as f64).collect();
    let cases = [
        case::load(Path::new("data/suspension-12-modes/case.toml")).unwrap(),
        case::load(Path::new("data/suspension-12-modes/uniform.toml")).unwrap(),
        case::load(Path::new("data/box-girder-section/section_case.toml")).unwrap(),
        case::load(Path::new("data/karkinen-bridge/case.toml")).unwrap(),
        plate_31(&speeds),
    ];
    for c in &cases {
        let sp = if c.analysis.wind_speeds_m_s.len() > 2 {
            let top = 1.3 * c.analysis.wind_speeds_m_s.last().unwrap();
            (1..=16).map(|i| top * i as f64 / 16.0).collect()
        } else {
            speeds.clone()
        };
        let (fast, fo) = pk_sweep(&c.model, &c.site, &sp, 2.0, |_| ());
        let (full, so) = pk_sweep_full(&c.model, &c.site, &sp, 0.25);
        let (fo, so) = (fo.expect("fast onset"), so.expect("full onset"));
        assert_eq!(fo.mode, so.mode, "{}", c.title);
        assert!(
            (fo.speed_m_s / so.speed_m_s - 1.0).abs() < 1e-6,
            "{}: {fo:?} vs {so:?}",
            c.title
        );
        assert!((fo.frequency_hz / so.frequency_hz - 1.0).abs() < 1e-6);
        for s in 0..sp.len() {
            for i in 0..c.model.modes.len() {
                let (a, b) = (fast.frequency_hz[s][i], full.frequency_hz[s][i]);
                let (za, zb) = (fast.damping[s][i], full.damping[s][i]);
                if !a.is_finite() && !b.is_finite() {
                    continue;
                }
                // The plate's heave root turns non-oscillatory near 75 m/s and its branch
                // lands on another root before it ends, where the steps put it.
                if c.model.modes.len() == 2 && i == 0 && sp[s] > 74.0 {
                    continue;
                }
                if !(a.is_finite() && b.is_finite()) {
                    // Where a branch ends depends on the steps: only near the end may the
                    // two differ.
                    let end = full.branch_ended_m_s[i]
                        .or(fast.branch_ended_m_s[i])
                        .unwrap();
                    assert!(
                        (sp[s] - end).abs() < 5.0,
                        "{}: mode {i} at {}: {a}/{za} vs {b}/{zb}, ended {:?} {:?}",
                        c.title,
                        sp[s],
                        fast.branch_ended_m_s[i],
                        full.branch_ended_m_s[i]
                    );
                    continue;
                }
                // 1e-7 of |λ|/2π = n/√(1 − ζ²) (a nearly critically damped root's frequency is
                // ill-conditioned).
                let scale = b / (1.0 - zb * zb).max(1e-12).sqrt();
                assert!(
                    (a - b).abs() < 1e-7 * scale && (za - zb).abs() < 1e-7,
                    "{}: mode {} at {} m/s: {a}/{za} vs {b}/{zb}",
                    c.title,
                    i + 1,
                    sp[s]
                );
            }
        }
    }
}

/// RMS of displacement, velocity, acceleration of every output DOF at `u` (m/s) on the case's
/// frequency grid.
fn output_rms(c: &Case, u: f64, iw: &[(f64, f64)], refine: f64) -> (Vec<f64>, usize) {
    let twist = vec![0.0; c.model.nodes.len()];
    let opt = SweepOptions {
        grid_refine: refine,
        ..Default::default()
    };
    let (g, b) = buffeting_at(c, u, &twist, iw, &opt);
    let rows = c
        .analysis
        .output_nodes
        .iter()
        .flat_map(|k| [3 * k, 3 * k + 1, 3 * k + 2]);
    let out = rows
        .flat_map(|r| {
            let phi: Vec<f64> = c.model.modes.shapes.row(r).iter().copied().collect();
            dof_stats(&phi, &b.cov, 600.0).rms
        })
        .collect();
    (out, g.n_hz.len())
}

/// The 21-node level deck of 300 m with a vertical, a lateral and a second vertical mode.
fn three_mode_deck(dir: &Path) -> Case {
    deck_case(
        dir,
        21,
        300.0,
        &[(0.2, 1, 1), (0.45, 2, 1), (0.5, 1, 2)],
        "",
        1.0,
    )
}

#[test]
fn adaptive_integration_matches_a_4x_refined_fixed_grid_to_a_tenth_of_a_percent() {
    use spanwind::case::FrequencyGrid;
    // Uniform wind on the cambered 12-mode deck, its ESDU case (log profile, ESDU coherence,
    // static twist), the Kärkinen bridge (pylons and cables), and the plain level deck.
    let dir = tempfile::tempdir().unwrap();
    let deck = three_mode_deck(dir.path());
    let cases = [
        (
            case::load(Path::new("data/suspension-12-modes/uniform.toml")).unwrap(),
            30.0,
        ),
        (
            case::load(Path::new("data/suspension-12-modes/case.toml")).unwrap(),
            40.0,
        ),
        (
            case::load(Path::new("data/karkinen-bridge/case.toml")).unwrap(),
            30.0,
        ),
        (deck, 25.0),
    ];
    for (c, u) in &cases {
        assert!(matches!(
            c.analysis.frequency_grid,
            FrequencyGrid::Adaptive { .. }
        ));
        let iw = inwind(c, *u);
        let (adaptive, n_adaptive) = output_rms(c, *u, &iw, 1.0);
        let mut fixed = c.clone();
        fixed.analysis.frequency_grid = FrequencyGrid::Fixed;
        let (reference, n_fixed) = output_rms(&fixed, *u, &iw, 4.0);
        assert!(
            n_adaptive * 5 < n_fixed,
            "{}: {n_adaptive} vs {n_fixed} frequencies",
            c.title
        );
        for (k, (a, r)) in adaptive.iter().zip(&reference).enumerate() {
            assert!(
                (a - r).abs() <= 1e-3 * r,
                "{} at {u} m/s, value {k}: adaptive {a} ({n_adaptive} frequencies) vs fixed ×4 {r}",
                c.title
            );
        }
        // Its own stated bound: variances to 1e-3, so RMS values to 0.05 %, against a tight
        // tolerance.
        let mut tight = c.clone();
        tight.analysis.frequency_grid = FrequencyGrid::Adaptive { tolerance: 1e-7 };
        let (t, _) = output_rms(&tight, *u, &iw, 1.0);
        for (a, r) in adaptive.iter().zip(&t) {
            assert!((a - r).abs() <= 5e-4 * r, "{}: {a} vs {r}", c.title);
        }
    }
}

#[path = "../benches/common/mod.rs"]
mod common;

/// S_Q of `fast` against the plain dense product of `dense` at frequencies from 0.0005 to
/// 1 Hz: every entry within 1e-8 of the largest, every diagonal entry within 1e-8 of itself.
fn assert_same_load_spectra(what: &str, fast: &LoadState, dense: &LoadState, m: usize) {
    assert_load_spectra_within(what, fast, dense, m, 1e-8);
}

/// [`assert_same_load_spectra`] to the relative tolerance `tol`.
fn assert_load_spectra_within(what: &str, fast: &LoadState, dense: &LoadState, m: usize, tol: f64) {
    let (mut wf, mut wd) = (fast.workspace(), dense.workspace());
    let (mut worst_top, mut worst_diag) = (0.0f64, 0.0f64);
    for n_hz in [0.0005, 0.003, 0.02, 0.08, 0.25, 0.6, 1.0] {
        let (mut a, mut b) = (DMatrix::zeros(m, m), DMatrix::zeros(m, m));
        fast.modal_spectrum(n_hz, &mut wf, &mut a);
        dense.modal_spectrum(n_hz, &mut wd, &mut b);
        let top = b.iter().map(|x: &Complex64| x.norm()).fold(0.0, f64::max);
        assert!(top > 0.0, "{what} at {n_hz} Hz: no load");
        for i in 0..m {
            for j in 0..m {
                let d = (a[(i, j)] - b[(i, j)]).norm();
                worst_top = worst_top.max(d / top);
                assert!(
                    d <= tol * top,
                    "{what} at {n_hz} Hz ({i}, {j}): {d:e} of {top:e}"
                );
            }
            let (x, y) = (a[(i, i)].re, b[(i, i)].re);
            worst_diag = worst_diag.max((x - y).abs() / y.abs());
            assert!(
                (x - y).abs() <= tol * y.abs(),
                "{what} at {n_hz} Hz: S_Q,{i}{i} {x} vs {y}"
            );
        }
    }
    eprintln!("{what}: {worst_top:.1e} of the largest entry, {worst_diag:.1e} of a diagonal");
}

#[test]
fn hierarchical_coherence_matches_dense_on_refined_cambered_decks() {
    // The 12-mode deck (cambered: 2-D separations) as given (71 nodes: the dense pairs with
    // the batch exponential coherences) and refined 4× and 8× (281 and 561 nodes:
    // hierarchical), with exponential coherence (uniform.toml) and with ESDU 86010 on a log
    // profile (case.toml: the pair constants at each pair's mean height from the verified
    // interpolant of the profile) under both lumpings: S_Q equals the plain dense product to
    // 1e-8. ESDU also refined 16× (1121 nodes), and to 1e-10: its far blocks across the
    // switch to c = 1 (Eq. 45) go to their partition, where a cross approximation across
    // that kink used to stop early on a wrong approximation (4.9e-10 of a diagonal entry at
    // 561 nodes, 1.3e-9 at 1121).
    use spanwind::structure::lumping::LoadLumping;
    for (name, r, lumping, hier, tol) in [
        ("uniform.toml", 1, LoadLumping::AppA, false, 1e-8),
        ("uniform.toml", 4, LoadLumping::AppA, true, 1e-8),
        ("uniform.toml", 8, LoadLumping::AppA, true, 1e-8),
        ("uniform.toml", 8, LoadLumping::Nodal, true, 1e-8),
        ("case.toml", 1, LoadLumping::AppA, false, 1e-10),
        ("case.toml", 4, LoadLumping::AppA, true, 1e-10),
        ("case.toml", 8, LoadLumping::AppA, true, 1e-10),
        ("case.toml", 8, LoadLumping::Nodal, true, 1e-10),
        ("case.toml", 16, LoadLumping::AppA, true, 1e-10),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let c = common::refined_12_mode(dir.path(), name, r);
        let zero = vec![0.0; c.model.nodes.len()];
        let build = |path| LoadState::with_lumping(&c.model, &c.site, 40.0, &zero, path, lumping);
        let (fast, dense) = (build(CoherencePath::Fast), build(CoherencePath::Dense));
        assert_eq!(fast.hierarchical(), hier, "{name} ×{r}");
        assert!(!dense.hierarchical());
        let what = format!("{name} ×{r} {lumping:?}");
        assert_load_spectra_within(&what, &fast, &dense, c.model.modes.len(), tol);
    }
}

#[test]
fn hierarchical_coherence_matches_dense_on_pylons_stays_and_a_non_uniform_deck() {
    // The Kärkinen bridge (deck, pylons and stays: several members, 3-D separations and
    // interference lengths that change along the members) with exponential coherence in all
    // three directions, every pair through the hierarchical representation (neighbouring
    // clusters of different members meet at the pylon-deck and stay anchorages, where the
    // kernel has its kink), the same with ESDU 86010, and the 12-mode deck with its nodes
    // moved off the uniform spacing.
    use spanwind::wind::CoherenceModel;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut k = case::load(&root.join("data/karkinen-bridge/case.toml")).unwrap();
    k.site.coherence = CoherenceModel::Exponential {
        cu: [3.0, 10.0, 10.0],
        cw: [3.0, 6.5, 3.0],
    };
    let zero = vec![0.0; k.model.nodes.len()];
    let hier = LoadState::new(&k.model, &k.site, 30.0, &zero, CoherencePath::Hierarchical);
    let dense = LoadState::new(&k.model, &k.site, 30.0, &zero, CoherencePath::Dense);
    assert!(hier.hierarchical() && hier.len() > 100);
    assert_same_load_spectra("Kärkinen, exponential", &hier, &dense, k.model.modes.len());
    // ESDU 86010 across members (lifted 50 m: the pylons' feet below ESDU 85020's lowest
    // height would put a kink into the profile, which leaves the case to the dense pairs).
    let mut e = case::load(&root.join("data/karkinen-bridge/case.toml")).unwrap();
    e.model.nodes.iter_mut().for_each(|n| n.position[2] += 50.0);
    let hier = LoadState::new(&e.model, &e.site, 30.0, &zero, CoherencePath::Hierarchical);
    let dense = LoadState::new(&e.model, &e.site, 30.0, &zero, CoherencePath::Dense);
    assert!(hier.hierarchical());
    assert_load_spectra_within("Kärkinen, ESDU", &hier, &dense, e.model.modes.len(), 1e-10);

    let dir = tempfile::tempdir().unwrap();
    let mut c = common::refined_12_mode(dir.path(), "uniform.toml", 4);
    let n = c.model.nodes.len();
    for (i, node) in c.model.nodes.iter_mut().enumerate() {
        if i > 0 && i + 1 < n {
            // Up to ±30 % of the spacing, deterministic.
            node.position[0] += 0.3 * 5.8 * ((i * 7919 % 13) as f64 / 6.0 - 1.0);
        }
    }
    let pts: Vec<[f64; 3]> = c.model.members[0]
        .nodes
        .iter()
        .map(|k| c.model.nodes[*k].position)
        .collect();
    c.model.members[0].interference_m =
        spanwind::structure::geometry::line_interference(&pts, &c.model.frame);
    let zero = vec![0.0; n];
    let hier = LoadState::new(&c.model, &c.site, 40.0, &zero, CoherencePath::Fast);
    let dense = LoadState::new(&c.model, &c.site, 40.0, &zero, CoherencePath::Dense);
    assert!(hier.hierarchical());
    assert_same_load_spectra(
        "non-uniform 281-node deck",
        &hier,
        &dense,
        c.model.modes.len(),
    );
}

#[test]
fn the_12_mode_deck_refined_4x_confirms_app_a_on_the_bundled_mesh() {
    // The uniform-wind benchmark (exponential coherence, cambered deck) on its 71 nodes and
    // refined to 281: with app. A lumping the midspan RMS (ξ, η, θ) of the 71-node mesh is
    // within 1 % of the refined one, and both lumpings agree on the refined mesh (1.5 %);
    // plain nodal lumping on 71 nodes overestimates the torsion by more than 5 %.
    use spanwind::structure::lumping::LoadLumping;
    let mut rms = Vec::new();
    for r in [1, 4] {
        let dir = tempfile::tempdir().unwrap();
        let mut c = common::refined_12_mode(dir.path(), "uniform.toml", r);
        let iw = inwind(&c, 30.0);
        for lumping in [LoadLumping::AppA, LoadLumping::Nodal] {
            c.analysis.load_lumping = lumping;
            let (v, _) = output_rms(&c, 30.0, &iw, 1.0);
            rms.push(v.into_iter().step_by(3).collect::<Vec<f64>>());
        }
    }
    let (app_a_71, nodal_71, app_a_281, nodal_281) = (&rms[0], &rms[1], &rms[2], &rms[3]);
    for d in 0..3 {
        assert!(
            (app_a_71[d] / app_a_281[d] - 1.0).abs() < 0.01,
            "dof {d}: {app_a_71:?} vs {app_a_281:?}"
        );
        assert!(
            (nodal_281[d] / app_a_281[d] - 1.0).abs() < 0.015,
            "dof {d}: {nodal_281:?} vs {app_a_281:?}"
        );
    }
    assert!(
        nodal_71[2] / app_a_281[2] - 1.0 > 0.05,
        "{nodal_71:?} vs {app_a_281:?}"
    );
}

#[test]
fn the_frequency_grid_fields_are_checked_with_their_location() {
    let p = Path::new("data/suspension-12-modes/uniform.toml");
    let base = std::fs::read_to_string(p).unwrap();
    let bad_grid = base.replace(
        "static_twist = false",
        "static_twist = false\nfrequency_grid = \"smart\"",
    );
    let e = load_str(&bad_grid, p).unwrap_err().to_string();
    assert!(
        e.contains(
            "analysis.frequency_grid: 'smart'; expected \"adaptive\" (the default) or \"fixed\""
        ),
        "{e}"
    );
    for bad in ["0.5", "0.0", "-1e-3", "nan"] {
        let text = base.replace(
            "static_twist = false",
            &format!("static_twist = false\nvariance_tolerance = {bad}"),
        );
        let e = load_str(&text, p).unwrap_err().to_string();
        assert!(
            e.contains("analysis.variance_tolerance")
                && e.contains("expected 1e-8 to 0.1 relative"),
            "{bad}: {e}"
        );
    }
    let ok = base.replace(
        "static_twist = false",
        "static_twist = false\nvariance_tolerance = 1e-5",
    );
    let c = load_str(&ok, p).unwrap();
    assert_eq!(
        c.analysis.frequency_grid,
        case::FrequencyGrid::Adaptive { tolerance: 1e-5 }
    );
}

/// App. A at member ends: the typical section (a rigid 1 m span on two nodes) and the same
/// span on 11 and 41 nodes give the same buffeting RMS with app. A lumping. Each node's loaded
/// length is its tributary interval (an end node's lies inside the member), so the lumped
/// loads of a rigid mode carry the distributed load's variance exactly on any mesh; with the
/// lengths centred on the nodes the 2-node section lost 7 % of the torsional RMS.
#[test]
fn app_a_lumping_is_mesh_independent_at_member_ends() {
    let dir = tempfile::tempdir().unwrap();
    let src = Path::new("data/typical-section");
    let text = std::fs::read_to_string(src.join("case.toml")).unwrap();
    let shapes = "0,1.0157258128,0.0786290639,0,0.0820564041,1.0";
    let mut rms = Vec::new();
    for n in [2usize, 11, 41] {
        let mut csv = String::from(
            "node,x,y,z,mode1_xi,mode1_eta,mode1_theta,mode2_xi,mode2_eta,mode2_theta\n",
        );
        for k in 0..n {
            let x = -0.5 + k as f64 / (n - 1) as f64;
            csv += &format!("{},{x},0,50,{shapes}\n", k + 1);
        }
        let sub = dir.path().join(format!("n{n}"));
        std::fs::create_dir_all(&sub).unwrap();
        std::fs::write(sub.join("section.csv"), csv).unwrap();
        let list: Vec<String> = (1..=n).map(|k| k.to_string()).collect();
        let t = text.replace("nodes = [1, 2]", &format!("nodes = [{}]", list.join(", ")));
        let p = sub.join("case.toml");
        std::fs::write(&p, &t).unwrap();
        let c = case::load(&p).unwrap();
        let mut v = Vec::new();
        for u in [6.0, 10.0] {
            let iw = inwind(&c, u);
            v.extend(output_rms(&c, u, &iw, 1.0).0);
        }
        rms.push(v);
    }
    for (n, r) in [(11, &rms[1]), (41, &rms[2])] {
        for (k, (a, b)) in rms[0].iter().zip(r.iter()).enumerate() {
            if *b > 0.0 {
                assert!(
                    (a / b - 1.0).abs() < 2e-3,
                    "line {k}: 2 nodes {a} vs {n} nodes {b}"
                );
            }
        }
    }
}

/// The spectral-peak search's grid for a case (the one `sweep::flutter` searches).
fn peak_grid(c: &Case) -> Vec<f64> {
    spanwind::freq::sweep::spectral_peak_grid(&c.analysis.wind_speeds_m_s)
}

#[test]
fn the_fast_spectral_peak_search_finds_what_the_plain_search_finds() {
    use spanwind::freq::flutter::{spectral_peak_onset_with, PeakSearch};
    // The plain search scans ±15 % for every peak and takes the probe load spectrum at every
    // speed; the fast one starts each peak from the speed before and refreshes the probe
    // every tenth speed (taken at the middle speed of each block). A peak's half-power width
    // does not depend on the scale of S_Q and, near the onset, not on S_Q at all: the onsets
    // must agree to the golden search's tolerance, and every width to a fraction of a
    // percent.
    let plain = PeakSearch {
        probe_stride: 1,
        warm_start: false,
        ..PeakSearch::default()
    };
    let warm_only = PeakSearch {
        probe_stride: 1,
        warm_start: true,
        ..PeakSearch::default()
    };
    let mut cases = vec![
        case::load(Path::new("data/suspension-12-modes/uniform.toml")).unwrap(),
        case::load(Path::new("data/karkinen-bridge/case.toml")).unwrap(),
        plate_31(&(1..=20).map(|i| 5.0 * i as f64).collect::<Vec<_>>()),
    ];
    cases[1].analysis.wind_speeds_m_s = vec![10.0, 40.0, 70.0];
    for c in &cases {
        let grid = peak_grid(c);
        let (m, s) = (&c.model, &c.site);
        let (t0, o0) = spectral_peak_onset_with(m, s, &grid, plain, |_| ());
        let (t1, o1) = spectral_peak_onset_with(m, s, &grid, warm_only, |_| ());
        let (t4, o4) = spectral_peak_onset_with(m, s, &grid, PeakSearch::default(), |_| ());
        let o0 = o0.expect("the plain search finds an onset");
        for (o, what) in [(o1, "warm"), (o4, "warm, probe every 10th speed")] {
            let o = o.unwrap_or_else(|| panic!("{}: {what} finds no onset", c.title));
            assert_eq!(o.mode, o0.mode, "{}: {what}", c.title);
            assert!(
                (o.speed_m_s / o0.speed_m_s - 1.0).abs() < 1e-5,
                "{}: {what} {} vs {}",
                c.title,
                o.speed_m_s,
                o0.speed_m_s
            );
            assert!((o.frequency_hz / o0.frequency_hz - 1.0).abs() < 1e-5);
        }
        let mut worst = [0.0f64; 2];
        for (si, row) in t0.iter().enumerate() {
            for (j, p0) in row.iter().enumerate() {
                let Some(p0) = p0 else { continue };
                for (w, t) in worst.iter_mut().zip([&t1, &t4]) {
                    let p = t[si][j].unwrap_or_else(|| panic!("{}: peak lost", c.title));
                    // (the same peak: a scan may pick another mode's higher peak in ±15 %)
                    if (p.frequency_hz / p0.frequency_hz - 1.0).abs() < 1e-3 {
                        *w = w.max((p.width_hz / p0.width_hz - 1.0).abs());
                    }
                }
            }
        }
        eprintln!(
            "{}: widths differ by {:.2e} (warm), {:.2e} (probe stride 10)",
            c.title, worst[0], worst[1]
        );
        assert!(worst[0] < 1e-8, "{}: warm widths {:e}", c.title, worst[0]);
        assert!(
            worst[1] < 1e-3,
            "{}: stride-10 widths {:e}",
            c.title,
            worst[1]
        );
    }
}

#[test]
fn the_interpolated_load_spectrum_matches_direct_evaluation() {
    use spanwind::freq::adaptive::{buffeting_adaptive, AdaptiveOptions};
    use spanwind::freq::load_interp::LoadInterpolant;
    // ESDU 86010 coherence with pylons and stays (Kärkinen, non-uniform mesh, log profile),
    // the cambered 12-mode deck with ESDU coherence and static twist, and the same deck in
    // uniform wind with 2-D exponential coherence refined 2× (141 nodes, interpolated shapes).
    let dir = tempfile::tempdir().unwrap();
    common::refined_12_mode(dir.path(), "uniform.toml", 2);
    let cases = [
        (
            case::load(Path::new("data/karkinen-bridge/case.toml")).unwrap(),
            [12.0, 45.0],
        ),
        (
            case::load(Path::new("data/suspension-12-modes/case.toml")).unwrap(),
            [20.0, 50.0],
        ),
        (
            case::load(&dir.path().join("uniform.toml")).unwrap(),
            [15.0, 60.0],
        ),
    ];
    let tol = 1e-4;
    for (c, speeds) in &cases {
        let m = c.model.modes.len();
        let (f_min, f_max) = (c.analysis.frequency_min_hz, c.analysis.frequency_max_hz);
        for &u in speeds {
            let twist = spanwind::freq::sweep::static_twist(c, u);
            let loads = LoadState::new(&c.model, &c.site, u, &twist, CoherencePath::Fast);
            let (interp, report) = LoadInterpolant::build(&loads, m, f_min, f_max, tol, 20_000);
            assert!(
                report.converged && report.error_estimate <= tol,
                "{report:?}"
            );
            // Pointwise, at frequencies that are not interpolation nodes: every entry within
            // 10 tol of √(S_ii S_jj) there (the estimate is the Chebyshev tail; the kinks of
            // the ESDU clamp make the true error a few times larger).
            let mut ws = loads.workspace();
            let (mut direct, mut interpolated) = (
                DMatrix::<Complex64>::zeros(m, m),
                DMatrix::<Complex64>::zeros(m, m),
            );
            for k in 0..301 {
                let n = f_min * (f_max / f_min).powf((k as f64 + 0.37) / 301.0);
                loads.modal_spectrum(n, &mut ws, &mut direct);
                interp.at(n, &mut interpolated);
                for i in 0..m {
                    for j in 0..m {
                        let s = (direct[(i, i)].re * direct[(j, j)].re).sqrt();
                        let e = (direct[(i, j)] - interpolated[(i, j)]).norm();
                        assert!(
                            e <= 10.0 * tol * s + 1e-300,
                            "{} at {u} m/s, {n} Hz, S_Q[{i},{j}]: {} vs {}",
                            c.title,
                            interpolated[(i, j)],
                            direct[(i, j)]
                        );
                    }
                }
            }
            // The response: every modal variance of displacement and acceleration within
            // 3e-4 (RMS values within 0.015 %) of the integration with S_Q at every node.
            let aero = Aeroelastic::new(&c.model, &c.site, u);
            let iw = inwind(c, u);
            let run = |load_tolerance: f64| {
                let o = AdaptiveOptions {
                    load_tolerance,
                    ..Default::default()
                };
                buffeting_adaptive(
                    &loads,
                    &aero,
                    &c.model.modes.shapes,
                    f_min,
                    f_max,
                    &iw,
                    &[],
                    &o,
                )
            };
            let (g0, b0, r0) = run(0.0);
            let (_, b1, r1) = run(tol);
            assert!(r0.load_evaluations >= g0.n_hz.len());
            assert!(
                r1.load_evaluations < g0.n_hz.len(),
                "{} at {u} m/s: {} load evaluations for {} nodes",
                c.title,
                r1.load_evaluations,
                g0.n_hz.len()
            );
            for gm in [0, 2] {
                for i in 0..m {
                    let (v0, v1) = (b0.cov[gm][(i, i)], b1.cov[gm][(i, i)]);
                    assert!(
                        (v1 - v0).abs() <= 3e-4 * v0,
                        "{} at {u} m/s, mode {i}, γ {gm}: {v1} vs {v0}",
                        c.title
                    );
                }
            }
        }
    }
}

#[test]
fn the_memory_estimate_follows_the_coherence_representation() {
    // The 561-node deck: with exponential coherence it takes the hierarchical representation,
    // which allocates no N × N matrices and no pair list, so `run`'s estimate drops them (and
    // keeps them with --dense); so with ESDU 86010 on its log profile (the pair constants
    // from the profile's interpolant). The dense estimate holds at least the pair list and one
    // set of three N × N matrices.
    use spanwind::freq::sweep::memory_estimate_bytes;
    for (name, hier) in [("uniform.toml", true), ("case.toml", true)] {
        let dir = tempfile::tempdir().unwrap();
        let c = common::refined_12_mode(dir.path(), name, 8);
        let n = c.model.nodes.len() as u64;
        let fast = memory_estimate_bytes(&c, 1.0, CoherencePath::Fast);
        let dense = memory_estimate_bytes(&c, 1.0, CoherencePath::Dense);
        let zero = vec![0.0; c.model.nodes.len()];
        let state = LoadState::new(&c.model, &c.site, 30.0, &zero, CoherencePath::Fast);
        assert_eq!(state.hierarchical(), hier, "{name}");
        let n2 = 3 * 8 * n * n + n * (n + 1) / 2 * 64;
        assert!(dense >= n2, "{name}: {dense} < {n2}");
        if hier {
            assert!(dense - fast >= n2, "{name}: {dense} vs {fast}");
        } else {
            assert_eq!(fast, dense, "{name}");
        }
    }
}

#[test]
fn the_hierarchical_work_grows_like_n_log_n_on_refined_decks() {
    // The 12-mode deck refined 4×, 8×, 16× and 32× (281 to 2241 nodes) with exponential
    // coherence and with ESDU 86010: the node pairs whose coherences a load spectrum evaluates
    // (counted, so the measure is deterministic), per node, at 16 log-spaced frequencies from
    // 0.003 to 1.5 Hz. N log N work adds about a constant per node per doubling of the mesh;
    // the dense product (N²) doubles the count per node, and adds twice as much each time.
    // - Exponential (nearly separable along the deck): each doubling adds under a quarter.
    // - ESDU at the lowest frequency (every block live, far blocks of rank 9-14): the
    //   additions per doubling stay within 1.5× of each other (N²: 2×).
    // - ESDU over all frequencies: each doubling multiplies the count by at most 1.5, by less
    //   at each doubling than at the one before (N log₂(N/24) gives 1.28, 1.22, 1.18 here; the
    //   excess is the approach to it: the live pairs at high frequency lie in a band of fixed
    //   width in metres, which takes several clusters before its blocks are of low rank, and
    //   the switch to c = 1 of Eq. 45, a kink along a separation resolved by leaf blocks,
    //   moves out of the near blocks into the far ones as the mesh is refined), and the share
    //   of all pairs falls under 20 % at 2241 nodes.
    for name in ["uniform.toml", "case.toml"] {
        let (mut all, mut low, mut share) = (Vec::new(), Vec::new(), 0.0);
        for r in [4usize, 8, 16, 32] {
            let dir = tempfile::tempdir().unwrap();
            let c = common::refined_12_mode(dir.path(), name, r);
            let zero = vec![0.0; c.model.nodes.len()];
            let s = LoadState::new(&c.model, &c.site, 30.0, &zero, CoherencePath::Fast);
            assert!(s.hierarchical(), "{name} ×{r}");
            let m = c.model.modes.len();
            let (mut ws, mut out) = (s.workspace(), DMatrix::zeros(m, m));
            let n = s.len() as f64;
            let freqs: Vec<f64> = (0..16)
                .map(|k| 0.003 * 500f64.powf(k as f64 / 15.0))
                .collect();
            for (k, &f) in freqs.iter().enumerate() {
                s.modal_spectrum(f, &mut ws, &mut out);
                if k == 0 {
                    low.push(ws.coherence_pairs_evaluated() as f64 / n);
                }
            }
            let p = ws.coherence_pairs_evaluated() as f64 / (n * freqs.len() as f64);
            eprintln!("{name}, {n} nodes: {p:.1} pairs per node and frequency");
            all.push(p);
            share = p / (0.5 * (n + 1.0));
        }
        let growth: Vec<f64> = all.windows(2).map(|w| w[1] / w[0]).collect();
        let added: Vec<f64> = low.windows(2).map(|w| w[1] - w[0]).collect();
        if name == "uniform.toml" {
            assert!(growth.iter().all(|g| *g < 1.25), "{name}: {growth:?}");
        } else {
            assert!(growth.iter().all(|g| *g <= 1.5), "{name}: {growth:?}");
            assert!(
                growth.windows(2).all(|w| w[1] <= w[0]),
                "{name}: {growth:?}"
            );
            assert!(
                added.windows(2).all(|w| w[1] <= 1.5 * w[0]),
                "{name} at 0.003 Hz: {low:?}"
            );
            assert!(share < 0.2, "{name}: {share} of all pairs at 2241 nodes");
        }
    }
}

#[test]
fn one_component_turbulence_with_esdu_coherence_superposes() {
    // Von Kármán turbulence with ESDU 86010 coherence on the 12-mode model, uniform wind and on
    // the log profile (Eq. 46 with h_B), u and w uncorrelated: the load spectra of u and of w
    // add, so S_Q with both components is the sum of S_Q with u alone (iw = 0) and with w
    // alone (iu = 0), to rounding, at every frequency; and every output variance is the sum
    // within the adaptive grid's 0.1 %. The given xL_w is 0.5 (σ_w/σ_u)³ xL_u, so the w
    // scales that one component takes (2 xL_w) are those that two take ((σ_w/σ_u)³ xL_u).
    // Before, one component sent (σ_w/σ_u)³ to 0 or ∞ and every output to NaN.
    use spanwind::wind::{CoherenceModel, TurbulenceModel, UwModel};
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for file in ["uniform.toml", "case.toml"] {
        let mut c = case::load(&root.join("data/suspension-12-modes").join(file)).unwrap();
        c.site.coherence = CoherenceModel::Esdu86010;
        c.site.uw = UwModel::None;
        let iw_modes = inwind(&c, 30.0);
        let with = |iu: f64, iw: f64| {
            let mut k = c.clone();
            k.site.turbulence = TurbulenceModel::VonKarman {
                iu,
                iw,
                xlu_m: 200.0,
                xlw_m: 0.5 * (0.05f64 / 0.1).powi(3) * 200.0,
            };
            k
        };
        let cases = [with(0.1, 0.05), with(0.1, 0.0), with(0.0, 0.05)];
        let m = c.model.modes.len();
        let twist = vec![0.0; c.model.nodes.len()];
        for n_hz in [0.002, 0.02, 0.1, 0.3, 1.0] {
            let s: Vec<DMatrix<Complex64>> = cases
                .iter()
                .map(|k| {
                    let st = LoadState::new(&k.model, &k.site, 30.0, &twist, CoherencePath::Fast);
                    let (mut ws, mut out) = (st.workspace(), DMatrix::zeros(m, m));
                    st.modal_spectrum(n_hz, &mut ws, &mut out);
                    out
                })
                .collect();
            let top = s[0].iter().map(|x| x.norm()).fold(0.0, f64::max);
            assert!(s
                .iter()
                .flatten()
                .all(|x| x.re.is_finite() && x.im.is_finite()));
            for (i, b) in s[0].iter().enumerate() {
                let d = (b - s[1][i] - s[2][i]).norm();
                assert!(
                    d <= 1e-12 * top,
                    "{file} {n_hz} Hz entry {i}: {d:e} of {top:e}"
                );
            }
            for i in 0..m {
                assert!(
                    s[1][(i, i)].re > 0.0 && s[2][(i, i)].re > 0.0,
                    "{file} {n_hz} Hz"
                );
            }
        }
        let rms: Vec<Vec<f64>> = cases
            .iter()
            .map(|k| output_rms(k, 30.0, &iw_modes, 1.0).0)
            .collect();
        for (k, ((b, u), w)) in rms[0].iter().zip(&rms[1]).zip(&rms[2]).enumerate() {
            assert!(
                u.is_finite() && w.is_finite() && *u > 0.0 && *w > 0.0,
                "{file} {k}"
            );
            assert!(
                (b * b - (u * u + w * w)).abs() <= 1e-3 * b * b,
                "{file} output {k}: {b}² against {u}² + {w}²"
            );
        }
    }
}
