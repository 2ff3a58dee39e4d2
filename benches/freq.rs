//! The frequency-domain sweep on a synthetic bridge of realistic size: 14 modes, 200 loaded
//! deck nodes, 3000 frequencies, 20 wind speeds (issue target: under 2 s on 2 cores).

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::DMatrix;
use spanwind::aero::{
    AdmittanceSet, ApparentMass, DerivativeSource, SectionAero, StaticCoefficients,
};
use spanwind::freq::flutter::pk_sweep;
use spanwind::freq::grid;
use spanwind::freq::impedance::Aeroelastic;
use spanwind::freq::loads::{CoherencePath, LoadState};
use spanwind::freq::response::buffeting;
use spanwind::structure::{Member, MemberKind, Model, Modes, Node, WindFrame};
use spanwind::wind::{CoherenceModel, Profile, Site, TurbulenceModel, UwModel};
use std::f64::consts::PI;

fn bridge(n_nodes: usize, n_modes: usize) -> (Model, Site) {
    let span = 1200.0;
    let nodes: Vec<Node> = (0..n_nodes)
        .map(|k| Node {
            id: k as i64 + 1,
            position: [span * k as f64 / (n_nodes - 1) as f64, 0.0, 50.0],
        })
        .collect();
    let l: Vec<f64> = (0..n_nodes)
        .map(|k| if k == 0 || k == n_nodes - 1 { 0.5 } else { 1.0 } * span / (n_nodes - 1) as f64)
        .collect();
    let (m, j) = (15000.0, 1.5e6);
    let mut shapes = DMatrix::zeros(3 * n_nodes, n_modes);
    let mut freqs = Vec::new();
    for i in 0..n_modes {
        let (dof, hw) = (i % 3, i / 3 + 1);
        let mass = if dof == 2 { j } else { m };
        for k in 0..n_nodes {
            let x = nodes[k].position[0] / span;
            shapes[(3 * k + dof, i)] = (PI * hw as f64 * x).sin() / (mass * span / 2.0).sqrt();
        }
        freqs.push(0.08 * (i + 1) as f64 + 0.05 * dof as f64);
    }
    let member = Member {
        name: "deck".into(),
        kind: MemberKind::Deck,
        nodes: (0..n_nodes).collect(),
        interference_m: l,
        depth_m: 3.0,
        mass_kg_m: Some(m),
        inertia_kg_m2_m: Some(j),
        aero: SectionAero {
            width_m: 25.0,
            coefficients: StaticCoefficients {
                cd: 0.08,
                dcd: 0.2,
                cl: 0.1,
                dcl: 5.0,
                cm: 0.02,
                dcm: 1.2,
            },
            derivatives: DerivativeSource::FlatPlate(ApparentMass::Full),
            admittance: AdmittanceSet::sears_horlock(),
        },
        viv: None,
    };
    let modes = Modes {
        frequencies_hz: freqs,
        damping: vec![0.005; n_modes],
        shapes,
        modal_masses_as_read: vec![1.0; n_modes],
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
    (
        Model {
            nodes,
            members: vec![member],
            modes,
            frame: WindFrame {
                along_axis: 1,
                ground_z_m: 0.0,
            },
        },
        site,
    )
}

fn sweep(model: &Model, site: &Site, speeds: &[f64], path: CoherencePath) -> f64 {
    let g = grid::build(0.0005, 1.5, 0.0005, 0.001, &[], 1.0);
    assert!((2999..=3001).contains(&g.n_hz.len()));
    let zero = vec![0.0; model.nodes.len()];
    let mut acc = 0.0;
    for &u in speeds {
        let loads = LoadState::new(model, site, u, &zero, path);
        let aero = Aeroelastic::new(model, site, u);
        let b = buffeting(&loads, &aero, &model.modes.shapes, &g, &[3 * 100 + 1]);
        acc += b.cov[0][(0, 0)];
    }
    acc
}

fn bench(c: &mut Criterion) {
    let (model, site) = bridge(200, 14);
    let speeds: Vec<f64> = (1..=20).map(|i| 2.5 * i as f64).collect();
    let mut g = c.benchmark_group("freq");
    g.sample_size(10);
    g.bench_function(
        "buffeting sweep: 14 modes, 200 nodes, 3000 frequencies, 20 speeds (O(N) coherence)",
        |b| b.iter(|| sweep(&model, &site, &speeds, CoherencePath::Fast)),
    );
    g.bench_function("buffeting: same case, 1 speed, dense coherence", |b| {
        b.iter(|| sweep(&model, &site, &speeds[..1], CoherencePath::Dense))
    });
    g.bench_function(
        "p-k sweep: 14 modes, 20 speeds, 0.5 m/s tracking steps",
        |b| {
            b.iter(|| {
                pk_sweep(&model, &site, &speeds, 0.5, |_| ())
                    .0
                    .damping
                    .len()
            })
        },
    );
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
