//! The lessons natively: each against an independent path (the bundled case files through
//! `spanwind::case::load`, closed forms, the identifier's truth).

use spanwind_web::cases::{section_case, AdmittanceChoice, Aero, SectionParams, SpanParams};
use spanwind_web::lessons;
use std::path::Path;

fn manifest(rel: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
}

fn flat_plate_params() -> SectionParams {
    // data/flat-plate/case.toml: B 30 m, m 20000 kg/m, J 2.5e6 kg m²/m, 0.15 / 0.30 Hz, ζ 0.
    SectionParams {
        width_m: 30.0,
        mass_kg_m: 20000.0,
        inertia_kg_m2_m: 2.5e6,
        heave_hz: 0.15,
        torsion_hz: 0.30,
        damping_ratio: 0.0,
        aero: Aero::FlatPlate,
        speed_max_m_s: 90.0,
    }
}

#[test]
fn flutter_lesson_equals_the_bundled_flat_plate_case_and_selberg() {
    let v = lessons::flutter(&flat_plate_params()).unwrap();
    let pk = v["report"]["method"]["pk_eigen"]["speed_m_s"]
        .as_f64()
        .unwrap();
    // The same section from the bundled files, p-k only (the lesson's site differs, which
    // p-k does not see).
    let case = spanwind::case::load(&manifest("data/flat-plate/case.toml")).unwrap();
    let (_, fl) = spanwind::freq::sweep::flutter(
        &case,
        &spanwind::freq::sweep::SweepOptions::default(),
        |_, _, _| (),
    );
    let reference = fl.method.pk_eigen.unwrap().speed_m_s;
    assert!(
        (pk - reference).abs() <= 1e-3 * reference,
        "{pk} vs {reference}"
    );
    let selberg = v["selberg_m_s"].as_f64().unwrap();
    assert!(
        (pk - selberg).abs() <= 0.03 * selberg,
        "{pk} vs Selberg {selberg}"
    );
    let sp = v["report"]["method"]["spectral_peak"]["speed_m_s"]
        .as_f64()
        .unwrap();
    assert!(
        (sp - pk).abs() <= 0.01 * pk,
        "spectral peak {sp} vs p-k {pk}"
    );
}

#[test]
fn flutter_lesson_files_load_as_the_cli_would() {
    let dir = tempfile_dir("flutter-files");
    let p = SectionParams::default();
    let files = section_case(&p).unwrap();
    std::fs::write(dir.join(&files.name), &files.toml).unwrap();
    for (n, t) in &files.tables {
        std::fs::write(dir.join(n), t).unwrap();
    }
    let case = spanwind::case::load(&dir.join(&files.name)).unwrap();
    let (_, a) = spanwind::freq::sweep::flutter(&case, &Default::default(), |_, _, _| ());
    let v = lessons::flutter(&p).unwrap();
    assert_eq!(
        v["report"]["method"]["pk_eigen"]["speed_m_s"].as_f64(),
        a.method.pk_eigen.map(|o| o.speed_m_s)
    );
    // The box girder's torsional flutter: the torsion branch's damping crosses zero there.
    assert_eq!(v["report"]["method"]["pk_eigen"]["mode"].as_u64(), Some(2));
}

fn tempfile_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("spanwind-web-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn bad_slider_is_named() {
    let mut p = flat_plate_params();
    p.width_m = -3.0;
    let e = lessons::flutter(&p).unwrap_err();
    assert!(e.contains("width_m") && e.contains("-3"), "{e}");
}

#[test]
fn buffeting_spectra_integrate_to_the_rms_and_admittance_lowers_them() {
    let v = lessons::buffeting(&SpanParams::default()).unwrap();
    let g: Vec<f64> = serde_json::from_value(v["grid_hz"].clone()).unwrap();
    let s: Vec<Vec<f64>> = serde_json::from_value(v["spectra"].clone()).unwrap();
    let rms: Vec<f64> = serde_json::from_value(v["rms"].clone()).unwrap();
    let rms_unity: Vec<f64> = serde_json::from_value(v["rms_unity"].clone()).unwrap();
    for d in 0..3 {
        let var: f64 = g
            .windows(2)
            .zip(s[d].windows(2))
            .map(|(x, y)| 0.5 * (y[0] + y[1]) * (x[1] - x[0]))
            .sum();
        assert!(
            (var.sqrt() - rms[d]).abs() <= 0.01 * rms[d],
            "dof {d}: {} vs {}",
            var.sqrt(),
            rms[d]
        );
        // Sears-Horlock admittance is below one: less vertical and torsional response.
        if d > 0 {
            assert!(
                rms[d] < rms_unity[d],
                "dof {d}: {} vs unity {}",
                rms[d],
                rms_unity[d]
            );
        }
    }
    // |χ|² ≤ 1 at every frequency: the modal loads of the vertical and torsional modes lie
    // below their unity-admittance values everywhere.
    let sq: Vec<Vec<f64>> = serde_json::from_value(v["load_spectra"].clone()).unwrap();
    let sq1: Vec<Vec<f64>> = serde_json::from_value(v["load_spectra_unity"].clone()).unwrap();
    for i in 1..3 {
        assert!(
            sq[i]
                .iter()
                .zip(&sq1[i])
                .all(|(a, b)| *a <= b * (1.0 + 1e-12) && *a >= 0.0),
            "mode {i}"
        );
        assert!(
            sq[i].iter().zip(&sq1[i]).any(|(a, b)| *a < 0.5 * b),
            "mode {i}: no reduction"
        );
    }
    // Unity admittance and the lesson with unity chosen are the same run.
    let u = lessons::buffeting(&SpanParams {
        admittance: AdmittanceChoice::Unity,
        ..Default::default()
    })
    .unwrap();
    let a: Vec<f64> = serde_json::from_value(u["rms"].clone()).unwrap();
    let b: Vec<f64> = serde_json::from_value(v["rms_unity"].clone()).unwrap();
    for d in 0..3 {
        assert!(
            (a[d] - b[d]).abs() <= 1e-9 * a[d],
            "dof {d}: {} vs {}",
            a[d],
            b[d]
        );
    }
    // The unity spectra integrate to the unity RMS too.
    let gu: Vec<f64> = serde_json::from_value(v["grid_unity_hz"].clone()).unwrap();
    let su: Vec<Vec<f64>> = serde_json::from_value(v["spectra_unity"].clone()).unwrap();
    let var: f64 = gu
        .windows(2)
        .zip(su[1].windows(2))
        .map(|(x, y)| 0.5 * (y[0] + y[1]) * (x[1] - x[0]))
        .sum();
    assert!((var.sqrt() - b[1]).abs() <= 0.01 * b[1]);
}

#[test]
fn record_running_rms_ends_inside_its_band() {
    let p = lessons::RecordParams {
        span: SpanParams {
            lateral_mode: false,
            ..Default::default()
        },
        seed: 7,
        record_s: 600.0,
    };
    let v = lessons::record(&p).unwrap();
    for d in ["eta", "theta"] {
        let run = v[d]["running_rms"].as_array().unwrap();
        let last = run.last().unwrap()[1].as_f64().unwrap();
        let band = v[d]["band"].as_array().unwrap().last().unwrap().clone();
        let (lo, hi) = (band[1].as_f64().unwrap(), band[3].as_f64().unwrap());
        // A 95 % band: a single seed may fall outside; allow a margin of one band width.
        let w = hi - lo;
        assert!(
            last > lo - w && last < hi + w,
            "{d}: {last} vs [{lo}, {hi}]"
        );
        let sigma = v[d]["sigma_fd"].as_f64().unwrap();
        assert!(
            sigma > lo && sigma < hi + w,
            "{d}: σ {sigma} vs band [{lo}, {hi}]"
        );
    }
}

#[test]
fn vortex_lesson_peaks_at_the_strouhal_speed() {
    let v = lessons::vortex(&lessons::VortexParams {
        iu: 0.0,
        damping: [0.0014, 0.0018],
    })
    .unwrap();
    let pts = v["points"].as_array().unwrap();
    let (mut best, mut at) = (0.0, 0.0);
    for p in pts {
        let s = p["heave"]["vortex"].as_f64().unwrap();
        if s > best {
            best = s;
            at = p["speed_m_s"].as_f64().unwrap();
        }
    }
    // Lock-in near U = n h / St, St about 0.1 for the Kärkinen section: U ≈ 7-9 m/s.
    assert!(
        best > 0.0 && at > 5.0 && at < 11.0,
        "peak {best} at {at} m/s"
    );
    // Turbulence lowers the peak (Fig. 19-20).
    let t = lessons::vortex(&lessons::VortexParams {
        iu: 0.08,
        damping: [0.0014, 0.0018],
    })
    .unwrap();
    let best_t = t["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["heave"]["vortex"].as_f64().unwrap())
        .fold(0.0, f64::max);
    assert!(best_t < best, "turbulent {best_t} vs smooth {best}");
}

#[test]
fn identification_recovers_the_truth_without_noise() {
    let p = lessons::IdentifyParams {
        speed_m_s: 4.0,
        snr_db: None,
        seed: 1,
        record_s: 8.0,
        simulator: "state_space".into(),
    };
    let v = lessons::identify(&p).unwrap();
    let id: Vec<f64> = serde_json::from_value(v["identified"].clone()).unwrap();
    let tr: Vec<f64> = serde_json::from_value(v["truth"].clone()).unwrap();
    let scale = tr.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    for k in 0..8 {
        assert!(
            (id[k] - tr[k]).abs() <= 0.05 * scale,
            "{k}: {} vs {}",
            id[k],
            tr[k]
        );
    }
}
