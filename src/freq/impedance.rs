//! Modal aeroelastic matrices and the modal impedance of Eq. 52 with all 18 flutter
//! derivatives (Eq. 17-20).

use crate::aero::DerivativeSource;
use crate::structure::Model;
use crate::wind::Site;
use nalgebra::DMatrix;
use num_complex::Complex64;

/// Width of the speed buckets that group a member's nodes (relative).
pub const SPEED_BUCKET: f64 = 0.01;

/// One group of load nodes of a member that share a mean speed (within 1 %; the group's speed
/// is the loaded-length-weighted mean of its nodes', so the error is second order): its modal
/// shape products G^(rs)_ij = Σ_a l_a φ_ia,r φ_ja,s (r, s ∈ ξ, η, θ).
struct AeroGroup {
    member: usize,
    speed: f64,
    g: Vec<DMatrix<f64>>,
}

/// Self-excited forces of a case at one wind speed, projected on the modes.
pub struct Aeroelastic<'a> {
    model: &'a Model,
    rho: f64,
    groups: Vec<AeroGroup>,
}

impl<'a> Aeroelastic<'a> {
    /// Prepares the modal aeroelastic forces at reference speed `speed` (m/s). Members whose
    /// derivative source is `None` are left out.
    pub fn new(model: &'a Model, site: &Site, speed: f64) -> Self {
        let m = model.modes.len();
        let mut groups: Vec<AeroGroup> = Vec::new();
        let mut keys: Vec<(usize, i64)> = Vec::new();
        let mut weights: Vec<f64> = Vec::new();
        for (mi, mem) in model.members.iter().enumerate() {
            if mem.aero.derivatives == DerivativeSource::None {
                continue;
            }
            for (k, &node) in mem.nodes.iter().enumerate() {
                let z = model.frame.height(&model.nodes[node].position);
                let u = site.mean_speed(z, speed);
                let key = (mi, ((u / speed).ln() / SPEED_BUCKET).round() as i64);
                let gi = match keys.iter().position(|x| *x == key) {
                    Some(g) => g,
                    None => {
                        keys.push(key);
                        groups.push(AeroGroup {
                            member: mi,
                            speed: 0.0,
                            g: vec![DMatrix::zeros(m, m); 9],
                        });
                        weights.push(0.0);
                        groups.len() - 1
                    }
                };
                let l = mem.interference_m[k];
                groups[gi].speed += l * u;
                weights[gi] += l;
                let row = |d: usize| model.modes.shapes.row(3 * node + d);
                for r in 0..3 {
                    for s in 0..3 {
                        let (pr, ps) = (row(r), row(s));
                        let g = &mut groups[gi].g[3 * r + s];
                        for i in 0..m {
                            for j in 0..m {
                                g[(i, j)] += l * pr[i] * ps[j];
                            }
                        }
                    }
                }
            }
        }
        for (g, w) in groups.iter_mut().zip(&weights) {
            g.speed = if *w > 0.0 { g.speed / w } else { speed };
        }
        groups.retain(|g| g.speed > 0.0);
        Aeroelastic {
            model,
            rho: site.air_density,
            groups,
        }
    }

    /// Modal aeroelastic damping and stiffness Φᵀ C_Ae Φ and Φᵀ K_Ae Φ (Eq. 18-20, 52) at the
    /// circular frequency `omega` (rad/s), into `c` and `k` (M × M).
    pub fn matrices(&self, omega: f64, c: &mut DMatrix<f64>, k: &mut DMatrix<f64>) {
        c.fill(0.0);
        k.fill(0.0);
        for g in &self.groups {
            let sec = &self.model.members[g.member].aero;
            let kred = sec.width_m * omega.abs().max(1e-12) / g.speed;
            let d = sec.derivatives.at(kred);
            let (cm, km) = d.matrices(self.rho, sec.width_m, g.speed, kred);
            for r in 0..3 {
                for s in 0..3 {
                    // Contiguous slices, so that the loops vectorise (nalgebra's element
                    // iterator does not).
                    let gm = g.g[3 * r + s].as_slice();
                    if cm[r][s] != 0.0 {
                        for (x, y) in c.as_mut_slice().iter_mut().zip(gm) {
                            *x += cm[r][s] * y;
                        }
                    }
                    if km[r][s] != 0.0 {
                        for (x, y) in k.as_mut_slice().iter_mut().zip(gm) {
                            *x += km[r][s] * y;
                        }
                    }
                }
            }
        }
    }

    /// The modal impedance B̃_c(ω) = −ω² I + iω 2ζ_iω_i + Ω² − (iω C̃_Ae + K̃_Ae) (Eq. 52) for
    /// mass-normalised modes, into `out`; `c`, `k` are scratch (M × M).
    pub fn impedance(
        &self,
        omega: f64,
        out: &mut DMatrix<Complex64>,
        c: &mut DMatrix<f64>,
        k: &mut DMatrix<f64>,
    ) {
        self.matrices(omega, c, k);
        let modes = &self.model.modes;
        let m = modes.len();
        for i in 0..m {
            for j in 0..m {
                out[(i, j)] = Complex64::new(-k[(i, j)], -omega * c[(i, j)]);
            }
            let wi = modes.omega(i);
            out[(i, i)] +=
                Complex64::new(wi * wi - omega * omega, omega * 2.0 * modes.damping[i] * wi);
        }
    }
}
