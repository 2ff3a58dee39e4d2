//! Vortex-induced and signature-turbulence response of the full bridge (thesis §3.2-3.3):
//! per mode, uncorrelated between modes as the thesis assumes. Vortex shedding: Eq. 86-91 with
//! the band-limited white-noise load of Eq. 79, the amplitude-dependent bandwidth (Eq. 78) and
//! correlation (Eq. 86-87), solved by fixed-point iteration on the modal σ. Signature
//! turbulence: Eq. 95-96 with exponential coherence (Eq. 44) and the lumping correction of
//! app. A.

use super::band::{band_integral, bandwidth, bandwidth_at_rest, peak_factor};
use super::fixed_point::{solve, FixedPoint};
use crate::aero::vortex::{VivCorrelation, VivSection};
use crate::stats::peak_factor as davenport_peak_factor;
use crate::structure::lumping::{corrected_pair_correlation, j_self};
use crate::structure::{MemberKind, Model};
use crate::wind::Site;
use serde::Serialize;
use std::f64::consts::PI;

/// One loaded deck node with vortex-shedding data.
struct VivNode {
    member: usize,
    node: usize,
    /// Position along the member (lateral wind-frame coordinate), m.
    s: f64,
    l: f64,
    /// Position in the member's node list and the parts (h⁻, h⁺) of `l` toward its neighbours.
    pos: usize,
    half: [f64; 2],
    /// Mean speed, m/s, and turbulence intensity I_u at the node.
    speed: f64,
    iu: f64,
}

/// Vortex-induced response of one mode.
#[derive(Clone, Debug, Serialize)]
pub struct ModeVortex {
    /// 1-based.
    pub mode: usize,
    pub frequency_hz: f64,
    /// σ of the modal coordinate (mass-normalised modes).
    pub sigma_q: f64,
    /// Bandwidths δ_η, δ_θ at the solution (Eq. 78).
    pub bandwidth: [f64; 2],
    /// Eq. 84 with the bandwidth of the mechanism that carries most of the variance.
    pub peak_factor: f64,
    pub iterations: usize,
    pub converged: bool,
    /// Every stable solution σ_q; more than one: the amplitude law allows two responses.
    pub stable_solutions: Vec<f64>,
}

/// Signature-turbulence response of one mode.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct ModeSignature {
    pub mode: usize,
    pub frequency_hz: f64,
    pub sigma_q: f64,
    /// Eq. 63 at ν = n_i.
    pub peak_factor: f64,
}

fn viv_nodes(model: &Model, site: &Site, speed: f64) -> Vec<VivNode> {
    let frame = &model.frame;
    let lat = 1 - frame.along_axis;
    let mut out = Vec::new();
    for (mi, m) in model.members.iter().enumerate() {
        if m.viv.is_none() || m.kind != MemberKind::Deck {
            continue;
        }
        let pts: Vec<[f64; 3]> = m.nodes.iter().map(|k| model.nodes[*k].position).collect();
        let seg: Vec<f64> = pts
            .windows(2)
            .map(|w| frame.projected_length(&w[0], &w[1]))
            .collect();
        let half = crate::structure::lumping::tributary_halves(&seg, &m.interference_m);
        for (k, &node) in m.nodes.iter().enumerate() {
            let p = model.nodes[node].position;
            let z = frame.height(&p);
            let pt = site.point(z, speed);
            out.push(VivNode {
                member: mi,
                node,
                s: p[lat],
                l: m.interference_m[k],
                pos: k,
                half: half[k],
                speed: pt.mean_speed,
                iu: if pt.mean_speed > 0.0 {
                    pt.sigma_u / pt.mean_speed
                } else {
                    0.0
                },
            });
        }
    }
    out
}

/// The self term (1/l²)∫∫ R over a node's interference length for the correlation models of
/// Eq. 85-86 (app. A's J_AA generalised): with x = h t² the Ehsan & Bosch integrand is smooth
/// in t, and 24-point Gauss-Legendre integrates it to round-off for the lengths in use.
fn self_correlation(corr: &VivCorrelation, decay: f64, l: f64, h: f64) -> f64 {
    match corr {
        VivCorrelation::Full => 1.0,
        VivCorrelation::Exponential { .. } => j_self(decay / h, l),
        VivCorrelation::EhsanBosch { .. } => {
            // (2/l²) ∫_0^T (l − h t²) e^(−decay t) 2 h t dt, T = √(l/h); R = e^(−decay √(x/h)).
            let t_max = (l / h).sqrt();
            let (x, w) = gauss_legendre_24();
            let (x, w) = (&x, &w);
            let mut acc = 0.0;
            for (xi, wi) in x.iter().zip(w.iter()) {
                let t = 0.5 * t_max * (xi + 1.0);
                acc += wi * (l - h * t * t) * (-decay * t).exp() * 2.0 * h * t;
            }
            2.0 / (l * l) * acc * 0.5 * t_max
        }
    }
}

fn gauss_legendre_24() -> ([f64; 24], [f64; 24]) {
    static RULE: std::sync::OnceLock<([f64; 24], [f64; 24])> = std::sync::OnceLock::new();
    *RULE.get_or_init(gauss_legendre_24_compute)
}

fn gauss_legendre_24_compute() -> ([f64; 24], [f64; 24]) {
    // Nodes and weights by Newton iteration on P_24 (computed, not tabulated).
    const N: usize = 24;
    // (P_N(z), P_N'(z)) by the three-term recurrence.
    let legendre = |z: f64| {
        let (mut p0, mut p1) = (1.0, z);
        for k in 2..=N {
            let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
            p0 = p1;
            p1 = p2;
        }
        (p1, N as f64 * (z * p1 - p0) / (z * z - 1.0))
    };
    let mut x = [0.0; N];
    let mut w = [0.0; N];
    for i in 0..N {
        let mut z = (PI * (i as f64 + 0.75) / (N as f64 + 0.5)).cos();
        for _ in 0..100 {
            let (p, dp) = legendre(z);
            z -= p / dp;
            if (p / dp).abs() < 1e-15 {
                break;
            }
        }
        let dp = legendre(z).1;
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
    (x, w)
}

/// A pair of nodes of one member with the σ-independent part of its load product.
struct PairTerm {
    /// C̃_a C̃_b q_a q_b h^(2p) |φ_a||φ_b| l_a l_b (p = 1 heave, 2 torsion), per DOF.
    w: [f64; 2],
    /// √(|Δs|/h), or −1 for a node with itself.
    x: f64,
    /// (|φ_a| + |φ_b|)/2 per DOF: σ_m = this × σ_q (Eq. 87).
    phi_mean: [f64; 2],
    l: f64,
}

/// Vortex-induced response of every mode at reference speed `speed` (m/s), Eq. 86-91.
/// `averaging_time_s` sets g_max (Eq. 63 at ν = n_i).
pub fn vortex_modes(
    model: &Model,
    site: &Site,
    speed: f64,
    averaging_time_s: f64,
) -> Vec<ModeVortex> {
    let nodes = viv_nodes(model, site, speed);
    let modes = &model.modes;
    let rho = site.air_density;
    (0..modes.len())
        .map(|i| {
            let n_i = modes.frequencies_hz[i];
            let zeta = modes.damping[i];
            let k2 = modes.omega(i).powi(4); // K̃² with unit modal masses
                                             // (member, pair terms, antinode |φ| per DOF, at-rest bandwidths)
            type MemberTerms = (usize, Vec<PairTerm>, [f64; 2], [f64; 2]);
            let mut terms_by_member: Vec<MemberTerms> = Vec::new();
            for (mi, mem) in model.members.iter().enumerate() {
                let Some(sec) = mem.viv.as_ref() else {
                    continue;
                };
                let idx: Vec<usize> = (0..nodes.len())
                    .filter(|&a| nodes[a].member == mi)
                    .collect();
                if idx.is_empty() {
                    continue;
                }
                let h = sec.height_m;
                let phi = |a: usize, d: usize| modes.shapes[(3 * nodes[a].node + 1 + d, i)].abs();
                let load = |a: usize, d: usize| {
                    let u = nodes[a].speed;
                    let q = 0.5 * rho * u * u;
                    sec.c_rms[d].at(u / (h * n_i)) * q * h.powi(d as i32 + 1)
                };
                let mut terms = Vec::new();
                for (ia, &a) in idx.iter().enumerate() {
                    for &b in &idx[ia..] {
                        let w = [0, 1].map(|d| {
                            let f = if a == b { 1.0 } else { 2.0 };
                            f * load(a, d)
                                * load(b, d)
                                * phi(a, d)
                                * phi(b, d)
                                * nodes[a].l
                                * nodes[b].l
                        });
                        if w == [0.0, 0.0] {
                            continue;
                        }
                        terms.push(PairTerm {
                            w,
                            x: if a == b {
                                -1.0
                            } else {
                                ((nodes[a].s - nodes[b].s).abs() / h).sqrt()
                            },
                            phi_mean: [0, 1].map(|d| 0.5 * (phi(a, d) + phi(b, d))),
                            l: nodes[a].l,
                        });
                    }
                }
                if terms.is_empty() {
                    continue;
                }
                // The antinode (largest |φ|) sets the amplitude of the bandwidth law, and its
                // turbulence the at-rest bandwidth.
                let mut peak = [0.0f64; 2];
                let mut iu = [0.0f64; 2];
                for &a in &idx {
                    for d in 0..2 {
                        if phi(a, d) > peak[d] {
                            peak[d] = phi(a, d);
                            iu[d] = nodes[a].iu;
                        }
                    }
                }
                let st = [0, 1].map(|d| {
                    let iu = if sec.turbulence_reduction { iu[d] } else { 0.0 };
                    bandwidth_at_rest(sec.delta0[d], sec.k_u[d], iu)
                });
                terms_by_member.push((mi, terms, peak, st));
            }
            let deltas = |sq: f64, mi: usize, peak: [f64; 2], st: [f64; 2]| -> [f64; 2] {
                let sec = model.members[mi].viv.as_ref().unwrap();
                let h = sec.height_m;
                [0, 1].map(|d| {
                    let amp = peak[d] * sq / if d == 0 { h } else { 1.0 };
                    bandwidth(amp, sec.sigma_cr[d], st[d], sec.delta_min[d], sec.gamma[d])
                })
            };
            // Variance of the modal coordinate for a trial σ_q (Eq. 88-90).
            let variance_parts = |sq: f64| -> [f64; 2] {
                let mut v = [0.0; 2];
                for (mi, terms, peak, st) in &terms_by_member {
                    let sec: &VivSection = model.members[*mi].viv.as_ref().unwrap();
                    let h = sec.height_m;
                    let b = model.members[*mi].aero.width_m;
                    let dl = deltas(sq, *mi, *peak, *st);
                    for d in 0..2 {
                        // ∫|H|² dn over the band × S_VK (Eq. 79, 90): I(δ)/(δ K̃²) per unit C̃²(qh)².
                        let band = if dl[d] > 0.0 {
                            band_integral(dl[d], zeta) / dl[d]
                        } else {
                            1.0 / (4.0 * zeta * zeta)
                        } / k2;
                        let mut s = 0.0;
                        for t in terms {
                            if t.w[d] == 0.0 {
                                continue;
                            }
                            let sig_m = t.phi_mean[d] * sq;
                            let r = if t.x < 0.0 {
                                let decay = sec.correlation.decay(d, sig_m, h, b);
                                self_correlation(&sec.correlation, decay, t.l, h)
                            } else {
                                let (re, rt) =
                                    sec.correlation.at(t.x * t.x * h, sig_m, sig_m, h, b);
                                if d == 0 {
                                    re
                                } else {
                                    rt
                                }
                            };
                            s += t.w[d] * r;
                        }
                        v[d] += band * s;
                    }
                }
                v
            };
            let scale = terms_by_member
                .iter()
                .flat_map(|(mi, _, peak, _)| {
                    let sec = model.members[*mi].viv.as_ref().unwrap();
                    [0, 1].into_iter().filter(|&d| peak[d] > 0.0).map(|d| {
                        sec.sigma_cr[d] * if d == 0 { sec.height_m } else { 1.0 } / peak[d]
                    })
                })
                .fold(f64::INFINITY, f64::min);
            let fp = if terms_by_member.is_empty() {
                FixedPoint {
                    sigma: 0.0,
                    iterations: 0,
                    converged: true,
                    solutions: vec![],
                    stable_solutions: vec![],
                }
            } else {
                let v = variance_parts;
                let mut fp = solve(
                    |sq| {
                        let p = v(sq);
                        (p[0] + p[1]).sqrt()
                    },
                    scale,
                    1e-6,
                    2000,
                );
                let upper = terms_by_member.iter().any(|(mi, ..)| {
                    model.members[*mi].viv.as_ref().map(|s| s.branch)
                        == Some(crate::aero::vortex::Branch::Upper)
                });
                fp.sigma = fp.on_branch(upper);
                fp
            };
            let parts = variance_parts(fp.sigma);
            let dl = terms_by_member
                .first()
                .map(|(mi, _, p, st)| deltas(fp.sigma, *mi, *p, *st))
                .unwrap_or([0.0; 2]);
            let dom = if parts[1] > parts[0] { 1 } else { 0 };
            let gmax = davenport_peak_factor(n_i, averaging_time_s);
            ModeVortex {
                mode: i + 1,
                frequency_hz: n_i,
                sigma_q: fp.sigma,
                bandwidth: dl,
                peak_factor: if fp.sigma > 0.0 {
                    peak_factor(dl[dom], zeta, gmax)
                } else {
                    0.0
                },
                iterations: fp.iterations,
                converged: fp.converged,
                stable_solutions: fp.stable_solutions,
            }
        })
        .collect()
}

/// Signature-turbulence response of every mode at reference speed `speed` (Eq. 95-96): the
/// resonant approximation σ²_q = π n_i S_Q(n_i)/(4ζ_i K̃_i²) with the modal load spectrum of
/// Eq. 96 (S_VS = S̃_VS (q h)²/n_i, Eq. 93) and exponential coherence e^(−c_s n Δs/Ū) with the
/// lumping correction of app. A.
pub fn signature_modes(
    model: &Model,
    site: &Site,
    speed: f64,
    averaging_time_s: f64,
) -> Vec<ModeSignature> {
    let nodes = viv_nodes(model, site, speed);
    let modes = &model.modes;
    let rho = site.air_density;
    (0..modes.len())
        .map(|i| {
            let n_i = modes.frequencies_hz[i];
            let zeta = modes.damping[i];
            let k2 = modes.omega(i).powi(4);
            let mut sq = 0.0;
            for (mi, mem) in model.members.iter().enumerate() {
                let Some(sec) = mem.viv.as_ref() else {
                    continue;
                };
                let idx: Vec<usize> = (0..nodes.len())
                    .filter(|&a| nodes[a].member == mi)
                    .collect();
                let h = sec.height_m;
                // Root spectrum times mode shape, per DOF (η: q h, θ: q h²).
                let amp = |a: usize, d: usize| {
                    let u = nodes[a].speed;
                    let q = 0.5 * rho * u * u;
                    let s = sec.signature[d].at(u / (h * n_i)) * (q * h.powi(d as i32 + 1)).powi(2)
                        / n_i;
                    s.sqrt() * modes.shapes[(3 * nodes[a].node + 1 + d, i)]
                };
                for (ia, &a) in idx.iter().enumerate() {
                    for &b in &idx[ia..] {
                        let um = 0.5 * (nodes[a].speed + nodes[b].speed);
                        let decay = sec.c_s * n_i / um;
                        let (la, lb) = (nodes[a].l, nodes[b].l);
                        let chi = if a == b {
                            j_self(decay, la)
                        } else {
                            let (na, nb) = (&nodes[a], &nodes[b]);
                            let toward = |x: &VivNode, y: &VivNode| {
                                if y.pos > x.pos {
                                    x.half[1]
                                } else {
                                    x.half[0]
                                }
                            };
                            let gap = crate::structure::lumping::tributary_gap(
                                (na.s - nb.s).abs(),
                                toward(na, nb),
                                toward(nb, na),
                            );
                            corrected_pair_correlation(decay, la, lb, gap)
                        };
                        let f = if a == b { 1.0 } else { 2.0 };
                        for d in 0..2 {
                            sq += f * amp(a, d) * amp(b, d) * chi * la * lb;
                        }
                    }
                }
            }
            let var = PI * n_i * sq.max(0.0) / (4.0 * zeta * k2);
            ModeSignature {
                mode: i + 1,
                frequency_hz: n_i,
                sigma_q: var.sqrt(),
                peak_factor: davenport_peak_factor(n_i, averaging_time_s),
            }
        })
        .collect()
}

/// Nodal statistics from uncorrelated modal responses (Eq. 91, 95): σ²_(γ) =
/// Σ_i φ²_i ((2πn_i)^γ σ_qi)² for γ = 0, 1, 2 and the σ-weighted peak factor
/// g² σ² = Σ_i g_i² σ²_i (as Eq. 119 combines mechanisms). `phi` is the DOF's mode-shape row.
pub fn nodal(phi: &[f64], freq_hz: &[f64], sigma_q: &[f64], g: &[f64]) -> ([f64; 3], [f64; 3]) {
    let mut var = [0.0; 3];
    let mut gvar = [0.0; 3];
    for i in 0..phi.len() {
        let w = 2.0 * PI * freq_hz[i];
        for (gm, (v, gv)) in var.iter_mut().zip(gvar.iter_mut()).enumerate() {
            let s2 = (phi[i] * w.powi(gm as i32) * sigma_q[i]).powi(2);
            *v += s2;
            *gv += g[i] * g[i] * s2;
        }
    }
    let rms = var.map(f64::sqrt);
    let pf = [0, 1, 2].map(|k| {
        if var[k] > 0.0 {
            (gvar[k] / var[k]).sqrt()
        } else {
            0.0
        }
    });
    (rms, pf)
}
