//! Vortex shedding in time (issue 6, item 4): the band-limited excitation of thesis §3.1.2 and
//! §3.2 generated as a random process whose bandwidth (Eq. 78) and spanwise correlation
//! (Eq. 86-87) follow the running response amplitude, driving each mode's equation of motion.
//!
//! Independent of the frequency-domain fixed point (`viv::bridge`): it shares only the section
//! data and laws of `viv::section`/`viv::band` (C̃, δ(σ), R(Δs, σ)). Nothing here uses the band
//! integral I(δ), Eq. 88-90 or the fixed-point iteration; the steady response is whatever the
//! simulated dynamics settle to.
//!
//! Per mode i and mechanism d (heave η, torsion θ) the modal load is Q_d(t) = A_d(σ) ε_d(t):
//! - ε_d is a unit-variance band-limited white noise on [n_i(1 − δ/2), n_i(1 + δ/2)] (Eq. 79),
//!   a sum of K random-phase lines spread evenly (jittered) over the band, each with its own
//!   phase accumulator, so the band can change width at any time without a jump;
//! - A_d² = Σ_jk c_j c_k R(|s_j − s_k|; σ_m,jk) is the variance of Σ_j c_j F_j over sub-points j
//!   of each node's interference length, c_j = ½ρU²C̃ h^(1+d) |φ_d| Δl_j (Eq. 85-89) — the
//!   spanwise correlation integrated by a midpoint rule instead of app. A's lumping;
//! - σ, the running RMS of the modal coordinate, is an exponential moving average (time
//!   constant τ) of the envelope energy (q² + q̇²/ω²)/2; δ_d(σ) uses the antinode amplitude as
//!   `viv::bridge` does, R the pair's mean local amplitude (Eq. 87).
//!
//! Modes are uncorrelated (the thesis's assumption); each is integrated exactly with the
//! first-order hold of [`super::integrator`].

use super::integrator::{sdof, Discrete};
use crate::structure::{MemberKind, Model};
use crate::viv::band::{bandwidth, bandwidth_at_rest};
use crate::wind::Site;
use num_complex::Complex64;
use rand::{RngExt, SeedableRng};
use serde::Serialize;
use std::f64::consts::PI;

/// Where the simulation starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
pub enum VortexStart {
    /// At rest: reaches the solution the frequency domain's damped iteration reaches from rest.
    Rest,
    /// From above: at the largest response the loads allow (harmonic, fully correlated), so the
    /// record settles on the largest stable response (the `Branch::Upper` of `viv::section`).
    Above,
}

/// Options of a vortex-shedding simulation.
#[derive(Clone, Debug)]
pub struct VortexOptions {
    /// Length of the kept record, s.
    pub record_s: f64,
    /// Dropped start, s; `None`: 6 (τ + 1/(ζω)) and at least 600 s.
    pub warmup_s: Option<f64>,
    /// Steps per natural period (time step T_i/steps). The first-order hold passes a line at
    /// the natural frequency with the gain sinc²(1/steps): 0.998 in amplitude at 40.
    pub steps_per_period: usize,
    /// Lines per band process.
    pub lines: usize,
    /// Time constant of the running amplitude, s; `None`: 3/(ζω), three envelope times.
    pub tau_s: Option<f64>,
    pub seed: u64,
    pub start: VortexStart,
}

impl Default for VortexOptions {
    fn default() -> Self {
        VortexOptions {
            record_s: 3600.0,
            warmup_s: None,
            steps_per_period: 40,
            lines: 256,
            tau_s: None,
            seed: 1,
            start: VortexStart::Above,
        }
    }
}

/// One mechanism (a member's heave or torsion load) of one mode.
#[derive(Clone, Debug)]
struct Part {
    /// A(σ_q) on `grid` (RMS modal load per unit modal mass, 1/s² × modal units).
    amp: Vec<f64>,
    /// Largest |φ| of the DOF on the member: σ at the antinode = peak × σ_q.
    peak: f64,
    /// h for heave (σ/h is the law's variable), 1 for torsion (rad).
    scale: f64,
    sigma_cr: f64,
    delta_st: f64,
    delta_min: f64,
    gamma: f64,
}

/// The amplitude-dependent vortex load law of one mode at one wind speed.
#[derive(Clone, Debug)]
pub struct ModalVortexLoad {
    pub frequency_hz: f64,
    pub damping: f64,
    /// σ_q values of the tables (0 first, then geometric).
    grid: Vec<f64>,
    parts: Vec<Part>,
}

/// Sub-points per node interference length for the correlation double sum.
const SUB: usize = 6;

impl ModalVortexLoad {
    /// The load law of mode `mode` (0-based) at reference speed `speed` (m/s), or `None` if no
    /// deck member with vortex data moves in this mode (Eq. 85-89, see the module notes).
    pub fn new(model: &Model, site: &Site, speed: f64, mode: usize) -> Option<Self> {
        let modes = &model.modes;
        let n_i = modes.frequencies_hz[mode];
        let w2 = modes.omega(mode).powi(2);
        let lat = 1 - model.frame.along_axis;
        let rho = site.air_density;
        // Per member and DOF: sub-point positions, weights c_j and |φ| of their node.
        let mut raw: Vec<(usize, usize, Vec<(f64, f64, f64)>, f64, f64)> = Vec::new();
        for (mi, m) in model.members.iter().enumerate() {
            let Some(sec) = m.viv.as_ref() else { continue };
            if m.kind != MemberKind::Deck {
                continue;
            }
            let h = sec.height_m;
            for d in 0..2 {
                let mut pts = Vec::new();
                let (mut peak, mut iu_peak) = (0.0f64, 0.0);
                for (k, &node) in m.nodes.iter().enumerate() {
                    let p = model.nodes[node].position;
                    let pt = site.point(model.frame.height(&p), speed);
                    let u = pt.mean_speed;
                    let phi = modes.shapes[(3 * node + 1 + d, mode)].abs();
                    if phi > peak {
                        peak = phi;
                        iu_peak = if u > 0.0 { pt.sigma_u / u } else { 0.0 };
                    }
                    let f =
                        0.5 * rho * u * u * sec.c_rms[d].at(u / (h * n_i)) * h.powi(d as i32 + 1);
                    let l = m.interference_m[k];
                    if f * phi == 0.0 || l <= 0.0 {
                        continue;
                    }
                    for j in 0..SUB {
                        let s = p[lat] + l * ((j as f64 + 0.5) / SUB as f64 - 0.5);
                        pts.push((s, f * phi * l / SUB as f64, phi));
                    }
                }
                if !pts.is_empty() {
                    raw.push((mi, d, pts, peak, iu_peak));
                }
            }
        }
        if raw.is_empty() {
            return None;
        }
        // The σ_q grid reaches past the harmonic, fully correlated response of every part.
        let zeta = modes.damping[mode];
        let full: f64 = raw
            .iter()
            .map(|(_, _, pts, ..)| {
                let a: f64 = pts.iter().map(|p| p.1).sum();
                (a / w2 / (2.0 * zeta)).powi(2)
            })
            .sum::<f64>()
            .sqrt();
        let small = raw
            .iter()
            .map(|(mi, d, _, peak, _)| {
                let sec = model.members[*mi].viv.as_ref().unwrap();
                let scale = if *d == 0 { sec.height_m } else { 1.0 };
                1e-3 * sec.sigma_cr[*d] * scale / peak
            })
            .fold(f64::INFINITY, f64::min)
            .min(1e-3 * full);
        let top = 4.0 * full;
        let n_grid = 96;
        let mut grid = vec![0.0];
        grid.extend(
            (0..n_grid).map(|k| small * (top / small).powf(k as f64 / (n_grid - 1) as f64)),
        );
        let parts = raw
            .into_iter()
            .map(|(mi, d, pts, peak, iu)| {
                let m = &model.members[mi];
                let sec = m.viv.as_ref().unwrap();
                let (h, b) = (sec.height_m, m.aero.width_m);
                let amp = grid
                    .iter()
                    .map(|&sq| {
                        let mut v = 0.0;
                        for (j, pj) in pts.iter().enumerate() {
                            v += pj.1 * pj.1;
                            for pk in &pts[j + 1..] {
                                let sm = 0.5 * (pj.2 + pk.2) * sq;
                                let (re, rt) = sec.correlation.at(pj.0 - pk.0, sm, sm, h, b);
                                v += 2.0 * pj.1 * pk.1 * if d == 0 { re } else { rt };
                            }
                        }
                        v.max(0.0).sqrt()
                    })
                    .collect();
                let iu = if sec.turbulence_reduction { iu } else { 0.0 };
                Part {
                    amp,
                    peak,
                    scale: if d == 0 { h } else { 1.0 },
                    sigma_cr: sec.sigma_cr[d],
                    delta_st: bandwidth_at_rest(sec.delta0[d], sec.k_u[d], iu),
                    delta_min: sec.delta_min[d],
                    gamma: sec.gamma[d],
                }
            })
            .collect();
        Some(ModalVortexLoad {
            frequency_hz: n_i,
            damping: zeta,
            grid,
            parts,
        })
    }

    /// The largest response the loads allow: harmonic at resonance and fully correlated, σ_q.
    pub fn upper_bound(&self) -> f64 {
        let top = *self.grid.last().unwrap();
        top / 4.0
    }

    fn interp(&self, table: &[f64], sq: f64) -> f64 {
        let g = &self.grid;
        if sq <= 0.0 {
            return table[0];
        }
        if sq >= g[g.len() - 1] {
            return table[g.len() - 1];
        }
        let k = g.partition_point(|&x| x <= sq).clamp(1, g.len() - 1);
        let t = (sq - g[k - 1]) / (g[k] - g[k - 1]);
        table[k - 1] + t * (table[k] - table[k - 1])
    }

    /// (A_d, δ_d) of every mechanism at the running modal σ_q (Eq. 78, 85-89).
    fn state(&self, sq: f64) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.parts.iter().map(move |p| {
            let a = self.interp(&p.amp, sq);
            let s = p.peak * sq / p.scale;
            (
                a,
                bandwidth(s, p.sigma_cr, p.delta_st, p.delta_min, p.gamma),
            )
        })
    }
}

/// A unit-variance band-limited white noise on [ω(1 − δ/2), ω(1 + δ/2)] (Eq. 79) whose width
/// may change at any step: K lines with random phases, line k at relative offset x_k ∈ [−1, 1]
/// (one per cell of width 2/K, jittered), advanced by phasor rotation.
struct BandProcess {
    omega: f64,
    x: Vec<f64>,
    phasor: Vec<Complex64>,
    rot: Vec<Complex64>,
    norm: f64,
}

impl BandProcess {
    fn new(omega: f64, lines: usize, rng: &mut rand_chacha::ChaCha8Rng) -> Self {
        let x = (0..lines)
            .map(|k| -1.0 + (2.0 * k as f64 + rng.random::<f64>()) / lines as f64)
            .collect();
        let phasor = (0..lines)
            .map(|_| Complex64::from_polar(1.0, 2.0 * PI * rng.random::<f64>()))
            .collect();
        BandProcess {
            omega,
            x,
            phasor,
            rot: vec![Complex64::new(1.0, 0.0); lines],
            norm: (2.0 / lines as f64).sqrt(),
        }
    }

    fn set_bandwidth(&mut self, delta: f64, dt: f64) {
        for (r, x) in self.rot.iter_mut().zip(&self.x) {
            *r = Complex64::from_polar(1.0, self.omega * (1.0 + 0.5 * delta * x) * dt);
        }
    }

    fn value(&self) -> f64 {
        self.norm * self.phasor.iter().map(|p| p.re).sum::<f64>()
    }

    fn advance(&mut self, renormalise: bool) {
        for (p, r) in self.phasor.iter_mut().zip(&self.rot) {
            *p *= r;
            if renormalise {
                *p /= p.norm();
            }
        }
    }
}

/// A simulated vortex-induced record of one mode.
#[derive(Clone, Debug, Serialize)]
pub struct VortexRecord {
    pub mode: usize,
    pub seed: u64,
    pub dt_s: f64,
    pub warmup_s: f64,
    pub tau_s: f64,
    /// RMS of the modal coordinate over the kept record.
    pub sigma_q: f64,
    /// The running σ_q, one value per natural period over the whole run (warm-up included).
    pub running: Vec<f64>,
    /// The modal coordinate over the kept record, every step.
    #[serde(skip)]
    pub q: Vec<f64>,
}

/// Simulates the vortex-induced response of mode `mode` (0-based) under `load` (thesis
/// Eq. 78-79, 85-89 in time; see the module notes).
pub fn simulate_mode(load: &ModalVortexLoad, mode: usize, opt: &VortexOptions) -> VortexRecord {
    let omega = 2.0 * PI * load.frequency_hz;
    let zeta = load.damping;
    let spp = opt.steps_per_period.max(8);
    let dt = 2.0 * PI / omega / spp as f64;
    let t_env = 1.0 / (zeta * omega);
    let tau = opt.tau_s.unwrap_or(3.0 * t_env);
    let warm = opt.warmup_s.unwrap_or((6.0 * (tau + t_env)).max(600.0));
    let (a, b) = sdof(omega, zeta);
    let d = Discrete::new(&a, &b, dt);
    let (phi, g0, g1) = (&d.phi, &d.gamma0, &d.gamma1);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(opt.seed);
    let mut bands: Vec<BandProcess> = load
        .parts
        .iter()
        .map(|_| BandProcess::new(omega, opt.lines.max(8), &mut rng))
        .collect();
    let (mut q, mut v) = (0.0, 0.0);
    let mut s2 = 0.0;
    if opt.start == VortexStart::Above {
        q = 2f64.sqrt() * load.upper_bound();
        s2 = load.upper_bound().powi(2);
    }
    let n_warm = (warm / dt).ceil() as usize;
    let n_rec = (opt.record_s / dt).ceil() as usize;
    let mut rec = Vec::with_capacity(n_rec);
    let mut running = Vec::with_capacity((n_warm + n_rec) / spp + 1);
    let mut amps: Vec<f64> = vec![0.0; bands.len()];
    let update = |s2: f64, bands: &mut [BandProcess], amps: &mut [f64]| {
        for (k, (aa, dl)) in load.state(s2.sqrt()).enumerate() {
            amps[k] = aa;
            bands[k].set_bandwidth(dl, dt);
        }
    };
    update(s2, &mut bands, &mut amps);
    let force = |bands: &[BandProcess], amps: &[f64]| -> f64 {
        bands.iter().zip(amps).map(|(b, a)| a * b.value()).sum()
    };
    let mut f0 = force(&bands, &amps);
    let alpha = dt / tau;
    for step in 0..n_warm + n_rec {
        for b in bands.iter_mut() {
            b.advance(step % 4096 == 4095);
        }
        let f1 = force(&bands, &amps);
        let (qn, vn) = (
            phi[(0, 0)] * q + phi[(0, 1)] * v + g0[(0, 0)] * f0 + g1[(0, 0)] * (f1 - f0),
            phi[(1, 0)] * q + phi[(1, 1)] * v + g0[(1, 0)] * f0 + g1[(1, 0)] * (f1 - f0),
        );
        q = qn;
        v = vn;
        f0 = f1;
        let e = 0.5 * (q * q + v * v / (omega * omega));
        s2 += alpha * (e - s2);
        if step % spp == 0 {
            running.push(s2.sqrt());
            // The band and the correlation follow σ once per period.
            update(s2, &mut bands, &mut amps);
            f0 = force(&bands, &amps);
        }
        if step >= n_warm {
            rec.push(q);
        }
    }
    let mean = rec.iter().sum::<f64>() / rec.len().max(1) as f64;
    let var = rec.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / rec.len().max(1) as f64;
    VortexRecord {
        mode: mode + 1,
        seed: opt.seed,
        dt_s: dt,
        warmup_s: warm,
        tau_s: tau,
        sigma_q: var.sqrt(),
        running,
        q: rec,
    }
}

/// Builds the load law and simulates every mode with vortex data at `speed` (m/s); modes
/// without any are left out. Parallel over modes with the `parallel` feature.
pub fn simulate(model: &Model, site: &Site, speed: f64, opt: &VortexOptions) -> Vec<VortexRecord> {
    let one =
        |i: usize| ModalVortexLoad::new(model, site, speed, i).map(|l| simulate_mode(&l, i, opt));
    let n = model.modes.len();
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        (0..n).into_par_iter().filter_map(one).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        (0..n).filter_map(one).collect()
    }
}
