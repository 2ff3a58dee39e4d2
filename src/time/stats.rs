//! Statistics of sampled records: moments, Welch spectra and cross-spectra (Hann window, 50 %
//! overlap), co-coherence, octave-band averages — the checks of a synthesised field.

use num_complex::Complex64;
use std::f64::consts::PI;

/// Mean, variance (1/n), skewness and excess-free kurtosis (3 for a Gaussian).
pub fn moments(x: &[f64]) -> [f64; 4] {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let (mut m2, mut m3, mut m4) = (0.0, 0.0, 0.0);
    for v in x {
        let d = v - m;
        m2 += d * d;
        m3 += d * d * d;
        m4 += d * d * d * d;
    }
    let (m2, m3, m4) = (m2 / n, m3 / n, m4 / n);
    [m, m2, m3 / m2.powf(1.5), m4 / (m2 * m2)]
}

/// Welch estimate of the one-sided cross-spectrum S_xy(n) (unit²/Hz) of two records sampled
/// at `dt_s`, with segments of `seg` samples (Hann window, 50 % overlap). Returns the
/// frequencies (Hz, bins 1..seg/2) and the complex cross-spectrum; S_xx is real.
pub fn welch_cross(x: &[f64], y: &[f64], dt_s: f64, seg: usize) -> (Vec<f64>, Vec<Complex64>) {
    let fft = crate::numeric::fftplan::forward(seg);
    let win: Vec<f64> = (0..seg)
        .map(|k| 0.5 - 0.5 * (2.0 * PI * k as f64 / seg as f64).cos())
        .collect();
    let u: f64 = win.iter().map(|w| w * w).sum();
    let half = seg / 2;
    let mut acc = vec![Complex64::new(0.0, 0.0); half];
    let mut count = 0;
    let mut start = 0;
    let (mut bx, mut by) = (
        vec![Complex64::new(0.0, 0.0); seg],
        vec![Complex64::new(0.0, 0.0); seg],
    );
    while start + seg <= x.len().min(y.len()) {
        let mx = x[start..start + seg].iter().sum::<f64>() / seg as f64;
        let my = y[start..start + seg].iter().sum::<f64>() / seg as f64;
        for k in 0..seg {
            bx[k] = Complex64::new((x[start + k] - mx) * win[k], 0.0);
            by[k] = Complex64::new((y[start + k] - my) * win[k], 0.0);
        }
        fft.process(&mut bx);
        fft.process(&mut by);
        for k in 1..half {
            acc[k] += bx[k].conj() * by[k];
        }
        count += 1;
        start += seg / 2;
    }
    let scale = 2.0 * dt_s / (u * count.max(1) as f64);
    let f: Vec<f64> = (1..half).map(|k| k as f64 / (seg as f64 * dt_s)).collect();
    let s: Vec<Complex64> = acc[1..].iter().map(|v| v * scale).collect();
    (f, s)
}

/// Averages `values` over the octave bands [f0·2^k, f0·2^(k+1)) that hold at least `min` points;
/// returns (band centre Hz, mean).
pub fn octave_bands(f: &[f64], values: &[f64], f0: f64, min: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut lo = f0;
    let top = f.iter().cloned().fold(0.0, f64::max);
    while lo < top {
        let hi = 2.0 * lo;
        let sel: Vec<f64> = f
            .iter()
            .zip(values)
            .filter(|(x, _)| **x >= lo && **x < hi)
            .map(|(_, v)| *v)
            .collect();
        if sel.len() >= min {
            out.push(((lo * hi).sqrt(), sel.iter().sum::<f64>() / sel.len() as f64));
        }
        lo = hi;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn welch_of_a_sine_has_its_power_and_moments_of_a_constant_shift() {
        let dt = 0.1;
        let n = 8192;
        let f0 = 32.0 / (256.0 * dt); // on a bin of 256-sample segments
        let x: Vec<f64> = (0..n)
            .map(|k| 2.0 * (2.0 * PI * f0 * k as f64 * dt).sin())
            .collect();
        let (f, s) = welch_cross(&x, &x, dt, 256);
        let df = f[1] - f[0];
        let power: f64 = s.iter().map(|v| v.re).sum::<f64>() * df;
        assert!((power / 2.0 - 1.0).abs() < 0.01, "{power}"); // variance of 2 sin = 2
        let m = moments(&x);
        assert!(m[0].abs() < 1e-3 && (m[1] - 2.0).abs() < 1e-3 && (m[3] - 1.5).abs() < 1e-3);
    }
}
