//! The section-model rig (issue 7; thesis §4.1.1-4.1.2, Table 1-2): a rigid section model on
//! eight inclined helical springs in a flow, simulated with rapier3d as one rigid body, and the
//! instruments that turn its motion into acceleration records like the thesis's tunnel tests.
//!
//! - [`model`]: the rig's data (Table 1) and the spring layout that puts the elastic centre at the
//!   centre of gravity and gives Table 1's frequencies;
//! - [`truth`]: the linear aeroelastic system of Eq. 99-100 with the derivatives evaluated at the
//!   in-wind frequencies (a fixed point), the "true" derivatives a record carries;
//! - [`sim`]: the rapier simulation (own spring, damper and aeroelastic forces, one solver
//!   iteration per step) and the direct state-space simulation of the same case;
//! - [`instruments`]: accelerometers, averaging, sampling, quantisation, noise, gain error;
//! - [`record`]: records with their metadata, as CSV text (files are the CLI's business).

pub mod instruments;
pub mod model;
pub mod record;
pub mod sim;
pub mod truth;

pub mod file;
pub use instruments::Instruments;
pub use model::Rig;
pub use record::{Record, RecordMeta};

/// Which simulator produces a record.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Simulator {
    Rapier,
    StateSpace,
}

/// The seed of repeat `k` (0-based) at the `speed_index`-th speed of a series with `repeats`
/// records per speed whose first seed is `first`: first + speed_index·repeats + k (wrapping),
/// so that no two records of a series share a noise or excitation stream (with one seed per
/// repeat only, the records of every speed would carry the same noise, and errors that look
/// like scatter over the speeds would be one draw).
pub fn record_seed(first: u64, speed_index: usize, repeats: u64, k: u64) -> u64 {
    first
        .wrapping_add((speed_index as u64).wrapping_mul(repeats))
        .wrapping_add(k)
}

/// One trigger-release test at flow speed `u` (m/s): `record_s` of samples from the release,
/// measured by `inst`; `None` at or beyond flutter (no free decay to identify).
pub fn run(
    rig: &Rig,
    inst: &Instruments,
    u: f64,
    seed: u64,
    simulator: Simulator,
    excitation: Option<&sim::Excitation>,
    record_s: f64,
) -> Option<Record> {
    let t = truth::truth(rig, u)?;
    let dt = inst.reading_dt_s();
    let samples = (record_s * inst.sample_rate_hz).round() as usize;
    let steps = samples * inst.averaging.max(1);
    let motion = match simulator {
        Simulator::Rapier => sim::rapier(rig, &t, excitation, dt, steps, seed),
        Simulator::StateSpace => sim::state_space(rig, &t, excitation, dt, steps, seed),
    };
    let (samples, range) = inst.measure(&motion.accel, seed);
    Some(Record {
        meta: RecordMeta {
            speed_m_s: u,
            seed,
            simulator: match simulator {
                Simulator::Rapier => "rapier".into(),
                Simulator::StateSpace => "state_space".into(),
            },
            width_m: rig.width_m,
            mass_kg_m: rig.mass_kg_m,
            inertia_kg_m2_m: rig.inertia_kg_m2_m,
            air_density: rig.air_density,
            frequency_hz: rig.frequency_hz,
            damping: rig.damping,
            initial_state: rig.trigger_state(),
            instruments: inst.clone(),
            range_m_s2: range,
            truth: t,
            derivatives: format!("{:?}", rig.derivatives).chars().take(200).collect(),
        },
        dt_s: 1.0 / inst.sample_rate_hz,
        samples,
    })
}
