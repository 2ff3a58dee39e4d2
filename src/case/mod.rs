//! The input model: TOML case files, mode-shape import from CSV with a column map, and tables
//! of flutter derivatives and admittances. Loading validates everything and reports every
//! problem as `file: field: what is wrong; what was expected`.
//!
//! Relative paths in a case resolve against the case file's folder.

pub mod csvio;
pub mod files;
pub mod problems;
pub mod schema;

mod build;
mod parse;
pub mod viv;

pub use build::{load_json_with_tables, load_str, load_with_tables};
pub use problems::{CaseError, Problem};

use crate::structure::Model;
use crate::wind::Site;
use std::path::{Path, PathBuf};

/// Options of the analysis sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Analysis {
    /// Reference mean wind speeds in m/s, ascending (at the site's reference height).
    pub wind_speeds_m_s: Vec<f64>,
    /// Frequency range of the spectral analysis in Hz.
    pub frequency_min_hz: f64,
    pub frequency_max_hz: f64,
    /// Background frequency spacing in Hz.
    pub frequency_step_hz: f64,
    /// Spacing in the refined bands around the in-wind natural frequencies, Hz (thesis: 0.001).
    pub resonance_step_hz: f64,
    /// Indices into the model's nodes of the nodes whose response is reported.
    pub output_nodes: Vec<usize>,
    /// Averaging time T of the peak factors (Eq. 63) in s.
    pub averaging_time_s: f64,
    /// Whether the static twist of Eq. 65 is fed into the buffeting and self-excited
    /// coefficients (the thesis's default). `false` linearises about the undeformed angle of
    /// attack, as most codes and published benchmarks do; the static response is still
    /// reported.
    pub static_twist: bool,
    /// How the buffeting loads are lumped to the nodes: app. A (the thesis's default) or plain
    /// nodal lumping.
    pub load_lumping: crate::structure::lumping::LoadLumping,
    /// How the response spectra are integrated: adaptively (the default) or on the fixed grid
    /// of `frequency_step_hz` and `resonance_step_hz` (thesis Table 3).
    pub frequency_grid: FrequencyGrid,
}

/// The default tolerance of the adaptive frequency grid on the modal variances: 1e-3 (RMS
/// values to 0.05 %).
pub const DEFAULT_TOLERANCE: f64 = 1e-3;

/// The frequency grid of the buffeting integrals (Eq. 57, 59).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FrequencyGrid {
    /// Adaptive Gauss–Kronrod panels until the relative error estimate of every modal variance
    /// sums to at most `tolerance` (`freq::adaptive`).
    Adaptive { tolerance: f64 },
    /// The fixed background grid with refined resonance bands (`freq::grid`).
    Fixed,
}

/// A loaded and validated case.
#[derive(Clone, Debug)]
pub struct Case {
    pub title: String,
    /// The case file it came from.
    pub path: PathBuf,
    pub site: Site,
    pub model: Model,
    pub analysis: Analysis,
    /// What the loader chose where the file was silent (`file: field: message`), reported
    /// first among [`warnings`].
    pub notes: Vec<Problem>,
}

/// Loads and validates a case file.
pub fn load(path: &Path) -> Result<Case, CaseError> {
    let text = files::read_text(path, "a TOML case file")?;
    load_str(&text, path)
}

/// Warnings about a loaded case that do not stop it: data that contradict each other in a way
/// a sign slip or a unit slip would cause. Each names the member and what was found; `spanwind
/// check` prints them.
pub fn warnings(case: &Case) -> Vec<String> {
    let mut out: Vec<String> = case.notes.iter().map(|n| n.to_string()).collect();
    let file = case.path.display();
    // The explicit lower frequency limit against the spectra (the automatic one keeps 0.1 %).
    if let Some(&u) = case.analysis.wind_speeds_m_s.first() {
        let p = case.site.point(case.site.reference_height_m, u);
        let (su, sw) = p.variance_share_below(case.analysis.frequency_min_hz);
        if su.max(sw) > 0.005 {
            out.push(format!(
                "{file}: analysis.frequency_min_hz: {} Hz leaves out {:.1} % of the u and {:.1} % of the w turbulence variance at {u} m/s (the loads follow it at low frequency); omit the key for an automatic limit that keeps all but 0.1 %",
                case.analysis.frequency_min_hz,
                100.0 * su,
                100.0 * sw
            ));
        }
    }
    // Shapes said to be mass-normalised (unit modal masses) whose modal mass with the
    // members' own masses is orders of magnitude off.
    let modes = &case.model.modes;
    let have_masses = case.model.members.iter().all(|m| m.mass_kg_m.is_some());
    if have_masses && !modes.is_empty() && modes.modal_masses_as_read.iter().all(|m| *m == 1.0) {
        let w = crate::structure::modes::member_mass_weights(
            &case.model.members,
            case.model.nodes.len(),
        );
        for j in 0..modes.len() {
            let col: Vec<f64> = modes.shapes.column(j).iter().copied().collect();
            let mm = crate::structure::modes::modal_mass(&col, &w);
            if mm > 0.0 && !(1e-2..=1e2).contains(&mm) {
                out.push(format!(
                    "{file}: modes.modal_mass: mode {} is taken as mass-normalised (unit modal mass), but with the members' mass_kg_m and inertia_kg_m2_m its modal mass is {mm:.3e}; are the shapes normalised another way (give modal_mass = \"from-members\" or the masses)?",
                    j + 1
                ));
            }
        }
    }
    let frame = &case.model.frame;
    for m in &case.model.members {
        // Deck members at more than 30° from the normal to the wind: the strip loads of Eq. 25
        // take the wind normal to the member.
        if m.kind == crate::structure::MemberKind::Deck && m.nodes.len() > 1 {
            let a = case.model.nodes[m.nodes[0]].position;
            let b = case.model.nodes[m.nodes[m.nodes.len() - 1]].position;
            let s = frame.separation(&a, &b);
            let horizontal = (s.dx * s.dx + s.dy * s.dy).sqrt();
            if horizontal > 0.0 {
                let angle = s.dx.atan2(s.dy).to_degrees();
                if angle > 30.0 {
                    out.push(format!(
                        "{file}: member '{}': the deck runs at {angle:.0}° to the normal of the wind (site.wind_along); the loads assume the wind normal to the deck and take only the speed component along the wind axis — is wind_along right?",
                        m.name
                    ));
                }
            }
        }
        if let Some(t) = m.aero.derivatives.table() {
            for w in crate::aero::consistency::check_table(t, &m.aero.coefficients) {
                out.push(format!(
                    "{file}: member '{}': flutter derivative table: {}",
                    m.name, w.message
                ));
            }
        }
    }
    out
}

/// Parses a TOML document of any of the tool's files (rig files, say): unknown keys are
/// returned, a type error names the field path and the line, as `file: field (line N): what;
/// expected what`.
pub fn parse_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    path: &Path,
    what: &str,
) -> Result<(T, Vec<String>), CaseError> {
    let located = |field: String, e: &toml::de::Error| {
        let line = e
            .span()
            .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        let field = match line {
            Some(l) => format!("{field} (line {l})"),
            None => field,
        };
        CaseError::single(
            path,
            field,
            format!("{}; expected {what}", e.message().trim().replace('\n', " ")),
        )
    };
    let de = toml::Deserializer::parse(text).map_err(|e| located("syntax".into(), &e))?;
    let mut unknown = Vec::new();
    let v = parse::deserialize_located(de, &mut unknown)
        .map_err(|(field, e)| located(field.unwrap_or_else(|| "document".into()), &e))?;
    Ok((v, unknown))
}
