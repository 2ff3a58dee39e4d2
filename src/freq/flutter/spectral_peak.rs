//! The spectral-peak flutter method (thesis §2.3, method a): the half-power width of each
//! modal response peak S_q,jj (Eq. 58) gives the in-wind damping ζ ≈ Δn/(2 n_peak); the onset is
//! the speed where it reaches zero.

use super::Onset;
use crate::freq::clu::ComplexLu;
use crate::freq::impedance::Aeroelastic;
use crate::freq::loads::{CoherencePath, LoadState};
use crate::structure::lumping::LoadLumping;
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
    aero.impedance(2.0 * PI * n, w.lu.matrix_mut(), &mut w.c, &mut w.k);
    if !w.lu.factor_stored() {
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

/// Speeds between two refreshes of a mode's probe load spectrum S_Q (Eq. 58) in
/// [`spectral_peak_onset`]: the half-power width does not depend on the scale of S_Q, only on
/// the mix of its modal terms, which changes slowly with U; near the onset it does not depend
/// on S_Q at all (the width is that of the impedance's nearly undamped root). Each probe is
/// taken at the middle speed of its block (at the mode's frequency when the block starts), so
/// no speed is more than half a block from its probe's.
pub const PROBE_STRIDE: usize = 10;

/// How [`spectral_peak_onset_with`] searches: the default is fast; `probe_stride = 1,
/// warm_start = false` is the plain search (a scan of ±15 % for every peak and the probe load
/// spectrum at every speed) that the tests compare it with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeakSearch {
    /// Speeds between refreshes of a mode's probe load spectrum ([`PROBE_STRIDE`]).
    pub probe_stride: usize,
    /// Start each peak from the same mode's peak at the speed before ([`warm_peak`]).
    pub warm_start: bool,
    /// The coherence representation of the probe loads (the sweep's `--dense` gives
    /// [`CoherencePath::Dense`]).
    pub path: CoherencePath,
    /// The load lumping of the probe loads (the case's `analysis.load_lumping`).
    pub lumping: LoadLumping,
}

impl Default for PeakSearch {
    fn default() -> Self {
        PeakSearch {
            probe_stride: PROBE_STRIDE,
            warm_start: true,
            path: CoherencePath::Fast,
            lumping: LoadLumping::AppA,
        }
    }
}

/// The half-power point of a peak at `np` (height `hp`) on the side `dir` (±1): steps outward
/// from `np` by `step0`, growing by `grow`, to a bracket (at most 0.3 n_peak away), then regula
/// falsi on 1/S − 2/S_peak to 1e-12 of the peak frequency.
fn half_power(
    s: &mut impl FnMut(f64) -> f64,
    np: f64,
    hp: f64,
    dir: f64,
    step0: f64,
    grow: f64,
) -> Option<f64> {
    let mut step = step0;
    let mut inner = np;
    loop {
        let x = np + dir * step;
        if s(x) < 0.5 * hp {
            let g = |y: f64| 1.0 / s(y) - 2.0 / hp;
            return Some(illinois(g, inner, x, 1e-12 * np));
        }
        inner = x;
        step *= grow;
        if step > 0.3 * np {
            return None;
        }
    }
}

/// The vertex of the parabola through three points (x ascending): abscissa, value and the
/// curvature coefficient b of c + b (x − x_v)²; `None` unless it opens upward.
fn vertex(p: [(f64, f64); 3]) -> Option<(f64, f64, f64)> {
    let [(x0, f0), (x1, f1), (x2, f2)] = p;
    let d01 = (f1 - f0) / (x1 - x0);
    let d12 = (f2 - f1) / (x2 - x1);
    let b = (d12 - d01) / (x2 - x0);
    if !(b > 0.0 && b.is_finite()) {
        return None;
    }
    let xv = 0.5 * (x0 + x1) - d01 / (2.0 * b);
    let fv = f1 - b * (x1 - xv).powi(2);
    xv.is_finite().then_some((xv, fv, b))
}

/// A peak from a good guess (the peak of the same mode at a nearby speed, of width `wp` Hz),
/// searched in x = n²: for one mode with constant derivatives, 1/S ∝ |B̃|² (Eq. 52), which in
/// X = ω² is (ω₀² − X)² + 4ζ²ω₀²X, exactly a parabola; for a peak that one pole of the coupled
/// impedance dominates it is nearly one. Successive parabolas through the three best points
/// find its vertex (about six evaluations on the 12-mode model, the last one confirming); the
/// half-power points come from the secant method in t = (x − x_peak)², in which 1/S is
/// (nearly) linear (about four evaluations a side). `None` (the caller scans) if a parabola
/// opens downward, the vertex runs away, or a step does not settle.
fn warm_peak(
    s: &mut impl FnMut(f64) -> f64,
    n_guess: f64,
    wp: f64,
    shape: &mut [f64; 2],
) -> Option<Peak> {
    let h = (0.5 * wp).clamp(1e-6 * n_guess, 0.05 * n_guess);
    // The vertex to 1e-7 of the prior width (the height, and with it the half-power level,
    // is stationary there; a looser 1e-5 moved widths near the onset, where they shrink fast
    // from speed to speed, by 3e-8).
    let tol = (1e-12 * n_guess).max(1e-7 * wp);
    let xg = n_guess * n_guess;
    let (hx, tol_x) = (2.0 * n_guess * h, 2.0 * n_guess * tol);
    // 1/S at n = √x (zero where B̃ is singular: S is f64::MAX there).
    let mut inv = |x: f64| {
        if x > 0.0 {
            1.0 / s(x.sqrt())
        } else {
            f64::INFINITY
        }
    };
    let mut pts = [
        (xg - hx, inv(xg - hx)),
        (xg, inv(xg)),
        (xg + hx, inv(xg + hx)),
    ];
    let mut found = None;
    for _ in 0..12 {
        let (xv, _, _) = vertex(pts)?;
        if !(xv > 0.0) || (xv.sqrt() - n_guess).abs() > 0.15 * n_guess {
            return None;
        }
        let fv = inv(xv);
        let best = pts.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1))?;
        if (xv - best.0).abs() <= tol_x && fv <= best.1 * (1.0 + 1e-9) {
            found = Some((xv, fv));
            break;
        }
        // Keep the three lowest of the four points, in ascending abscissa.
        let mut four = [pts[0], pts[1], pts[2], (xv, fv)];
        four.sort_by(|a, b| a.1.total_cmp(&b.1));
        let mut three = [four[0], four[1], four[2]];
        three.sort_by(|a, b| a.0.total_cmp(&b.0));
        if three[0].0 == three[1].0 || three[1].0 == three[2].0 {
            return None;
        }
        pts = three;
    }
    let (xp, fmin) = found?;
    let np = xp.sqrt();
    let hp = 1.0 / fmin;
    if !(hp > 0.0 && hp.is_finite()) {
        return None;
    }
    let (_, c, b) = vertex(pts)?;
    // The half-power offset in x by the parabola.
    let gamma = (c.max(fmin) / b).sqrt();
    // 1e-12 of the peak frequency or 1e-9 of the half-width, in x (dx = 2n dn).
    let tol_half = (2e-12 * xp).max(1e-9 * gamma);
    // Each side from the parabola's offset times the ratio found on that side at the speed
    // before (`shape`): how far the peak is from a parabola changes slowly with U.
    let mut side = |dir: f64, first: f64| -> Option<f64> {
        let mut g = |t: f64| inv(xp + dir * t.sqrt()) - 2.0 / hp;
        let (mut t0, mut g0) = (0.0, -fmin);
        let mut t1 = first * first;
        let mut g1 = g(t1);
        for _ in 0..10 {
            if g1 == g0 {
                return None;
            }
            let t2 = t1 - g1 * (t1 - t0) / (g1 - g0);
            // x within ±0.5 x_peak (n within about −30 % and +22 %).
            if !(t2 > 0.0 && t2.is_finite() && t2 < (0.5 * xp).powi(2)) {
                return None;
            }
            let g2 = g(t2);
            if (t2.sqrt() - t1.sqrt()).abs() <= tol_half {
                return Some(xp + dir * t2.sqrt());
            }
            (t0, g0, t1, g1) = (t1, g1, t2, g2);
        }
        None
    };
    let ok = |r: f64| {
        if r.is_finite() && (0.5..2.0).contains(&r) {
            r
        } else {
            1.0
        }
    };
    let x1 = side(-1.0, gamma * ok(shape[0]))?;
    let x2 = side(1.0, gamma * ok(shape[1]))?;
    if !(x1 > 0.0) {
        return None;
    }
    *shape = [(xp - x1) / gamma, (x2 - xp) / gamma];
    Some(Peak {
        frequency_hz: np,
        height: hp,
        width_hz: x2.sqrt() - x1.sqrt(),
    })
}

/// The peak of S_q,jj (Eq. 58) near `n_guess` (Hz) with the modal load spectrum held at `sq`
/// across the narrow peak. Cold (no `prior_width_hz`): the highest of a scan over ±15 %,
/// refined by Brent's method on 1/S (a parabola near a resonance), and the half-power points
/// by regula falsi on 1/S − 2/S_peak, each to 1e-12 of the peak frequency. Warm (the width of
/// this mode's peak at a nearby speed is known): [`warm_peak`], the cold search if it fails.
fn modal_peak(
    aero: &Aeroelastic,
    sq: &DMatrix<Complex64>,
    j: usize,
    n_guess: f64,
    prior_width_hz: Option<f64>,
    shape: &mut [f64; 2],
    w: &mut PeakScratch,
) -> Option<Peak> {
    let mut s = |n: f64| modal_response(aero, sq, j, n, w);
    if let Some(wp) = prior_width_hz.filter(|x| x.is_finite() && *x > 0.0) {
        if let Some(p) = warm_peak(&mut s, n_guess, wp, shape) {
            return Some(p);
        }
    }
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
    // Half-power points: expand outward by factors of 4 from 1e-4 n_peak to a bracket.
    let n1 = half_power(&mut s, np, hp, -1.0, 1e-4 * np, 4.0)?;
    let n2 = half_power(&mut s, np, hp, 1.0, 1e-4 * np, 4.0)?;
    Some(Peak {
        frequency_hz: np,
        height: hp,
        width_hz: n2 - n1,
    })
}

/// One mode's walk up the speeds: its peak at each speed (the guess and the prior width from
/// the speed before), and the probe load spectra it used (one per `stride` speeds).
fn mode_walk(
    model: &Model,
    speeds: &[f64],
    aero: &[Aeroelastic],
    loads: &[LoadState],
    stride: usize,
    warm: bool,
    j: usize,
) -> (Vec<Option<Peak>>, Vec<DMatrix<Complex64>>) {
    let m = model.modes.len();
    let mut guess = model.modes.frequencies_hz[j];
    // The first peak warm from the still-air half-power width 2ζn (the warm search widens its
    // points as it goes; a cold scan where it fails).
    let mut prior: Option<f64> = Some(2.0 * model.modes.damping[j] * guess).filter(|_| warm);
    let mut pw = PeakScratch::new(m);
    let mut probes: Vec<DMatrix<Complex64>> = Vec::with_capacity(loads.len());
    let mut peaks: Vec<Option<Peak>> = Vec::with_capacity(aero.len());
    // One workspace for every probe: its layout depends on the model's geometry and the
    // coherence path, which the load states share, not on the speed.
    let mut ws = loads.first().map(LoadState::workspace);
    let mut shape = [1.0; 2];
    for (si, a) in aero.iter().enumerate() {
        if si % stride == 0 {
            let ls = &loads[si / stride];
            let mut sq = DMatrix::zeros(m, m);
            let ws = ws.get_or_insert_with(|| ls.workspace());
            ls.modal_spectrum(guess, ws, &mut sq);
            probes.push(sq);
        }
        // A peak lost at the two speeds before is searched for again only where the probe is
        // refreshed: a heavily damped mode whose peak has merged into another's stays lost, and
        // each search of it is a full scan.
        let lost = si >= 2 && peaks[si - 1].is_none() && peaks[si - 2].is_none();
        let p = if lost && si % stride != 0 {
            None
        } else if warm {
            let (g, w) = predicted(speeds, &peaks, si, guess, prior);
            modal_peak(a, &probes[si / stride], j, g, w, &mut shape, &mut pw)
        } else {
            modal_peak(a, &probes[si / stride], j, guess, None, &mut shape, &mut pw)
        };
        if let Some(pk) = p {
            guess = pk.frequency_hz;
        }
        prior = p.map(|pk| pk.width_hz).filter(|_| warm);
        peaks.push(p);
    }
    (peaks, probes)
}

/// The warm start of a mode's peak at speed index `si`: frequency and width extrapolated
/// linearly in U from the mode's peaks at the two speeds before (the width kept above a quarter
/// of the last one: it may pass through a minimum), or the last peak's (`guess`, `prior`).
fn predicted(
    speeds: &[f64],
    peaks: &[Option<Peak>],
    si: usize,
    guess: f64,
    prior: Option<f64>,
) -> (f64, Option<f64>) {
    if si < 2 {
        return (guess, prior);
    }
    let (Some(a), Some(b)) = (peaks[si - 2], peaks[si - 1]) else {
        return (guess, prior);
    };
    let (u0, u1, u2) = (speeds[si - 2], speeds[si - 1], speeds[si]);
    if !(u1 > u0 && u2 > u1) {
        return (guess, prior);
    }
    let r = (u2 - u1) / (u1 - u0);
    let f = b.frequency_hz + r * (b.frequency_hz - a.frequency_hz);
    let w = (b.width_hz + r * (b.width_hz - a.width_hz)).max(0.25 * b.width_hz);
    if f.is_finite() && f > 0.0 && (f / b.frequency_hz - 1.0).abs() < 0.1 {
        (f, prior.map(|_| w))
    } else {
        (guess, prior)
    }
}

/// `f` over `0..n` (in parallel with the `parallel` feature).
fn map_indices<T: Send>(n: usize, f: impl Fn(usize) -> T + Sync + Send) -> Vec<T> {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        (0..n).into_par_iter().map(f).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        (0..n).map(f).collect()
    }
}

/// The spectral-peak method (a): widths of every modal peak at the `speeds` (ascending, m/s),
/// then golden-section search of the width's minimum for each mode whose width has an interior
/// minimum; the onset is the lowest such minimum with ζ below 1e-3. Each mode's peak is
/// followed up the speeds from its still-air frequency; its probe load spectrum S_Q (Eq. 58 at
/// the peak's frequency) is refreshed every [`PROBE_STRIDE`] speeds. `progress` gets the index
/// of the last speed done. Returns the table `[speed][mode]` and the onset.
pub fn spectral_peak_onset(
    model: &Model,
    site: &Site,
    speeds: &[f64],
    progress: impl FnMut(usize),
) -> (Vec<Vec<Option<Peak>>>, Option<Onset>) {
    spectral_peak_onset_with(model, site, speeds, PeakSearch::default(), progress)
}

/// [`spectral_peak_onset`] searched as `how` says.
pub fn spectral_peak_onset_with(
    model: &Model,
    site: &Site,
    speeds: &[f64],
    how: PeakSearch,
    mut progress: impl FnMut(usize),
) -> (Vec<Vec<Option<Peak>>>, Option<Onset>) {
    let m = model.modes.len();
    let ns = speeds.len();
    if m == 0 || ns == 0 {
        return (vec![Vec::new(); ns], None);
    }
    let stride = how.probe_stride.max(1);
    let warm = how.warm_start;
    let zero = vec![0.0; model.nodes.len()];
    let base = Aeroelastic::new(model, site, speeds[0]);
    let aero: Vec<Aeroelastic> = speeds.iter().map(|&u| base.at_speed(site, u)).collect();
    let loads: Vec<LoadState> = map_indices(ns.div_ceil(stride), |p| {
        // At the middle of the block of speeds it serves (half the distance to its ends).
        let at = (p * stride + stride / 2).min(ns - 1);
        LoadState::with_lumping(model, site, speeds[at], &zero, how.path, how.lumping)
    });
    let walks = map_indices(m, |j| {
        mode_walk(model, speeds, &aero, &loads, stride, warm, j)
    });
    progress(ns - 1);
    let table: Vec<Vec<Option<Peak>>> = (0..ns)
        .map(|si| walks.iter().map(|(p, _)| p[si]).collect())
        .collect();
    let onsets = map_indices(m, |j| {
        let z: Vec<f64> = walks[j]
            .0
            .iter()
            .map(|p| p.map_or(f64::INFINITY, |p| p.damping()))
            .collect();
        // Interior local minima of the width, in ascending speed; the first that reaches zero
        // is this mode's onset.
        for k in 1..z.len().saturating_sub(1) {
            if !(z[k].is_finite() && z[k] < z[k - 1] && z[k] <= z[k + 1]) {
                continue;
            }
            let probe = &walks[j].1[k / stride];
            let peaks = &walks[j].0;
            if let Some(o) = refine_width_minimum(site, &aero[k], probe, peaks, speeds, warm, j, k)
            {
                return Some(o);
            }
        }
        None
    });
    let onset = onsets.into_iter().flatten().min_by(|a, b| {
        a.speed_m_s
            .total_cmp(&b.speed_m_s)
            .then(a.mode.cmp(&b.mode))
    });
    (table, onset)
}

/// Golden-section search of the width minimum of mode `j` on [U_{k−1}, U_{k+1}]; an onset if
/// the minimum width is below ζ = 1e-3. The modal load spectrum is held at the probe `sq` of
/// U_k: near the onset the half-power width is that of the impedance's nearly undamped root
/// (Eq. 58 with H = B̃⁻¹), so the speed where it vanishes does not depend on S_Q; only the
/// impedance is evaluated at each trial speed, each peak started from the last one.
fn refine_width_minimum(
    site: &Site,
    base: &Aeroelastic,
    sq: &DMatrix<Complex64>,
    peaks: &[Option<Peak>],
    speeds: &[f64],
    warm: bool,
    j: usize,
    k: usize,
) -> Option<Onset> {
    let m = sq.nrows();
    let mut g_at = peaks[k]?.frequency_hz;
    let mut prior = peaks[k].map(|p| p.width_hz).filter(|_| warm);
    let mut w = PeakScratch::new(m);
    let mut shape = [1.0; 2];
    let mut eval = |u: f64| -> (f64, f64) {
        let aero = base.at_speed(site, u);
        match modal_peak(&aero, sq, j, g_at, prior, &mut shape, &mut w) {
            Some(p) => {
                g_at = p.frequency_hz;
                prior = Some(p.width_hz).filter(|_| warm);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::DerivativeSource;
    use std::path::Path;

    /// Without self-excited forces the impedance is diagonal, B̃_jj = ω_j² − ω² + 2iζ_jω_jω, so
    /// S_q,jj = S_Q,jj/|B̃_jj|² (Eq. 58) and its peak has a closed form: with X = ω², |B̃_jj|²
    /// = (ω_j² − X)² + 4ζ²ω_j²X is least at X* = ω_j²(1 − 2ζ²) and twice that at
    /// X* ± 2ζ√(1 − ζ²) ω_j². Both the cold search and the warm one (started off the peak
    /// with a wrong width) must find it.
    #[test]
    fn peak_search_finds_the_closed_form_half_power_points_of_one_mode() {
        let mut c = crate::case::load(Path::new("data/flat-plate/case.toml")).unwrap();
        for mem in &mut c.model.members {
            mem.aero.derivatives = DerivativeSource::None;
        }
        let m = c.model.modes.len();
        c.model.modes.damping = (0..m).map(|i| 0.004 + 0.01 * i as f64).collect();
        let aero = Aeroelastic::new(&c.model, &c.site, 40.0);
        // Any Hermitian positive definite load spectrum: only S_Q,jj reaches mode j here.
        let sq = DMatrix::from_fn(m, m, |p, q| {
            if p == q {
                Complex64::new(2.0 + p as f64, 0.0)
            } else {
                Complex64::new(0.3, 0.1 * (p as f64 - q as f64))
            }
        });
        let mut w = PeakScratch::new(m);
        for j in 0..m {
            let (wj, z) = (c.model.modes.omega(j), c.model.modes.damping[j]);
            let xs = wj * wj * (1.0 - 2.0 * z * z);
            let d = 2.0 * z * (1.0 - z * z).sqrt() * wj * wj;
            let np = xs.sqrt() / (2.0 * PI);
            let width = ((xs + d).sqrt() - (xs - d).sqrt()) / (2.0 * PI);
            let height = sq[(j, j)].re / (4.0 * z * z * wj.powi(4) * (1.0 - z * z));
            let n0 = c.model.modes.frequencies_hz[j];
            let starts = [
                (n0, None),
                (np + 0.3 * width, Some(2.0 * width)),
                (np - 2.0 * width, Some(0.3 * width)),
            ];
            for (guess, prior) in starts {
                let mut shape = [1.0; 2];
                let p = modal_peak(&aero, &sq, j, guess, prior, &mut shape, &mut w)
                    .unwrap_or_else(|| panic!("mode {j}: no peak from {guess} Hz"));
                assert!(
                    (p.width_hz / width - 1.0).abs() < 1e-8,
                    "mode {j} from {guess} Hz, prior {prior:?}: width {} vs {width}",
                    p.width_hz
                );
                // A minimum is located to about √ε of its abscissa (1/S is flat there), i.e.
                // to a few millionths of this width; the height is stationary there.
                assert!(
                    (p.frequency_hz - np).abs() < 1e-5 * width,
                    "mode {j} from {guess} Hz: peak at {} vs {np}",
                    p.frequency_hz
                );
                assert!((p.height / height - 1.0).abs() < 1e-9);
                assert!((p.damping() / (width / (2.0 * np)) - 1.0).abs() < 2e-8);
            }
        }
    }
}
