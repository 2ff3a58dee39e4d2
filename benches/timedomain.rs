//! The time-domain modal simulator: 14 modes with 3 lag states per section (70 states), 1 h at
//! 20 Hz, 20 seeds × 10 wind speeds, run in parallel (issue target: under 10 s on 2 cores).
//! The loads are seeded white noise here: the bench measures the simulator, not the synthesis.

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use spanwind::aero::{
    AdmittanceSet, ApparentMass, DerivativeSource, SectionAero, StaticCoefficients,
};
use spanwind::structure::{Member, MemberKind, Model, Modes, Node, WindFrame};
use spanwind::time::integrator::Discrete;
use spanwind::time::statespace::{state_matrix_with_mass, Fits};
use spanwind::wind::{CoherenceModel, Profile, Site, TurbulenceModel, UwModel};
use std::f64::consts::PI;

fn bridge() -> (Model, Site) {
    let (nn, nm, span) = (100, 14, 1200.0);
    let nodes: Vec<Node> = (0..nn)
        .map(|k| Node {
            id: k as i64 + 1,
            position: [span * k as f64 / (nn - 1) as f64, 0.0, 50.0],
        })
        .collect();
    let mut shapes = DMatrix::zeros(3 * nn, nm);
    let mut freqs = Vec::new();
    for i in 0..nm {
        let (dof, hw) = (i % 3, i / 3 + 1);
        let mass: f64 = if dof == 2 { 1.5e6 } else { 15000.0 };
        for k in 0..nn {
            shapes[(3 * k + dof, i)] =
                (PI * hw as f64 * k as f64 / (nn - 1) as f64).sin() / (mass * span / 2.0).sqrt();
        }
        freqs.push(0.08 * (i + 1) as f64 + 0.05 * dof as f64);
    }
    let member = Member {
        name: "deck".into(),
        kind: MemberKind::Deck,
        nodes: (0..nn).collect(),
        interference_m: vec![span / (nn - 1) as f64; nn],
        depth_m: 3.0,
        mass_kg_m: None,
        inertia_kg_m2_m: None,
        aero: SectionAero {
            width_m: 25.0,
            coefficients: StaticCoefficients::default(),
            derivatives: DerivativeSource::FlatPlate(ApparentMass::Full),
            admittance: AdmittanceSet::unity(),
        },
        viv: None,
    };
    let site = Site {
        latitude_deg: 60.0,
        profile: Profile::Uniform,
        reference_height_m: 50.0,
        turbulence: TurbulenceModel::VonKarman {
            iu: 0.1,
            iw: 0.05,
            xlu_m: 150.0,
            xlw_m: 15.0,
        },
        coherence: CoherenceModel::Exponential {
            cu: [0.0, 10.0, 10.0],
            cw: [0.0, 8.0, 8.0],
        },
        uw: UwModel::None,
        air_density: 1.25,
        ustar_override: None,
    };
    let modes = Modes {
        frequencies_hz: freqs,
        damping: vec![0.005; nm],
        shapes,
        modal_masses_as_read: vec![1.0; nm],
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

fn bench(c: &mut Criterion) {
    let (model, site) = bridge();
    let fits = Fits::new(&model, 50.0, 3);
    let speeds: Vec<f64> = (1..=10).map(|i| 5.0 * i as f64).collect();
    let (dt, steps, seeds) = (0.05, 72_000, 20);
    let systems: Vec<(Discrete, DMatrix<f64>)> = speeds
        .iter()
        .map(|u| {
            let (a, minv) = state_matrix_with_mass(&model, &site, *u, &fits);
            let n = a.nrows();
            let mut b = DMatrix::zeros(n, 14);
            b.view_mut((14, 0), (14, 14)).copy_from(&minv);
            (Discrete::new(&a, &b, dt), b)
        })
        .collect();
    assert_eq!(systems[0].0.phi.nrows(), 70);
    let mut g = c.benchmark_group("timedomain");
    g.sample_size(10);
    g.bench_function(
        "modal simulator: 14 modes + 3 lags (70 states), 1 h at 20 Hz, 20 seeds x 10 speeds",
        |b| {
            b.iter(|| {
                use rayon::prelude::*;
                systems
                    .par_iter()
                    .enumerate()
                    .map(|(si, (d, _))| {
                        let inputs: Vec<DMatrix<f64>> = (0..seeds)
                            .map(|s| {
                                let mut rng =
                                    rand_chacha::ChaCha8Rng::seed_from_u64((si * 100 + s) as u64);
                                DMatrix::from_fn(14, steps, |_, _| rng.random::<f64>() - 0.5)
                            })
                            .collect();
                        d.run_batch_rms(&inputs, 14, 1200)[0][0]
                    })
                    .sum::<f64>()
            })
        },
    );
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
