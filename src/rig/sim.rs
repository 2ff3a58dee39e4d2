//! Simulating the rig: with rapier3d (the rig as built, issue 7 item 1) and directly from the
//! linear state space of Eq. 99 (the check that rapier adds nothing of its own).
//!
//! Rapier must not invent damping (DESIGN.md): its joint springs add damping of about ω·dt/(2n)
//! and its sub-stepping gives applied forces negative damping. So the body has no joints and no
//! collider; it gets one solver iteration per step, and every force — the eight springs, the
//! viscous dampers that give Table 1's ζ, the self-excited forces of Eq. 17 and the optional
//! excitation — is computed here from its pose and velocity and applied before each step.

use super::model::Rig;
use super::truth::{system_matrix, Truth};
use crate::time::integrator::Discrete;
use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rapier3d_f64::prelude::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Optional excitation besides the self-excited forces (the rig file's `[excitation]`).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Excitation {
    /// Vertical turbulence σ_w/U (0: smooth flow) and its integral length scale, m: an
    /// exponentially correlated w(t), quasi-steady flat-plate loads V = −½ρU²B·2π w/U,
    /// M = ½ρU²B²·(π/2) w/U.
    pub turbulence_intensity_w: f64,
    pub turbulence_scale_m: f64,
    /// Harmonic vortex shedding (Eq. 67): RMS coefficients C̃_η, C̃_θ of V = ½ρU²h C̃ √2 sin(2π n_s t),
    /// M = ½ρU²h² C̃ √2 sin(2π n_s t), at n_s = St U/h.
    pub vortex_c_rms: [f64; 2],
    pub strouhal: f64,
}

/// The simulated motion at the internal rate: accelerations (η̈, θ̈) at the start of every step.
#[derive(Clone, Debug)]
pub struct Motion {
    pub dt_s: f64,
    pub accel: Vec<[f64; 2]>,
    /// (η, θ) at every step, for plots.
    pub disp: Vec<[f64; 2]>,
}

/// The excitation's forces per unit length (V down, M nose-up) at every step.
fn excitation_series(
    rig: &Rig,
    u: f64,
    ex: Option<&Excitation>,
    dt: f64,
    steps: usize,
    seed: u64,
) -> Vec<[f64; 2]> {
    let Some(ex) = ex else {
        return vec![[0.0; 2]; steps];
    };
    let q = 0.5 * rig.air_density * u * u;
    let (b, h) = (rig.width_m, rig.height_m);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x7269_6700);
    let sigma = ex.turbulence_intensity_w * u;
    let r = if ex.turbulence_scale_m > 0.0 {
        (-dt * u / ex.turbulence_scale_m).exp()
    } else {
        0.0
    };
    let n0: f64 = StandardNormal.sample(&mut rng);
    let mut w = sigma * n0;
    let ns = ex.strouhal * u / h;
    let phase = 2.0 * PI * rand::RngExt::random::<f64>(&mut rng);
    (0..steps)
        .map(|k| {
            let t = k as f64 * dt;
            let s = 2f64.sqrt() * (2.0 * PI * ns * t + phase).sin();
            let f = [
                -q * b * 2.0 * PI * w / u.max(1e-9) + q * h * ex.vortex_c_rms[0] * s,
                q * b * b * 0.5 * PI * w / u.max(1e-9) + q * h * h * ex.vortex_c_rms[1] * s,
            ];
            let n: f64 = StandardNormal.sample(&mut rng);
            w = r * w + sigma * (1.0 - r * r).sqrt() * n;
            f
        })
        .collect()
}

/// Self-excited forces per unit length of Eq. 17 with the truth's derivatives at its in-wind
/// frequencies, as two rows over [η, θ, η̇, θ̇]: (V down, M nose-up) = rows · x. They are the
/// aerodynamic parts of the rows of Eq. 100 times m and J (computed once per run).
fn self_excited_rows(rig: &Rig, t: &Truth) -> [[f64; 4]; 2] {
    let a = system_matrix(rig, &t.derivatives, t.omega);
    let (w0, w1) = (rig.omega(0), rig.omega(1));
    let (z0, z1) = (rig.damping[0], rig.damping[1]);
    let (m, j) = (rig.mass_kg_m, rig.inertia_kg_m2_m);
    [
        [
            (a[(2, 0)] + w0 * w0) * m,
            a[(2, 1)] * m,
            (a[(2, 2)] + 2.0 * z0 * w0) * m,
            a[(2, 3)] * m,
        ],
        [
            a[(3, 0)] * j,
            (a[(3, 1)] + w1 * w1) * j,
            a[(3, 2)] * j,
            (a[(3, 3)] + 2.0 * z1 * w1) * j,
        ],
    ]
}

/// Simulates a trigger release at flow speed `truth.speed_m_s` with rapier3d for `steps` steps
/// of `dt_s` (thesis §4.1.1: the leeward edge lifted by `rig.trigger_lift_m` and released).
pub fn rapier(
    rig: &Rig,
    truth: &Truth,
    ex: Option<&Excitation>,
    dt_s: f64,
    steps: usize,
    seed: u64,
) -> Motion {
    let u = truth.speed_m_s;
    let springs = rig.springs();
    let rest: Vec<f64> = springs
        .iter()
        .map(|s| {
            let d = [0, 1, 2].map(|i| s.body_point[i] - s.anchor[i]);
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
        })
        .collect();
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::ZERO;
    world.integration_parameters.dt = dt_s;
    world.integration_parameters.num_solver_iterations = 1;
    let (m, j) = (rig.total_mass(), rig.total_inertia());
    let [eta0, theta0] = rig.trigger_state();
    let body = RigidBodyBuilder::dynamic()
        .translation(Vector::new(0.0, -eta0, 0.0))
        .rotation(AngVector::new(0.0, 0.0, -theta0))
        .additional_mass_properties(MassProperties::new(
            Vector::ZERO,
            m,
            AngVector::new(j, j, j),
        ))
        .locked_axes(
            LockedAxes::TRANSLATION_LOCKED_X
                | LockedAxes::TRANSLATION_LOCKED_Z
                | LockedAxes::ROTATION_LOCKED_X
                | LockedAxes::ROTATION_LOCKED_Y,
        )
        .linear_damping(0.0)
        .angular_damping(0.0)
        .gyroscopic_forces_enabled(false)
        .can_sleep(false)
        .build();
    let handle = world.bodies.insert(body);
    let ext = excitation_series(rig, u, ex, dt_s, steps, seed);
    let aero = self_excited_rows(rig, truth);
    let c = [
        2.0 * rig.damping[0] * rig.omega(0) * m,
        2.0 * rig.damping[1] * rig.omega(1) * j,
    ];
    let mut out = Motion {
        dt_s,
        accel: Vec::with_capacity(steps),
        disp: Vec::with_capacity(steps),
    };
    for f_ext in ext.iter().take(steps) {
        let b = &mut world.bodies[handle];
        let p = b.translation();
        let rz = b.rotation().to_scaled_axis().z;
        let v = b.linvel();
        let wz = b.angvel().z;
        let x = [-p.y, -rz, -v.y, -wz];
        // Springs: exact geometry (body point rotated about z and translated).
        let (sn, cs) = rz.sin_cos();
        let (mut fy, mut fx, mut tz) = (0.0, 0.0, 0.0);
        for (s, l0) in springs.iter().zip(&rest) {
            let bx = cs * s.body_point[0] - sn * s.body_point[1];
            let by = sn * s.body_point[0] + cs * s.body_point[1];
            let px = bx + p.x;
            let py = by + p.y;
            let d = [px - s.anchor[0], py - s.anchor[1]];
            let l = (d[0] * d[0] + d[1] * d[1] + (s.body_point[2] - s.anchor[2]).powi(2)).sqrt();
            let f = -s.stiffness_n_m * (l - l0) / l;
            let (gx, gy) = (f * d[0], f * d[1]);
            fx += gx;
            fy += gy;
            tz += bx * gy - by * gx;
        }
        let ae = [0, 1].map(|r| (0..4).map(|c| aero[r][c] * x[c]).sum::<f64>());
        let len = rig.length_m;
        // V and M act down and nose-up: −y force and −z torque.
        fy += -c[0] * v.y - (ae[0] + f_ext[0]) * len;
        tz += -c[1] * wz - (ae[1] + f_ext[1]) * len;
        b.reset_forces(false);
        b.reset_torques(false);
        b.add_force(Vector::new(fx, fy, 0.0), true);
        b.add_torque(AngVector::new(0.0, 0.0, tz), true);
        out.disp.push([x[0], x[1]]);
        out.accel.push([-fy / m, -tz / j]);
        world.step();
    }
    out
}

/// The same release simulated exactly from the state space of Eq. 99 (first-order hold of the
/// excitation): the reference a rapier record must reproduce.
pub fn state_space(
    rig: &Rig,
    truth: &Truth,
    ex: Option<&Excitation>,
    dt_s: f64,
    steps: usize,
    seed: u64,
) -> Motion {
    let a4 = system_matrix(rig, &truth.derivatives, truth.omega);
    let a = DMatrix::from_fn(4, 4, |i, j| a4[(i, j)]);
    let mut b = DMatrix::zeros(4, 2);
    b[(2, 0)] = 1.0 / rig.mass_kg_m;
    b[(3, 1)] = 1.0 / rig.inertia_kg_m2_m;
    let d = Discrete::new(&a, &b, dt_s);
    let ext = excitation_series(rig, truth.speed_m_s, ex, dt_s, steps + 1, seed);
    let [eta0, theta0] = rig.trigger_state();
    let mut z = DVector::from_vec(vec![eta0, theta0, 0.0, 0.0]);
    let mut out = Motion {
        dt_s,
        accel: Vec::with_capacity(steps),
        disp: Vec::with_capacity(steps),
    };
    for k in 0..steps {
        let u0 = DVector::from_vec(vec![ext[k][0], ext[k][1]]);
        let u1 = DVector::from_vec(vec![ext[k + 1][0], ext[k + 1][1]]);
        let zd = &a * &z + &b * &u0;
        out.disp.push([z[0], z[1]]);
        out.accel.push([zd[2], zd[3]]);
        z = d.step(&z, &u0, &u1);
    }
    out
}
