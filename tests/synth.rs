//! Turbulence synthesis (issue 5): ensemble statistics against the targets, with tolerances
//! from the sampling error; Markov against dense; reproducibility across thread counts.

use nalgebra::DMatrix;
use spanwind::aero::{AdmittanceSet, DerivativeSource, SectionAero, StaticCoefficients};
use spanwind::structure::{Member, MemberKind, Model, Modes, Node, WindFrame};
use spanwind::time::stats::{moments, octave_bands, welch_cross};
use spanwind::time::synth::{synthesize, Field, SynthOptions, SynthPath};
use spanwind::wind::{CoherenceModel, Profile, Site, TurbulenceModel, UwModel};

const CU: f64 = 10.0;
const CW: f64 = 8.0;

fn line(n: usize, spacing: f64, uw: UwModel) -> (Model, Site) {
    let nodes: Vec<Node> = (0..n)
        .map(|k| Node {
            id: k as i64 + 1,
            position: [spacing * k as f64, 0.0, 40.0],
        })
        .collect();
    let member = Member {
        name: "deck".into(),
        kind: MemberKind::Deck,
        nodes: (0..n).collect(),
        interference_m: vec![spacing; n],
        depth_m: 3.0,
        mass_kg_m: None,
        inertia_kg_m2_m: None,
        aero: SectionAero {
            width_m: 20.0,
            coefficients: StaticCoefficients::default(),
            derivatives: DerivativeSource::None,
            admittance: AdmittanceSet::unity(),
        },
        viv: None,
    };
    let site = Site {
        latitude_deg: 60.0,
        profile: Profile::Log { z0_m: 0.05 },
        reference_height_m: 40.0,
        turbulence: TurbulenceModel::Esdu85020,
        coherence: CoherenceModel::Exponential {
            cu: [0.0, CU, CU],
            cw: [0.0, CW, CW],
        },
        uw,
        air_density: 1.25,
        ustar_override: None,
    };
    let model = Model {
        nodes,
        members: vec![member],
        modes: Modes {
            frequencies_hz: vec![],
            damping: vec![],
            shapes: DMatrix::zeros(3 * n, 0),
            modal_masses_as_read: vec![],
        },
        frame: WindFrame {
            along_axis: 1,
            ground_z_m: 0.0,
        },
    };
    (model, site)
}

fn run(model: &Model, site: &Site, seed: u64, path: SynthPath, dur: f64, dt: f64) -> Field {
    let opt = SynthOptions {
        duration_s: dur,
        dt_s: dt,
        seed,
        path,
    };
    synthesize(model, site, 30.0, &opt, |_, _| ()).unwrap()
}

#[test]
fn markov_and_dense_factors_give_the_same_field_without_the_uw_term() {
    // With no u-w term both are the Cholesky factor of the same block matrix (unique), so the
    // same phases give the same field.
    let (m, s) = line(12, 15.0, UwModel::None);
    let a = run(&m, &s, 3, SynthPath::Auto, 200.0, 0.5);
    let b = run(&m, &s, 3, SynthPath::Dense, 200.0, 0.5);
    assert_eq!(a.report.path, "markov");
    assert_eq!(b.report.path, "dense");
    let scale = moments(&a.u[0])[1].sqrt();
    for k in 0..12 {
        for i in 0..a.u[k].len() {
            assert!((a.u[k][i] - b.u[k][i]).abs() < 1e-9 * scale);
            assert!((a.w[k][i] - b.w[k][i]).abs() < 1e-9 * scale);
        }
    }
}

#[test]
fn the_same_seed_gives_the_same_field_whatever_the_number_of_threads() {
    let (m, s) = line(16, 10.0, UwModel::Kaimal);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let a = one.install(|| run(&m, &s, 9, SynthPath::Auto, 300.0, 0.25));
    let b = two.install(|| run(&m, &s, 9, SynthPath::Auto, 300.0, 0.25));
    assert_eq!(a.u, b.u);
    assert_eq!(a.w, b.w);
    let c = run(&m, &s, 10, SynthPath::Auto, 300.0, 0.25);
    assert_ne!(a.u, c.u);
}

/// Target one-sided spectra of the bins (Σ S(n_l)/T is the variance the record represents).
fn target_variance(f: &Field, comp: usize) -> (f64, f64) {
    let t = f.report.steps as f64 * f.dt_s;
    let p = &f.points[0].turbulence;
    let s = |n: f64| if comp == 0 { p.s_uu(n) } else { p.s_ww(n) };
    let var: f64 = (0..f.report.bins)
        .map(|l| s((l as f64 + 0.5) / t) / t)
        .sum();
    // Sampling variance of a variance estimate of a Gaussian record (1/T)∫S² dn.
    let s2: f64 = (0..f.report.bins)
        .map(|l| s((l as f64 + 0.5) / t).powi(2) / t)
        .sum();
    (var, (s2 / t).sqrt())
}

#[test]
fn ensemble_statistics_match_the_targets() {
    let (m, s) = line(20, 10.0, UwModel::Kaimal);
    let (dur, dt, seg) = (600.0, 0.25, 480);
    // 48 records: the Welch estimate averages about 48 × 8 segments, so a band of 8 bins has a
    // sampling error near 1.8 % and the 5 % is about 3 standard deviations.
    let seeds = 48;
    let fields: Vec<Field> = (0..seeds)
        .map(|k| run(&m, &s, 100 + k, SynthPath::Auto, dur, dt))
        .collect();
    let pt = fields[0].points[0].turbulence;
    let u_mean = pt.mean_speed;
    // Variances: each record within 4 sampling standard deviations, the ensemble mean within
    // 4/√seeds of them; skewness and kurtosis of a Gaussian within their sampling error.
    for comp in 0..2 {
        let (var, sd) = target_variance(&fields[0], comp);
        let mut mean = 0.0;
        let mut pooled: Vec<f64> = Vec::new();
        for f in &fields {
            let x = if comp == 0 { &f.u[5] } else { &f.w[5] };
            let v = moments(x)[1];
            assert!(
                (v - var).abs() < 4.0 * sd,
                "record variance {v} vs {var} ± {sd}"
            );
            mean += v / seeds as f64;
            pooled.extend_from_slice(x);
        }
        assert!(
            (mean - var).abs() < 4.0 * sd / (seeds as f64).sqrt(),
            "{mean} vs {var}"
        );
        let mo = moments(&pooled);
        // Effective independent samples: record length over twice the integral time xL/U.
        let xl = if comp == 0 { pt.xlu } else { pt.xlw };
        let n_eff = seeds as f64 * dur / (2.0 * xl / u_mean);
        assert!(
            mo[2].abs() < 4.0 * (6.0 / n_eff).sqrt(),
            "skewness {}",
            mo[2]
        );
        assert!(
            (mo[3] - 3.0).abs() < 4.0 * (24.0 / n_eff).sqrt(),
            "kurtosis {}",
            mo[3]
        );
    }
    // Averaged Welch spectra within 5 % of the targets in octave bands; co-coherence at three
    // separations within 0.05; the u-w co-spectrum within 10 %.
    type Pick<'a> = &'a dyn Fn(&Field) -> (Vec<f64>, Vec<f64>);
    let welch_avg = |a: Pick| {
        let mut f0 = Vec::new();
        let mut acc: Vec<num_complex::Complex64> = Vec::new();
        for f in &fields {
            let (x, y) = a(f);
            let (fr, sxy) = welch_cross(&x, &y, dt, seg);
            if acc.is_empty() {
                acc = vec![num_complex::Complex64::new(0.0, 0.0); sxy.len()];
                f0 = fr;
            }
            for (a, b) in acc.iter_mut().zip(&sxy) {
                *a += b / seeds as f64;
            }
        }
        (f0, acc)
    };
    let lowest = 8.0 / (seg as f64 * dt);
    for comp in 0..2 {
        let (fr, sxx) = welch_avg(&|f: &Field| {
            let x = if comp == 0 {
                f.u[3].clone()
            } else {
                f.w[3].clone()
            };
            (x.clone(), x)
        });
        let est: Vec<f64> = sxx.iter().map(|v| v.re).collect();
        let tgt: Vec<f64> = fr
            .iter()
            .map(|n| if comp == 0 { pt.s_uu(*n) } else { pt.s_ww(*n) })
            .collect();
        let be = octave_bands(&fr, &est, lowest, 8);
        let bt = octave_bands(&fr, &tgt, lowest, 8);
        // Up to 1 Hz (beyond, the Hann window's leakage from the Nyquist cut-off shows).
        for ((fc, e), (_, t)) in be.iter().zip(&bt).filter(|((fc, _), _)| *fc < 1.0) {
            assert!(
                (e / t - 1.0).abs() < 0.05,
                "comp {comp}, band {fc:.3} Hz: {e} vs {t}"
            );
        }
    }
    for (a, b) in [(2usize, 3usize), (2, 5), (2, 9)] {
        let dy = 10.0 * (b - a) as f64;
        let (fr, sab) = welch_avg(&|f: &Field| (f.u[a].clone(), f.u[b].clone()));
        let (_, saa) = welch_avg(&|f: &Field| (f.u[a].clone(), f.u[a].clone()));
        let (_, sbb) = welch_avg(&|f: &Field| (f.u[b].clone(), f.u[b].clone()));
        let coh: Vec<f64> = (0..fr.len())
            .map(|k| sab[k].re / (saa[k].re * sbb[k].re).sqrt())
            .collect();
        let tgt: Vec<f64> = fr.iter().map(|n| (-CU * n * dy / u_mean).exp()).collect();
        for ((fc, e), (_, t)) in octave_bands(&fr, &coh, lowest, 8)
            .iter()
            .zip(octave_bands(&fr, &tgt, lowest, 8).iter())
            .filter(|((fc, _), _)| *fc < 1.0)
        {
            assert!(
                (e - t).abs() < 0.05,
                "Δy {dy} m, band {fc:.3} Hz: {e} vs {t}"
            );
        }
    }
    let (fr, suw) = welch_avg(&|f: &Field| (f.u[7].clone(), f.w[7].clone()));
    let est: Vec<f64> = suw.iter().map(|v| v.re).collect();
    let tgt: Vec<f64> = fr.iter().map(|n| -pt.s_uw(*n).abs()).collect();
    for ((fc, e), (_, t)) in octave_bands(&fr, &est, lowest, 8)
        .iter()
        .zip(octave_bands(&fr, &tgt, lowest, 8).iter())
        .filter(|((fc, _), _)| *fc < 0.5)
    {
        assert!(
            (e / t - 1.0).abs() < 0.10,
            "u-w band {fc:.3} Hz: {e} vs {t}"
        );
    }
}

#[test]
fn lumped_synthesis_has_the_app_a_spectra_in_closed_form() {
    // App. A in time on the dense path: the synthesised u at a load node is the average over
    // its loaded length l. For the exponential coherence e^(−a|x−x'|), a = C n/U, the average's
    // spectrum is S_u J(al) with J(x) = 2(x − 1 + e^(−x))/x², and two adjacent intervals that
    // touch have the co-spectrum S_u (1 − e^(−al))²/(al)² (closed forms of the double
    // integrals, not the program's). 24 records of 600 s; 25 m elements, so that al runs from
    // 0.1 to 3 over the bands checked.
    use spanwind::time::synth::synthesize_lumped;
    let spacing = 25.0;
    let (m, s) = line(16, spacing, UwModel::None);
    let (dur, dt, seg) = (600.0, 0.25, 480);
    let seeds = 24u64;
    let opt = |seed| SynthOptions {
        duration_s: dur,
        dt_s: dt,
        seed,
        path: SynthPath::Auto,
    };
    let fields: Vec<Field> = (0..seeds)
        .map(|k| synthesize_lumped(&m, &s, 30.0, &opt(500 + k), u64::MAX, |_, _| ()).unwrap())
        .collect();
    assert_eq!(fields[0].report.path, "dense-app-a");
    assert_eq!(fields[0].points.len(), 16);
    let pt = fields[0].points[0].turbulence;
    let u_mean = pt.mean_speed;
    let avg = |a: usize, b: usize| {
        let mut acc: Vec<f64> = Vec::new();
        let mut f0 = Vec::new();
        for f in &fields {
            let (fr, sxy) = welch_cross(&f.u[a], &f.u[b], dt, seg);
            if acc.is_empty() {
                acc = vec![0.0; sxy.len()];
                f0 = fr;
            }
            for (x, v) in acc.iter_mut().zip(&sxy) {
                *x += v.re / seeds as f64;
            }
        }
        (f0, acc)
    };
    let j = |x: f64| 2.0 * (x - 1.0 + (-x).exp()) / (x * x);
    let touching = |x: f64| ((1.0 - (-x).exp()) / x).powi(2);
    let lowest = 8.0 / (seg as f64 * dt);
    // Interior nodes 7 and 8 (the field's points are the load nodes in member order).
    let (fr, s77) = avg(7, 7);
    let (_, s78) = avg(7, 8);
    let x = |n: f64| CU * n / u_mean * spacing;
    let auto_t: Vec<f64> = fr.iter().map(|&n| pt.s_uu(n) * j(x(n))).collect();
    let cross_t: Vec<f64> = fr.iter().map(|&n| pt.s_uu(n) * touching(x(n))).collect();
    let point_t: Vec<f64> = fr.iter().map(|&n| pt.s_uu(n)).collect();
    let bands = |v: &[f64]| octave_bands(&fr, v, lowest, 8);
    let (be, bt, bp) = (bands(&s77), bands(&auto_t), bands(&point_t));
    let mut below = false;
    for ((fc, e), ((_, t), (_, p))) in be.iter().zip(bt.iter().zip(&bp)).filter(|(b, _)| b.0 < 1.0)
    {
        assert!(
            (e / t - 1.0).abs() < 0.07,
            "auto, band {fc:.3} Hz: {e} vs {t} (point {p})"
        );
        below |= e / p < 0.8;
    }
    assert!(below, "the averaging shows in the spectrum");
    for ((fc, e), (_, t)) in bands(&s78).iter().zip(bands(&cross_t).iter()) {
        if *fc < 0.5 {
            assert!(
                (e / t - 1.0).abs() < 0.10,
                "cross, band {fc:.3} Hz: {e} vs {t}"
            );
        }
    }
}

#[test]
fn one_component_turbulence_synthesises_nothing_of_the_other_with_the_uw_term() {
    // Von Kármán with iu = 0 or iw = 0 and Kaimal's co-spectrum on (a friction velocity given):
    // a component without variance correlates with nothing (|S_uw|² ≤ S_uu S_ww), so the
    // absent component is zero to rounding (1e-12 of the other's σ) on both factors, and the
    // present one keeps its variance (within 25 % of σ² on a 1200 s record); `synth --check`
    // checks the absent one's variance only, and passes. Before, the
    // co-spectrum leaked into the absent component (about 1 m/s of u with iu = 0 on the
    // 12-mode deck), and the dense factor's eigenvalue floor gave it some 1e-5 m/s.
    for path in [SynthPath::Auto, SynthPath::Dense] {
        for (iu, iw) in [(0.0, 0.05), (0.1, 0.0)] {
            let (m, mut s) = line(12, 15.0, UwModel::Kaimal);
            s.turbulence = TurbulenceModel::VonKarman {
                iu,
                iw,
                xlu_m: 150.0,
                xlw_m: 15.0,
            };
            s.ustar_override = Some(1.5);
            let f = run(&m, &s, 5, path, 1200.0, 0.5);
            // `synth --check`: every line finite and passing; the absent component has its
            // variance line (zero) only.
            let lines = spanwind::time::check::verify(&f, &s.coherence);
            let gone = if iu == 0.0 { "u" } else { "w" };
            for l in &lines {
                assert!(
                    l.pass && l.estimate.is_finite(),
                    "{path:?} ({iu}, {iw}): {l:?}"
                );
            }
            let mention = |l: &&spanwind::time::check::Line| {
                l.what.contains(&format!(" of {gone}"))
                    || l.what.contains(&format!("S_{gone}{gone}"))
            };
            assert_eq!(
                lines.iter().filter(mention).count(),
                1,
                "{path:?} ({iu}, {iw})"
            );
            let (absent, present, target) = if iu == 0.0 {
                (&f.u, &f.w, iw * 30.0)
            } else {
                (&f.w, &f.u, iu * 30.0)
            };
            for k in 0..12 {
                let worst = absent[k].iter().fold(0.0f64, |a, v| a.max(v.abs()));
                assert!(
                    worst <= 1e-12 * target,
                    "{path:?} ({iu}, {iw}) node {k}: {worst}"
                );
                let var = moments(&present[k])[1];
                assert!(
                    (var / (target * target) - 1.0).abs() < 0.25,
                    "{path:?} ({iu}, {iw}) node {k}: variance {var} against {}",
                    target * target
                );
            }
        }
    }
}
