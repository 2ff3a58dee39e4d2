//! The input model: TOML case files, mode-shape import from CSV with a column map, and tables
//! of flutter derivatives and admittances. Loading validates everything and reports every
//! problem as `file: field: what is wrong; what was expected`.
//!
//! Relative paths in a case resolve against the case file's folder.

pub mod csvio;
pub mod problems;
pub mod schema;

mod build;
pub mod viv;

pub use build::load_str;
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
}

/// Loads and validates a case file.
pub fn load(path: &Path) -> Result<Case, CaseError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        CaseError::single(
            path,
            "file",
            format!("cannot be read ({e}); expected a TOML case file"),
        )
    })?;
    load_str(&text, path)
}

/// Warnings about a loaded case that do not stop it: data that contradict each other in a way
/// a sign slip or a unit slip would cause. Each names the member and what was found; `spanwind
/// check` prints them.
pub fn warnings(case: &Case) -> Vec<String> {
    let mut out = Vec::new();
    for m in &case.model.members {
        if let Some(t) = m.aero.derivatives.table() {
            for w in crate::aero::consistency::check_table(t, &m.aero.coefficients) {
                out.push(format!(
                    "{}: member '{}': flutter derivative table: {}",
                    case.path.display(),
                    m.name,
                    w.message
                ));
            }
        }
    }
    out
}
