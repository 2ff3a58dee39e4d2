//! The compiled core of the Python package `spanwind` (`spanwind._spanwind`): thin pyo3
//! wrappers over the library. Every computation and every report file comes from the library
//! (the same functions the command line calls); this crate only converts arguments and
//! results (NumPy arrays out, located errors as `spanwind.SpanwindError`) and releases the GIL
//! while the library works. The Pythonic API (`Case`, result objects, `to_dataframe`) is the
//! pure-Python layer in `python/spanwind/`.

use numpy::ndarray::{Array2, Array3, Array4, Array5};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyArray4, PyArray5, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use spanwind::case::csvio::NumericCsv;
use spanwind::case::Case;
use spanwind::freq::loads::CoherencePath;
use spanwind::freq::sweep::{NearSpectrum, Sweep, SweepOptions};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

create_exception!(
    _spanwind,
    SpanwindError,
    PyValueError,
    "Bad input: the message names the file (or the array), the field, the value and what was expected, as the command line prints it."
);

fn err(msg: impl std::fmt::Display) -> PyErr {
    SpanwindError::new_err(msg.to_string())
}

/// A progress callback `f(stage: str, done: int, total: int)` called from the library's
/// worker (the GIL is taken for the call only); an exception in it is printed, not raised.
struct Progress {
    cb: Option<Py<PyAny>>,
    last: (String, usize),
}

impl Progress {
    fn new(cb: Option<Py<PyAny>>) -> Self {
        Progress {
            cb,
            last: (String::new(), usize::MAX),
        }
    }
    fn set(&mut self, stage: &str, i: usize, n: usize) {
        let Some(cb) = &self.cb else { return };
        if self.last.0 == stage && self.last.1 == i {
            return;
        }
        self.last = (stage.to_string(), i);
        Python::attach(|py| {
            if let Err(e) = cb.call1(py, (stage, i, n)) {
                e.print(py);
            }
        });
    }
}

/// A loaded and validated case (thesis §2.4: structure, aerodynamics, site).
#[pyclass(frozen, module = "spanwind._spanwind")]
struct CaseHandle {
    case: Case,
}

/// Loads and validates a case file (TOML); raises SpanwindError with every problem located.
#[pyfunction]
fn load_case(path: PathBuf) -> PyResult<CaseHandle> {
    spanwind::case::load(&path)
        .map(|case| CaseHandle { case })
        .map_err(err)
}

/// A case from a JSON document of the TOML schema and in-memory tables `{name: (headers,
/// rows × columns array)}` that the document names where a file would be; `name` labels the
/// messages.
#[pyfunction]
fn case_from_json(
    json: &str,
    name: &str,
    tables: HashMap<String, (Vec<String>, PyReadonlyArray2<'_, f64>)>,
) -> PyResult<CaseHandle> {
    let mut t = HashMap::new();
    for (key, (headers, arr)) in tables {
        let a = arr.as_array();
        if a.ncols() != headers.len() {
            return Err(err(format!(
                "{key}: {} columns but {} names; expected one name per column",
                a.ncols(),
                headers.len()
            )));
        }
        let rows: Vec<Vec<f64>> = a.rows().into_iter().map(|r| r.to_vec()).collect();
        t.insert(key, NumericCsv::from_rows(headers, rows));
    }
    spanwind::case::load_json_with_tables(json, Path::new(name), &t)
        .map(|case| CaseHandle { case })
        .map_err(err)
}

fn check_speeds(c: &Case, what: &str) -> PyResult<()> {
    if c.analysis.wind_speeds_m_s.is_empty() {
        return Err(err(format!(
            "{}: analysis.wind_speeds: empty; expected the speeds to {what}",
            c.path.display()
        )));
    }
    Ok(())
}

#[pymethods]
impl CaseHandle {
    #[getter]
    fn title(&self) -> String {
        self.case.title.clone()
    }
    #[getter]
    fn path(&self) -> String {
        self.case.path.display().to_string()
    }
    /// The ids of the loaded and reported nodes, in the model's order.
    #[getter]
    fn node_ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let v: Vec<i64> = self.case.model.nodes.iter().map(|n| n.id).collect();
        PyArray1::from_vec(py, v)
    }
    /// Node coordinates (N × 3), m.
    #[getter]
    fn node_xyz_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let n = &self.case.model.nodes;
        let v: Vec<f64> = n.iter().flat_map(|n| n.position).collect();
        Array2::from_shape_vec((n.len(), 3), v)
            .expect("N × 3")
            .into_pyarray(py)
    }
    /// Mode shapes, N × 3 (ξ, η, θ) × M, in the case's normalisation (thesis Eq. 7).
    #[getter]
    fn mode_shapes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let s = &self.case.model.modes.shapes;
        let n = self.case.model.nodes.len();
        let m = s.ncols();
        let mut a = Array3::<f64>::zeros((n, 3, m));
        for k in 0..n {
            for d in 0..3 {
                for j in 0..m {
                    a[[k, d, j]] = s[(3 * k + d, j)];
                }
            }
        }
        a.into_pyarray(py)
    }
    #[getter]
    fn frequencies_hz<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.case.model.modes.frequencies_hz.clone())
    }
    #[getter]
    fn damping_ratios<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.case.model.modes.damping.clone())
    }
    #[getter]
    fn wind_speeds_m_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.case.analysis.wind_speeds_m_s.clone())
    }
    #[getter]
    fn output_node_ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let n = &self.case.model.nodes;
        let v: Vec<i64> = self
            .case
            .analysis
            .output_nodes
            .iter()
            .map(|&k| n[k].id)
            .collect();
        PyArray1::from_vec(py, v)
    }
    /// Warnings `spanwind check` prints (data that contradict each other).
    fn warnings(&self) -> Vec<String> {
        spanwind::case::warnings(&self.case)
    }
    /// The same case with other wind speeds (ascending, above 0, at most 300 m/s).
    fn with_speeds(&self, speeds_m_s: Vec<f64>) -> PyResult<CaseHandle> {
        let ok = !speeds_m_s.is_empty()
            && speeds_m_s.len() <= 1000
            && speeds_m_s
                .iter()
                .all(|u| u.is_finite() && *u > 0.0 && *u <= 300.0)
            && speeds_m_s.windows(2).all(|w| w[1] > w[0]);
        if !ok {
            return Err(err(format!(
                "speeds_m_s: {speeds_m_s:?}; expected 1 to 1000 ascending speeds above 0 and at most 300 m/s"
            )));
        }
        let mut case = self.case.clone();
        case.analysis.wind_speeds_m_s = speeds_m_s;
        Ok(CaseHandle { case })
    }

    /// Flutter onset by both methods (thesis §2.3.3: the spectral-peak width, Eq. 49-56 with
    /// Eq. 17-20; and p-k complex eigenvalues): the JSON object of `spanwind flutter --json`.
    #[pyo3(signature = (pk_step_m_s, pk_only, progress=None))]
    fn flutter(
        &self,
        py: Python<'_>,
        pk_step_m_s: f64,
        pk_only: bool,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<(String, String)> {
        check_speeds(&self.case, "sweep")?;
        let opt = spanwind::freq::sweep::FlutterRequest {
            pk_step_m_s,
            pk_only,
        }
        .options()
        .map_err(|p| err(p.message(p.field)))?;
        let c = &self.case;
        let (pk, fl) = py.detach(|| {
            let mut bar = Progress::new(progress);
            spanwind::freq::sweep::flutter(c, &opt, |s, i, n| bar.set(s, i, n))
        });
        let json = spanwind::report::flutter::json(c, &pk, &fl).to_string();
        Ok((json, spanwind::report::flutter::text(c, &pk, &fl)))
    }

    /// The whole sweep of `spanwind run` (thesis §2.4, Fig. 7): static response and
    /// divergence, in-wind modes, buffeting with all 18 derivatives, flutter by both methods,
    /// vortex shedding, signature turbulence and the combined response (Eq. 119).
    #[pyo3(signature = (dense=false, grid_refine=1.0, max_memory_gib=8.0, progress=None))]
    fn sweep(
        &self,
        py: Python<'_>,
        dense: bool,
        grid_refine: f64,
        max_memory_gib: f64,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<SweepHandle> {
        let c = &self.case;
        check_speeds(c, "sweep")?;
        if c.analysis.output_nodes.is_empty() {
            return Err(err(format!(
                "{}: analysis.output_nodes: empty; expected at least one node id to report",
                c.path.display()
            )));
        }
        if !(grid_refine.is_finite() && (1.0..=16.0).contains(&grid_refine)) {
            return Err(err(format!(
                "grid_refine: {grid_refine} is out of range; expected a factor from 1 to 16"
            )));
        }
        let path = if dense {
            spanwind::freq::loads::CoherencePath::Dense
        } else {
            spanwind::freq::loads::CoherencePath::Fast
        };
        let need = spanwind::freq::sweep::memory_estimate_bytes(c, grid_refine, path);
        let gib = (1u64 << 30) as f64;
        if !(max_memory_gib.is_finite() && max_memory_gib > 0.0)
            || need as f64 > max_memory_gib * gib
        {
            return Err(err(format!(
                "{}: the sweep needs about {:.2} GiB, above max_memory_gib = {max_memory_gib}; expected fewer nodes or speeds, coarser frequency steps, or a larger max_memory_gib",
                c.path.display(),
                need as f64 / gib
            )));
        }
        let opt = SweepOptions {
            path: if dense {
                CoherencePath::Dense
            } else {
                CoherencePath::Fast
            },
            grid_refine,
            ..Default::default()
        };
        let (sweep, near) = py.detach(|| {
            let mut bar = Progress::new(progress);
            let s = spanwind::freq::sweep::run(c, &opt, |st, i, n| bar.set(st, i, n));
            let near = spanwind::freq::sweep::near_flutter_spectra(c, &s, &opt);
            (s, near)
        });
        if let Some(at) = spanwind::report::run::first_non_finite(&sweep) {
            return Err(err(format!(
                "{}: the response {at} is not a finite number; check the case's loaded nodes (heights, interference lengths, coefficients)",
                c.path.display()
            )));
        }
        Ok(SweepHandle {
            case: c.clone(),
            sweep,
            near,
        })
    }

    /// The turbulence field at the case's loaded points (thesis Eq. 42-48, spectral
    /// synthesis): (node ids, lateral_m, height_m, mean_speed_m_s, u, w, dt_s, seed, path)
    /// with u and w arrays of points × steps, m/s.
    #[pyo3(signature = (speed_m_s, duration_s, dt_s, seed, dense=false, progress=None, max_memory_gib=8.0))]
    #[allow(clippy::too_many_arguments, clippy::type_complexity)]
    fn synth<'py>(
        &self,
        py: Python<'py>,
        speed_m_s: f64,
        duration_s: f64,
        dt_s: f64,
        seed: u64,
        dense: bool,
        progress: Option<Py<PyAny>>,
        max_memory_gib: f64,
    ) -> PyResult<(Bound<'py, pyo3::types::PyDict>, FieldHandle)> {
        use spanwind::time::synth::{synthesize_within, SynthRequest};
        // Checked by the library, as for the command line; named as Python names the fields.
        let req = SynthRequest {
            speed_m_s,
            duration_s,
            dt_s,
            seed,
            dense,
            max_memory_gib,
        };
        let (opt, max_bytes) = req.options().map_err(|p| err(p.message(p.field)))?;
        let c = &self.case;
        let f = py
            .detach(|| {
                let mut bar = Progress::new(progress);
                synthesize_within(&c.model, &c.site, speed_m_s, &opt, max_bytes, |i, n| {
                    bar.set("synthesis", i, n)
                })
            })
            .map_err(|e| err(format!("{}: {e}", c.path.display())))?;
        let np = f.points.len();
        let steps = f.report.steps;
        let flat = |rows: &Vec<Vec<f64>>| {
            let v: Vec<f64> = rows
                .iter()
                .flat_map(|r| r[..steps].iter().copied())
                .collect();
            Array2::from_shape_vec((np, steps), v).expect("points × steps")
        };
        let d = pyo3::types::PyDict::new(py);
        let ids: Vec<i64> = f.points.iter().map(|p| c.model.nodes[p.node].id).collect();
        d.set_item("node", PyArray1::from_vec(py, ids))?;
        d.set_item(
            "lateral_m",
            PyArray1::from_vec(py, f.points.iter().map(|p| p.lateral_m).collect()),
        )?;
        d.set_item(
            "height_m",
            PyArray1::from_vec(py, f.points.iter().map(|p| p.height_m).collect()),
        )?;
        d.set_item(
            "mean_speed_m_s",
            PyArray1::from_vec(
                py,
                f.points.iter().map(|p| p.turbulence.mean_speed).collect(),
            ),
        )?;
        d.set_item("u", flat(&f.u).into_pyarray(py))?;
        d.set_item("w", flat(&f.w).into_pyarray(py))?;
        d.set_item("dt_s", f.dt_s)?;
        d.set_item("seed", f.report.seed)?;
        d.set_item(
            "report",
            serde_json::to_string(&f.report).unwrap_or_default(),
        )?;
        Ok((
            d,
            FieldHandle {
                case: c.clone(),
                speed_m_s,
                field: f,
            },
        ))
    }

    /// The plan of a verification (the same checks of the arguments as `verify`), as JSON:
    /// what every task of a distributed campaign receives.
    #[pyo3(signature = (buffeting_speeds_m_s, flutter, vortex, vortex_speeds_m_s, seeds, record_s, dt_s, vortex_record_s))]
    #[allow(clippy::too_many_arguments)]
    fn verify_plan(
        &self,
        buffeting_speeds_m_s: Vec<f64>,
        flutter: bool,
        vortex: bool,
        vortex_speeds_m_s: Option<Vec<f64>>,
        seeds: Vec<u64>,
        record_s: f64,
        dt_s: f64,
        vortex_record_s: f64,
    ) -> PyResult<String> {
        let plan = make_plan(
            &self.case,
            buffeting_speeds_m_s,
            flutter,
            vortex,
            vortex_speeds_m_s,
            seeds,
            record_s,
            dt_s,
            vortex_record_s,
        )?;
        Ok(serde_json::to_string(&plan).unwrap_or_default())
    }

    /// The plan `plan_json` ([`verify_plan`]) with its seeds and record length sized so that
    /// every judged buffeting line resolves `resolve` (the library's `size_for_resolution`,
    /// as `verify(resolve=)` and the CLI's --resolve), as JSON; refused past `max_minutes`.
    fn sized_plan(
        &self,
        py: Python<'_>,
        plan_json: &str,
        resolve: f64,
        max_minutes: f64,
    ) -> PyResult<String> {
        use spanwind::time::verify::{size_for_resolution, ResolveLimits};
        let plan: spanwind::time::verify::VerifyPlan = serde_json::from_str(plan_json)
            .map_err(|e| err(format!("plan: {e}; expected the JSON of verify_plan")))?;
        if !(max_minutes.is_finite() && (0.01..=1e6).contains(&max_minutes)) {
            return Err(err(format!(
                "max_minutes: {max_minutes}; expected 0.01 to 1e6 minutes"
            )));
        }
        let c = &self.case;
        let sized = py
            .detach(|| {
                size_for_resolution(
                    c,
                    &plan,
                    resolve,
                    &ResolveLimits::default(),
                    60.0 * max_minutes,
                )
            })
            .map_err(|e| err(format!("resolve: {e}")))?;
        Ok(serde_json::to_string(&sized.plan).unwrap_or_default())
    }

    /// The shared part of a verification by the plan `plan_json` ([`verify_plan`]): the unit
    /// of work of a campaign runs on it.
    fn verify_setup(&self, py: Python<'_>, plan_json: &str) -> PyResult<SetupHandle> {
        let plan: spanwind::time::verify::VerifyPlan = serde_json::from_str(plan_json)
            .map_err(|e| err(format!("plan: {e}; expected the JSON of verify_plan")))?;
        let c = &self.case;
        let vs = py.detach(|| spanwind::time::verify::setup(c, &plan));
        Ok(SetupHandle {
            case: c.clone(),
            plan,
            vs,
        })
    }

    /// The time-domain cross-check of `spanwind verify` (buffeting RMS, flutter from free
    /// decays, vortex lock-in): seeds 1..=seeds when `seeds` is given, otherwise the seeds and
    /// record length that resolve `resolve` on every judged line (the library's
    /// `size_for_resolution`, as the CLI's --resolve).
    #[pyo3(signature = (buffeting_speeds_m_s, flutter, vortex, vortex_speeds_m_s, seeds, record_s, dt_s, vortex_record_s, progress=None, resolve=None, judged_dofs=None, max_minutes=120.0))]
    #[allow(clippy::too_many_arguments)]
    fn verify(
        &self,
        py: Python<'_>,
        buffeting_speeds_m_s: Vec<f64>,
        flutter: bool,
        vortex: bool,
        vortex_speeds_m_s: Option<Vec<f64>>,
        seeds: Option<u64>,
        record_s: f64,
        dt_s: f64,
        vortex_record_s: f64,
        progress: Option<Py<PyAny>>,
        resolve: Option<f64>,
        judged_dofs: Option<Vec<String>>,
        max_minutes: f64,
    ) -> PyResult<VerifyHandle> {
        use spanwind::time::verify::{size_for_resolution, verify, verify_prepared, ResolveLimits};
        let c = &self.case;
        if let Some(seeds) = seeds {
            if !(2..=1000).contains(&seeds) {
                return Err(err(format!("seeds: {seeds} is out of range; expected 2 to 1000 records per speed (the sampling interval needs at least two)")));
            }
        }
        let mut judged = [true; 3];
        if let Some(d) = &judged_dofs {
            if d.is_empty() {
                return Err(err("dofs: empty; expected some of 'xi', 'eta', 'theta'"));
            }
            judged = [false; 3];
            for name in d {
                match name.as_str() {
                    "xi" => judged[0] = true,
                    "eta" => judged[1] = true,
                    "theta" => judged[2] = true,
                    other => {
                        return Err(err(format!(
                            "dofs: '{other}'; expected 'xi', 'eta' or 'theta'"
                        )))
                    }
                }
            }
        }
        if !(max_minutes.is_finite() && (0.01..=1e6).contains(&max_minutes)) {
            return Err(err(format!(
                "max_minutes: {max_minutes}; expected 0.01 to 1e6 minutes"
            )));
        }
        let mut plan = make_plan(
            c,
            buffeting_speeds_m_s,
            flutter,
            vortex,
            vortex_speeds_m_s,
            (1..=seeds.unwrap_or(8)).collect(),
            record_s,
            dt_s,
            vortex_record_s,
        )?;
        plan.judged_dofs = judged;
        let target = match (seeds, resolve) {
            (Some(_), Some(_)) => {
                return Err(err(
                    "seeds and resolve: give one (a fixed number of records, or the resolution that sizes them)",
                ))
            }
            (Some(_), None) => None,
            (None, r) => Some(r.unwrap_or(0.02)),
        };
        let v = match target {
            Some(t) if !plan.buffeting_speeds.is_empty() => {
                let sized = py
                    .detach(|| {
                        size_for_resolution(
                            c,
                            &plan,
                            t,
                            &ResolveLimits::default(),
                            60.0 * max_minutes,
                        )
                    })
                    .map_err(|e| err(format!("resolve: {e}")))?;
                let mut v = py.detach(|| {
                    let mut bar = Progress::new(progress);
                    verify_prepared(c, &sized.plan, &sized.setup, &sized.setups, |i, n| {
                        bar.set("records", i, n)
                    })
                });
                v.resolve = Some(sized.choice);
                v
            }
            _ => py.detach(|| {
                let mut bar = Progress::new(progress);
                verify(c, &plan, |i, n| bar.set("records", i, n))
            }),
        };
        Ok(VerifyHandle {
            case: c.clone(),
            buffeting_asked: !plan.buffeting_speeds.is_empty(),
            v,
        })
    }
}

/// A validated plan of the time-domain cross-check.
#[allow(clippy::too_many_arguments)]
fn make_plan(
    c: &Case,
    buffeting_speeds_m_s: Vec<f64>,
    flutter: bool,
    vortex: bool,
    vortex_speeds_m_s: Option<Vec<f64>>,
    seeds: Vec<u64>,
    record_s: f64,
    dt_s: f64,
    vortex_record_s: f64,
) -> PyResult<spanwind::time::verify::VerifyPlan> {
    use spanwind::time::verify::VerifyPlan;
    let speeds_ok =
        |v: &[f64]| v.len() <= 1000 && v.iter().all(|u| u.is_finite() && *u > 0.0 && *u <= 300.0);
    if !speeds_ok(&buffeting_speeds_m_s) {
        return Err(err(format!("buffeting_speeds_m_s: {buffeting_speeds_m_s:?}; expected at most 1000 speeds above 0 and at most 300 m/s")));
    }
    if let Some(v) = &vortex_speeds_m_s {
        if v.is_empty() || !speeds_ok(v) {
            return Err(err(format!(
                "vortex_speeds_m_s: {v:?}; expected 1 to 1000 speeds above 0 and at most 300 m/s"
            )));
        }
    }
    if c.analysis.output_nodes.is_empty() {
        return Err(err(format!(
            "{}: analysis.output_nodes: empty; expected at least one node id",
            c.path.display()
        )));
    }
    if !(2..=1000).contains(&seeds.len())
        || seeds
            .iter()
            .enumerate()
            .any(|(i, s)| seeds[..i].contains(s))
    {
        return Err(err(format!("seeds: {seeds:?}; expected 2 to 1000 distinct seeds (the sampling interval needs at least two records)")));
    }
    if !(dt_s.is_finite() && (1e-3..=10.0).contains(&dt_s)) {
        return Err(err(format!(
            "dt_s: {dt_s} is out of range; expected 0.001 to 10 s"
        )));
    }
    if !(record_s.is_finite() && record_s >= 20.0 * dt_s && record_s <= 1e6) {
        return Err(err(format!("record_s: {record_s} is out of range; expected a record of 20 time steps ({} s) to 1e6 s", 20.0 * dt_s)));
    }
    if !(vortex_record_s.is_finite() && vortex_record_s > 0.0 && vortex_record_s <= 1e6) {
        return Err(err(format!(
            "vortex_record_s: {vortex_record_s}; expected a positive length of at most 1e6 s"
        )));
    }
    let n_points = spanwind::time::synth::points(&c.model, &c.site, 1.0).len();
    let need =
        spanwind::time::synth::memory_estimate_bytes(n_points, (record_s * 1.2 / dt_s) as usize);
    if need > 8 << 30 {
        return Err(err(format!("record_s/dt_s: one record of {n_points} points needs about {:.2} GiB, above 8 GiB; expected a shorter record or a larger dt_s", need as f64 / (1u64 << 30) as f64)));
    }
    let plan = VerifyPlan {
        buffeting_speeds: buffeting_speeds_m_s,
        flutter,
        vortex,
        vortex_speeds: vortex_speeds_m_s,
        seeds,
        record_s,
        dt_s,
        vortex_record_s,
        judged_dofs: [true; 3],
    };
    Ok(plan)
}

/// The shared part of one case's verification, kept on a worker for its tasks.
#[pyclass(frozen, module = "spanwind._spanwind")]
struct SetupHandle {
    case: Case,
    plan: spanwind::time::verify::VerifyPlan,
    vs: spanwind::time::verify::VerifySetup,
}

#[pymethods]
impl SetupHandle {
    /// Check (a)'s records at one speed for `seeds` (JSON each; none at or past flutter).
    fn records(&self, py: Python<'_>, speed_m_s: f64, seeds: Vec<u64>) -> Vec<String> {
        use spanwind::time::verify::{buffeting_record, speed_setup};
        py.detach(|| {
            let Some(sp) = speed_setup(&self.case, speed_m_s) else {
                return vec![];
            };
            seeds
                .iter()
                .map(|&s| {
                    let r = buffeting_record(&self.case, &sp, s, &self.plan);
                    serde_json::to_string(&r).unwrap_or_default()
                })
                .collect()
        })
    }
    /// Check (b) (JSON).
    fn flutter(&self, py: Python<'_>) -> String {
        py.detach(|| {
            let f = spanwind::time::verify::flutter_check(&self.case, &self.vs, &self.plan);
            serde_json::to_string(&f).unwrap_or_default()
        })
    }
    /// Check (c) (JSON; null without vortex data or speeds).
    fn vortex(&self, py: Python<'_>) -> String {
        py.detach(|| {
            let v = if self.vs.vortex_speeds.is_empty() {
                None
            } else {
                spanwind::time::verify::vortex_check(
                    &self.case,
                    &self.vs.vortex_speeds,
                    &self.plan.seeds,
                    self.plan.vortex_record_s,
                    || (),
                )
            };
            serde_json::to_string(&v).unwrap_or_default()
        })
    }
    /// The verification from its parts, as the serial run assembles it.
    fn assemble(
        &self,
        py: Python<'_>,
        records: Vec<String>,
        flutter: &str,
        vortex: &str,
    ) -> PyResult<VerifyHandle> {
        let recs: Vec<spanwind::time::verify::RecordStats> = records
            .iter()
            .map(|r| serde_json::from_str(r))
            .collect::<Result<_, _>>()
            .map_err(|e| err(format!("records: {e}")))?;
        let fl = serde_json::from_str(flutter).map_err(|e| err(format!("flutter: {e}")))?;
        let vx = serde_json::from_str(vortex).map_err(|e| err(format!("vortex: {e}")))?;
        let v = py.detach(|| {
            spanwind::time::verify::assemble(&self.case, &self.vs, &self.plan, &recs, fl, vx)
        });
        Ok(VerifyHandle {
            case: self.case.clone(),
            buffeting_asked: !self.plan.buffeting_speeds.is_empty(),
            v,
        })
    }
}

/// A synthesised field kept for writing it as `spanwind synth` does.
#[pyclass(frozen, module = "spanwind._spanwind")]
struct FieldHandle {
    case: Case,
    speed_m_s: f64,
    field: spanwind::time::synth::Field,
}

#[pymethods]
impl FieldHandle {
    /// Writes the field to `path` as `spanwind synth --format csv|bin` does, with the JSON
    /// side file `path.json` (seed, points).
    fn write(&self, py: Python<'_>, path: PathBuf, format: &str) -> PyResult<()> {
        let bytes = match format {
            "csv" => spanwind::report::synth::csv(&self.case, &self.field).into_bytes(),
            "bin" => spanwind::report::synth::binary(&self.case, &self.field),
            f => return Err(err(format!("format: '{f}'; expected \"csv\" or \"bin\""))),
        };
        py.detach(|| -> Result<(), spanwind::report::ReportError> {
            spanwind::report::write_atomic(&path, &bytes)?;
            let meta = spanwind::report::synth::meta_json(
                &self.case,
                &self.case.path.display().to_string(),
                self.speed_m_s,
                &self.field,
            );
            let mut side = path.clone().into_os_string();
            side.push(".json");
            spanwind::report::write_atomic(
                &PathBuf::from(side),
                serde_json::to_string_pretty(&meta)
                    .unwrap_or_default()
                    .as_bytes(),
            )
        })
        .map_err(err)
    }
    /// The check charts of `spanwind synth --plots DIR` (one record).
    fn write_plots(&self, py: Python<'_>, dir: PathBuf) -> PyResult<()> {
        py.detach(|| {
            spanwind::report::synth::plots(
                std::slice::from_ref(&self.field),
                &self.case.site.coherence,
                &dir,
            )
        })
        .map_err(err)
    }
}

/// The result of a sweep: arrays for Python and the report files of `spanwind run`.
#[pyclass(frozen, module = "spanwind._spanwind")]
struct SweepHandle {
    case: Case,
    sweep: Sweep,
    near: Vec<NearSpectrum>,
}

const DOFS: [&str; 3] = ["xi", "eta", "theta"];

/// The index of a statistic in (rms, peak factor, peak).
fn statistic(what: &str) -> PyResult<usize> {
    match what {
        "rms" => Ok(0),
        "peak_factor" => Ok(1),
        "peak" => Ok(2),
        _ => Err(err(format!(
            "what: '{what}'; expected rms, peak_factor or peak"
        ))),
    }
}

#[pymethods]
impl SweepHandle {
    /// summary.json of `spanwind run`, as text.
    fn summary_json(&self) -> String {
        serde_json::to_string_pretty(&self.sweep).unwrap_or_default()
    }
    /// Writes every file of `spanwind run` into `out` (the same bytes).
    fn write(&self, py: Python<'_>, out: PathBuf) -> PyResult<()> {
        py.detach(|| spanwind::report::run::write(&self.case, &self.sweep, &self.near, &out))
            .map_err(err)
    }
    fn warnings(&self) -> Vec<String> {
        self.sweep.warnings.clone()
    }
    #[getter]
    fn speeds_m_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.sweep.speeds.iter().map(|s| s.speed_m_s).collect())
    }
    #[getter]
    fn stable(&self) -> Vec<bool> {
        self.sweep.speeds.iter().map(|s| s.stable).collect()
    }
    #[getter]
    fn output_node_ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let n = &self.case.model.nodes;
        PyArray1::from_vec(
            py,
            self.case
                .analysis
                .output_nodes
                .iter()
                .map(|&k| n[k].id)
                .collect(),
        )
    }
    /// One buffeting statistic, speeds × output nodes × DOF (ξ, η, θ) × (displacement,
    /// velocity, acceleration); NaN at speeds at or above flutter or divergence. `what`: "rms"
    /// (Eq. 57-58), "peak_factor" (Eq. 63), "peak".
    fn stats<'py>(&self, py: Python<'py>, what: &str) -> PyResult<Bound<'py, PyArray4<f64>>> {
        let which = statistic(what)?;
        let s = &self.sweep;
        let no = self.case.analysis.output_nodes.len();
        let mut a = Array4::<f64>::from_elem((s.speeds.len(), no, 3, 3), f64::NAN);
        for (i, sp) in s.speeds.iter().enumerate() {
            for (k, n) in sp.nodes.iter().enumerate().take(no) {
                for (d, st) in [&n.xi, &n.eta, &n.theta].into_iter().enumerate() {
                    let v = [st.rms, st.peak_factor, st.peak][which];
                    for g in 0..3 {
                        a[[i, k, d, g]] = v[g];
                    }
                }
            }
        }
        Ok(a.into_pyarray(py))
    }
    /// Mean zero up-crossing rate of displacement (Eq. 62), speeds × output nodes × DOF, Hz.
    #[getter]
    fn upcrossing_hz<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let s = &self.sweep;
        let no = self.case.analysis.output_nodes.len();
        let mut a = Array3::<f64>::from_elem((s.speeds.len(), no, 3), f64::NAN);
        for (i, sp) in s.speeds.iter().enumerate() {
            for (k, n) in sp.nodes.iter().enumerate().take(no) {
                for (d, st) in [&n.xi, &n.eta, &n.theta].into_iter().enumerate() {
                    a[[i, k, d]] = st.upcrossing_hz[0];
                }
            }
        }
        a.into_pyarray(py)
    }
    /// Static response (Eq. 64-65), speeds × output nodes × (ξ m, η m, θ rad).
    #[getter]
    fn static_response<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let s = &self.sweep;
        let no = s
            .speeds
            .iter()
            .map(|sp| sp.static_response.len())
            .max()
            .unwrap_or(0);
        let mut a = Array3::<f64>::from_elem((s.speeds.len(), no, 3), f64::NAN);
        for (i, sp) in s.speeds.iter().enumerate() {
            for (k, n) in sp.static_response.iter().enumerate() {
                a[[i, k, 0]] = n.xi;
                a[[i, k, 1]] = n.eta;
                a[[i, k, 2]] = n.theta;
            }
        }
        a.into_pyarray(py)
    }
    #[getter]
    fn static_node_ids(&self) -> Vec<i64> {
        self.sweep
            .speeds
            .iter()
            .map(|sp| {
                sp.static_response
                    .iter()
                    .map(|n| n.node)
                    .collect::<Vec<_>>()
            })
            .max_by_key(|v| v.len())
            .unwrap_or_default()
    }
    /// In-wind modes (p-k, Eq. 17-20): (speeds_m_s, frequency_hz speeds × modes, damping
    /// ratio speeds × modes); NaN where a branch ended.
    #[allow(clippy::type_complexity)]
    fn modes<'py>(
        &self,
        py: Python<'py>,
    ) -> (
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
    ) {
        let m = &self.sweep.modes;
        let mm = m.frequency_hz.first().map_or(0, |r| r.len());
        let grid = |rows: &Vec<Vec<f64>>| {
            let v: Vec<f64> = rows.iter().flat_map(|r| r.iter().copied()).collect();
            Array2::from_shape_vec((rows.len(), mm), v).expect("speeds × modes")
        };
        (
            PyArray1::from_vec(py, m.speeds_m_s.clone()),
            grid(&m.frequency_hz).into_pyarray(py),
            grid(&m.damping).into_pyarray(py),
        )
    }
    /// Displacement spectra of the output DOFs at sweep speed `i` (Eq. 54-56): (frequency
    /// grid Hz, output nodes × DOF × frequencies, unit²/Hz). Empty at unstable speeds.
    fn spectra<'py>(
        &self,
        py: Python<'py>,
        i: usize,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray3<f64>>)> {
        let sp = self.sweep.speeds.get(i).ok_or_else(|| {
            err(format!(
                "i: {i}; expected a speed index below {}",
                self.sweep.speeds.len()
            ))
        })?;
        let nf = sp.grid_hz.len();
        let no = sp.spectra.len() / 3;
        let v: Vec<f64> = sp.spectra.iter().flat_map(|r| r.iter().copied()).collect();
        let a = Array3::from_shape_vec((no, 3, nf), v).map_err(err)?;
        Ok((
            PyArray1::from_vec(py, sp.grid_hz.clone()),
            a.into_pyarray(py),
        ))
    }
    /// Modal correlation coefficients μ_(γ) (Eq. 60) at speed `i`: (displacement, velocity,
    /// acceleration) × modes × modes.
    fn modal_correlation<'py>(
        &self,
        py: Python<'py>,
        i: usize,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let sp = self.sweep.speeds.get(i).ok_or_else(|| {
            err(format!(
                "i: {i}; expected a speed index below {}",
                self.sweep.speeds.len()
            ))
        })?;
        let g = sp.modal_correlation.len();
        let m = sp.modal_correlation.first().map_or(0, |r| r.len());
        let v: Vec<f64> = sp
            .modal_correlation
            .iter()
            .flat_map(|r| r.iter().flat_map(|c| c.iter().copied()))
            .collect();
        Ok(Array3::from_shape_vec((g, m, m), v)
            .map_err(err)?
            .into_pyarray(py))
    }
    /// RMS of each modal coordinate (Eq. 57), speeds × modes; NaN at unstable speeds.
    #[getter]
    fn modal_rms<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let s = &self.sweep;
        let m = self.case.model.modes.len();
        let mut a = Array2::<f64>::from_elem((s.speeds.len(), m), f64::NAN);
        for (i, sp) in s.speeds.iter().enumerate() {
            for (j, v) in sp.modal_rms.iter().enumerate().take(m) {
                a[[i, j]] = *v;
            }
        }
        a.into_pyarray(py)
    }
    /// Response by mechanism (thesis ch. 3 and Eq. 119): speeds × output nodes × DOF ×
    /// (buffeting, signature, vortex, combined) × (displacement, velocity, acceleration);
    /// `what` = "rms", "peak_factor" or "peak".
    fn mechanisms<'py>(&self, py: Python<'py>, what: &str) -> PyResult<Bound<'py, PyArray5<f64>>> {
        let which = statistic(what)?;
        let s = &self.sweep;
        let no = self.case.analysis.output_nodes.len();
        let mut a = Array5::<f64>::from_elem((s.speeds.len(), no, 3, 4, 3), f64::NAN);
        for (i, sp) in s.speeds.iter().enumerate() {
            for (k, nm) in sp.mechanisms.iter().enumerate().take(no) {
                for (d, dm) in [&nm.xi, &nm.eta, &nm.theta].into_iter().enumerate() {
                    for (j, m) in [&dm.buffeting, &dm.signature, &dm.vortex, &dm.combined]
                        .into_iter()
                        .enumerate()
                    {
                        let v = [m.rms, m.peak_factor, m.peak][which];
                        for g in 0..3 {
                            a[[i, k, d, j, g]] = v[g];
                        }
                    }
                }
            }
        }
        Ok(a.into_pyarray(py))
    }
    #[getter]
    fn dof_names(&self) -> Vec<&'static str> {
        DOFS.to_vec()
    }
}

/// The result of the time-domain cross-check.
#[pyclass(frozen, module = "spanwind._spanwind")]
struct VerifyHandle {
    case: Case,
    buffeting_asked: bool,
    v: spanwind::time::verify::Verification,
}

#[pymethods]
impl VerifyHandle {
    /// verify.json of `spanwind verify`, as text.
    fn json(&self) -> String {
        serde_json::to_string_pretty(&self.v).unwrap_or_default()
    }
    #[getter]
    fn passed(&self) -> bool {
        self.v.pass()
    }
    /// Writes verify.md, verify.json and the charts of `spanwind verify` into `out`.
    fn write(&self, py: Python<'_>, out: PathBuf) -> PyResult<()> {
        py.detach(|| {
            spanwind::report::verify::write(&self.case, &self.v, self.buffeting_asked, &out)
        })
        .map_err(err)
    }
}

/// A trigger-release record of the section-model rig (thesis §4.1): two accelerometer
/// channels with the truth in its metadata.
#[pyclass(frozen, skip_from_py_object, module = "spanwind._spanwind")]
#[derive(Clone)]
struct RecordHandle {
    rec: spanwind::rig::Record,
}

#[pymethods]
impl RecordHandle {
    #[getter]
    fn speed_m_s(&self) -> f64 {
        self.rec.meta.speed_m_s
    }
    #[getter]
    fn seed(&self) -> u64 {
        self.rec.meta.seed
    }
    #[getter]
    fn dt_s(&self) -> f64 {
        self.rec.dt_s
    }
    /// The two channels (windward, leeward), samples × 2, m/s².
    #[getter]
    fn samples<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let v: Vec<f64> = self.rec.samples.iter().flat_map(|s| *s).collect();
        Array2::from_shape_vec((self.rec.samples.len(), 2), v)
            .expect("samples × 2")
            .into_pyarray(py)
    }
    /// The metadata (rig, instruments, truth) as JSON text.
    fn meta_json(&self) -> String {
        serde_json::to_string(&self.rec.meta).unwrap_or_default()
    }
    /// The record as the CSV text `spanwind rig` writes.
    fn to_csv(&self) -> String {
        self.rec.to_csv()
    }
}

/// Reads a record written by `spanwind rig` (or `Record.to_csv`).
#[pyfunction]
fn read_record(path: PathBuf) -> PyResult<RecordHandle> {
    let text =
        std::fs::read_to_string(&path).map_err(|e| err(format!("{}: {e}", path.display())))?;
    spanwind::rig::Record::from_csv(&text)
        .map(|rec| RecordHandle { rec })
        .map_err(|e| err(format!("{}: {e}", path.display())))
}

/// Trigger-release tests of the rig of a rig file at each speed, `repeats` each (seed
/// `seed + i·repeats + k` for repeat k at the i-th speed, `rig::record_seed`): the records of `spanwind rig`, in speed-major order; a speed at or
/// beyond the rig's flutter gives no record (its speed is listed in the second value).
#[pyfunction]
#[pyo3(signature = (rig_file, speeds_m_s, repeats, record_s, seed, simulator, progress=None))]
#[allow(clippy::too_many_arguments)]
fn rig(
    py: Python<'_>,
    rig_file: PathBuf,
    speeds_m_s: Vec<f64>,
    repeats: u64,
    record_s: f64,
    seed: u64,
    simulator: &str,
    progress: Option<Py<PyAny>>,
) -> PyResult<(Vec<RecordHandle>, Vec<f64>)> {
    use spanwind::rig::Simulator;
    let (r, inst, exc) = spanwind::rig::file::load_rig(&rig_file).map_err(|e| err(e.0))?;
    let sim = match simulator {
        "rapier" => Simulator::Rapier,
        "state_space" => Simulator::StateSpace,
        s => {
            return Err(err(format!(
                "simulator: '{s}'; expected \"rapier\" or \"state_space\""
            )))
        }
    };
    if speeds_m_s.is_empty()
        || speeds_m_s.len() > 1000
        || !speeds_m_s
            .iter()
            .all(|u| u.is_finite() && (0.0..=300.0).contains(u))
    {
        return Err(err(format!(
            "speeds_m_s: {speeds_m_s:?}; expected 1 to 1000 speeds of 0 to 300 m/s"
        )));
    }
    if !(record_s.is_finite() && (0.1..=600.0).contains(&record_s)) {
        return Err(err(format!(
            "record_s: {record_s} is out of range; expected 0.1 to 600 s"
        )));
    }
    if !(1..=1000).contains(&repeats) {
        return Err(err(format!(
            "repeats: {repeats} is out of range; expected 1 to 1000 releases per speed"
        )));
    }
    let steps = speeds_m_s.len() as f64
        * repeats as f64
        * record_s
        * inst.sample_rate_hz
        * inst.averaging as f64;
    if steps > 2e10 {
        return Err(err(format!("speeds_m_s/repeats/record_s: {steps:.2e} simulation steps; expected at most 2e10: fewer speeds, repeats or a shorter record")));
    }
    Ok(py.detach(|| {
        let mut bar = Progress::new(progress);
        let total = speeds_m_s.len() * repeats as usize;
        let mut out = Vec::new();
        let mut skipped = Vec::new();
        let mut done = 0;
        for (i, &u) in speeds_m_s.iter().enumerate() {
            for k in 0..repeats {
                let s = spanwind::rig::record_seed(seed, i, repeats, k);
                match spanwind::rig::run(&r, &inst, u, s, sim, exc.as_ref(), record_s) {
                    Some(rec) => out.push(RecordHandle { rec }),
                    None => {
                        skipped.push(u);
                        break;
                    }
                }
                done += 1;
                bar.set("records", done, total);
            }
        }
        (out, skipped)
    }))
}

/// A records × K array from one fixed-size row per record.
fn rows<'py, const K: usize>(
    py: Python<'py>,
    it: impl ExactSizeIterator<Item = [f64; K]>,
) -> Bound<'py, PyArray2<f64>> {
    let n = it.len();
    let v: Vec<f64> = it.flatten().collect();
    Array2::from_shape_vec((n, K), v)
        .expect("records × K")
        .into_pyarray(py)
}

/// The result of identifying a set of records.
#[pyclass(frozen, module = "spanwind._spanwind")]
struct IdentifyHandle {
    results: Vec<(spanwind::rig::Record, spanwind::ident::Identified)>,
}

#[pymethods]
impl IdentifyHandle {
    /// identify.json of `spanwind identify` (every identified record), as text.
    fn json(&self) -> String {
        serde_json::to_string_pretty(&self.results.iter().map(|r| &r.1).collect::<Vec<_>>())
            .unwrap_or_default()
    }
    /// Flow speeds of the identified records, m/s.
    #[getter]
    fn speeds_m_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.results.iter().map(|r| r.1.speed_m_s).collect())
    }
    #[getter]
    fn seeds(&self) -> Vec<u64> {
        self.results.iter().map(|r| r.0.meta.seed).collect()
    }
    /// Identified H1*-H4*, A1*-A4* (Eq. 100), records × 8.
    #[getter]
    fn derivatives<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows(py, self.results.iter().map(|r| r.1.derivatives))
    }
    /// The rig's true derivatives at the in-wind frequencies, records × 8.
    #[getter]
    fn truth<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows(py, self.results.iter().map(|r| r.0.meta.truth.derivatives))
    }
    /// Reduced velocities U/(nB) of the heave and torsion modes, records × 2.
    #[getter]
    fn reduced_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows(py, self.results.iter().map(|r| r.1.reduced_velocity))
    }
    /// Identified in-wind damping ratios (heave, torsion), records × 2.
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows(py, self.results.iter().map(|r| r.1.damping))
    }
    /// Cramér–Rao standard errors of H1*-A4* (the output-error estimate), records × 8; None
    /// when a record has none (IV, OLS).
    #[getter]
    fn standard_error<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        let se: Option<Vec<[f64; 8]>> = self.results.iter().map(|r| r.1.standard_error).collect();
        se.map(|v| rows(py, v.into_iter()))
    }
    #[getter]
    fn names(&self) -> Vec<&'static str> {
        spanwind::rig::truth::NAMES.to_vec()
    }
    /// Writes the files of `spanwind identify` into `dir`; returns the table it prints.
    fn write(&self, py: Python<'_>, dir: PathBuf) -> PyResult<String> {
        py.detach(|| spanwind::report::identify::write(&self.results, &dir))
            .map_err(err)
    }
}

/// Identifies H1*-H4*, A1*-A4* from rig records by the instrumental-variable method of
/// thesis §4.1.3 (Eq. 104-116, 110, 100) or ordinary least squares (Eq. 111). Records that do
/// not converge are left out and named in the returned warnings.
#[pyfunction]
#[pyo3(signature = (records, method, shift_s, samples, band_hz, decimate))]
fn identify(
    py: Python<'_>,
    records: Vec<PyRef<'_, RecordHandle>>,
    method: &str,
    shift_s: f64,
    samples: Option<usize>,
    band_hz: Option<(f64, f64)>,
    decimate: usize,
) -> PyResult<(IdentifyHandle, Vec<String>)> {
    use spanwind::ident::{IdentOptions, Method};
    let method = match method {
        "output_error" | "oe" => Method::OutputError,
        "iv" => Method::Iv,
        "ols" => Method::Ols,
        m => {
            return Err(err(format!(
                "method: '{m}'; expected \"output_error\", \"iv\" or \"ols\""
            )))
        }
    };
    if !(shift_s.is_finite() && (0.0..=600.0).contains(&shift_s)) {
        return Err(err(format!(
            "shift_s: {shift_s} is out of range; expected 0 to 600 s past the trigger"
        )));
    }
    if !(1..=1000).contains(&decimate) {
        return Err(err(format!(
            "decimate: {decimate} is out of range; expected 1 to 1000 samples per block"
        )));
    }
    if let Some(n) = samples {
        if !(16..=100_000_000).contains(&n) {
            return Err(err(format!(
                "samples: {n} is out of range; expected 16 to 1e8 samples"
            )));
        }
    }
    if let Some((lo, hi)) = band_hz {
        if !(lo >= 0.0 && hi > lo && hi.is_finite()) {
            return Err(err(format!(
                "band_hz: ({lo}, {hi}); expected (lo, hi) in Hz with 0 ≤ lo < hi"
            )));
        }
    }
    if records.is_empty() {
        return Err(err("records: empty; expected at least one rig record"));
    }
    let opt = IdentOptions {
        method,
        band_hz,
        shift_s,
        samples,
        decimate,
        ..Default::default()
    };
    let recs: Vec<spanwind::rig::Record> = records.iter().map(|r| r.rec.clone()).collect();
    let (results, warnings) = py.detach(|| {
        let mut results = Vec::new();
        let mut warnings = Vec::new();
        for rec in recs {
            match spanwind::ident::identify(&rec, &opt) {
                Ok(id) if !id.converged => warnings.push(format!(
                    "record at {} m/s, seed {}: the IV iterations did not converge; left out",
                    rec.meta.speed_m_s, rec.meta.seed
                )),
                Ok(id) => results.push((rec, id)),
                Err(e) => warnings.push(format!(
                    "record at {} m/s, seed {}: not identified: {e}",
                    rec.meta.speed_m_s, rec.meta.seed
                )),
            }
        }
        (results, warnings)
    });
    if results.is_empty() {
        return Err(err("no record could be identified"));
    }
    Ok((IdentifyHandle { results }, warnings))
}

#[pymodule]
fn _spanwind(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SpanwindError", m.py().get_type::<SpanwindError>())?;
    m.add_class::<CaseHandle>()?;
    m.add_class::<SweepHandle>()?;
    m.add_class::<VerifyHandle>()?;
    m.add_class::<FieldHandle>()?;
    m.add_class::<SetupHandle>()?;
    m.add_class::<RecordHandle>()?;
    m.add_class::<IdentifyHandle>()?;
    m.add_function(wrap_pyfunction!(load_case, m)?)?;
    m.add_function(wrap_pyfunction!(case_from_json, m)?)?;
    m.add_function(wrap_pyfunction!(read_record, m)?)?;
    m.add_function(wrap_pyfunction!(rig, m)?)?;
    m.add_function(wrap_pyfunction!(identify, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
