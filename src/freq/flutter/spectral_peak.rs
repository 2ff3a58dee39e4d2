//! The spectral-peak flutter method (thesis §2.3, method a): the half-power width of each
//! modal response peak S_q,jj (Eq. 58) gives the in-wind damping ζ ≈ Δn/(2 n_peak); the onset is
//! the speed where it reaches zero.

use super::Onset;
use crate::freq::clu::ComplexLu;
use crate::freq::impedance::Aeroelastic;
use crate::freq::loads::{CoherencePath, LoadState};
use crate::structure::Model;
use crate::wind::Site;
use nalgebra::DMatrix;
use num_complex::Complex64;
use std::f64::consts::PI;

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

/// Brent's minimisation (Forsythe, Malcolm & Moler, `fmin`: golden section with parabolic
/// steps) of `f` on [a, b] to `tol` absolute (and √ε relative); returns the abscissa and the
/// value there. On 1/S of a resonance peak, which is nearly a parabola, the parabolic steps
/// converge in a few evaluations.
fn brent_min(mut f: impl FnMut(f64) -> f64, a: f64, b: f64, tol: f64) -> (f64, f64) {
    let c = 0.5 * (3.0 - 5f64.sqrt());
    let eps = f64::EPSILON.sqrt();
    let (mut a, mut b) = (a.min(b), a.max(b));
    let mut x = a + c * (b - a);
    let (mut v, mut w) = (x, x);
    let mut fx = f(x);
    let (mut fv, mut fw) = (fx, fx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..200 {
        let xm = 0.5 * (a + b);
        let tol1 = eps * x.abs() + tol / 3.0;
        let tol2 = 2.0 * tol1;
        if (x - xm).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 {
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            } else {
                q = -q;
            }
            let r = e;
            e = d;
            if p.abs() < (0.5 * q * r).abs() && p > q * (a - x) && p < q * (b - x) {
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = tol1.copysign(xm - x);
                }
                golden = false;
            }
        }
        if golden {
            e = if x < xm { b - x } else { a - x };
            d = c * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let fu = f(u);
        if fu <= fx {
            if u < x {
                b = x;
            } else {
                a = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    (x, fx)
}

/// The root of `g` in [a, b] (g(a), g(b) of opposite signs) by regula falsi with the Illinois
/// modification, to `tol` absolute.
fn illinois(mut g: impl FnMut(f64) -> f64, a: f64, b: f64, tol: f64) -> f64 {
    let (mut a, mut b) = (a, b);
    let (mut ga, mut gb) = (g(a), g(b));
    let mut side = 0i8;
    for _ in 0..100 {
        if (b - a).abs() <= tol {
            break;
        }
        let x = if gb != ga {
            (a * gb - b * ga) / (gb - ga)
        } else {
            0.5 * (a + b)
        };
        let x = if x.is_finite() { x } else { 0.5 * (a + b) };
        let gx = g(x);
        if gx == 0.0 {
            return x;
        }
        if (gx > 0.0) == (gb > 0.0) {
            (b, gb) = (x, gx);
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        } else {
            (a, ga) = (x, gx);
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        }
        if (b - a).abs() <= tol {
            break;
        }
    }
    if ga.abs() < gb.abs() {
        a
    } else {
        b
    }
}

/// Scratch of the peak evaluations (no allocation per frequency).
struct PeakScratch {
    b: DMatrix<Complex64>,
    c: DMatrix<f64>,
    k: DMatrix<f64>,
    lu: ComplexLu,
    e: Vec<Complex64>,
    h: Vec<Complex64>,
    scratch: Vec<Complex64>,
}

impl PeakScratch {
    fn new(m: usize) -> Self {
        PeakScratch {
            b: DMatrix::zeros(m, m),
            c: DMatrix::zeros(m, m),
            k: DMatrix::zeros(m, m),
            lu: ComplexLu::new(m),
            e: vec![Complex64::new(0.0, 0.0); m],
            h: vec![Complex64::new(0.0, 0.0); m],
            scratch: vec![Complex64::new(0.0, 0.0); m],
        }
    }
}

/// S_q,jj(n) = h_jᵀ S_Q h̄_j (Eq. 58) with h_j the j-th row of H = B̃_c⁻¹ (Eq. 52), i.e.
/// B̃_cᵀ h_j = e_j, at `n` Hz; `f64::MAX` where B̃_c is singular (an undamped root).
fn modal_response(
    aero: &Aeroelastic,
    sq: &DMatrix<Complex64>,
    j: usize,
    n: f64,
    w: &mut PeakScratch,
) -> f64 {
    let m = sq.nrows();
    aero.impedance(2.0 * PI * n, &mut w.b, &mut w.c, &mut w.k);
    if !w.lu.factor(&w.b) {
        return f64::MAX;
    }
    w.e.fill(Complex64::new(0.0, 0.0));
    w.e[j] = Complex64::new(1.0, 0.0);
    w.lu.solve_transpose_vector(&w.e, &mut w.h, &mut w.scratch);
    let mut r = 0.0;
    for q in 0..m {
        let mut row = Complex64::new(0.0, 0.0);
        for p in 0..m {
            row += sq[(p, q)] * w.h[p];
        }
        r += (row * w.h[q].conj()).re;
    }
    if r.is_finite() {
        r
    } else {
        f64::MAX
    }
}

/// Scan points of the peak search over ±15 % of the guess (the guess itself is one).
const SCAN_POINTS: usize = 24;

/// The peak of S_q,jj (Eq. 58) near `n_guess` (Hz) with the modal load spectrum held at its
/// value at `n_guess` across the narrow peak: the highest of a scan over ±15 %, refined by
/// Brent's method on 1/S (a parabola near a resonance), and its half-power points by regula
/// falsi on 1/S − 2/S_peak, each to 1e-12 of the peak frequency.
fn modal_peak(
    aero: &Aeroelastic,
    sq: &DMatrix<Complex64>,
    j: usize,
    n_guess: f64,
    w: &mut PeakScratch,
) -> Option<Peak> {
    let mut s = |n: f64| modal_response(aero, sq, j, n, w);
    let (lo, hi) = (0.85 * n_guess, 1.15 * n_guess);
    let mut best = (lo, 0.0);
    for i in 0..=SCAN_POINTS {
        let n = lo + (hi - lo) * i as f64 / SCAN_POINTS as f64;
        let v = s(n);
        if v > best.1 {
            best = (n, v);
        }
    }
    if !(best.1 > 0.0) {
        return None;
    }
    let h = (hi - lo) / SCAN_POINTS as f64;
    let (np, inv) = brent_min(|x| 1.0 / s(x), best.0 - h, best.0 + h, 1e-12 * n_guess);
    let hp = (1.0 / inv).max(best.1);
    let np = if 1.0 / inv >= best.1 { np } else { best.0 };
    // Half-power points: expand outward by factors of 4 from 1e-4 n_peak to a bracket, then
    // regula falsi.
    let mut half = |dir: f64| -> Option<f64> {
        let mut step = 1e-4 * np;
        let mut inner = np;
        loop {
            let x = np + dir * step;
            if s(x) < 0.5 * hp {
                let g = |y: f64| 1.0 / s(y) - 2.0 / hp;
                return Some(illinois(g, inner, x, 1e-12 * np));
            }
            inner = x;
            step *= 4.0;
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
        let one = |(ws, pw): &mut (crate::freq::loads::Workspace, PeakScratch), j: usize| {
            let mut sq = DMatrix::zeros(m, m);
            loads.modal_spectrum(guess[j], ws, &mut sq);
            modal_peak(&aero, &sq, j, guess[j], pw)
        };
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            modes
                .par_iter()
                .map_init(
                    || (loads.workspace(), PeakScratch::new(m)),
                    |w, &j| one(w, j),
                )
                .collect()
        }
        #[cfg(not(feature = "parallel"))]
        {
            let mut w = (loads.workspace(), PeakScratch::new(m));
            modes.iter().map(|&j| one(&mut w, j)).collect()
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
            if let Some(o) = refine_width_minimum(model, site, &table, speeds, j, k) {
                if onset.is_none_or(|b| o.speed_m_s < b.speed_m_s) {
                    onset = Some(o);
                }
                break;
            }
        }
    }
    (table, onset)
}

/// Golden-section search of the width minimum of mode `j` on [U_{k−1}, U_{k+1}]; an onset if
/// the minimum width is below ζ = 1e-3. The modal load spectrum is held at its value at U_k
/// and the peak's frequency there: near the onset the half-power width is that of the
/// impedance's nearly undamped root (Eq. 58 with H = B̃⁻¹), so the speed where it vanishes
/// does not depend on S_Q; only the impedance is evaluated at each trial speed.
fn refine_width_minimum(
    model: &Model,
    site: &Site,
    table: &[Vec<Option<Peak>>],
    speeds: &[f64],
    j: usize,
    k: usize,
) -> Option<Onset> {
    let m = model.modes.len();
    let mut g_at = table[k][j].map_or(model.modes.frequencies_hz[j], |p| p.frequency_hz);
    let zero = vec![0.0; model.nodes.len()];
    let loads = LoadState::new(model, site, speeds[k], &zero, CoherencePath::Fast);
    let mut sq = DMatrix::zeros(m, m);
    loads.modal_spectrum(g_at, &mut loads.workspace(), &mut sq);
    let base = Aeroelastic::new(model, site, speeds[k]);
    let mut w = PeakScratch::new(m);
    let mut eval = |u: f64| -> (f64, f64) {
        let aero = base.at_speed(site, u);
        match modal_peak(&aero, &sq, j, g_at, &mut w) {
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
