//! The cross-check can fail: a frequency domain whose load spectra are 2 % high (σ 1 % high)
//! fails `resolve` at 1 % and passes it at 5 %, on the same kind of records; the unbiased
//! frequency domain passes both. On the flat-plate section (two modes, one point a record),
//! at 20 and 40 m/s.

use spanwind::case::load;
use spanwind::time::verify::{
    buffeting_check, buffeting_record, load_check, resolve, setup, speed_setups, RecordStats,
    ResolveLimits, VerifyPlan,
};
use spanwind::wind::TurbulenceModel;
use std::path::Path;

/// The buffeting check alone at `speeds`, 600 s records at 0.1 s, every DOF judged (the
/// seeds are `resolve`'s to choose).
fn buffeting_plan(speeds: Vec<f64>) -> VerifyPlan {
    VerifyPlan {
        buffeting_speeds: speeds,
        flutter: false,
        vortex: false,
        vortex_speeds: None,
        seeds: vec![],
        record_s: 600.0,
        dt_s: 0.1,
        vortex_record_s: 600.0,
        judged_dofs: [true; 3],
    }
}

fn records(
    case: &spanwind::case::Case,
    plan: &VerifyPlan,
    setups: &[Option<spanwind::time::verify::SpeedSetup>],
) -> Vec<RecordStats> {
    use rayon::prelude::*;
    let jobs: Vec<_> = setups
        .iter()
        .flatten()
        .flat_map(|sp| plan.seeds.iter().map(move |&s| (sp, s)))
        .collect();
    jobs.par_iter()
        .map(|(sp, s)| buffeting_record(case, sp, *s, plan))
        .collect()
}

#[test]
fn a_two_per_cent_load_spectrum_error_fails_at_1_percent_resolution_and_passes_at_5() {
    let case = load(Path::new("data/flat-plate/case.toml")).unwrap();
    let plan = buffeting_plan(vec![20.0, 40.0]);
    let honest = setup(&case, &plan);
    let mut biased = setup(&case, &plan);
    // S_uu, S_ww and S_uw × 1.02 (σ_u, σ_w × √1.02): every load spectrum S_Q × 1.02 exactly,
    // the static and aeroelastic parts untouched.
    match &mut biased.frequency_case.site.turbulence {
        TurbulenceModel::VonKarman { iu, iw, .. } => {
            *iu *= 1.02f64.sqrt();
            *iw *= 1.02f64.sqrt();
        }
        other => panic!("the flat plate has von Kármán turbulence, not {other:?}"),
    }
    let setups = speed_setups(&case, &plan);
    for (target, biased_passes) in [(0.01, false), (0.05, true)] {
        let (p, choice) = resolve(
            &case,
            &honest,
            &plan,
            &setups,
            target,
            &ResolveLimits::default(),
        )
        .unwrap();
        assert!(
            choice.worst_resolution <= target * (1.0 + 1e-9),
            "{choice:?}"
        );
        let recs = records(&case, &p, &setups);
        let (h, ..) = buffeting_check(&case, &honest, &p, &setups, &recs);
        let (b, ..) = buffeting_check(&case, &biased, &p, &setups, &recs);
        assert_eq!(h.len(), 4); // η and θ at two speeds
        assert!(h
            .iter()
            .all(|r| r.judged && r.resolution <= target * (1.0 + 1e-9)));
        let show = |v: &[spanwind::time::verify::RmsCheck]| {
            v.iter()
                .map(|r| {
                    format!(
                        "{} {} m/s: {:+.2} % (resolution {:.2} %) {}",
                        r.dof,
                        r.speed_m_s,
                        100.0 * (r.time_domain_mean / r.expected_record_rms - 1.0),
                        100.0 * r.resolution,
                        r.pass
                    )
                })
                .collect::<Vec<_>>()
                .join("; ")
        };
        assert!(
            h.iter().all(|r| r.pass),
            "the honest frequency domain at {target}: {}",
            show(&h)
        );
        // The loads' part of the decomposition: the records' modal loads in the response band
        // against ∫S_Q, within four standard errors; at 1 % the records pin them to 0.3 %
        // (the biased frequency domain's loads are 2 % off: 7 standard errors and more).
        if target == 0.01 {
            for (lc, lb) in load_check(&honest, &p, &setups, &recs)
                .iter()
                .zip(load_check(&biased, &p, &setups, &recs))
            {
                let se = lc.standard_error / lc.frequency_domain;
                let d = lc.time_domain_mean / lc.frequency_domain - 1.0;
                assert!(se < 0.003, "mode {} at {}: se {se}", lc.mode, lc.speed_m_s);
                assert!(
                    d.abs() < 4.0 * se,
                    "mode {} at {}: {d} ± {se}",
                    lc.mode,
                    lc.speed_m_s
                );
                let db = lb.time_domain_mean / lb.frequency_domain - 1.0;
                assert!(db.abs() > 6.0 * se, "biased mode {}: {db} ± {se}", lb.mode);
            }
        }
        assert_eq!(
            b.iter().all(|r| r.pass),
            biased_passes,
            "the 2 % biased frequency domain at {target}: {}",
            show(&b)
        );
    }
}

#[test]
fn resolve_refuses_what_it_cannot_reach_and_says_what_it_could() {
    use spanwind::time::verify::ResolveError;
    let case = load(Path::new("data/flat-plate/case.toml")).unwrap();
    let mut plan = buffeting_plan(vec![40.0]);
    let vs = setup(&case, &plan);
    let setups = speed_setups(&case, &plan);
    // 0.05 % with at most 20 seeds: out of reach; the error names the worst line, what it
    // needs and the best resolution the limits allow (which must be coarser than asked).
    let limits = ResolveLimits {
        max_seeds: 20,
        ..ResolveLimits::default()
    };
    match resolve(&case, &vs, &plan, &setups, 5e-4, &limits) {
        Err(e @ ResolveError::Unreachable { .. }) => {
            let ResolveError::Unreachable { best, needed, .. } = &e else {
                unreachable!()
            };
            assert!(*best > 5e-4 && *needed > 20, "{e}");
            let text = e.to_string();
            assert!(
                text.contains("at node 1, 40 m/s") && text.contains("best resolution"),
                "{text}"
            );
        }
        other => panic!("expected Unreachable, got {other:?}"),
    }
    // With the same limits a coarse target is reached, and the choice resolves it.
    let (_, c) = resolve(&case, &vs, &plan, &setups, 0.2, &limits).unwrap();
    assert!(
        c.worst_resolution <= 0.2 && c.seeds >= 8 && c.seeds <= 20,
        "{c:?}"
    );
    // Out of range, and nothing judged.
    assert_eq!(
        resolve(&case, &vs, &plan, &setups, 0.0, &limits).unwrap_err(),
        ResolveError::Target(0.0)
    );
    plan.judged_dofs = [false; 3];
    assert_eq!(
        resolve(&case, &vs, &plan, &setups, 0.02, &limits).unwrap_err(),
        ResolveError::NoLines
    );
}
