//! Logarithmic mean-wind profile with the Coriolis term (thesis Eq. 22-23).

/// Von Kármán's constant κ used in Eq. 22-23.
pub const VON_KARMAN: f64 = 0.4;
/// Angular velocity of the Earth Ω_E in rad/s (thesis, after Eq. 22).
pub const EARTH_ROTATION_RAD_S: f64 = 72.9e-6;

/// Coriolis parameter f_C = 2 Ω_E sin |φ| in 1/s (Eq. 22), latitude φ in degrees (south
/// negative: the boundary layer depends on its magnitude only).
pub fn coriolis_parameter(latitude_deg: f64) -> f64 {
    2.0 * EARTH_ROTATION_RAD_S * latitude_deg.abs().to_radians().sin()
}

/// Friction velocity u* in m/s from the mean speed `speed_m_s` at height `height_m` (Eq. 23,
/// written for any reference height: Eq. 22 is linear in u*, so
/// u* = κ (U − 34.5 f_C z/κ) / ln(z/z0)).
pub fn friction_velocity(speed_m_s: f64, height_m: f64, z0_m: f64, coriolis: f64) -> f64 {
    VON_KARMAN * (speed_m_s - 34.5 * coriolis * height_m / VON_KARMAN) / (height_m / z0_m).ln()
}

/// Mean wind speed Ū(z) in m/s at height `height_m` (Eq. 22).
pub fn mean_speed(ustar: f64, height_m: f64, z0_m: f64, coriolis: f64) -> f64 {
    ustar / VON_KARMAN * ((height_m / z0_m).ln() + 34.5 * coriolis * height_m / ustar)
}

/// Boundary-layer height h_B = u*/(6 f_C) in m (Eq. 46; SPEC-NOTES §4).
pub fn boundary_layer_height(ustar: f64, coriolis: f64) -> f64 {
    ustar / (6.0 * coriolis)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn friction_velocity_inverts_the_profile() {
        let f = coriolis_parameter(62.1);
        let us = friction_velocity(15.0, 20.0, 0.05, f);
        assert!((mean_speed(us, 20.0, 0.05, f) - 15.0).abs() < 1e-12);
        // Eq. 23 at the 10 m reference height, written out.
        let u10 = 12.0;
        let eq23 = VON_KARMAN / (10.0f64 / 0.05).ln() * (u10 - 34.5 * f * 10.0 / VON_KARMAN);
        assert!((friction_velocity(u10, 10.0, 0.05, f) - eq23).abs() < 1e-14);
    }

    #[test]
    fn coriolis_at_the_pole_is_twice_omega() {
        assert!((coriolis_parameter(90.0) - 2.0 * EARTH_ROTATION_RAD_S).abs() < 1e-18);
    }
}
