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
/// zero-padded to the FFT length `m` (≥ 2 × the record).
fn filter(
    x: &[f64],
    planner: &mut FftPlanner<f64>,
    m: usize,
    bins: &[[[Complex64; 2]; 3]],
    i: usize,
    j: usize,
) -> Vec<f64> {
    let n = x.len();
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

/// The FFT length of the admittance filters of a record of `steps` samples: at least twice the
/// record (the zero padding keeps the circular convolution from wrapping the record onto
/// itself), rounded up to a 7-smooth length ([`crate::numeric::smooth_len`]).
pub fn filter_len(steps: usize) -> usize {
    crate::numeric::smooth_len(2 * steps.max(1))
}

/// One loading of a point by a member (Eq. 24-25): the point's index in the field, the member,
/// the point's node, q̄Bl/Ū scaled (`s`, with the loaded length l of the point's share), the
/// member's admittance bins and its global coefficients.
struct Contribution {
    point: usize,
    node: usize,
    s: f64,
    ubar: f64,
    width: f64,
    deck: bool,
    coef: crate::aero::GlobalCoefficients,
    bins: usize,
}

/// Every (point, member) pair that loads the structure, with the admittance key of each (the
/// member and the point's mean speed: one set of bins per key).
fn contributions(
    model: &Model,
    site: &Site,
    field: &Field,
) -> (Vec<Contribution>, Vec<(usize, f64)>) {
    let mut keys: Vec<(usize, f64)> = Vec::new();
    let mut out = Vec::new();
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
            let key = (mi, ubar);
            let bins = match keys
                .iter()
                .position(|x| x.0 == mi && x.1.to_bits() == ubar.to_bits())
            {
                Some(i) => i,
                None => {
                    keys.push(key);
                    keys.len() - 1
                }
            };
            out.push(Contribution {
                point: k,
                node: p.node,
                s: 0.5 * site.air_density * ubar * b * l,
                ubar,
                width: b,
                deck: mem.kind == MemberKind::Deck,
                coef: mem.aero.coefficients.global(),
                bins,
            });
        }
    }
    (out, keys)
}

/// The per-DOF factors of Eq. 24-25 of one contribution: (2C, C', scale, loaded) for ξ, η, θ
/// (pylons and cables carry drag only), and the mean load's coefficients.
fn dof_factors(c: &Contribution) -> ([(f64, f64, f64, bool); 3], [f64; 3]) {
    let g = &c.coef;
    (
        [
            (2.0 * g.ch, g.dch, 1.0, true),
            (2.0 * g.cv, g.dcv, 1.0, c.deck),
            (2.0 * g.cm, g.dcm, c.width, c.deck),
        ],
        [g.ch, g.cv, c.width * g.cm],
    )
}

/// The admittance bins of a field's loads ([`admittance_bins`] of every member and mean speed
/// on the filter grid of [`filter_len`]): the same for every record of one speed, record
/// length and time step, so a verification builds them once per speed
/// ([`LoadFilters::matches`] tells whether a set fits a field).
#[derive(Debug)]
pub struct LoadFilters {
    mfft: usize,
    dt_bits: u64,
    keys: Vec<(usize, u64)>,
    bins: Vec<Vec<[[Complex64; 2]; 3]>>,
}

impl LoadFilters {
    /// The filters of `field`'s loads.
    pub fn new(model: &Model, site: &Site, field: &Field) -> Self {
        let steps = field.u.first().map_or(0, |r| r.len());
        let mfft = filter_len(steps);
        let (_, keys) = contributions(model, site, field);
        let bins = keys
            .iter()
            .map(|&(mi, ubar)| {
                let mem = &model.members[mi];
                admittance_bins(
                    &mem.aero.admittance,
                    mfft,
                    field.dt_s,
                    mem.aero.width_m,
                    ubar,
                )
            })
            .collect();
        LoadFilters {
            mfft,
            dt_bits: field.dt_s.to_bits(),
            keys: keys.iter().map(|&(m, u)| (m, u.to_bits())).collect(),
            bins,
        }
    }

    /// Whether these filters are `field`'s: the same filter length, time step and (member,
    /// mean speed) keys.
    pub fn matches(&self, model: &Model, site: &Site, field: &Field) -> bool {
        let (_, keys) = contributions(model, site, field);
        self.fit(field, &keys)
    }

    /// [`LoadFilters::matches`] with the field's keys at hand.
    fn fit(&self, field: &Field, keys: &[(usize, f64)]) -> bool {
        let steps = field.u.first().map_or(0, |r| r.len());
        self.mfft == filter_len(steps)
            && self.dt_bits == field.dt_s.to_bits()
            && self.keys.len() == keys.len()
            && self
                .keys
                .iter()
                .zip(keys)
                .all(|(a, b)| a.0 == b.0 && a.1 == b.1.to_bits())
    }
}

/// Contributions per parallel task: a fixed split (not one that follows the thread count), and
/// the partial spectra are added in task order, so the loads are bit-identical on any number of
/// threads.
const LOAD_TASKS: usize = 8;

/// Modal buffeting loads Q_i(t) (N or N m per unit modal mass, mass-normalised modes) from the
/// field (at the nodes, or at sub-points that share a node's loaded length l):
/// f_a = (q̄Bl/Ū)_a [Θ_Hu 2C_H u + Θ_Hw C_H' w, Θ_Vu 2C_V u + Θ_Vw C_V' w,
/// B(Θ_Mu 2C_M u + Θ_Mw C_M' w)] (Eq. 24-25) plus the mean load q̄Bl [C_H, C_V, B C_M];
/// pylons and cables carry drag only (thesis §5.1).
///
/// The admittances are linear filters, so they are applied after the projection on the modes:
/// each point's u and w take one FFT together (as the real and imaginary parts of one complex
/// record, zero-padded to [`filter_len`]), the six admittances weight its spectrum bin by bin,
/// the loads are projected on the modes in the frequency domain, and each pair of modes takes
/// one inverse FFT: one forward FFT per point and one inverse per two modes, where filtering each
/// load record separately ([`modal_loads_per_point`], the tests' oracle) took twelve per point.
pub fn modal_loads(model: &Model, site: &Site, field: &Field) -> Vec<Vec<f64>> {
    modal_loads_filtered(model, site, field, &LoadFilters::new(model, site, field))
}

/// [`modal_loads`] with the filters built beforehand (they must be `field`'s:
/// [`LoadFilters::matches`]; other filters are replaced by the field's own).
pub fn modal_loads_filtered(
    model: &Model,
    site: &Site,
    field: &Field,
    filters: &LoadFilters,
) -> Vec<Vec<f64>> {
    loads(model, site, field, filters, false)
}

/// [`modal_loads_filtered`] as the first-order-hold integrator is to be fed: every frequency
/// below the Nyquist frequency scaled by [`super::integrator::hold_compensation`], so that
/// the loads held linearly between samples carry the spectrum of the sampled loads (without
/// it the held loads are low by sinc²(f Δt) in amplitude at frequency f). The mean load is
/// unchanged.
pub fn hold_compensated_loads(
    model: &Model,
    site: &Site,
    field: &Field,
    filters: &LoadFilters,
) -> Vec<Vec<f64>> {
    loads(model, site, field, filters, true)
}

fn loads(
    model: &Model,
    site: &Site,
    field: &Field,
    filters: &LoadFilters,
    hold: bool,
) -> Vec<Vec<f64>> {
    let nm = model.modes.len();
    let steps = field.u.first().map_or(0, |r| r.len());
    if nm == 0 || steps == 0 {
        return vec![vec![0.0; steps]; nm];
    }
    let (contrib, keys) = contributions(model, site, field);
    if !filters.fit(field, &keys) {
        return loads(
            model,
            site,
            field,
            &LoadFilters::new(model, site, field),
            hold,
        );
    }
    let mfft = filters.mfft;
    let half = mfft / 2;
    let adm = &filters.bins;
    let shapes = &model.modes.shapes;
    let zero = Complex64::new(0.0, 0.0);
    // One task's share: the modal spectra Q̂_i(k), k = 0..=m/2, of its contributions, and their
    // mean modal loads.
    let task = |range: std::ops::Range<usize>| -> (Vec<Vec<Complex64>>, Vec<f64>) {
        let mut qhat = vec![vec![zero; half + 1]; nm];
        let mut mean = vec![0.0; nm];
        if range.is_empty() {
            return (qhat, mean);
        }
        let fwd = crate::numeric::fftplan::forward(mfft);
        let mut buf = vec![zero; mfft];
        let mut scratch = vec![zero; fwd.get_inplace_scratch_len()];
        let mut load = vec![zero; half + 1];
        for c in &contrib[range] {
            for (b, (u, w)) in buf
                .iter_mut()
                .zip(field.u[c.point].iter().zip(&field.w[c.point]))
            {
                *b = Complex64::new(*u, *w);
            }
            buf[steps..].fill(zero);
            fwd.process_with_scratch(&mut buf, &mut scratch);
            let bins = &adm[c.bins];
            let (dofs, mean_coef) = dof_factors(c);
            for (d, (cu, cw, scale, on)) in dofs.iter().enumerate() {
                if !on {
                    continue;
                }
                let phis: Vec<(usize, f64)> = (0..nm)
                    .map(|i| (i, shapes[(3 * c.node + d, i)]))
                    .filter(|(_, p)| *p != 0.0)
                    .collect();
                if phis.is_empty() {
                    continue;
                }
                let (fu, fw) = (c.s * scale * cu, c.s * scale * cw);
                for k in 0..=half {
                    // û, ŵ from the packed transform Z = FFT(u + i w).
                    let z = buf[k];
                    let zc = buf[(mfft - k) % mfft].conj();
                    let uh = (z + zc) * 0.5;
                    let wh = (z - zc) * Complex64::new(0.0, -0.5);
                    let th = &bins[k][d];
                    load[k] = th[0] * uh * fu + th[1] * wh * fw;
                }
                // The real parts at k = 0 and m/2 (a real record's filtered spectrum is real
                // there; filtering and taking the real part of the record does the same).
                load[0] = Complex64::new(load[0].re, 0.0);
                load[half] = Complex64::new(load[half].re, 0.0);
                let mean_load = c.s * c.ubar * mean_coef[d];
                for &(i, phi) in &phis {
                    for (q, l) in qhat[i].iter_mut().zip(&load) {
                        *q += l * phi;
                    }
                    mean[i] += phi * mean_load;
                }
            }
        }
        (qhat, mean)
    };
    let per = contrib.len().div_ceil(LOAD_TASKS);
    let ranges: Vec<std::ops::Range<usize>> = (0..LOAD_TASKS)
        .map(|t| (t * per).min(contrib.len())..((t + 1) * per).min(contrib.len()))
        .collect();
    #[cfg(feature = "parallel")]
    let parts: Vec<(Vec<Vec<Complex64>>, Vec<f64>)> = {
        use rayon::prelude::*;
        ranges.into_par_iter().map(task).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let parts: Vec<(Vec<Vec<Complex64>>, Vec<f64>)> = ranges.into_iter().map(task).collect();
    let mut it = parts.into_iter();
    let (mut qhat, mut mean) = it.next().expect("LOAD_TASKS > 0");
    for (q, m) in it {
        for (a, b) in qhat.iter_mut().zip(&q) {
            for (x, y) in a.iter_mut().zip(b) {
                *x += y;
            }
        }
        for (a, b) in mean.iter_mut().zip(&m) {
            *a += b;
        }
    }
    if hold {
        for k in 0..=half {
            let c = super::integrator::hold_compensation(k as f64 / mfft as f64);
            for q in qhat.iter_mut() {
                q[k] *= c;
            }
        }
    }
    // Two modes per inverse FFT: IFFT(Q̂_a + i Q̂_b) = q_a + i q_b for Hermitian Q̂_a, Q̂_b.
    let inv = crate::numeric::fftplan::inverse(mfft);
    let mut out = vec![Vec::new(); nm];
    let mut buf = vec![zero; mfft];
    for a in (0..nm).step_by(2) {
        let b = (a + 1 < nm).then_some(a + 1);
        let im = Complex64::new(0.0, 1.0);
        for k in 0..mfft {
            let (kk, conj) = if k <= half {
                (k, false)
            } else {
                (mfft - k, true)
            };
            let qa = if conj {
                qhat[a][kk].conj()
            } else {
                qhat[a][kk]
            };
            let qb = b.map_or(zero, |b| {
                if conj {
                    qhat[b][kk].conj()
                } else {
                    qhat[b][kk]
                }
            });
            buf[k] = qa + im * qb;
        }
        inv.process(&mut buf);
        let scale = 1.0 / mfft as f64;
        out[a] = buf[..steps]
            .iter()
            .map(|v| v.re * scale + mean[a])
            .collect();
        if let Some(b) = b {
            out[b] = buf[..steps]
                .iter()
                .map(|v| v.im * scale + mean[b])
                .collect();
        }
    }
    out
}

/// [`modal_loads`] the slow way, each nodal load record filtered by its own admittance before
/// the projection (twelve FFTs per point): the independent path the tests hold the fast one to.
pub fn modal_loads_per_point(model: &Model, site: &Site, field: &Field) -> Vec<Vec<f64>> {
    let nm = model.modes.len();
    let steps = field.u.first().map_or(0, |r| r.len());
    let mfft = filter_len(steps);
    let mut q = vec![vec![0.0; steps]; nm];
    let mut planner = FftPlanner::<f64>::new();
    let (contrib, _) = contributions(model, site, field);
    let adm = LoadFilters::new(model, site, field).bins;
    for c in &contrib {
        let (dofs, mean_coef) = dof_factors(c);
        for (d, (cu, cw, scale, on)) in dofs.iter().enumerate() {
            if !on {
                continue;
            }
            let fu = filter(&field.u[c.point], &mut planner, mfft, &adm[c.bins], d, 0);
            let fw = filter(&field.w[c.point], &mut planner, mfft, &adm[c.bins], d, 1);
            let mean_load = c.s * c.ubar * mean_coef[d];
            for (i, qi) in q.iter_mut().enumerate() {
                let phi = model.modes.shapes[(3 * c.node + d, i)];
                if phi == 0.0 {
                    continue;
                }
                for ((qt, a), b) in qi.iter_mut().zip(&fu).zip(&fw) {
                    *qt += phi * (c.s * scale * (cu * a + cw * b) + mean_load);
                }
            }
        }
    }
    q
}

/// Simulates the modal response to the field's buffeting loads at reference speed `speed`
/// with self-excited forces from `fits`; returns the modal displacement histories q_i(t). The
/// loads are compensated for the integrator's first-order hold ([`hold_compensated_loads`]).
pub fn simulate(
    model: &Model,
    site: &Site,
    speed: f64,
    fits: &Fits,
    field: &Field,
) -> Vec<Vec<f64>> {
    simulate_filtered(
        model,
        site,
        speed,
        fits,
        field,
        &LoadFilters::new(model, site, field),
    )
}

/// [`simulate`] with the load filters built beforehand ([`modal_loads_filtered`]).
pub fn simulate_filtered(
    model: &Model,
    site: &Site,
    speed: f64,
    fits: &Fits,
    field: &Field,
    filters: &LoadFilters,
) -> Vec<Vec<f64>> {
    simulate_with_loads(model, site, speed, fits, field, filters).0
}

/// [`simulate_filtered`], returning also the loads it integrated (hold-compensated,
/// [`hold_compensated_loads`]).
pub fn simulate_with_loads(
    model: &Model,
    site: &Site,
    speed: f64,
    fits: &Fits,
    field: &Field,
    filters: &LoadFilters,
) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let loads = hold_compensated_loads(model, site, field, filters);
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
    (out, loads)
}
