//! The modal aeroelastic system in state space with Roger's lag states ([`super::rfa`]):
//! states z = [q, q̇, ψ_1 … ψ_L per member], mass-normalised modes, all 18 derivatives:
//! (I − Σ_g (B/U_g)² Ã2,g) q̈ = (Ã0 − Ω²) q + (Σ_g (B/U_g) Ã1,g − 2ζΩ) q̇ + Σ_g,l Ã_{l+2},g ψ_l,g + Q,
//! ψ_l,g' = −(d_l U_g/B_g) ψ_l,g + q̇, with Ã_k,g = q̄_g Σ_a l_a Φ_aᵀ R A_k R Φ_a over the
//! member's nodes (R = diag(1, 1, B)) from the section fits, or Ã_k,g straight from the modal
//! fit of one speed ([`super::modal_fit`], which takes the frequency domain's modal forces as
//! its target). [`Impedance`] is the same model in the frequency domain: its transfer function.

use super::rfa::{fit, Rfa};
use crate::aero::DerivativeSource;
use crate::structure::Model;
use crate::wind::Site;
use nalgebra::DMatrix;
use num_complex::Complex64;

/// Fits of the members that carry self-excited forces (index = member), and optionally the
/// modal fit of one speed ([`super::modal_fit`]), which the state matrix at that speed uses in
/// place of the projected section fits.
#[derive(Clone, Debug)]
pub struct Fits {
    pub rfa: Vec<Option<Rfa>>,
    pub modal: Option<super::modal_fit::ModalFit>,
}

impl Fits {
    /// Fits every member with derivatives over the reduced frequencies that the modes meet
    /// between 0.2 and 1.3 times `top_speed`: K from B·0.5ω_min/(1.3U) to B·1.5ω_max/(0.2U).
    pub fn new(model: &Model, top_speed: f64, n_lags: usize) -> Self {
        let w_min = (0..model.modes.len())
            .map(|i| model.modes.omega(i))
            .fold(f64::INFINITY, f64::min);
        let w_max = (0..model.modes.len())
            .map(|i| model.modes.omega(i))
            .fold(0.0, f64::max);
        let rfa = model
            .members
            .iter()
            .map(|m| {
                if m.aero.derivatives == DerivativeSource::None || model.modes.is_empty() {
                    return None;
                }
                let b = m.aero.width_m;
                let mut lo = b * 0.5 * w_min / (1.3 * top_speed);
                let mut hi = b * 1.5 * w_max / (0.2 * top_speed);
                // A table is fitted where it has measured data (K = 2π/(U/nB)): Roger's form
                // cannot follow held Scanlan-form values, and over a range much wider than the
                // measurements (a quasi-steady extension to U/(nB) = 3100) its shared lags
                // settle on the long quasi-steady tail and miss the measured range by 10-30 %.
                if let Some(t) = m.aero.derivatives.table() {
                    let [vr_lo, vr_hi] = t.measured_range();
                    let vr_lo = vr_lo.max(1e-6);
                    lo = lo.max(2.0 * std::f64::consts::PI / vr_hi);
                    hi = hi.min(2.0 * std::f64::consts::PI / vr_lo);
                    if hi <= lo {
                        hi = 2.0 * std::f64::consts::PI / vr_lo;
                        lo = 2.0 * std::f64::consts::PI / vr_hi;
                    }
                }
                Some(fit(&m.aero.derivatives, lo, hi, n_lags))
            })
            .collect();
        Fits { rfa, modal: None }
    }

    /// The modal fit alone at reference speed `speed` (m/s) (see [`Fits::with_modal`]; no
    /// section fits: the state matrix at that speed does not use them).
    pub fn at_speed(
        model: &Model,
        site: &Site,
        speed: f64,
        inwind: &[(f64, f64)],
        n_lags: usize,
    ) -> Self {
        Fits {
            rfa: vec![None; model.members.len()],
            modal: None,
        }
        .with_modal(model, site, speed, inwind, n_lags)
    }

    /// These fits with the modal fit at reference speed `speed` (m/s) added, weighted by the
    /// in-wind modes `inwind` (frequency Hz, damping ratio) at that speed, `n_lags` lags
    /// started from the section fit's over the same reduced frequencies.
    pub fn with_modal(
        mut self,
        model: &Model,
        site: &Site,
        speed: f64,
        inwind: &[(f64, f64)],
        n_lags: usize,
    ) -> Self {
        self.modal = super::modal_fit::fit(model, site, speed, inwind, n_lags, |member, lo, hi| {
            fit(&model.members[member].aero.derivatives, lo, hi, n_lags).lags
        });
        self
    }
}

/// The state matrix at reference speed `speed`.
pub fn state_matrix(model: &Model, site: &Site, speed: f64, fits: &Fits) -> DMatrix<f64> {
    state_matrix_with_mass(model, site, speed, fits).0
}

/// The modal state equations' parts at reference speed `speed`: M q̈ = K0 q + C1 q̇ + Σ A_l φ_l
/// with the effective mass M = I − Σ (B/U)² Ã2, the stiffness K0 = −Ω² + Σ Ã0 and damping
/// C1 = −2ζΩ + Σ (B/U) Ã1, and the lag groups.
struct Parts {
    mass: DMatrix<f64>,
    k0: DMatrix<f64>,
    c1: DMatrix<f64>,
    groups: Vec<G>,
}

/// One group's self-excited forces: its speed U and width B, lags and modal Ã_k.
struct G {
    u: f64,
    b: f64,
    lags: Vec<f64>,
    a: Vec<DMatrix<f64>>,
}

/// The groups of the section fits projected on the modes: one per member and band of 1 % in
/// mean speed, Ã_k = Σ_nodes q̄ l φᵀ R A_k R φ.
fn section_groups(model: &Model, site: &Site, speed: f64, fits: &Fits) -> Vec<G> {
    let m = model.modes.len();
    let modes = &model.modes;
    // Per member: mean speed, q̄ and the projected Ã_k.
    // Groups: one per member and band of 1 % in mean speed. Within a group one speed sets
    // the reduced frequency (B/U in the A1, A2 terms, the lag rates d U/B); across groups
    // each keeps its own, as the frequency domain evaluates K = Bω/U at every node. (One
    // group per member misplaced the flutter speed of a cambered deck, whose mid-span stands
    // higher in the wind than its side spans, by 2 %.)
    let mut groups: Vec<G> = Vec::new();
    let mut keys: Vec<(usize, i64)> = Vec::new();
    let mut sums: Vec<(f64, f64)> = Vec::new();
    for (mi, mem) in model.members.iter().enumerate() {
        let Some(rfa) = &fits.rfa[mi] else { continue };
        let b = mem.aero.width_m;
        let r = [1.0, 1.0, b];
        for (k, &node) in mem.nodes.iter().enumerate() {
            let z = model.frame.height(&model.nodes[node].position);
            let u = site.mean_speed(z, speed);
            let l = mem.interference_m[k];
            let key = (mi, ((u / speed).ln() / 0.01).round() as i64);
            let gi = match keys.iter().position(|x| *x == key) {
                Some(g) => g,
                None => {
                    keys.push(key);
                    sums.push((0.0, 0.0));
                    groups.push(G {
                        u: 0.0,
                        b,
                        lags: rfa.lags.clone(),
                        a: vec![DMatrix::zeros(m, m); rfa.a.len()],
                    });
                    groups.len() - 1
                }
            };
            sums[gi].0 += l;
            sums[gi].1 += l * u;
            let q = 0.5 * site.air_density * u * u;
            for (ak, fitted) in groups[gi].a.iter_mut().zip(&rfa.a) {
                for i in 0..m {
                    for j in 0..m {
                        let mut v = 0.0;
                        for rr in 0..3 {
                            let pi = modes.shapes[(3 * node + rr, i)];
                            if pi == 0.0 {
                                continue;
                            }
                            for cc in 0..3 {
                                v += pi
                                    * r[rr]
                                    * fitted[rr][cc]
                                    * r[cc]
                                    * modes.shapes[(3 * node + cc, j)];
                            }
                        }
                        ak[(i, j)] += q * l * v;
                    }
                }
            }
        }
    }
    let mut kept = Vec::with_capacity(groups.len());
    for (mut g, (wsum, usum)) in groups.into_iter().zip(sums) {
        if wsum > 0.0 {
            g.u = usum / wsum;
            kept.push(g);
        }
    }
    kept
}

fn parts(model: &Model, site: &Site, speed: f64, fits: &Fits) -> Parts {
    let modes = &model.modes;
    let m = modes.len();
    let groups = match fits.modal.as_ref().filter(|f| f.speed_m_s == speed) {
        Some(mf) => mf
            .groups
            .iter()
            .map(|g| G {
                u: g.speed_m_s,
                b: g.width_m,
                lags: g.lags.clone(),
                a: g.a.clone(),
            })
            .collect(),
        None => section_groups(model, site, speed, fits),
    };
    let mut mass = DMatrix::<f64>::identity(m, m);
    let mut k0 = DMatrix::<f64>::zeros(m, m);
    let mut c1 = DMatrix::<f64>::zeros(m, m);
    for i in 0..m {
        let w = modes.omega(i);
        k0[(i, i)] = -w * w;
        c1[(i, i)] = -2.0 * modes.damping[i] * w;
    }
    for g in &groups {
        let s = g.b / g.u;
        k0 += &g.a[0];
        c1 += &g.a[1] * s;
        mass -= &g.a[2] * (s * s);
    }
    Parts {
        mass,
        k0,
        c1,
        groups,
    }
}

/// The state matrix and the inverse of the effective mass (I − Σ (B/U)² Ã2), which maps modal
/// loads into the accelerations.
pub fn state_matrix_with_mass(
    model: &Model,
    site: &Site,
    speed: f64,
    fits: &Fits,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let m = model.modes.len();
    let Parts {
        mass,
        k0,
        c1,
        groups,
    } = parts(model, site, speed, fits);
    let n_lag: usize = groups.iter().map(|g| g.lags.len()).sum();
    let n = m * (2 + n_lag);
    let minv = mass
        .try_inverse()
        .unwrap_or_else(|| DMatrix::from_element(m, m, f64::NAN));
    let mut a = DMatrix::zeros(n, n);
    for i in 0..m {
        a[(i, m + i)] = 1.0;
    }
    a.view_mut((m, 0), (m, m)).copy_from(&(&minv * &k0));
    a.view_mut((m, m), (m, m)).copy_from(&(&minv * &c1));
    let mut off = 2 * m;
    for g in &groups {
        for (l, d) in g.lags.iter().enumerate() {
            a.view_mut((m, off), (m, m))
                .copy_from(&(&minv * &g.a[3 + l]));
            for i in 0..m {
                a[(off + i, off + i)] = -d * g.u / g.b;
                a[(off + i, m + i)] = 1.0;
            }
            off += m;
        }
    }
    (a, minv)
}

/// The time-domain model's modal impedance at one speed: B̃_ss(ω) = −ω² M − K0 − iω C1 −
/// Σ_g Σ_l Ã_l iω/(iω + d_l U_g/B_g), the inverse of its transfer function from modal loads to
/// modal displacements — the counterpart of the frequency domain's B̃(ω) of Eq. 52 with the
/// rational forces in place of Eq. 17-20. With the frequency domain's load spectra it gives the
/// variance the time-domain records estimate, before any synthesis or sampling error.
pub struct Impedance {
    p: Parts,
}

impl Impedance {
    /// The impedance of the model of `fits` at reference speed `speed` (m/s).
    pub fn new(model: &Model, site: &Site, speed: f64, fits: &Fits) -> Self {
        Impedance {
            p: parts(model, site, speed, fits),
        }
    }

    /// B̃_ss at `omega` (rad/s) into `out` (M × M).
    pub fn at(&self, omega: f64, out: &mut DMatrix<Complex64>) {
        let p = &self.p;
        let m = p.mass.nrows();
        let iw = Complex64::new(0.0, omega);
        for i in 0..m {
            for j in 0..m {
                out[(i, j)] = -p.mass[(i, j)] * omega * omega - p.k0[(i, j)] - iw * p.c1[(i, j)];
            }
        }
        for g in &p.groups {
            for (l, d) in g.lags.iter().enumerate() {
                let f = iw / (iw + d * g.u / g.b);
                for (o, a) in out.iter_mut().zip(g.a[3 + l].iter()) {
                    *o -= f * a;
                }
            }
        }
    }
}

/// The largest real part of the structural eigenvalues (rad/s) at `speed`: positive means
/// flutter. (Lag poles are real and stable; complex pairs are the modes.)
pub fn max_growth(model: &Model, site: &Site, speed: f64, fits: &Fits) -> f64 {
    let a = state_matrix(model, site, speed, fits);
    // A matrix whose eigenvalues cannot be found is taken as unstable (NaN would compare
    // false everywhere): the caller then brackets the onset below it.
    match crate::numeric::eigenvalues(&a) {
        Some(ev) => ev
            .iter()
            .filter(|l| l.im.abs() > 1e-9)
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max),
        None => f64::INFINITY,
    }
}

/// The in-wind modes of the time-domain model at `speed` (m/s): frequency (Hz) and damping
/// ratio of every oscillating eigenvalue pair of the state matrix (the lag poles are real),
/// ascending in frequency; `None` when the eigenvalues cannot be found. What the time domain's
/// rational-function forces make of each mode, to set beside the p-k modes (Eq. 17-20).
pub fn inwind_modes(
    model: &Model,
    site: &Site,
    speed: f64,
    fits: &Fits,
) -> Option<Vec<(f64, f64)>> {
    let a = state_matrix(model, site, speed, fits);
    let ev = crate::numeric::eigenvalues(&a)?;
    let mut out: Vec<(f64, f64)> = ev
        .iter()
        .filter(|l| l.im > 1e-9)
        .map(|l| (l.im / (2.0 * std::f64::consts::PI), -l.re / l.norm()))
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Some(out)
}

/// The state-space flutter speed: the first speed of `grid` where [`max_growth`] turns positive,
/// refined by bisection to `tol` m/s.
pub fn flutter_speed(
    model: &Model,
    site: &Site,
    grid: &[f64],
    fits: &Fits,
    tol: f64,
) -> Option<f64> {
    let mut prev: Option<f64> = None;
    for &u in grid {
        let g = max_growth(model, site, u, fits);
        if g > 0.0 {
            let (mut lo, mut hi) = (prev?, u);
            while hi - lo > tol {
                let mid = 0.5 * (lo + hi);
                if max_growth(model, site, mid, fits) > 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Some(0.5 * (lo + hi));
        }
        prev = Some(u);
    }
    None
}
