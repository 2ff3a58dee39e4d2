//! Exact discretisation of the linear modal system ż = A z + B u (issue 6, item 2): with the
//! input linear between samples (first-order hold), z_{k+1} = Φ z_k + Γ0 u_k + Γ1 (u_{k+1} − u_k),
//! where Φ, Γ0, Γ1 are blocks of exp([[A Δt, B Δt, 0], [0, 0, I], [0, 0, 0]]). Exact for
//! piecewise-linear loads and unconditionally stable (Φ has the system's own eigenvalues
//! e^{λΔt}).

use nalgebra::{DMatrix, DVector};

/// The first-order hold's compensation at a frequency f with f·Δt = `f_dt` (|f_dt| ≤ ½, up
/// to the Nyquist frequency): 1/sinc²(f Δt), sinc x = sin(πx)/(πx). The hold joins the
/// samples by straight lines, which passes a sampled band-limited input's component at f
/// with the gain sinc²(f Δt) (the triangle kernel's transform): a structure driven at
/// resonance f_n by loads sampled at Δt answers low by (2/3)(π f_n Δt)² in variance
/// (0.6 % at 0.3 Hz and 0.1 s), against the continuous loads the frequency domain integrates.
/// Samples whose spectrum is scaled by this factor make the held input carry the sampled
/// input's own spectrum below the Nyquist frequency (its images above it, where the modes
/// do not answer, are what is left).
pub fn hold_compensation(f_dt: f64) -> f64 {
    let x = std::f64::consts::PI * f_dt.abs().min(0.5);
    if x < 1e-8 {
        1.0
    } else {
        let sinc = x.sin() / x;
        1.0 / (sinc * sinc)
    }
}

/// The discretised system.
#[derive(Clone, Debug)]
pub struct Discrete {
    pub dt_s: f64,
    pub phi: DMatrix<f64>,
    pub gamma0: DMatrix<f64>,
    pub gamma1: DMatrix<f64>,
}

impl Discrete {
    /// Discretises (A, B) at the step `dt_s` (s).
    pub fn new(a: &DMatrix<f64>, b: &DMatrix<f64>, dt_s: f64) -> Self {
        let (n, p) = (a.nrows(), b.ncols());
        let mut big = DMatrix::zeros(n + 2 * p, n + 2 * p);
        big.view_mut((0, 0), (n, n)).copy_from(&(a * dt_s));
        big.view_mut((0, n), (n, p)).copy_from(&(b * dt_s));
        for i in 0..p {
            big[(n + i, n + p + i)] = 1.0;
        }
        let e = big.exp();
        Discrete {
            dt_s,
            phi: e.view((0, 0), (n, n)).into_owned(),
            gamma0: e.view((0, n), (n, p)).into_owned(),
            gamma1: e.view((0, n + p), (n, p)).into_owned(),
        }
    }

    /// One step from z with the inputs u0 at the start and u1 at the end of the step.
    pub fn step(&self, z: &DVector<f64>, u0: &DVector<f64>, u1: &DVector<f64>) -> DVector<f64> {
        &self.phi * z + &self.gamma0 * u0 + &self.gamma1 * (u1 - u0)
    }
}

impl Discrete {
    /// Advances K independent input series of the same system together (the seeds of one wind
    /// speed): Z (n × K) ← Φ Z + Γ0 U_k + Γ1 (U_{k+1} − U_k), one matrix product per step.
    /// `inputs[s]` is series s as p × steps; returns the RMS of the first `rms_states` states of
    /// each series over the steps from `skip` on (nothing else is stored).
    pub fn run_batch_rms(
        &self,
        inputs: &[DMatrix<f64>],
        rms_states: usize,
        skip: usize,
    ) -> Vec<Vec<f64>> {
        let k = inputs.len();
        if k == 0 {
            return vec![];
        }
        let n = self.phi.nrows();
        let p = self.gamma0.ncols();
        let steps = inputs[0].ncols();
        let g = DMatrix::from_fn(n, 2 * p, |i, j| {
            if j < p {
                self.gamma0[(i, j)] - self.gamma1[(i, j)]
            } else {
                self.gamma1[(i, j - p)]
            }
        });
        let mut z = DMatrix::zeros(n, k);
        let mut znew = DMatrix::zeros(n, k);
        let mut u = DMatrix::zeros(2 * p, k);
        let mut sum2 = DMatrix::<f64>::zeros(rms_states, k);
        for t in 1..steps {
            for (s, inp) in inputs.iter().enumerate() {
                for j in 0..p {
                    u[(j, s)] = inp[(j, t - 1)];
                    u[(p + j, s)] = inp[(j, t)];
                }
            }
            znew.gemm(1.0, &self.phi, &z, 0.0);
            znew.gemm(1.0, &g, &u, 1.0);
            std::mem::swap(&mut z, &mut znew);
            if t >= skip {
                for s in 0..k {
                    for i in 0..rms_states {
                        sum2[(i, s)] += z[(i, s)] * z[(i, s)];
                    }
                }
            }
        }
        let count = steps.saturating_sub(skip.max(1)).max(1) as f64;
        (0..k)
            .map(|s| {
                (0..rms_states)
                    .map(|i| (sum2[(i, s)] / count).sqrt())
                    .collect()
            })
            .collect()
    }
}

/// The single-degree-of-freedom system q̈ + 2ζω q̇ + ω² q = u as (A, B), state [q, q̇].
pub fn sdof(omega: f64, zeta: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -omega * omega, -2.0 * zeta * omega]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    (a, b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn free_decay_is_exact() {
        let (w, z) = (2.0 * PI * 0.8, 0.02);
        let (a, b) = sdof(w, z);
        let dt = 0.05 / 0.8;
        let d = Discrete::new(&a, &b, dt);
        let wd = w * (1.0 - z * z).sqrt();
        let mut s = DVector::from_vec(vec![1.0, 0.0]);
        let u = DVector::zeros(1);
        for k in 1..=2000 {
            s = d.step(&s, &u, &u);
            let t = k as f64 * dt;
            let want = (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin());
            assert!((s[0] - want).abs() < 1e-10, "t = {t}: {} vs {want}", s[0]);
        }
    }

    #[test]
    fn a_ramp_load_is_integrated_exactly_and_a_harmonic_one_to_second_order() {
        let (w, z) = (3.0, 0.05);
        let (a, b) = sdof(w, z);
        let dt = 0.1;
        let d = Discrete::new(&a, &b, dt);
        let wd = w * (1.0 - z * z).sqrt();
        let mut s = DVector::zeros(2);
        for k in 0..500 {
            let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
            s = d.step(
                &s,
                &DVector::from_element(1, t0),
                &DVector::from_element(1, t1),
            );
            let want = (t1 - 2.0 * z / w
                + (-z * w * t1).exp()
                    * (2.0 * z / w * (wd * t1).cos() + (2.0 * z * z - 1.0) / wd * (wd * t1).sin()))
                / (w * w);
            assert!((s[0] - want).abs() < 1e-10 * (1.0 + want.abs()), "t = {t1}");
        }
        // Harmonic load at Ω near resonance: steady amplitude 1/√((ω² − Ω²)² + (2ζωΩ)²).
        let om = 0.9 * w;
        let dt = 2.0 * PI / om / 100.0;
        let d = Discrete::new(&a, &b, dt);
        let mut s = DVector::zeros(2);
        let mut peak: f64 = 0.0;
        let n = (400.0 / (z * w) / dt) as usize; // transients decayed by e^-400·...
        for k in 0..n + 200 {
            let u0 = DVector::from_element(1, (om * k as f64 * dt).cos());
            let u1 = DVector::from_element(1, (om * (k + 1) as f64 * dt).cos());
            s = d.step(&s, &u0, &u1);
            if k >= n {
                peak = peak.max(s[0].abs());
            }
        }
        let want = 1.0 / ((w * w - om * om).powi(2) + (2.0 * z * w * om).powi(2)).sqrt();
        assert!((peak / want - 1.0).abs() < 1e-3, "{peak} vs {want}");
    }

    #[test]
    fn batched_series_equal_single_runs() {
        let (a, b) = sdof(2.0, 0.03);
        let d = Discrete::new(&a, &b, 0.1);
        let inputs: Vec<DMatrix<f64>> = (0..3)
            .map(|s| DMatrix::from_fn(1, 400, |_, t| ((t * (s + 3)) as f64 * 0.37).sin()))
            .collect();
        let rms = d.run_batch_rms(&inputs, 2, 100);
        for (s, inp) in inputs.iter().enumerate() {
            let mut z = DVector::zeros(2);
            let mut acc = [0.0; 2];
            for t in 1..400 {
                z = d.step(
                    &z,
                    &DVector::from_element(1, inp[(0, t - 1)]),
                    &DVector::from_element(1, inp[(0, t)]),
                );
                if t >= 100 {
                    acc[0] += z[0] * z[0];
                    acc[1] += z[1] * z[1];
                }
            }
            for i in 0..2 {
                assert!((rms[s][i] - (acc[i] / 300.0).sqrt()).abs() < 1e-12);
            }
        }
    }

    /// A harmonic load sampled at Δt = T/13 near resonance: held between samples it drives
    /// the system at the gain sinc²(fΔt) (2.2 % low here); the samples scaled by
    /// [`hold_compensation`] give the continuous load's steady amplitude to 1e-3.
    #[test]
    fn hold_compensation_restores_a_sampled_harmonic() {
        let (w, z) = (2.0 * PI * 0.3, 0.02);
        let (a, b) = sdof(w, z);
        let om = 0.97 * w;
        let dt = 2.0 * PI / om / 13.0;
        let d = Discrete::new(&a, &b, dt);
        let want = 1.0 / ((w * w - om * om).powi(2) + (2.0 * z * w * om).powi(2)).sqrt();
        let fdt = om / (2.0 * PI) * dt;
        // The steady amplitude from the mean square over whole periods (13 samples a period:
        // the mean of cos² over them is exactly ½; a sampled peak would read up to 3 % low).
        let amplitude = |gain: f64| {
            let mut s = DVector::zeros(2);
            let mut sum2 = 0.0;
            let n = 13 * ((60.0 / (z * w) / dt) as usize / 13);
            let kept = 13 * 40;
            for k in 0..n + kept {
                let u0 = DVector::from_element(1, gain * (om * k as f64 * dt).cos());
                let u1 = DVector::from_element(1, gain * (om * (k + 1) as f64 * dt).cos());
                s = d.step(&s, &u0, &u1);
                if k >= n {
                    sum2 += s[0] * s[0];
                }
            }
            (2.0 * sum2 / kept as f64).sqrt()
        };
        let raw = amplitude(1.0) / want;
        let sinc = (PI * fdt).sin() / (PI * fdt);
        assert!((raw / (sinc * sinc) - 1.0).abs() < 1e-3, "held raw: {raw}");
        assert!(raw < 0.985);
        let fixed = amplitude(hold_compensation(fdt)) / want;
        assert!((fixed - 1.0).abs() < 1e-3, "compensated: {fixed}");
    }

    #[test]
    fn steps_far_beyond_the_explicit_limit_stay_stable() {
        let (a, b) = sdof(100.0, 0.01);
        let d = Discrete::new(&a, &b, 0.5); // ωΔt = 50
        let mut s = DVector::from_vec(vec![1.0, 0.0]);
        let u = DVector::zeros(1);
        for _ in 0..1000 {
            s = d.step(&s, &u, &u);
            assert!(s[0].abs() <= 1.0 + 1e-9);
        }
    }
}
