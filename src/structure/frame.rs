//! The wind frame: which horizontal axis of the case's coordinates the mean wind blows along
//! and where the ground is, so that separations split into along-wind, lateral and vertical
//! parts (Eq. 44-45) and heights are measured from the ground (Eq. 22).

use crate::wind::Separation;

/// Orientation of the mean wind in the case's coordinate frame (z is always vertical, up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindFrame {
    /// Index (0 = x, 1 = y) of the horizontal axis along which the mean wind blows.
    pub along_axis: usize,
    /// z coordinate of the ground (or water) surface in m.
    pub ground_z_m: f64,
}

impl Default for WindFrame {
    fn default() -> Self {
        WindFrame {
            along_axis: 0,
            ground_z_m: 0.0,
        }
    }
}

impl WindFrame {
    /// Height in m above the ground of a point.
    pub fn height(&self, p: &[f64; 3]) -> f64 {
        p[2] - self.ground_z_m
    }

    /// Separation of two points split into along-wind, lateral and vertical parts (m).
    pub fn separation(&self, a: &[f64; 3], b: &[f64; 3]) -> Separation {
        let lateral = 1 - self.along_axis;
        Separation {
            dx: (b[self.along_axis] - a[self.along_axis]).abs(),
            dy: (b[lateral] - a[lateral]).abs(),
            dz: (b[2] - a[2]).abs(),
        }
    }

    /// Length in m of the segment a-b projected on the plane normal to the mean wind.
    pub fn projected_length(&self, a: &[f64; 3], b: &[f64; 3]) -> f64 {
        let s = self.separation(a, b);
        (s.dy * s.dy + s.dz * s.dz).sqrt()
    }
}
