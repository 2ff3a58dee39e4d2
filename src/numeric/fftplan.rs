//! FFT plans shared by the whole process: rustfft's planning computes its twiddle tables (a
//! sine and cosine per sample) and chooses its algorithm anew on every `FftPlanner`, which for
//! the short records of a section model cost more than the transforms. A plan is a pure
//! function of its length and direction, so one plan per (length, direction) is kept and
//! handed out (`Arc<dyn Fft>` is `Send + Sync`); the transforms are bit-identical to a fresh
//! plan's.

use rustfft::{Fft, FftDirection, FftPlanner};
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

type Plans = Mutex<(FftPlanner<f64>, HashMap<(usize, bool), Arc<dyn Fft<f64>>>)>;

fn plans() -> &'static Plans {
    static PLANS: OnceLock<Plans> = OnceLock::new();
    PLANS.get_or_init(|| Mutex::new((FftPlanner::new(), HashMap::new())))
}

fn plan(len: usize, direction: FftDirection) -> Arc<dyn Fft<f64>> {
    let forward = direction == FftDirection::Forward;
    // A poisoned lock only means another thread panicked while planning; the map is intact.
    let mut guard = plans().lock().unwrap_or_else(|e| e.into_inner());
    let (planner, map) = &mut *guard;
    map.entry((len, forward))
        .or_insert_with(|| planner.plan_fft(len, direction))
        .clone()
}

/// The forward FFT of length `len` (unnormalised, e^(−2πi jk/n)).
pub fn forward(len: usize) -> Arc<dyn Fft<f64>> {
    plan(len, FftDirection::Forward)
}

/// The inverse FFT of length `len` (unnormalised, e^(+2πi jk/n)).
pub fn inverse(len: usize) -> Arc<dyn Fft<f64>> {
    plan(len, FftDirection::Inverse)
}

#[cfg(test)]
mod tests {
    use num_complex::Complex64;

    #[test]
    fn shared_plans_transform_as_fresh_ones() {
        for n in [8usize, 17623, 35280] {
            let x: Vec<Complex64> = (0..n)
                .map(|k| Complex64::new((k as f64 * 0.37).sin(), (k as f64 * 0.11).cos()))
                .collect();
            let mut a = x.clone();
            super::forward(n).process(&mut a);
            let mut b = x.clone();
            rustfft::FftPlanner::<f64>::new()
                .plan_fft_forward(n)
                .process(&mut b);
            assert!(a.iter().zip(&b).all(|(p, q)| p == q));
            // The same plan the second time.
            assert!(std::sync::Arc::ptr_eq(
                &super::inverse(n),
                &super::inverse(n)
            ));
        }
    }
}
