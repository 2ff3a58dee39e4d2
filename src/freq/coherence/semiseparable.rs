//! Products with the exponential coherence kernel along a line, with the load-lumping
//! correction of app. A, in O(N) per column: the matrix exp(−a|s_a − s_b|) is semiseparable
//! (SPEC-NOTES §9; thesis Eq. 43-44).

/// The layout of one [`lumped_exp_apply`] product: `cols` values per node, node k's values at
/// `k·ld_in ..` in the input and `k·ld_out ..` in the output.
#[derive(Clone, Copy, Debug)]
pub struct Strided {
    pub cols: usize,
    pub ld_in: usize,
    pub ld_out: usize,
}

/// `out ← beta·out + scale·C v` for the load-lumping-corrected exponential kernel along a line
/// (app. A): C_ab = e^(−a|s_a − s_b|) J_AB (Eq. A5) off the diagonal, C_aa = J_aa (Eq. A4), for
/// positions `s` (ascending, m), interference lengths `l` (m) whose centred intervals do not
/// overlap, decay `a` (1/m). `beta` is 0 (overwrite) or 1 (accumulate); `scratch` has length
/// ≥ 3N + cols.
///
/// O(N) per column: with D = diag(sinh(al/2)/(al/2)) the off-diagonal part is D E D, computed
/// by forward and backward recursions on the scaled partial sums
/// L̃_k = d_k Σ_{j<k} e^(−a(s_k−s_j)) d_j v_j, whose coefficients α_k = e^(−aΔ_k) d_k d_{k−1} ≤ 1
/// and 1/d_k² ≤ 1 are formed from logarithms, so nothing overflows or cancels.
#[allow(clippy::too_many_arguments)]
pub fn lumped_exp_apply(
    s: &[f64],
    l: &[f64],
    a: f64,
    v: &[f64],
    out: &mut [f64],
    layout: Strided,
    (scale, beta): (f64, f64),
    scratch: &mut [f64],
) {
    let n = s.len();
    let Strided {
        cols,
        ld_in,
        ld_out,
    } = layout;
    if n == 0 {
        return;
    }
    assert!(v.len() >= (n - 1) * ld_in + cols && out.len() >= (n - 1) * ld_out + cols);
    let (alpha, rest) = scratch.split_at_mut(n);
    let (beta_k, rest) = rest.split_at_mut(n);
    let (jd, rest) = rest.split_at_mut(n);
    let lt = &mut rest[..cols];
    coefficients(s, l, a, scale, alpha, beta_k, jd);
    // The recursions run along k with the columns side by side (independent chains,
    // vectorised over the columns); the running sums carry the factor `scale`.
    lt.fill(0.0);
    for k in 0..n {
        let row = &v[k * ld_in..k * ld_in + cols];
        if k > 0 {
            let prev = &v[(k - 1) * ld_in..(k - 1) * ld_in + cols];
            let (al, bt) = (alpha[k], beta_k[k - 1]);
            for c in 0..cols {
                lt[c] = al * (bt * lt[c] + scale * prev[c]);
            }
        }
        let o = &mut out[k * ld_out..k * ld_out + cols];
        let j = jd[k];
        if beta == 0.0 {
            for c in 0..cols {
                o[c] = lt[c] + j * row[c];
            }
        } else {
            for c in 0..cols {
                o[c] += lt[c] + j * row[c];
            }
        }
    }
    lt.fill(0.0);
    for k in (0..n - 1).rev() {
        let next = &v[(k + 1) * ld_in..(k + 1) * ld_in + cols];
        let (al, bt) = (alpha[k + 1], beta_k[k + 1]);
        for c in 0..cols {
            lt[c] = al * (bt * lt[c] + scale * next[c]);
        }
        let o = &mut out[k * ld_out..k * ld_out + cols];
        for c in 0..cols {
            o[c] += lt[c];
        }
    }
}

/// ln(sinh x / x), without overflow or cancellation (the lumping factor d of app. A as a
/// logarithm).
fn ln_d(x: f64) -> f64 {
    let x = x.abs();
    if x > 20.0 {
        x - (2.0 * x).ln()
    } else if x < 1e-4 {
        x * x / 6.0
    } else {
        (x.sinh() / x).ln()
    }
}

/// The recursion coefficients of the lumped exponential kernel (see [`lumped_exp_apply`]):
/// α_k, 1/d_k² and scale·J_kk.
fn coefficients(
    s: &[f64],
    l: &[f64],
    a: f64,
    scale: f64,
    alpha: &mut [f64],
    beta_k: &mut [f64],
    jd: &mut [f64],
) {
    let n = s.len();
    // Coefficients, reusing the previous node's where its geometry is the same (a uniform mesh
    // needs only a handful of transcendental evaluations).
    let mut prev: Option<(f64, f64, f64, f64)> = None; // (l_{k-1}, l_k, Δ, α)
    let mut ld_prev = 0.0;
    let mut last_l = f64::NAN;
    let (mut last_ld, mut last_beta, mut last_j) = (0.0, 0.0, 0.0);
    for k in 0..n {
        if l[k] != last_l {
            last_l = l[k];
            last_ld = ln_d(0.5 * a * l[k]);
            last_beta = (-2.0 * last_ld).exp();
            last_j = crate::structure::lumping::j_self(a, l[k]);
        }
        beta_k[k] = last_beta;
        jd[k] = last_j * scale;
        alpha[k] = if k == 0 {
            0.0
        } else {
            let d = s[k] - s[k - 1];
            match prev {
                Some((lp, lk, dp, al))
                    if lp == l[k - 1] && lk == l[k] && (dp - d).abs() <= 1e-13 * d.abs() =>
                {
                    al
                }
                _ => {
                    let al = (-a * d + last_ld + ld_prev).exp();
                    prev = Some((l[k - 1], l[k], d, al));
                    al
                }
            }
        };
        ld_prev = last_ld;
    }
}

/// The fixed geometry of one line for [`lumped_uw_apply_line`] (app. A: the interference
/// lengths of Eq. A4-A5): positions, interference lengths and the nodes grouped into classes
/// that share (l_(k−1), l_k, l_(k+1), Δ_k, Δ_(k+1)), so that the recursion coefficients are
/// evaluated once per class and frequency (a uniform mesh has five classes) instead of once
/// per node.
#[derive(Clone, Debug)]
pub struct LineGeometry {
    s: Vec<f64>,
    l: Vec<f64>,
    class_of: Vec<u32>,
    /// l_(k−1), l_k, l_(k+1), Δ_k, Δ_(k+1) (m); NaN where the neighbour is absent.
    classes: Vec<[f64; 5]>,
}

impl LineGeometry {
    /// From positions `s` (ascending, m) and interference lengths `l` (m).
    pub fn new(s: &[f64], l: &[f64]) -> Self {
        assert_eq!(s.len(), l.len(), "one interference length per node");
        let n = s.len();
        let nan = f64::NAN;
        let same = |a: f64, b: f64| {
            (a.is_nan() && b.is_nan()) || (a - b).abs() <= 1e-13 * a.abs().max(b.abs())
        };
        let mut classes: Vec<[f64; 5]> = Vec::new();
        let mut class_of = Vec::with_capacity(n);
        for k in 0..n {
            let key = [
                if k > 0 { l[k - 1] } else { nan },
                l[k],
                if k + 1 < n { l[k + 1] } else { nan },
                if k > 0 { s[k] - s[k - 1] } else { nan },
                if k + 1 < n { s[k + 1] - s[k] } else { nan },
            ];
            // The most recent classes only: enough for any mesh with uniform stretches.
            let lo = classes.len().saturating_sub(8);
            let found = (lo..classes.len())
                .rev()
                .find(|&c| classes[c].iter().zip(&key).all(|(a, b)| same(*a, *b)));
            class_of.push(match found {
                Some(c) => c as u32,
                None => {
                    classes.push(key);
                    (classes.len() - 1) as u32
                }
            });
        }
        LineGeometry {
            s: s.to_vec(),
            l: l.to_vec(),
            class_of,
            classes,
        }
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.s.len()
    }

    /// True for a line without nodes.
    pub fn is_empty(&self) -> bool {
        self.s.is_empty()
    }

    /// Number of distinct node classes.
    pub fn classes(&self) -> usize {
        self.classes.len()
    }

    /// The [`PACKED`] coefficients of every class for the decays `decay` (1/m) into `out`.
    fn pack(&self, decay: [f64; 3], out: &mut [f64]) {
        for (cls, row) in self.classes.iter().zip(out.chunks_exact_mut(PACKED)) {
            let [lp, l, ln, dp, dn] = *cls;
            for (t, &a) in decay.iter().enumerate() {
                let ld = ln_d(0.5 * a * l);
                let (fwd_b, fwd_a) = if dp.is_nan() {
                    (0.0, 0.0)
                } else {
                    let ldp = ln_d(0.5 * a * lp);
                    let al = (-a * dp + ld + ldp).exp();
                    (al * (-2.0 * ldp).exp(), al)
                };
                let (bwd_b, bwd_a) = if dn.is_nan() {
                    (0.0, 0.0)
                } else {
                    let ldn = ln_d(0.5 * a * ln);
                    let al = (-a * dn + ldn + ld).exp();
                    (al * (-2.0 * ldn).exp(), al)
                };
                row[2 * t] = fwd_b;
                row[2 * t + 1] = fwd_a;
                row[6 + 2 * t] = bwd_b;
                row[6 + 2 * t + 1] = bwd_a;
                row[12 + t] = crate::structure::lumping::j_self(a, l);
            }
        }
    }
}

/// [`lumped_uw_apply`] on a precomputed [`LineGeometry`] (the per-frequency path of the
/// sweep): the same product (Eq. 43-44, 47 with the lumping correction of Eq. A4-A5), with the
/// recursion coefficients evaluated per node class.
/// `scratch` has length ≥ [`uw_scratch_len`]`(N, half)`.
#[allow(clippy::too_many_arguments)]
pub fn lumped_uw_apply_line(
    line: &LineGeometry,
    decay: [f64; 3],
    r: f64,
    x: &[f64],
    y: &mut [f64],
    layout: (usize, usize),
    beta: f64,
    scratch: &mut [f64],
) {
    if layout.0 % LANES != 0 {
        uw_apply(&line.s, &line.l, decay, r, x, y, layout, beta, scratch);
        return;
    }
    let tab = &mut scratch[..PACKED * line.classes.len()];
    line.pack(decay, tab);
    let tab = &*tab;
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx512f") {
        // SAFETY: the feature this function is compiled for was detected just above.
        unsafe { chunked_avx512(line, tab, r, x, y, layout, beta) };
        return;
    }
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        // SAFETY: the features this function is compiled for were detected just above.
        unsafe { chunked_avx2(line, tab, r, x, y, layout, beta) };
        return;
    }
    uw_chunked::<false>(&line.class_of, tab, r, x, y, layout, beta);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn chunked_avx512(
    line: &LineGeometry,
    tab: &[f64],
    r: f64,
    x: &[f64],
    y: &mut [f64],
    layout: (usize, usize),
    beta: f64,
) {
    uw_chunked::<true>(&line.class_of, tab, r, x, y, layout, beta);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn chunked_avx2(
    line: &LineGeometry,
    tab: &[f64],
    r: f64,
    x: &[f64],
    y: &mut [f64],
    layout: (usize, usize),
    beta: f64,
) {
    uw_chunked::<true>(&line.class_of, tab, r, x, y, layout, beta);
}

/// The u-w product of the buffeting loads along one line, fused into one forward and one
/// backward pass: for node rows x_k = [U_k | W_k] (each `half` values, row stride `ld`),
/// y_U ← β y_U + C_u U − r C_uw W and y_W ← β y_W + C_w W − r C_uw U, with the lumped
/// exponential kernels of decays `decay = [a_u, a_w, a_uw]` (1/m; Eq. 43-44, 47, A4-A5) and
/// `r` = r_u r_w the u-w amplitude product. Equal to four [`lumped_exp_apply`] calls;
/// `scratch` has length ≥ [`uw_scratch_len`]`(N, half)`.
#[allow(clippy::too_many_arguments)]
pub fn lumped_uw_apply(
    s: &[f64],
    l: &[f64],
    decay: [f64; 3],
    r: f64,
    x: &[f64],
    y: &mut [f64],
    layout: (usize, usize),
    beta: f64,
    scratch: &mut [f64],
) {
    // (Allocates the geometry; the sweep keeps one per member and calls
    // [`lumped_uw_apply_line`].)
    lumped_uw_apply_line(
        &LineGeometry::new(s, l),
        decay,
        r,
        x,
        y,
        layout,
        beta,
        scratch,
    );
}

/// The reference form of [`lumped_uw_apply`] (any column count; the oracle of the chunked
/// kernel): the recursions run along k with all the columns side by side.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn uw_apply(
    s: &[f64],
    l: &[f64],
    decay: [f64; 3],
    r: f64,
    x: &[f64],
    y: &mut [f64],
    (half, ld): (usize, usize),
    beta: f64,
    scratch: &mut [f64],
) {
    let n = s.len();
    if n == 0 {
        return;
    }
    let w = 2 * half;
    assert!(x.len() >= (n - 1) * ld + w && y.len() >= (n - 1) * ld + w);
    let (c, rest) = scratch.split_at_mut(9 * n);
    let (lt, lc) = rest[..2 * w].split_at_mut(w);
    uw_coefficients(s, l, decay, c);
    let coef = |t: usize, k: usize| {
        (
            c[3 * t * n + k],
            c[(3 * t + 1) * n + k],
            c[(3 * t + 2) * n + k],
        )
    };
    // Running sums: lt = [U part with a_u | W part with a_w], lc = both halves with a_uw.
    lt.fill(0.0);
    lc.fill(0.0);
    for k in 0..n {
        let row = &x[k * ld..k * ld + w];
        let (ju, jw, jc) = (coef(0, k).2, coef(1, k).2, coef(2, k).2);
        if k > 0 {
            let prev = &x[(k - 1) * ld..(k - 1) * ld + w];
            let ab = [
                (coef(0, k).0, coef(0, k - 1).1),
                (coef(1, k).0, coef(1, k - 1).1),
                (coef(2, k).0, coef(2, k - 1).1),
            ];
            recur(lt, lc, prev, half, ab);
        }
        let o = &mut y[k * ld..k * ld + w];
        let (ou, ow) = o.split_at_mut(half);
        let (xu, xw) = row.split_at(half);
        let (ltu, ltw) = lt.split_at(half);
        let (lcu, lcw) = lc.split_at(half);
        for i in 0..half {
            let vu = ltu[i] + ju * xu[i] - r * (lcw[i] + jc * xw[i]);
            let vw = ltw[i] + jw * xw[i] - r * (lcu[i] + jc * xu[i]);
            ou[i] = beta * ou[i] + vu;
            ow[i] = beta * ow[i] + vw;
        }
    }
    lt.fill(0.0);
    lc.fill(0.0);
    for k in (0..n - 1).rev() {
        let next = &x[(k + 1) * ld..(k + 1) * ld + w];
        let ab = [
            (coef(0, k + 1).0, coef(0, k + 1).1),
            (coef(1, k + 1).0, coef(1, k + 1).1),
            (coef(2, k + 1).0, coef(2, k + 1).1),
        ];
        recur(lt, lc, next, half, ab);
        let o = &mut y[k * ld..k * ld + w];
        let (ou, ow) = o.split_at_mut(half);
        let (ltu, ltw) = lt.split_at(half);
        let (lcu, lcw) = lc.split_at(half);
        for i in 0..half {
            ou[i] += ltu[i] - r * lcw[i];
            ow[i] += ltw[i] - r * lcu[i];
        }
    }
}

/// The recursion coefficients of the three kernels u, w, u-w (`decay`) into `c` (9N):
/// [α, 1/d², J] of kernel t at `c[3tN ..]`, `c[(3t+1)N ..]`, `c[(3t+2)N ..]`.
fn uw_coefficients(s: &[f64], l: &[f64], decay: [f64; 3], c: &mut [f64]) {
    let n = s.len();
    for (t, a) in decay.iter().enumerate() {
        let (al, rest) = c[3 * t * n..3 * (t + 1) * n].split_at_mut(n);
        let (bt, jd) = rest.split_at_mut(n);
        coefficients(s, l, *a, 1.0, al, bt, jd);
    }
}

/// The scratch length [`lumped_uw_apply`] needs for `n` nodes and `half` columns per half-row:
/// the chunked kernel's class table (at most [`PACKED`] values a node) or the reference
/// recursion's coefficients and running sums (9N + 4·half), whichever is longer.
pub const fn uw_scratch_len(n: usize, half: usize) -> usize {
    PACKED * n + 4 * half
}

/// Columns per chunk of the register-resident kernel (one AVX-512 register of f64).
const LANES: usize = 8;
type Lane = [f64; LANES];

/// a·b + c lane by lane, fused where the build has FMA (`F`).
#[inline(always)]
fn madd<const F: bool>(a: f64, b: &Lane, c: &Lane) -> Lane {
    std::array::from_fn(|i| {
        if F {
            a.mul_add(b[i], c[i])
        } else {
            a * b[i] + c[i]
        }
    })
}

/// Per node k of the chunked kernel: the forward step (α_k β_(k−1), α_k) for u, w, u-w, the
/// backward step (α_(k+1) β_(k+1), α_(k+1)) for the same, and J_u, J_w, J_uw.
const PACKED: usize = 15;

/// [`uw_apply`] with the loops interchanged: for each chunk of [`LANES`] columns the four
/// running sums (U with a_u, W with a_w, U and W with a_uw) stay in registers for the whole
/// pass along the line, and each step is one fused multiply-add on the chain
/// (t_k = α_k β_(k−1) t_(k−1) + α_k x_(k−1)). Node k's coefficients are row `class_of[k]` of
/// `tab` ([`LineGeometry`]); `half` must be a multiple of [`LANES`].
#[inline(always)]
fn uw_chunked<const F: bool>(
    class_of: &[u32],
    tab: &[f64],
    r: f64,
    x: &[f64],
    y: &mut [f64],
    (half, ld): (usize, usize),
    beta: f64,
) {
    let n = class_of.len();
    if n == 0 {
        return;
    }
    assert!(half % LANES == 0, "the chunked kernel takes whole lanes");
    let w = 2 * half;
    assert!(ld >= w, "rows of 2·half values expected");
    assert!(x.len() >= (n - 1) * ld + w && y.len() >= (n - 1) * ld + w);
    // (A node's class row is taken by checked slicing: a bad class index panics, never reads
    // out of bounds.)
    let coef = |k: usize| -> &[f64] {
        let c = class_of[k] as usize;
        &tab[PACKED * c..PACKED * (c + 1)]
    };
    let accumulate = beta != 0.0;
    let (xp, yp) = (x.as_ptr(), y.as_mut_ptr());
    // SAFETY (every `get` and store below): offsets are k·ld + o + c0 with k < n, o ∈ {0, half},
    // c0 + LANES ≤ half, so the lane ends at most at (n − 1)·ld + w ≤ len (asserted above).
    let get =
        |at: usize| -> Lane { unsafe { std::ptr::read_unaligned(xp.add(at) as *const Lane) } };
    let scaled = |a: f64, p: &Lane| -> Lane { std::array::from_fn(|i| a * p[i]) };
    for c0 in (0..half).step_by(LANES) {
        let zero = [0.0; LANES];
        let (mut tu, mut tw, mut cu, mut cw) = (zero, zero, zero, zero);
        let (mut pu, mut pw) = (zero, zero);
        for k in 0..n {
            let q = coef(k);
            // Forward: t_k = α_k β_(k−1) t_(k−1) + α_k x_(k−1) (zero coefficients at k = 0).
            tu = madd::<F>(q[0], &tu, &scaled(q[1], &pu));
            tw = madd::<F>(q[2], &tw, &scaled(q[3], &pw));
            cu = madd::<F>(q[4], &cu, &scaled(q[5], &pu));
            cw = madd::<F>(q[4], &cw, &scaled(q[5], &pw));
            let (xu, xw) = (get(k * ld + c0), get(k * ld + half + c0));
            // vu = tu + J_u xu − r (cw + J_uw xw), vw = tw + J_w xw − r (cu + J_uw xu)
            let vu = madd::<F>(-r, &madd::<F>(q[14], &xw, &cw), &madd::<F>(q[12], &xu, &tu));
            let vw = madd::<F>(-r, &madd::<F>(q[14], &xu, &cu), &madd::<F>(q[13], &xw, &tw));
            for (off, v) in [(c0, vu), (half + c0, vw)] {
                // SAFETY: as for `get` (y has the same bounds).
                unsafe {
                    let o = yp.add(k * ld + off) as *mut Lane;
                    let v = if accumulate {
                        let old = std::ptr::read_unaligned(o);
                        std::array::from_fn(|i| old[i] + v[i])
                    } else {
                        v
                    };
                    std::ptr::write_unaligned(o, v);
                }
            }
            (pu, pw) = (xu, xw);
        }
        let (mut tu, mut tw, mut cu, mut cw) = (zero, zero, zero, zero);
        for k in (0..n - 1).rev() {
            let q = coef(k);
            let (pu, pw) = (get((k + 1) * ld + c0), get((k + 1) * ld + half + c0));
            tu = madd::<F>(q[6], &tu, &scaled(q[7], &pu));
            tw = madd::<F>(q[8], &tw, &scaled(q[9], &pw));
            cu = madd::<F>(q[10], &cu, &scaled(q[11], &pu));
            cw = madd::<F>(q[10], &cw, &scaled(q[11], &pw));
            let vu = madd::<F>(-r, &cw, &tu);
            let vw = madd::<F>(-r, &cu, &tw);
            for (off, v) in [(c0, vu), (half + c0, vw)] {
                // SAFETY: as for `get`.
                unsafe {
                    let o = yp.add(k * ld + off) as *mut Lane;
                    let old = std::ptr::read_unaligned(o);
                    std::ptr::write_unaligned(o, std::array::from_fn(|i| old[i] + v[i]));
                }
            }
        }
    }
}

/// One step of the three running sums of [`uw_apply`]: lt = [U half with (α_u, β_u) | W half
/// with (α_w, β_w)], lc (both halves) with (α_uw, β_uw); each t ← α (β t + source).
#[inline(always)]
fn recur(lt: &mut [f64], lc: &mut [f64], src: &[f64], half: usize, ab: [(f64, f64); 3]) {
    let (ltu, ltw) = lt.split_at_mut(half);
    let (su, sw) = src.split_at(half);
    for (part, s, (a, b)) in [(ltu, su, ab[0]), (ltw, sw, ab[1])] {
        for (t, p) in part.iter_mut().zip(s) {
            *t = a * (b * *t + p);
        }
    }
    let (a, b) = ab[2];
    for (t, p) in lc.iter_mut().zip(src) {
        *t = a * (b * *t + p);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lumped_kernel_matches_the_dense_corrected_correlation() {
        use crate::structure::lumping::{corrected_pair_correlation, j_self};
        let s = [0.0, 10.0, 20.0, 35.0, 50.0, 60.0];
        let l = [5.0, 9.0, 10.0, 14.0, 10.0, 5.0]; // centred intervals that do not overlap
        let v = [1.0, -2.0, 0.5, 3.0, 1.5, -0.7];
        for a in [1e-6, 0.01, 0.3, 5.0, 80.0] {
            let (mut out, mut sc) = ([0.0; 6], [0.0; 19]);
            let one = Strided {
                cols: 1,
                ld_in: 1,
                ld_out: 1,
            };
            lumped_exp_apply(&s, &l, a, &v, &mut out, one, (1.0, 0.0), &mut sc);
            for i in 0..6 {
                let want: f64 = (0..6)
                    .map(|j| {
                        v[j] * if i == j {
                            j_self(a, l[i])
                        } else {
                            corrected_pair_correlation(
                                a,
                                l[i],
                                l[j],
                                (s[i] - s[j]).abs() - 0.5 * (l[i] + l[j]),
                            )
                        }
                    })
                    .sum();
                assert!(
                    (out[i] - want).abs() <= 1e-12 * want.abs().max(1e-300) + 1e-300,
                    "a = {a}, i = {i}: {} vs {want}",
                    out[i]
                );
                assert!(out[i].is_finite());
            }
        }
    }

    #[test]
    fn strided_accumulating_product_is_the_same_kernel() {
        // Two interleaved columns with a gap (ld 3), accumulated with scale −2 onto ones.
        let s = [0.0, 7.0, 14.0, 21.0, 28.0];
        let l = [3.5, 7.0, 7.0, 7.0, 3.5];
        let v: Vec<f64> = (0..15).map(|k| ((k * 7 % 5) as f64) - 1.5).collect();
        let mut sc = vec![0.0; 3 * 5 + 2];
        let mut want = [[0.0; 5]; 2];
        for c in 0..2 {
            let col: Vec<f64> = (0..5).map(|k| v[3 * k + c]).collect();
            let mut o = [0.0; 5];
            let one = Strided {
                cols: 1,
                ld_in: 1,
                ld_out: 1,
            };
            lumped_exp_apply(&s, &l, 0.04, &col, &mut o, one, (1.0, 0.0), &mut sc);
            want[c] = o;
        }
        let mut out = vec![1.0; 4 * 5];
        let lay = Strided {
            cols: 2,
            ld_in: 3,
            ld_out: 4,
        };
        lumped_exp_apply(&s, &l, 0.04, &v, &mut out, lay, (-2.0, 1.0), &mut sc);
        for k in 0..5 {
            for c in 0..2 {
                let w = 1.0 - 2.0 * want[c][k];
                assert!((out[4 * k + c] - w).abs() < 1e-13 * w.abs().max(1.0));
            }
            // Untouched entries stay as they were.
            assert_eq!(out[4 * k + 2], 1.0);
            assert_eq!(out[4 * k + 3], 1.0);
        }
    }

    #[test]
    fn fused_uw_product_equals_four_single_products() {
        let s = [0.0, 6.0, 12.0, 20.0, 26.0, 32.0];
        let l = [3.0, 6.0, 7.0, 7.0, 6.0, 3.0];
        let (half, ld) = (3, 7); // rows of [U (3) | W (3)] and one spare value
        let x: Vec<f64> = (0..6 * ld).map(|k| ((k * 11 % 7) as f64) - 2.5).collect();
        let decay = [0.05, 0.02, 0.035];
        let r = 0.3;
        let mut y = vec![0.5; 6 * ld];
        let mut sc = vec![0.0; 9 * 6 + 4 * half];
        lumped_uw_apply(&s, &l, decay, r, &x, &mut y, (half, ld), 1.0, &mut sc);
        let mut want = vec![0.5; 6 * ld];
        let lay = Strided {
            cols: half,
            ld_in: ld,
            ld_out: ld,
        };
        for (a, src, dst, scale) in [
            (decay[0], 0, 0, 1.0),
            (decay[1], half, half, 1.0),
            (decay[2], half, 0, -r),
            (decay[2], 0, half, -r),
        ] {
            lumped_exp_apply(
                &s,
                &l,
                a,
                &x[src..],
                &mut want[dst..],
                lay,
                (scale, 1.0),
                &mut sc,
            );
        }
        for k in 0..6 * ld {
            assert!(
                (y[k] - want[k]).abs() < 1e-13,
                "{k}: {} vs {}",
                y[k],
                want[k]
            );
        }
    }

    #[test]
    fn chunked_kernel_equals_the_reference_form() {
        // Whole lanes (half = 8, 16), a spare column in each row, both β, both builds of the
        // chunked kernel and the run-time dispatch, against the reference recursion; on a
        // uniform mesh and on one with a jump in spacing and in interference length.
        let n = 9;
        let uniform: Vec<f64> = (0..n).map(|k| 5.0 * k as f64).collect();
        let jump: Vec<f64> = (0..n)
            .map(|k| 5.0 * k as f64 + if k > 4 { 1.5 } else { 0.0 })
            .collect();
        let l_uniform: Vec<f64> = (0..n)
            .map(|k| if k == 0 || k == n - 1 { 2.5 } else { 5.0 })
            .collect();
        let mut l_jump = l_uniform.clone();
        l_jump[5] = 4.0;
        let decay = [0.07, 0.03, 0.05];
        for (s, l, classes) in [(&uniform, &l_uniform, Some(5)), (&jump, &l_jump, None)] {
            let geo = LineGeometry::new(s, l);
            if let Some(c) = classes {
                assert_eq!(geo.classes(), c, "a uniform mesh has five node classes");
            }
            let mut tab = vec![0.0; PACKED * geo.classes()];
            geo.pack(decay, &mut tab);
            for half in [8, 16] {
                let ld = 2 * half + 1;
                let x: Vec<f64> = (0..n * ld).map(|k| ((k * 13 % 11) as f64) - 4.5).collect();
                for beta in [0.0, 1.0] {
                    let mut want = vec![0.25; n * ld];
                    let mut sc = vec![0.0; uw_scratch_len(n, half)];
                    uw_apply(s, l, decay, 0.4, &x, &mut want, (half, ld), beta, &mut sc);
                    let mut got = vec![vec![0.25; n * ld]; 4];
                    let lay = (half, ld);
                    uw_chunked::<false>(&geo.class_of, &tab, 0.4, &x, &mut got[0], lay, beta);
                    uw_chunked::<true>(&geo.class_of, &tab, 0.4, &x, &mut got[1], lay, beta);
                    lumped_uw_apply(s, l, decay, 0.4, &x, &mut got[2], lay, beta, &mut sc);
                    lumped_uw_apply_line(&geo, decay, 0.4, &x, &mut got[3], lay, beta, &mut sc);
                    // Each instruction-set build that this processor can run, called directly
                    // (the dispatch above takes only the best one).
                    #[cfg(target_arch = "x86_64")]
                    {
                        let mut g = vec![0.25; n * ld];
                        if std::is_x86_feature_detected!("avx2")
                            && std::is_x86_feature_detected!("fma")
                        {
                            // SAFETY: the features were detected just above.
                            unsafe { chunked_avx2(&geo, &tab, 0.4, &x, &mut g, lay, beta) };
                            got.push(g.clone());
                        }
                        if std::is_x86_feature_detected!("avx512f") {
                            g.fill(0.25);
                            // SAFETY: the feature was detected just above.
                            unsafe { chunked_avx512(&geo, &tab, 0.4, &x, &mut g, lay, beta) };
                            got.push(g);
                        }
                    }
                    for g in &got {
                        for k in 0..n * ld {
                            let tol = 1e-13 * want[k].abs().max(1.0);
                            assert!((g[k] - want[k]).abs() < tol, "{k}: {} vs {}", g[k], want[k]);
                        }
                    }
                }
            }
        }
    }
}
