//! The double-indexed sum f_j(t) = Re Σ_l Σ_m H_jm(l) w_ml e^{iω_ml t}, ω_ml = lΔω + θ_m,
//! θ_m = (m + 1)Δω/P, by FFTs: with t_c = T/2 and x = (t − t_c)/(T/2) ∈ [−1, 1),
//! e^{iθ_m t} = e^{iθ_m t_c} Σ_r (iθ_m T/2)^r x^r / r!, |θ_m T/2| ≤ π, so that
//! f_j(t_p) = Σ_r x_p^r Re IDFT_l(Z_r[j, l]) with Z_r = H (w ⊙ e^{iθ t_c} (iθT/2)^r/r!).
//! Two processes share one complex FFT (their Hermitian-symmetrised spectra as real and
//! imaginary parts).

use super::Repair;
use num_complex::Complex64;
use rand::{RngExt, SeedableRng};
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// Taylor terms: π^24/24! ≈ 1.4e-12 is the first term left out.
pub const TERMS: usize = 24;

/// Random phases Φ_ml ∈ [0, 2π), bin-major (`[l·P + m]`), from ChaCha8 seeded with `seed`:
/// drawn serially, so the field does not depend on the number of threads.
pub fn phases(seed: u64, bins: usize, p: usize) -> Vec<f64> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..bins * p).map(|_| 2.0 * PI * rng.random::<f64>()).collect()
}

/// The source weights of bin l for Taylor term r: √2 e^{iΦ_ml} e^{iθ_m t_c} (iθ_m T/2)^r / r!.
fn weights(phases: &[f64], l: usize, p: usize, factors: &[Complex64], out: &mut [Complex64]) {
    let ph = &phases[l * p..(l + 1) * p];
    for ((o, f), phi) in out.iter_mut().zip(factors).zip(ph) {
        *o = Complex64::from_polar(1.0, *phi) * f;
    }
}

/// (iθ_m T/2)^r/r! · √2 e^{iθ_m t_c} for every m, with θ_m T/2 = π(m + 1)/P and θ_m t_c the
/// same angle.
fn factors(p: usize, r: usize) -> Vec<Complex64> {
    let mut fact = 1.0;
    for k in 1..=r {
        fact *= k as f64;
    }
    (0..p)
        .map(|m| {
            let kappa = PI * (m + 1) as f64 / p as f64;
            let ir = Complex64::new(0.0, kappa).powu(r as u32) / fact;
            ir * Complex64::from_polar(2f64.sqrt(), kappa)
        })
        .collect()
}

/// x_p = (t_p − T/2)/(T/2) for p = 0..steps.
fn abscissae(steps: usize) -> Vec<f64> {
    (0..steps).map(|p| 2.0 * p as f64 / steps as f64 - 1.0).collect()
}

/// Adds Σ over process pairs of x^r Re IDFT(Z_r) into `rows`, where `layer[l·P + j]` = Z_r[j, l].
fn add_layer(layer: &[Complex64], p: usize, steps: usize, bins: usize, xr: &[f64], rows: &mut [Vec<f64>]) {
    let fft = FftPlanner::<f64>::new().plan_fft_inverse(steps);
    let work = |pair: usize, chunk: &mut [Vec<f64>], buf: &mut Vec<Complex64>, scratch: &mut Vec<Complex64>| {
        buf.clear();
        buf.resize(steps, Complex64::new(0.0, 0.0));
        let (a, b) = (2 * pair, 2 * pair + 1);
        for l in 0..bins {
            let za = layer[l * p + a];
            let zb = if b < p { layer[l * p + b] } else { Complex64::new(0.0, 0.0) };
            if l == 0 {
                buf[0] = Complex64::new(za.re, zb.re);
            } else {
                // Herm(Z)[l] = Z/2, Herm(Z)[M − l] = conj(Z)/2; the pair as real + i imaginary.
                let i = Complex64::new(0.0, 1.0);
                buf[l] += 0.5 * (za + i * zb);
                buf[steps - l] += 0.5 * (za.conj() + i * zb.conj());
            }
        }
        scratch.resize(fft.get_inplace_scratch_len(), Complex64::new(0.0, 0.0));
        fft.process_with_scratch(buf, scratch);
        for (k, row) in chunk.iter_mut().enumerate() {
            for ((o, v), x) in row.iter_mut().zip(buf.iter()).zip(xr) {
                *o += x * if k == 0 { v.re } else { v.im };
            }
        }
    };
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        rows.par_chunks_mut(2).enumerate().for_each_init(
            || (Vec::new(), Vec::new()),
            |(buf, scratch), (pair, chunk)| work(pair, chunk, buf, scratch),
        );
    }
    #[cfg(not(feature = "parallel"))]
    {
        let (mut buf, mut scratch) = (Vec::new(), Vec::new());
        for (pair, chunk) in rows.chunks_mut(2).enumerate() {
            work(pair, chunk, &mut buf, &mut scratch);
        }
    }
}

/// The field from an O(P) factor applied bin by bin: `apply(l, weights, out)` sets
/// out = H(l) weights and returns the bin's repair. Streams over Taylor terms: memory
/// O(P × steps).
pub fn assemble(
    p: usize,
    steps: usize,
    bins: usize,
    apply: impl Fn(usize, &[Complex64], &mut [Complex64]) -> f64 + Sync,
    phases: &[f64],
    progress: &mut impl FnMut(usize, usize),
) -> (Vec<Vec<f64>>, Repair) {
    let mut rows = vec![vec![0.0; steps]; p];
    let mut layer = vec![Complex64::new(0.0, 0.0); bins * p];
    let x = abscissae(steps);
    let mut xr = vec![1.0; steps];
    let mut repair = Repair::default();
    for r in 0..TERMS {
        let f = factors(p, r);
        let fill = |l: usize, col: &mut [Complex64], w: &mut Vec<Complex64>| {
            w.resize(p, Complex64::new(0.0, 0.0));
            weights(phases, l, p, &f, w);
            apply(l, w, col)
        };
        #[cfg(feature = "parallel")]
        let reps: Vec<f64> = {
            use rayon::prelude::*;
            layer
                .par_chunks_mut(p)
                .enumerate()
                .map_init(Vec::new, |w, (l, col)| fill(l, col, w))
                .collect()
        };
        #[cfg(not(feature = "parallel"))]
        let reps: Vec<f64> = {
            let mut w = Vec::new();
            layer.chunks_mut(p).enumerate().map(|(l, col)| fill(l, col, &mut w)).collect()
        };
        if r == 0 {
            for (l, c) in reps.iter().enumerate() {
                repair.merge(l, *c);
            }
        }
        add_layer(&layer, p, steps, bins, &xr, &mut rows);
        for (a, b) in xr.iter_mut().zip(&x) {
            *a *= b;
        }
        progress(r + 1, TERMS);
    }
    (rows, repair)
}

/// The field from a dense factor per bin: `factor(l)` returns the lower-triangular H(l) (P × P,
/// column-major) and its repair. Each bin is factored once and all Taylor layers are filled
/// from it: memory O(TERMS × P × steps).
pub fn assemble_dense(
    p: usize,
    steps: usize,
    bins: usize,
    factor: impl Fn(usize) -> (nalgebra::DMatrix<f64>, f64) + Sync,
    phases: &[f64],
    progress: &mut impl FnMut(usize, usize),
) -> (Vec<Vec<f64>>, Repair) {
    let all_f: Vec<Vec<Complex64>> = (0..TERMS).map(|r| factors(p, r)).collect();
    let mut layers = vec![vec![Complex64::new(0.0, 0.0); bins * p]; TERMS];
    let mut repair = Repair::default();
    let chunk = 16;
    for c0 in (0..bins).step_by(chunk) {
        let c1 = (c0 + chunk).min(bins);
        let one = |l: usize| {
            let (h, rep) = factor(l);
            let mut cols = Vec::with_capacity(TERMS);
            let mut w = vec![Complex64::new(0.0, 0.0); p];
            for f in &all_f {
                weights(phases, l, p, f, &mut w);
                let mut out = vec![Complex64::new(0.0, 0.0); p];
                for m in 0..p {
                    let wm = w[m];
                    let col = h.column(m);
                    for j in m..p {
                        out[j] += wm * col[j];
                    }
                }
                cols.push(out);
            }
            (cols, rep)
        };
        #[cfg(feature = "parallel")]
        let res: Vec<_> = {
            use rayon::prelude::*;
            (c0..c1).into_par_iter().map(one).collect()
        };
        #[cfg(not(feature = "parallel"))]
        let res: Vec<_> = (c0..c1).map(one).collect();
        for (k, (cols, rep)) in res.into_iter().enumerate() {
            let l = c0 + k;
            repair.merge(l, rep);
            for (r, col) in cols.into_iter().enumerate() {
                layers[r][l * p..(l + 1) * p].copy_from_slice(&col);
            }
        }
        progress(c1, bins + TERMS);
    }
    let mut rows = vec![vec![0.0; steps]; p];
    let x = abscissae(steps);
    let mut xr = vec![1.0; steps];
    for (r, layer) in layers.iter().enumerate() {
        add_layer(layer, p, steps, bins, &xr, &mut rows);
        for (a, b) in xr.iter_mut().zip(&x) {
            *a *= b;
        }
        progress(bins + r + 1, bins + TERMS);
    }
    (rows, repair)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    #[test]
    fn taylor_fft_assembly_equals_the_direct_double_indexed_sum() {
        let (p, steps) = (5, 64);
        let bins = steps / 2;
        let t = 32.0;
        let h = |l: usize| {
            DMatrix::from_fn(p, p, |i, j| {
                if j <= i {
                    ((i * 7 + j * 3 + l) % 5) as f64 * 0.1 + if i == j { 0.5 } else { 0.0 }
                } else {
                    0.0
                }
            })
        };
        let ph = phases(11, bins, p);
        let (rows, _) = assemble_dense(p, steps, bins, |l| (h(l), 0.0), &ph, &mut |_, _| ());
        let dw = 2.0 * PI / t;
        for j in 0..p {
            for (k, got) in rows[j].iter().enumerate() {
                let tk = k as f64 * t / steps as f64;
                let mut want = 0.0;
                for l in 0..bins {
                    let hl = h(l);
                    for m in 0..p {
                        let w = l as f64 * dw + (m + 1) as f64 * dw / p as f64;
                        want += 2f64.sqrt() * hl[(j, m)] * (w * tk + ph[l * p + m]).cos();
                    }
                }
                assert!((got - want).abs() < 1e-9 * (1.0 + want.abs()), "j {j} k {k}: {got} vs {want}");
            }
        }
        // The streaming path with the same factor gives the same field.
        let apply = |l: usize, w: &[Complex64], out: &mut [Complex64]| {
            let hl = h(l);
            for j in 0..p {
                out[j] = (0..=j).map(|m| w[m] * hl[(j, m)]).sum();
            }
            0.0
        };
        let (rows2, _) = assemble(p, steps, bins, apply, &ph, &mut |_, _| ());
        for j in 0..p {
            for k in 0..steps {
                assert!((rows[j][k] - rows2[j][k]).abs() < 1e-12);
            }
        }
    }
}
