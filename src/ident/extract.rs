//! The identification chain of thesis §4.1.3 for one record.

use super::arma::{delayed_iv, iv_step, ols, simulate, transition, Arma};
use super::filter::band_pass;
use super::logm::logm4;
use super::output_error;
use crate::rig::model::Rig;
use crate::rig::truth::{derivatives_from_matrix, modes};
use crate::rig::Record;
use nalgebra::{Matrix4, Vector4};
use serde::Serialize;
use std::f64::consts::PI;

/// The estimator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Method {
    /// Ordinary least squares (Eq. 111).
    Ols,
    /// Instrumental variables (Eq. 115), iterated to convergence.
    Iv,
    /// The IV estimate refined by output error (the maximum-likelihood criterion for white
    /// measurement noise, [`super::output_error`]): the same ARMA model, its noise-free response
    /// fitted to the record.
    OutputError,
}

/// Options of [`identify`].
#[derive(Clone, Debug)]
pub struct IdentOptions {
    pub method: Method,
    /// Ideal band-pass, Hz (the thesis: 1-100 Hz); `None` (the default): no filter. A band-pass
    /// is not a free response's friend: the release makes the acceleration jump, an ideal filter
    /// rings about the jump and its output no longer obeys Eq. 104 (measured: noise-free errors
    /// of the order of the derivatives themselves with 4-25 Hz), so it is off unless asked for.
    pub band_hz: Option<(f64, f64)>,
    /// Time-origin shift past the trigger, s (Table 2: 0-0.2 s).
    pub shift_s: f64,
    /// Samples used after the shift (Table 2: 500-6000); `None`: all.
    pub samples: Option<usize>,
    /// Still-air circular frequencies (rad/s) and damping ratios that Eq. 100 subtracts; `None`:
    /// the record's nominal rig data.
    pub still_air: Option<([f64; 2], [f64; 2])>,
    /// Block averaging of this many samples before the identification (1: none). A block mean
    /// of a free decay is again a sum of the same damped exponentials, so Eq. 104 stays exact at
    /// the coarser step, while white noise loses a factor `decimate` in variance (as the
    /// converter's own averaging of 100 readings does).
    pub decimate: usize,
    /// IV iterations and their relative tolerance on [F1 F2].
    pub max_iterations: usize,
    pub tolerance: f64,
    /// Outer iterations of the initial conditions (Eq. 116).
    pub initial_condition_iterations: usize,
}

impl Default for IdentOptions {
    fn default() -> Self {
        IdentOptions {
            method: Method::OutputError,
            band_hz: None,
            shift_s: 0.0,
            samples: None,
            still_air: None,
            decimate: 3,
            max_iterations: 100,
            tolerance: 1e-10,
            initial_condition_iterations: 4,
        }
    }
}

/// What was identified from one record.
#[derive(Clone, Debug, Serialize)]
pub struct Identified {
    pub speed_m_s: f64,
    pub method: Method,
    /// H1*..H4*, A1*..A4*.
    pub derivatives: [f64; 8],
    /// In-wind circular frequencies (rad/s), damping ratios, and U/(ñB) of heave and torsion.
    pub omega: [f64; 2],
    pub damping: [f64; 2],
    pub reduced_velocity: [f64; 2],
    /// Aerodynamic damping ratios ζ̃ − ζ (Fig. 16).
    pub aerodynamic_damping: [f64; 2],
    pub iterations: usize,
    pub converged: bool,
    /// Standard errors of H1*..A4* (output error only): the Cramér–Rao bound at the estimate,
    /// from the residuals' covariance, carried through Eq. 110 and 100 to first order.
    pub standard_error: Option<[f64; 8]>,
    /// The identified system matrix A (Eq. 110), row-major.
    pub system_matrix: [[f64; 4]; 4],
    /// Measured (filtered) and fitted heave and torsion accelerations, m/s² and rad/s² (Fig. 17).
    #[serde(skip)]
    pub measured: Vec<[f64; 2]>,
    #[serde(skip)]
    pub fitted: Vec<[f64; 2]>,
    pub dt_s: f64,
}

/// Why a record could not be identified.
#[derive(Debug, thiserror::Error)]
pub enum IdentError {
    #[error("{0} samples after the shift; expected at least 32")]
    TooShort(usize),
    #[error("the least-squares normal equations are singular (a silent or constant record?)")]
    Singular,
    #[error("the identified transition matrix has no real logarithm (eigenvalue on the negative real axis: sample faster)")]
    NoLogarithm,
    #[error("the identified system does not have two oscillating modes")]
    Modes,
}

/// A = R̃ Ã R̃⁻¹ (Eq. 109-110) from [F1 F2] at sampling interval `dt`.
pub fn system_matrix(f: &Arma, dt: f64) -> Option<Matrix4<f64>> {
    let at = logm4(&transition(f))? / dt;
    let mut r = Matrix4::identity();
    for c in 0..4 {
        r[(2, c)] = at[(0, c)];
        r[(3, c)] = at[(1, c)];
    }
    // R̃ = [[I, 0], [ã11, ã12]]: its first block row is [I, 0].
    for c in 0..4 {
        r[(0, c)] = if c == 0 { 1.0 } else { 0.0 };
        r[(1, c)] = if c == 1 { 1.0 } else { 0.0 };
    }
    Some(r * at * r.try_inverse()?)
}

/// The accelerations (Ẍ) at samples 0..n from the initial state `y_b` at the trigger shifted
/// by `shift` samples (Eq. 99, 101, 116): Ẍ_k = lower half of A B^(k+shift) Y_b, with Ẍ_{−1}
/// = lower half of A B⁻¹ Y_b when shift = 0.
fn consistent_start(
    a: &Matrix4<f64>,
    dt: f64,
    y_b: Vector4<f64>,
    shift: f64,
) -> ([f64; 2], [f64; 2]) {
    let b = (a * dt).exp();
    let y = (a * (dt * shift)).exp() * y_b;
    let d0 = a * y;
    let d1 = a * (b * y);
    ([d0[2], d0[3]], [d1[2], d1[3]])
}

/// Identifies the eight derivatives from `rec` (thesis §4.1.3).
pub fn identify(rec: &Record, opt: &IdentOptions) -> Result<Identified, IdentError> {
    let m = &rec.meta;
    let k_dec = opt.decimate.max(1);
    let dt = rec.dt_s * k_dec as f64;
    let mut rig = Rig::karkinen();
    rig.width_m = m.width_m;
    rig.mass_kg_m = m.mass_kg_m;
    rig.inertia_kg_m2_m = m.inertia_kg_m2_m;
    rig.air_density = m.air_density;
    rig.frequency_hz = m.frequency_hz;
    rig.damping = m.damping;
    if let Some((w, z)) = opt.still_air {
        rig.frequency_hz = [w[0] / (2.0 * PI), w[1] / (2.0 * PI)];
        rig.damping = z;
    }
    let raw = rec.heave_torsion();
    let shift0 = (opt.shift_s / rec.dt_s).round() as usize;
    let end0 = opt
        .samples
        .map_or(raw.len(), |n| (shift0 + n).min(raw.len()));
    let all: Vec<[f64; 2]> = raw[shift0.min(end0)..end0]
        .chunks_exact(k_dec)
        .map(|c| {
            let n = c.len() as f64;
            [
                c.iter().map(|v| v[0]).sum::<f64>() / n,
                c.iter().map(|v| v[1]).sum::<f64>() / n,
            ]
        })
        .collect();
    // The trigger lies this many (decimated) steps before the first sample.
    let shift_steps = shift0 as f64 / k_dec as f64;
    if all.len() <= 32 {
        return Err(IdentError::TooShort(all.len()));
    }
    let x = match opt.band_hz {
        Some((lo, hi)) => band_pass(&all, dt, lo, hi),
        None => all,
    };
    let n = x.len();
    let mut f = ols(&x).ok_or(IdentError::Singular)?;
    let mut iterations = 0;
    let mut converged = true;
    let y_b = Vector4::new(m.initial_state[0], m.initial_state[1], 0.0, 0.0);
    let mut z = simulate(&f, x[0], x[1], n);
    if matches!(opt.method, Method::Iv | Method::OutputError) {
        converged = false;
        f = delayed_iv(&x).ok_or(IdentError::Singular)?;
        for _ in 0..opt.initial_condition_iterations.max(1) {
            // Eq. 116: initial accelerations consistent with the trigger state and the current A
            // (the data's first two samples if the current estimate has no logarithm).
            let Some(a) = system_matrix(&f, dt) else {
                break;
            };
            let (z0, z1) = consistent_start(&a, dt, y_b, shift_steps);
            // The trigger's state is known only up to the rig's zero level and the gains: scale
            // the consistent start to the data's (least squares on the first period).
            let per = ((2.0 * PI / rig.omega(0)) / dt).ceil() as usize;
            let probe = simulate(&f, z0, z1, per.min(n));
            let (mut num, mut den) = (0.0, 0.0);
            for (p, q) in probe.iter().zip(&x) {
                num += p[0] * q[0] + p[1] * q[1];
                den += p[0] * p[0] + p[1] * p[1];
            }
            let s = if den > 0.0 { num / den } else { 1.0 };
            let (z0, z1) = ([s * z0[0], s * z0[1]], [s * z1[0], s * z1[1]]);
            for _ in 0..opt.max_iterations {
                iterations += 1;
                z = simulate(&f, z0, z1, n);
                // A diverging iteration (an unstable instrument, singular equations) stops at
                // the last good estimate, reported as not converged.
                let Some(g) = iv_step(&x, &z) else {
                    break;
                };
                let change = (g - f).norm() / f.norm().max(1e-300);
                f = g;
                if change < opt.tolerance {
                    converged = true;
                    break;
                }
            }
        }
        z = simulate(&f, z[0], z[1], n);
    }
    let mut parameter_cov = None;
    if opt.method == Method::OutputError {
        if let Some(fit) =
            output_error::refine(&x, f, z[0], z[1], opt.max_iterations, opt.tolerance)
        {
            iterations += fit.iterations;
            converged = fit.converged;
            f = fit.f;
            z = simulate(&f, fit.z0, fit.z1, n);
            parameter_cov = output_error::parameter_covariance(&fit, n);
        }
    }
    // Eq. 100 from the system matrix A (Eq. 110) and its modes.
    let from_matrix = |a: &Matrix4<f64>| -> Option<([f64; 8], [(f64, f64); 2])> {
        let md = modes(a, rig.width_m)?;
        Some((derivatives_from_matrix(&rig, a, [md[0].0, md[1].0]), md))
    };
    let derivatives_of = |f: &Arma| Some(from_matrix(&system_matrix(f, dt)?)?.0);
    let a = system_matrix(&f, dt).ok_or(IdentError::NoLogarithm)?;
    let (derivatives, md) = from_matrix(&a).ok_or(IdentError::Modes)?;
    let omega = [md[0].0, md[1].0];
    // First-order propagation of the parameters' covariance: central differences of the chain
    // F → A (Eq. 110) → derivatives (Eq. 100) in each entry of [F1 F2].
    let standard_error = parameter_cov.and_then(|c| {
        let mut g = nalgebra::SMatrix::<f64, 8, 8>::zeros();
        for j in 0..8 {
            let h = 1e-7 * f[(j / 4, j % 4)].abs().max(1e-3);
            let (mut fp, mut fm) = (f, f);
            fp[(j / 4, j % 4)] += h;
            fm[(j / 4, j % 4)] -= h;
            let (dp, dm) = (derivatives_of(&fp)?, derivatives_of(&fm)?);
            for i in 0..8 {
                g[(i, j)] = (dp[i] - dm[i]) / (2.0 * h);
            }
        }
        let cff = c.fixed_view::<8, 8>(0, 0).into_owned();
        let v = g * cff * g.transpose();
        let se: [f64; 8] = std::array::from_fn(|i| v[(i, i)].max(0.0).sqrt());
        se.iter().all(|s| s.is_finite()).then_some(se)
    });
    let u = m.speed_m_s;
    let mut sm = [[0.0; 4]; 4];
    for (i, row) in sm.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = a[(i, j)];
        }
    }
    Ok(Identified {
        speed_m_s: u,
        method: opt.method,
        derivatives,
        omega,
        damping: [md[0].1, md[1].1],
        reduced_velocity: [
            2.0 * PI * u / (omega[0] * rig.width_m),
            2.0 * PI * u / (omega[1] * rig.width_m),
        ],
        aerodynamic_damping: [md[0].1 - rig.damping[0], md[1].1 - rig.damping[1]],
        iterations,
        converged,
        standard_error,
        system_matrix: sm,
        measured: x,
        fitted: z,
        dt_s: dt,
    })
}
