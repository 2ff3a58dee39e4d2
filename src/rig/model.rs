//! The rig's data (thesis Table 1) and its spring layout (§4.1.1).

use crate::aero::DerivativeSource;
use std::f64::consts::PI;

/// A section model on springs, per unit length unless stated. Pairs are (heave η, torsion θ);
/// η is positive down and θ nose-up (SPEC-NOTES §1), the wind blows along +x.
#[derive(Clone, Debug)]
pub struct Rig {
    /// Model length (span), m.
    pub length_m: f64,
    /// Deck width B and height h, m.
    pub width_m: f64,
    pub height_m: f64,
    /// Mass m (kg/m) and mass moment of inertia J (kg m²/m) about the centre of gravity.
    pub mass_kg_m: f64,
    pub inertia_kg_m2_m: f64,
    /// Still-air natural frequencies, Hz, and damping ratios.
    pub frequency_hz: [f64; 2],
    pub damping: [f64; 2],
    pub air_density: f64,
    /// Inclination of the springs from the vertical, rad, and their length, m.
    pub spring_angle_rad: f64,
    pub spring_length_m: f64,
    /// Trigger: the leeward edge is lifted by this much and released from rest, m (Table 2:
    /// 2-4 mm).
    pub trigger_lift_m: f64,
    /// Self-excited forces.
    pub derivatives: DerivativeSource,
    /// When set, the self-excited forces come from this rational-function approximation of
    /// the derivatives (`time::rfa`) instead of `derivatives` itself.
    pub rational_fit: Option<crate::time::rfa::Rfa>,
}

/// One spring: body attachment point (x, y) in the section plane, at span position z, and the
/// fixed anchor; stiffness in N/m.
#[derive(Clone, Copy, Debug)]
pub struct Spring {
    pub body_point: [f64; 3],
    pub anchor: [f64; 3],
    pub stiffness_n_m: f64,
}

impl Rig {
    /// The Kärkinen section model of thesis Table 1 (measured column): L 1.4 m, B 0.530 m,
    /// h 0.094 m, m 27.0 kg/m, J 0.799 kg m²/m, n 8.2199 / 12.948 Hz, ζ 0.0014 / 0.0018, with
    /// flat-plate derivatives (with apparent mass), springs at 30° and 0.4 m long, a 3 mm lift.
    pub fn karkinen() -> Self {
        Rig {
            length_m: 1.4,
            width_m: 0.530,
            height_m: 0.094,
            mass_kg_m: 27.0,
            inertia_kg_m2_m: 0.799,
            frequency_hz: [8.2199, 12.948],
            damping: [0.0014, 0.0018],
            air_density: 1.25,
            spring_angle_rad: 30f64.to_radians(),
            spring_length_m: 0.4,
            trigger_lift_m: 0.003,
            derivatives: DerivativeSource::FlatPlate(crate::aero::ApparentMass::Full),
            rational_fit: None,
        }
    }

    pub fn omega(&self, dof: usize) -> f64 {
        2.0 * PI * self.frequency_hz[dof]
    }

    /// Total mass (kg) and inertia (kg m²) of the model.
    pub fn total_mass(&self) -> f64 {
        self.mass_kg_m * self.length_m
    }
    pub fn total_inertia(&self) -> f64 {
        self.inertia_kg_m2_m * self.length_m
    }

    /// Lateral offset a of the spring attachments from the centre of gravity: with four springs
    /// per end, two at +a and two at −a, one up and one down at each, every spring of stiffness
    /// k at angle β from the vertical gives vertical stiffness k cos²β and torsional stiffness
    /// k a² cos²β about the centre, so K_θ/K_η = a² = J ω_θ²/(m ω_η²). The layout is symmetric
    /// about the centre of gravity, so the elastic centre is there too.
    pub fn spring_offset_m(&self) -> f64 {
        (self.inertia_kg_m2_m * self.omega(1).powi(2) / (self.mass_kg_m * self.omega(0).powi(2)))
            .sqrt()
    }

    /// The eight springs (4 per end): stiffness k = m L ω_η²/(8 cos²β), unstressed at rest.
    pub fn springs(&self) -> Vec<Spring> {
        let a = self.spring_offset_m();
        let (s, c) = self.spring_angle_rad.sin_cos();
        let k = self.total_mass() * self.omega(0).powi(2) / (8.0 * c * c);
        let l = self.spring_length_m;
        let mut out = Vec::with_capacity(8);
        for z in [-0.5 * self.length_m, 0.5 * self.length_m] {
            for side in [-1.0, 1.0] {
                for up in [-1.0, 1.0] {
                    out.push(Spring {
                        body_point: [side * a, 0.0, z],
                        anchor: [side * (a + l * s), up * l * c, z],
                        stiffness_n_m: k,
                    });
                }
            }
        }
        out
    }

    /// The trigger's initial state (η, θ): the leeward edge (x = +B/2) lifted by `lift`, the
    /// windward edge where it was: η + (B/2)θ = −lift, η − (B/2)θ = 0.
    pub fn trigger_state(&self) -> [f64; 2] {
        let d = self.trigger_lift_m;
        [-0.5 * d, -d / self.width_m]
    }
}
