//! The section-model rig and the identifier: one 6 s trigger-release record at the 30 kHz
//! reading rate (rapier3d and the exact state space) and its identification (IV alone, and the
//! default: IV refined by output error).

use criterion::{criterion_group, criterion_main, Criterion};
use spanwind::ident::{identify, IdentOptions, Method};
use spanwind::rig::{run, Instruments, Rig, Simulator};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let rig = Rig::karkinen();
    let inst = Instruments {
        snr_db: Some(30.0),
        ..Default::default()
    };
    let mut g = c.benchmark_group("rig");
    g.sample_size(10);
    g.bench_function("rapier record: 6 s at 30 kHz (180 000 steps)", |b| {
        b.iter(|| black_box(run(&rig, &inst, 20.0, 1, Simulator::Rapier, None, 6.0)))
    });
    g.bench_function("state-space record: the same", |b| {
        b.iter(|| black_box(run(&rig, &inst, 20.0, 1, Simulator::StateSpace, None, 6.0)))
    });
    let r = run(&rig, &inst, 20.0, 1, Simulator::StateSpace, None, 6.0).unwrap();
    let iv = IdentOptions {
        method: Method::Iv,
        ..Default::default()
    };
    g.bench_function(
        "IV identification of one record (600 samples after averaging by 3)",
        |b| b.iter(|| black_box(identify(&r, &iv).unwrap())),
    );
    g.bench_function(
        "output-error identification (the default) of the same record",
        |b| b.iter(|| black_box(identify(&r, &IdentOptions::default()).unwrap())),
    );
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
