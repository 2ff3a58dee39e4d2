//! Modal aeroelastic matrices and the modal impedance of Eq. 52 with all 18 flutter
//! derivatives (Eq. 17-20).

use crate::aero::DerivativeSource;
use crate::structure::Model;
use crate::wind::Site;
use nalgebra::DMatrix;
use num_complex::Complex64;
use std::sync::Arc;

/// Width of the speed buckets that group a member's nodes (relative).
pub const SPEED_BUCKET: f64 = 0.01;

/// One group of load nodes of a member that share a mean speed (within 1 %; the group's speed
/// is the loaded-length-weighted mean of its nodes', so the error is second order): its modal
/// shape products G^(rs)_ij = Σ_a l_a φ_ia,r φ_ja,s (r, s ∈ ξ, η, θ), shared between speeds
/// whose grouping is the same.
#[derive(Clone)]
struct AeroGroup {
    member: usize,
    speed: f64,
    g: Arc<Vec<DMatrix<f64>>>,
}

/// Self-excited forces of a case at one wind speed, projected on the modes.
#[derive(Clone)]
pub struct Aeroelastic<'a> {
    model: &'a Model,
    rho: f64,
    groups: Vec<AeroGroup>,
    /// The group key (member, speed bucket) of every loaded node, in member-node order.
    keys: Vec<(usize, i64)>,
}

/// The loaded nodes of `model` with their member, member-local index, group key and mean
/// speed (m/s) at reference speed `speed`.
fn loaded_nodes(model: &Model, site: &Site, speed: f64) -> Vec<(usize, usize, (usize, i64), f64)> {
    let mut out = Vec::new();
    for (mi, mem) in model.members.iter().enumerate() {
        if mem.aero.derivatives == DerivativeSource::None {
            continue;
        }
        for (k, &node) in mem.nodes.iter().enumerate() {
            let z = model.frame.height(&model.nodes[node].position);
            let u = site.mean_speed(z, speed);
            let key = (mi, ((u / speed).ln() / SPEED_BUCKET).round() as i64);
            out.push((mi, k, key, u));
        }
    }
    out
}

impl<'a> Aeroelastic<'a> {
    /// Prepares the modal aeroelastic forces at reference speed `speed` (m/s). Members whose
    /// derivative source is `None` are left out.
    pub fn new(model: &'a Model, site: &Site, speed: f64) -> Self {
        let m = model.modes.len();
        let nodes = loaded_nodes(model, site, speed);
        let mut group_keys: Vec<(usize, i64)> = Vec::new();
        let mut products: Vec<Vec<DMatrix<f64>>> = Vec::new();
        for &(mi, k, key, _) in &nodes {
            let gi = match group_keys.iter().position(|x| *x == key) {
                Some(g) => g,
                None => {
                    group_keys.push(key);
                    products.push(vec![DMatrix::zeros(m, m); 9]);
                    products.len() - 1
                }
            };
            let mem = &model.members[mi];
            let (l, node) = (mem.interference_m[k], mem.nodes[k]);
            let row = |d: usize| model.modes.shapes.row(3 * node + d);
            for r in 0..3 {
                for s in 0..3 {
                    let (pr, ps) = (row(r), row(s));
                    let g = &mut products[gi][3 * r + s];
                    for i in 0..m {
                        for j in 0..m {
                            g[(i, j)] += l * pr[i] * ps[j];
                        }
                    }
                }
            }
        }
        let groups = group_keys
            .iter()
            .zip(products)
            .map(|(key, g)| AeroGroup {
                member: key.0,
                speed: 0.0,
                g: Arc::new(g),
            })
            .collect();
        let mut out = Aeroelastic {
            model,
            rho: site.air_density,
            groups,
            keys: nodes.iter().map(|x| x.2).collect(),
        };
        out.set_group_speeds(&nodes, speed);
        out
    }

    /// The same forces at another reference speed `speed` (m/s): the modal shape products are
    /// shared when every loaded node stays in its speed group (always on a uniform profile),
    /// else built anew ([`Aeroelastic::new`]). The result equals `new` at `speed` either way.
    pub fn at_speed(&self, site: &Site, speed: f64) -> Aeroelastic<'a> {
        let nodes = loaded_nodes(self.model, site, speed);
        if nodes.len() != self.keys.len() || nodes.iter().zip(&self.keys).any(|(n, k)| n.2 != *k) {
            return Aeroelastic::new(self.model, site, speed);
        }
        let mut out = self.clone();
        out.rho = site.air_density;
        out.set_group_speeds(&nodes, speed);
        out
    }

    /// Each group's speed: the loaded-length-weighted mean of its nodes' mean speeds (a group
    /// without speed adds no forces).
    fn set_group_speeds(&mut self, nodes: &[(usize, usize, (usize, i64), f64)], speed: f64) {
        let mut keys: Vec<(usize, i64)> = Vec::new();
        let mut sums: Vec<(f64, f64)> = Vec::new();
        for &(mi, k, key, u) in nodes {
            let gi = match keys.iter().position(|x| *x == key) {
                Some(g) => g,
                None => {
                    keys.push(key);
                    sums.push((0.0, 0.0));
                    keys.len() - 1
                }
            };
            let l = self.model.members[mi].interference_m[k];
            sums[gi].0 += l * u;
            sums[gi].1 += l;
        }
        for (g, (lu, l)) in self.groups.iter_mut().zip(&sums) {
            g.speed = if *l > 0.0 { lu / l } else { speed };
        }
    }

    /// The number of node groups (one member, one band of [`SPEED_BUCKET`] in mean speed).
    pub fn group_count(&self) -> usize {
        self.groups.len()
    }

    /// Group `g`'s member (index into the model's members) and mean speed (m/s; zero for a
    /// group that adds no forces).
    pub fn group(&self, g: usize) -> (usize, f64) {
        (self.groups[g].member, self.groups[g].speed)
    }

    /// Group `g`'s share of [`Aeroelastic::matrices`] at `omega` (rad/s), into `c` and `k`.
    pub fn group_matrices(&self, g: usize, omega: f64, c: &mut DMatrix<f64>, k: &mut DMatrix<f64>) {
        c.as_mut_slice().fill(0.0);
        k.as_mut_slice().fill(0.0);
        self.add_group(&self.groups[g], omega, c, k);
    }

    fn add_group(&self, g: &AeroGroup, omega: f64, c: &mut DMatrix<f64>, k: &mut DMatrix<f64>) {
        if g.speed <= 0.0 {
            return;
        }
        let sec = &self.model.members[g.member].aero;
        let kred = sec.width_m * omega.abs().max(1e-12) / g.speed;
        let d = sec.derivatives.at(kred);
        let (cm, km) = d.matrices(self.rho, sec.width_m, g.speed, kred);
        let cf: [f64; 9] = std::array::from_fn(|rs| cm[rs / 3][rs % 3]);
        let kf: [f64; 9] = std::array::from_fn(|rs| km[rs / 3][rs % 3]);
        let gm: [&[f64]; 9] = std::array::from_fn(|rs| g.g[rs].as_slice());
        accumulate(c.as_mut_slice(), &cf, &gm);
        accumulate(k.as_mut_slice(), &kf, &gm);
    }

    /// Modal aeroelastic damping and stiffness Φᵀ C_Ae Φ and Φᵀ K_Ae Φ (Eq. 18-20, 52) at the
    /// circular frequency `omega` (rad/s), into `c` and `k` (M × M).
    pub fn matrices(&self, omega: f64, c: &mut DMatrix<f64>, k: &mut DMatrix<f64>) {
        c.as_mut_slice().fill(0.0);
        k.as_mut_slice().fill(0.0);
        for g in &self.groups {
            self.add_group(g, omega, c, k);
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

/// out += Σ_rs f[rs] · g[rs] over the entries (one pass, each product read once; compiled
/// for AVX-512 or AVX2 + FMA where the processor has them).
fn accumulate(out: &mut [f64], f: &[f64; 9], g: &[&[f64]; 9]) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx512f") {
        // SAFETY: the feature this function is compiled for was detected just above.
        return unsafe { accumulate_avx512(out, f, g) };
    }
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        // SAFETY: the features this function is compiled for were detected just above.
        return unsafe { accumulate_avx2(out, f, g) };
    }
    accumulate_portable(out, f, g)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn accumulate_avx512(out: &mut [f64], f: &[f64; 9], g: &[&[f64]; 9]) {
    accumulate_portable(out, f, g)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn accumulate_avx2(out: &mut [f64], f: &[f64; 9], g: &[&[f64]; 9]) {
    accumulate_portable(out, f, g)
}

#[inline(always)]
fn accumulate_portable(out: &mut [f64], f: &[f64; 9], g: &[&[f64]; 9]) {
    let n = out.len();
    let g: [&[f64]; 9] = std::array::from_fn(|r| &g[r][..n]);
    for e in 0..n {
        let mut v = out[e];
        for r in 0..9 {
            v += f[r] * g[r][e];
        }
        out[e] = v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::DerivativeSource;
    use std::path::Path;

    /// Φᵀ C_Ae Φ and Φᵀ K_Ae Φ (Eq. 18-20, 52) by the shape products against the plain sum over
    /// the loaded nodes, Σ_a l_a Σ_rs c_rs φ_ia,r φ_ja,s, on the uniform-wind 12-mode model
    /// (every node at the reference speed), at frequencies inside and beyond the table.
    #[test]
    fn modal_aeroelastic_matrices_equal_the_sum_over_the_nodes() {
        let c = crate::case::load(Path::new("data/suspension-12-modes/uniform.toml")).unwrap();
        let (model, site) = (&c.model, &c.site);
        let m = model.modes.len();
        let u = 45.0;
        let aero = Aeroelastic::new(model, site, u);
        let (mut cm, mut km) = (DMatrix::zeros(m, m), DMatrix::zeros(m, m));
        for omega in [0.2, 1.1, 2.5, 9.0] {
            aero.matrices(omega, &mut cm, &mut km);
            let (mut cd, mut kd) = (DMatrix::<f64>::zeros(m, m), DMatrix::<f64>::zeros(m, m));
            for mem in &model.members {
                if mem.aero.derivatives == DerivativeSource::None {
                    continue;
                }
                let ua =
                    site.mean_speed(model.frame.height(&model.nodes[mem.nodes[0]].position), u);
                let b = mem.aero.width_m;
                let kred = b * omega / ua;
                let (cs, ks) =
                    mem.aero
                        .derivatives
                        .at(kred)
                        .matrices(site.air_density, b, ua, kred);
                for (a, &node) in mem.nodes.iter().enumerate() {
                    let l = mem.interference_m[a];
                    let phi = |i: usize, r: usize| model.modes.shapes[(3 * node + r, i)];
                    for i in 0..m {
                        for j in 0..m {
                            for r in 0..3 {
                                for s in 0..3 {
                                    let p = l * phi(i, r) * phi(j, s);
                                    cd[(i, j)] += cs[r][s] * p;
                                    kd[(i, j)] += ks[r][s] * p;
                                }
                            }
                        }
                    }
                }
            }
            for (got, want) in [(&cm, &cd), (&km, &kd)] {
                let scale = want.norm();
                assert!(scale > 0.0);
                assert!(
                    (got - want).norm() <= 1e-12 * scale,
                    "ω = {omega}: {:e} of {scale:e}",
                    (got - want).norm()
                );
            }
        }
    }
}
