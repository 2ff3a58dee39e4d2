//! Wind model against closed forms, published values and conservation.

use spanwind::wind::coherence::{esdu86010, Component};
use spanwind::wind::esdu85020::{u_spectrum_normalised, w_spectrum_normalised, Esdu85020};
use spanwind::wind::profile::coriolis_parameter;
use spanwind::wind::*;

fn esdu_site(z0: f64, latitude: f64, zref: f64) -> Site {
    Site {
        latitude_deg: latitude,
        profile: Profile::Log { z0_m: z0 },
        reference_height_m: zref,
        turbulence: TurbulenceModel::Esdu85020,
        coherence: CoherenceModel::Esdu86010,
        uw: UwModel::Kaimal,
        air_density: 1.25,
        ustar_override: None,
    }
}

/// ∫ f(n) dn over (0, ∞) on a logarithmic grid (Simpson in ln n), from 1e-7 to 1e4 Hz.
fn integrate_log(f: impl Fn(f64) -> f64) -> f64 {
    let (a, b, m) = ((1e-7f64).ln(), (1e4f64).ln(), 20000);
    let h = (b - a) / m as f64;
    let g = |t: f64| {
        let n = t.exp();
        f(n) * n
    };
    let mut s = g(a) + g(b);
    for i in 1..m {
        s += g(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

#[test]
fn eq37_esdu_spectra_are_normalised() {
    // Eq. 37: ∫ G(n)/n dn = 1, for the u and w forms at several heights and roughnesses.
    let f = coriolis_parameter(60.0);
    for (z0, z, u) in [
        (0.003, 10.0, 20.0),
        (0.05, 20.0, 15.0),
        (0.05, 60.0, 30.0),
        (0.3, 150.0, 40.0),
    ] {
        let us = spanwind::wind::profile::friction_velocity(u, z, z0, f);
        let e = Esdu85020::new(z, z0, us, f);
        let iu = integrate_log(|n| u_spectrum_normalised(n, e.xlu, u, e.alpha, e.beta1) / n);
        let iw = integrate_log(|n| w_spectrum_normalised(n, e.xlw, u, e.alpha, e.beta1) / n);
        assert!((iu - 1.0).abs() < 0.005, "u at z0={z0}, z={z}: {iu}");
        assert!((iw - 1.0).abs() < 0.005, "w at z0={z0}, z={z}: {iw}");
    }
}

#[test]
fn every_one_point_spectrum_integrates_to_its_variance() {
    let models = [
        TurbulenceModel::Esdu85020,
        TurbulenceModel::VonKarman {
            iu: 0.12,
            iw: 0.06,
            xlu_m: 150.0,
            xlw_m: 15.0,
        },
        TurbulenceModel::Kaimal {
            iu: 0.12,
            iw: 0.06,
            xlu_m: 340.0,
            xlw_m: 27.0,
        },
    ];
    for t in models {
        let site = Site {
            turbulence: t,
            ..esdu_site(0.05, 60.0, 30.0)
        };
        let p = site.point(30.0, 25.0);
        let vu = integrate_log(|n| p.s_uu(n));
        let vw = integrate_log(|n| p.s_ww(n));
        let tol = if matches!(t, TurbulenceModel::Esdu85020) {
            0.005
        } else {
            0.001
        };
        assert!(
            (vu / (p.sigma_u * p.sigma_u) - 1.0).abs() < tol,
            "{t:?} u: {vu}"
        );
        assert!(
            (vw / (p.sigma_w * p.sigma_w) - 1.0).abs() < tol,
            "{t:?} w: {vw}"
        );
    }
}

#[test]
fn kaimal_cospectrum_integrates_to_1_042_ustar_squared() {
    // SPEC-NOTES §4: Eq. 41 integrates to −1.042 u*², not −1.
    let site = esdu_site(0.05, 60.0, 30.0);
    let p = site.point(30.0, 25.0);
    let us = p.ustar.unwrap();
    let v = integrate_log(|n| p.s_uw(n));
    assert!((v / (-us * us) - 1.042).abs() < 0.002, "{}", v / (-us * us));
}

/// Thesis Table 3 (SPEC-NOTES §4): the derived wind parameters of the two bridges at 15 m/s at
/// deck level. Intensities and scales within 5 %; the spectra, which the thesis prints to one
/// digit, within 10 % or half a unit of that digit (0.05 m²/s), whichever is looser.
#[test]
fn thesis_table_3_wind_parameters() {
    struct Row {
        z0: f64,
        z: f64,
        lat: f64,
        n1: f64,
        iu: f64,
        iw: f64,
        xlu: f64,
        xlw: f64,
        suu: f64,
        sww: f64,
    }
    let rows = [
        Row {
            z0: 0.003,
            z: 27.5,
            lat: 63.2,
            n1: 0.4215,
            iu: 0.112,
            iw: 0.061,
            xlu: 133.0,
            xlw: 11.0,
            suu: 0.4,
            sww: 0.4,
        },
        Row {
            z0: 0.05,
            z: 20.0,
            lat: 62.1,
            n1: 0.4646,
            iu: 0.180,
            iw: 0.099,
            xlu: 146.0,
            xlw: 12.0,
            suu: 0.8,
            sww: 0.9,
        },
    ];
    for r in rows {
        let p = esdu_site(r.z0, r.lat, r.z).point(r.z, 15.0);
        let close = |got: f64, want: f64, tol: f64, what: &str| {
            assert!(
                (got / want - 1.0).abs() <= tol,
                "z0 = {}: {what} = {got}, thesis {want}",
                r.z0
            );
        };
        close(p.iu(), r.iu, 0.05, "I_u");
        close(p.iw(), r.iw, 0.05, "I_w");
        close(p.xlu, r.xlu, 0.05, "xL_u");
        close(p.xlw, r.xlw, 0.05, "xL_w");
        for (got, want, what) in [
            (p.s_uu(r.n1), r.suu, "S_uu(n1)"),
            (p.s_ww(r.n1), r.sww, "S_ww(n1)"),
        ] {
            let tol = (0.1 * want).max(0.05);
            assert!(
                (got - want).abs() <= tol,
                "z0 = {}: {what} = {got}, thesis {want}",
                r.z0
            );
        }
    }
}

#[test]
fn fig6_best_exponential_fit_to_esdu_coherence_is_about_six() {
    // Fig. 6: at 30 m/s, 30 m and 0.4 Hz the ESDU coherence is best fitted by the exponential
    // law with a decay coefficient of about six (5-9 accepted, for u and for w).
    let site = esdu_site(0.05, 60.0, 30.0);
    let p = site.point(30.0, 30.0);
    let n = 0.4;
    let omega = 2.0 * std::f64::consts::PI * n;
    for (comp, yl, zl) in [(Component::U, p.ylu, p.zlu), (Component::W, p.ylw, p.zlw)] {
        let err = |c: f64| -> f64 {
            (1..=100)
                .map(|d| {
                    let s = Separation {
                        dx: 0.0,
                        dy: d as f64,
                        dz: 0.0,
                    };
                    let chi = esdu86010(comp, omega, 30.0, yl, zl, s);
                    (chi - (-c * n * d as f64 / 30.0).exp()).powi(2)
                })
                .sum()
        };
        let best = (100..2000)
            .map(|i| i as f64 * 0.01)
            .min_by(|a, b| err(*a).total_cmp(&err(*b)))
            .unwrap();
        assert!((5.0..=9.0).contains(&best), "{comp:?}: best decay {best}");
    }
}

#[test]
fn cross_spectrum_reduces_to_one_point_spectra_at_zero_separation() {
    let site = esdu_site(0.05, 60.0, 30.0);
    let p = site.point(30.0, 25.0);
    let s = site.cross_spectrum(30.0, 30.0, Separation::default(), 0.2, 25.0);
    assert!((s[0][0] - p.s_uu(0.2)).abs() < 1e-12);
    assert!((s[1][1] - p.s_ww(0.2)).abs() < 1e-12);
    assert!((s[0][1] - p.s_uw(0.2)).abs() < 1e-12 && s[0][1] < 0.0);
    // Points at different heights: the magnitude is the geometric mean times the coherence.
    let sep = Separation {
        dx: 0.0,
        dy: 0.0,
        dz: 20.0,
    };
    let s2 = site.cross_spectrum(20.0, 40.0, sep, 0.2, 25.0);
    let (a, b) = (site.point(20.0, 25.0), site.point(40.0, 25.0));
    let bound = (a.s_ww(0.2) * b.s_ww(0.2)).sqrt();
    assert!(s2[1][1] > 0.0 && s2[1][1] < bound);
}
