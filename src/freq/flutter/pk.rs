//! The p-k flutter method (thesis §2.3, method b): complex eigenvalues of the modal equations
//! of motion with the self-excited forces of Eq. 17-20 projected on the modes (Eq. 52), the
//! derivatives evaluated at the frequency of the eigenvalue they produce.
//!
//! Each branch is continued in speed on its own: Newton's method on the modal quadratic
//! eigenproblem T(λ, ω = Im λ) x = 0 (one M × M complex LU per iteration, the derivatives'
//! change with ω in the step, by a secant, so that it converges superlinearly to the p-k fixed point;
//! started from the branch's eigenvalue extrapolated from the two speeds before), with the
//! speed step adapted so that every branch keeps its identity (eigenvector continuity by the
//! modal assurance criterion, an eigenvalue change small against the distance to the
//! neighbouring branches). Where a step fails those checks at the smallest step, the full
//! eigenvalue problem of the 2M × 2M state matrix is solved instead and the branch picked
//! among its roots by eigenvector continuity (the robust path, also the fast path's test
//! oracle; the fast path's fallback takes the picked root on by Newton's method).

use super::Onset;
use crate::freq::clu::ComplexLu;
use crate::freq::impedance::Aeroelastic;
use crate::structure::Model;
use crate::wind::Site;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use std::f64::consts::PI;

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

/// One p-k solution for the branch that continues `prev` at the aeroelastic state `aero`, by
/// full eigenvalue solves of the state matrix (the robust path).
fn full_solve(model: &Model, aero: &Aeroelastic, prev: &Branch) -> Option<Branch> {
    pk_solve_excluding(model, aero, prev, &[])
}

/// The root of one full eigenvalue solve of the state matrix at the frequency of `prev` that
/// continues `prev` (of the three eigenvalues nearest its eigenvalue, the best eigenvector
/// match), taken to the p-k fixed point by [`newton_root`]; `None` where that fails or the
/// Newton root leaves the picked eigenvector.
fn polished_solve(model: &Model, aero: &Aeroelastic, prev: &Branch) -> Option<Branch> {
    let pick = eigen_pick(model, aero, prev.lambda.im.max(1e-6), prev, &[])?;
    let mut s = Scratch::new(model.modes.len());
    let (b, _) = newton_root(model, aero, &pick, pick.lambda, &mut s)?;
    (mac(&b.vector, &pick.vector) >= STEP_MAC).then_some(b)
}

/// Of the eigenvalues of the state matrix at `omega`, the three nearest to `prev`'s, the one
/// whose eigenvector matches `prev`'s best (MAC), skipping those near the roots `taken`.
fn eigen_pick(
    model: &Model,
    aero: &Aeroelastic,
    omega: f64,
    prev: &Branch,
    taken: &[Branch],
) -> Option<Branch> {
    let a = state_matrix(model, aero, omega);
    let eig = crate::numeric::eigenvalues(&a)?;
    let mut cands: Vec<Complex64> = eig.iter().copied().filter(|l| l.im > 1e-9).collect();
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
    pick.map(|p| p.1)
}

/// [`full_solve`] that may not land on any of the roots `taken` (held by other branches):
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
        let b = eigen_pick(model, aero, omega, prev, taken)?;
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

/// Newton iterations allowed for one root.
const NEWTON_ITERATIONS: usize = 60;

/// Scratch of the Newton solves of one branch (no allocation per iteration).
struct Scratch {
    /// Set when an iterate left the oscillatory half-plane (Im λ ≤ 0): the branch is becoming
    /// non-oscillatory, which no smaller speed step cures.
    non_oscillatory: bool,
    c: DMatrix<f64>,
    k: DMatrix<f64>,
    /// The aeroelastic matrices of the previous iterate (the secant of T_ω).
    c0: DMatrix<f64>,
    k0: DMatrix<f64>,
    lu: ComplexLu,
    rhs: Vec<Complex64>,
    u: Vec<Complex64>,
    u2: Vec<Complex64>,
}

impl Scratch {
    fn new(m: usize) -> Self {
        Scratch {
            non_oscillatory: false,
            c: DMatrix::zeros(m, m),
            k: DMatrix::zeros(m, m),
            c0: DMatrix::zeros(m, m),
            k0: DMatrix::zeros(m, m),
            lu: ComplexLu::new(m),
            rhs: vec![Complex64::new(0.0, 0.0); m],
            u: vec![Complex64::new(0.0, 0.0); m],
            u2: vec![Complex64::new(0.0, 0.0); m],
        }
    }
}

/// The p-k root that continues `prev` at the aeroelastic state `aero`, started from the
/// eigenvalue `start` (a prediction, or `prev.lambda`), by Newton's method on the modal
/// eigenproblem of Eq. 52 with q = x e^(λt) and the derivatives at ω = Im λ:
///
///   T(λ, ω) x = [λ² I + λ (2ζΩ − C̃_Ae(ω)) + Ω² − K̃_Ae(ω)] x = 0,  ω = Im λ,  wᴴ x = 1
///
/// (w = prev.vector). Linearised in δλ = a + ib and δx, T x + T_λ x δλ + T_ω x b + T δx = 0
/// gives x + δx = −(u₁ δλ + u₂ b) with u₁ = T⁻¹ T_λ x, u₂ = T⁻¹ T_ω x, and the normalisation
/// wᴴ(x + δx) = 1 two real equations for a and b. T_ω = −λ C̃′_Ae − K̃′_Ae is taken by the
/// secant through the aeroelastic matrices of the last two iterates (superlinear convergence
/// without a second evaluation of the matrices), so one LU per iteration still serves both
/// solves. Without the T_ω
/// term this is Ruhe's nonlinear inverse iteration, δλ = −1/(wᴴu₁), which converges only
/// linearly to the p-k fixed point (at the rate Im λ changes with the ω of the derivatives);
/// the first iteration takes that step. Returns the root and the iterations, or `None` when
/// the iteration fails (a singular step, a non-oscillatory iterate, no convergence).
fn newton_root(
    model: &Model,
    aero: &Aeroelastic,
    prev: &Branch,
    start: Complex64,
    s: &mut Scratch,
) -> Option<(Branch, usize)> {
    let modes = &model.modes;
    let m = modes.len();
    let w = &prev.vector;
    let wn = w.norm_squared();
    if !(wn > 0.0) || !prev.lambda.is_finite() {
        return None;
    }
    let zero = Complex64::new(0.0, 0.0);
    let mut lam = if start.is_finite() {
        start
    } else {
        prev.lambda
    };
    let mut x: Vec<Complex64> = w.iter().map(|v| v / wn).collect();
    // ω of the previous iterate's matrices (in s.c0, s.k0), if any.
    let mut omega0: Option<f64> = None;
    for it in 1..=NEWTON_ITERATIONS {
        let omega = lam.im;
        if !(omega > 1e-9) {
            s.non_oscillatory = true;
            return None;
        }
        aero.matrices(omega, &mut s.c, &mut s.k);
        let t = s.lu.matrix_mut();
        for i in 0..m {
            let wi = modes.omega(i);
            let di = 2.0 * modes.damping[i] * wi;
            for j in 0..m {
                t[(i, j)] = -(lam * s.c[(i, j)]) - s.k[(i, j)];
            }
            t[(i, i)] += lam * lam + lam * di + wi * wi;
            // T_λ x = (2λ I + 2ζΩ − C̃_Ae) x
            let mut r = (2.0 * lam + di) * x[i];
            for j in 0..m {
                r -= s.c[(i, j)] * x[j];
            }
            s.rhs[i] = r;
        }
        if !s.lu.factor_stored() {
            return None;
        }
        s.lu.solve_vector(&s.rhs, &mut s.u);
        let s1: Complex64 = w.iter().zip(&s.u).map(|(a, b)| a.conj() * b).sum();
        if !s1.is_finite() || s1.norm() == 0.0 {
            return None;
        }
        // The secant T_ω x from the matrices of the previous iterate.
        let mut full = None;
        if let Some(w0) = omega0.filter(|w0| *w0 != omega) {
            let inv = 1.0 / (omega - w0);
            for i in 0..m {
                let mut r = zero;
                for j in 0..m {
                    let dc = (s.c[(i, j)] - s.c0[(i, j)]) * inv;
                    let dk = (s.k[(i, j)] - s.k0[(i, j)]) * inv;
                    r -= (lam * dc + dk) * x[j];
                }
                s.rhs[i] = r;
            }
            s.lu.solve_vector(&s.rhs, &mut s.u2);
            let s2: Complex64 = w.iter().zip(&s.u2).map(|(a, b)| a.conj() * b).sum();
            // s₁ a + (i s₁ + s₂) b = −1 in real and imaginary parts.
            let q = Complex64::new(0.0, 1.0) * s1 + s2;
            let det = s1.re * q.im - q.re * s1.im;
            let (da, db) = (-q.im / det, s1.im / det);
            if det.is_finite() && det != 0.0 && da.is_finite() && db.is_finite() {
                full = Some(Complex64::new(da, db));
            }
        }
        std::mem::swap(&mut s.c, &mut s.c0);
        std::mem::swap(&mut s.k, &mut s.k0);
        omega0 = Some(omega);
        let dl = match full {
            Some(dl) => {
                let b = dl.im;
                for ((xi, u1), u2) in x.iter_mut().zip(&s.u).zip(&s.u2) {
                    *xi = -(u1 * dl + u2 * b);
                }
                dl
            }
            None => {
                let step = s1.inv();
                for (xi, ui) in x.iter_mut().zip(&s.u) {
                    *xi = ui * step;
                }
                -step
            }
        };
        let next = lam + dl;
        if !next.is_finite() {
            return None;
        }
        lam = next;
        if dl.norm() <= 1e-12 * lam.norm() {
            let v = DVector::from_vec(x);
            let nv = v.norm();
            if !(nv > 0.0 && nv.is_finite()) || !(lam.im > 1e-9) {
                return None;
            }
            return Some((
                Branch {
                    lambda: lam,
                    vector: v / Complex64::new(nv, 0.0),
                },
                it,
            ));
        }
    }
    None
}

/// Eigenvector continuity a step must keep on every branch (MAC to the previous vector).
const STEP_MAC: f64 = 0.95;
/// The largest eigenvalue change of a step, as a share of the distance to the nearest other
/// branch at the previous speed.
const STEP_GAP_SHARE: f64 = 0.3;
/// The largest eigenvalue change of a step relative to |λ|.
const STEP_RELATIVE: f64 = 0.05;
/// The smallest step, as a share of the largest: below it, the robust path.
const MIN_STEP_SHARE: f64 = 1.0 / 64.0;

/// Every branch continued by [`newton_root`] to the aeroelastic state `aero` (Newton started
/// from the eigenvalues `start`, one per branch), or `None` when a
/// branch fails or a step check fails (see the constants above; two branches on one root fail
/// too). Ended branches stay ended. The error says whether a branch's Newton iterate became
/// non-oscillatory (a smaller step would not help; the robust path decides).
fn continue_all(
    model: &Model,
    aero: &Aeroelastic,
    from: &[Branch],
    start: &[Complex64],
) -> Result<Vec<Branch>, StepFailure> {
    let m = model.modes.len();
    let one = |s: &mut Scratch, (b, l0): (&Branch, &Complex64)| -> Result<Branch, bool> {
        if !b.lambda.is_finite() {
            return Ok(b.clone());
        }
        s.non_oscillatory = false;
        newton_root(model, aero, b, *l0, s)
            .map(|x| x.0)
            .ok_or(s.non_oscillatory)
    };
    #[cfg(feature = "parallel")]
    let next: Vec<Result<Branch, bool>> = {
        use rayon::prelude::*;
        from.par_iter()
            .zip(start.par_iter())
            .map_init(|| Scratch::new(m), |s, x| one(s, x))
            .collect()
    };
    #[cfg(not(feature = "parallel"))]
    let next: Vec<Result<Branch, bool>> = {
        let mut s = Scratch::new(m);
        from.iter().zip(start).map(|x| one(&mut s, x)).collect()
    };
    if next.iter().any(|r| r.is_err()) {
        let non_oscillatory = next.iter().any(|r| matches!(r, Err(true)));
        return Err(StepFailure { non_oscillatory });
    }
    let next: Vec<Branch> = next.into_iter().map(|r| r.expect("checked")).collect();
    for (i, (a, b)) in from.iter().zip(&next).enumerate() {
        if !a.lambda.is_finite() {
            continue;
        }
        let change = (b.lambda - a.lambda).norm();
        let gap = from
            .iter()
            .enumerate()
            .filter(|(j, o)| *j != i && o.lambda.is_finite())
            .map(|(_, o)| (o.lambda - a.lambda).norm())
            .fold(f64::INFINITY, f64::min);
        let shared = next
            .iter()
            .enumerate()
            .any(|(j, o)| j != i && o.lambda.is_finite() && near(b.lambda, &[o.lambda], 1e-3));
        if mac(&b.vector, &a.vector) < STEP_MAC
            || change > STEP_GAP_SHARE * gap
            || change > STEP_RELATIVE * a.lambda.norm()
            || shared
        {
            return Err(StepFailure {
                non_oscillatory: false,
            });
        }
    }
    Ok(next)
}

/// Why a Newton continuation step failed.
#[derive(Clone, Copy, Debug)]
struct StepFailure {
    non_oscillatory: bool,
}

/// Tracks all branches from `from` to the aeroelastic state `aero` by the robust path (one
/// step). No two branches share a root: where two land on one, the branch whose previous
/// eigenvalue lies nearer keeps it and the other is solved again with that root excluded; a
/// branch left without a root of its own ends (see [`ended`]). A branch whose solve fails
/// keeps its previous state.
///
/// With `polish` (the Newton tracking's fallback), each branch's root is picked among the
/// eigenvalues of one state matrix, at the branch's previous frequency, and Newton's method
/// ([`newton_root`]) takes it from there to the p-k fixed point, where the plain robust path
/// iterates the full solve on the frequency (about seven solves per root); where that Newton
/// iterate fails or leaves the picked eigenvector (MAC below [`STEP_MAC`]), the plain path.
fn track_full(model: &Model, aero: &Aeroelastic, from: &[Branch], polish: bool) -> Vec<Branch> {
    let m = model.modes.len();
    let one = |b: &Branch| {
        if !b.lambda.is_finite() {
            return b.clone();
        }
        polish
            .then(|| polished_solve(model, aero, b))
            .flatten()
            .or_else(|| full_solve(model, aero, b))
            .unwrap_or_else(|| b.clone())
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
            pk_solve_excluding(model, aero, &from[loser], &taken).unwrap_or_else(|| ended(m));
    }
    next
}

/// One branch's root at `aero`: Newton from `prev` if it keeps the branch's eigenvector
/// (MAC ≥ [`STEP_MAC`]), else the robust path.
fn solve_one(model: &Model, aero: &Aeroelastic, prev: &Branch) -> Option<Branch> {
    let mut s = Scratch::new(model.modes.len());
    match newton_root(model, aero, prev, prev.lambda, &mut s) {
        Some((b, _)) if mac(&b.vector, &prev.vector) >= STEP_MAC => Some(b),
        _ => full_solve(model, aero, prev),
    }
}

/// Start values of the Newton steps from `u_prev` (branches `state`) to `u`: each eigenvalue
/// extrapolated linearly from the state one step `behind` (speed, eigenvalues), or the branch's
/// own eigenvalue where there is none. A first-order predictor leaves the corrector an error of
/// the order of the step squared, which saves about half of its iterations; the step checks of
/// [`continue_all`] still compare each root with the branch's previous one.
fn predict(
    state: &[Branch],
    behind: Option<&(f64, Vec<Complex64>)>,
    u_prev: f64,
    u: f64,
) -> Vec<Complex64> {
    state
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let Some((ub, lb)) = behind else {
                return b.lambda;
            };
            let (ub, lb) = (*ub, lb[i]);
            let p = b.lambda + (b.lambda - lb) * ((u - u_prev) / (u_prev - ub));
            if u_prev > ub && p.is_finite() && p.im > 0.0 {
                p
            } else {
                b.lambda
            }
        })
        .collect()
}

/// Which tracking a sweep uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Tracking {
    /// Newton continuation with adaptive steps, the robust path where it fails.
    Newton,
    /// The robust path at every step of at most the largest step (the oracle).
    Full,
}

/// The damping ratio below which a branch counts as unstable. A mode with neither structural
/// nor aerodynamic damping (a lateral mode of a section without drag, at ζ = 0) sits at ζ ≈ 0
/// within round-off (|ζ| ~ 1e-17); its sign is no flutter onset.
pub const NEUTRAL_DAMPING: f64 = 1e-9;

/// p-k sweep over the ascending `speeds` (m/s), tracked in steps of at most `max_step` m/s
/// (shorter where the branches change fast, see the module notes); returns the branches at the
/// requested speeds and the first onset, located by bisection to 1e-7 relative. `progress` is
/// called after each requested speed.
pub fn pk_sweep(
    model: &Model,
    site: &Site,
    speeds: &[f64],
    max_step: f64,
    progress: impl FnMut(usize),
) -> (PkSweep, Option<Onset>) {
    sweep_with(model, site, speeds, max_step, Tracking::Newton, progress)
}

/// [`pk_sweep`] by full eigenvalue solves at every step of `max_step` (slow; the oracle of the
/// Newton continuation in tests).
pub fn pk_sweep_full(
    model: &Model,
    site: &Site,
    speeds: &[f64],
    max_step: f64,
) -> (PkSweep, Option<Onset>) {
    sweep_with(model, site, speeds, max_step, Tracking::Full, |_| ())
}

fn sweep_with(
    model: &Model,
    site: &Site,
    speeds: &[f64],
    max_step: f64,
    tracking: Tracking,
    mut progress: impl FnMut(usize),
) -> (PkSweep, Option<Onset>) {
    let mut out = PkSweep::default();
    let mut onset = None;
    let mut state = still_air(model);
    let record = |out: &mut PkSweep, u: f64, st: &[Branch]| {
        out.speeds_m_s.push(u);
        out.frequency_hz
            .push(st.iter().map(Branch::frequency_hz).collect());
        out.damping.push(st.iter().map(Branch::damping).collect());
    };
    out.branch_ended_m_s = vec![None; state.len()];
    let Some(&first) = speeds.first() else {
        return (out, None);
    };
    // The first step from still air, to 2 % of the first speed (at most one step).
    let start = (0.02 * first).min(max_step).max(1e-3).min(first);
    let mut aero = Aeroelastic::new(model, site, start);
    state = match tracking {
        Tracking::Newton => {
            let start: Vec<Complex64> = state.iter().map(|b| b.lambda).collect();
            continue_all(model, &aero, &state, &start)
                .unwrap_or_else(|_| track_full(model, &aero, &state, true))
        }
        Tracking::Full => track_full(model, &aero, &state, false),
    };
    let mut u_prev = start;
    // The state one step back, for the predictor of the Newton steps.
    let mut behind: Option<(f64, Vec<Complex64>)> = None;
    let min_step = max_step * MIN_STEP_SHARE;
    let mut h = max_step;
    for (si, &u) in speeds.iter().enumerate() {
        // At most 100 000 steps per interval, however small `max_step` is.
        let floor = ((u - u_prev) / 1e5).max(0.0);
        while u_prev < u {
            let (uk, next) = match tracking {
                Tracking::Full => {
                    let n = (((u - u_prev) / max_step).ceil()).clamp(1.0, 1e5);
                    let uk = if n <= 1.0 {
                        u
                    } else {
                        u_prev + (u - u_prev) / n
                    };
                    aero = aero.at_speed(site, uk);
                    (uk, track_full(model, &aero, &state, false))
                }
                Tracking::Newton => {
                    let hk = h.max(floor);
                    // Land on the requested speed without a sliver of a step before it.
                    let uk = if u - u_prev <= 1.25 * hk {
                        u
                    } else {
                        u_prev + hk
                    };
                    let trial = aero.at_speed(site, uk);
                    let start = predict(&state, behind.as_ref(), u_prev, uk);
                    match continue_all(model, &trial, &state, &start) {
                        Ok(next) => {
                            aero = trial;
                            h = (1.5 * hk).min(max_step);
                            (uk, next)
                        }
                        // A branch turning non-oscillatory is no tracking ambiguity: halving
                        // the step would only repeat the failure.
                        Err(f) if !f.non_oscillatory && hk > min_step && hk > floor => {
                            h = 0.5 * hk;
                            continue;
                        }
                        // Where continuation fails even at the smallest step, the robust path
                        // takes over with the steps of the full-solve oracle (`max_step`), and
                        // continuation is tried again from there: creeping on at the smallest
                        // step with full solves cost hundreds of solves per speed interval.
                        Err(_) => {
                            let uk = if u - u_prev <= 1.25 * max_step.max(floor) {
                                u
                            } else {
                                u_prev + max_step.max(floor)
                            };
                            aero = aero.at_speed(site, uk);
                            h = max_step;
                            (uk, track_full(model, &aero, &state, true))
                        }
                    }
                }
            };
            for (i, b) in next.iter().enumerate() {
                if !b.lambda.is_finite() && out.branch_ended_m_s[i].is_none() {
                    out.branch_ended_m_s[i] = Some(uk);
                }
            }
            if onset.is_none() {
                if let Some(i) = (0..next.len()).find(|i| {
                    next[*i].damping() < -NEUTRAL_DAMPING && state[*i].damping() >= -NEUTRAL_DAMPING
                }) {
                    onset = Some(bisect(model, site, u_prev, uk, &state, &next, i));
                }
            }
            behind = Some((u_prev, state.iter().map(|b| b.lambda).collect()));
            state = next;
            u_prev = uk;
        }
        record(&mut out, u, &state);
        progress(si);
    }
    (out, onset)
}

/// The onset of branch `mode` between `lo` (stable, state `from`) and `hi` (unstable, state
/// `at_hi`): the zero of the branch's damping ratio ζ(U), by regula falsi with the Illinois
/// modification to 1e-7 relative in U (ζ is smooth in U, so a handful of p-k solves replace
/// the two dozen of a bisection). Each solve starts from the bracket end nearer to the trial
/// speed; the bracket shrinks on both sides, so the result is bracketed like a bisection's.
fn bisect(
    model: &Model,
    site: &Site,
    lo: f64,
    hi: f64,
    from: &[Branch],
    at_hi: &[Branch],
    mode: usize,
) -> Onset {
    let (mut lo, mut hi) = (lo, hi);
    let mut at_hi = at_hi[mode].clone();
    let mut at_lo = from[mode].clone();
    let (mut z_lo, mut z_hi) = (at_lo.damping(), at_hi.damping());
    let base = Aeroelastic::new(model, site, lo);
    // Which end was kept last (−1 low, +1 high): the Illinois halving of the other's value.
    let mut kept = 0i8;
    for _ in 0..200 {
        if hi - lo <= 1e-7 * hi {
            break;
        }
        let width = hi - lo;
        let mut u = if z_lo.is_finite() && z_hi.is_finite() && z_lo != z_hi {
            lo + width * z_lo / (z_lo - z_hi)
        } else {
            0.5 * (lo + hi)
        };
        // Keep the trial inside the bracket, off its ends by 1e-3 of it (at least half the
        // tolerance): a falsi step sticking to one end would not shrink the other.
        let margin = (1e-3 * width).max(2.5e-8 * hi).min(0.5 * width);
        if !u.is_finite() {
            u = 0.5 * (lo + hi);
        }
        u = u.clamp(lo + margin, hi - margin);
        let aero = base.at_speed(site, u);
        let start = if u - lo <= hi - u { &at_lo } else { &at_hi };
        let b = solve_one(model, &aero, start).unwrap_or_else(|| start.clone());
        let z = b.damping();
        if z < 0.0 {
            hi = u;
            z_hi = z;
            at_hi = b;
            if kept == 1 {
                z_lo *= 0.5;
            }
            kept = 1;
        } else {
            lo = u;
            z_lo = z;
            at_lo = b;
            if kept == -1 {
                z_hi *= 0.5;
            }
            kept = -1;
        }
    }
    Onset {
        speed_m_s: 0.5 * (lo + hi),
        frequency_hz: at_hi.frequency_hz(),
        mode,
    }
}
