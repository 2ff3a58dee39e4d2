//! Interference lengths: the length of member from which the distributed load is lumped to
//! each node (thesis, after Eq. 17; §5.1 for cables).

use super::frame::WindFrame;

/// Interference lengths of the nodes of a line-like member (deck or pylon) in m: each node
/// takes half of each adjacent segment, measured normal to the mean wind (the loaded length).
/// The end nodes take half a segment.
pub fn line_interference(points: &[[f64; 3]], frame: &WindFrame) -> Vec<f64> {
    let n = points.len();
    let mut l = vec![0.0; n];
    for i in 1..n {
        let seg = frame.projected_length(&points[i - 1], &points[i]);
        l[i - 1] += 0.5 * seg;
        l[i] += 0.5 * seg;
    }
    l
}

/// Interference lengths of a cable's two end nodes in m: half the cable's length projected
/// normal to the wind to each end, where its drag is lumped (thesis §5.1).
pub fn cable_interference(a: &[f64; 3], b: &[f64; 3], frame: &WindFrame) -> [f64; 2] {
    let half = 0.5 * frame.projected_length(a, b);
    [half, half]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_lengths_sum_to_the_member_length() {
        let f = WindFrame {
            along_axis: 1,
            ground_z_m: 0.0,
        };
        let pts: Vec<[f64; 3]> = [0.0, 10.0, 30.0, 60.0]
            .iter()
            .map(|x| [*x, 0.0, 20.0])
            .collect();
        let l = line_interference(&pts, &f);
        assert_eq!(l, vec![5.0, 15.0, 25.0, 15.0]);
        // Along-wind extent does not load a member: wind along x, member along x.
        let g = WindFrame {
            along_axis: 0,
            ground_z_m: 0.0,
        };
        assert_eq!(line_interference(&pts, &g).iter().sum::<f64>(), 0.0);
    }
}
