//! The double-indexed sum f_j(t) = Re Σ_l Σ_m H_jm(l) w_ml e^{iω_ml t}, ω_ml = lΔω + θ_m,
//! θ_m = (m + 1)Δω/P, by FFTs: with t_c = T/2, x = (t − t_c)/(T/2) ∈ [−1, 1) and κ_m = θ_m T/2
//! ≤ π, the Chebyshev (Jacobi-Anger) expansion e^{iκx} = Σ_r ε_r i^r J_r(κ) T_r(x) (ε_0 = 1,
//! ε_r = 2) gives f_j(t_p) = Σ_r T_r(x_p) Re IDFT_l(Z_r[j, l]) with
//! Z_r = H (w ⊙ e^{iκ} ε_r i^r J_r(κ)).
//! Two processes share one complex FFT (their Hermitian-symmetrised spectra as real and
//! imaginary parts).

use super::Repair;
use num_complex::Complex64;
use rand::{RngExt, SeedableRng};
use std::f64::consts::PI;

/// Chebyshev terms: 2 J_16(π) ≈ 1.3e-10 (relative to the unit phasor) is the first term left
/// out, far below any sampling error.
pub const TERMS: usize = 16;

/// Random unit phasors e^{iΦ_ml}, Φ uniform on [0, 2π), source-major (`[m·bins + l]`), from ChaCha8
/// seeded with `seed`: a point uniform in the unit disk (by rejection from the square),
/// normalised, has a uniform angle. Drawn serially, so the field does not depend on the number
/// of threads.
pub fn phasors(seed: u64, bins: usize, p: usize) -> Vec<Complex64> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..bins * p)
        .map(|_| loop {
            let a = 2.0 * rng.random::<f64>() - 1.0;
            let b = 2.0 * rng.random::<f64>() - 1.0;
            let r2 = a * a + b * b;
            if r2 > 1e-12 && r2 <= 1.0 {
                let r = r2.sqrt();
                break Complex64::new(a / r, b / r);
            }
        })
        .collect()
}

fn weights(
    phasors: &[Complex64],
    l: usize,
    bins: usize,
    factors: &[Complex64],
    out: &mut [Complex64],
) {
    for (m, (o, f)) in out.iter_mut().zip(factors).enumerate() {
        *o = phasors[m * bins + l] * f;
    }
}

/// ε_r i^r J_r(κ_m) · √2 e^{iκ_m} for every source m, κ_m = π(m + 1)/P (θ_m t_c is the same
/// angle).
pub(super) fn factors(p: usize, r: usize) -> Vec<Complex64> {
    let eps = if r == 0 { 1.0 } else { 2.0 };
    let ir = Complex64::new(0.0, 1.0).powu(r as u32);
    (0..p)
        .map(|m| {
            let kappa = PI * (m + 1) as f64 / p as f64;
            ir * (eps * libm::jn(r as i32, kappa)) * Complex64::from_polar(2f64.sqrt(), kappa)
        })
        .collect()
}

/// T_r(x) for r = 0..TERMS at the abscissae, by the three-term recurrence: `[r][p]`.
pub(super) fn chebyshev(x: &[f64]) -> Vec<Vec<f64>> {
    let mut t = vec![vec![1.0; x.len()], x.to_vec()];
    for r in 2..TERMS {
        let next: Vec<f64> = (0..x.len())
            .map(|p| 2.0 * x[p] * t[r - 1][p] - t[r - 2][p])
            .collect();
        t.push(next);
    }
    t.truncate(TERMS);
    t
}

pub(super) fn abscissae(steps: usize) -> Vec<f64> {
    (0..steps)
        .map(|p| 2.0 * p as f64 / steps as f64 - 1.0)
        .collect()
}

/// One complex IDFT of length `buf.len()` giving Re IDFT(za) + i Re IDFT(zb) (the two
/// spectra, `bins` long, Hermitian-symmetrised into the real and imaginary parts).
pub(super) fn pair_idft(
    za: &[Complex64],
    zb: &[Complex64],
    fft: &dyn rustfft::Fft<f64>,
    buf: &mut [Complex64],
    scratch: &mut Vec<Complex64>,
) {
    let steps = buf.len();
    // Every entry is written: 0, 1..L and M − L + 1..M − 1, and the middle ones are zero.
    for v in &mut buf[za.len()..=steps - za.len()] {
        *v = Complex64::new(0.0, 0.0);
    }
    buf[0] = Complex64::new(za[0].re, zb[0].re);
    for l in 1..za.len() {
        let (a, b) = (za[l], zb[l]);
        // Herm(Z)[l] = Z/2, Herm(Z)[M − l] = conj(Z)/2; a + i b.
        buf[l] = 0.5 * Complex64::new(a.re - b.im, a.im + b.re);
        buf[steps - l] = 0.5 * Complex64::new(a.re + b.im, b.re - a.im);
    }
    scratch.resize(fft.get_inplace_scratch_len(), Complex64::new(0.0, 0.0));
    fft.process_with_scratch(buf, scratch);
}

/// Adds Σ over process pairs of T_r(x) Re IDFT(Z_r) into `rows`, where `layer[j·bins + l]` = Z_r[j, l]
/// (process-major).
fn add_layer(
    layer: &[Complex64],
    p: usize,
    steps: usize,
    bins: usize,
    xr: &[f64],
    rows: &mut [Vec<f64>],
) {
    let fft = crate::numeric::fftplan::inverse(steps);
    let work = |pair: usize,
                chunk: &mut [Vec<f64>],
                buf: &mut Vec<Complex64>,
                scratch: &mut Vec<Complex64>| {
        buf.clear();
        buf.resize(steps, Complex64::new(0.0, 0.0));
        let (a, b) = (2 * pair, 2 * pair + 1);
        for l in 0..bins {
            let za = layer[a * bins + l];
            let zb = if b < p {
                layer[b * bins + l]
            } else {
                Complex64::new(0.0, 0.0)
            };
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
        let mut it = chunk.iter_mut();
        if let Some(row) = it.next() {
            for ((o, v), x) in row.iter_mut().zip(buf.iter()).zip(xr) {
                *o += x * v.re;
            }
        }
        if let Some(row) = it.next() {
            for ((o, v), x) in row.iter_mut().zip(buf.iter()).zip(xr) {
                *o += x * v.im;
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

/// The field from a dense factor per bin: `factor(l)` returns the lower-triangular H(l) (P × P,
/// column-major) and its repair. Each bin is factored once and all Taylor layers are filled
/// from it: memory O(TERMS × P × steps).
pub fn assemble_dense(
    p: usize,
    steps: usize,
    bins: usize,
    factor: impl Fn(usize) -> (nalgebra::DMatrix<f64>, f64) + Sync,
    phases: &[Complex64],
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
                weights(phases, l, bins, f, &mut w);
                let mut out = vec![Complex64::new(0.0, 0.0); p];
                for (m, &wm) in w.iter().enumerate() {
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
                for (j, v) in col.into_iter().enumerate() {
                    layers[r][j * bins + l] = v;
                }
            }
        }
        progress(c1, bins + TERMS);
    }
    let mut rows = vec![vec![0.0; steps]; p];
    let cheb = chebyshev(&abscissae(steps));
    for (r, layer) in layers.iter().enumerate() {
        add_layer(layer, p, steps, bins, &cheb[r], &mut rows);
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
        let ph = phasors(11, bins, p);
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
                        want += 2f64.sqrt() * hl[(j, m)] * (w * tk + ph[m * bins + l].arg()).cos();
                    }
                }
                assert!(
                    (got - want).abs() < 1e-9 * (1.0 + want.abs()),
                    "j {j} k {k}: {got} vs {want}"
                );
            }
        }
    }
}
