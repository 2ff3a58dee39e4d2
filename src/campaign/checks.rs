//! The campaigns. Each function returns the checks its validation/ README describes.

use super::{absolute, relative, Campaign, CampaignError, Check};
use crate::case::{load, Case};
use crate::freq::sweep::{flutter, SweepOptions};
use crate::ident::{identify, IdentOptions, Method};
use crate::rig::{run as rig_run, Instruments, Rig, Simulator};
use crate::time::verify::{verify, vortex_band_speeds, VerifyPlan};
use crate::viv::bridge::vortex_modes;
use crate::wind::{CoherenceModel, Profile, Site, TurbulenceModel, UwModel};
use std::f64::consts::PI;
use std::path::Path;

pub const FLAT_PLATE: &str = "flutter of a Theodorsen flat-plate section: Selberg's formula, and the two flutter methods against each other";
pub const TYPICAL_SECTION: &str =
    "flutter of Hodges & Pierce's typical section (elastic axis and centre of mass off mid-chord)";
pub const TABLE3: &str = "thesis Table 3: the derived wind parameters of both bridges";
pub const KARKINEN_VIV: &str = "smooth-flow vortex-induced amplitude at the Kärkinen mid-span (thesis §5.3.2) on an idealised model";
pub const TD_FLAT: &str =
    "time domain against frequency domain on the flat plate: buffeting RMS and flutter onset";
pub const TD_VIV: &str =
    "time domain against frequency domain: vortex lock-in on the idealised Kärkinen span";
pub const IDENTIFIER: &str =
    "the IV and output-error identifier on rig records with known derivatives";
pub const TD_12: &str =
    "time domain against frequency domain on the 12-mode suspension bridge (slow: about 3.5 min)";
pub const TD_RESOLUTION: &str = "time domain against frequency domain at 1 % resolution: every line of the flat plate, η and θ of the 12-mode benchmark (slow: about 30 min)";
pub const TD_12_UNIFORM: &str = "time domain against frequency domain on the 12-mode benchmark (uniform wind, exponential coherence, App. A sub-points; slow: about 7 min)";

fn case(root: &Path, rel: &str) -> Result<Case, CampaignError> {
    Ok(load(&root.join(rel))?)
}

/// Both flutter onsets of a case: (p-k, spectral peak), speed and frequency.
fn onsets(c: &Case) -> Result<((f64, f64), (f64, f64)), CampaignError> {
    let (_, s) = flutter(c, &SweepOptions::default(), |_, _, _| ());
    let pk = s.method.pk_eigen.ok_or_else(|| {
        CampaignError::Failed("p-k found no flutter onset below the top speed".into())
    })?;
    let sp = s
        .method
        .spectral_peak
        .ok_or_else(|| CampaignError::Failed("the spectral-peak method found no onset".into()))?;
    Ok((
        (pk.speed_m_s, pk.frequency_hz),
        (sp.speed_m_s, sp.frequency_hz),
    ))
}

pub fn flat_plate(root: &Path) -> Result<Campaign, CampaignError> {
    let c = case(root, "data/flat-plate/case.toml")?;
    let m = &c.model.members[0];
    let (b, mass, j) = (
        m.aero.width_m,
        m.mass_kg_m.unwrap_or(0.0),
        m.inertia_kg_m2_m.unwrap_or(0.0),
    );
    let f = &c.model.modes.frequencies_hz;
    let (fe, ft) = (f[0].min(f[1]), f[0].max(f[1]));
    let rho = c.site.air_density;
    let selberg =
        crate::aero::theodorsen::selberg_flutter_speed(b, mass, j, fe, ft, rho).unwrap_or(f64::NAN);
    let ((pk, _), (sp, _)) = onsets(&c)?;
    Ok(Campaign {
        name: "flat-plate",
        title: FLAT_PLATE,
        checks: vec![
            relative("flutter speed, p-k (m/s)", pk, selberg, 0.03, "Selberg's formula (SPEC-NOTES §3; its stated accuracy: a few per cent for f_θ/f_η 1.5-3.2)"),
            relative("flutter speed, spectral peak vs p-k (m/s)", sp, pk, 0.005, "the p-k onset (issue 3: the methods agree within 0.5 %)"),
        ],
        notes: vec![],
    })
}

pub fn typical_section(root: &Path) -> Result<Campaign, CampaignError> {
    let c = case(root, "data/typical-section/case.toml")?;
    let ((pk, fpk), (sp, _)) = onsets(&c)?;
    // b = 1 m, ω_α = 2π × 1 Hz (the case's uncoupled torsion).
    let w_alpha = 2.0 * PI * 1.0;
    let b = c.model.members[0].aero.width_m / 2.0;
    Ok(Campaign {
        name: "typical-section",
        title: TYPICAL_SECTION,
        checks: vec![
            relative("U_F/(b ω_α)", pk / (b * w_alpha), 2.18, 0.01, "Hodges & Pierce, typical section with Theodorsen's aerodynamics (a = −0.2, x_α = 0.1, r² = 0.24, μ = 20, ω_h/ω_α = 0.4): ≈ 2.18"),
            relative("flutter speed, spectral peak vs p-k (m/s)", sp, pk, 0.005, "the p-k onset (issue 3)"),
        ],
        notes: vec![format!("flutter frequency {fpk:.4} Hz = {:.3} ω_α (informative)", fpk / 1.0)],
    })
}

pub fn table3_wind(_root: &Path) -> Result<Campaign, CampaignError> {
    let site = |z0: f64, lat: f64, z: f64| Site {
        latitude_deg: lat,
        profile: Profile::Log { z0_m: z0 },
        reference_height_m: z,
        turbulence: TurbulenceModel::Esdu85020,
        coherence: CoherenceModel::Esdu86010,
        uw: UwModel::Kaimal,
        air_density: 1.25,
        ustar_override: None,
    };
    let mut checks: Vec<Check> = Vec::new();
    // (bridge, z0, deck height, latitude, n1, Iu, Iw, xLu, xLw, Suu(n1), Sww(n1)) from Table 3.
    let rows = [
        (
            "Raippaluoto",
            0.003,
            27.5,
            63.2,
            0.4215,
            0.112,
            0.061,
            133.0,
            11.0,
            0.4,
            0.4,
        ),
        (
            "Kärkinen",
            0.05,
            20.0,
            62.1,
            0.4646,
            0.180,
            0.099,
            146.0,
            12.0,
            0.8,
            0.9,
        ),
    ];
    let src = "thesis Table 3 (15 m/s at deck level)";
    for (name, z0, z, lat, n1, iu, iw, xlu, xlw, suu, sww) in rows {
        let p = site(z0, lat, z).point(z, 15.0);
        checks.push(relative(&format!("{name}: I_u"), p.iu(), iu, 0.05, src));
        checks.push(relative(&format!("{name}: I_w"), p.iw(), iw, 0.05, src));
        checks.push(relative(
            &format!("{name}: xL_u (m)"),
            p.xlu,
            xlu,
            0.05,
            src,
        ));
        checks.push(relative(
            &format!("{name}: xL_w (m)"),
            p.xlw,
            xlw,
            0.05,
            src,
        ));
        // Printed to one digit: 10 % or half a unit of that digit, whichever is looser.
        checks.push(absolute(
            &format!("{name}: S_uu(n1) (m²/s)"),
            p.s_uu(n1),
            suu,
            (0.1 * suu).max(0.05),
            src,
        ));
        checks.push(absolute(
            &format!("{name}: S_ww(n1) (m²/s)"),
            p.s_ww(n1),
            sww,
            (0.1 * sww).max(0.05),
            src,
        ));
    }
    Ok(Campaign {
        name: "table3-wind",
        title: TABLE3,
        checks,
        notes: vec!["intensities and scales within 5 %; the spectra, printed to one digit, within 10 % or 0.05 m²/s".into()],
    })
}

pub fn karkinen_viv(root: &Path) -> Result<Campaign, CampaignError> {
    let c = case(root, "data/karkinen-viv/case.toml")?;
    let mid = c.analysis.output_nodes[0];
    let mut best: f64 = 0.0;
    for k in 0..=48 {
        let u = 7.0 + 0.0625 * k as f64;
        let r = vortex_modes(&c.model, &c.site, u, 600.0);
        let phi = c.model.modes.shapes[(3 * mid + 1, 0)];
        best = best.max(2f64.sqrt() * (phi * r[0].sigma_q).abs());
    }
    Ok(Campaign {
        name: "karkinen-viv",
        title: KARKINEN_VIV,
        checks: vec![relative("mid-span amplitude √2 σ_η (mm)", 1e3 * best, 8.8, 0.25, "thesis §5.3.2: 8.8 mm computed (11.3 mm in the tunnel); 25 % because the modal model is idealised")],
        notes: vec![],
    })
}

fn verify_plan(
    buffeting: Vec<f64>,
    flutter: bool,
    vortex: bool,
    seeds: u64,
    record_s: f64,
    dt_s: f64,
) -> VerifyPlan {
    VerifyPlan {
        buffeting_speeds: buffeting,
        flutter,
        vortex,
        vortex_speeds: None,
        seeds: (1..=seeds).collect(),
        record_s,
        dt_s,
        vortex_record_s: 3600.0,
        judged_dofs: [true; 3],
    }
}

fn verification_checks(v: &crate::time::verify::Verification) -> Vec<Check> {
    let mut out = Vec::new();
    for r in &v.buffeting {
        out.push(Check {
            quantity: format!(
                "buffeting σ {} at node {}, {} m/s",
                r.dof, r.node, r.speed_m_s
            ),
            computed: r.time_domain_mean,
            reference: r.expected_record_rms,
            source: "the frequency domain (Eq. 57-62), as a record of length T measures it".into(),
            tolerance: format!(
                "± {:.3e} (sampling interval of the mean of {} records, Šidák level over all lines; resolution {:.2} %)",
                r.interval,
                r.records.len(),
                100.0 * r.resolution
            ),
            pass: r.pass,
        });
    }
    if let (Some(f), Some(t)) = (v.flutter.frequency_domain_m_s, v.flutter.time_domain_m_s) {
        out.push(relative(
            "flutter speed from free decays (m/s)",
            t,
            f,
            0.02,
            "the frequency-domain p-k onset",
        ));
    }
    if let Some(vx) = &v.vortex {
        for k in &vx.checks {
            out.push(relative(
                &format!("VIV σ_q mode {} at {} m/s", k.mode, k.speed_m_s),
                k.time_domain_mean,
                k.frequency_domain,
                0.10,
                "the frequency-domain fixed point (Eq. 86-91)",
            ));
        }
    }
    out
}

pub fn timedomain_flat_plate(root: &Path) -> Result<Campaign, CampaignError> {
    let c = case(root, "data/flat-plate/case.toml")?;
    let v = verify(
        &c,
        &verify_plan(vec![20.0, 40.0, 60.0], true, false, 8, 600.0, 0.1),
        |_, _| (),
    );
    Ok(Campaign {
        name: "timedomain-flat-plate",
        title: TD_FLAT,
        checks: verification_checks(&v),
        notes: vec![],
    })
}

pub fn timedomain_karkinen_viv(root: &Path) -> Result<Campaign, CampaignError> {
    let c = case(root, "data/karkinen-viv/case.toml")?;
    let mut plan = verify_plan(vec![], false, true, 8, 600.0, 0.1);
    plan.vortex_speeds = Some(vortex_band_speeds(&c));
    let v = verify(&c, &plan, |_, _| ());
    Ok(Campaign {
        name: "timedomain-karkinen-viv",
        title: TD_VIV,
        checks: verification_checks(&v),
        notes: vec![],
    })
}

pub fn timedomain_12_modes(root: &Path) -> Result<Campaign, CampaignError> {
    twelve_modes_campaign(
        root,
        "data/suspension-12-modes/case.toml",
        "timedomain-12-modes",
        TD_12,
        true,
        0.2,
    )
}

/// One case's cross-check sized for `target` on the DOFs `judged` ([`size_for_resolution`]).
fn resolved(
    c: &Case,
    speeds: Vec<f64>,
    judged: [bool; 3],
    target: f64,
) -> Result<crate::time::verify::Verification, CampaignError> {
    use crate::time::verify::{size_for_resolution, verify_prepared, ResolveLimits};
    let mut plan = verify_plan(speeds, false, false, 8, 600.0, 0.1);
    plan.judged_dofs = judged;
    let sized = size_for_resolution(c, &plan, target, &ResolveLimits::default(), f64::INFINITY)
        .map_err(|e| CampaignError::Failed(e.to_string()))?;
    let mut v = verify_prepared(c, &sized.plan, &sized.setup, &sized.setups, |_, _| ());
    v.resolve = Some(sized.choice);
    Ok(v)
}

/// The cross-check at 1 % resolution: every line of the flat-plate section at 20, 40, 60 m/s,
/// and η, θ of the 12-mode benchmark (uniform wind, App. A sub-points) at 30, 45, 60 m/s (its
/// lateral lines would need about 40 times the records; they are reported, not judged).
pub fn timedomain_resolution(root: &Path) -> Result<Campaign, CampaignError> {
    let plate = case(root, "data/flat-plate/case.toml")?;
    let twelve = case(root, "data/suspension-12-modes/uniform.toml")?;
    let a = resolved(&plate, vec![20.0, 40.0, 60.0], [true; 3], 0.01)?;
    let b = resolved(&twelve, vec![30.0, 45.0, 60.0], [false, true, true], 0.01)?;
    let mut checks = Vec::new();
    for (label, v) in [("flat plate", &a), ("12-mode", &b)] {
        for mut k in verification_checks(v) {
            k.quantity = format!("{label}: {}", k.quantity);
            checks.push(k);
        }
    }
    let note = |label: &str, v: &crate::time::verify::Verification| {
        v.resolve.as_ref().map_or(String::new(), |r| {
            format!(
                "{label}: {} seeds × {:.0} s records, worst line {} at {:.2} %",
                r.seeds,
                r.record_s,
                r.worst_line,
                100.0 * r.worst_resolution
            )
        })
    };
    Ok(Campaign {
        name: "timedomain-resolution",
        title: TD_RESOLUTION,
        checks,
        notes: vec![note("flat plate", &a), note("12-mode", &b)],
    })
}

/// The benchmark form of the 12-mode model (`uniform.toml`): von Kármán turbulence,
/// exponential coherence, Davenport admittance, no static twist; the time domain lumps by
/// App. A through sub-points of every loaded length on the cambered deck.
pub fn timedomain_12_modes_uniform(root: &Path) -> Result<Campaign, CampaignError> {
    twelve_modes_campaign(
        root,
        "data/suspension-12-modes/uniform.toml",
        "timedomain-12-modes-uniform",
        TD_12_UNIFORM,
        false,
        0.1,
    )
}

/// The time-domain cross-check of a 12-mode case at 30, 45, 60 m/s (8 records of 600 s).
fn twelve_modes_campaign(
    root: &Path,
    rel: &str,
    name: &'static str,
    title: &'static str,
    flutter: bool,
    dt_s: f64,
) -> Result<Campaign, CampaignError> {
    let c = case(root, rel)?;
    let v = verify(
        &c,
        &verify_plan(vec![30.0, 45.0, 60.0], flutter, false, 8, 600.0, dt_s),
        |_, _| (),
    );
    Ok(Campaign {
        name,
        title,
        checks: verification_checks(&v),
        notes: vec![format!("every line judged; the time-domain model's own σ beside each (validation/{name}/README.md)")],
    })
}

pub fn identifier(_root: &Path) -> Result<Campaign, CampaignError> {
    let rig = Rig::karkinen();
    let mut checks = Vec::new();
    // Noise-free rapier records over U/(nB) ≈ 2-12: every derivative within 0.5 % of its range.
    let clean = Instruments {
        bits: 0,
        snr_db: None,
        ..Default::default()
    };
    let speeds: Vec<f64> = (1..=10).map(|k| 8.0 * k as f64).collect();
    let records: Vec<_> = speeds
        .iter()
        .map(|&u| {
            rig_run(&rig, &clean, u, 1, Simulator::Rapier, None, 6.0)
                .ok_or_else(|| CampaignError::Failed(format!("{u} m/s: at flutter")))
        })
        .collect::<Result<_, _>>()?;
    let names = crate::rig::truth::NAMES;
    // The thesis's IV chain to the 0.5 % of range; the output-error refinement to 1 %:
    // it fits the whole response, and the inclined springs' geometric stiffening over the 3 mm
    // release is part of it (with a 0.3 mm release its largest error is 0.36 %, as IV's).
    for (method, tol) in [(Method::Iv, 0.005), (Method::OutputError, 0.01)] {
        let mut rows = Vec::new();
        for r in &records {
            let id = identify(
                r,
                &IdentOptions {
                    method,
                    ..Default::default()
                },
            )
            .map_err(|e| CampaignError::Failed(format!("{} m/s: {e}", r.meta.speed_m_s)))?;
            rows.push((r.meta.truth.derivatives, id.derivatives));
        }
        for (k, (range, err)) in crate::ident::range_errors(&rows).into_iter().enumerate() {
            checks.push(absolute(
                &format!(
                    "noise-free rapier, {}: largest |error| of {}* / range",
                    method_name(method),
                    names[k]
                ),
                err / range,
                0.0,
                tol,
                "the rig's true (flat-plate) derivatives; issue 7's 0.5 % of range (IV)",
            ));
        }
    }
    // 20 dB, output error: unbiased (the mean of 32 records within 3 standard errors of the
    // truth) and efficient (the records' scatter at the Cramér–Rao bound each fit reports:
    // the 99 % interval of a standard deviation from 32 samples is 0.70-1.35 of the true one).
    let noisy = Instruments {
        snr_db: Some(20.0),
        ..Default::default()
    };
    let mut est: Vec<([f64; 8], [f64; 8], [f64; 8])> = Vec::new();
    for seed in 1..=32 {
        let r = rig_run(&rig, &noisy, 8.0, seed, Simulator::StateSpace, None, 6.0)
            .ok_or_else(|| CampaignError::Failed("8 m/s: at flutter".into()))?;
        let id = identify(&r, &IdentOptions::default())
            .map_err(|e| CampaignError::Failed(format!("8 m/s, seed {seed}: {e}")))?;
        let se = id.standard_error.ok_or_else(|| {
            CampaignError::Failed(format!("8 m/s, seed {seed}: no standard error"))
        })?;
        est.push((r.meta.truth.derivatives, id.derivatives, se));
    }
    let n = est.len() as f64;
    for k in [0usize, 1, 4, 5, 6] {
        let mean = est.iter().map(|e| e.1[k]).sum::<f64>() / n;
        let sd = (est.iter().map(|e| (e.1[k] - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        let crb = est.iter().map(|e| e.2[k]).sum::<f64>() / n;
        let truth = est[0].0[k];
        checks.push(absolute(
            &format!(
                "20 dB, 8 m/s, output error: (mean − true) / standard error of {}*",
                names[k]
            ),
            (mean - truth) / (sd / n.sqrt()),
            0.0,
            3.0,
            "the truth; an unbiased estimate's mean of 32 lies within 3 standard errors",
        ));
        checks.push(Check {
            quantity: format!(
                "20 dB, 8 m/s, output error: scatter / Cramér–Rao bound of {}*",
                names[k]
            ),
            computed: sd / crb,
            reference: 1.0,
            source: "the Fisher information of the fit (an efficient estimator attains it)".into(),
            tolerance: "0.70 to 1.35 (99 % of 32-sample SDs)".into(),
            pass: (0.70..=1.35).contains(&(sd / crb)),
        });
    }
    // 20 dB: IV error at most half the OLS error for H1*, A2*, A3*.
    let noisy = Instruments {
        snr_db: Some(20.0),
        ..Default::default()
    };
    let mut err = [[0.0f64; 3]; 2];
    for u in [10.0, 20.0, 30.0, 40.0] {
        for seed in 1..=5 {
            let r = rig_run(&rig, &noisy, u, seed, Simulator::StateSpace, None, 6.0)
                .ok_or_else(|| CampaignError::Failed(format!("{u} m/s: at flutter")))?;
            let t = r.meta.truth.derivatives;
            for (mi, method) in [Method::Ols, Method::Iv].into_iter().enumerate() {
                let id = identify(
                    &r,
                    &IdentOptions {
                        method,
                        ..Default::default()
                    },
                );
                for (j, k) in [0usize, 5, 6].into_iter().enumerate() {
                    err[mi][j] += match &id {
                        Ok(i) if i.converged => (i.derivatives[k] - t[k]).abs(),
                        _ => 10.0 * t[k].abs(),
                    };
                }
            }
        }
    }
    for (j, k) in [0usize, 5, 6].into_iter().enumerate() {
        checks.push(Check {
            quantity: format!("20 dB: IV/OLS summed |error| of {}*", names[k]),
            computed: err[1][j] / err[0][j],
            reference: 0.5,
            source: "issue 7: at 20 dB SNR the IV error is at most half the OLS error".into(),
            tolerance: "≤ 0.5".into(),
            pass: err[1][j] <= 0.5 * err[0][j],
        });
    }
    Ok(Campaign {
        name: "identifier",
        title: IDENTIFIER,
        checks,
        notes: vec![
            "an OLS record with no two oscillating modes counts as an error of 10 × the true value"
                .into(),
        ],
    })
}

fn method_name(m: Method) -> &'static str {
    match m {
        Method::Ols => "OLS",
        Method::Iv => "IV",
        Method::OutputError => "output error",
    }
}

pub const BRIDGES: &str = "thesis Tables 5-6 and Figs. 31-34 as case studies on the idealised Kärkinen and Raippaluoto models";

/// Thesis Table 5 (flutter) on the idealised bridges, with Table 6 (modal correlation) and the
/// text on Figs. 31-34 as notes. The models are idealised and the derivatives constructed
/// (data/*-bridge/README.md), so the tolerances are wide and the notes explain the differences.
pub fn thesis_bridges(root: &Path) -> Result<Campaign, CampaignError> {
    let mut checks = Vec::new();
    let mut notes = Vec::new();
    // (folder, U_F deck, U_F at 10 m, f_F, V_r,crit, B of the thesis's reduced velocity)
    let rows = [
        ("karkinen-bridge", "Kärkinen", 54.0, 47.5, 0.688, 5.9, 13.28),
        (
            "raippaluoto-bridge",
            "Raippaluoto",
            91.0,
            81.0,
            1.032,
            5.8,
            15.1,
        ),
    ];
    for (folder, name, uf, uf10, ff, vr, b_ref) in rows {
        let c = case(root, &format!("data/{folder}/case.toml"))?;
        let ((u, f), _) = onsets(&c)?;
        let src = "thesis Table 5";
        let tol = "15 % (idealised modes, constructed derivatives)";
        let wide = |q: &str, comp: f64, reference: f64| Check {
            quantity: format!("{name}: {q}"),
            computed: comp,
            reference,
            source: src.into(),
            tolerance: tol.into(),
            pass: (comp / reference - 1.0).abs() <= 0.15,
        };
        checks.push(wide("flutter speed at deck level (m/s)", u, uf));
        let u10 = c.site.mean_speed(10.0, u);
        checks.push(wide("flutter speed at 10 m (m/s)", u10, uf10));
        checks.push(relative(
            &format!("{name}: flutter frequency (Hz)"),
            f,
            ff,
            0.03,
            "thesis Table 5; 3 %: the torsion frequency is Table 3's",
        ));
        checks.push(wide(
            "critical reduced velocity U/(n B)",
            u / (f * b_ref),
            vr,
        ));
        let t1 = c.model.modes.frequencies_hz[5];
        notes.push(format!(
            "{name}: downward shift from the torsional frequency {:.1} % (thesis {:.1} %): the quasi-steady A3* of Table 3's dC_M/dα is the only aerodynamic stiffness",
            100.0 * (1.0 - f / t1),
            if name == "Kärkinen" { 1.9 } else { 2.8 }
        ));
        // Table 6 and Fig. 33 as notes from one sweep at 15 m/s.
        let mut c15 = c.clone();
        c15.analysis.wind_speeds_m_s = vec![15.0, 25.0, 35.0];
        let s = crate::freq::sweep::run(&c15, &SweepOptions::default(), |_, _, _| ());
        if let Some(p) = s.speeds.first() {
            let r = &p.modal_correlation[0];
            let max = (0..4)
                .flat_map(|i| (0..4).filter(move |&j| j > i).map(move |j| (i, j)))
                .map(|(i, j)| r[i][j].abs())
                .fold(0.0, f64::max);
            notes.push(format!(
                "{name}: largest |ρ| between the first four vertical modes at 15 m/s {max:.2} (thesis Table 6: up to {}); a symmetric and an antisymmetric sine mode have uncorrelated modal loads by symmetry, and two of one symmetry couple only through the short-range coherence; the real modes (side spans, pylons, asymmetry) couple more",
                if name == "Kärkinen" { "0.20" } else { "0.30" }
            ));
            // Fig. 33 text: signature-turbulence acceleration at most about 1/3 of buffeting.
            let ratio = s
                .speeds
                .iter()
                .filter_map(|p| p.mechanisms.first())
                .map(|m| m.eta.signature.rms[2] / m.eta.buffeting.rms[2].max(1e-300))
                .fold(0.0, f64::max);
            notes.push(format!(
                "{name}: largest signature/buffeting ratio of the vertical acceleration at the first output node over 15-35 m/s {ratio:.2} (thesis, on Fig. 33 for Kärkinen: at most about 1/3)"
            ));
        }
    }
    Ok(Campaign {
        name: "thesis-bridges",
        title: BRIDGES,
        checks,
        notes,
    })
}

pub const SYNTHESIS: &str =
    "the synthesised turbulence field against its targets (single-record checks over 8 seeds)";

/// The synthesis checks of `spanwind synth --check` on 8 seeded records of the idealised
/// Kärkinen span (ESDU 85020, exponential coherence: the O(N) Markov factor), 600 s at 4 Hz,
/// 15 m/s. Each line has a 4-sigma tolerance of one record; the campaign passes when at most one
/// line of all the records fails (a correct field fails one line in roughly 500 records).
pub fn synthesis(root: &Path) -> Result<Campaign, CampaignError> {
    use crate::time::check::verify as check_record;
    use crate::time::synth::{synthesize, SynthOptions, SynthPath};
    let c = case(root, "data/karkinen-viv/case.toml")?;
    let mut lines = Vec::new();
    for seed in 1..=8u64 {
        let opt = SynthOptions {
            duration_s: 600.0,
            dt_s: 0.25,
            seed,
            path: SynthPath::Auto,
        };
        let f = synthesize(&c.model, &c.site, 15.0, &opt, |_, _| ())
            .map_err(|e| CampaignError::Failed(format!("synthesis, seed {seed}: {e}")))?;
        lines.extend(check_record(&f, &c.site.coherence));
    }
    let failed = lines.iter().filter(|l| !l.pass).count();
    let mut checks = vec![Check {
        quantity: format!("failed lines of {} (variance, skewness, kurtosis, octave-band spectra, co-coherence, u-w co-spectrum)", lines.len()),
        computed: failed as f64,
        reference: 0.0,
        source: "the target spectra, coherence and co-spectrum (ESDU 85020, Eq. 41, Eq. 44)".into(),
        tolerance: "≤ 1 (4 σ per line)".into(),
        pass: failed <= 1,
    }];
    // The worst line, for the record.
    if let Some(w) = lines.iter().max_by(|a, b| {
        ((a.estimate - a.target).abs() / a.tolerance)
            .total_cmp(&((b.estimate - b.target).abs() / b.tolerance))
    }) {
        checks.push(Check {
            quantity: format!("worst line: {}", w.what),
            computed: w.estimate,
            reference: w.target,
            source: "its target".into(),
            tolerance: format!("± {:.3e} (informative)", w.tolerance),
            pass: true,
        });
    }
    Ok(Campaign {
        name: "synthesis",
        title: SYNTHESIS,
        checks,
        notes: vec!["the full ensemble statistics (48 seeds) run in tests/synth.rs".into()],
    })
}
