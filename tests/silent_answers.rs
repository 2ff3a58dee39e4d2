//! Inputs that once gave a plausible-looking wrong answer with exit 0: each is now an error
//! naming the field and what is expected, or an explicit choice among the case's warnings.
//! Every test here failed before its fix (the value it checks was accepted silently).

use spanwind::case;
use spanwind::freq::sweep::{flutter, SweepOptions};
use std::fs;
use std::path::{Path, PathBuf};

/// A straight deck of `n` nodes along x (ids 1..n, 20 m apart at z = 50 m), two modes (a
/// vertical and a torsional half-sine), flat-plate derivatives.
fn deck_case(n: usize) -> (String, String) {
    let mut csv =
        String::from("node,x,y,z,mode1_xi,mode1_eta,mode1_theta,mode2_xi,mode2_eta,mode2_theta\n");
    for k in 0..n {
        let s = (std::f64::consts::PI * (k as f64 + 0.5) / n as f64).sin();
        csv += &format!("{},{},0,50,0,{s},0,0,0,{s}\n", k + 1, 20.0 * k as f64);
    }
    let toml = format!(
        r#"title = "test deck"
[site]
latitude_deg = 60.0
reference_height_m = 50.0
wind_along = "y"
uw_cospectrum = "none"
[site.turbulence]
model = "von_karman"
iu = 0.05
iw = 0.025
xlu_m = 100.0
xlw_m = 10.0
[site.coherence]
model = "exponential"
cu = [0.0, 10.0, 10.0]
cw = [0.0, 8.0, 8.0]
[nodes]
file = "shapes.csv"
[[members]]
kind = "deck"
node_range = [1, {n}]
width_m = 30.0
mass_kg_m = 20000.0
inertia_kg_m2_m = 2.5e6
[members.coefficients]
cd = 0.1
dcd = 0.0
cl = 0.0
dcl = 6.283185307179586
cm = 0.0
dcm = 1.5707963267948966
[members.flutter]
source = "flat_plate"
[modes]
shapes = "shapes.csv"
frequencies_hz = [0.15, 0.30]
damping_ratio = 0.005
modal_mass = "from-members"
[analysis]
wind_speeds = "20:60:20"
frequency_max_hz = 1.0
output_nodes = [1]
"#
    );
    (toml, csv)
}

/// The shapes of [`deck_case`] with a third mode, purely along-wind (ξ = 1 at every node).
fn with_lateral_mode(csv: &str) -> String {
    let mut out = String::new();
    for (k, line) in csv.lines().enumerate() {
        out += line;
        out += if k == 0 {
            ",mode3_xi,mode3_eta,mode3_theta\n"
        } else {
            ",1,0,0\n"
        };
    }
    out
}

fn write(dir: &Path, toml: &str, csv: &str) -> PathBuf {
    fs::write(dir.join("shapes.csv"), csv).unwrap();
    let p = dir.join("case.toml");
    fs::write(&p, toml).unwrap();
    p
}

fn load(toml: &str, csv: &str) -> Result<case::Case, Vec<String>> {
    let dir = tempfile::tempdir().unwrap();
    case::load(&write(dir.path(), toml, csv)).map_err(|e| {
        e.problems
            .iter()
            .map(|p| format!("{}: {}", p.field, p.message))
            .collect()
    })
}

fn errors(toml: &str, csv: &str) -> Vec<String> {
    match load(toml, csv) {
        Ok(_) => panic!("accepted:\n{toml}"),
        Err(e) => e,
    }
}

fn assert_has(list: &[String], needle: &str) {
    assert!(
        list.iter().any(|e| e.contains(needle)),
        "no '{needle}' in {list:#?}"
    );
}

#[test]
fn the_base_case_loads_without_warnings() {
    let (t, c) = deck_case(11);
    let case = load(&t, &c).unwrap();
    assert_eq!(case.model.members[0].nodes.len(), 11);
    assert!(
        case::warnings(&case).is_empty(),
        "{:?}",
        case::warnings(&case)
    );
}

#[test]
fn a_node_range_past_the_last_node_is_an_error_not_a_shorter_member() {
    let (t, c) = deck_case(11);
    let e = errors(
        &t.replace("node_range = [1, 11]", "node_range = [5, 99]"),
        &c,
    );
    assert_has(&e, "members[0].node_range: [5, 99]: node 99 is not defined");
    assert_has(&e, "they run from 1 to 11");
    let e = errors(
        &t.replace("node_range = [1, 11]", "node_range = [0, 11]"),
        &c,
    );
    assert_has(&e, "node 0 is not defined");
}

#[test]
fn a_shape_file_with_modes_the_case_does_not_list_is_an_error_or_a_stated_selection() {
    let (t, c) = deck_case(5);
    // A third mode in the file, two frequencies in the case.
    let csv = with_lateral_mode(&c);
    let e = errors(&t, &csv);
    assert_has(
        &e,
        "column mode3_xi: the shapes hold mode 3 that the case does not list (it lists 2 modes)",
    );
    assert_has(&e, "modes.select");
    // Naming the modes to use is the stated choice.
    let chosen = t.replace(
        "damping_ratio = 0.005",
        "damping_ratio = 0.005\nselect = [1, 2]",
    );
    assert_eq!(load(&chosen, &csv).unwrap().model.modes.len(), 2);
}

#[test]
fn missing_deck_coefficients_are_named_among_the_warnings() {
    let (t, c) = deck_case(5);
    let none = t.replace(
        "[members.coefficients]\ncd = 0.1\ndcd = 0.0\ncl = 0.0\ndcl = 6.283185307179586\ncm = 0.0\ndcm = 1.5707963267948966\n",
        "",
    );
    assert_ne!(none, t);
    let w = case::warnings(&load(&none, &c).unwrap());
    assert_has(
        &w,
        "members[0].coefficients: no static coefficients given: all six are taken as 0",
    );
    let no_dcl = t.replace("dcl = 6.283185307179586\n", "");
    let w = case::warnings(&load(&no_dcl, &c).unwrap());
    assert_has(&w, "members[0].coefficients: dcl not given, taken as 0");
    assert_eq!(w.len(), 1, "{w:?}");
}

#[test]
fn unknown_derivative_columns_are_errors() {
    let (t, c) = deck_case(5);
    let dir = tempfile::tempdir().unwrap();
    let mut head = String::from("reduced_velocity");
    for g in ["P", "H", "A"] {
        for i in 1..=6 {
            head += &format!(",{g}{i}");
        }
    }
    let row = |u: f64| format!("{u}{}\n", ",0.1".repeat(18));
    fs::write(
        dir.path().join("fd.csv"),
        format!(
            "{head},h1\n{}{}",
            row(2.0).trim_end().to_owned() + ",5\n",
            row(8.0).trim_end().to_owned() + ",5\n"
        ),
    )
    .unwrap();
    let tt = t.replace(
        "source = \"flat_plate\"",
        "source = \"table\"\nfile = \"fd.csv\"",
    );
    let p = write(dir.path(), &tt, &c);
    let e = case::load(&p).unwrap_err().to_string();
    assert!(
        e.contains("column h1: unknown column h1; expected only reduced_velocity, P1..P6"),
        "{e}"
    );
}

#[test]
fn a_node_below_the_ground_is_an_error() {
    let (t, c) = deck_case(5);
    let e = errors(
        &t.replace(
            "wind_along = \"y\"",
            "wind_along = \"y\"\nground_z_m = 93.0",
        ),
        &c,
    );
    assert_has(&e, "members[0].nodes: node 1 is 43 m below the ground (z = 50 m, site.ground_z_m = 93 m) and 4 more");
}

#[test]
fn a_frequency_range_that_stops_below_a_mode_is_an_error() {
    let (t, c) = deck_case(5);
    let e = errors(
        &t.replace("frequency_max_hz = 1.0", "frequency_max_hz = 0.2"),
        &c,
    );
    assert_has(
        &e,
        "analysis.frequency_max_hz: 0.2 Hz is not above the modes: mode 2 is at 0.3 Hz",
    );
    // 1.1 × the highest mode is enough.
    load(
        &t.replace("frequency_max_hz = 1.0", "frequency_max_hz = 0.33"),
        &c,
    )
    .unwrap();
}

#[test]
fn negative_deck_drag_and_a_member_that_folds_back_are_errors() {
    let (t, c) = deck_case(5);
    let e = errors(&t.replace("cd = 0.1", "cd = -0.1"), &c);
    assert_has(
        &e,
        "members[0].coefficients.cd: drag coefficient -0.1; expected C_D ≥ 0",
    );
    // Node 4 placed back between 2 and 3: the deck runs 1 → 3, back to 4, on to 5.
    let folded = c.replace("\n4,60,", "\n4,30,");
    assert_ne!(folded, c);
    let e = errors(&t, &folded);
    assert_has(
        &e,
        "members[0].nodes: the member turns back on itself at node 3",
    );
}

#[test]
fn a_neutral_mode_at_zero_damping_is_no_flutter_onset() {
    // Zero structural damping, no drag, and a lateral mode with no aerodynamic damping at all:
    // its ζ sits at 0 within round-off. The onset is the flat plate's coupled one, which the
    // spectral-peak search (an independent method) finds too.
    let (t, c) = deck_case(2);
    let t = t
        .replace("cd = 0.1", "cd = 0.0")
        .replace("damping_ratio = 0.005", "damping_ratio = 0.0")
        .replace(
            "frequencies_hz = [0.15, 0.30]",
            "frequencies_hz = [0.15, 0.30, 0.1]",
        )
        .replace("wind_speeds = \"20:60:20\"", "wind_speeds = \"10:90:5\"");
    let csv = with_lateral_mode(&c);
    let case = load(&t, &csv).unwrap();
    let (_, fl) = flutter(&case, &SweepOptions::default(), |_, _, _| ());
    let pk = fl.method.pk_eigen.expect("p-k onset");
    let sp = fl.method.spectral_peak.expect("spectral-peak onset");
    assert!(
        pk.speed_m_s > 50.0,
        "p-k onset at {} m/s (mode {})",
        pk.speed_m_s,
        pk.mode
    );
    assert_ne!(pk.mode, 3);
    assert!((pk.speed_m_s - sp.speed_m_s).abs() < 1e-3 * sp.speed_m_s);
    assert!(fl.warnings.is_empty(), "{:?}", fl.warnings);
}

fn spanwind(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_spanwind"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

/// Exit 0, or the run's stderr in the failure.
fn assert_ok(o: &std::process::Output) {
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The record's lines with the two acceleration columns (names and values) swapped.
fn swap_channels(text: &str) -> String {
    text.lines()
        .enumerate()
        .map(|(k, l)| {
            if k < 2 {
                return l.to_string();
            }
            let c: Vec<&str> = l.split(',').collect();
            format!("{},{},{}", c[0], c[2], c[1])
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

#[test]
fn record_channels_are_read_by_name_and_their_metadata_checked() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a");
    let o = spanwind(&[
        "rig",
        "data/karkinen-rig/rig.toml",
        "--speeds",
        "10",
        "--repeats",
        "1",
        "--record",
        "3",
        "--out",
        a.to_str().unwrap(),
    ]);
    assert_ok(&o);
    let name = fs::read_dir(&a)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .find(|n| n.to_string_lossy().starts_with("record_"))
        .unwrap();
    let text = fs::read_to_string(a.join(&name)).unwrap();
    // The same record with its columns in the other order, correctly labelled.
    let b = dir.path().join("b");
    fs::create_dir(&b).unwrap();
    fs::write(b.join(&name), swap_channels(&text)).unwrap();
    for d in [&a, &b] {
        let o = spanwind(&["identify", d.to_str().unwrap()]);
        assert_ok(&o);
    }
    let da = fs::read_to_string(a.join("derivatives.csv")).unwrap();
    let db = fs::read_to_string(b.join("derivatives.csv")).unwrap();
    assert_eq!(
        da, db,
        "swapped, labelled columns must identify the same derivatives"
    );
    // A misnamed column and an absurd metadata frequency are refused, located.
    let c = dir.path().join("c");
    fs::create_dir(&c).unwrap();
    let bad = |t: String| {
        fs::write(c.join(&name), t).unwrap();
        let o = spanwind(&["identify", c.to_str().unwrap()]);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{}",
            String::from_utf8_lossy(&o.stdout)
        );
        String::from_utf8_lossy(&o.stderr).to_string()
    };
    let e = bad(text.replacen("acc_leeward_m_s2", "acc_lee", 1));
    assert!(
        e.contains("line 3") && e.contains("no column acc_leeward_m_s2"),
        "{e}"
    );
    let at = text.find("\"frequency_hz\":[").unwrap() + 16;
    let e = bad(format!(
        "{}1e20,{}",
        &text[..at],
        &text[at..].split_once(',').unwrap().1
    ));
    assert!(
        e.contains("line 2") && e.contains("frequency_hz[0]: 1e20 is out of range"),
        "{e}"
    );
    // A rig sampled below 4 × its torsion frequency (12.9 Hz) is refused before any record.
    let rig = dir.path().join("slow.toml");
    fs::write(
        &rig,
        fs::read_to_string("data/karkinen-rig/rig.toml")
            .unwrap()
            .replace("sample_rate_hz = 300.0", "sample_rate_hz = 20.0"),
    )
    .unwrap();
    let o = spanwind(&[
        "rig",
        rig.to_str().unwrap(),
        "--speeds",
        "10",
        "--out",
        dir.path().join("d").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("instruments.sample_rate_hz: 20 Hz is too low"),
        "{e}"
    );
    assert!(!dir.path().join("d").exists());
}

#[test]
fn an_output_folder_is_locked_and_a_run_replaces_only_its_own_earlier_files() {
    use spanwind::report::{begin_output, finish_output, write_atomic, ReportError};
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("out");
    let first = begin_output(&d, "spanwind run").unwrap();
    match begin_output(&d, "spanwind verify") {
        Err(e @ ReportError::Busy { .. }) => {
            let m = e.to_string();
            assert!(
                m.contains("another spanwind run (`spanwind run`, process"),
                "{m}"
            );
        }
        other => panic!("a second run got {other:?}"),
    }
    write_atomic(&d.join("a.png"), b"a").unwrap();
    write_atomic(&d.join("b.csv"), b"b").unwrap();
    finish_output(first).unwrap();
    assert!(!d.join("INCOMPLETE").exists());
    fs::write(d.join("notes.txt"), "the user's").unwrap();
    // The next run of the same command starts from a folder without a.png and b.csv, and
    // leaves the user's file and another command's outputs alone.
    let other = begin_output(&d, "spanwind viv").unwrap();
    write_atomic(&d.join("viv.json"), b"v").unwrap();
    finish_output(other).unwrap();
    let again = begin_output(&d, "spanwind run").unwrap();
    assert!(!d.join("a.png").exists() && !d.join("b.csv").exists());
    assert!(d.join("notes.txt").exists() && d.join("viv.json").exists());
    assert!(d.join("INCOMPLETE").exists());
    drop(again);
    // A failed run leaves the marker.
    assert!(d.join("INCOMPLETE").exists());
}

#[test]
fn a_rerun_into_a_used_folder_leaves_no_chart_of_the_earlier_case() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = spanwind(&[
        "run",
        "data/flat-plate/case.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_ok(&o);
    assert!(out.join("spectra_near_flutter.png").is_file());
    // The same plate swept well below flutter: no spectra near flutter to draw.
    let low = dir.path().join("low.toml");
    fs::write(
        &low,
        fs::read_to_string("data/flat-plate/case.toml")
            .unwrap()
            .replace("wind_speeds = \"10:90:5\"", "wind_speeds = \"10:30:10\"")
            .replace(
                "file = \"section.csv\"",
                &format!(
                    "file = \"{}/data/flat-plate/section.csv\"",
                    env!("CARGO_MANIFEST_DIR")
                ),
            )
            .replace(
                "shapes = \"section.csv\"",
                &format!(
                    "shapes = \"{}/data/flat-plate/section.csv\"",
                    env!("CARGO_MANIFEST_DIR")
                ),
            ),
    )
    .unwrap();
    let o = spanwind(&["run", low.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_ok(&o);
    assert!(
        !out.join("spectra_near_flutter.png").exists(),
        "a stale chart of the earlier run"
    );
    assert!(out.join("rms.csv").is_file() && !out.join("INCOMPLETE").exists());
}

#[cfg(target_os = "linux")]
#[test]
fn output_failures_are_said_and_devices_are_never_replaced() {
    use std::process::{Command, Stdio};
    let bin = env!("CARGO_BIN_EXE_spanwind");
    // stdout on a full disk: exit 2 and a message, not a silent success.
    let o = Command::new(bin)
        .args(["check", "data/flat-plate/case.toml"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(fs::File::create("/dev/full").unwrap())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("stdout: cannot write the output"));
    // An error message to an unwritable stderr: the exit code still says 2, no panic (101).
    let o = Command::new(bin)
        .args(["check", "no-such-case.toml"])
        .stderr(fs::File::create("/dev/full").unwrap())
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert_eq!(o.code(), Some(2));
    // synth --out a device is refused before any work, and the device stays a device.
    let o = spanwind(&[
        "synth",
        "data/flat-plate/case.toml",
        "--speed",
        "20",
        "--duration",
        "60",
        "--out",
        "/dev/null",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--out: /dev/null: is a device"));
    assert!(!std::path::Path::new("/dev/null.json").exists());
    assert_eq!(
        spanwind::report::path_kind(std::path::Path::new("/dev/null")),
        spanwind::report::PathKind::CharDevice
    );
    // The library's atomic write goes straight to a device, and says when the device is full.
    spanwind::report::write_atomic(std::path::Path::new("/dev/null"), b"x").unwrap();
    let e = spanwind::report::write_atomic(std::path::Path::new("/dev/full"), b"x").unwrap_err();
    assert!(e.to_string().contains("/dev/full: cannot write"), "{e}");
    assert_eq!(
        spanwind::report::path_kind(std::path::Path::new("/dev/full")),
        spanwind::report::PathKind::CharDevice
    );
    // --plots where no folder can be made: refused before the field is written.
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("f.csv");
    let o = spanwind(&[
        "synth",
        "data/flat-plate/case.toml",
        "--speed",
        "20",
        "--duration",
        "60",
        "--out",
        f.to_str().unwrap(),
        "--plots",
        "/proc/no/such",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!f.exists());
}

#[cfg(unix)]
#[test]
fn special_files_and_folders_as_inputs_are_named_for_what_they_are() {
    let (t, c) = deck_case(5);
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo.csv");
    assert!(std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    fs::create_dir(dir.path().join("folder.csv")).unwrap();
    for (path, said) in [
        (
            "/dev/zero",
            "is not a regular file (a device, FIFO or socket)",
        ),
        (fifo.to_str().unwrap(), "is not a regular file"),
        ("folder.csv", "is a folder"),
        ("", "empty; expected the name of a CSV file"),
    ] {
        // As the node table and as the derivative table: never read without bound, never
        // "does not exist".
        let nodes = t.replace(
            "[nodes]\nfile = \"shapes.csv\"",
            &format!("[nodes]\nfile = \"{path}\""),
        );
        let e = case::load(&write(dir.path(), &nodes, &c))
            .unwrap_err()
            .to_string();
        assert!(e.contains("nodes.file") && e.contains(said), "{path}: {e}");
        let table = t.replace(
            "source = \"flat_plate\"",
            &format!("source = \"table\"\nfile = \"{path}\""),
        );
        let e = case::load(&write(dir.path(), &table, &c))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("members[0].flutter.file") && e.contains(said),
            "{path}: {e}"
        );
    }
    // The case file itself.
    let e = case::load(Path::new("/dev/zero")).unwrap_err().to_string();
    assert!(e.contains("/dev/zero: file: is not a regular file"), "{e}");
    // A rig file's empty derivative table name, and a VIV curve table that is a folder.
    let rig = dir.path().join("rig.toml");
    fs::write(
        &rig,
        "preset = \"karkinen\"\n[flutter]\nsource = \"table\"\nfile = \"\"\n",
    )
    .unwrap();
    let e = spanwind::rig::file::load_rig(&rig).unwrap_err().to_string();
    assert!(e.contains("flutter.file: empty"), "{e}");
    let sec = fs::read_to_string("data/karkinen-section/section.toml").unwrap();
    let bad = sec.replace("[viv]\n", "[viv]\nc_theta = { table = \"/\" }\n");
    let p = dir.path().join("section.toml");
    fs::write(&p, bad).unwrap();
    let e = match spanwind::case::viv::load_section(&p) {
        Ok(_) => panic!("a folder as a curve table was accepted"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains("c_theta.table: '/' is a folder"), "{e}");
}

#[test]
fn an_empty_or_missing_output_node_list_is_refused_by_the_schema() {
    let (t, c) = deck_case(5);
    let e = errors(&t.replace("output_nodes = [1]", "output_nodes = []"), &c);
    assert_has(
        &e,
        "analysis.output_nodes: empty; expected at least one node id",
    );
    let e = errors(&t.replace("output_nodes = [1]\n", ""), &c);
    assert_has(
        &e,
        "analysis.output_nodes: missing; expected at least one node id",
    );
}

#[test]
fn values_that_gave_absurd_outputs_or_endless_work_are_out_of_range() {
    let (t, c) = deck_case(5);
    for (from, to, said) in [
        ("cu = [0.0, 10.0, 10.0]", "cu = [0.0, 1e300, 10.0]", "site.coherence.cu: [0.0, 1e300, 10.0]; expected three decay coefficients"),
        ("xlu_m = 100.0", "xlu_m = 1e300", "site.turbulence.xlu_m: 1e300 is out of range; expected an integral length scale"),
        ("xlw_m = 10.0", "xlw_m = 1e-300", "site.turbulence.xlw_m: 1e-300 is out of range"),
        ("damping_ratio = 0.005", "damping_ratio = 1e-300", "modes.damping_ratio (mode 1): 1e-300 is out of range; expected 0 or a fraction"),
        (
            "frequency_max_hz = 1.0",
            "frequency_max_hz = 1.0\nfrequency_grid = \"fixed\"\nfrequency_step_hz = 1e-6\nresonance_step_hz = 1e-6",
            "analysis.frequency_step_hz: 1e-6 Hz (resonance_step_hz 1e-6 Hz) gives a fixed grid of about",
        ),
    ] {
        let tt = t.replace(from, to);
        assert_ne!(tt, t, "{from}");
        assert_has(&errors(&tt, &c), said);
    }
    // 0 stays the idealised undamped structure.
    load(
        &t.replace("damping_ratio = 0.005", "damping_ratio = 0.0"),
        &c,
    )
    .unwrap();
    // A VIV section height of 1e300 m.
    let viv = t.replace(
        "[members.flutter]",
        "[members.viv]\npreset = \"karkinen\"\nheight_m = 1e300\n[members.flutter]",
    );
    assert_has(
        &errors(&viv, &c),
        "members[0].viv.height_m: 1e300 is out of range; expected 1e-3 to 100 m",
    );
    // The wind command's frequency.
    let o = spanwind(&[
        "wind",
        "--z0",
        "0.05",
        "--height",
        "50",
        "--speed",
        "30",
        "--latitude",
        "60",
        "--frequency",
        "1e300",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--frequency"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn absurd_shape_cells_repeated_ids_and_huge_mode_tables_are_refused_once_and_quickly() {
    let (t, c) = deck_case(5);
    let huge = c.replacen(
        "\n3,40,0,50,0,1,0,0,0,1\n",
        "\n3,40,0,50,0,1e300,0,0,0,1\n",
        1,
    );
    assert_ne!(huge, c);
    assert_has(
        &errors(&t, &huge),
        "row 4, column mode1_eta: 1e300 is out of range; expected a mode-shape value within ±1e6",
    );
    // A cell that is no number: one message, no false "zero shape" or "modal mass" after it.
    let text = c.replacen("\n3,40,0,50,0,1,0,0,0,1\n", "\n3,40,0,50,0,x,0,0,0,1\n", 1);
    let e = errors(&t, &text);
    assert_eq!(e.len(), 1, "{e:#?}");
    // Every node id the same: one message for the id, not one per repeat.
    let mut same = String::new();
    for (k, line) in c.lines().enumerate() {
        if k == 0 {
            same += line;
        } else {
            same += &format!("1{}", &line[line.find(',').unwrap()..]);
        }
        same += "\n";
    }
    let e = errors(&t, &same);
    let repeats: Vec<&String> = e.iter().filter(|m| m.contains("appears")).collect();
    assert_eq!(repeats.len(), 1, "{e:#?}");
    assert!(repeats[0].contains("node id 1 appears 5 times"), "{e:#?}");
    // A properties table of a million modes: refused by its size (this used to take minutes in
    // a quadratic duplicate check before the error).
    let dir = tempfile::tempdir().unwrap();
    let mut props = String::from("mode,frequency_hz\n");
    for k in 1..=1_000_000 {
        props += &format!("{k},0.5\n");
    }
    fs::write(dir.path().join("modes.csv"), props).unwrap();
    let p = write(
        dir.path(),
        &t.replace(
            "frequencies_hz = [0.15, 0.30]",
            "properties = \"modes.csv\"",
        ),
        &c,
    );
    let e = case::load(&p).unwrap_err().to_string();
    assert!(e.contains("1000000 modes; expected at most 2000"), "{e}");
}

#[test]
fn the_viv_warning_names_the_branch_it_reports_and_from_rest_is_the_smallest() {
    let dir = tempfile::tempdir().unwrap();
    let base = fs::read_to_string("data/karkinen-section/section.toml").unwrap();
    for (branch, pick_smallest) in [("upper", false), ("from_rest", true)] {
        let p = dir.path().join(format!("{branch}.toml"));
        fs::write(
            &p,
            base.replace("[viv]\n", &format!("[viv]\nbranch = \"{branch}\"\n")),
        )
        .unwrap();
        let o = spanwind(&["viv", p.to_str().unwrap()]);
        assert_ok(&o);
        let err = String::from_utf8_lossy(&o.stderr);
        let line = err
            .lines()
            .find(|l| l.contains("U = 6.350 m/s, heave") && l.contains("2 stable responses"))
            .unwrap_or_else(|| panic!("{err}"));
        let list = &line[line.find('[').unwrap() + 1..line.find(']').unwrap()];
        let sols: Vec<f64> = list.split(',').map(|v| v.trim().parse().unwrap()).collect();
        let reported: f64 = line.rsplit(": ").next().unwrap().trim().parse().unwrap();
        let want = if pick_smallest { sols[0] } else { sols[1] };
        assert_eq!(reported, want, "{line}");
        assert!(line.contains(&format!("branch = \"{branch}\"")), "{line}");
    }
}

#[test]
fn the_spectral_peak_search_takes_the_sweeps_coherence_path_and_the_cases_lumping() {
    use spanwind::freq::flutter::{spectral_peak_onset_with, PeakSearch};
    use spanwind::freq::loads::CoherencePath;
    use spanwind::freq::sweep::spectral_peak_grid;
    use spanwind::structure::lumping::LoadLumping;
    let mut c = case::load(Path::new("data/suspension-12-modes/uniform.toml")).unwrap();
    c.analysis.load_lumping = LoadLumping::Nodal;
    let opt = SweepOptions {
        path: CoherencePath::Dense,
        ..Default::default()
    };
    let (_, fl) = flutter(&c, &opt, |_, _, _| ());
    let got = fl.method.spectral_peak.expect("an onset");
    let grid = spectral_peak_grid(&c.analysis.wind_speeds_m_s);
    let how = PeakSearch {
        path: CoherencePath::Dense,
        lumping: LoadLumping::Nodal,
        ..PeakSearch::default()
    };
    let want = spectral_peak_onset_with(&c.model, &c.site, &grid, how, |_| ())
        .1
        .unwrap();
    assert_eq!(got.speed_m_s, want.speed_m_s);
    assert_eq!(got.mode, want.mode + 1);
    // The half-power width near the onset hardly depends on the loads: the default probe
    // (fast path, App. A) finds the same onset to the search's tolerance.
    let fast = spectral_peak_onset_with(&c.model, &c.site, &grid, PeakSearch::default(), |_| ())
        .1
        .unwrap();
    assert!(
        (fast.speed_m_s / want.speed_m_s - 1.0).abs() < 1e-4,
        "{fast:?} {want:?}"
    );
    eprintln!("spectral-peak onsets: dense, nodal {want:?}; fast, App. A {fast:?}");
}

#[test]
fn two_flutter_onsets_that_disagree_or_stand_alone_are_warned_about() {
    use spanwind::freq::flutter::Onset;
    use spanwind::freq::sweep::{flutter_warnings, FLUTTER_AGREEMENT_PERCENT};
    let at = |u: f64, mode: usize| Onset {
        speed_m_s: u,
        frequency_hz: 0.2,
        mode,
    };
    // 25 % apart (the zero-damped lateral mode before NEUTRAL_DAMPING was 3.7e4 %).
    let w = flutter_warnings(Some(at(60.0, 0)), Some(at(75.0, 1)), Some(90.0), 90.0);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("disagree by 25.0 %") && w[0].contains("mode 1") && w[0].contains("mode 2"),
        "{w:?}"
    );
    // Within the agreement: nothing to say.
    let close = 60.0 * (1.0 + 0.5 * FLUTTER_AGREEMENT_PERCENT / 100.0);
    assert!(flutter_warnings(Some(at(60.0, 0)), Some(at(close, 0)), Some(90.0), 90.0).is_empty());
    // One method alone.
    let w = flutter_warnings(Some(at(60.0, 2)), None, Some(90.0), 90.0);
    assert!(
        w.len() == 1
            && w[0].contains("only the p-k method")
            && w[0].contains("none up to 90.0 m/s"),
        "{w:?}"
    );
    let w = flutter_warnings(None, Some(at(61.0, 2)), Some(90.0), 78.0);
    assert!(
        w.len() == 1 && w[0].contains("only the spectral-peak search") && w[0].contains("78.0 m/s"),
        "{w:?}"
    );
    // The p-k alone, asked for (--pk-only): no warning.
    assert!(flutter_warnings(Some(at(60.0, 0)), None, None, 90.0).is_empty());
}
