//! Case loading: the bundled case, invariance of the mass-normalised shapes, and one test per
//! kind of bad input asserting the located message.

use spanwind::case;
use std::fs;
use std::path::{Path, PathBuf};

const CASE: &str = r#"
title = "three-node test deck"
[site]
latitude_deg = 60.0
z0_m = 0.05
reference_height_m = 20.0
wind_along = "y"
[nodes]
file = "shapes.csv"
[[members]]
kind = "deck"
nodes = [1, 2, 3]
width_m = 20.0
mass_kg_m = 10000.0
inertia_kg_m2_m = 500000.0
[members.coefficients]
cd = 0.1
dcl = 5.0
dcm = 1.2
[modes]
shapes = "shapes.csv"
xi = "0"
eta = "-uz"
theta = "rx"
frequencies_hz = [0.2, 0.5]
damping_ratio = 0.005
modal_mass = [MASSES]
[analysis]
wind_speeds_m_s = [10.0, 20.0]
output_nodes = [2]
"#;

fn shapes_csv(scale: f64) -> String {
    let mut s = String::from("node,x,y,z,mode1_uz,mode1_rx,mode2_uz,mode2_rx\n");
    for (id, x, a, b) in [
        (1, 0.0, 0.5, 0.0),
        (2, 50.0, 1.0, 0.01),
        (3, 100.0, 0.5, 0.0),
    ] {
        s += &format!(
            "{id},{x},0,20,{},{},{},{}\n",
            a * scale,
            b * scale,
            0.1 * a * scale,
            0.02 * scale
        );
    }
    s
}

fn write_case(dir: &Path, case_text: &str, shapes: &str) -> PathBuf {
    fs::write(dir.join("shapes.csv"), shapes).unwrap();
    let p = dir.join("case.toml");
    fs::write(&p, case_text).unwrap();
    p
}

fn errors_of(case_text: &str, shapes: &str) -> Vec<String> {
    let dir = tempfile::tempdir().unwrap();
    let p = write_case(dir.path(), case_text, shapes);
    match case::load(&p) {
        Ok(_) => vec![],
        Err(e) => e
            .problems
            .iter()
            .map(|p| {
                format!(
                    "{}: {}: {}",
                    p.file.file_name().unwrap().to_string_lossy(),
                    p.field,
                    p.message
                )
            })
            .collect(),
    }
}

fn good() -> String {
    CASE.replace("MASSES", "1.0e6, 2.0e6")
}

#[test]
fn the_bundled_case_loads_and_its_dominant_components_match_the_source() {
    let c = case::load(Path::new("data/suspension-12-modes/case.toml")).unwrap();
    assert_eq!(c.model.modes.len(), 12);
    assert_eq!(c.model.nodes.len(), 71);
    // modes.csv's `dominant` column is independent of our mass-normalisation and DOF mapping.
    let text = fs::read_to_string("data/suspension-12-modes/modes.csv").unwrap();
    let dominant: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap())
        .collect();
    let mut w = vec![1.0; 3 * c.model.nodes.len()];
    for k in 0..c.model.nodes.len() {
        w[3 * k + 2] = 15.5f64.powi(2);
    }
    for (i, want) in dominant.iter().enumerate() {
        let got = ["lateral", "vertical", "torsion"][c.model.modes.dominant_dof(i, &w)];
        assert_eq!(&got, want, "mode {}", i + 1);
    }
    // Mass normalisation: the torsion mode 9 (modal mass 1.68e9 kg m² as stored) has
    // θ_max = max|rx| / √M.
    let raw_max = 1.0; // mode_shapes.csv normalises every shape to a unit peak component
    let theta_max = (0..71)
        .map(|k| c.model.modes.shapes[(3 * k + 2, 8)].abs())
        .fold(0.0, f64::max);
    assert!(
        (theta_max - raw_max / 1.68e9f64.sqrt()).abs() / theta_max < 0.05,
        "{theta_max}"
    );
}

#[test]
fn scaling_a_mode_shape_leaves_the_normalised_shape_unchanged() {
    let dir = tempfile::tempdir().unwrap();
    let base = case::load(&write_case(dir.path(), &good(), &shapes_csv(1.0))).unwrap();
    // Given modal masses scale with the square of the shape.
    let a = 7.5;
    let scaled_text = CASE.replace(
        "MASSES",
        &format!("{:e}, {:e}", 1.0e6 * a * a, 2.0e6 * a * a),
    );
    let scaled = case::load(&write_case(dir.path(), &scaled_text, &shapes_csv(a))).unwrap();
    let d = (&base.model.modes.shapes - &scaled.model.modes.shapes)
        .abs()
        .max();
    assert!(d < 1e-15, "{d}");
    // Masses computed from the members follow the shape by themselves.
    let fm = CASE.replace("modal_mass = [MASSES]", "modal_mass = \"from-members\"");
    let m1 = case::load(&write_case(dir.path(), &fm, &shapes_csv(1.0))).unwrap();
    let m2 = case::load(&write_case(dir.path(), &fm, &shapes_csv(-0.01))).unwrap();
    let d = (m1.model.modes.shapes.abs() - m2.model.modes.shapes.abs())
        .abs()
        .max();
    assert!(d < 1e-15, "{d}");
}

fn assert_has(errors: &[String], needle: &str) {
    assert!(
        errors.iter().any(|e| e.contains(needle)),
        "no error containing {needle:?} in {errors:#?}"
    );
}

#[test]
fn unknown_keys_are_named() {
    let e = errors_of(
        &good().replace("width_m = 20.0", "width_m = 20.0\nwidht = 3"),
        &shapes_csv(1.0),
    );
    assert_has(&e, "case.toml: members.0.widht: unknown key");
}

#[test]
fn missing_files_are_named() {
    let e = errors_of(
        &good().replace("shapes = \"shapes.csv\"", "shapes = \"nothere.csv\""),
        &shapes_csv(1.0),
    );
    assert_has(&e, "case.toml: modes.shapes: file '");
    assert_has(&e, "nothere.csv' does not exist");
}

#[test]
fn out_of_range_values_say_what_was_expected() {
    let t = good()
        .replace("width_m = 20.0", "width_m = -2.0")
        .replace("damping_ratio = 0.005", "damping_ratio = 0.5");
    let e = errors_of(&t, &shapes_csv(1.0));
    assert_has(
        &e,
        "case.toml: members[0].width_m: -2 is out of range; expected 0.5 to 100 m (deck width B)",
    );
    assert_has(&e, "was it given in per cent?");
}

#[test]
fn wrong_units_are_suspected() {
    let e = errors_of(
        &good().replace("[0.2, 0.5]", "[1.26, 314.0]"),
        &shapes_csv(1.0),
    );
    assert_has(&e, "mode 2 frequency_hz: 314 is out of range; expected a natural frequency of 1e-3 to 50 Hz (was it given in rad/s?)");
}

#[test]
fn node_ids_that_do_not_match_are_reported() {
    let e = errors_of(
        &good().replace("nodes = [1, 2, 3]", "nodes = [1, 2, 3, 9]"),
        &shapes_csv(1.0),
    );
    assert_has(&e, "case.toml: members[0].nodes: node 9 is not defined");
    // A shapes file without a row for a member's node.
    let mut t = good().replace(
        "[nodes]\nfile = \"shapes.csv\"",
        "[nodes]\npoints = [[1, 0, 0, 20], [2, 50, 0, 20], [3, 100, 0, 20], [4, 150, 0, 20]]",
    );
    t = t.replace("nodes = [1, 2, 3]", "nodes = [1, 2, 3, 4]");
    let e = errors_of(&t, &shapes_csv(1.0));
    assert_has(
        &e,
        "shapes.csv: column node: node 4 of the model has no row",
    );
}

#[test]
fn non_positive_masses_are_rejected() {
    let e = errors_of(&CASE.replace("MASSES", "1.0e6, 0.0"), &shapes_csv(1.0));
    assert_has(
        &e,
        "mode 2 modal_mass: 0 is not positive; expected a modal mass > 0",
    );
    let e = errors_of(
        &good().replace("mass_kg_m = 10000.0", "mass_kg_m = -1.0"),
        &shapes_csv(1.0),
    );
    assert_has(&e, "members[0].mass_kg_m: -1 is out of range");
}

#[test]
fn nan_in_tables_is_located() {
    let shapes = shapes_csv(1.0).replace("2,50,0,20,1,", "2,50,0,20,NaN,");
    let e = errors_of(&good(), &shapes);
    assert_has(
        &e,
        "shapes.csv: row 3, column mode1_uz: 'NaN' is not a finite number",
    );
}

#[test]
fn syntax_errors_give_the_line() {
    let e = errors_of(&good().replace("cd = 0.1", "cd = = 0.1"), &shapes_csv(1.0));
    assert_has(&e, "case.toml: line ");
}

#[test]
fn every_problem_is_reported_at_once() {
    let t = good()
        .replace("width_m = 20.0", "width_m = 0.0")
        .replace("latitude_deg = 60.0", "latitude_deg = 0.0")
        .replace("z0_m = 0.05", "z0_m = 0.05\nroughness = 1");
    let e = errors_of(&t, &shapes_csv(1.0));
    assert!(e.len() >= 3, "{e:#?}");
}

#[test]
fn a_non_positive_a2_sign_reversal_is_named() {
    let text = good().replace(
        "dcm = 1.2\n",
        "dcm = 1.2\n[members.flutter]\nsource = \"quasi_steady\"\na2_sign_reversal = -4.4\n",
    );
    let e = errors_of(&text, &shapes_csv(1.0));
    assert_has(&e, "case.toml: members[0].flutter.a2_sign_reversal: -4.4");
    assert_has(&e, "expected a reduced velocity U/(nB) > 0");
}

#[test]
fn plausibility_bounds_name_the_field_the_value_and_the_range() {
    for (from, to, want) in [
        (
            "width_m = 20.0",
            "width_m = 1e300",
            "members[0].width_m: 1e300 is out of range; expected 0.5 to 100 m",
        ),
        (
            "latitude_deg = 60.0",
            "latitude_deg = 95.0",
            "site.latitude_deg: 95 is out of range; expected -90 to 90 degrees",
        ),
        (
            "latitude_deg = 60.0",
            "latitude_deg = 0.2",
            "site.latitude_deg: 0.2 is out of range for the ESDU 85020 profile",
        ),
        (
            "[analysis]",
            "[analysis]\nresonance_step_hz = 1e-300",
            "analysis.resonance_step_hz: 1e-300 is out of range; expected 1e-6 to 1 Hz",
        ),
        (
            "[analysis]",
            "[analysis]\nfrequency_max_hz = 50.0\nfrequency_step_hz = 1e-5",
            "gives 5.000e6 frequencies",
        ),
        (
            "mass_kg_m = 10000.0",
            "mass_kg_m = 1e12",
            "members[0].mass_kg_m: 1e12 is out of range; expected 1 to 1e6 kg/m",
        ),
    ] {
        let e = errors_of(&good().replace(from, to), &shapes_csv(1.0));
        assert_has(&e, want);
    }
}

#[test]
fn southern_latitudes_give_the_northern_boundary_layer() {
    let dir = tempfile::tempdir().unwrap();
    let n = case::load(&write_case(dir.path(), &good(), &shapes_csv(1.0))).unwrap();
    let s = case::load(&write_case(
        dir.path(),
        &good().replace("latitude_deg = 60.0", "latitude_deg = -60.0"),
        &shapes_csv(1.0),
    ))
    .unwrap();
    let (a, b) = (n.site.point(20.0, 30.0), s.site.point(20.0, 30.0));
    assert_eq!(a.boundary_layer_height, b.boundary_layer_height);
    assert_eq!(a.sigma_u, b.sigma_u);
}

#[test]
fn type_errors_name_the_field_path() {
    let e = errors_of(
        &good().replace("width_m = 20.0", "width_m = \"wide\""),
        &shapes_csv(1.0),
    );
    assert_has(&e, "case.toml: members[0].width_m (line");
    assert_has(&e, "invalid type: string \"wide\"");
}

#[test]
fn one_component_turbulence_is_accepted_and_a_bad_intensity_reported_once() {
    let base = good()
        .replace("z0_m = 0.05\n", "")
        .replace("[nodes]", "[site.turbulence]\nmodel = \"von_karman\"\niu = 0.1\niw = 0.0\nxlu_m = 100.0\nxlw_m = 10.0\n[site.coherence]\nmodel = \"exponential\"\ncu = [0.0, 10.0, 10.0]\ncw = [0.0, 6.5, 3.0]\n[nodes]");
    let dir = tempfile::tempdir().unwrap();
    let c = case::load(&write_case(dir.path(), &base, &shapes_csv(1.0))).unwrap();
    let p = c.site.point(20.0, 20.0);
    assert_eq!(p.sigma_w, 0.0);
    assert!((p.sigma_u - 2.0).abs() < 1e-12);
    // The w-only benchmark too.
    let w_only = base
        .replace("iu = 0.1", "iu = 0.0")
        .replace("iw = 0.0", "iw = 0.05");
    assert!(case::load(&write_case(dir.path(), &w_only, &shapes_csv(1.0))).is_ok());
    // A negative intensity: one message, naming the value the file holds.
    let e = errors_of(&base.replace("iu = 0.1", "iu = -0.1"), &shapes_csv(1.0));
    let about_iu: Vec<&String> = e
        .iter()
        .filter(|m| m.contains("site.turbulence.iu"))
        .collect();
    assert_eq!(about_iu.len(), 1, "{e:?}");
    assert!(about_iu[0].contains("-0.1 is out of range"), "{e:?}");
}

#[test]
fn semantic_problems_are_errors() {
    // Duplicate mode numbers in the properties table.
    let dir = tempfile::tempdir().unwrap();
    fs::write(
        dir.path().join("modes.csv"),
        "mode,frequency_hz\n1,0.2\n1,0.5\n",
    )
    .unwrap();
    let t = good().replace("frequencies_hz = [0.2, 0.5]", "properties = \"modes.csv\"");
    fs::write(dir.path().join("shapes.csv"), shapes_csv(1.0)).unwrap();
    fs::write(dir.path().join("case.toml"), &t).unwrap();
    let e: Vec<String> = case::load(&dir.path().join("case.toml"))
        .unwrap_err()
        .problems
        .iter()
        .map(|p| format!("{}: {}", p.field, p.message))
        .collect();
    assert_has(&e, "mode number 1 appears more than once");
    // A member that lists a node twice.
    let e = errors_of(
        &good().replace("nodes = [1, 2, 3]", "nodes = [1, 2, 2, 3]"),
        &shapes_csv(1.0),
    );
    assert_has(&e, "members[0].nodes: node 2 is listed twice");
    // One speed written as a range's string: the message names it and both accepted forms.
    let e = errors_of(
        &good().replace("wind_speeds_m_s = [10.0, 20.0]", "wind_speeds = \"30\""),
        &shapes_csv(1.0),
    );
    assert_has(&e, "analysis.wind_speeds: '30'; expected FROM:TO:STEP");
    assert_has(&e, "wind_speeds_m_s = [30.0, 45.0]");
    // Modal masses from the members without the inertia the torsion mode needs.
    let e = errors_of(
        &CASE
            .replace("modal_mass = [MASSES]", "modal_mass = \"from-members\"")
            .replace("inertia_kg_m2_m = 500000.0\n", "")
            .replace("xi = \"0\"", "xi = \"0\"")
            .replace("eta = \"-uz\"", "eta = \"0\""),
        &shapes_csv(1.0),
    );
    assert_has(&e, "has no positive modal mass");
    // Kaimal's co-spectrum needs u*: on a uniform profile it must be given.
    let e = errors_of(
        &good()
            .replace("z0_m = 0.05\n", "uw_cospectrum = \"kaimal\"\n")
            .replace("[nodes]", "[site.turbulence]\nmodel = \"von_karman\"\niu = 0.1\niw = 0.05\nxlu_m = 100.0\nxlw_m = 10.0\n[site.coherence]\nmodel = \"exponential\"\ncu = [0.0, 10.0, 10.0]\ncw = [0.0, 6.5, 3.0]\n[nodes]"),
        &shapes_csv(1.0),
    );
    assert_has(&e, "site.uw_cospectrum: \"kaimal\" on a uniform profile");
}

#[test]
fn an_unnormalised_mass_normalised_claim_is_warned_about() {
    let dir = tempfile::tempdir().unwrap();
    // Unit-peak shapes on a 100 m deck of 10 t/m: modal masses of about 1e6 kg, not 1.
    let t = CASE.replace("modal_mass = [MASSES]", "modal_mass = \"mass-normalised\"");
    let c = case::load(&write_case(dir.path(), &t, &shapes_csv(1.0))).unwrap();
    let w = case::warnings(&c);
    assert!(
        w.iter().any(|w| w.contains("taken as mass-normalised")),
        "{w:?}"
    );
    // Shapes that are mass-normalised (scaled by 1/√M) raise nothing.
    let from = CASE.replace("modal_mass = [MASSES]", "modal_mass = \"from-members\"");
    let m = case::load(&write_case(dir.path(), &from, &shapes_csv(1.0))).unwrap();
    let mut csv = String::from("node,x,y,z,mode1_uz,mode1_rx,mode2_uz,mode2_rx\n");
    for (k, id) in [1, 2, 3].iter().enumerate() {
        let x = [0.0, 50.0, 100.0][k];
        let row = |j: usize| {
            (
                -m.model.modes.shapes[(3 * k + 1, j)],
                m.model.modes.shapes[(3 * k + 2, j)],
            )
        };
        let (a, b) = row(0);
        let (c2, d) = row(1);
        csv += &format!("{id},{x},0,20,{a},{b},{c2},{d}\n");
    }
    let ok = case::load(&write_case(dir.path(), &t, &csv)).unwrap();
    let w = case::warnings(&ok);
    assert!(!w.iter().any(|w| w.contains("mass-normalised")), "{w:?}");
}
