//! One buffeting record of the time-domain cross-check (`spanwind verify`): the 12-mode
//! suspension bridge (uniform wind, exponential coherence, App. A sub-points, 12 modes, Roger's
//! form with 4 lags), a 600 s record after its start-up (three decay times, 1164 s at 45 m/s)
//! at Δt = 0.1 s, on the 71-node deck and refined to 281 nodes, and the flat-plate section. Each
//! against the same record made the way it was made before this version (every nodal load
//! record filtered by its own admittances before the projection, twelve FFTs a point, and the
//! step count the start-up gives, 17 623 = 3 · 5 · 7 · 167 + … with a large prime factor),
//! in one run. The cost per record is also shown per point and step.

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{DMatrix, DVector};
use spanwind::case::{self, Case};
use spanwind::time::buffeting::modal_loads_per_point;
use spanwind::time::integrator::Discrete;
use spanwind::time::statespace::state_matrix_with_mass;
use spanwind::time::synth::{synthesize_points, SynthOptions, SynthPath, DEFAULT_MAX_MEMORY_BYTES};
use spanwind::time::verify::{
    app_a_points, buffeting_record, record_points, speed_setup, SpeedSetup, VerifyPlan,
};
use std::path::Path;

#[path = "common/mod.rs"]
mod common;

fn plan(u: f64) -> VerifyPlan {
    VerifyPlan {
        buffeting_speeds: vec![u],
        flutter: false,
        vortex: false,
        vortex_speeds: None,
        seeds: vec![1],
        record_s: 600.0,
        dt_s: 0.1,
        vortex_record_s: 600.0,
        judged_dofs: [true; 3],
    }
}

/// The record as it was made before: the field over 600 s + the start-up as given, the loads
/// filtered point by point, the same exact integration; returns the modal RMS sum (kept).
fn record_before(c: &Case, sp: &SpeedSetup, u: f64) -> f64 {
    let model = &c.model;
    let pts = app_a_points(c, u).expect("App. A points");
    let opt = SynthOptions {
        duration_s: 600.0 + sp.start_up_s,
        dt_s: 0.1,
        seed: 1,
        path: SynthPath::Auto,
    };
    let field = synthesize_points(
        model,
        &c.site,
        u,
        &opt,
        pts,
        DEFAULT_MAX_MEMORY_BYTES,
        |_, _| (),
    )
    .unwrap();
    let loads = modal_loads_per_point(model, &c.site, &field);
    let (a, minv) = state_matrix_with_mass(model, &c.site, u, &sp.fits);
    let m = model.modes.len();
    let mut bm = DMatrix::zeros(a.nrows(), m);
    bm.view_mut((m, 0), (m, m)).copy_from(&minv);
    let d = Discrete::new(&a, &bm, 0.1);
    let mut z = DVector::zeros(a.nrows());
    let mut acc = 0.0;
    let at = |t: usize| DVector::from_fn(m, |i, _| loads[i][t]);
    for t in 1..loads[0].len() {
        z = d.step(&z, &at(t - 1), &at(t));
        acc += z[0] * z[0];
    }
    acc
}

fn bench(cr: &mut Criterion) {
    let mut g = cr.benchmark_group("record");
    g.sample_size(10);
    let dir = tempfile::tempdir().unwrap();
    let twelve = case::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("data/suspension-12-modes/uniform.toml"),
    )
    .unwrap();
    let refined = common::refined_12_mode(dir.path(), "uniform.toml", 4);
    let u = 45.0;
    for (label, c) in [("71 nodes", &twelve), ("281 nodes", &refined)] {
        let sp = speed_setup(c, u).expect("stable at 45 m/s");
        let p = plan(u);
        let points = record_points(c, u);
        g.bench_function(
            format!("12-mode bridge, {label} ({points} App. A points), 45 m/s, 600 s + start-up: this version"),
            |b| b.iter(|| buffeting_record(c, &sp, 1, &p).rms[1]),
        );
        g.bench_function(
            format!("12-mode bridge, {label} ({points} App. A points), 45 m/s, 600 s + start-up: before (per-point filters, prime step count)"),
            |b| b.iter(|| record_before(c, &sp, u)),
        );
    }
    let plate =
        case::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("data/flat-plate/case.toml"))
            .unwrap();
    let sp = speed_setup(&plate, 20.0).unwrap();
    let p = plan(20.0);
    g.bench_function(
        "flat-plate section, 20 m/s, 600 s + start-up: this version",
        |b| b.iter(|| buffeting_record(&plate, &sp, 1, &p).rms[1]),
    );
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
