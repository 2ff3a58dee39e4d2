//! Flutter onset two independent ways (thesis §2.3, "flutter velocity and frequency"):
//!
//! a. [`spectral_peak_onset`]: the thesis's way, automated. As U rises, each modal response
//!    spectral peak (Eq. 58) narrows; its half-power width gives ζ ≈ Δn/(2n_peak). The onset is
//!    the speed where the width goes to zero and the height to infinity; since the width is
//!    |ζ| on both sides, it is found as the minimum of the width by golden-section search.
//! b. [`pk_sweep`]: complex eigenvalues of the modal state matrix (the p-k iteration: the
//!    derivatives are evaluated at the frequency of the eigenvalue they produce), with modes
//!    tracked by eigenvector continuity (modal assurance criterion) in small speed steps, so that
//!    modes 1 % apart in frequency keep their identity.

use super::impedance::Aeroelastic;
use super::loads::{CoherencePath, LoadState};
use crate::structure::Model;
use crate::wind::Site;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use std::f64::consts::PI;

/// A flutter onset.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Onset {
    /// Reference mean speed in m/s.
    pub speed_m_s: f64,
    /// Flutter frequency in Hz.
    pub frequency_hz: f64,
    /// Index (0-based) of the still-air mode whose branch goes unstable.
    pub mode: usize,
}

/// One mode's state on its branch.
#[derive(Clone, Debug)]
pub struct Branch {
    pub lambda: Complex64,
    /// Eigenvector (displacement part, M).
    pub vector: DVector<Complex64>,
}

impl Branch {
    /// In-wind frequency Im λ/(2π) in Hz.
    pub fn frequency_hz(&self) -> f64 {
        self.lambda.im / (2.0 * PI)
    }
    /// Damping ratio −Re λ/|λ|.
    pub fn damping(&self) -> f64 {
        -self.lambda.re / self.lambda.norm()
    }
}

/// Every mode's in-wind frequency (Hz) and damping ratio at each speed of a p-k sweep.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct PkSweep {
    pub speeds_m_s: Vec<f64>,
    /// `frequency_hz[s][i]`: mode i at speed s (NaN, written as null, after its branch ended).
    pub frequency_hz: Vec<Vec<f64>>,
    pub damping: Vec<Vec<f64>>,
    /// Per mode: the speed (m/s) at which its branch ended (no root of its own: the mode
    /// became non-oscillatory or met another branch's root), or `None`.
    pub branch_ended_m_s: Vec<Option<f64>>,
}

/// The real modal state matrix [[0, I], [−(Ω² − K̃_Ae(ω)), −(2ζΩ − C̃_Ae(ω))]] (Eq. 52 as a
/// first-order system) with the derivatives at ω.
fn state_matrix(model: &Model, aero: &Aeroelastic, omega: f64) -> DMatrix<f64> {
    let m = model.modes.len();
    let (mut c, mut k) = (DMatrix::zeros(m, m), DMatrix::zeros(m, m));
    aero.matrices(omega, &mut c, &mut k);
    let mut a = DMatrix::zeros(2 * m, 2 * m);
    for i in 0..m {
        a[(i, m + i)] = 1.0;
        let wi = model.modes.omega(i);
        for j in 0..m {
            a[(m + i, j)] = k[(i, j)];
            a[(m + i, m + j)] = c[(i, j)];
        }
        a[(m + i, i)] -= wi * wi;
        a[(m + i, m + i)] -= 2.0 * model.modes.damping[i] * wi;
    }
    a
}

/// Eigenvector of `a` for the eigenvalue `lam` by two steps of inverse iteration; returns the
/// normalised displacement part.
fn eigenvector(a: &DMatrix<f64>, lam: Complex64) -> Option<DVector<Complex64>> {
    let n = a.nrows();
    let shift = lam + Complex64::new(1e-10, 1e-10) * (1.0 + lam.norm());
    let mut ac: DMatrix<Complex64> = a.map(|x| Complex64::new(x, 0.0));
    for i in 0..n {
        ac[(i, i)] -= shift;
    }
    let lu = ac.lu();
    let mut x = DVector::from_fn(n, |i, _| Complex64::new(1.0 + 0.1 * i as f64, 0.3));
    for _ in 0..2 {
        x = lu.solve(&x)?;
        let nr = x.norm();
        if !nr.is_finite() || nr == 0.0 {
            return None;
        }
        x /= Complex64::new(nr, 0.0);
    }
    let d = x.rows(0, n / 2).into_owned();
    let nd = d.norm();
    (nd > 0.0).then(|| d / Complex64::new(nd, 0.0))
}

/// Modal assurance criterion |uᴴv|²/(|u|²|v|²).
fn mac(u: &DVector<Complex64>, v: &DVector<Complex64>) -> f64 {
    let d = u.dotc(v).norm_sqr();
    d / (u.norm_squared() * v.norm_squared()).max(1e-300)
}

/// Two roots closer than this (relative to |λ|) are one root.
const SAME_ROOT: f64 = 1e-6;

/// Whether `l` lies within `tol` · |l| of one of `taken`.
fn near(l: Complex64, taken: &[Complex64], tol: f64) -> bool {
    taken
        .iter()
        .any(|t| (l - t).norm() <= tol * l.norm().max(1e-300))
}

/// Whether the root (`l`, `v`) is one of the branches `taken`: the same eigenvalue, or the
/// same eigenvector family (MAC above 0.99: that eigenvalue evaluated at another frequency,
/// a second p-k fixed point of a root another branch holds).
fn is_taken(l: Complex64, v: &DVector<Complex64>, taken: &[Branch], tol: f64) -> bool {
    taken
        .iter()
        .any(|t| (l - t.lambda).norm() <= tol * l.norm().max(1e-300) || mac(v, &t.vector) > 0.99)
}

/// One p-k solution for the branch that continues `prev` at the aeroelastic state `aero`.
fn pk_solve(model: &Model, aero: &Aeroelastic, prev: &Branch) -> Option<Branch> {
    pk_solve_excluding(model, aero, prev, &[])
}

/// [`pk_solve`] that may not land on any of the roots `taken` (held by other branches):
/// candidates near them are skipped during the iteration, and a converged root that is one of
/// them is no solution (`None`: the branch has no root of its own).
fn pk_solve_excluding(
    model: &Model,
    aero: &Aeroelastic,
    prev: &Branch,
    taken: &[Branch],
) -> Option<Branch> {
    if !prev.lambda.is_finite() {
        return None;
    }
    let mut omega = prev.lambda.im.max(1e-6);
    let mut best: Option<Branch> = None;
    for _ in 0..60 {
        let a = state_matrix(model, aero, omega);
        let eig = crate::numeric::eigenvalues(&a)?;
        let mut cands: Vec<Complex64> = eig.iter().copied().filter(|l| l.im > 1e-9).collect();
        // The three eigenvalues nearest to the previous one, then the best eigenvector match.
        cands.sort_by(|x, y| {
            (x - prev.lambda)
                .norm()
                .total_cmp(&(y - prev.lambda).norm())
        });
        cands.truncate(3);
        let mut pick: Option<(f64, Branch)> = None;
        for l in cands {
            if let Some(v) = eigenvector(&a, l).filter(|v| !is_taken(l, v, taken, 1e-3)) {
                let score = mac(&v, &prev.vector);
                if pick.as_ref().is_none_or(|(s, _)| score > *s) {
                    pick = Some((
                        score,
                        Branch {
                            lambda: l,
                            vector: v,
                        },
                    ));
                }
            }
        }
        let (_, b) = pick?;
        let done = (b.lambda.im - omega).abs() <= 1e-11 * omega.max(1e-9);
        omega = b.lambda.im;
        best = Some(b);
        if done {
            break;
        }
    }
    best.filter(|b| !is_taken(b.lambda, &b.vector, taken, SAME_ROOT))
}

/// A branch that has no root of its own any more (its mode became non-oscillatory, or its
/// only nearby root is another branch's): frequency and damping are NaN from then on, written
/// as null in JSON and empty in CSV.
fn ended(m: usize) -> Branch {
    Branch {
        lambda: Complex64::new(f64::NAN, f64::NAN),
        vector: DVector::zeros(m),
    }
}

/// Still-air branches: λ_i = ω_i(−ζ_i + i√(1 − ζ_i²)), vectors e_i.
fn still_air(model: &Model) -> Vec<Branch> {
    let m = model.modes.len();
    (0..m)
        .map(|i| {
            let (w, z) = (model.modes.omega(i), model.modes.damping[i]);
            let mut v = DVector::zeros(m);
            v[i] = Complex64::new(1.0, 0.0);
            Branch {
                lambda: Complex64::new(-z * w, w * (1.0 - z * z).sqrt()),
                vector: v,
            }
        })
        .collect()
}

/// Tracks all branches from `from` to speed `speed` (one step). No two branches share a root:
/// where two land on one, the branch whose previous eigenvalue lies nearer keeps it and the
/// other is solved again with that root excluded; a branch left without a root of its own
/// ends (see [`ended`]). A branch whose solve fails keeps its previous state.
fn track(model: &Model, site: &Site, speed: f64, from: &[Branch]) -> Vec<Branch> {
    let aero = Aeroelastic::new(model, site, speed);
    let m = model.modes.len();
    let one = |b: &Branch| {
        if !b.lambda.is_finite() {
            return b.clone();
        }
        pk_solve(model, &aero, b).unwrap_or_else(|| b.clone())
    };
    #[cfg(feature = "parallel")]
    let mut next: Vec<Branch> = {
        use rayon::prelude::*;
        from.par_iter().map(one).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let mut next: Vec<Branch> = from.iter().map(one).collect();
    // Each pass settles one shared root; at most one pass per branch.
    for _ in 0..next.len() {
        let pair = (0..next.len()).find_map(|i| {
            (i + 1..next.len())
                .find(|&j| {
                    next[i].lambda.is_finite()
                        && next[j].lambda.is_finite()
                        && near(next[i].lambda, &[next[j].lambda], SAME_ROOT)
                })
                .map(|j| (i, j))
        });
        let Some((i, j)) = pair else { break };
        let root = next[i].lambda;
        let loser = if (from[i].lambda - root).norm() <= (from[j].lambda - root).norm() {
            j
        } else {
            i
        };
        let taken: Vec<Branch> = (0..next.len())
            .filter(|&k| k != loser && next[k].lambda.is_finite())
            .map(|k| next[k].clone())
            .collect();
        next[loser] =
            pk_solve_excluding(model, &aero, &from[loser], &taken).unwrap_or_else(|| ended(m));
    }
    next
}

/// p-k sweep over the ascending `speeds` (m/s), refined to steps of at most `max_step` m/s
/// for tracking; returns the branches at the requested speeds and the first onset, located by
/// bisection to 1e-7 relative. `progress` is called after each requested speed.
pub fn pk_sweep(
    model: &Model,
    site: &Site,
    speeds: &[f64],
    max_step: f64,
    mut progress: impl FnMut(usize),
) -> (PkSweep, Option<Onset>) {
    let mut out = PkSweep::default();
    let mut onset = None;
    let mut state = still_air(model);
    let mut u_prev = 0.0f64;
    let record = |out: &mut PkSweep, u: f64, st: &[Branch]| {
        out.speeds_m_s.push(u);
        out.frequency_hz
            .push(st.iter().map(Branch::frequency_hz).collect());
        out.damping.push(st.iter().map(Branch::damping).collect());
    };
    out.branch_ended_m_s = vec![None; state.len()];
    for (si, &u) in speeds.iter().enumerate() {
        // Sub-steps from u_prev to u.
        let start = if u_prev == 0.0 {
            (0.02 * u).min(max_step).max(1e-3)
        } else {
            u_prev
        };
        // At most 100 000 sub-steps per interval, however small `max_step` is.
        let n = (((u - start) / max_step).ceil()).clamp(1.0, 1e5) as usize;
        if u_prev == 0.0 {
            state = track(model, site, start, &state);
            u_prev = start;
        }
        for k in 1..=n {
            let uk = start + (u - start) * k as f64 / n as f64;
            let next = track(model, site, uk, &state);
            for (i, b) in next.iter().enumerate() {
                if !b.lambda.is_finite() && out.branch_ended_m_s[i].is_none() {
                    out.branch_ended_m_s[i] = Some(uk);
                }
            }
            if onset.is_none() {
                if let Some(i) =
                    (0..next.len()).find(|i| next[*i].damping() < 0.0 && state[*i].damping() >= 0.0)
                {
                    onset = Some(bisect(model, site, u_prev, uk, &state, i));
                }
            }
            state = next;
            u_prev = uk;
        }
        record(&mut out, u, &state);
        progress(si);
    }
    (out, onset)
}

fn bisect(model: &Model, site: &Site, lo: f64, hi: f64, from: &[Branch], mode: usize) -> Onset {
    let (mut lo, mut hi) = (lo, hi);
    let mut at_hi = track(model, site, hi, from)[mode].clone();
    while hi - lo > 1e-7 * hi {
        let mid = 0.5 * (lo + hi);
        let aero = Aeroelastic::new(model, site, mid);
        let b = pk_solve(model, &aero, &from[mode]).unwrap_or_else(|| from[mode].clone());
        if b.damping() < 0.0 {
            hi = mid;
            at_hi = b;
        } else {
            lo = mid;
        }
    }
    Onset {
        speed_m_s: 0.5 * (lo + hi),
        frequency_hz: at_hi.frequency_hz(),
        mode,
    }
}

/// Golden-section search for the minimum of the first component of `f` on [a, b], to an
/// interval of `tol`; returns the abscissa and the value there.
fn golden_min<T: Copy>(
    mut f: impl FnMut(f64) -> (f64, T),
    a: f64,
    b: f64,
    tol: f64,
) -> (f64, (f64, T)) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut d) = (a, b);
    let (mut x1, mut x2) = (d - g * (d - a), a + g * (d - a));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..200 {
        if d - a <= tol {
            break;
        }
        if f1.0 < f2.0 {
            d = x2;
            x2 = x1;
            f2 = f1;
            x1 = d - g * (d - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (d - a);
            f2 = f(x2);
        }
    }
    if f1.0 < f2.0 {
        (x1, f1)
    } else {
        (x2, f2)
    }
}

/// Height and half-power width of one modal response peak.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Peak {
    pub frequency_hz: f64,
    /// S_q,jj at the peak.
    pub height: f64,
    /// Half-power width in Hz.
    pub width_hz: f64,
}

impl Peak {
    /// ζ ≈ Δn/(2 n_peak).
    pub fn damping(&self) -> f64 {
        self.width_hz / (2.0 * self.frequency_hz)
    }
}

/// The peak of S_q,jj (Eq. 58) near `n_guess` (Hz) with the modal load spectrum held at its
/// value at `n_guess` across the narrow peak.
fn modal_peak(aero: &Aeroelastic, sq: &DMatrix<Complex64>, j: usize, n_guess: f64) -> Option<Peak> {
    let m = sq.nrows();
    let mut b = DMatrix::zeros(m, m);
    let (mut c, mut k) = (DMatrix::zeros(m, m), DMatrix::zeros(m, m));
    let mut ej = DVector::<Complex64>::zeros(m);
    ej[j] = Complex64::new(1.0, 0.0);
    // S_q,jj = h_jᵀ S_Q h̄_j with h_j the j-th row of H = B⁻¹, i.e. Bᵀ h_j = e_j.
    let mut s = |n: f64| -> f64 {
        aero.impedance(2.0 * PI * n, &mut b, &mut c, &mut k);
        let Some(h) = b.transpose().lu().solve(&ej) else {
            return f64::MAX;
        };
        let r = (h.transpose() * sq * h.map(|x| x.conj()))[(0, 0)].re;
        if r.is_finite() {
            r
        } else {
            f64::MAX
        }
    };
    let (lo, hi) = (0.85 * n_guess, 1.15 * n_guess);
    let pts = 120;
    let mut best = (lo, 0.0);
    for i in 0..=pts {
        let n = lo + (hi - lo) * i as f64 / pts as f64;
        let v = s(n);
        if v > best.1 {
            best = (n, v);
        }
    }
    // Golden-section refinement of the maximum within one scan step.
    let h = (hi - lo) / pts as f64;
    let (np, (neg_hp, ())) = golden_min(|x| (-s(x), ()), best.0 - h, best.0 + h, 1e-13 * n_guess);
    let hp = -neg_hp;
    // Half-power points: expand outward geometrically, then bisect.
    let mut half = |dir: f64| -> Option<f64> {
        let mut step = 1e-8 * np;
        let mut inner = np;
        loop {
            let x = np + dir * step;
            if s(x) < 0.5 * hp {
                let (mut p, mut q) = (inner, x);
                for _ in 0..100 {
                    let mid = 0.5 * (p + q);
                    if s(mid) < 0.5 * hp {
                        q = mid
                    } else {
                        p = mid
                    }
                    if (q - p).abs() < 1e-12 * np {
                        break;
                    }
                }
                return Some(0.5 * (p + q));
            }
            inner = x;
            step *= 2.0;
            if step > 0.3 * np {
                return None;
            }
        }
    };
    let (n1, n2) = (half(-1.0)?, half(1.0)?);
    Some(Peak {
        frequency_hz: np,
        height: hp,
        width_hz: n2 - n1,
    })
}

/// The spectral-peak method (a): widths of every modal peak at the `speeds` (ascending, m/s),
/// then golden-section search of the width's minimum for each mode whose width has an interior
/// minimum; the onset is the lowest such minimum with ζ below 1e-3.
pub fn spectral_peak_onset(
    model: &Model,
    site: &Site,
    speeds: &[f64],
    mut progress: impl FnMut(usize),
) -> (Vec<Vec<Option<Peak>>>, Option<Onset>) {
    let m = model.modes.len();
    let mut guess: Vec<f64> = model.modes.frequencies_hz.clone();
    let zero = vec![0.0; model.nodes.len()];
    let peaks_at = |u: f64, guess: &[f64], modes: &[usize]| -> Vec<Option<Peak>> {
        let loads = LoadState::new(model, site, u, &zero, CoherencePath::Fast);
        let aero = Aeroelastic::new(model, site, u);
        let one = |ws: &mut super::loads::Workspace, j: usize| {
            let mut sq = DMatrix::zeros(m, m);
            loads.modal_spectrum(guess[j], ws, &mut sq);
            modal_peak(&aero, &sq, j, guess[j])
        };
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            modes
                .par_iter()
                .map_init(|| loads.workspace(), |ws, &j| one(ws, j))
                .collect()
        }
        #[cfg(not(feature = "parallel"))]
        {
            let mut ws = loads.workspace();
            modes.iter().map(|&j| one(&mut ws, j)).collect()
        }
    };
    let all: Vec<usize> = (0..m).collect();
    let mut table = Vec::new();
    for (si, &u) in speeds.iter().enumerate() {
        let p = peaks_at(u, &guess, &all);
        for j in 0..m {
            if let Some(pk) = p[j] {
                guess[j] = pk.frequency_hz;
            }
        }
        table.push(p);
        progress(si);
    }
    let mut onset: Option<Onset> = None;
    for j in 0..m {
        let z: Vec<f64> = table
            .iter()
            .map(|r| r[j].map_or(f64::INFINITY, |p| p.damping()))
            .collect();
        // Interior local minima of the width, in ascending speed; the first that reaches zero
        // is this mode's onset.
        for k in 1..z.len().saturating_sub(1) {
            if !(z[k].is_finite() && z[k] < z[k - 1] && z[k] <= z[k + 1]) {
                continue;
            }
            if let Some(o) = refine_width_minimum(&peaks_at, &guess, &table, speeds, j, k, model) {
                if onset.is_none_or(|b| o.speed_m_s < b.speed_m_s) {
                    onset = Some(o);
                }
                break;
            }
        }
    }
    (table, onset)
}

/// Peaks of the listed modes at a speed, given frequency guesses.
type PeaksAt<'a> = dyn Fn(f64, &[f64], &[usize]) -> Vec<Option<Peak>> + 'a;

/// Golden-section search of the width minimum of mode `j` on [U_{k−1}, U_{k+1}]; an onset if
/// the minimum width is below ζ = 1e-3.
fn refine_width_minimum(
    peaks_at: &PeaksAt,
    guess: &[f64],
    table: &[Vec<Option<Peak>>],
    speeds: &[f64],
    j: usize,
    k: usize,
    model: &Model,
) -> Option<Onset> {
    {
        // Golden-section search of the width minimum on [U_{k-1}, U_{k+1}].
        let mut g_at = table[k][j].map_or(model.modes.frequencies_hz[j], |p| p.frequency_hz);
        let mut eval = |u: f64| -> (f64, f64) {
            let mut gs = guess.to_vec();
            gs[j] = g_at;
            match peaks_at(u, &gs, &[j])[0] {
                Some(p) => {
                    g_at = p.frequency_hz;
                    (p.damping(), p.frequency_hz)
                }
                None => (f64::INFINITY, g_at),
            }
        };
        let (u, (zmin, f)) = golden_min(
            &mut eval,
            speeds[k - 1],
            speeds[k + 1],
            1e-6 * speeds[k + 1],
        );
        (zmin < 1e-3).then_some(Onset {
            speed_m_s: u,
            frequency_hz: f,
            mode: j,
        })
    }
}
