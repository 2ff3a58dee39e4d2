//! Wind model hot paths: one-point turbulence and two-point cross-spectra.

use criterion::{criterion_group, criterion_main, Criterion};
use spanwind::wind::*;
use std::hint::black_box;

fn site() -> Site {
    Site {
        latitude_deg: 60.0,
        profile: Profile::Log { z0_m: 0.05 },
        reference_height_m: 20.0,
        turbulence: TurbulenceModel::Esdu85020,
        coherence: CoherenceModel::Esdu86010,
        uw: UwModel::Kaimal,
        air_density: 1.25,
        ustar_override: None,
    }
}

fn bench(c: &mut Criterion) {
    let s = site();
    c.bench_function("esdu85020 point turbulence", |b| {
        b.iter(|| s.point(black_box(20.0), black_box(30.0)))
    });
    let p = s.point(20.0, 30.0);
    let mid = p;
    // 200 deck nodes at 10 m: all pairs at one frequency, ESDU 86010 coherence.
    c.bench_function("esdu86010 cross-spectra, 200 nodes, one frequency", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for i in 0..200 {
                for j in 0..200 {
                    let sep = Separation {
                        dx: 0.0,
                        dy: 10.0 * (i as f64 - j as f64).abs(),
                        dz: 0.0,
                    };
                    acc +=
                        two_point_cross_spectrum(&s.coherence, &p, &p, &mid, sep, black_box(0.3))
                            [1][1];
                }
            }
            acc
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
