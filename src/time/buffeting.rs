//! Buffeting in the time domain (issue 6, item 3): nodal loads of Eq. 24-25 from the
//! synthesised wind records, the six aerodynamic admittances applied as filters (FFT of each
//! record, zero-padded to twice its length), the mean static load included, projected on the
//! modes and integrated with the state space of [`super::statespace`] by the exact
//! first-order-hold step of [`super::integrator`]. Shares `wind/`, `aero/`, `structure/` with the
//! frequency domain, nothing of `freq/`.

use super::integrator::Discrete;
use super::statespace::{state_matrix_with_mass, Fits};
use super::synth::Field;
use crate::structure::{MemberKind, Model};
use crate::wind::Site;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// The admittance set at K = Bω/U on the non-negative bins k = 0..=m/2 of an FFT of length
/// `m` and step `dt` (the negative bins are the conjugates: θ(−ω) = conj θ(ω)). Evaluated once
/// per member and mean speed, not per point: Sears' and Horlock's functions cost Bessel
/// functions per bin.
fn admittance_bins(
    adm: &crate::aero::AdmittanceSet,
    m: usize,
    dt: f64,
    b: f64,
    u: f64,
) -> Vec<[[Complex64; 2]; 3]> {
    (0..=m / 2)
        .map(|k| {
            let omega = 2.0 * PI * k as f64 / (m as f64 * dt);
            adm.at(b * omega / u)
        })
        .collect()
}

/// Filters a record by the admittance `bins[k][i][j]` of [`admittance_bins`] (real output),
/// zero-padded to the FFT length `2 n`.
fn filter(
    x: &[f64],
    planner: &mut FftPlanner<f64>,
    bins: &[[[Complex64; 2]; 3]],
    i: usize,
    j: usize,
) -> Vec<f64> {
    let n = x.len();
    let m = 2 * n;
    let fwd = planner.plan_fft_forward(m);
    let inv = planner.plan_fft_inverse(m);
    let mut buf: Vec<Complex64> = x.iter().map(|v| Complex64::new(*v, 0.0)).collect();
    buf.resize(m, Complex64::new(0.0, 0.0));
    fwd.process(&mut buf);
    for (k, v) in buf.iter_mut().enumerate() {
        *v *= if k <= m / 2 {
            bins[k][i][j]
        } else {
            bins[m - k][i][j].conj()
        };
    }
    inv.process(&mut buf);
    buf[..n].iter().map(|v| v.re / m as f64).collect()
}

/// Modal buffeting loads Q_i(t) (N or N m per unit modal mass, mass-normalised modes) from the
/// field (at the nodes, or at sub-points that share a node's loaded length l): f_a = (q̄Bl/Ū)_a [Θ_Hu 2C_H u + Θ_Hw C_H' w, Θ_Vu 2C_V u + Θ_Vw C_V' w,
/// B(Θ_Mu 2C_M u + Θ_Mw C_M' w)] (Eq. 24-25) plus the mean load q̄Bl [C_H, C_V, B C_M];
/// pylons and cables carry drag only (thesis §5.1).
pub fn modal_loads(model: &Model, site: &Site, field: &Field) -> Vec<Vec<f64>> {
    let m = model.modes.len();
    let steps = field.u.first().map_or(0, |r| r.len());
    let mut q = vec![vec![0.0; steps]; m];
    let mut planner = FftPlanner::<f64>::new();
    let mut cache: std::collections::HashMap<(usize, u64), Vec<[[Complex64; 2]; 3]>> =
        std::collections::HashMap::new();
    for (k, p) in field.points.iter().enumerate() {
        // Every member the node belongs to loads it with its own section (usually one); a
        // sub-point of one member's loaded length (app. A in time) loads that member's share.
        for (mi, mem) in model.members.iter().enumerate() {
            if p.member.is_some_and(|m| m != mi) {
                continue;
            }
            let Some(pos) = mem.nodes.iter().position(|n| *n == p.node) else {
                continue;
            };
            let l = mem.interference_m[pos] * p.share;
            let b = mem.aero.width_m;
            let ubar = p.turbulence.mean_speed;
            let g = mem.aero.coefficients.global();
            let deck = mem.kind == MemberKind::Deck;
            let s = 0.5 * site.air_density * ubar * b * l;
            let bins = cache.entry((mi, ubar.to_bits())).or_insert_with(|| {
                admittance_bins(&mem.aero.admittance, 2 * steps, field.dt_s, b, ubar)
            });
            let dof_coef = [
                (2.0 * g.ch, g.dch, 1.0, true),
                (2.0 * g.cv, g.dcv, 1.0, deck),
                (2.0 * g.cm, g.dcm, b, deck),
            ];
            let mean = [g.ch, g.cv, b * g.cm];
            for (d, (cu, cw, scale, on)) in dof_coef.iter().enumerate() {
                if !on {
                    continue;
                }
                let fu = filter(&field.u[k], &mut planner, bins, d, 0);
                let fw = filter(&field.w[k], &mut planner, bins, d, 1);
                let mean_load = s * ubar * mean[d];
                for (i, qi) in q.iter_mut().enumerate() {
                    let phi = model.modes.shapes[(3 * p.node + d, i)];
                    if phi == 0.0 {
                        continue;
                    }
                    for ((qt, a), b) in qi.iter_mut().zip(&fu).zip(&fw) {
                        *qt += phi * (s * scale * (cu * a + cw * b) + mean_load);
                    }
                }
            }
        }
    }
    q
}

/// Simulates the modal response to the field's buffeting loads at reference speed `speed`
/// with self-excited forces from `fits`; returns the modal displacement histories q_i(t).
pub fn simulate(
    model: &Model,
    site: &Site,
    speed: f64,
    fits: &Fits,
    field: &Field,
) -> Vec<Vec<f64>> {
    let loads = modal_loads(model, site, field);
    let (a, minv) = state_matrix_with_mass(model, site, speed, fits);
    let m = model.modes.len();
    let n = a.nrows();
    let mut bmat = DMatrix::zeros(n, m);
    bmat.view_mut((m, 0), (m, m)).copy_from(&minv);
    let d = Discrete::new(&a, &bmat, field.dt_s);
    let steps = loads.first().map_or(0, |r| r.len());
    let mut z = DVector::zeros(n);
    let mut out = vec![vec![0.0; steps]; m];
    let load_at = |t: usize| DVector::from_fn(m, |i, _| loads[i][t]);
    let mut u0 = load_at(0);
    for t in 1..steps {
        let u1 = load_at(t);
        z = d.step(&z, &u0, &u1);
        for (i, row) in out.iter_mut().enumerate() {
            row[t] = z[i];
        }
        u0 = u1;
    }
    out
}
