//! Static response with the twist fed back into the angle of attack, and divergence
//! (thesis Eq. 21, 65 and §2.4).
//!
//! With the linear C(α) of the thesis, the static nodal load is
//! F_a = q̄_a B l_a [C_D + C_D'θ_a, −(C_L + C_L'θ_a), B(C_M + C_M'θ_a)] (Eq. 21 in wind axes), so the
//! modal equilibrium of Eq. 65 with the twist fed back is the linear system
//! (Ω² − A(U)) q = Q₀(U), A_ij = Σ_a q̄_a B l_a φ_iaᵀ [C_D', −C_L', B C_M'] φ_ja,θ.
//! The thesis reaches the same equilibrium by sub-stepping each speed increment; solving the
//! linear system is that iteration's limit ([`fixed_point`] shows it). Divergence is the speed
//! where det(Ω² − A) first vanishes: the effective stiffness of the twist is gone.

use crate::structure::{MemberKind, Model};
use crate::wind::Site;
use nalgebra::{DMatrix, DVector};

/// The static modal load Q₀ and the twist-feedback matrix A at reference speed `speed`.
pub fn static_system(model: &Model, site: &Site, speed: f64) -> (DVector<f64>, DMatrix<f64>) {
    let m = model.modes.len();
    let phi = &model.modes.shapes;
    let mut q0 = DVector::zeros(m);
    let mut a = DMatrix::zeros(m, m);
    for mem in &model.members {
        let c = &mem.aero.coefficients;
        let b = mem.aero.width_m;
        let deck = mem.kind == MemberKind::Deck;
        for (k, &node) in mem.nodes.iter().enumerate() {
            let z = model.frame.height(&model.nodes[node].position);
            let u = site.mean_speed(z, speed);
            let s = 0.5 * site.air_density * u * u * b * mem.interference_m[k];
            let f0 = if deck {
                [c.cd, -c.cl, b * c.cm]
            } else {
                [c.cd, 0.0, 0.0]
            };
            let f1 = if deck {
                [c.dcd, -c.dcl, b * c.dcm]
            } else {
                [0.0; 3]
            };
            for i in 0..m {
                let pi = [
                    phi[(3 * node, i)],
                    phi[(3 * node + 1, i)],
                    phi[(3 * node + 2, i)],
                ];
                let p0: f64 = (0..3).map(|d| pi[d] * f0[d]).sum();
                let p1: f64 = (0..3).map(|d| pi[d] * f1[d]).sum();
                q0[i] += s * p0;
                if p1 != 0.0 {
                    for j in 0..m {
                        a[(i, j)] += s * p1 * phi[(3 * node + 2, j)];
                    }
                }
            }
        }
    }
    (q0, a)
}

/// Ω² − A(U).
fn effective_stiffness(model: &Model, a: &DMatrix<f64>) -> DMatrix<f64> {
    let mut k = -a.clone();
    for i in 0..model.modes.len() {
        k[(i, i)] += model.modes.omega(i).powi(2);
    }
    k
}

/// Static modal coordinates at `speed` (Eq. 65 with the twist fed back); `None` past
/// divergence (singular or indefinite effective stiffness).
pub fn static_modal(model: &Model, site: &Site, speed: f64) -> Option<DVector<f64>> {
    let (q0, a) = static_system(model, site, speed);
    effective_stiffness(model, &a).lu().solve(&q0)
}

/// The thesis's sub-stepping iteration q ← Ω⁻²(Q₀ + A q), `iters` times from `q`.
pub fn fixed_point(
    model: &Model,
    site: &Site,
    speed: f64,
    q: &DVector<f64>,
    iters: usize,
) -> DVector<f64> {
    let (q0, a) = static_system(model, site, speed);
    let mut q = q.clone();
    for _ in 0..iters {
        let r = &q0 + &a * &q;
        q = DVector::from_fn(q0.len(), |i, _| r[i] / model.modes.omega(i).powi(2));
    }
    q
}

/// Divergence speed (reference speed, m/s) below `u_max`: the first zero of det(Ω² − A(U)),
/// located by a scan in 400 steps and bisection to 1e-8 relative; `None` if there is none.
pub fn divergence_speed(model: &Model, site: &Site, u_max: f64) -> Option<f64> {
    let det = |u: f64| {
        let (_, a) = static_system(model, site, u);
        effective_stiffness(model, &a).determinant()
    };
    let d0 = det(1e-3 * u_max);
    let steps = 400;
    let mut lo = 1e-3 * u_max;
    for k in 1..=steps {
        let u = u_max * k as f64 / steps as f64;
        if u <= lo {
            continue;
        }
        if det(u).signum() != d0.signum() {
            let mut hi = u;
            while hi - lo > 1e-8 * hi {
                let mid = 0.5 * (lo + hi);
                if det(mid).signum() == d0.signum() {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            return Some(0.5 * (lo + hi));
        }
        lo = u;
    }
    None
}
