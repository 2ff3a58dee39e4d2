//! From the schema to the validated model.

use super::csvio::{read_numeric, NumericCsv};
use super::parse::{deserialize_located, parse_range};
use super::problems::{CaseError, Problems};
use super::schema::*;
use super::{Analysis, Case};
use crate::aero::{
    Admittance, AdmittanceSet, ApparentMass, DerivativeSource, DerivativeTable, Extrapolation,
    GlobalCoefficients, SectionAero, StaticCoefficients, Table1d,
};
use crate::structure::geometry::{cable_interference, line_interference};
use crate::structure::modes::{mass_normalise, member_mass_weights, modal_mass};
use crate::structure::{Member, MemberKind, ModalMass, Model, Modes, Node, WindFrame};
use crate::wind::{CoherenceModel, Profile, Site, TurbulenceModel, UwModel};
use nalgebra::DMatrix;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Loads a case from TOML text; `path` names the file in messages and anchors relative paths.
pub fn load_str(text: &str, path: &Path) -> Result<Case, CaseError> {
    load_with_tables(text, path, &HashMap::new())
}

/// Loads a case from TOML text whose CSV tables (nodes, mode shapes, mode properties, flutter
/// derivatives, admittances) may be given in memory: a file name of the case found among
/// `tables` is taken from there instead of the disk, and validated in the same way (a bad cell
/// is reported as `NAME: row R, column C`). The front end for models built from arrays
/// (Python's `Case.from_arrays`) without writing files.
pub fn load_with_tables(
    text: &str,
    path: &Path,
    tables: &HashMap<String, NumericCsv>,
) -> Result<Case, CaseError> {
    let mut unknown = Vec::new();
    let de = toml::Deserializer::parse(text).map_err(|e| toml_error(path, text, e))?;
    let file: CaseFile = deserialize_located(de, &mut unknown).map_err(|(p, e)| {
        let mut err = toml_error(path, text, e);
        if let (Some(field), Some(pb)) = (p, err.problems.first_mut()) {
            // "members[0].width_m (line 32)": the field path a person looks for first.
            pb.field = format!("{field} ({})", pb.field);
        }
        err
    })?;
    build_case(file, unknown, path, tables)
}

/// Loads a case from a JSON document with the keys of a case file (the front end of cases
/// built in memory: Python's `Case.from_arrays`), and its tables as [`load_with_tables`]
/// takes them. The same schema and validation as a TOML file; a message names the field path
/// (`members[0].width_m`), never a line of a document the user did not write.
pub fn load_json_with_tables(
    json: &str,
    path: &Path,
    tables: &HashMap<String, NumericCsv>,
) -> Result<Case, CaseError> {
    let mut unknown = Vec::new();
    let mut de = serde_json::Deserializer::from_str(json);
    let file: CaseFile = deserialize_located(&mut de, &mut unknown).map_err(|(p, e)| {
        let msg = e.to_string();
        // serde_json appends " at line L column C" of its own text: not the user's.
        let msg = msg.split(" at line ").next().unwrap_or(&msg).to_string();
        CaseError::single(
            path,
            p.unwrap_or_else(|| "document".into()),
            format!("{msg}; expected the case-file keys and types (see \"Case files\" in the user guide)"),
        )
    })?;
    build_case(file, unknown, path, tables)
}

fn build_case(
    file: CaseFile,
    unknown: Vec<String>,
    path: &Path,
    tables: &HashMap<String, NumericCsv>,
) -> Result<Case, CaseError> {
    let mut pr = Problems::default();
    for u in unknown {
        pr.push(path, &u, "unknown key; expected one of the keys documented in the README's \"Case files\" section");
    }
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let ctx = Ctx { path, base, tables };

    let (site, frame) = ctx.site(&file.site, &mut pr);
    let nodes_all = ctx.nodes(&file.nodes, &mut pr);
    let members_raw = ctx.members(&file.members, &nodes_all, &frame, &mut pr);
    let output_ids = file.analysis.output_nodes.clone().unwrap_or_default();
    // Every report, chart and check reads the response at the output nodes.
    if output_ids.is_empty() {
        pr.push(
            path,
            "analysis.output_nodes",
            format!(
                "{}; expected at least one node id whose response is reported, e.g. output_nodes = [{}]",
                if file.analysis.output_nodes.is_some() { "empty" } else { "missing" },
                nodes_all.first().map(|n| n.id).unwrap_or(1)
            ),
        );
    }
    for (i, id) in output_ids.iter().enumerate() {
        if !nodes_all.iter().any(|n| n.id == *id) {
            pr.push(
                path,
                format!("analysis.output_nodes[{i}]"),
                format!("node {id} is not defined; expected a node id of [nodes]"),
            );
        }
    }
    // Keep only the nodes that are loaded or reported (thesis §2.4), in their original order.
    let mut used = vec![false; nodes_all.len()];
    for m in &members_raw {
        for &k in &m.nodes {
            used[k] = true;
        }
    }
    for id in &output_ids {
        if let Some(k) = nodes_all.iter().position(|n| n.id == *id) {
            used[k] = true;
        }
    }
    let mut remap = vec![usize::MAX; nodes_all.len()];
    let mut nodes = Vec::new();
    for (k, n) in nodes_all.iter().enumerate() {
        if used[k] {
            remap[k] = nodes.len();
            nodes.push(n.clone());
        }
    }
    let members: Vec<Member> = members_raw
        .into_iter()
        .map(|mut m| {
            m.nodes.iter_mut().for_each(|k| *k = remap[*k]);
            m
        })
        .collect();
    let modes = ctx.modes(&file.modes, &nodes, &members, &mut pr);
    let mut analysis = ctx.analysis(&file.analysis, &nodes, &output_ids, &mut pr);
    // The spectral integrals (Eq. 57, 59) stop at frequency_max_hz: a mode at or near it
    // would lose its resonant response without a word.
    if let Some((j, fj)) = modes
        .frequencies_hz
        .iter()
        .copied()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(&b.1))
    {
        if RESONANCE_HEADROOM * fj > analysis.frequency_max_hz {
            pr.push(
                path,
                "analysis.frequency_max_hz",
                format!(
                    "{} Hz is not above the modes: mode {} is at {fj} Hz, so its resonance would be cut from the response spectra; expected at least {RESONANCE_HEADROOM} × the highest mode frequency ({} Hz), or leave the mode out (modes.select)",
                    super::problems::fmt_value(analysis.frequency_max_hz),
                    j + 1,
                    super::problems::fmt_value(RESONANCE_HEADROOM * fj),
                ),
            );
        }
    }
    // The work a fixed grid implies (freq::grid: the background plus a band of up to ±0.3 n_i
    // at resonance_step_hz around every mode, at every speed), counted before any is done.
    if analysis.frequency_grid == super::FrequencyGrid::Fixed
        && analysis.frequency_step_hz > 0.0
        && analysis.resonance_step_hz > 0.0
    {
        let background = (analysis.frequency_max_hz - analysis.frequency_min_hz).max(0.0)
            / analysis.frequency_step_hz;
        let bands: f64 = modes
            .frequencies_hz
            .iter()
            .map(|n| 0.6 * n / analysis.resonance_step_hz)
            .sum();
        let total = (background + bands) * analysis.wind_speeds_m_s.len().max(1) as f64;
        if total > MAX_FIXED_GRID_POINTS {
            pr.push(
                path,
                "analysis.frequency_step_hz",
                format!(
                    "{} Hz (resonance_step_hz {} Hz) gives a fixed grid of about {:.2e} frequencies over {} speed(s); expected at most {MAX_FIXED_GRID_POINTS:e} in all (hours of work): coarser steps, or frequency_grid = \"adaptive\"",
                    super::problems::fmt_value(analysis.frequency_step_hz),
                    super::problems::fmt_value(analysis.resonance_step_hz),
                    total,
                    analysis.wind_speeds_m_s.len().max(1)
                ),
            );
        }
    }
    if file.analysis.frequency_min_hz.is_none() && pr.is_empty() {
        analysis.frequency_min_hz = automatic_frequency_min(&site, &analysis);
    }
    let model = Model {
        nodes,
        members,
        modes,
        frame,
    };
    let title = file.title.unwrap_or_else(|| path.display().to_string());
    let notes = std::mem::take(&mut pr.notes);
    pr.finish(Case {
        title,
        path: path.to_path_buf(),
        site,
        model,
        analysis,
        notes,
    })
}

fn toml_error(path: &Path, text: &str, e: toml::de::Error) -> CaseError {
    let field = match e.span() {
        Some(s) => {
            let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
            format!("line {line}")
        }
        None => "syntax".into(),
    };
    let msg = e.message().trim().replace('\n', " ");
    CaseError::single(
        path,
        field,
        format!("{msg}; expected a valid case file (see the README's \"Case files\")"),
    )
}

struct Ctx<'a> {
    path: &'a Path,
    base: PathBuf,
    /// In-memory tables by the name the case gives them (see [`load_with_tables`]).
    tables: &'a HashMap<String, NumericCsv>,
}

impl Ctx<'_> {
    fn resolve(&self, rel: &str) -> PathBuf {
        let p = Path::new(rel);
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.base.join(p)
        }
    }

    /// Reads a CSV named in field `field`, recording a problem if it is missing or bad.
    fn csv(&self, rel: &str, field: &str, pr: &mut Problems) -> Option<(PathBuf, NumericCsv)> {
        if let Some(t) = self.tables.get(rel) {
            return Some((PathBuf::from(rel), t.clone()));
        }
        let p = self.resolve(rel);
        if rel.trim().is_empty() {
            pr.push(self.path, field, "empty; expected the name of a CSV file (relative paths start at the case file's folder)");
            return None;
        }
        if let Some(why) = super::files::unreadable(
            &p,
            "a CSV file (relative paths start at the case file's folder)",
        ) {
            pr.push(self.path, field, format!("file '{}' {why}", p.display()));
            return None;
        }
        match read_numeric(&p) {
            Ok(t) => Some((p, t)),
            Err(e) => {
                pr.extend(e);
                None
            }
        }
    }

    fn site(&self, s: &SiteFile, pr: &mut Problems) -> (Site, WindFrame) {
        let f = self.path;
        // Both hemispheres: the Coriolis parameter is taken from |φ| (Eq. 22). The ESDU profile
        // needs it away from the equator; a uniform profile does not use it.
        pr.range(
            f,
            "site.latitude_deg",
            s.latitude_deg,
            -90.0,
            90.0,
            "degrees (north positive)",
        );
        if s.z0_m.is_some() && s.latitude_deg.is_finite() && s.latitude_deg.abs() < 1.0 {
            pr.push(f, "site.latitude_deg", format!("{} is out of range for the ESDU 85020 profile; expected |latitude| of 1 to 90 degrees (at the equator the Coriolis parameter and with it the boundary-layer height are undefined)", s.latitude_deg));
        }
        pr.range(
            f,
            "site.reference_height_m",
            s.reference_height_m,
            1.0,
            1000.0,
            "m above the ground",
        );
        pr.check(
            s.air_density_kg_m3 > 0.5 && s.air_density_kg_m3 < 2.0,
            f,
            "site.air_density_kg_m3",
            s.air_density_kg_m3,
            "kg/m³ between 0.5 and 2 (air is about 1.25)",
        );
        let profile = match s.z0_m {
            Some(z0) => {
                pr.check(
                    z0 > 0.0 && z0 < 5.0,
                    f,
                    "site.z0_m",
                    z0,
                    "a roughness length in m between 0 and 5 (open sea 0.003, open country 0.05)",
                );
                if z0 > 0.0 && z0 < s.reference_height_m {
                    Profile::Log { z0_m: z0 }
                } else {
                    if z0 >= s.reference_height_m {
                        pr.push(f, "site.z0_m", format!("{z0} m is not below the reference height {} m; expected z0 much smaller than the heights", s.reference_height_m));
                    }
                    Profile::Uniform
                }
            }
            None => Profile::Uniform,
        };
        let along_axis = match s.wind_along.as_str() {
            "x" => 0,
            "y" => 1,
            other => {
                pr.push(f, "site.wind_along", format!("'{other}'; expected \"x\" or \"y\", the horizontal axis the mean wind blows along"));
                0
            }
        };
        let has_ustar = s.z0_m.is_some() || s.ustar_m_s.is_some();
        let uw_name = s
            .uw_cospectrum
            .clone()
            .unwrap_or_else(|| if has_ustar { "kaimal" } else { "none" }.into());
        let uw = match uw_name.as_str() {
            "kaimal" => UwModel::Kaimal,
            "none" => UwModel::None,
            other => {
                pr.push(
                    f,
                    "site.uw_cospectrum",
                    format!("'{other}'; expected \"kaimal\" (Eq. 41) or \"none\""),
                );
                UwModel::None
            }
        };
        let t = &s.turbulence;
        let turbulence = match t.model.as_str() {
            "esdu85020" => {
                if s.z0_m.is_none() {
                    pr.push(
                        f,
                        "site.turbulence.model",
                        "esdu85020 needs the log profile; expected site.z0_m to be given",
                    );
                }
                TurbulenceModel::Esdu85020
            }
            m @ ("von_karman" | "kaimal") => {
                // `zero_ok`: intensities may be 0 (one-component turbulence, as section
                // benchmarks specify); length scales must be positive. A bad value is reported
                // once and replaced by a neutral one that raises no second message.
                let mut need = |v: Option<f64>, key: &str, what: &str, zero_ok: bool| -> f64 {
                    match v {
                        Some(x) if x.is_finite() && (x > 0.0 || (zero_ok && x == 0.0)) => x,
                        Some(x) => {
                            pr.push(
                                f,
                                format!("site.turbulence.{key}"),
                                format!(
                                    "{} is out of range; expected {what}",
                                    super::problems::fmt_value(x)
                                ),
                            );
                            if zero_ok {
                                0.0
                            } else {
                                1.0
                            }
                        }
                        None => {
                            pr.push(
                                f,
                                format!("site.turbulence.{key}"),
                                format!("missing; the {m} model needs {what}"),
                            );
                            if zero_ok {
                                0.0
                            } else {
                                1.0
                            }
                        }
                    }
                };
                let intensity = "a turbulence intensity as a fraction, 0 or more (0.1 = 10 %; 0 turns the component off)";
                let iu = need(t.iu, "iu", intensity, true);
                let iw = need(t.iw, "iw", intensity, true);
                let mut xlu_m = need(t.xlu_m, "xlu_m", "a length scale in m, above 0", false);
                let mut xlw_m = need(t.xlw_m, "xlw_m", "a length scale in m, above 0", false);
                // Integral length scales of the atmosphere: metres to a few kilometres.
                for (v, k) in [(&mut xlu_m, "xlu_m"), (&mut xlw_m, "xlw_m")] {
                    if !(MIN_LENGTH_SCALE_M..=MAX_LENGTH_SCALE_M).contains(v) {
                        pr.push(f, format!("site.turbulence.{k}"), format!("{} is out of range; expected an integral length scale of {MIN_LENGTH_SCALE_M} to {MAX_LENGTH_SCALE_M:e} m", super::problems::fmt_value(*v)));
                        *v = 100.0;
                    }
                }
                for (v, k) in [(iu, "iu"), (iw, "iw")] {
                    if v >= 1.0 {
                        pr.push(f, format!("site.turbulence.{k}"), format!("{} is out of range; expected a fraction below 1 (was it given in per cent?)", super::problems::fmt_value(v)));
                    }
                }
                if m == "kaimal" {
                    TurbulenceModel::Kaimal {
                        iu,
                        iw,
                        xlu_m,
                        xlw_m,
                    }
                } else {
                    TurbulenceModel::VonKarman {
                        iu,
                        iw,
                        xlu_m,
                        xlw_m,
                    }
                }
            }
            other => {
                pr.push(
                    f,
                    "site.turbulence.model",
                    format!("'{other}'; expected \"esdu85020\", \"von_karman\" or \"kaimal\""),
                );
                TurbulenceModel::Esdu85020
            }
        };
        let c = &s.coherence;
        let coherence = match c.model.as_str() {
            "esdu86010" => CoherenceModel::Esdu86010,
            "exponential" => {
                let mut three = |v: &Option<Vec<f64>>, key: &str| -> [f64; 3] {
                    match v {
                        Some(v)
                            if v.len() == 3
                                && v.iter()
                                    .all(|x| x.is_finite() && (0.0..=MAX_DECAY).contains(x)) =>
                        {
                            [v[0], v[1], v[2]]
                        }
                        Some(v) => {
                            pr.push(f, format!("site.coherence.{key}"), format!("{v:?}; expected three decay coefficients [c_x, c_y, c_z] of 0 to {MAX_DECAY} (Davenport's are about 7-16)"));
                            [0.0; 3]
                        }
                        None => {
                            pr.push(
                                f,
                                format!("site.coherence.{key}"),
                                "missing; the exponential model (Eq. 44) needs [c_x, c_y, c_z]",
                            );
                            [0.0; 3]
                        }
                    }
                };
                let cu = three(&c.cu, "cu");
                let cw = three(&c.cw, "cw");
                CoherenceModel::Exponential { cu, cw }
            }
            other => {
                pr.push(
                    f,
                    "site.coherence.model",
                    format!("'{other}'; expected \"esdu86010\" or \"exponential\""),
                );
                CoherenceModel::Esdu86010
            }
        };
        if uw == UwModel::Kaimal && s.z0_m.is_none() && s.ustar_m_s.is_none() {
            pr.push(f, "site.uw_cospectrum", "\"kaimal\" on a uniform profile (no z0_m) has no friction velocity; expected site.ustar_m_s (u* in m/s) or uw_cospectrum = \"none\"");
        }
        if let Some(us) = s.ustar_m_s {
            pr.range(
                f,
                "site.ustar_m_s",
                us,
                0.01,
                10.0,
                "m/s (friction velocity)",
            );
        }
        let site = Site {
            latitude_deg: s.latitude_deg,
            profile,
            reference_height_m: s.reference_height_m,
            turbulence,
            coherence,
            uw,
            air_density: s.air_density_kg_m3,
            ustar_override: s.ustar_m_s,
        };
        (
            site,
            WindFrame {
                along_axis,
                ground_z_m: s.ground_z_m,
            },
        )
    }

    fn nodes(&self, n: &NodesFile, pr: &mut Problems) -> Vec<Node> {
        let f = self.path;
        let mut out = Vec::new();
        match (&n.file, &n.points) {
            (Some(rel), None) => {
                if let Some((p, t)) = self.csv(rel, "nodes.file", pr) {
                    let cols: Vec<Option<usize>> = [n.id_column.as_str(), "x", "y", "z"]
                        .iter()
                        .map(|c| t.column(c))
                        .collect();
                    for (c, name) in cols.iter().zip([n.id_column.as_str(), "x", "y", "z"]) {
                        if c.is_none() {
                            pr.push(
                                &p,
                                format!("column {name}"),
                                format!("missing; expected columns {}, x, y, z (m)", n.id_column),
                            );
                        }
                    }
                    if let [Some(i), Some(x), Some(y), Some(z)] = cols[..] {
                        let clean = all_clean(&t, &[i, x, y, z], &p, pr);
                        if !clean {
                            return out;
                        }
                        for (row, r) in t.rows.iter().enumerate() {
                            for (c, name) in [(x, "x"), (y, "y"), (z, "z")] {
                                if r[c].abs() > MAX_COORDINATE_M {
                                    pr.push(&p, format!("row {}, column {name}", row + 2), format!("{} is out of range; expected a coordinate within ±{MAX_COORDINATE_M:e} m", r[c]));
                                }
                            }
                            if r[i].abs() > 1e15 || r[i].fract() != 0.0 {
                                pr.push(
                                    &p,
                                    format!("row {}, column {}", row + 2, n.id_column),
                                    format!("{} is not a node id; expected a whole number", r[i]),
                                );
                            }
                            out.push(Node {
                                id: r[i].round() as i64,
                                position: [r[x], r[y], r[z]],
                            });
                        }
                    }
                }
            }
            (None, Some(points)) => {
                for (k, p) in points.iter().enumerate() {
                    if p.len() != 4
                        || p.iter().any(|v| !v.is_finite())
                        || p[1..].iter().any(|v| v.abs() > MAX_COORDINATE_M)
                    {
                        pr.push(
                            f,
                            format!("nodes.points[{k}]"),
                            format!("{p:?}; expected [id, x, y, z] with coordinates in m within ±{MAX_COORDINATE_M:e}"),
                        );
                    } else {
                        out.push(Node {
                            id: p[0].round() as i64,
                            position: [p[1], p[2], p[3]],
                        });
                    }
                }
            }
            _ => pr.push(
                f,
                "nodes",
                "expected exactly one of nodes.file (CSV with id, x, y, z) or nodes.points",
            ),
        }
        // One message per repeated id, however often it repeats.
        let mut count: HashMap<i64, usize> = HashMap::new();
        for n in &out {
            *count.entry(n.id).or_default() += 1;
        }
        let mut repeated: Vec<(i64, usize)> = count.into_iter().filter(|(_, c)| *c > 1).collect();
        repeated.sort_unstable();
        for (id, c) in repeated.iter().take(10) {
            pr.push(
                f,
                "nodes",
                format!("node id {id} appears {c} times; expected unique ids"),
            );
        }
        if repeated.len() > 10 {
            pr.push(
                f,
                "nodes",
                format!(
                    "{} more node ids appear more than once; expected unique ids",
                    repeated.len() - 10
                ),
            );
        }
        out
    }

    fn members(
        &self,
        ms: &[MemberFile],
        nodes: &[Node],
        frame: &WindFrame,
        pr: &mut Problems,
    ) -> Vec<Member> {
        let f = self.path;
        if ms.is_empty() {
            pr.push(
                f,
                "members",
                "no members; expected at least one [[members]] table",
            );
        }
        let index: HashMap<i64, usize> = nodes.iter().enumerate().map(|(k, n)| (n.id, k)).collect();
        let mut out = Vec::new();
        for (mi, m) in ms.iter().enumerate() {
            let key = |s: &str| format!("members[{mi}].{s}");
            let kind = match m.kind.as_str() {
                "deck" => MemberKind::Deck,
                "pylon" => MemberKind::Pylon,
                "cable" => MemberKind::Cable,
                other => {
                    pr.push(
                        f,
                        key("kind"),
                        format!("'{other}'; expected \"deck\", \"pylon\" or \"cable\""),
                    );
                    continue;
                }
            };
            let ids: Vec<i64> = match (&m.nodes, &m.node_range) {
                (Some(v), None) => v.clone(),
                (None, Some(r)) if r.len() == 2 && r[0] <= r[1] => {
                    // Both ends must be nodes: a range past the last node would silently
                    // shorten the member.
                    let missing: Vec<i64> = r
                        .iter()
                        .copied()
                        .filter(|id| !index.contains_key(id))
                        .collect();
                    if !missing.is_empty() {
                        let (lo, hi) = (
                            nodes.iter().map(|n| n.id).min().unwrap_or(0),
                            nodes.iter().map(|n| n.id).max().unwrap_or(0),
                        );
                        pr.push(
                            f,
                            key("node_range"),
                            format!(
                                "{r:?}: node {} is not defined; expected both ends to be node ids of [nodes] (they run from {lo} to {hi})",
                                missing[0]
                            ),
                        );
                        continue;
                    }
                    nodes
                        .iter()
                        .map(|n| n.id)
                        .filter(|id| *id >= r[0] && *id <= r[1])
                        .collect()
                }
                (None, Some(r)) => {
                    pr.push(
                        f,
                        key("node_range"),
                        format!("{r:?}; expected [first_id, last_id] with first ≤ last"),
                    );
                    continue;
                }
                _ => {
                    pr.push(
                        f,
                        key("nodes"),
                        "expected exactly one of nodes = [ids] or node_range = [first, last]",
                    );
                    continue;
                }
            };
            let mut seen_ids = std::collections::HashSet::new();
            for id in ids.iter() {
                if !seen_ids.insert(*id) {
                    pr.push(
                        f,
                        key("nodes"),
                        format!(
                            "node {id} is listed twice; expected each node once along the member"
                        ),
                    );
                }
            }
            let mut idx = Vec::new();
            for id in &ids {
                match index.get(id) {
                    Some(k) => idx.push(*k),
                    None => pr.push(
                        f,
                        key("nodes"),
                        format!("node {id} is not defined; expected ids of [nodes]"),
                    ),
                }
            }
            let min_nodes = if kind == MemberKind::Cable { 2 } else { 1 };
            if kind == MemberKind::Cable && ids.len() != 2 {
                pr.push(
                    f,
                    key("nodes"),
                    format!(
                        "a cable has {} nodes; expected its two end nodes",
                        ids.len()
                    ),
                );
            } else if ids.len() < min_nodes {
                pr.push(f, key("nodes"), "no nodes; expected at least one");
            }
            if kind == MemberKind::Deck {
                pr.range(
                    f,
                    &key("width_m"),
                    m.width_m,
                    0.5,
                    100.0,
                    "m (deck width B)",
                );
            } else {
                pr.range(
                    f,
                    &key("width_m"),
                    m.width_m,
                    0.01,
                    100.0,
                    "m (pylon or cable diameter)",
                );
            }
            if let Some(d) = m.depth_m {
                pr.range(f, &key("depth_m"), d, 0.01, 100.0, "m (section depth)");
            }
            for (v, k) in [
                (m.mass_kg_m, "mass_kg_m"),
                (m.inertia_kg_m2_m, "inertia_kg_m2_m"),
            ] {
                if let Some(v) = v {
                    if k == "mass_kg_m" {
                        pr.range(f, &key(k), v, 1.0, 1e6, "kg/m (mass per length)");
                    } else {
                        pr.range(
                            f,
                            &key(k),
                            v,
                            1e-3,
                            1e10,
                            "kg m²/m (polar inertia per length)",
                        );
                    }
                }
            }
            if idx.len() != ids.len() {
                continue;
            }
            let pts: Vec<[f64; 3]> = idx.iter().map(|k| nodes[*k].position).collect();
            // Every loaded node above the ground of the wind profile (site.ground_z_m).
            let below: Vec<usize> = (0..pts.len())
                .filter(|&k| frame.height(&pts[k]) < -1e-6)
                .collect();
            if let Some(&k) = below.first() {
                pr.push(
                    f,
                    key("nodes"),
                    format!(
                        "node {} is {} m below the ground (z = {} m, site.ground_z_m = {} m){}; expected every node of a member at or above site.ground_z_m (is ground_z_m, or the sign of z, right?)",
                        ids[k],
                        super::problems::fmt_value(-frame.height(&pts[k])),
                        super::problems::fmt_value(pts[k][2]),
                        super::problems::fmt_value(frame.ground_z_m),
                        if below.len() > 1 { format!(" and {} more", below.len() - 1) } else { String::new() },
                    ),
                );
            }
            // A line member runs one way: consecutive segments that turn back (more than 90°)
            // fold the member on itself and load its length twice.
            for k in 1..pts.len().saturating_sub(1) {
                let a: Vec<f64> = (0..3).map(|d| pts[k][d] - pts[k - 1][d]).collect();
                let b: Vec<f64> = (0..3).map(|d| pts[k + 1][d] - pts[k][d]).collect();
                let dot: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
                if dot < 0.0 {
                    pr.push(
                        f,
                        key("nodes"),
                        format!(
                            "the member turns back on itself at node {} (the segments before and after it point in opposite directions); expected the nodes in order along the member",
                            ids[k]
                        ),
                    );
                    break;
                }
            }
            let interference = match &m.interference_lengths_m {
                Some(l) => {
                    if l.len() != idx.len() {
                        pr.push(
                            f,
                            key("interference_lengths_m"),
                            format!(
                                "{} values for {} nodes; expected one per node",
                                l.len(),
                                idx.len()
                            ),
                        );
                    }
                    for (k, v) in l.iter().enumerate() {
                        pr.range(
                            f,
                            &format!("{}[{k}]", key("interference_lengths_m")),
                            *v,
                            0.0,
                            1e4,
                            "m (loaded length of the node)",
                        );
                    }
                    l.clone()
                }
                None if kind == MemberKind::Cable && pts.len() == 2 => {
                    cable_interference(&pts[0], &pts[1], frame).to_vec()
                }
                None => {
                    let l = line_interference(&pts, frame);
                    if pts.len() > 1 && l.iter().sum::<f64>() <= 0.0 {
                        pr.push(f, key("nodes"), "the member has no length normal to the wind; expected nodes spread across the wind (check site.wind_along) or interference_lengths_m");
                    }
                    l
                }
            };
            let coefficients = self.coefficients(&m.coefficients, &key("coefficients"), kind, pr);
            let derivatives = self.flutter(&m.flutter, &key("flutter"), &coefficients, pr);
            let admittance = self.admittance(&m.admittance, &key("admittance"), pr);
            out.push(Member {
                name: m
                    .name
                    .clone()
                    .unwrap_or_else(|| format!("{}{}", kind.name(), mi + 1)),
                kind,
                nodes: idx,
                interference_m: interference,
                depth_m: m.depth_m.unwrap_or(m.width_m),
                mass_kg_m: m.mass_kg_m,
                inertia_kg_m2_m: m.inertia_kg_m2_m,
                aero: SectionAero {
                    width_m: m.width_m,
                    coefficients,
                    derivatives,
                    admittance,
                },
                viv: m.viv.as_ref().map(|v| {
                    super::viv::viv_section(
                        v,
                        self.path,
                        &key("viv"),
                        m.depth_m.unwrap_or(m.width_m),
                        pr,
                    )
                }),
            });
        }
        out
    }

    fn coefficients(
        &self,
        c: &CoefficientsFile,
        key: &str,
        kind: MemberKind,
        pr: &mut Problems,
    ) -> StaticCoefficients {
        let f = self.path;
        let v = |x: Option<f64>| x.unwrap_or(0.0);
        let wind_keys = [c.cd, c.dcd, c.cl, c.dcl].iter().any(|x| x.is_some());
        let global_keys = [c.ch, c.dch, c.cv, c.dcv].iter().any(|x| x.is_some());
        let axes = c.axes.clone().unwrap_or_else(|| {
            if global_keys {
                "global".into()
            } else {
                "wind".into()
            }
        });
        let s = match axes.as_str() {
            "wind" => {
                if global_keys {
                    pr.push(f, key, "ch/cv/dch/dcv given with axes = \"wind\"; expected cd, dcd, cl, dcl (lift up) or axes = \"global\"");
                }
                StaticCoefficients {
                    cd: v(c.cd),
                    dcd: v(c.dcd),
                    cl: v(c.cl),
                    dcl: v(c.dcl),
                    cm: v(c.cm),
                    dcm: v(c.dcm),
                }
            }
            "global" => {
                if wind_keys {
                    pr.push(f, key, "cd/cl/dcd/dcl given with axes = \"global\"; expected ch, dch, cv, dcv (V down) or axes = \"wind\"");
                }
                StaticCoefficients::from_global(GlobalCoefficients {
                    ch: v(c.ch),
                    cv: v(c.cv),
                    cm: v(c.cm),
                    dch: v(c.dch),
                    dcv: v(c.dcv),
                    dcm: v(c.dcm),
                })
            }
            other => {
                pr.push(f, format!("{key}.axes"), format!("'{other}'; expected \"wind\" (C_D, C_L up, C_M) or \"global\" (thesis C_H, C_V down, C_M)"));
                StaticCoefficients::default()
            }
        };
        // A deck whose coefficients are not all given: the missing ones are zero, which
        // removes whole terms of the buffeting loads (Eq. 25); say so.
        if kind == MemberKind::Deck {
            let named: [(&str, Option<f64>); 6] = if axes == "global" {
                [
                    ("ch", c.ch),
                    ("dch", c.dch),
                    ("cv", c.cv),
                    ("dcv", c.dcv),
                    ("cm", c.cm),
                    ("dcm", c.dcm),
                ]
            } else {
                [
                    ("cd", c.cd),
                    ("dcd", c.dcd),
                    ("cl", c.cl),
                    ("dcl", c.dcl),
                    ("cm", c.cm),
                    ("dcm", c.dcm),
                ]
            };
            let missing: Vec<&str> = named
                .iter()
                .filter(|(_, v)| v.is_none())
                .map(|(n, _)| *n)
                .collect();
            if missing.len() == 6 {
                pr.note(f, key, "no static coefficients given: all six are taken as 0, so the deck carries no buffeting load (Eq. 25) and no static load; give cd, dcd, cl, dcl, cm, dcm (0 where a coefficient is truly zero)");
            } else if !missing.is_empty() {
                pr.note(f, key, format!("{} not given, taken as 0 (those terms of the buffeting and static loads, Eq. 25 and 65, vanish); give them as 0 where that is meant", missing.join(", ")));
            }
        }
        for (x, n) in [
            (s.cd, "drag"),
            (s.dcd, "dC_D/dα"),
            (s.cl, "lift"),
            (s.dcl, "dC_L/dα"),
            (s.cm, "moment"),
            (s.dcm, "dC_M/dα"),
        ] {
            if !x.is_finite() || x.abs() > 50.0 {
                pr.push(f, key, format!("{n} coefficient {x}; expected a finite coefficient per radian (|value| < 50; was a slope given per degree?)"));
            }
        }
        if kind == MemberKind::Deck && s.cd < 0.0 {
            pr.push(
                f,
                format!("{key}.{}", if axes == "global" { "ch" } else { "cd" }),
                format!(
                    "drag coefficient {}; expected C_D ≥ 0 (drag acts along the wind; a negative value is a sign slip)",
                    s.cd
                ),
            );
        }
        if kind != MemberKind::Deck && s.cd <= 0.0 {
            pr.push(
                f,
                format!("{key}.cd"),
                format!(
                    "{} has no drag; expected a positive drag coefficient for a {} member",
                    s.cd,
                    kind.name()
                ),
            );
        }
        s
    }

    fn flutter(
        &self,
        fl: &FlutterFile,
        key: &str,
        s: &StaticCoefficients,
        pr: &mut Problems,
    ) -> DerivativeSource {
        let base = self.flutter_base(fl, key, s, pr);
        match fl.a2_sign_reversal {
            None => base,
            Some(v) if v.is_finite() && v > 0.0 => DerivativeSource::A2SignReversal {
                base: Box::new(base),
                reduced_velocity: v,
            },
            Some(v) => {
                pr.push(
                    self.path,
                    format!("{key}.a2_sign_reversal"),
                    format!("{v}; expected a reduced velocity U/(nB) > 0"),
                );
                base
            }
        }
    }

    fn flutter_base(
        &self,
        fl: &FlutterFile,
        key: &str,
        s: &StaticCoefficients,
        pr: &mut Problems,
    ) -> DerivativeSource {
        let f = self.path;
        match fl.source.as_str() {
            "none" => DerivativeSource::None,
            "quasi_steady" => DerivativeSource::QuasiSteady(*s),
            "flat_plate" => {
                let am = match fl.apparent_mass.as_deref().unwrap_or("full") {
                    "full" => ApparentMass::Full,
                    "no_pi64" => ApparentMass::WithoutPi64,
                    "none" => ApparentMass::None,
                    other => {
                        pr.push(
                            f,
                            format!("{key}.apparent_mass"),
                            format!("'{other}'; expected \"full\", \"no_pi64\" or \"none\""),
                        );
                        ApparentMass::Full
                    }
                };
                DerivativeSource::FlatPlate(am)
            }
            "table" => {
                let Some(rel) = &fl.file else {
                    pr.push(f, format!("{key}.file"), "missing; a table source needs a CSV of reduced_velocity and P1..P6, H1..H6, A1..A6");
                    return DerivativeSource::None;
                };
                let Some((p, t)) = self.csv(rel, &format!("{key}.file"), pr) else {
                    return DerivativeSource::None;
                };
                let mut names = vec!["reduced_velocity".to_string()];
                for g in ["P", "H", "A"] {
                    for i in 1..=6 {
                        names.push(format!("{g}{i}"));
                    }
                }
                let idx: Vec<Option<usize>> = names.iter().map(|n| t.column(n)).collect();
                let missing: Vec<&str> = names
                    .iter()
                    .zip(&idx)
                    .filter(|(_, i)| i.is_none())
                    .map(|(n, _)| n.as_str())
                    .collect();
                if !missing.is_empty() {
                    pr.push(&p, "header", format!("missing columns {}; expected reduced_velocity, P1..P6, H1..H6, A1..A6 (U/(nB) and all 18 derivatives)", missing.join(", ")));
                    return DerivativeSource::None;
                }
                // A column the table does not use is an error, not ignored: `h1` beside `H1`
                // (names are case-sensitive) or `A7` is a slip that would otherwise go unseen.
                let unknown: Vec<&str> = t
                    .headers
                    .iter()
                    .filter(|h| !names.contains(h))
                    .map(|h| h.as_str())
                    .collect();
                if !unknown.is_empty() {
                    pr.push(&p, format!("column {}", unknown[0]), format!("unknown column{} {}; expected only reduced_velocity, P1..P6, H1..H6, A1..A6 (names are case-sensitive)", if unknown.len() > 1 { "s" } else { "" }, unknown.join(", ")));
                    return DerivativeSource::None;
                }
                if !all_clean(
                    &t,
                    &idx.iter().map(|c| c.unwrap_or(0)).collect::<Vec<_>>(),
                    &p,
                    pr,
                ) {
                    return DerivativeSource::None;
                }
                let cols: Vec<Vec<f64>> =
                    idx[1..].iter().map(|i| t.values(i.unwrap_or(0))).collect();
                let x = t.values(idx[0].unwrap_or(0));
                if x.iter().any(|v| *v <= 0.0) {
                    pr.push(
                        &p,
                        "column reduced_velocity",
                        "non-positive value; expected U/(nB) > 0",
                    );
                }
                let extrapolate = Extrapolation::from_name(fl.extrapolate.as_deref())
                    .unwrap_or_else(|e| {
                        pr.push(f, format!("{key}.extrapolate"), e);
                        Extrapolation::QuasiSteady
                    });
                match Table1d::new(x, cols)
                    .map(|t| DerivativeTable::new(t).with_extrapolation(extrapolate))
                {
                    Ok(table) if fl.quasi_steady_p1 => {
                        DerivativeSource::TableWithQuasiSteadyP1 { table, ch: s.cd }
                    }
                    Ok(table) => DerivativeSource::Table(table),
                    Err(e) => {
                        pr.push(&p, "table", format!("{e}"));
                        DerivativeSource::None
                    }
                }
            }
            other => {
                pr.push(f, format!("{key}.source"), format!("'{other}'; expected \"flat_plate\", \"quasi_steady\", \"table\" or \"none\""));
                DerivativeSource::None
            }
        }
    }

    fn admittance(&self, a: &AdmittanceFile, key: &str, pr: &mut Problems) -> AdmittanceSet {
        let f = self.path;
        match a.model.as_str() {
            "unity" => AdmittanceSet::unity(),
            "sears_horlock" => AdmittanceSet::sears_horlock(),
            "sears" => AdmittanceSet {
                vw: Admittance::Sears,
                mw: Admittance::Sears,
                ..AdmittanceSet::unity()
            },
            "davenport" => match a.decay {
                Some(d) if d > 0.0 && d.is_finite() => {
                    AdmittanceSet::all(Admittance::Davenport { decay: d })
                }
                other => {
                    pr.push(f, format!("{key}.decay"), format!("{other:?}; expected a positive decay constant c of λ = c n B/U (about 7-8)"));
                    AdmittanceSet::unity()
                }
            },
            "table" => {
                let Some(rel) = &a.file else {
                    pr.push(f, format!("{key}.file"), "missing; a table admittance needs a CSV of reduced_velocity, modulus, argument_rad");
                    return AdmittanceSet::unity();
                };
                let Some((p, t)) = self.csv(rel, &format!("{key}.file"), pr) else {
                    return AdmittanceSet::unity();
                };
                let (Some(x), Some(m), Some(g)) = (
                    t.column("reduced_velocity"),
                    t.column("modulus"),
                    t.column("argument_rad"),
                ) else {
                    pr.push(
                        &p,
                        "header",
                        "expected columns reduced_velocity, modulus, argument_rad",
                    );
                    return AdmittanceSet::unity();
                };
                if !all_clean(&t, &[x, m, g], &p, pr) {
                    return AdmittanceSet::unity();
                }
                let table = match Table1d::new(t.values(x), vec![t.values(m), t.values(g)]) {
                    Ok(t) => Admittance::Table(t),
                    Err(e) => {
                        pr.push(&p, "table", format!("{e}"));
                        return AdmittanceSet::unity();
                    }
                };
                let comps = a
                    .components
                    .clone()
                    .unwrap_or_else(|| vec!["vu".into(), "vw".into(), "mu".into(), "mw".into()]);
                let mut set = AdmittanceSet::unity();
                for c in comps {
                    let slot = match c.as_str() {
                        "hu" => &mut set.hu,
                        "hw" => &mut set.hw,
                        "vu" => &mut set.vu,
                        "vw" => &mut set.vw,
                        "mu" => &mut set.mu,
                        "mw" => &mut set.mw,
                        other => {
                            pr.push(
                                f,
                                format!("{key}.components"),
                                format!("'{other}'; expected hu, hw, vu, vw, mu or mw"),
                            );
                            continue;
                        }
                    };
                    *slot = table.clone();
                }
                set
            }
            other => {
                pr.push(f, format!("{key}.model"), format!("'{other}'; expected \"unity\", \"sears_horlock\", \"sears\", \"davenport\" or \"table\""));
                AdmittanceSet::unity()
            }
        }
    }

    fn modes(&self, m: &ModesFile, nodes: &[Node], members: &[Member], pr: &mut Problems) -> Modes {
        let f = self.path;
        let empty = Modes {
            frequencies_hz: vec![],
            damping: vec![],
            shapes: DMatrix::zeros(3 * nodes.len(), 0),
            modal_masses_as_read: vec![],
        };
        // Mode numbers, frequencies, and optional masses and damping from the properties table.
        let numbers: Vec<usize>;
        let freqs: Vec<f64>;
        let mut table_mass: Option<Vec<f64>> = None;
        let mut table_damping: Option<Vec<f64>> = None;
        let mut prop_path = f.to_path_buf();
        match (&m.properties, &m.frequencies_hz) {
            (Some(rel), None) => {
                let Some((p, t)) = self.csv(rel, "modes.properties", pr) else {
                    return empty;
                };
                prop_path = p.clone();
                let (Some(cm), Some(cf)) = (t.column("mode"), t.column("frequency_hz")) else {
                    pr.push(&p, "header", "expected columns mode and frequency_hz (and modal_mass, damping_ratio if used)");
                    return empty;
                };
                let mut used = vec![cm, cf];
                used.extend(t.column("modal_mass"));
                used.extend(t.column("damping_ratio"));
                if !all_clean(&t, &used, &p, pr) {
                    return empty;
                }
                numbers = t
                    .values(cm)
                    .iter()
                    .map(|v| v.round().max(0.0) as usize)
                    .collect();
                freqs = t.values(cf);
                table_mass = t.column("modal_mass").map(|c| t.values(c));
                table_damping = t.column("damping_ratio").map(|c| t.values(c));
            }
            (None, Some(v)) => {
                numbers = (1..=v.len()).collect();
                freqs = v.clone();
            }
            _ => {
                pr.push(
                    f,
                    "modes",
                    "expected exactly one of modes.properties (CSV) or modes.frequencies_hz",
                );
                return empty;
            }
        }
        if freqs.len() > MAX_MODES {
            pr.push(&prop_path, "modes", format!("{} modes; expected at most {MAX_MODES} (a bridge's buffeting needs tens to hundreds; select them with modes.select)", freqs.len()));
            return empty;
        }
        for (k, fr) in freqs.iter().enumerate() {
            if !(fr.is_finite() && *fr >= 1e-3 && *fr <= 50.0) {
                pr.push(&prop_path, format!("mode {} frequency_hz", numbers[k]), format!("{fr} is out of range; expected a natural frequency of 1e-3 to 50 Hz (was it given in rad/s?)"));
            }
        }
        let n_all = numbers.len();
        let damping: Vec<f64> = match (&m.damping_ratios, m.damping_ratio, &table_damping) {
            (Some(v), None, _) if v.len() == n_all => v.clone(),
            (Some(v), None, _) => {
                pr.push(
                    f,
                    "modes.damping_ratios",
                    format!(
                        "{} values for {n_all} modes; expected one per mode",
                        v.len()
                    ),
                );
                vec![0.0; n_all]
            }
            (None, Some(z), _) => vec![z; n_all],
            (None, None, Some(v)) => v.clone(),
            (Some(_), Some(_), _) => {
                pr.push(
                    f,
                    "modes.damping_ratio",
                    "both damping_ratio and damping_ratios given; expected one",
                );
                vec![0.0; n_all]
            }
            (None, None, None) => {
                pr.push(f, "modes.damping_ratio", "missing; expected a damping ratio (fraction of critical, e.g. 0.005) for all modes, damping_ratios per mode, or a damping_ratio column");
                vec![0.0; n_all]
            }
        };
        for (k, z) in damping.iter().enumerate() {
            // 0 is the idealised undamped structure; anything else below 1e-5 is a slip (the
            // resonant and vortex responses scale with 1/ζ).
            if !(z.is_finite() && (*z == 0.0 || (*z >= 1e-5 && *z < 0.5))) {
                pr.push(f, format!("modes.damping_ratio (mode {})", numbers.get(k).copied().unwrap_or(k + 1)), format!("{} is out of range; expected 0 or a fraction of critical from 1e-5 to below 0.5 (was it given in per cent?)", super::problems::fmt_value(*z)));
            }
        }
        let modal = match &m.modal_mass {
            None if table_mass.is_some() => {
                ModalMass::Given(table_mass.clone().unwrap_or_default())
            }
            Some(ModalMassFile::Word(w)) if w == "table" => match &table_mass {
                Some(v) => ModalMass::Given(v.clone()),
                None => {
                    pr.push(f, "modes.modal_mass", "\"table\" but the properties table has no modal_mass column; expected that column");
                    ModalMass::MassNormalised
                }
            },
            Some(ModalMassFile::Word(w)) if w == "mass-normalised" || w == "mass-normalized" => {
                ModalMass::MassNormalised
            }
            Some(ModalMassFile::Word(w)) if w == "from-members" => ModalMass::FromMembers,
            Some(ModalMassFile::Word(w)) => {
                pr.push(f, "modes.modal_mass", format!("'{w}'; expected \"table\", \"mass-normalised\", \"from-members\" or a list of masses"));
                ModalMass::MassNormalised
            }
            Some(ModalMassFile::List(v)) if v.len() == n_all => ModalMass::Given(v.clone()),
            Some(ModalMassFile::List(v)) => {
                pr.push(
                    f,
                    "modes.modal_mass",
                    format!(
                        "{} values for {n_all} modes; expected one per mode",
                        v.len()
                    ),
                );
                ModalMass::MassNormalised
            }
            None => {
                pr.push(f, "modes.modal_mass", "missing; expected \"mass-normalised\", \"from-members\", a list, or a modal_mass column in modes.properties");
                ModalMass::MassNormalised
            }
        };
        if let ModalMass::Given(v) = &modal {
            for (k, x) in v.iter().enumerate() {
                if !(x.is_finite() && *x > 0.0) {
                    pr.push(&prop_path, format!("mode {} modal_mass", numbers.get(k).copied().unwrap_or(k + 1)), format!("{x} is not positive; expected a modal mass > 0 (kg, or kg m² for torsion)"));
                }
            }
        }
        if modal == ModalMass::FromMembers && members.iter().any(|m| m.mass_kg_m.is_none()) {
            pr.push(f, "modes.modal_mass", "\"from-members\" but a member has no mass_kg_m; expected mass_kg_m (and inertia_kg_m2_m) on every member");
        }
        // Mode numbers must identify the modes: a duplicate would silently take another
        // mode's shape columns.
        let mut seen_numbers = std::collections::HashSet::new();
        for (k, n) in numbers.iter().enumerate() {
            if !seen_numbers.insert(*n) {
                pr.push(
                    &prop_path,
                    format!("mode {n}"),
                    format!(
                        "mode number {n} appears more than once (row {}); expected each mode once",
                        k + 2
                    ),
                );
            }
        }
        // Which modes to keep.
        let keep: Vec<usize> = match &m.select {
            Some(sel) => {
                let mut k = Vec::new();
                for s in sel {
                    match numbers.iter().position(|n| n == s) {
                        Some(i) => k.push(i),
                        None => pr.push(
                            f,
                            "modes.select",
                            format!(
                                "mode {s} is not listed; expected mode numbers of the properties"
                            ),
                        ),
                    }
                }
                k
            }
            None => (0..n_all).collect(),
        };
        if keep.is_empty() {
            pr.push(f, "modes", "no modes selected; expected at least one");
        }
        // Shapes.
        let Some((sp, t)) = self.csv(&m.shapes, "modes.shapes", pr) else {
            return empty;
        };
        let Some(nc) = t.column(&m.node_column) else {
            pr.push(
                &sp,
                format!("column {}", m.node_column),
                "missing; expected the node-id column named by modes.node_column",
            );
            return empty;
        };
        if !t.require(nc, &sp, pr) {
            return empty;
        }
        let node_index: HashMap<i64, usize> =
            nodes.iter().enumerate().map(|(k, n)| (n.id, k)).collect();
        let mut row_of: HashMap<usize, usize> = HashMap::new();
        for (r, row) in t.rows.iter().enumerate() {
            let id = row[nc].round() as i64;
            if let Some(k) = node_index.get(&id) {
                row_of.insert(*k, r);
            }
        }
        for (k, n) in nodes.iter().enumerate() {
            if !row_of.contains_key(&k) {
                pr.push(&sp, format!("column {}", m.node_column), format!("node {} of the model has no row; expected a mode-shape row for every node of the members", n.id));
            }
        }
        let maps: Vec<(String, Option<(String, f64)>)> =
            [("xi", &m.xi), ("eta", &m.eta), ("theta", &m.theta)]
                .iter()
                .map(|(k, spec)| (k.to_string(), parse_component(spec)))
                .collect();
        // Mode columns in the shapes that the case does not list: without modes.select that
        // choice is not stated, and a shape file of another case (three modes against two
        // frequencies) would load silently.
        if m.select.is_none() {
            let extra = unlisted_modes(&t.headers, &m.column, &maps, &numbers);
            if let Some(first) = extra.first() {
                pr.push(
                    &sp,
                    format!("column {}", first.1),
                    format!(
                        "the shapes hold mode{} {} that the case does not list (it lists {} mode{}); expected a frequency for every mode of the file, or modes.select = [...] naming the modes to use",
                        if extra.len() > 1 { "s" } else { "" },
                        extra.iter().map(|(n, _)| n.to_string()).collect::<Vec<_>>().join(", "),
                        numbers.len(),
                        if numbers.len() == 1 { "" } else { "s" },
                    ),
                );
            }
        }
        let mut shapes = DMatrix::zeros(3 * nodes.len(), keep.len());
        let mut unread = false;
        for (j, &mi) in keep.iter().enumerate() {
            for (d, (key, spec)) in maps.iter().enumerate() {
                let Some((comp, sign)) = spec else { continue };
                let col_name = m
                    .column
                    .replace("{mode}", &numbers[mi].to_string())
                    .replace("{dof}", comp);
                let Some(c) = t.column(&col_name) else {
                    pr.push(&sp, format!("column {col_name}"), format!("missing (modes.{key} = \"{}\", modes.column = \"{}\"); expected a column for mode {}", spec_str(spec), m.column, numbers[mi]));
                    continue;
                };
                if !t.require(c, &sp, pr) {
                    unread = true;
                    continue;
                }
                for (k, r) in &row_of {
                    let v = t.rows[*r][c];
                    if v.abs() > MAX_SHAPE_VALUE {
                        pr.push(&sp, format!("row {}, column {col_name}", r + 2), format!("{} is out of range; expected a mode-shape value within ±{MAX_SHAPE_VALUE:e} (m or rad per unit modal coordinate)", super::problems::fmt_value(v)));
                    }
                    shapes[(3 * k + d, j)] = sign * v;
                }
            }
            if !unread && shapes.column(j).iter().all(|v| *v == 0.0) && !row_of.is_empty() {
                pr.push(&sp, format!("mode {}", numbers[mi]), "the shape is zero at every node of the members; expected a non-zero mode shape");
            }
        }
        // A shape with unreadable cells has been reported; its modal mass would only repeat
        // the problem as a false second one.
        if unread {
            return empty;
        }
        let masses: Vec<f64> = match &modal {
            ModalMass::Given(v) => keep
                .iter()
                .map(|i| v.get(*i).copied().unwrap_or(1.0))
                .collect(),
            ModalMass::MassNormalised => vec![1.0; keep.len()],
            ModalMass::FromMembers => {
                let w = member_mass_weights(members, nodes.len());
                (0..keep.len())
                    .map(|j| modal_mass(shapes.column(j).as_slice(), &w))
                    .collect()
            }
        };
        let bad: Vec<String> = keep
            .iter()
            .zip(&masses)
            .filter(|(_, m)| !(m.is_finite() && **m > 0.0))
            .map(|(i, m)| format!("mode {} ({m})", numbers[*i]))
            .collect();
        if !bad.is_empty() {
            let why = if modal == ModalMass::FromMembers {
                " (from the members: is mass_kg_m or inertia_kg_m2_m missing for the DOF the mode moves?)"
            } else {
                ""
            };
            pr.push(f, "modes.modal_mass", format!("{} has no positive modal mass{why}; expected a positive modal mass for every selected mode", bad.join(", ")));
            return empty;
        }
        Modes {
            frequencies_hz: keep.iter().map(|i| freqs[*i]).collect(),
            damping: keep
                .iter()
                .map(|i| damping.get(*i).copied().unwrap_or(0.0))
                .collect(),
            shapes: mass_normalise(&shapes, &masses),
            modal_masses_as_read: masses,
        }
    }

    fn analysis(
        &self,
        a: &AnalysisFile,
        nodes: &[Node],
        output_ids: &[i64],
        pr: &mut Problems,
    ) -> Analysis {
        let f = self.path;
        let speeds = match (&a.wind_speeds_m_s, &a.wind_speeds) {
            (Some(v), None) => v.clone(),
            (None, Some(s)) => match parse_range(s) {
                Some(v) => v,
                None => {
                    pr.push(
                        f,
                        "analysis.wind_speeds",
                        format!(
                            "'{s}'; expected FROM:TO:STEP in m/s, e.g. \"10:80:2\" \
                             (or a list: wind_speeds_m_s = [30.0, 45.0])"
                        ),
                    );
                    vec![]
                }
            },
            (None, None) => vec![],
            _ => {
                pr.push(
                    f,
                    "analysis.wind_speeds",
                    "both wind_speeds and wind_speeds_m_s given; expected one",
                );
                vec![]
            }
        };
        if speeds.len() > 1000 {
            pr.push(
                f,
                "analysis.wind_speeds",
                format!(
                    "{} speeds; expected at most 1000 (each is a full buffeting analysis)",
                    speeds.len()
                ),
            );
        }
        for (k, u) in speeds.iter().enumerate().take(1000) {
            if !(u.is_finite() && *u > 0.0 && *u < 300.0) {
                pr.push(
                    f,
                    format!("analysis.wind_speeds_m_s[{k}]"),
                    format!(
                        "{} is out of range; expected a mean speed in m/s between 0 and 300",
                        super::problems::fmt_value(*u)
                    ),
                );
            }
            if k > 0 && *u <= speeds[k - 1] {
                pr.push(f, format!("analysis.wind_speeds_m_s[{k}]"), format!("{u} is not above the speed before it; expected ascending speeds (the static state is carried from one to the next)"));
            }
        }
        // (frequency_min_hz absent: chosen from the spectra after loading, see
        // `automatic_frequency_min`; 0.0005 Hz only stands in for the range checks.)
        let fmin = a.frequency_min_hz.unwrap_or(0.0005);
        let fmax = a.frequency_max_hz.unwrap_or(2.0);
        let fstep = a.frequency_step_hz.unwrap_or(0.005);
        let rstep = a.resonance_step_hz.unwrap_or(0.001);
        pr.range(f, "analysis.frequency_min_hz", fmin, 1e-6, 10.0, "Hz");
        pr.range(f, "analysis.frequency_max_hz", fmax, 1e-3, 100.0, "Hz");
        pr.check(
            fmax > fmin,
            f,
            "analysis.frequency_max_hz",
            fmax,
            "a frequency in Hz above frequency_min_hz",
        );
        pr.range(f, "analysis.frequency_step_hz", fstep, 1e-6, 10.0, "Hz");
        pr.range(f, "analysis.resonance_step_hz", rstep, 1e-6, 1.0, "Hz");
        if fstep > 0.0 && fmax > fmin && (fmax - fmin) / fstep > 2.0e6 {
            pr.push(f, "analysis.frequency_step_hz", format!("{fstep} Hz gives {:.3e} frequencies from {fmin} to {fmax} Hz; expected at most two million (a coarser background step)", (fmax - fmin) / fstep));
        }
        let t = a.averaging_time_s.unwrap_or(600.0);
        pr.range(f, "analysis.averaging_time_s", t, 1.0, 1e6, "s");
        let tol = a.variance_tolerance.unwrap_or(super::DEFAULT_TOLERANCE);
        pr.range(f, "analysis.variance_tolerance", tol, 1e-8, 0.1, "relative");
        let frequency_grid = match a.frequency_grid.as_deref() {
            None | Some("adaptive") => super::FrequencyGrid::Adaptive { tolerance: tol },
            Some("fixed") => super::FrequencyGrid::Fixed,
            Some(other) => {
                pr.push(
                    f,
                    "analysis.frequency_grid",
                    format!("'{other}'; expected \"adaptive\" (the default) or \"fixed\""),
                );
                super::FrequencyGrid::Fixed
            }
        };
        let output_nodes = output_ids
            .iter()
            .filter_map(|id| nodes.iter().position(|n| n.id == *id))
            .collect();
        Analysis {
            wind_speeds_m_s: speeds,
            frequency_min_hz: fmin,
            frequency_max_hz: fmax,
            frequency_step_hz: fstep,
            resonance_step_hz: rstep,
            output_nodes,
            averaging_time_s: t,
            static_twist: a.static_twist.unwrap_or(true),
            load_lumping: match a.load_lumping.as_deref() {
                None | Some("app_a") => crate::structure::lumping::LoadLumping::AppA,
                Some("nodal") => crate::structure::lumping::LoadLumping::Nodal,
                Some(other) => {
                    pr.push(
                        f,
                        "analysis.load_lumping",
                        format!(
                            "'{other}'; expected \"app_a\" (appendix A, the default) or \"nodal\""
                        ),
                    );
                    crate::structure::lumping::LoadLumping::AppA
                }
            },
            frequency_grid,
        }
    }
}

/// The largest mode-shape value accepted (m or rad per unit modal coordinate; unit-peak shapes
/// are 1, mass-normalised ones 1/√M).
pub const MAX_SHAPE_VALUE: f64 = 1e6;

/// The most frequencies a fixed grid may hold over all speeds of a sweep.
pub const MAX_FIXED_GRID_POINTS: f64 = 2e6;

/// The plausible range of an integral length scale of turbulence, m.
pub const MIN_LENGTH_SCALE_M: f64 = 0.1;
pub const MAX_LENGTH_SCALE_M: f64 = 1e4;

/// The largest exponential coherence decay coefficient (Eq. 44) accepted.
pub const MAX_DECAY: f64 = 100.0;

/// The most modes a case may list (each adds a row and a column to every per-frequency
/// matrix).
pub const MAX_MODES: usize = 2000;

/// How far above the highest mode frequency `frequency_max_hz` must reach: room for the
/// resonance peak (its half-power band, with aerodynamic damping, is a few per cent wide) and
/// for a frequency that rises in the wind.
pub const RESONANCE_HEADROOM: f64 = 1.1;

/// The largest coordinate a node may have, m (a bridge model spans a few km).
const MAX_COORDINATE_M: f64 = 1e5;

/// Share of every load component's variance that may lie below the automatic lower frequency
/// limit.
pub const LOW_BAND_SHARE: f64 = 1e-3;

/// The automatic lower limit of the frequency grid (Hz): the highest frequency below which the
/// u and w spectra at the reference height hold at most 0.1 % of their variance at the lowest
/// analysis speed (where the share below a fixed frequency, about 4 n ˣL/U, is largest). The
/// buffeting loads follow these spectra at low frequency (the admittances tend to one there).
/// Clamped to [1e-5, 0.01] Hz.
pub fn automatic_frequency_min(site: &Site, a: &Analysis) -> f64 {
    let u = a.wind_speeds_m_s.first().copied().unwrap_or(10.0);
    let p = site.point(site.reference_height_m, u);
    p.low_band_limit(LOW_BAND_SHARE)
        .clamp(1e-5, 0.01)
        .min(0.5 * a.frequency_max_hz)
}

/// Checks every listed column (reporting all bad cells, not just the first column's).
fn all_clean(t: &NumericCsv, cols: &[usize], p: &Path, pr: &mut Problems) -> bool {
    let mut ok = true;
    for c in cols {
        ok &= t.require(*c, p, pr);
    }
    ok
}

/// The mode numbers (and one column each) of header columns that match the shape-column
/// pattern (`mode{mode}_{dof}` with a component the case maps) for a mode not in `numbers`.
fn unlisted_modes(
    headers: &[String],
    pattern: &str,
    maps: &[(String, Option<(String, f64)>)],
    numbers: &[usize],
) -> Vec<(usize, String)> {
    let mut out: Vec<(usize, String)> = Vec::new();
    for (_, spec) in maps {
        let Some((comp, _)) = spec else { continue };
        let p = pattern.replace("{dof}", comp);
        let Some((pre, post)) = p.split_once("{mode}") else {
            continue;
        };
        for h in headers {
            let Some(mid) = h.strip_prefix(pre).and_then(|r| r.strip_suffix(post)) else {
                continue;
            };
            if mid.is_empty() || !mid.bytes().all(|b| b.is_ascii_digit()) {
                continue;
            }
            let Ok(n) = mid.parse::<usize>() else {
                continue;
            };
            if !numbers.contains(&n) && !out.iter().any(|(k, _)| *k == n) {
                out.push((n, h.clone()));
            }
        }
    }
    out.sort();
    out
}

/// "uy" → ("uy", +1), "-uz" → ("uz", −1), "0" → none (the DOF is zero).
fn parse_component(spec: &str) -> Option<(String, f64)> {
    let s = spec.trim();
    if s == "0" || s.is_empty() {
        return None;
    }
    match s.strip_prefix('-') {
        Some(rest) => Some((rest.trim().to_string(), -1.0)),
        None => Some((s.trim_start_matches('+').to_string(), 1.0)),
    }
}

fn spec_str(spec: &Option<(String, f64)>) -> String {
    match spec {
        Some((c, s)) if *s < 0.0 => format!("-{c}"),
        Some((c, _)) => c.clone(),
        None => "0".into(),
    }
}
