//! The fixed-point iteration σ = F(σ) of the amplitude-dependent vortex-induced response
//! (thesis §3.2: "the response calculation is to be carried out by fixed-point iteration"),
//! damped, with a scan for every solution so that a second one is reported, not hidden.

use serde::Serialize;

/// Outcome of [`solve`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FixedPoint {
    /// The solution reached by the damped iteration from rest (σ₀ = F(0)).
    pub sigma: f64,
    pub iterations: usize,
    /// Whether |σ_{k+1} − σ_k| ≤ tol·σ_k was reached.
    pub converged: bool,
    /// Every root of F(σ) = σ found on [0, 100 σ_scale] (ascending); more than one stable
    /// root means the amplitude law allows two responses (a hysteresis the thesis's single
    /// iteration would hide).
    pub solutions: Vec<f64>,
    /// The stable roots (F' < 1 there) among `solutions`.
    pub stable_solutions: Vec<f64>,
}

impl FixedPoint {
    /// The solution on the chosen branch: the largest stable one (`upper`) or the one reached
    /// from rest — the smallest stable root, where an amplitude growing from σ = 0 first
    /// meets F(σ) = σ (the damped iteration, which starts at F(0), may overshoot it to a
    /// higher root). Without a root found by the scan, the iteration's `sigma`.
    pub fn on_branch(&self, upper: bool) -> f64 {
        if upper {
            self.stable_solutions
                .iter()
                .copied()
                .fold(self.sigma, f64::max)
        } else {
            self.stable_solutions
                .iter()
                .copied()
                .reduce(f64::min)
                .unwrap_or(self.sigma)
        }
    }

    /// Whether more than one stable response exists.
    pub fn ambiguous(&self) -> bool {
        self.stable_solutions.len() > 1
    }
}

/// Solves σ = F(σ) for σ ≥ 0 by the damped iteration σ ← σ + λ (F(σ) − σ), λ = ½ (halved
/// while the residual grows), to relative tolerance `tol`, at most `max_iter` steps; then scans
/// F(σ) − σ on a logarithmic grid up to 100 `sigma_scale` and refines each sign change by
/// bisection.
pub fn solve(f: impl Fn(f64) -> f64, sigma_scale: f64, tol: f64, max_iter: usize) -> FixedPoint {
    let mut sigma = f(0.0).max(0.0);
    let mut lambda: f64 = 0.5;
    let mut last_res = f64::INFINITY;
    let mut converged = sigma == 0.0;
    let mut iterations = 0;
    while !converged && iterations < max_iter {
        iterations += 1;
        let r = f(sigma) - sigma;
        if !r.is_finite() {
            break;
        }
        if r.abs() > last_res {
            lambda = (lambda * 0.5).max(1.0 / 64.0);
        }
        last_res = r.abs();
        let next = (sigma + lambda * r).max(0.0);
        converged = (next - sigma).abs() <= tol * sigma.abs().max(f64::MIN_POSITIVE);
        sigma = next;
    }
    // Scan for all roots.
    let g = |s: f64| f(s) - s;
    let scale = if sigma_scale > 0.0 {
        sigma_scale
    } else {
        sigma.max(1e-12)
    };
    let n = 600;
    let pts: Vec<f64> = std::iter::once(0.0)
        .chain((0..=n).map(|k| scale * 10f64.powf(-6.0 + 8.0 * k as f64 / n as f64)))
        .collect();
    let mut solutions = Vec::new();
    let mut stable = Vec::new();
    let mut prev = (pts[0], g(pts[0]));
    for &s in &pts[1..] {
        let v = g(s);
        if prev.1 == 0.0 && prev.0 > 0.0 {
            solutions.push(prev.0);
        } else if prev.1 * v < 0.0 {
            let (mut a, mut b, mut ga) = (prev.0, s, prev.1);
            for _ in 0..200 {
                let m = 0.5 * (a + b);
                let gm = g(m);
                if gm * ga > 0.0 {
                    a = m;
                    ga = gm;
                } else {
                    b = m;
                }
                if (b - a) <= 1e-12 * b {
                    break;
                }
            }
            let root = 0.5 * (a + b);
            solutions.push(root);
            // G goes from + to − through a stable root (F' < 1).
            if prev.1 > 0.0 {
                stable.push(root);
            }
        }
        prev = (s, v);
    }
    FixedPoint {
        sigma,
        iterations,
        converged,
        solutions,
        stable_solutions: stable,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contraction_converges_and_finds_its_single_root() {
        let fp = solve(|s| 1.0 + 0.5 * s.sin(), 1.0, 1e-10, 500);
        assert!(fp.converged);
        assert!((fp.sigma - (1.0 + 0.5 * fp.sigma.sin())).abs() < 1e-9);
        assert_eq!(fp.solutions.len(), 1);
        assert!((fp.solutions[0] - fp.sigma).abs() < 1e-9);
        assert!(!fp.ambiguous());
    }

    #[test]
    fn an_s_shaped_law_reports_two_stable_responses() {
        // F rises steeply around σ = 1: roots near 0.2, 1 (unstable) and 3.
        let f = |s: f64| 0.2 + 2.8 / (1.0 + (-(s - 1.0) * 8.0).exp());
        let fp = solve(f, 1.0, 1e-10, 1000);
        assert!(fp.converged);
        assert_eq!(fp.solutions.len(), 3, "{:?}", fp.solutions);
        assert_eq!(fp.stable_solutions.len(), 2);
        assert!(fp.ambiguous());
        // From rest the iteration stays on the lower branch.
        assert!((fp.sigma - fp.solutions[0]).abs() < 1e-8);
    }

    #[test]
    fn from_rest_is_the_smallest_stable_root_even_where_the_iteration_overshoots() {
        // F(0) = 1.5 lies above the unstable root (≈ 1.4): the iteration, which starts at
        // F(0), climbs to the upper root ≈ 3.3, while an amplitude growing from rest stops at
        // the first root, σ = 0.3 + 1.2 e^(−20σ) + … ≈ 0.303.
        let f = |s: f64| 0.3 + 1.2 * (-20.0 * s).exp() + 3.0 / (1.0 + (-(s - 1.5) * 8.0).exp());
        let fp = solve(f, 1.0, 1e-12, 2000);
        assert_eq!(fp.stable_solutions.len(), 2, "{fp:?}");
        assert!(fp.sigma > 3.0, "the iteration overshoots: {fp:?}");
        let low = fp.on_branch(false);
        assert!(
            (low - f(low)).abs() < 1e-9 && low > 0.29 && low < 0.32,
            "{low}"
        );
        assert!((fp.on_branch(true) - fp.sigma).abs() < 1e-9);
    }

    #[test]
    fn an_oscillating_map_is_damped_into_convergence() {
        // F' = −1.8 at the root: undamped iteration diverges in oscillation.
        let f = |s: f64| (2.0 - 1.8 * (s - 1.0)).max(0.0);
        let fp = solve(f, 1.0, 1e-10, 1000);
        assert!(fp.converged, "{fp:?}");
        let root = (2.0 + 1.8) / 2.8;
        assert!((fp.sigma - root).abs() < 1e-8);
    }
}
