//! The frequency grid: a uniform background grid plus refined bands around each in-wind
//! natural frequency (thesis Table 3: 0.001 Hz at the resonances), with trapezoidal weights.

/// Frequencies (Hz, ascending) and their trapezoidal integration weights (Hz).
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    pub n_hz: Vec<f64>,
    pub weight_hz: Vec<f64>,
}

/// Builds the grid on [f_min, f_max]: background spacing `step_hz`; around each resonance
/// (frequency n_i in Hz, total damping ratio ζ_i) a band of ±min(max(10 ζ_i n_i, 3·step), 0.3 n_i)
/// refined to min(`resonance_step_hz`, ζ_i n_i/4), so that every half-power band holds at
/// least eight points. `refine` divides every spacing (2 halves them, for convergence checks).
pub fn build(
    f_min: f64,
    f_max: f64,
    step_hz: f64,
    resonance_step_hz: f64,
    resonances: &[(f64, f64)],
    refine: f64,
) -> Grid {
    let step = step_hz / refine;
    let mut pts: Vec<f64> = Vec::new();
    let nb = ((f_max - f_min) / step).ceil() as usize;
    for k in 0..=nb {
        pts.push((f_min + k as f64 * step).min(f_max));
    }
    for &(n, z) in resonances {
        if !(n > f_min && n < f_max) {
            continue;
        }
        let z = z.abs().max(2e-4);
        let half = (10.0 * z * n).max(3.0 * step_hz).min(0.3 * n);
        let h = resonance_step_hz.min(z * n / 4.0) / refine;
        let (a, b) = ((n - half).max(f_min), (n + half).min(f_max));
        let k = ((b - a) / h).ceil() as usize;
        for i in 0..=k {
            pts.push(a + (b - a) * i as f64 / k as f64);
        }
    }
    pts.sort_by(|a, b| a.total_cmp(b));
    pts.dedup_by(|a, b| (*a - *b).abs() < 1e-12 * (1.0 + b.abs()));
    let n = pts.len();
    let mut w = vec![0.0; n];
    for i in 0..n {
        let lo = if i > 0 { pts[i] - pts[i - 1] } else { 0.0 };
        let hi = if i + 1 < n { pts[i + 1] - pts[i] } else { 0.0 };
        w[i] = 0.5 * (lo + hi);
    }
    Grid {
        n_hz: pts,
        weight_hz: w,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_integrate_exactly_linear_functions() {
        let g = build(0.01, 1.0, 0.01, 0.001, &[(0.3, 0.005), (0.31, 0.01)], 1.0);
        let s: f64 = g.n_hz.iter().zip(&g.weight_hz).map(|(n, w)| n * w).sum();
        assert!((s - (1.0 - 0.0001) / 2.0).abs() < 1e-12);
        assert!(g.n_hz.windows(2).all(|w| w[1] > w[0]));
    }
}
