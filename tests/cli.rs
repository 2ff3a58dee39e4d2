//! The command line as a user meets it.

use std::process::Command;

fn spanwind(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_spanwind"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn wind_json_has_the_documented_keys() {
    let o = spanwind(&[
        "wind",
        "--z0",
        "0.05",
        "--height",
        "20",
        "--speed",
        "15",
        "--latitude",
        "62.1",
        "--frequency",
        "0.4646",
        "--json",
    ]);
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in [
        "ustar",
        "boundary_layer_height",
        "iu",
        "iw",
        "xlu",
        "xlw",
        "ylu",
        "zlu",
        "ylw",
        "zlw",
        "suu",
        "sww",
        "suw",
    ] {
        assert!(v[k].is_number(), "key {k} in {v}");
    }
    // Eq. 23 by hand: u* = κ (U − 34.5 f z/κ)/ln(z/z0).
    let f = 2.0 * 72.9e-6 * 62.1f64.to_radians().sin();
    let us = 0.4 * (15.0 - 34.5 * f * 20.0 / 0.4) / (20.0f64 / 0.05).ln();
    assert!((v["ustar"].as_f64().unwrap() - us).abs() < 1e-12);
}

#[test]
fn wind_rejects_bad_arguments_with_a_message() {
    let o = spanwind(&[
        "wind",
        "--z0=-1",
        "--height",
        "20",
        "--speed",
        "15",
        "--latitude",
        "62",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--z0: -1 is out of range"));
}

#[test]
fn check_accepts_the_bundled_case_and_rejects_a_missing_one() {
    let o = spanwind(&["check", "data/suspension-12-modes/case.toml"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("0.27840 Hz") && out.contains("torsion"));
    let o = spanwind(&["check", "no/such/case.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr)
        .contains("no/such/case.toml: file: does not exist; expected a TOML case file"));
}

#[test]
fn help_is_complete() {
    let o = spanwind(&["--help"]);
    let h = String::from_utf8_lossy(&o.stdout);
    assert!(h.contains("wind") && h.contains("check"));
    for sub in [
        "wind", "check", "run", "flutter", "viv", "synth", "verify", "rig", "identify",
    ] {
        let o = spanwind(&[sub, "--help"]);
        assert!(o.status.success());
        assert!(String::from_utf8_lossy(&o.stdout).len() > 200);
    }
}

#[test]
fn run_writes_the_documented_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = spanwind(&[
        "run",
        "data/flat-plate/case.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "summary.json",
        "rms.csv",
        "static.csv",
        "modes.csv",
        "spectra.csv",
        "rms_vs_speed.png",
        "peak_vs_speed.png",
        "modes_frequency.png",
        "modes_damping.png",
        "spectra_near_flutter.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert!(v["flutter"]["speed_m_s"].is_number());
    assert_eq!(v["flutter"]["mode"], 2);
    assert!(v["flutter"]["method"]["pk_eigen"]["speed_m_s"].is_number());
    assert!(v["flutter"]["method"]["spectral_peak"]["speed_m_s"].is_number());
    let s0 = &v["speeds"][0];
    for k in [
        "speed_m_s",
        "stable",
        "static_response",
        "nodes",
        "modal_correlation",
        "inwind_frequency_hz",
        "inwind_damping",
    ] {
        assert!(!s0[k].is_null(), "key {k}");
    }
    assert!(s0["nodes"][0]["eta"]["rms"][0].as_f64().unwrap() > 0.0);
    // No NaN anywhere in the CSV tables.
    for f in ["rms.csv", "static.csv", "modes.csv"] {
        assert!(
            !std::fs::read_to_string(out.join(f))
                .unwrap()
                .to_lowercase()
                .contains("nan"),
            "{f}"
        );
    }
}

#[test]
fn flutter_json_has_the_documented_keys() {
    let o = spanwind(&["flutter", "data/flat-plate/case.toml", "--json"]);
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in ["speed_m_s", "frequency_hz", "mode", "method", "modes"] {
        assert!(!v[k].is_null(), "key {k}");
    }
    assert_eq!(v["modes"].as_array().unwrap().len(), 2);
    assert!(v["modes"][1]["damping_ratio"].as_array().unwrap().len() > 3);
}

#[test]
fn run_and_flutter_reject_bad_input_with_located_messages() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let o = spanwind(&[
        "run",
        "data/flat-plate/case.toml",
        "--out",
        out.to_str().unwrap(),
        "--grid-refine",
        "0",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--grid-refine: 0 is out of range"));
    assert!(!out.join("summary.json").exists(), "no output on bad input");
    let bad = dir.path().join("bad.toml");
    std::fs::copy(
        "data/flat-plate/section.csv",
        dir.path().join("section.csv"),
    )
    .unwrap();
    let text = std::fs::read_to_string("data/flat-plate/case.toml")
        .unwrap()
        .replace("width_m = 30.0", "width_m = -30.0");
    std::fs::write(&bad, text).unwrap();
    let o = spanwind(&["flutter", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("bad.toml: members[0].width_m: -30 is out of range"),
        "{err}"
    );
    let o = spanwind(&["flutter", "data/flat-plate/case.toml", "--pk-step=-1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--pk-step: -1 is out of range"));
}

#[test]
fn viv_writes_its_outputs_and_rejects_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let o = spanwind(&[
        "viv",
        "data/karkinen-section/section.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "viv.csv",
        "viv.json",
        "rms_vs_speed.png",
        "peak_factors.png",
        "exciting_coefficients.png",
        "signature_spectra.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("viv.json")).unwrap()).unwrap();
    let pts = j["points"].as_array().unwrap();
    assert!(pts
        .iter()
        .all(|p| p["heave"]["converged"].as_bool() == Some(true)));
    // The two stable solutions of the heave lock-in are reported, not hidden.
    assert!(!j["warnings"].as_array().unwrap().is_empty());
    // Bad input: a located message and exit code 2.
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "speeds_m_s = \"1:5:1\"\n[section]\npreset = \"karkinen\"\n[viv]\ndelta0 = [0.08]\nbranch = \"middle\"\n").unwrap();
    let o = spanwind(&["viv", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("viv.delta0") && e.contains("viv.branch"), "{e}");
}

#[test]
fn synth_writes_the_field_and_its_header_and_checks_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("f.bin");
    let o = spanwind(&[
        "synth",
        "data/karkinen-viv/case.toml",
        "--speed",
        "15",
        "--duration",
        "300",
        "--dt",
        "0.2",
        "--seed",
        "5",
        "--format",
        "bin",
        "--out",
        out.to_str().unwrap(),
        "--check",
    ]);
    assert!(
        o.status.code() == Some(0) || o.status.code() == Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("variance of u") && text.contains("co-coherence"),
        "{text}"
    );
    let b = std::fs::read(&out).unwrap();
    assert_eq!(&b[0..4], b"SPWF");
    let points = u32::from_le_bytes(b[8..12].try_into().unwrap()) as usize;
    let steps = u32::from_le_bytes(b[12..16].try_into().unwrap()) as usize;
    assert_eq!((points, steps), (49, 1500));
    assert_eq!(b.len(), 32 + 8 * points + 2 * 4 * points * steps);
    let seed = u64::from_le_bytes(b[24..32].try_into().unwrap());
    assert_eq!(seed, 5);
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("f.bin.json")).unwrap())
            .unwrap();
    assert_eq!(meta["report"]["seed"], 5);
    assert_eq!(meta["report"]["path"], "markov");
    // CSV: a header and one row per step.
    let csv = dir.path().join("f.csv");
    let o = spanwind(&[
        "synth",
        "data/karkinen-viv/case.toml",
        "--speed",
        "15",
        "--duration",
        "60",
        "--dt",
        "0.5",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let t = std::fs::read_to_string(&csv).unwrap();
    assert!(t.starts_with("time_s,u_1,"));
    assert_eq!(t.lines().count(), 1 + 120);
    // Bad input: exit 2, a located message, no output file.
    let bad = dir.path().join("bad.csv");
    let o = spanwind(&[
        "synth",
        "data/karkinen-viv/case.toml",
        "--speed",
        "-3",
        "--out",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--speed"));
    assert!(!bad.exists());
}

#[test]
fn verify_writes_its_report_with_verdicts() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v");
    let o = spanwind(&[
        "verify",
        "data/flat-plate/case.toml",
        "--speeds",
        "40",
        "--seeds",
        "4",
        "--record",
        "300",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        o.status.code() == Some(0) || o.status.code() == Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let md = std::fs::read_to_string(out.join("verify.md")).unwrap();
    assert!(
        md.contains("(a) Buffeting RMS")
            && md.contains("(b) Flutter onset")
            && md.contains("Overall")
    );
    assert!(out.join("verify.json").is_file() && out.join("flutter_decays.png").is_file());
    let o = spanwind(&[
        "verify",
        "data/flat-plate/case.toml",
        "--speeds",
        "x:y",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--speeds"));
}

#[test]
fn verify_runs_the_vortex_check_on_its_own() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v");
    let o = spanwind(&[
        "verify",
        "data/karkinen-viv/case.toml",
        "--checks",
        "vortex",
        "--seeds",
        "2",
        "--vortex-speeds",
        "9,15",
        "--vortex-record",
        "1200",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        o.status.code() == Some(0) || o.status.code() == Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let md = std::fs::read_to_string(out.join("verify.md")).unwrap();
    assert!(
        md.contains("(c) Vortex lock-in")
            && md.contains("| 9.00 | 1 |")
            && md.contains("| 15.00 | 2 |")
    );
    assert!(md.contains("(a) Buffeting RMS\n\nNot asked for"));
    assert!(out.join("vortex_check.png").is_file() && out.join("vortex_running.png").is_file());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("verify.json")).unwrap()).unwrap();
    assert_eq!(v["vortex"]["checks"].as_array().unwrap().len(), 2);
    // Buffeting without speeds, and an unknown check, are input errors.
    let o = spanwind(&[
        "verify",
        "data/karkinen-viv/case.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--speeds"));
    let o = spanwind(&[
        "verify",
        "data/karkinen-viv/case.toml",
        "--checks",
        "vortx",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn rig_records_and_identify_reads_them_back() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    let o = spanwind(&[
        "rig",
        "data/karkinen-rig/rig.toml",
        "--speeds",
        "10,20",
        "--repeats",
        "2",
        "--record",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // The records (and the folder's hidden lock and manifest of `rig`'s outputs).
    let records = || {
        std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| {
                p.file_name()
                    .unwrap()
                    .to_string_lossy()
                    .starts_with("record_")
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(records().len(), 4);
    let manifest = std::fs::read_to_string(out.join(".spanwind-rig.outputs")).unwrap();
    assert_eq!(manifest.lines().count(), 4, "{manifest}");
    // No two records share a seed (noise and excitation), across repeats and speeds alike.
    let mut seeds: Vec<u64> = records()
        .into_iter()
        .map(|p| std::fs::read_to_string(p).unwrap())
        .map(|t| {
            let at = t
                .find("\"seed\":")
                .expect("a seed in the record's metadata")
                + 7;
            let digits: String = t[at..]
                .chars()
                .skip_while(|c| *c == ' ')
                .take_while(|c| c.is_ascii_digit())
                .collect();
            digits.parse().unwrap()
        })
        .collect();
    seeds.sort_unstable();
    seeds.dedup();
    assert_eq!(seeds.len(), 4, "{seeds:?}");
    let o = spanwind(&["identify", out.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("H1* (true)"));
    for f in [
        "identified.csv",
        "derivatives.csv",
        "identify.json",
        "derivatives_h.png",
        "derivatives_a.png",
        "damping.png",
        "fit_heave.png",
        "fit_torsion.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let d = std::fs::read_to_string(out.join("derivatives.csv")).unwrap();
    assert_eq!(d.lines().count(), 3);
    // Bad inputs: an unknown rig field, and a folder with no records.
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "preset = \"karkinen\"\n[rig]\nmass = 3\n").unwrap();
    let o = spanwind(&[
        "rig",
        bad.to_str().unwrap(),
        "--speeds",
        "10",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("bad.toml"));
    let o = spanwind(&["identify", dir.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no record_*.csv"));
}

#[test]
fn rig_takes_a_derivative_table_or_a_rational_fit() {
    let dir = tempfile::tempdir().unwrap();
    let csv_of = |name: &str| {
        std::fs::read_to_string(dir.path().join(name).join("derivatives.csv")).unwrap()
    };
    let col = |text: &str, name: &str| -> Vec<f64> {
        let mut l = text.lines();
        let head: Vec<&str> = l.next().unwrap().split(',').collect();
        let i = head.iter().position(|h| *h == name).unwrap();
        l.map(|r| r.split(',').nth(i).unwrap().parse().unwrap())
            .collect()
    };
    // The bundled box-girder table.
    let out = dir.path().join("box");
    let o = spanwind(&[
        "rig",
        "data/box-girder-section/rig.toml",
        "--speeds",
        "20",
        "--repeats",
        "1",
        "--record",
        "4",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(
        spanwind(&["identify", out.to_str().unwrap()]).status.code(),
        Some(0)
    );
    let t = csv_of("box");
    // The box girder's H2* at U/(nB) ≈ 3 is small (|H2*| < 0.1; the flat plate's is below
    // −1 there: SPEC-NOTES §3), and it is recovered.
    let (h2, h2t) = (col(&t, "H2_mean")[0], col(&t, "H2_true")[0]);
    assert!(
        h2t.abs() < 0.1 && (h2 - h2t).abs() < 0.01 * h2t.abs() + 1e-3,
        "{h2} vs {h2t}"
    );
    // A rational fit of the flat plate: its truth is the plate's within the fit error.
    let rfa = dir.path().join("rfa.toml");
    std::fs::write(
        &rfa,
        "preset = \"karkinen\"\n[flutter]\nsource = \"rational_fit\"\nlags = 3\n",
    )
    .unwrap();
    let plate = dir.path().join("plate.toml");
    std::fs::write(&plate, "preset = \"karkinen\"\n").unwrap();
    for (f, name) in [(&rfa, "r"), (&plate, "p")] {
        let out = dir.path().join(name);
        let o = spanwind(&[
            "rig",
            f.to_str().unwrap(),
            "--speeds",
            "30",
            "--repeats",
            "1",
            "--record",
            "3",
            "--simulator",
            "state-space",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert_eq!(
            spanwind(&["identify", out.to_str().unwrap()]).status.code(),
            Some(0)
        );
    }
    let (r, p) = (csv_of("r"), csv_of("p"));
    for n in ["H1", "H3", "A1", "A3"] {
        let (a, b) = (
            col(&r, &format!("{n}_true"))[0],
            col(&p, &format!("{n}_true"))[0],
        );
        assert!((a - b).abs() < 0.01 * b.abs(), "{n}: fit {a} vs plate {b}");
    }
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        "preset = \"karkinen\"\n[flutter]\nsource = \"tabel\"\n",
    )
    .unwrap();
    let o = spanwind(&[
        "rig",
        bad.to_str().unwrap(),
        "--speeds",
        "10",
        "--out",
        dir.path().join("x").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("flutter.source"));
}

#[test]
fn validate_lists_runs_and_rejects_unknown_campaigns() {
    // Every campaign has its folder and README.
    for e in spanwind::campaign::all() {
        assert!(
            std::path::Path::new("validation")
                .join(e.name)
                .join("README.md")
                .is_file(),
            "validation/{}/README.md",
            e.name
        );
    }
    let o = spanwind(&["validate", "--list"]);
    assert_eq!(o.status.code(), Some(0));
    let list = String::from_utf8_lossy(&o.stdout).to_string();
    for n in [
        "flat-plate",
        "typical-section",
        "table3-wind",
        "karkinen-viv",
        "synthesis",
        "identifier",
        "thesis-bridges",
        "timedomain-12-modes",
        "timedomain-12-modes-uniform",
    ] {
        assert!(list.contains(n), "{n}");
        assert!(
            std::path::Path::new("validation")
                .join(n)
                .join("README.md")
                .is_file(),
            "validation/{n}/README.md"
        );
    }
    let dir = tempfile::tempdir().unwrap();
    for case in [
        "data/karkinen-bridge/case.toml",
        "data/raippaluoto-bridge/case.toml",
        "data/typical-section/case.toml",
    ] {
        assert_eq!(spanwind(&["check", case]).status.code(), Some(0), "{case}");
    }
    let o = spanwind(&[
        "validate",
        "flat-plate",
        "typical-section",
        "table3-wind",
        "karkinen-viv",
        "thesis-bridges",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("overall: pass"));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("validate.json")).unwrap())
            .unwrap();
    assert_eq!(j.as_array().unwrap().len(), 5);
    let o = spanwind(&["validate", "flat-plates"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown campaign"));
}

#[test]
fn a_closed_pipe_ends_quietly() {
    // `spanwind check CASE | head -0`: the reader is gone before the first line is written.
    for args in [
        vec!["check", "data/suspension-12-modes/case.toml"],
        vec!["flutter", "data/flat-plate/case.toml", "--pk-only"],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_spanwind"))
            .args(&args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn negative_flag_values_are_values_and_southern_sites_work() {
    let o = spanwind(&[
        "wind",
        "--z0",
        "0.05",
        "--height",
        "20",
        "--speed",
        "15",
        "--latitude",
        "-33.9",
        "--json",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let n: serde_json::Value = serde_json::from_slice(
        &spanwind(&[
            "wind",
            "--z0",
            "0.05",
            "--height",
            "20",
            "--speed",
            "15",
            "--latitude",
            "33.9",
            "--json",
        ])
        .stdout,
    )
    .unwrap();
    assert_eq!(s["boundary_layer_height"], n["boundary_layer_height"]);
    // A negative step is a value out of range, named with its flag.
    let o = spanwind(&["flutter", "data/flat-plate/case.toml", "--pk-step", "-1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--pk-step: -1 is out of range"));
}

#[test]
fn size_guards_refuse_before_allocating() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("f.csv");
    let o = spanwind(&[
        "synth",
        "data/flat-plate/case.toml",
        "--speed",
        "20",
        "--duration",
        "5e6",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("--duration/--dt") && e.contains("GiB") && e.contains("--max-memory"),
        "{e}"
    );
    assert!(!out.exists());
    let o = spanwind(&[
        "verify",
        "data/flat-plate/case.toml",
        "--speeds",
        "20",
        "--seeds",
        "1",
        "--out",
        dir.path().join("v").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--seeds: 1 is out of range"));
}

#[test]
fn runs_with_nothing_to_plot_succeed_and_skip_the_charts() {
    let dir = tempfile::tempdir().unwrap();
    // Every speed above the flat plate's flutter speed (75.5 m/s): no buffeting to chart.
    std::fs::copy(
        "data/flat-plate/section.csv",
        dir.path().join("section.csv"),
    )
    .unwrap();
    let text = std::fs::read_to_string("data/flat-plate/case.toml")
        .unwrap()
        .replace("wind_speeds = \"10:90:5\"", "wind_speeds = \"80:90:5\"");
    let case = dir.path().join("case.toml");
    std::fs::write(&case, text).unwrap();
    let out = dir.path().join("out");
    let o = spanwind(&[
        "run",
        case.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(err.contains("chart skipped"), "{err}");
    assert!(out.join("summary.json").exists() && !out.join("INCOMPLETE").exists());
    assert!(!out.join("rms_vs_speed.png").exists());
    // A section model at one speed.
    let one = dir.path().join("one.toml");
    let sec = std::fs::read_to_string("data/karkinen-section/section.toml").unwrap();
    let sec: String = sec
        .lines()
        .map(|l| {
            if l.starts_with("speeds_m_s") {
                "speeds_m_s = [10.0]"
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(&one, sec).unwrap();
    let o = spanwind(&[
        "viv",
        one.to_str().unwrap(),
        "--out",
        dir.path().join("v").to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// `spanwind demo` without a built page, or on a privileged port, is bad input (exit 2) with
/// the flag named and what is expected; it never starts a server then.
#[test]
fn demo_refuses_a_missing_page_and_a_privileged_port() {
    let dir = tempfile::tempdir().unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_spanwind"))
        .args(["demo", "--dir"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--dir") && err.contains("web/build.sh"),
        "{err}"
    );
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_spanwind"))
        .args(["demo", "--port", "80"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--port") && err.contains("1024"), "{err}");
}

#[test]
fn verify_resolve_prints_its_choice_and_refuses_past_its_limits_without_an_output_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v");
    let run = |extra: &[&str]| {
        let mut a = vec![
            "verify",
            "data/flat-plate/case.toml",
            "--speeds",
            "40",
            "--checks",
            "buffeting",
            "--out",
            out.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        spanwind(&a)
    };
    // Past the time guard: exit 2, the numbers, no folder.
    let o = run(&["--resolve", "0.1%", "--max-minutes", "0.01"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--resolve") && err.contains("above the limit of"),
        "{err}"
    );
    assert!(!out.exists());
    // A resolution that is not one.
    for bad in ["7", "abc", "0%", "-2%"] {
        let flag = format!("--resolve={bad}");
        let o = run(&[flag.as_str()]);
        assert_eq!(o.status.code(), Some(2), "{bad}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("--resolve"),
            "{bad}"
        );
    }
    // --seeds and --resolve together are refused by the parser.
    assert_eq!(
        run(&["--resolve", "2%", "--seeds", "4"]).status.code(),
        Some(2)
    );
    // A coarse resolution runs, says what it chose, and every judged line reaches it.
    let o = run(&["--resolve", "20%"]);
    let text = String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.code() == Some(0) || o.status.code() == Some(1),
        "{text}"
    );
    assert!(text.contains("seeds × records of"), "{text}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("verify.json")).unwrap()).unwrap();
    assert!((v["resolve"]["target"].as_f64().unwrap() - 0.2).abs() < 1e-12);
    for line in v["buffeting"].as_array().unwrap() {
        assert!(
            line["resolution"].as_f64().unwrap() <= 0.2 + 1e-12,
            "{line}"
        );
    }
}
