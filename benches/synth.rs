//! Turbulence synthesis: 200 deck points × (u, w), 600 s at 10 Hz, exponential coherence
//! (issue target: under 0.2 s on 2 cores with the O(N) Markov factor); the dense Cholesky
//! factor for the same case beside it.

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::DMatrix;
use spanwind::aero::{AdmittanceSet, DerivativeSource, SectionAero, StaticCoefficients};
use spanwind::structure::{Member, MemberKind, Model, Modes, Node, WindFrame};
use spanwind::time::synth::{synthesize, SynthOptions, SynthPath};
use spanwind::wind::{CoherenceModel, Profile, Site, TurbulenceModel, UwModel};

fn deck(n: usize) -> (Model, Site) {
    let nodes: Vec<Node> = (0..n)
        .map(|k| Node {
            id: k as i64 + 1,
            position: [6.0 * k as f64, 0.0, 50.0],
        })
        .collect();
    let member = Member {
        name: "deck".into(),
        kind: MemberKind::Deck,
        nodes: (0..n).collect(),
        interference_m: vec![6.0; n],
        depth_m: 3.0,
        mass_kg_m: None,
        inertia_kg_m2_m: None,
        aero: SectionAero {
            width_m: 25.0,
            coefficients: StaticCoefficients::default(),
            derivatives: DerivativeSource::None,
            admittance: AdmittanceSet::unity(),
        },
        viv: None,
    };
    let site = Site {
        latitude_deg: 60.0,
        profile: Profile::Log { z0_m: 0.05 },
        reference_height_m: 50.0,
        turbulence: TurbulenceModel::Esdu85020,
        coherence: CoherenceModel::Exponential {
            cu: [0.0, 10.0, 10.0],
            cw: [0.0, 8.0, 8.0],
        },
        uw: UwModel::Kaimal,
        air_density: 1.25,
        ustar_override: None,
    };
    let model = Model {
        nodes,
        members: vec![member],
        modes: Modes {
            frequencies_hz: vec![],
            damping: vec![],
            shapes: DMatrix::zeros(3 * n, 0),
            modal_masses_as_read: vec![],
        },
        frame: WindFrame {
            along_axis: 1,
            ground_z_m: 0.0,
        },
    };
    (model, site)
}

fn bench(c: &mut Criterion) {
    let (m, s) = deck(200);
    let mut g = c.benchmark_group("synth");
    g.sample_size(10);
    for (name, path) in [
        (
            "200 points x (u, w), 600 s at 10 Hz, exponential coherence, O(N) Markov factor",
            SynthPath::Auto,
        ),
        ("the same, dense Cholesky factor", SynthPath::Dense),
    ] {
        let opt = SynthOptions {
            duration_s: 600.0,
            dt_s: 0.1,
            seed: 7,
            path,
        };
        g.bench_function(name, |b| {
            b.iter(|| synthesize(&m, &s, 30.0, &opt, |_, _| ()).unwrap().u[0][0])
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
