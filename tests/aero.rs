//! Section aerodynamics against closed forms and the thesis's statements.

use spanwind::aero::derivatives::flat_plate;
use spanwind::aero::*;
use std::f64::consts::PI;

#[test]
fn analytical_admittance_reduces_the_load_40_to_60_percent_at_resonance() {
    // Thesis §2.2.3 (Fig. 5): in the resonance range of long-span bridges in strong winds the
    // analytical admittance reduces the load by 40-60 %, and the u-reduction is much smaller
    // than the w-reduction. We read that range as U/(nB) from 10 to 20 (e.g. 35 m/s, 0.15 Hz,
    // B = 15-23 m).
    for vr in [10.0, 12.5, 15.0, 17.5, 20.0] {
        let k = PI / vr; // k = bω/U = π/(U/(nB))
        let w = 1.0 - sears(k).norm_sqr();
        let u = 1.0 - horlock(k).norm_sqr();
        assert!((0.40..=0.61).contains(&w), "U/(nB) = {vr}: w-reduction {w}");
        assert!(u < 0.75 * w, "U/(nB) = {vr}: u {u} vs w {w}");
    }
}

#[test]
fn davenport_admittance_limits() {
    let a = Admittance::Davenport { decay: 8.0 };
    assert!((a.at(1e-8).re - 1.0).abs() < 1e-6);
    // Large λ: |Θ|² → 2/λ.
    let k = 200.0;
    let lam = 8.0 * k / (2.0 * PI);
    assert!((a.at(k).norm_sqr() * lam / 2.0 - 1.0).abs() < 0.02);
}

#[test]
fn flat_plate_matrices_follow_eq_19_20() {
    // Eq. 19-20: c_22 = qBK H1*/U, k_33 = q K² B² A3* per unit length.
    let d = flat_plate(0.8, ApparentMass::Full);
    let (rho, b, u, k) = (1.25, 30.0, 40.0, 0.8);
    let (c, kk) = d.matrices(rho, b, u, k);
    let q = 0.5 * rho * u * u;
    assert!((c[1][1] - q * b * k * d.h[0] / u).abs() < 1e-9);
    assert!((kk[2][2] - q * k * k * b * b * d.a[2]).abs() < 1e-6);
    assert!((kk[1][2] - q * k * k * b * d.h[2]).abs() < 1e-9);
}

#[test]
fn table_derivatives_hold_the_end_values_when_asked() {
    use spanwind::aero::{DerivativeTable, Extrapolation};
    let x = vec![2.0, 4.0];
    let mut cols = vec![vec![0.0, 0.0]; 18];
    cols[6] = vec![-1.0, -3.0]; // H1
    let src = DerivativeSource::Table(
        DerivativeTable::new(Table1d::new(x, cols).unwrap())
            .with_extrapolation(Extrapolation::Hold),
    );
    let at = |vr: f64| src.at(2.0 * PI / vr).h[0];
    assert!((at(3.0) + 2.0).abs() < 1e-12);
    assert_eq!(at(10.0), -3.0);
    assert_eq!(at(1.0), -1.0);
}

#[test]
fn tables_extrapolate_quasi_steadily_by_default() {
    // Closed form: outside [2, 4] the per-unit coefficients K·X* (damping group), K²·X*
    // (H3*, A3*, P3*) of the end row are held, the other six derivatives are held.
    use spanwind::aero::DerivativeTable;
    let x = vec![2.0, 4.0];
    let cols: Vec<Vec<f64>> = (0..18)
        .map(|c| vec![1.0 + c as f64, 2.0 + c as f64])
        .collect();
    let src = DerivativeSource::Table(DerivativeTable::new(Table1d::new(x, cols).unwrap()));
    let growth = [1, 1, 2, 0, 1, 0, 1, 1, 2, 0, 1, 0, 1, 1, 2, 0, 1, 0];
    for (vr, end, row) in [(10.0, 4.0, 1), (1.0, 2.0, 0), (3100.0, 4.0, 1)] {
        let d = src.at(2.0 * PI / vr).to_array();
        for c in 0..18 {
            let want = (row + 1 + c) as f64 * (vr / end).powi(growth[c]);
            assert!(
                (d[c] - want).abs() <= 1e-12 * want.abs(),
                "column {c} at U/(nB) = {vr}: {} vs {want}",
                d[c]
            );
        }
    }
    // Inside, plain linear interpolation.
    assert!((src.at(2.0 * PI / 3.0).h[0] - 7.5).abs() < 1e-12);
    // The aeroelastic matrices then follow quasi-steady scaling: c ∝ U, k ∝ U² at low K.
    let (rho, b) = (1.25, 30.0);
    let (c1, k1) = src
        .at(2.0 * PI / 40.0)
        .matrices(rho, b, 40.0, 2.0 * PI / 40.0);
    let (c2, k2) = src
        .at(2.0 * PI / 80.0)
        .matrices(rho, b, 80.0, 2.0 * PI / 80.0);
    assert!((c2[1][1] / c1[1][1] - 2.0).abs() < 1e-12);
    assert!((k2[1][2] / k1[1][2] - 4.0).abs() < 1e-12);
}

#[test]
fn a2_sign_reversal_is_the_plate_shape_crossing_zero_where_asked() {
    use spanwind::aero::{
        derivatives::flat_plate, ApparentMass, DerivativeSource, StaticCoefficients,
    };
    let s = StaticCoefficients::default();
    let src = DerivativeSource::A2SignReversal {
        base: Box::new(DerivativeSource::QuasiSteady(s)),
        reduced_velocity: 4.4,
    };
    for vr in [1.0f64, 2.0, 4.0, 4.4, 5.9, 10.0] {
        let k = 2.0 * std::f64::consts::PI / vr;
        let d = src.at(k);
        let plate = flat_plate(k, ApparentMass::Full).a[1];
        assert!((d.a[1] - plate * (1.0 - vr / 4.4)).abs() < 1e-12);
        // Torsional damping below the reversal (A2* < 0), negative damping above it.
        if vr < 4.4 {
            assert!(d.a[1] < 0.0);
        } else if vr > 4.4 {
            assert!(d.a[1] > 0.0);
        }
        // The rest is the base's.
        let q = DerivativeSource::QuasiSteady(s).at(k);
        assert_eq!((d.h, d.p, d.a[0], d.a[2]), (q.h, q.p, q.a[0], q.a[2]));
    }
}
