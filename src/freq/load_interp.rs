//! The modal load spectrum S_Q(n) (Eq. 42-54, with the app. A correction) as a piecewise
//! Chebyshev interpolant in ln n, for the adaptive integration of the response
//! ([`super::adaptive`]).
//!
//! The response spectrum S_q = H̃ S_Q H̃ᴴ (Eq. 58) is sharp only through the transfer matrix
//! H̃ (the resonances); S_Q itself is a smooth function of frequency — turbulence spectra,
//! admittances and coherences are smooth in ln n — and it is what costs: the coherences of
//! every node pair and the products with the mode shapes. So S_Q is evaluated at the
//! Chebyshev–Lobatto points of panels in x = ln n (degree [`DEGREE`]), the panels halved until
//! the tail of every entry's Chebyshev series is below `tolerance` × √(S̄_ii S̄_jj) (S̄ the
//! panel's smallest diagonal), and the integration's nodes take S_Q from the barycentric
//! formula. About 100-250 evaluations per speed replace the integration's 400-800; the
//! impedance and the transfer matrix stay exact at every node.

use super::loads::LoadState;
use nalgebra::DMatrix;
use num_complex::Complex64;
use std::collections::HashMap;
use std::f64::consts::PI;

/// Degree of the interpolant on each panel (DEGREE + 1 Chebyshev–Lobatto points, the two ends
/// shared with the neighbours).
pub const DEGREE: usize = 8;

/// Below this tolerance the interpolant needs about as many evaluations as the integration has
/// nodes (the ESDU 86010 coherence has a kink per pair class, where its c ≥ 1 clamp sets in, so
/// convergence is algebraic there), and the sweep evaluates S_Q directly instead.
pub const MIN_LOAD_TOLERANCE: f64 = 1e-6;

/// Initial panel width in ln n: half a decade.
const INITIAL_WIDTH: f64 = std::f64::consts::LN_10 / 2.0;

/// What building the interpolant did.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct LoadInterpReport {
    /// Evaluations of S_Q.
    pub evaluations: usize,
    pub panels: usize,
    /// The largest relative tail estimate over panels and entries.
    pub error_estimate: f64,
    /// Whether every panel met the tolerance within the bound on evaluations.
    pub converged: bool,
}

/// S_Q(n) on [f_min, f_max] Hz as piecewise Chebyshev interpolants in ln n.
pub struct LoadInterpolant {
    m: usize,
    /// Panel edges in x = ln n, ascending (panels + 1 values).
    edges: Vec<f64>,
    /// Per panel, the DEGREE + 1 node values (each M × M, column-major) in ascending x.
    values: Vec<Vec<Complex64>>,
}

/// The DEGREE + 1 Chebyshev–Lobatto points of [a, b], ascending, with the ends and the midpoint
/// exact (so that neighbours and halves share them bit for bit).
fn lobatto(a: f64, b: f64) -> [f64; DEGREE + 1] {
    let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
    let mut x = [0.0; DEGREE + 1];
    for (k, xk) in x.iter_mut().enumerate() {
        *xk = c - h * (k as f64 * PI / DEGREE as f64).cos();
    }
    x[0] = a;
    x[DEGREE] = b;
    x[DEGREE / 2] = c;
    x
}

/// The tail |c_(P−1)| + |c_P| of the Chebyshev series through the Lobatto values `f` (ascending
/// x) of one entry, `stride` apart in `f`.
fn tail(f: &[Complex64], stride: usize, offset: usize) -> f64 {
    let p = DEGREE;
    let coef = |j: usize| -> Complex64 {
        let mut s = Complex64::new(0.0, 0.0);
        for k in 0..=p {
            let w = if k == 0 || k == p { 0.5 } else { 1.0 };
            // T_j at t_k = −cos(kπ/P) is cos(jπ(P − k)/P).
            s += f[k * stride + offset] * (w * (j as f64 * PI * (p - k) as f64 / p as f64).cos());
        }
        let c = s * (2.0 / p as f64);
        if j == p {
            c * 0.5
        } else {
            c
        }
    };
    coef(p - 1).norm() + coef(p).norm()
}

impl LoadInterpolant {
    /// Builds the interpolant of `loads`' S_Q on [f_min, f_max] Hz (f_min > 0) to the relative
    /// `tolerance`, with at most `max_evaluations` evaluations of S_Q (in parallel).
    pub fn build(
        loads: &LoadState,
        m: usize,
        f_min: f64,
        f_max: f64,
        tolerance: f64,
        max_evaluations: usize,
    ) -> (Self, LoadInterpReport) {
        let (xa, xb) = (f_min.ln(), f_max.ln());
        let np = (((xb - xa) / INITIAL_WIDTH).ceil() as usize).max(2);
        let mut pending: Vec<(f64, f64)> = (0..np)
            .map(|i| {
                let a = if i == 0 {
                    xa
                } else {
                    xa + (xb - xa) * i as f64 / np as f64
                };
                let b = if i + 1 == np {
                    xb
                } else {
                    xa + (xb - xa) * (i + 1) as f64 / np as f64
                };
                (a, b)
            })
            .collect();
        let mm = m * m;
        let mut cache: HashMap<u64, Vec<Complex64>> = HashMap::new();
        let mut done: Vec<(f64, f64, Vec<Complex64>)> = Vec::new();
        let mut worst = 0.0f64;
        let mut converged = true;
        while !pending.is_empty() {
            // Evaluate the new nodes of the pending panels in parallel.
            let mut need: Vec<f64> = pending
                .iter()
                .flat_map(|&(a, b)| lobatto(a, b))
                .filter(|x| !cache.contains_key(&x.to_bits()))
                .collect();
            need.sort_by(|a, b| a.total_cmp(b));
            need.dedup_by(|a, b| a.to_bits() == b.to_bits());
            let vals = evaluate(loads, m, &need);
            for (x, v) in need.iter().zip(vals) {
                cache.insert(x.to_bits(), v);
            }
            let budget_left = cache.len() + 2 * (DEGREE - 1) * pending.len() <= max_evaluations;
            let mut next = Vec::new();
            for &(a, b) in &pending {
                let xs = lobatto(a, b);
                let mut f = Vec::with_capacity((DEGREE + 1) * mm);
                for x in &xs {
                    f.extend_from_slice(&cache[&x.to_bits()]);
                }
                let err = panel_error(&f, m);
                if err <= tolerance || !budget_left || b - a < 1e-6 {
                    if err > tolerance {
                        converged = false;
                    }
                    worst = worst.max(err);
                    done.push((a, b, f));
                } else {
                    let c = 0.5 * (a + b);
                    next.push((a, c));
                    next.push((c, b));
                }
            }
            pending = next;
        }
        done.sort_by(|p, q| p.0.total_cmp(&q.0));
        let mut edges: Vec<f64> = done.iter().map(|p| p.0).collect();
        edges.push(done.last().map_or(xb, |p| p.1));
        let report = LoadInterpReport {
            evaluations: cache.len(),
            panels: done.len(),
            error_estimate: worst,
            converged,
        };
        let values = done.into_iter().map(|p| p.2).collect();
        (LoadInterpolant { m, edges, values }, report)
    }

    /// S_Q at `n_hz` (inside the built range; outside it the end panels extrapolate) into `out`
    /// (M × M), by the barycentric formula of the panel holding ln n.
    pub fn at(&self, n_hz: f64, out: &mut DMatrix<Complex64>) {
        let m = self.m;
        let mm = m * m;
        let x = n_hz.ln();
        let np = self.values.len();
        let p = self
            .edges
            .partition_point(|e| *e <= x)
            .saturating_sub(1)
            .min(np - 1);
        let xs = lobatto(self.edges[p], self.edges[p + 1]);
        let f = &self.values[p];
        let o = out.as_mut_slice();
        if let Some(k) = xs.iter().position(|xk| *xk == x) {
            o.copy_from_slice(&f[k * mm..(k + 1) * mm]);
            return;
        }
        let mut w = [0.0; DEGREE + 1];
        let mut sum = 0.0;
        for k in 0..=DEGREE {
            let s = if k % 2 == 0 { 1.0 } else { -1.0 };
            let e = if k == 0 || k == DEGREE { 0.5 } else { 1.0 };
            w[k] = s * e / (x - xs[k]);
            sum += w[k];
        }
        o.fill(Complex64::new(0.0, 0.0));
        for k in 0..=DEGREE {
            let c = w[k] / sum;
            for (ov, fv) in o.iter_mut().zip(&f[k * mm..(k + 1) * mm]) {
                *ov += fv * c;
            }
        }
    }
}

/// The largest relative tail of the panel's entries (upper triangle with the diagonal), each
/// against √(S̄_ii S̄_jj) with S̄ the smallest diagonal over the panel's nodes (a diagonal that
/// vanishes is measured against 1e-14 of the largest one).
fn panel_error(f: &[Complex64], m: usize) -> f64 {
    let mm = m * m;
    let smallest: Vec<f64> = (0..m)
        .map(|i| {
            (0..=DEGREE)
                .map(|k| f[k * mm + i + m * i].re.abs())
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let floor = 1e-14 * smallest.iter().cloned().fold(0.0, f64::max);
    if floor == 0.0 {
        return 0.0;
    }
    let mut worst = 0.0f64;
    for j in 0..m {
        for i in 0..=j {
            let scale = (smallest[i] * smallest[j]).sqrt().max(floor);
            worst = worst.max(tail(f, mm, i + m * j) / scale);
        }
    }
    worst
}

/// S_Q (M × M, column-major) at each x = ln n of `xs`, in parallel.
fn evaluate(loads: &LoadState, m: usize, xs: &[f64]) -> Vec<Vec<Complex64>> {
    let init = || (loads.workspace(), DMatrix::<Complex64>::zeros(m, m));
    let one = |w: &mut (super::loads::Workspace, DMatrix<Complex64>), x: &f64| {
        loads.modal_spectrum(x.exp(), &mut w.0, &mut w.1);
        w.1.as_slice().to_vec()
    };
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        xs.par_iter().map_init(init, one).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        let mut w = init();
        xs.iter().map(|x| one(&mut w, x)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tail_of_a_polynomial_of_lower_degree_vanishes() {
        // A polynomial of degree P − 2 has no T_(P−1), T_P terms; T_P itself has tail 1.
        let xs = lobatto(-1.0, 1.0);
        let f: Vec<Complex64> = xs
            .iter()
            .map(|x| Complex64::new(x.powi(DEGREE as i32 - 2) - 0.3 * x, 2.0 * x * x))
            .collect();
        assert!(tail(&f, 1, 0) < 1e-13, "{}", tail(&f, 1, 0));
        let tp: Vec<Complex64> = xs
            .iter()
            .map(|x| Complex64::new((DEGREE as f64 * x.acos()).cos(), 0.0))
            .collect();
        assert!((tail(&tp, 1, 0) - 1.0).abs() < 1e-12, "{}", tail(&tp, 1, 0));
    }
}
