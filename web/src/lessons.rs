//! What each lesson of the page computes, as JSON for the page: plain functions over the
//! library (no browser types here, so that they are tested natively as well).

use crate::cases::{in_range, section_case, span_case, SectionParams, SpanParams};
use serde::Deserialize;
use serde_json::{json, Value};
use spanwind::freq::sweep::{self, SweepOptions};
use spanwind::time::verify::{finite_record_rms, setup, speed_setup, VerifyPlan};

fn finite_or_null(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

fn column(rows: &[Vec<f64>], i: usize) -> Vec<Value> {
    rows.iter().map(|r| finite_or_null(r[i])).collect()
}

/// Flutter of a section (thesis §2.4, Eq. 17-20 p-k and the spectral-peak method of §2.4.2):
/// the in-wind frequency and damping of both branches against U, the onset by both methods
/// (`spanwind flutter` on the same case files), and Selberg's estimate.
pub fn flutter(p: &SectionParams) -> Result<Value, String> {
    let files = section_case(p)?;
    let case = files.load()?;
    let (pk, fl) = sweep::flutter(&case, &SweepOptions::default(), |_, _, _| ());
    let selberg = spanwind::aero::theodorsen::selberg_flutter_speed(
        p.width_m,
        p.mass_kg_m,
        p.inertia_kg_m2_m,
        p.heave_hz.min(p.torsion_hz),
        p.heave_hz.max(p.torsion_hz),
        case.site.air_density,
    );
    Ok(json!({
        "speeds_m_s": pk.speeds_m_s,
        "frequency_hz": [column(&pk.frequency_hz, 0), column(&pk.frequency_hz, 1)],
        "damping": [column(&pk.damping, 0), column(&pk.damping, 1)],
        "searched_to_m_s": fl.searched_to_m_s,
        "selberg_m_s": selberg,
        "report": spanwind::report::flutter::json(&case, &pk, &fl),
        "files": files.to_json(),
    }))
}

/// Buffeting of a deck segment at one speed (thesis §2.2-2.3, Eq. 24-57): response spectra of
/// ξ, η, θ at mid-span with the chosen admittance and with unity admittance, the wind spectra
/// (ESDU/von Kármán, Eq. 31-34), σ and peak by mechanism (Eq. 58-63, 119).
pub fn buffeting(p: &SpanParams) -> Result<Value, String> {
    let files = span_case(p)?;
    let case = files.load()?;
    let mut unity_p = p.clone();
    unity_p.admittance = crate::cases::AdmittanceChoice::Unity;
    let unity = span_case(&unity_p)?.load()?;
    let opt = SweepOptions {
        spectral_peak: false,
        ..Default::default()
    };
    let s = sweep::run(&case, &opt, |_, _, _| ());
    let r = &s.speeds[0];
    if !r.stable {
        return Ok(json!({
            "stable": false,
            "flutter_speed_m_s": s.flutter.speed_m_s,
            "files": files.to_json(),
        }));
    }
    // The same deck with unity admittance: the in-wind modes do not depend on the admittance,
    // so only its buffeting integral is evaluated again.
    let inwind: Vec<(f64, f64)> = r
        .inwind_frequency_hz
        .iter()
        .zip(&r.inwind_damping)
        .map(|(f, z)| (*f, *z))
        .collect();
    let twist = sweep::static_twist(&unity, p.speed_m_s);
    let (grid_u, bu) = sweep::buffeting_at(&unity, p.speed_m_s, &twist, &inwind, &opt);
    let node = unity.analysis.output_nodes[0];
    let shapes = &unity.model.modes.shapes;
    let rms_unity: Vec<f64> = (0..3)
        .map(|d| {
            let phi = shapes.row(3 * node + d);
            (&phi * &bu.cov[0] * phi.transpose())[(0, 0)]
                .max(0.0)
                .sqrt()
        })
        .collect();
    // The modal load spectra S_Q,ii (Eq. 56, app. A) of the vertical and torsional modes, with
    // the chosen admittance and with unity: what the admittance and the coherence remove.
    let load_spectra = |c: &spanwind::case::Case| -> Vec<Vec<f64>> {
        let tw = sweep::static_twist(c, p.speed_m_s);
        let ls = spanwind::freq::loads::LoadState::with_lumping(
            &c.model,
            &c.site,
            p.speed_m_s,
            &tw,
            spanwind::freq::loads::CoherencePath::Fast,
            c.analysis.load_lumping,
        );
        let mut ws = ls.workspace();
        let m = c.model.modes.len();
        let mut out = nalgebra::DMatrix::zeros(m, m);
        let mut rows = vec![Vec::with_capacity(r.grid_hz.len()); m];
        for n in &r.grid_hz {
            ls.modal_spectrum(*n, &mut ws, &mut out);
            for (i, row) in rows.iter_mut().enumerate() {
                row.push(out[(i, i)].re);
            }
        }
        rows
    };
    let sq = load_spectra(&case);
    let sq_unity = load_spectra(&unity);
    let turb = case.site.point(60.0, p.speed_m_s);
    let grid = &r.grid_hz;
    let s_u: Vec<f64> = grid.iter().map(|n| turb.s_uu(*n)).collect();
    let s_w: Vec<f64> = grid.iter().map(|n| turb.s_ww(*n)).collect();
    let mech = &r.mechanisms[0];
    let dof = |d: &spanwind::freq::sweep::DofMechanisms| {
        json!({"rms": d.buffeting.rms[0], "peak": d.buffeting.peak[0],
               "peak_factor": d.buffeting.peak_factor[0],
               "combined_rms": d.combined.rms[0]})
    };
    let st = &r.static_response[0];
    Ok(json!({
        "stable": true,
        "speed_m_s": p.speed_m_s,
        "grid_hz": grid,
        "spectra": r.spectra,
        "grid_unity_hz": grid_u.n_hz,
        "spectra_unity": bu.spectra,
        "load_spectra": sq,
        "load_spectra_unity": sq_unity,
        "s_u": s_u,
        "s_w": s_w,
        "rms": [mech.xi.buffeting.rms[0], mech.eta.buffeting.rms[0], mech.theta.buffeting.rms[0]],
        "rms_unity": rms_unity,
        "mechanisms": {"xi": dof(&mech.xi), "eta": dof(&mech.eta), "theta": dof(&mech.theta)},
        "static": [st.xi, st.eta, st.theta],
        "inwind_frequency_hz": r.inwind_frequency_hz,
        "inwind_damping": r.inwind_damping,
        "flutter_speed_m_s": s.flutter.speed_m_s,
        "files": files.to_json(),
    }))
}

/// The time-domain lesson's inputs: the buffeting deck, a seed and a record length.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordParams {
    pub span: SpanParams,
    pub seed: u64,
    pub record_s: f64,
}

/// One synthesised record (thesis §2.2 turbulence by Eq. 42-48, Roger's self-excited forces,
/// exact integration) at mid-span: η(t), θ(t) after the start-up, the running RMS, and the
/// frequency-domain σ with the 95 % band a record of each length falls in (finite-record
/// statistics of the RMS about its own mean).
pub fn record(p: &RecordParams) -> Result<Value, String> {
    in_range("record_s", p.record_s, 60.0, 3600.0, "s")?;
    let files = span_case(&p.span)?;
    let case = files.load()?;
    let u = p.span.speed_m_s;
    let dt = 0.1;
    let plan = VerifyPlan {
        buffeting_speeds: vec![u],
        flutter: false,
        vortex: false,
        vortex_speeds: None,
        seeds: vec![p.seed],
        record_s: p.record_s,
        dt_s: dt,
        vortex_record_s: 0.0,
        judged_dofs: [true; 3],
    };
    let vs = setup(&case, &plan);
    let Some(sp) = speed_setup(&case, u) else {
        return Err(format!(
            "speed_m_s: {u} is at or past flutter; expected a speed with every mode damped"
        ));
    };
    // The frequency-domain spectra on the verification's grid (whole band a record resolves).
    let fc = &vs.frequency_case;
    let s = sweep::run(
        fc,
        &SweepOptions {
            spectral_peak: false,
            ..Default::default()
        },
        |_, _, _| (),
    );
    let r = &s.speeds[0];
    let opt = spanwind::time::synth::SynthOptions {
        duration_s: p.record_s + sp.start_up_s,
        dt_s: dt,
        seed: p.seed,
        path: spanwind::time::synth::SynthPath::Auto,
    };
    let field = spanwind::time::synth::synthesize(&case.model, &case.site, u, &opt, |_, _| ())
        .map_err(|e| e.to_string())?;
    let q = spanwind::time::buffeting::simulate(&case.model, &case.site, u, &sp.fits, &field);
    let node = case.analysis.output_nodes[0];
    let skip = (sp.start_up_s / dt) as usize;
    let m = case.model.modes.len();
    let series = |d: usize| -> Vec<f64> {
        (skip..q[0].len())
            .map(|t| {
                (0..m)
                    .map(|i| case.model.modes.shapes[(3 * node + d, i)] * q[i][t])
                    .sum()
            })
            .collect()
    };
    let weights = |g: &[f64]| -> Vec<f64> {
        let n = g.len();
        (0..n)
            .map(|i| {
                let a = if i > 0 { g[i] - g[i - 1] } else { 0.0 };
                let b = if i + 1 < n { g[i + 1] - g[i] } else { 0.0 };
                0.5 * (a + b)
            })
            .collect()
    };
    let w = weights(&r.grid_hz);
    let checkpoints: Vec<f64> = (0..=12)
        .map(|k| 20.0 * (p.record_s / 20.0).powf(k as f64 / 12.0))
        .collect();
    let mut out = serde_json::Map::new();
    for (d, name) in [(1usize, "eta"), (2, "theta")] {
        let x = series(d);
        let sx: Vec<f64> = r.spectra.get(d).cloned().unwrap_or_default();
        let nd = &r.nodes[0];
        let sigma = [nd.xi.rms[0], nd.eta.rms[0], nd.theta.rms[0]][d];
        // Running RMS about the running mean, every second.
        let every = (1.0 / dt) as usize;
        let (mut s1, mut s2) = (0.0, 0.0);
        let mut running = Vec::new();
        for (k, v) in x.iter().enumerate() {
            s1 += v;
            s2 += v * v;
            if (k + 1) % every == 0 {
                let n = (k + 1) as f64;
                let var = (s2 / n - (s1 / n).powi(2)).max(0.0);
                running.push(json!([(k + 1) as f64 * dt, var.sqrt()]));
            }
        }
        let band: Vec<Value> = checkpoints
            .iter()
            .map(|t| {
                let fr = finite_record_rms(&r.grid_hz, &w, &sx, *t);
                json!([t, fr.mean - 1.96 * fr.sd, fr.mean, fr.mean + 1.96 * fr.sd])
            })
            .collect();
        // Every 5th sample for the animation and the trace (2 Hz: the modes are below 0.3 Hz).
        let trace: Vec<f64> = x.iter().step_by(5).cloned().collect();
        out.insert(
            name.into(),
            json!({"trace": trace, "trace_dt_s": 5.0 * dt, "running_rms": running,
                   "band": band, "sigma_fd": sigma}),
        );
    }
    out.insert("seed".into(), json!(p.seed));
    out.insert("start_up_s".into(), json!(sp.start_up_s));
    out.insert("record_s".into(), json!(p.record_s));
    out.insert("width_m".into(), json!(case.model.members[0].aero.width_m));
    out.insert("files".into(), files.to_json());
    Ok(Value::Object(out))
}

/// The vortex lesson's inputs.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VortexParams {
    /// Turbulence intensity of the tunnel flow.
    pub iu: f64,
    /// Structural damping ratios (heave, torsion).
    pub damping: [f64; 2],
}

/// The Kärkinen section model's vortex-induced response against flow speed (thesis §3.1,
/// Eq. 67-91, Figs. 18-20): σ_η/h and σ_θ per speed with every stable solution of the
/// band-width fixed point (Eq. 86-91), smooth or turbulent flow.
pub fn vortex(p: &VortexParams) -> Result<Value, String> {
    in_range("iu", p.iu, 0.0, 0.2, "")?;
    in_range("damping[0]", p.damping[0], 1e-4, 0.05, "")?;
    in_range("damping[1]", p.damping[1], 1e-4, 0.05, "")?;
    let mut s = spanwind::viv::section_model::SectionModel::karkinen();
    s.iu = p.iu;
    s.damping = p.damping;
    let speeds: Vec<f64> = (0..=120).map(|k| 2.0 + 0.1 * k as f64).collect();
    let pts: Vec<_> = speeds.iter().map(|u| s.at(*u)).collect();
    Ok(json!({"points": pts, "height_m": s.section.height_m, "frequency_hz": s.frequency_hz}))
}

/// The identification lesson's inputs.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IdentifyParams {
    pub speed_m_s: f64,
    /// Signal-to-noise ratio, dB; `None`: no noise.
    pub snr_db: Option<f64>,
    pub seed: u64,
    pub record_s: f64,
    /// "rapier" (the rigid body on springs in rapier3d) or "state_space".
    pub simulator: String,
}

/// A trigger-release record of the Kärkinen rig (thesis §3.2, Table 2) and its
/// instrumental-variable identification (Eq. 104-116) refined by output error (the library's
/// default): the measured and fitted accelerations,
/// the identified and the true H1*-H4*, A1*-A4*.
pub fn identify(p: &IdentifyParams) -> Result<Value, String> {
    use spanwind::rig::{self, Simulator};
    in_range("speed_m_s", p.speed_m_s, 0.5, 15.0, "m/s")?;
    in_range("record_s", p.record_s, 1.0, 20.0, "s")?;
    if let Some(s) = p.snr_db {
        in_range("snr_db", s, 0.0, 80.0, "dB")?;
    }
    let sim = match p.simulator.as_str() {
        "rapier" => Simulator::Rapier,
        "state_space" => Simulator::StateSpace,
        other => {
            return Err(format!(
                "simulator: '{other}'; expected \"rapier\" or \"state_space\""
            ))
        }
    };
    let r = rig::model::Rig::karkinen();
    let inst = rig::instruments::Instruments {
        snr_db: p.snr_db,
        ..Default::default()
    };
    let Some(rec) = rig::run(&r, &inst, p.speed_m_s, p.seed, sim, None, p.record_s) else {
        return Err(format!(
            "speed_m_s: {} is at or beyond the rig's flutter; expected a lower speed",
            p.speed_m_s
        ));
    };
    let truth = rig::truth::truth(&r, p.speed_m_s);
    let id = spanwind::ident::identify(&rec, &spanwind::ident::IdentOptions::default())
        .map_err(|e| e.to_string())?;
    let thin = (id.measured.len() / 1500).max(1);
    let pick =
        |v: &[[f64; 2]], c: usize| -> Vec<f64> { v.iter().step_by(thin).map(|x| x[c]).collect() };
    Ok(json!({
        "seed": p.seed,
        "dt_s": id.dt_s * thin as f64,
        "measured": [pick(&id.measured, 0), pick(&id.measured, 1)],
        "fitted": [pick(&id.fitted, 0), pick(&id.fitted, 1)],
        "names": spanwind::rig::truth::NAMES,
        "identified": id.derivatives,
        "truth": truth.map(|t| t.derivatives.to_vec()),
        "converged": id.converged,
        "iterations": id.iterations,
        "damping": id.damping,
        "frequency_hz": [id.omega[0] / std::f64::consts::TAU, id.omega[1] / std::f64::consts::TAU],
    }))
}
