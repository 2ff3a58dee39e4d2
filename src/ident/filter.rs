//! Ideal band-pass by FFT (thesis §4.2.1: 1-100 Hz): bins outside [lo, hi] are zeroed. The
//! record is zero-padded to twice its length first, so its end does not wrap onto its start.

use num_complex::Complex64;
use rustfft::FftPlanner;

/// Band-passes each column of `x` (sampling interval `dt_s`) to [`lo_hz`, `hi_hz`].
pub fn band_pass(x: &[[f64; 2]], dt_s: f64, lo_hz: f64, hi_hz: f64) -> Vec<[f64; 2]> {
    let len = x.len();
    if len == 0 {
        return vec![];
    }
    let n = 2 * len;
    let mut planner = FftPlanner::<f64>::new();
    let fwd = planner.plan_fft_forward(n);
    let inv = planner.plan_fft_inverse(n);
    let mut out = vec![[0.0; 2]; len];
    for ch in 0..2 {
        let mut buf: Vec<Complex64> = x
            .iter()
            .map(|v| Complex64::new(v[ch], 0.0))
            .chain(std::iter::repeat_n(Complex64::new(0.0, 0.0), len))
            .collect();
        fwd.process(&mut buf);
        for (k, b) in buf.iter_mut().enumerate() {
            let kk = k.min(n - k) as f64;
            let f = kk / (n as f64 * dt_s);
            if f < lo_hz || f > hi_hz {
                *b = Complex64::new(0.0, 0.0);
            }
        }
        inv.process(&mut buf);
        for (o, b) in out.iter_mut().zip(&buf) {
            o[ch] = b.re / n as f64;
        }
    }
    out
}
