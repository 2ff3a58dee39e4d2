//! The real cases (issue: speed on real models): the 12-mode suspension bridge (71 nodes,
//! cambered deck, uniform wind, exponential coherence in y and z) — flutter by both methods
//! and by p-k alone, buffeting at one speed, the whole `run` sweep — the README's main job
//! (Kärkinen, 27 speeds), and the scaling of one buffeting evaluation with the mesh: the
//! 12-mode deck refined to 141, 281, 561, 1121 and 2241 nodes (with its exponential coherence
//! and with the bundled case's ESDU 86010 wind on a log profile), and a cambered deck with 48
//! sine modes on the meshes to 561 nodes.

use criterion::{criterion_group, criterion_main, Criterion};
use spanwind::case::{self, Case};
use spanwind::freq::flutter::pk_sweep;
use spanwind::freq::sweep::{buffeting_at, flutter, run, SweepOptions, PK_STEP_M_S};
use std::path::Path;

#[path = "common/mod.rs"]
mod common;

fn load(p: &str) -> Case {
    case::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join(p)).unwrap()
}

/// Buffeting of `c` at `u` m/s with its in-wind modes (the p-k step is outside the timing).
fn buffeting_once(c: &Case, u: f64, inwind: &[(f64, f64)]) -> f64 {
    let twist = vec![0.0; c.model.nodes.len()];
    let (_, b) = buffeting_at(c, u, &twist, inwind, &SweepOptions::default());
    b.cov[0][(0, 0)]
}

fn inwind(c: &Case, u: f64) -> Vec<(f64, f64)> {
    let (pk, _) = pk_sweep(&c.model, &c.site, &[u], PK_STEP_M_S, |_| ());
    (0..c.model.modes.len())
        .map(|i| (pk.frequency_hz[0][i], pk.damping[0][i]))
        .collect()
}

fn bench(cr: &mut Criterion) {
    let twelve = load("data/suspension-12-modes/uniform.toml");
    let karkinen = load("data/karkinen-bridge/case.toml");
    let mut g = cr.benchmark_group("real");
    g.sample_size(10);
    g.bench_function(
        "12-mode bridge: flutter, both methods (spanwind flutter)",
        |b| {
            b.iter(|| {
                flutter(&twelve, &SweepOptions::default(), |_, _, _| ())
                    .1
                    .speed_m_s
            })
        },
    );
    g.bench_function("12-mode bridge: flutter, p-k only", |b| {
        let o = SweepOptions {
            spectral_peak: false,
            ..Default::default()
        };
        b.iter(|| flutter(&twelve, &o, |_, _, _| ()).1.speed_m_s)
    });
    let iw = inwind(&twelve, 30.0);
    g.bench_function("12-mode bridge: buffeting at 30 m/s (71 nodes)", |b| {
        b.iter(|| buffeting_once(&twelve, 30.0, &iw))
    });
    let mut sweep20 = twelve.clone();
    sweep20.analysis.wind_speeds_m_s = (1..=20).map(|i| 3.0 * i as f64).collect();
    g.bench_function(
        "12-mode bridge: whole sweep, 20 speeds (flutter both methods, static, buffeting)",
        |b| {
            b.iter(|| {
                run(&sweep20, &SweepOptions::default(), |_, _, _| ())
                    .speeds
                    .len()
            })
        },
    );
    g.bench_function(
        "Kärkinen bridge: whole sweep, 27 speeds (README main job)",
        |b| {
            b.iter(|| {
                run(&karkinen, &SweepOptions::default(), |_, _, _| ())
                    .speeds
                    .len()
            })
        },
    );
    // The scaling cases: the 12-mode deck with its exponential coherence and with the bundled
    // case's ESDU wind on six meshes, and the 48-mode cambered deck on four.
    type Build = fn(&Path, usize) -> Case;
    let cases: [(&str, Build, &[usize]); 3] = [
        (
            "12-mode deck refined to",
            |d, r| common::refined_12_mode(d, "uniform.toml", r),
            &[1, 2, 4, 8, 16, 32],
        ),
        (
            "12-mode deck with ESDU 86010 wind refined to",
            |d, r| common::refined_12_mode(d, "case.toml", r),
            &[1, 2, 4, 8, 16, 32],
        ),
        (
            "cambered deck, 48 modes,",
            |d, r| common::synthetic_modes(d, 48, r),
            &[1, 2, 4, 8],
        ),
    ];
    for (label, build, refinements) in cases {
        for &r in refinements {
            let dir = tempfile::tempdir().unwrap();
            let c = build(dir.path(), r);
            let iw = inwind(&c, 30.0);
            g.bench_function(
                format!(
                    "scaling: {label} {} nodes, buffeting at 30 m/s",
                    c.model.nodes.len()
                ),
                |b| b.iter(|| buffeting_once(&c, 30.0, &iw)),
            );
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
