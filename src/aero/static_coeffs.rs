//! Static (steady) aerodynamic coefficients of a section and their use in the static and
//! buffeting loads (Eq. 21, 24-25).

/// Static coefficients in wind axes, referred to the member width B: drag C_D along the wind,
/// lift C_L positive **up**, moment C_M positive nose-up; slopes per radian of angle of attack.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StaticCoefficients {
    pub cd: f64,
    pub dcd: f64,
    pub cl: f64,
    pub dcl: f64,
    pub cm: f64,
    pub dcm: f64,
}

/// The thesis's global-axis coefficients (Eq. 21, 24): C_H along the wind, C_V positive **down**,
/// C_M nose-up, with their slopes with respect to the inclination α = w/Ū of the wind (Eq. 24).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GlobalCoefficients {
    pub ch: f64,
    pub cv: f64,
    pub cm: f64,
    pub dch: f64,
    pub dcv: f64,
    pub dcm: f64,
}

impl StaticCoefficients {
    /// Global-axis coefficients of Eq. 21 and 24.
    ///
    /// With the wind inclined upwards by α_w and the body twisted nose-up by θ, the section sees
    /// the angle of attack θ + α_w, and rotating drag and lift back to the horizontal and the
    /// downward vertical (SPEC-NOTES §1) gives
    /// C_H = C_D cos α_w − C_L sin α_w and C_V = −(C_L cos α_w + C_D sin α_w), so that at α_w = 0:
    /// dC_H/dα = C_D' − C_L, dC_V/dα = −(C_L' + C_D), dC_M/dα = C_M'.
    pub fn global(&self) -> GlobalCoefficients {
        GlobalCoefficients {
            ch: self.cd,
            cv: -self.cl,
            cm: self.cm,
            dch: self.dcd - self.cl,
            dcv: -(self.dcl + self.cd),
            dcm: self.dcm,
        }
    }

    /// Inverse of [`StaticCoefficients::global`]: wind-axis coefficients from the thesis's
    /// Table 3 form (C_H, C_V, C_M and their slopes of Eq. 24).
    pub fn from_global(g: GlobalCoefficients) -> Self {
        let cd = g.ch;
        let cl = -g.cv;
        StaticCoefficients {
            cd,
            dcd: g.dch + cl,
            cl,
            dcl: -g.dcv - cd,
            cm: g.cm,
            dcm: g.dcm,
        }
    }

    /// Coefficients at a static twist `theta_rad` (nose-up) added to the angle of attack, with
    /// the linear C(α) of §2.3.4 (after Eq. 65); the slopes are unchanged.
    pub fn at_twist(&self, theta_rad: f64) -> Self {
        StaticCoefficients {
            cd: self.cd + self.dcd * theta_rad,
            cl: self.cl + self.dcl * theta_rad,
            cm: self.cm + self.dcm * theta_rad,
            ..*self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn global_round_trip_and_signs() {
        let s = StaticCoefficients {
            cd: 0.08,
            dcd: 0.3,
            cl: 0.1,
            dcl: 4.4,
            cm: 0.03,
            dcm: 1.2,
        };
        let g = s.global();
        assert_eq!(g.cv, -0.1);
        assert!((g.dcv + 4.48).abs() < 1e-12);
        let back = StaticCoefficients::from_global(g);
        assert!((back.dcd - s.dcd).abs() < 1e-15 && (back.dcl - s.dcl).abs() < 1e-15);
    }

    #[test]
    fn slopes_match_finite_differences_of_the_rotation() {
        let s = StaticCoefficients {
            cd: 0.08,
            dcd: 0.3,
            cl: 0.1,
            dcl: 4.4,
            cm: 0.03,
            dcm: 1.2,
        };
        let ch = |a: f64| (s.cd + s.dcd * a) * a.cos() - (s.cl + s.dcl * a) * a.sin();
        let cv = |a: f64| -((s.cl + s.dcl * a) * a.cos() + (s.cd + s.dcd * a) * a.sin());
        let h = 1e-6;
        let g = s.global();
        assert!(((ch(h) - ch(-h)) / (2.0 * h) - g.dch).abs() < 1e-8);
        assert!(((cv(h) - cv(-h)) / (2.0 * h) - g.dcv).abs() < 1e-8);
    }
}
