//! A rigid section model on springs in the wind tunnel (thesis §3.1, Table 1): its
//! vortex-induced response (harmonic Eq. 67-68; band-limited white noise Eq. 79-84) and its
//! signature-turbulence response (Eq. 92-94), against flow speed.

use super::band::{band_ratio, bandwidth, bandwidth_at_rest, peak_factor};
use super::fixed_point::{solve, FixedPoint};
use crate::aero::vortex::VivSection;
use crate::stats::peak_factor as davenport_peak_factor;
use crate::structure::lumping::j_self;
use serde::Serialize;
use std::f64::consts::PI;

/// The section model (thesis Table 1; per unit length). Pairs are (heave η, torsion θ).
#[derive(Clone, Debug)]
pub struct SectionModel {
    pub width_m: f64,
    pub mass_kg_m: f64,
    pub inertia_kg_m2_m: f64,
    pub frequency_hz: [f64; 2],
    pub damping: [f64; 2],
    pub length_m: f64,
    pub air_density: f64,
    /// Turbulence intensity of the tunnel flow (0 = smooth).
    pub iu: f64,
    /// Record length for the broad-band peak factor g_max (Eq. 63 with ν = n), s.
    pub record_s: f64,
    pub section: VivSection,
}

impl SectionModel {
    /// The Kärkinen section model of Table 1 in smooth flow with the Table 3 / Eq. 117-118
    /// section data, 33 s records (the thesis's Fig. 20).
    pub fn karkinen() -> Self {
        SectionModel {
            width_m: 0.530,
            mass_kg_m: 27.0,
            inertia_kg_m2_m: 0.799,
            frequency_hz: [8.2199, 12.948],
            damping: [0.0014, 0.0018],
            length_m: 1.4,
            air_density: 1.25,
            iu: 0.0,
            record_s: 33.0,
            section: VivSection::karkinen(0.094),
        }
    }

    /// The mass parameter ρh²/m (heave) or ρh⁴/J (torsion).
    pub fn mass_ratio(&self, dof: usize) -> f64 {
        let h = self.section.height_m;
        if dof == 0 {
            self.air_density * h * h / self.mass_kg_m
        } else {
            self.air_density * h.powi(4) / self.inertia_kg_m2_m
        }
    }

    /// Reduced velocity U/(h n) of DOF `dof` at flow speed `u` (m/s).
    pub fn reduced_velocity(&self, dof: usize, u: f64) -> f64 {
        u / (self.section.height_m * self.frequency_hz[dof])
    }

    /// The response to a harmonic load of RMS coefficient C̃ (Eq. 68): σ_η/h or σ_θ (rad).
    pub fn harmonic(&self, dof: usize, u: f64) -> f64 {
        let ur = self.reduced_velocity(dof, u);
        let c = self.section.c_rms[dof].at(ur);
        self.mass_ratio(dof) * ur * ur * c / (16.0 * PI * PI * self.damping[dof])
    }

    /// The band-limited white-noise response (Eq. 80) for a given bandwidth δ: σ_η/h or σ_θ.
    pub fn band_limited(&self, dof: usize, u: f64, delta: f64) -> f64 {
        let ur = self.reduced_velocity(dof, u);
        let c = self.section.c_rms[dof].at(ur);
        let z = self.damping[dof];
        let var = (self.mass_ratio(dof) * ur * ur).powi(2) * band_ratio(delta, z) * c * c
            / (64.0 * PI.powi(4));
        var.sqrt()
    }

    /// The at-rest bandwidth δ_St of DOF `dof` in this flow (Eq. 76-77).
    pub fn delta_at_rest(&self, dof: usize) -> f64 {
        let s = &self.section;
        let iu = if s.turbulence_reduction { self.iu } else { 0.0 };
        bandwidth_at_rest(s.delta0[dof], s.k_u[dof], iu)
    }

    /// Vortex-induced response with the amplitude-dependent bandwidth (Eq. 78, 80), solved by
    /// fixed-point iteration on σ (σ_η/h or σ_θ), on the section's [`super::Branch`]; the
    /// bandwidth at the solution.
    pub fn vortex(&self, dof: usize, u: f64) -> (FixedPoint, f64) {
        let s = &self.section;
        let st = self.delta_at_rest(dof);
        let delta = |sig: f64| bandwidth(sig, s.sigma_cr[dof], st, s.delta_min[dof], s.gamma[dof]);
        let mut fp = solve(
            |sig| self.band_limited(dof, u, delta(sig)),
            s.sigma_cr[dof],
            1e-9,
            2000,
        );
        fp.sigma = fp.on_branch(s.branch == crate::aero::vortex::Branch::Upper);
        let d = delta(fp.sigma);
        (fp, d)
    }

    /// Coherence reduction factor J = J_AA of the model length for the signature turbulence
    /// (Eq. 92 with app. A, exponential decay c_s n/U per metre).
    pub fn coherence_reduction(&self, dof: usize, u: f64) -> f64 {
        j_self(self.section.c_s * self.frequency_hz[dof] / u, self.length_m)
    }

    /// Signature-turbulence response (Eq. 92): σ_η/h or σ_θ, resonant approximation.
    pub fn signature(&self, dof: usize, u: f64) -> f64 {
        let ur = self.reduced_velocity(dof, u);
        let st = self.section.signature[dof].at(ur);
        let var = (self.mass_ratio(dof) * ur * ur).powi(2) * st * self.coherence_reduction(dof, u)
            / (256.0 * PI.powi(3) * self.damping[dof]);
        var.sqrt()
    }

    /// The broad-band peak factor g_max: Eq. 63 with ν = n over the record.
    pub fn g_max(&self, dof: usize) -> f64 {
        davenport_peak_factor(self.frequency_hz[dof], self.record_s)
    }

    /// All responses at one flow speed.
    pub fn at(&self, u: f64) -> SectionPoint {
        let one = |dof: usize| {
            let (fp, delta) = self.vortex(dof, u);
            let z = self.damping[dof];
            SectionDof {
                reduced_velocity: self.reduced_velocity(dof, u),
                c_rms: self.section.c_rms[dof].at(self.reduced_velocity(dof, u)),
                harmonic: self.harmonic(dof, u),
                vortex: fp.sigma,
                bandwidth: delta,
                vortex_peak_factor: peak_factor(delta, z, self.g_max(dof)),
                iterations: fp.iterations,
                converged: fp.converged,
                solutions: fp.stable_solutions.clone(),
                signature_spectrum: self.section.signature[dof].at(self.reduced_velocity(dof, u)),
                signature: self.signature(dof, u),
                signature_peak_factor: self.g_max(dof),
            }
        };
        SectionPoint {
            speed_m_s: u,
            heave: one(0),
            torsion: one(1),
        }
    }
}

/// Responses of one DOF at one flow speed: σ_η/h (heave) or σ_θ in rad (torsion).
#[derive(Clone, Debug, Serialize)]
pub struct SectionDof {
    pub reduced_velocity: f64,
    /// C̃ at this reduced velocity (Eq. 117).
    pub c_rms: f64,
    /// Harmonic response, Eq. 68.
    pub harmonic: f64,
    /// Band-limited, amplitude-dependent response, Eq. 78-80.
    pub vortex: f64,
    /// Bandwidth δ at the solution (Eq. 78).
    pub bandwidth: f64,
    /// Eq. 84.
    pub vortex_peak_factor: f64,
    pub iterations: usize,
    pub converged: bool,
    /// Every stable solution of the fixed point (more than one: the amplitude law allows two).
    pub solutions: Vec<f64>,
    /// S̃ (Eq. 93, 118).
    pub signature_spectrum: f64,
    /// Eq. 92.
    pub signature: f64,
    pub signature_peak_factor: f64,
}

/// Responses at one flow speed.
#[derive(Clone, Debug, Serialize)]
pub struct SectionPoint {
    pub speed_m_s: f64,
    pub heave: SectionDof,
    pub torsion: SectionDof,
}
