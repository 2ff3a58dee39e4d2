//! The time domain's modal loads (Eq. 24-25 with the six admittances as filters): the fast path
//! (one packed FFT per point, admittances and projection in the frequency domain) against the
//! slow one that filters every nodal load record before projecting it, on the 12-mode bridge
//! with App. A sub-points (one admittance key) and on the Kärkinen bridge (deck, pylons and
//! cables in a logarithmic profile: a key per height), and bit-identical on any thread count.

use spanwind::case::load;
use spanwind::time::buffeting::{modal_loads, modal_loads_per_point};
use spanwind::time::synth::{
    lumped_points, synthesize, synthesize_points, SynthOptions, SynthPath, DEFAULT_MAX_MEMORY_BYTES,
};
use std::path::Path;

fn agree(case: &spanwind::case::Case, field: &spanwind::time::synth::Field) {
    let fast = modal_loads(&case.model, &case.site, field);
    let slow = modal_loads_per_point(&case.model, &case.site, field);
    assert_eq!(fast.len(), case.model.modes.len());
    for (i, (a, b)) in fast.iter().zip(&slow).enumerate() {
        let top = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(top > 0.0, "mode {}: no load", i + 1);
        let err = a
            .iter()
            .zip(b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(err <= 1e-11 * top, "mode {}: {err:e} of {top:e}", i + 1);
        // The fluctuating part too (the mean load could hide a wrong filter).
        let mean = b.iter().sum::<f64>() / b.len() as f64;
        let fl = b.iter().fold(0.0f64, |m, v| m.max((v - mean).abs()));
        assert!(
            err <= 1e-10 * fl,
            "mode {}: {err:e} of the fluctuation {fl:e}",
            i + 1
        );
    }
}

#[test]
fn fast_modal_loads_equal_the_per_point_filters_on_the_twelve_mode_bridge_with_app_a_points() {
    let case = load(Path::new("data/suspension-12-modes/uniform.toml")).unwrap();
    let u = 45.0;
    let n_max = case
        .model
        .modes
        .frequencies_hz
        .iter()
        .cloned()
        .fold(0.0, f64::max);
    let pts = lumped_points(&case.model, &case.site, u, n_max).expect("sub-points");
    assert!(pts.len() > case.model.members[0].nodes.len());
    // An odd step count: the filter length is rounded to a smooth one above twice the record.
    let opt = SynthOptions {
        duration_s: 150.1,
        dt_s: 0.1,
        seed: 7,
        path: SynthPath::Auto,
    };
    let field = synthesize_points(
        &case.model,
        &case.site,
        u,
        &opt,
        pts,
        DEFAULT_MAX_MEMORY_BYTES,
        |_, _| (),
    )
    .unwrap();
    agree(&case, &field);
}

#[test]
fn fast_modal_loads_equal_the_per_point_filters_on_a_bridge_with_pylons_cables_and_a_profile() {
    let case = load(Path::new("data/karkinen-bridge/case.toml")).unwrap();
    let opt = SynthOptions {
        duration_s: 120.0,
        dt_s: 0.1,
        seed: 3,
        path: SynthPath::Auto,
    };
    let field = synthesize(&case.model, &case.site, 25.0, &opt, |_, _| ()).unwrap();
    let speeds: std::collections::BTreeSet<u64> = field
        .points
        .iter()
        .map(|p| p.turbulence.mean_speed.to_bits())
        .collect();
    assert!(
        speeds.len() > 5,
        "the profile gives the points their own speeds"
    );
    agree(&case, &field);
}

#[test]
fn modal_loads_are_bit_identical_on_one_and_on_two_threads() {
    let case = load(Path::new("data/suspension-12-modes/uniform.toml")).unwrap();
    let opt = SynthOptions {
        duration_s: 100.0,
        dt_s: 0.1,
        seed: 11,
        path: SynthPath::Auto,
    };
    let field = synthesize(&case.model, &case.site, 30.0, &opt, |_, _| ()).unwrap();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| modal_loads(&case.model, &case.site, &field))
    };
    let (one, two) = (run(1), run(2));
    for (a, b) in one.iter().zip(&two) {
        assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()));
    }
}
