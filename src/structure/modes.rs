//! Natural modes: frequencies, damping ratios and mass-normalised shapes (thesis Eq. 49-50).

use super::member::Member;
use nalgebra::DMatrix;

/// How the modal mass of each stored shape is known.
#[derive(Clone, Debug, PartialEq)]
pub enum ModalMass {
    /// Given per mode for the shapes as stored (kg, or kg m² for a rotation-dominated shape).
    Given(Vec<f64>),
    /// The stored shapes are already mass-normalised.
    MassNormalised,
    /// Computed from the members' mass and inertia per length and interference lengths:
    /// M_i = Σ l (m ξ² + m η² + J θ²).
    FromMembers,
}

/// The modes used in the analysis, with shapes normalised to unit modal mass (Eq. 50 ff.).
#[derive(Clone, Debug)]
pub struct Modes {
    /// Natural frequencies n_i in Hz.
    pub frequencies_hz: Vec<f64>,
    /// Mechanical damping ratios ζ_i.
    pub damping: Vec<f64>,
    /// Mass-normalised shapes, rows `3·node + dof` (ξ, η, θ), one column per mode.
    pub shapes: DMatrix<f64>,
    /// The modal masses of the shapes as they were read.
    pub modal_masses_as_read: Vec<f64>,
}

impl Modes {
    /// Number of modes.
    pub fn len(&self) -> usize {
        self.frequencies_hz.len()
    }

    /// Whether there are no modes.
    pub fn is_empty(&self) -> bool {
        self.frequencies_hz.is_empty()
    }

    /// Circular natural frequency ω_i in rad/s.
    pub fn omega(&self, i: usize) -> f64 {
        2.0 * std::f64::consts::PI * self.frequencies_hz[i]
    }

    /// The DOF (0 = ξ, 1 = η, 2 = θ) with the largest mass-weighted share in mode `i`, given
    /// the per-node mass and inertia weights `w` (rows as in `shapes`).
    pub fn dominant_dof(&self, i: usize, w: &[f64]) -> usize {
        let mut e = [0.0; 3];
        for (r, v) in self.shapes.column(i).iter().enumerate() {
            e[r % 3] += w[r] * v * v;
        }
        (0..3).max_by(|a, b| e[*a].total_cmp(&e[*b])).unwrap_or(0)
    }
}

/// Per-DOF mass weights `l·m` (ξ, η) and `l·J` (θ) of the members, rows `3·node + dof`.
pub fn member_mass_weights(members: &[Member], n_nodes: usize) -> Vec<f64> {
    let mut w = vec![0.0; 3 * n_nodes];
    for m in members {
        for (k, &node) in m.nodes.iter().enumerate() {
            let l = m.interference_m[k];
            let mass = m.mass_kg_m.unwrap_or(0.0);
            let inertia = m.inertia_kg_m2_m.unwrap_or(0.0);
            w[3 * node] += l * mass;
            w[3 * node + 1] += l * mass;
            w[3 * node + 2] += l * inertia;
        }
    }
    w
}

/// Modal mass Σ w φ² of a shape column with the weights of [`member_mass_weights`].
pub fn modal_mass(shape: &[f64], weights: &[f64]) -> f64 {
    shape.iter().zip(weights).map(|(p, w)| w * p * p).sum()
}

/// Normalises the columns of `shapes` to unit modal mass: φ̂ = φ/√M (Eq. 50 ff.). The result
/// does not change when a stored shape and its modal mass are scaled consistently.
pub fn mass_normalise(shapes: &DMatrix<f64>, modal_masses: &[f64]) -> DMatrix<f64> {
    let mut out = shapes.clone();
    for (j, m) in modal_masses.iter().enumerate() {
        let s = 1.0 / m.sqrt();
        out.column_mut(j).scale_mut(s);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scaling_a_shape_with_its_mass_changes_nothing() {
        let phi = DMatrix::from_column_slice(6, 1, &[0.0, 1.0, 0.1, 0.0, 0.5, -0.2]);
        let w = [2.0, 2.0, 0.3, 2.0, 2.0, 0.3];
        let m = modal_mass(phi.as_slice(), &w);
        let a = mass_normalise(&phi, &[m]);
        for scale in [-3.0, 1e-4, 250.0] {
            let s = &phi * scale;
            let b = mass_normalise(&s, &[modal_mass(s.as_slice(), &w)]);
            // The sign of the shape is arbitrary; its magnitude is not.
            assert!((a.abs() - b.abs()).abs().max() < 1e-14);
        }
        assert!((modal_mass(a.as_slice(), &w) - 1.0).abs() < 1e-14);
    }
}
