//! Vortex-induced vibration and signature turbulence (thesis ch. 3) against closed forms,
//! limits and the thesis's stated relations.

use nalgebra::DMatrix;
use spanwind::aero::{AdmittanceSet, DerivativeSource, SectionAero, StaticCoefficients};
use spanwind::structure::{Member, MemberKind, Model, Modes, Node, WindFrame};
use spanwind::viv::band::{band_ratio, bandwidth, bandwidth_at_rest};
use spanwind::viv::bridge::{signature_modes, vortex_modes};
use spanwind::viv::combine::combine;
use spanwind::viv::section_model::SectionModel;
use spanwind::viv::{Branch, CurveShape, ReducedCurve, VivCorrelation, VivSection};
use spanwind::wind::{CoherenceModel, Profile, Site, TurbulenceModel, UwModel};
use std::f64::consts::PI;

fn constant(c: f64) -> ReducedCurve {
    ReducedCurve {
        shape: CurveShape::Polynomial(vec![c]),
        ranges: vec![],
    }
}

#[test]
fn zero_bandwidth_is_the_harmonic_resonance_and_c1_is_root_two_c_rms() {
    let m = SectionModel::karkinen();
    for (dof, u) in [(0, 6.5), (1, 11.5)] {
        let harm = m.harmonic(dof, u);
        assert!(harm > 0.0);
        assert!((m.band_limited(dof, u, 1e-10) / harm - 1.0).abs() < 1e-6);
        // First principles: a harmonic load of amplitude C1 q h^(1+dof) at resonance gives the
        // amplitude F/(k · 2ζ) with k = m ω² (J ω² for torsion); σ = amplitude/√2.
        let ur = m.reduced_velocity(dof, u);
        let c1 = 2f64.sqrt() * m.section.c_rms[dof].at(ur);
        let h = m.section.height_m;
        let q = 0.5 * m.air_density * u * u;
        let mass = if dof == 0 {
            m.mass_kg_m
        } else {
            m.inertia_kg_m2_m
        };
        let k = mass * (2.0 * PI * m.frequency_hz[dof]).powi(2);
        let amp = c1 * q * h.powi(1 + dof as i32) / (k * 2.0 * m.damping[dof]);
        let sigma = amp / 2f64.sqrt() / if dof == 0 { h } else { 1.0 };
        assert!((sigma / harm - 1.0).abs() < 1e-12, "{sigma} vs {harm}");
    }
}

fn flat_section(c: f64, iu: f64, delta0: f64) -> SectionModel {
    let mut m = SectionModel::karkinen();
    m.iu = iu;
    m.section.c_rms = [constant(c), constant(c)];
    m.section.delta0 = [delta0, delta0];
    m.section.branch = Branch::FromRest;
    m
}

#[test]
fn turbulence_and_at_rest_bandwidth_reduce_the_response_less_at_large_amplitude() {
    // Fig. 10: the response falls as I_u and δ0 rise, and falls less at large amplitude.
    let u = 6.0;
    let mut last = f64::INFINITY;
    for iu in [0.0, 0.05, 0.1, 0.15] {
        let s = flat_section(0.1, iu, 0.08).vortex(0, u).0.sigma;
        assert!(s < last, "I_u = {iu}");
        last = s;
    }
    let mut last = f64::INFINITY;
    for d0 in [0.02, 0.05, 0.1, 0.2] {
        let s = flat_section(0.1, 0.0, d0).vortex(0, u).0.sigma;
        assert!(s < last, "δ0 = {d0}");
        last = s;
    }
    // The reduction by I_u = 0.1 at a response amplitude well below and close to σ_Cr: the
    // amplitude law narrows every band towards δ_Min there, so turbulence matters less.
    let m = flat_section(0.1, 0.0, 0.08);
    let sec = &m.section;
    let law = |iu: f64, sig: f64| {
        let st = bandwidth_at_rest(sec.delta0[0], sec.k_u[0], iu);
        bandwidth(sig, sec.sigma_cr[0], st, 0.01, sec.gamma[0])
    };
    let ratio =
        |sig: f64| m.band_limited(0, u, law(0.1, sig)) / m.band_limited(0, u, law(0.0, sig));
    let (small, large) = (ratio(0.1 * sec.sigma_cr[0]), ratio(0.9 * sec.sigma_cr[0]));
    assert!(small < large && large <= 1.0, "{small} vs {large}");
}

#[test]
fn signature_and_vortex_relations_describe_the_same_measured_sigma() {
    // SPEC-NOTES §5: equating Eq. 92 and Eq. 68 gives S̃ J = C̃²/(π ζ).
    let c = 0.3;
    let mut m = flat_section(c, 0.0, 0.08);
    m.section.c_s = 0.0; // J = 1
    for dof in [0, 1] {
        let z = m.damping[dof];
        m.section.signature[dof] = constant(c * c / (PI * z));
        let u = 7.0;
        let (s92, s68) = (m.signature(dof, u), m.harmonic(dof, u));
        assert!((s92 / s68 - 1.0).abs() < 1e-12, "{s92} vs {s68}");
    }
}

/// A single-span bridge of length L with one vertical mode sin(πs/L) (mass-normalised), 101
/// deck nodes, uniform wind.
fn one_mode_bridge(section: VivSection, n_hz: f64, zeta: f64, mass: f64) -> (Model, Site) {
    let (len, nn) = (240.0, 101);
    let nodes: Vec<Node> = (0..nn)
        .map(|k| Node {
            id: k as i64 + 1,
            position: [len * k as f64 / (nn - 1) as f64, 0.0, 20.0],
        })
        .collect();
    let dx = len / (nn - 1) as f64;
    let l: Vec<f64> = (0..nn)
        .map(|k| if k == 0 || k == nn - 1 { 0.5 * dx } else { dx })
        .collect();
    let norm = (mass * len / 2.0).sqrt();
    let mut shapes = DMatrix::zeros(3 * nn, 1);
    for k in 0..nn {
        shapes[(3 * k + 1, 0)] = (PI * nodes[k].position[0] / len).sin() / norm;
    }
    let member = Member {
        name: "deck".into(),
        kind: MemberKind::Deck,
        nodes: (0..nn).collect(),
        interference_m: l,
        depth_m: section.height_m,
        mass_kg_m: Some(mass),
        inertia_kg_m2_m: None,
        aero: SectionAero {
            width_m: 12.8,
            coefficients: StaticCoefficients::default(),
            derivatives: DerivativeSource::None,
            admittance: AdmittanceSet::unity(),
        },
        viv: Some(section),
    };
    let site = Site {
        latitude_deg: 60.0,
        profile: Profile::Uniform,
        reference_height_m: 20.0,
        turbulence: TurbulenceModel::VonKarman {
            iu: 0.0,
            iw: 0.0,
            xlu_m: 100.0,
            xlw_m: 10.0,
        },
        coherence: CoherenceModel::Exponential {
            cu: [0.0, 10.0, 10.0],
            cw: [0.0, 8.0, 8.0],
        },
        uw: UwModel::None,
        air_density: 1.25,
        ustar_override: None,
    };
    let model = Model {
        nodes,
        members: vec![member],
        modes: Modes {
            frequencies_hz: vec![n_hz],
            damping: vec![zeta],
            shapes,
            modal_masses_as_read: vec![1.0],
        },
        frame: WindFrame {
            along_axis: 1,
            ground_z_m: 0.0,
        },
    };
    (model, site)
}

#[test]
fn bridge_vortex_response_of_a_sine_mode_with_full_correlation_has_the_closed_form() {
    // Full correlation, constant C̃, no amplitude effect (σ_Cr huge): σ_q² = I(δ)/(δ K̃²) (C̃ q h)²
    // (Σ|φ| l)², and Σ|φ| l → 2L/π /√(mL/2).
    let (h, c, n, zeta, mass) = (2.3, 0.2, 0.4646, 0.0064, 16875.0);
    let mut sec = VivSection::karkinen(h);
    sec.c_rms = [constant(c), ReducedCurve::zero()];
    sec.correlation = VivCorrelation::Full;
    sec.sigma_cr = [1e9, 1e9];
    sec.branch = Branch::FromRest;
    let (model, site) = one_mode_bridge(sec.clone(), n, zeta, mass);
    let u = 8.0;
    let r = &vortex_modes(&model, &site, u, 600.0)[0];
    assert!(r.converged);
    let q = 0.5 * 1.25 * u * u;
    let k = (2.0 * PI * n).powi(2);
    let phi_int = 2.0 * 240.0 / PI / (mass * 240.0 / 2.0).sqrt();
    let want = (band_ratio(0.08, zeta)).sqrt() / k * c * q * h * phi_int;
    // The trapezoid sum of a sine over 100 intervals is within 1e-4 of the integral.
    assert!(
        (r.sigma_q / want - 1.0).abs() < 2e-4,
        "{} vs {want}",
        r.sigma_q
    );
}

#[test]
fn signature_response_of_a_sine_mode_follows_eq_97_with_full_coherence() {
    // c_s = 0: J = 1 and Eq. 95-96 reduce to σ_q² = π n S_Q/(4ζK̃²), S_Q = S̃ (q h)²/n (Σ φ l)².
    let (h, n, zeta, mass, st) = (2.3, 0.4646, 0.0064, 16875.0, 0.004);
    let mut sec = VivSection::karkinen(h);
    sec.signature = [constant(st), ReducedCurve::zero()];
    sec.c_s = 0.0;
    let (model, site) = one_mode_bridge(sec, n, zeta, mass);
    let u = 15.0;
    let r = signature_modes(&model, &site, u, 600.0)[0];
    let q = 0.5 * 1.25 * u * u;
    let phi_int = 2.0 * 240.0 / PI / (mass * 240.0 / 2.0).sqrt();
    let sq = st * (q * h).powi(2) / n * phi_int * phi_int;
    let want = (PI * n * sq / (4.0 * zeta * (2.0 * PI * n).powi(4))).sqrt();
    assert!(
        (r.sigma_q / want - 1.0).abs() < 2e-4,
        "{} vs {want}",
        r.sigma_q
    );
    // Eq. 97 for the mid-span (φ̂ = 1): σ²/h² = 1/(256π³ζ)(ρh²/m)²(U/hn)⁴ S̃ J, where for full
    // coherence J is the joint acceptance (∫φ̂)²/(∫φ̂²)² = (2L/π)²/(L/2)² = 16/π² of the sine
    // (1 for the uniform shape of a section model, as Eq. 92 has it).
    let ur = u / (h * n);
    let eq97 = ((1.25 * h * h / mass).powi(2) * ur.powi(4) * st * 16.0
        / (PI * PI)
        / (256.0 * PI.powi(3) * zeta))
        .sqrt()
        * h;
    let mid = r.sigma_q / (mass * 240.0 / 2.0).sqrt();
    assert!((mid / eq97 - 1.0).abs() < 2e-4, "{mid} vs {eq97}");
}

#[test]
fn combined_response_adds_variances_and_weights_peak_factors() {
    let (s, g) = combine(&[(3.0, 3.5), (4.0, 1.5)]);
    assert!((s - 5.0).abs() < 1e-12);
    assert!((g - ((9.0 * 12.25 + 16.0 * 2.25) / 25.0f64).sqrt()).abs() < 1e-12);
}

#[test]
fn karkinen_smooth_flow_mid_span_estimate_is_near_the_thesis_value() {
    // Thesis §5.3.2: the smooth-flow (turbulence reduction off) mid-span VIV amplitude of the
    // Kärkinen Bridge was 8.8 mm (11.3 mm in the full-model wind-tunnel test). The bundled
    // model is idealised (sine mode over the 240 m main span, masses scaled from the section
    // model; validation/karkinen-viv/README.md), so the tolerance is 25 %, not a digit.
    let c = spanwind::case::load(std::path::Path::new("data/karkinen-viv/case.toml")).unwrap();
    let mid = c.analysis.output_nodes[0];
    let mut best: f64 = 0.0;
    for k in 0..=48 {
        let u = 7.0 + 0.0625 * k as f64;
        let r = vortex_modes(&c.model, &c.site, u, 600.0);
        assert!(r.iter().all(|m| m.converged));
        let phi = c.model.modes.shapes[(3 * mid + 1, 0)];
        best = best.max(2f64.sqrt() * (phi * r[0].sigma_q).abs());
    }
    assert!(
        (best / 8.8e-3 - 1.0).abs() < 0.25,
        "amplitude {best} m vs 8.8 mm"
    );
}
