//! The section-model rig (rapier3d) and the instrumental-variable identifier (thesis §4.1).

use spanwind::ident::{identify, IdentOptions, Method};
use spanwind::rig::truth::truth;
use spanwind::rig::{run, sim, Instruments, Record, Rig, Simulator};

/// Damping ratio and damped frequency (Hz) of one DOF's free decay from its positive peaks
/// (parabolic interpolation; log-linear fit of the peak heights).
fn decay(x: &[f64], dt: f64) -> (f64, f64) {
    let mut peaks = Vec::new();
    for i in 1..x.len() - 1 {
        if x[i] > x[i - 1] && x[i] >= x[i + 1] && x[i] > 0.0 {
            let (a, b, c) = (x[i - 1], x[i], x[i + 1]);
            let d = 0.5 * (a - c) / (a - 2.0 * b + c);
            peaks.push(((i as f64 + d) * dt, (b - 0.25 * (a - c) * d).ln()));
        }
    }
    let n = peaks.len() as f64;
    let (mt, my) = (
        peaks.iter().map(|p| p.0).sum::<f64>() / n,
        peaks.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let slope = peaks.iter().map(|p| (p.0 - mt) * (p.1 - my)).sum::<f64>()
        / peaks.iter().map(|p| (p.0 - mt).powi(2)).sum::<f64>();
    let fd = (n - 1.0) / (peaks[peaks.len() - 1].0 - peaks[0].0);
    let wd = 2.0 * std::f64::consts::PI * fd;
    // ζω = −slope and ω_d = ω√(1 − ζ²): ζ/√(1 − ζ²) = −slope/ω_d.
    let r = -slope / wd;
    (r / (1.0 + r * r).sqrt(), fd)
}

#[test]
fn rapier_adds_no_damping_and_keeps_the_frequencies() {
    // Still air, a 0.1 mm lift (linear range of the springs), 12 s at the 30 kHz reading rate.
    let mut rig = Rig::karkinen();
    rig.trigger_lift_m = 1e-4;
    let t = truth(&rig, 0.0).unwrap();
    let dt = Instruments::default().reading_dt_s();
    let m = sim::rapier(&rig, &t, None, dt, (12.0 / dt) as usize, 1);
    for d in 0..2 {
        let x: Vec<f64> = m.disp.iter().map(|v| v[d]).collect();
        let (zeta, fd) = decay(&x, dt);
        let z = rig.damping[d];
        let fd_exact = rig.frequency_hz[d] * (1.0 - z * z).sqrt();
        eprintln!("dof {d}: ζ {zeta:.7} (Table 1 {z}), f {fd:.6} Hz (exact {fd_exact:.6})");
        assert!(
            (zeta - z).abs() < 0.01 * z,
            "dof {d}: numerical damping {}",
            zeta - z
        );
        assert!(
            (fd - fd_exact).abs() < 1e-4 * fd_exact,
            "dof {d}: frequency error {}",
            fd / fd_exact - 1.0
        );
    }
}

fn range_errors(
    speeds: &[f64],
    inst: &Instruments,
    sim: Simulator,
    method: Method,
) -> Vec<[f64; 8]> {
    let rig = Rig::karkinen();
    let ids: Vec<_> = speeds
        .iter()
        .map(|&u| {
            let r = run(&rig, inst, u, 1, sim, None, 6.0).unwrap();
            let id = identify(
                &r,
                &IdentOptions {
                    method,
                    ..Default::default()
                },
            )
            .unwrap();
            (r.meta.truth.derivatives, id.derivatives)
        })
        .collect();
    // Each derivative's range over the test.
    let range: Vec<f64> = (0..8)
        .map(|k| {
            let v: Vec<f64> = ids.iter().map(|x| x.0[k]).collect();
            v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
        })
        .collect();
    ids.iter()
        .map(|(t, i)| [0, 1, 2, 3, 4, 5, 6, 7].map(|k| (i[k] - t[k]).abs() / range[k]))
        .collect()
}

#[test]
fn noise_free_records_give_the_true_derivatives() {
    let inst = Instruments {
        bits: 0,
        snr_db: None,
        ..Default::default()
    };
    for (sim, method) in [
        (Simulator::StateSpace, Method::Ols),
        (Simulator::StateSpace, Method::Iv),
        (Simulator::StateSpace, Method::OutputError),
        (Simulator::Rapier, Method::Iv),
        (Simulator::Rapier, Method::OutputError),
    ] {
        // The output error fits the whole response, including the inclined springs' geometric
        // stiffening over the 3 mm release that the linear truth leaves out: 1 % on rapier.
        let tol = if sim == Simulator::Rapier && method == Method::OutputError {
            0.01
        } else {
            0.005
        };
        for e in range_errors(&[5.0, 15.0, 25.0, 35.0], &inst, sim, method) {
            for (k, v) in e.iter().enumerate() {
                assert!(
                    *v < tol,
                    "{sim:?} {method:?}: derivative {k} off by {v} of its range"
                );
            }
        }
    }
}

#[test]
fn rapier_and_state_space_records_give_the_same_derivatives() {
    let rig = Rig::karkinen();
    let inst = Instruments {
        bits: 0,
        snr_db: None,
        ..Default::default()
    };
    // 0.5 % of each derivative's range between 10 and 30 m/s (the measure) for the IV
    // chain; 1 % for the output error (the springs' geometric stiffening, see above).
    let (t10, t30) = (truth(&rig, 10.0).unwrap(), truth(&rig, 30.0).unwrap());
    for (method, tol) in [(Method::Iv, 0.005), (Method::OutputError, 0.01)] {
        let opt = IdentOptions {
            method,
            ..Default::default()
        };
        for u in [10.0, 30.0] {
            let a = identify(
                &run(&rig, &inst, u, 1, Simulator::Rapier, None, 6.0).unwrap(),
                &opt,
            )
            .unwrap();
            let b = identify(
                &run(&rig, &inst, u, 1, Simulator::StateSpace, None, 6.0).unwrap(),
                &opt,
            )
            .unwrap();
            for k in 0..8 {
                let scale = (t30.derivatives[k] - t10.derivatives[k]).abs();
                assert!(
                    (a.derivatives[k] - b.derivatives[k]).abs() < tol * scale,
                    "{method:?} {u} m/s derivative {k}: {} vs {}",
                    a.derivatives[k],
                    b.derivatives[k]
                );
            }
        }
    }
}

#[test]
fn at_20_db_the_iv_error_is_at_most_half_the_ols_error() {
    let rig = Rig::karkinen();
    let inst = Instruments {
        snr_db: Some(20.0),
        ..Default::default()
    };
    // H1*, A2*, A3* (indices 0, 5, 6): mean absolute error over speeds and seeds; an OLS
    // estimate that has no two oscillating modes counts as an error of 10 × the truth.
    let mut err = [[0.0f64; 3]; 2];
    for u in [10.0, 20.0, 30.0] {
        for seed in 1..=3 {
            let r = run(&rig, &inst, u, seed, Simulator::StateSpace, None, 6.0).unwrap();
            let t = r.meta.truth.derivatives;
            for (m, method) in [Method::Ols, Method::Iv].into_iter().enumerate() {
                let id = identify(
                    &r,
                    &IdentOptions {
                        method,
                        ..Default::default()
                    },
                );
                for (j, k) in [0, 5, 6].into_iter().enumerate() {
                    err[m][j] += match &id {
                        Ok(i) => (i.derivatives[k] - t[k]).abs(),
                        Err(_) => 10.0 * t[k].abs(),
                    };
                }
            }
        }
    }
    eprintln!("OLS {:?} IV {:?}", err[0], err[1]);
    for j in 0..3 {
        assert!(
            err[1][j] <= 0.5 * err[0][j],
            "{j}: IV {} vs OLS {}",
            err[1][j],
            err[0][j]
        );
    }
}

/// Measurement noise does not bias the default estimator, and it is efficient: over 32 records
/// at 20 dB the mean of each derivative lies within 3 standard errors of the truth, and the
/// records scatter as the Cramér–Rao bound each fit reports (the Fisher information of the
/// output error at the estimate), while the IV estimate alone scatters several times more in
/// the direct damping derivatives. An unbiased efficient estimate's error of the mean of k
/// records shrinks like 1/√k, which the first assertion checks at k = 32.
#[test]
fn output_error_at_20_db_is_unbiased_and_scatters_at_the_cramer_rao_bound() {
    let rig = Rig::karkinen();
    let inst = Instruments {
        snr_db: Some(20.0),
        ..Default::default()
    };
    let u = 16.0;
    let (mut oe, mut iv, mut crb) = (Vec::new(), Vec::new(), Vec::new());
    let mut truth = [0.0; 8];
    for seed in 101..=132 {
        let r = run(&rig, &inst, u, seed, Simulator::StateSpace, None, 6.0).unwrap();
        truth = r.meta.truth.derivatives;
        let a = identify(&r, &IdentOptions::default()).unwrap();
        assert_eq!(a.method, Method::OutputError);
        assert!(a.converged, "seed {seed}: not converged");
        crb.push(
            a.standard_error
                .expect("output error reports standard errors"),
        );
        oe.push(a.derivatives);
        let b = identify(
            &r,
            &IdentOptions {
                method: Method::Iv,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(b.standard_error.is_none());
        iv.push(b.derivatives);
    }
    let stats = |v: &[[f64; 8]], k: usize| {
        let n = v.len() as f64;
        let m = v.iter().map(|d| d[k]).sum::<f64>() / n;
        let sd = (v.iter().map(|d| (d[k] - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        (m, sd)
    };
    let n = oe.len() as f64;
    for (k, name) in [(0, "H1*"), (1, "H2*"), (4, "A1*"), (5, "A2*"), (6, "A3*")] {
        let (m, sd) = stats(&oe, k);
        let bound = crb.iter().map(|s| s[k]).sum::<f64>() / n;
        eprintln!(
            "{name}: mean {m:.5} true {:.5} sd {sd:.5} bound {bound:.5}",
            truth[k]
        );
        assert!(
            (m - truth[k]).abs() <= 3.0 * sd / n.sqrt(),
            "{name}: mean {m} vs true {} (standard error {})",
            truth[k],
            sd / n.sqrt()
        );
        assert!(
            (0.70..=1.35).contains(&(sd / bound)),
            "{name}: scatter {sd} vs Cramér–Rao {bound}"
        );
    }
    for k in [0, 5] {
        let (_, sd_oe) = stats(&oe, k);
        let (_, sd_iv) = stats(&iv, k);
        assert!(
            sd_iv > 3.0 * sd_oe,
            "derivative {k}: IV scatter {sd_iv} vs output error {sd_oe}"
        );
    }
}

#[test]
fn records_round_trip_through_csv_and_bad_ones_are_named() {
    let rig = Rig::karkinen();
    let r = run(
        &rig,
        &Instruments::default(),
        12.0,
        7,
        Simulator::StateSpace,
        None,
        1.0,
    )
    .unwrap();
    let back = Record::from_csv(&r.to_csv()).unwrap();
    assert_eq!(back.meta.seed, 7);
    assert_eq!(back.samples.len(), r.samples.len());
    assert!((back.samples[10][1] - r.samples[10][1]).abs() <= 1e-8 * r.samples[10][1].abs());
    assert_eq!(back.meta.truth.derivatives, r.meta.truth.derivatives);
    assert!(Record::from_csv("time,a,b\n").is_err());
    let mut bad = r.to_csv();
    bad.push_str("1.0,abc,2\n");
    let e = Record::from_csv(&bad).unwrap_err().to_string();
    assert!(e.contains("line") && e.contains("three numbers"), "{e}");
}

#[test]
fn turbulence_keeps_the_model_moving_after_the_decay() {
    // A free decay dies out; with turbulence (σ_w/U = 5 %) the last second stays excited, in
    // rapier and in the state space alike.
    let rig = Rig::karkinen();
    let inst = Instruments {
        bits: 0,
        ..Default::default()
    };
    let ex = sim::Excitation {
        turbulence_intensity_w: 0.05,
        turbulence_scale_m: 0.5,
        ..Default::default()
    };
    let tail_rms = |r: &Record| {
        let n = r.samples.len();
        let s = &r.samples[n - 300..];
        (s.iter().map(|v| v[0] * v[0]).sum::<f64>() / s.len() as f64).sqrt()
    };
    for simulator in [Simulator::Rapier, Simulator::StateSpace] {
        let free = run(&rig, &inst, 30.0, 1, simulator, None, 6.0).unwrap();
        let turb = run(&rig, &inst, 30.0, 1, simulator, Some(&ex), 6.0).unwrap();
        assert!(tail_rms(&turb) > 10.0 * tail_rms(&free), "{simulator:?}");
    }
}
