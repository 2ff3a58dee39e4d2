//! The validation campaigns of `validation/` as code (issue 8): each recomputes what its folder's
//! README compares, against reference values the program did not produce (closed forms,
//! published numbers, the thesis's tables), and gives a verdict. `spanwind validate` runs them.
//!
//! Campaigns read the bundled cases through `case::load` (paths relative to the repository
//! root given to [`run`]); everything else is computation.

mod checks;

use serde::Serialize;
use std::path::Path;

/// One compared quantity.
#[derive(Clone, Debug, Serialize)]
pub struct Check {
    pub quantity: String,
    pub computed: f64,
    pub reference: f64,
    /// Where the reference value comes from.
    pub source: String,
    /// The tolerance, as text (what |computed − reference| must stay within, and why).
    pub tolerance: String,
    pub pass: bool,
}

/// A campaign's result.
#[derive(Clone, Debug, Serialize)]
pub struct Campaign {
    pub name: &'static str,
    pub title: &'static str,
    pub checks: Vec<Check>,
    /// Notes printed with the result (departures, what is informative only).
    pub notes: Vec<String>,
}

impl Campaign {
    pub fn pass(&self) -> bool {
        !self.checks.is_empty() && self.checks.iter().all(|c| c.pass)
    }
}

/// Why a campaign could not run.
#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    #[error("unknown campaign '{0}'; expected one of: {1}")]
    Unknown(String, String),
    #[error("{0}")]
    Case(#[from] crate::case::CaseError),
    #[error("{0}")]
    Failed(String),
}

/// A campaign: its name (the validation/ folder), title, whether it is slow (minutes), and
/// the function that runs it from the repository root.
pub struct Entry {
    pub name: &'static str,
    pub title: &'static str,
    pub slow: bool,
    run: fn(&Path) -> Result<Campaign, CampaignError>,
}

/// Every campaign, in the order of the README's table.
pub fn all() -> Vec<Entry> {
    use checks::*;
    vec![
        Entry {
            name: "flat-plate",
            title: FLAT_PLATE,
            slow: false,
            run: flat_plate,
        },
        Entry {
            name: "typical-section",
            title: TYPICAL_SECTION,
            slow: false,
            run: typical_section,
        },
        Entry {
            name: "table3-wind",
            title: TABLE3,
            slow: false,
            run: table3_wind,
        },
        Entry {
            name: "karkinen-viv",
            title: KARKINEN_VIV,
            slow: false,
            run: karkinen_viv,
        },
        Entry {
            name: "synthesis",
            title: SYNTHESIS,
            slow: false,
            run: synthesis,
        },
        Entry {
            name: "timedomain-flat-plate",
            title: TD_FLAT,
            slow: false,
            run: timedomain_flat_plate,
        },
        Entry {
            name: "timedomain-karkinen-viv",
            title: TD_VIV,
            slow: false,
            run: timedomain_karkinen_viv,
        },
        Entry {
            name: "identifier",
            title: IDENTIFIER,
            slow: false,
            run: identifier,
        },
        Entry {
            name: "thesis-bridges",
            title: BRIDGES,
            slow: false,
            run: thesis_bridges,
        },
        Entry {
            name: "timedomain-12-modes",
            title: TD_12,
            slow: true,
            run: timedomain_12_modes,
        },
        Entry {
            name: "timedomain-12-modes-uniform",
            title: TD_12_UNIFORM,
            slow: true,
            run: timedomain_12_modes_uniform,
        },
        Entry {
            name: "timedomain-resolution",
            title: TD_RESOLUTION,
            slow: true,
            run: timedomain_resolution,
        },
    ]
}

/// Runs campaign `name` from the repository root `root`.
pub fn run(name: &str, root: &Path) -> Result<Campaign, CampaignError> {
    let list = all();
    let e = list.iter().find(|e| e.name == name).ok_or_else(|| {
        CampaignError::Unknown(
            name.to_string(),
            list.iter().map(|e| e.name).collect::<Vec<_>>().join(", "),
        )
    })?;
    (e.run)(root)
}

/// |computed/reference − 1| ≤ rel.
pub(crate) fn relative(
    quantity: &str,
    computed: f64,
    reference: f64,
    rel: f64,
    source: &str,
) -> Check {
    Check {
        quantity: quantity.into(),
        computed,
        reference,
        source: source.into(),
        tolerance: format!("{:.3} % relative", 100.0 * rel),
        pass: computed.is_finite() && (computed / reference - 1.0).abs() <= rel,
    }
}

/// |computed − reference| ≤ abs.
pub(crate) fn absolute(
    quantity: &str,
    computed: f64,
    reference: f64,
    abs: f64,
    source: &str,
) -> Check {
    Check {
        quantity: quantity.into(),
        computed,
        reference,
        source: source.into(),
        tolerance: format!("± {abs:.3}"),
        pass: computed.is_finite() && (computed - reference).abs() <= abs,
    }
}
