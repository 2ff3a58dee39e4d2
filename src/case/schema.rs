//! The TOML schema of a case file, as read (before validation). Every field is documented in
//! the README's "Case files" section; units are in the names.

use serde::Deserialize;

#[derive(Debug, Deserialize)]
pub struct CaseFile {
    pub title: Option<String>,
    pub site: SiteFile,
    pub nodes: NodesFile,
    #[serde(default)]
    pub members: Vec<MemberFile>,
    pub modes: ModesFile,
    #[serde(default)]
    pub analysis: AnalysisFile,
}

#[derive(Debug, Deserialize)]
pub struct SiteFile {
    pub latitude_deg: f64,
    pub z0_m: Option<f64>,
    pub reference_height_m: f64,
    #[serde(default = "default_density")]
    pub air_density_kg_m3: f64,
    #[serde(default)]
    pub ground_z_m: f64,
    #[serde(default = "default_wind_along")]
    pub wind_along: String,
    pub ustar_m_s: Option<f64>,
    /// "kaimal" or "none"; absent: "kaimal" where u* is known (log profile, or ustar_m_s
    /// given), "none" on a uniform profile without u*.
    pub uw_cospectrum: Option<String>,
    #[serde(default)]
    pub turbulence: TurbulenceFile,
    #[serde(default)]
    pub coherence: CoherenceFile,
}

fn default_density() -> f64 {
    1.25
}
fn default_wind_along() -> String {
    "x".into()
}

#[derive(Debug, Deserialize)]
pub struct TurbulenceFile {
    pub model: String,
    pub iu: Option<f64>,
    pub iw: Option<f64>,
    pub xlu_m: Option<f64>,
    pub xlw_m: Option<f64>,
}

impl Default for TurbulenceFile {
    fn default() -> Self {
        TurbulenceFile {
            model: "esdu85020".into(),
            iu: None,
            iw: None,
            xlu_m: None,
            xlw_m: None,
        }
    }
}

#[derive(Debug, Deserialize)]
pub struct CoherenceFile {
    pub model: String,
    pub cu: Option<Vec<f64>>,
    pub cw: Option<Vec<f64>>,
}

impl Default for CoherenceFile {
    fn default() -> Self {
        CoherenceFile {
            model: "esdu86010".into(),
            cu: None,
            cw: None,
        }
    }
}

#[derive(Debug, Deserialize)]
pub struct NodesFile {
    pub file: Option<String>,
    #[serde(default = "default_node_column")]
    pub id_column: String,
    pub points: Option<Vec<Vec<f64>>>,
}

pub fn default_node_column() -> String {
    "node".into()
}

#[derive(Debug, Deserialize)]
pub struct MemberFile {
    pub name: Option<String>,
    pub kind: String,
    pub nodes: Option<Vec<i64>>,
    pub node_range: Option<Vec<i64>>,
    pub width_m: f64,
    pub depth_m: Option<f64>,
    pub interference_lengths_m: Option<Vec<f64>>,
    pub mass_kg_m: Option<f64>,
    pub inertia_kg_m2_m: Option<f64>,
    #[serde(default)]
    pub coefficients: CoefficientsFile,
    #[serde(default)]
    pub flutter: FlutterFile,
    #[serde(default)]
    pub admittance: AdmittanceFile,
    pub viv: Option<VivFile>,
}

/// `[members.viv]` (and `[viv]` of a section-model file): thesis ch. 3 data.
#[derive(Clone, Debug, Default, Deserialize)]
pub struct VivFile {
    pub preset: Option<String>,
    pub height_m: Option<f64>,
    pub c_eta: Option<CurveFile>,
    pub c_theta: Option<CurveFile>,
    pub delta0: Option<Vec<f64>>,
    pub k_u: Option<Vec<f64>>,
    pub sigma_cr: Option<Vec<f64>>,
    pub delta_min: Option<Vec<f64>>,
    pub gamma: Option<Vec<f64>>,
    pub turbulence_reduction: Option<bool>,
    pub correlation: Option<String>,
    pub correlation_a: Option<Vec<f64>>,
    pub correlation_c: Option<f64>,
    pub s_vs: Option<CurveFile>,
    pub s_ms: Option<CurveFile>,
    pub c_s: Option<f64>,
    pub branch: Option<String>,
}

/// A curve against the reduced velocity U/(h n): one of `poly`, `inverse_square`, `table`.
#[derive(Clone, Debug, Default, Deserialize)]
pub struct CurveFile {
    pub poly: Option<Vec<f64>>,
    pub inverse_square: Option<f64>,
    pub table: Option<String>,
    pub ranges: Option<Vec<Vec<f64>>>,
}

/// A section-model file for `spanwind viv`.
#[derive(Debug, Deserialize)]
pub struct SectionModelFile {
    pub title: Option<String>,
    pub section: SectionFile,
    #[serde(default)]
    pub viv: VivFile,
    pub speeds_m_s: SpeedsFile,
}

#[derive(Debug, Deserialize)]
pub struct SectionFile {
    pub preset: Option<String>,
    pub width_m: Option<f64>,
    pub mass_kg_m: Option<f64>,
    pub inertia_kg_m2_m: Option<f64>,
    pub frequency_hz: Option<Vec<f64>>,
    pub damping: Option<Vec<f64>>,
    pub length_m: Option<f64>,
    pub air_density_kg_m3: Option<f64>,
    pub iu: Option<f64>,
    pub record_s: Option<f64>,
}

/// Flow speeds: a list or "start:stop:step".
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum SpeedsFile {
    Range(String),
    List(Vec<f64>),
}

#[derive(Debug, Default, Deserialize)]
pub struct CoefficientsFile {
    pub axes: Option<String>,
    pub cd: Option<f64>,
    pub dcd: Option<f64>,
    pub cl: Option<f64>,
    pub dcl: Option<f64>,
    pub ch: Option<f64>,
    pub dch: Option<f64>,
    pub cv: Option<f64>,
    pub dcv: Option<f64>,
    pub cm: Option<f64>,
    pub dcm: Option<f64>,
}

#[derive(Debug, Deserialize)]
pub struct FlutterFile {
    pub source: String,
    pub file: Option<String>,
    pub apparent_mass: Option<String>,
    #[serde(default)]
    pub quasi_steady_p1: bool,
    /// Replace A2* by the flat plate's A2* × (1 − U/(nB)/this): a sign reversal of the torsional
    /// damping derivative at this reduced velocity (thesis Table 3, "deduced sign reversal").
    pub a2_sign_reversal: Option<f64>,
    /// Outside a table's range: "quasi_steady" (default) or "hold".
    pub extrapolate: Option<String>,
}

impl Default for FlutterFile {
    fn default() -> Self {
        FlutterFile {
            source: "quasi_steady".into(),
            file: None,
            apparent_mass: None,
            quasi_steady_p1: false,
            a2_sign_reversal: None,
            extrapolate: None,
        }
    }
}

#[derive(Debug, Deserialize)]
pub struct AdmittanceFile {
    pub model: String,
    pub decay: Option<f64>,
    pub file: Option<String>,
    pub components: Option<Vec<String>>,
}

impl Default for AdmittanceFile {
    fn default() -> Self {
        AdmittanceFile {
            model: "unity".into(),
            decay: None,
            file: None,
            components: None,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum ModalMassFile {
    Word(String),
    List(Vec<f64>),
}

#[derive(Debug, Deserialize)]
pub struct ModesFile {
    pub shapes: String,
    #[serde(default = "default_node_column")]
    pub node_column: String,
    #[serde(default = "default_column_pattern")]
    pub column: String,
    #[serde(default = "default_xi")]
    pub xi: String,
    #[serde(default = "default_eta")]
    pub eta: String,
    #[serde(default = "default_theta")]
    pub theta: String,
    pub properties: Option<String>,
    pub frequencies_hz: Option<Vec<f64>>,
    pub damping_ratio: Option<f64>,
    pub damping_ratios: Option<Vec<f64>>,
    pub modal_mass: Option<ModalMassFile>,
    pub select: Option<Vec<usize>>,
}

fn default_column_pattern() -> String {
    "mode{mode}_{dof}".into()
}
fn default_xi() -> String {
    "xi".into()
}
fn default_eta() -> String {
    "eta".into()
}
fn default_theta() -> String {
    "theta".into()
}

#[derive(Debug, Default, Deserialize)]
pub struct AnalysisFile {
    pub wind_speeds_m_s: Option<Vec<f64>>,
    pub wind_speeds: Option<String>,
    pub frequency_min_hz: Option<f64>,
    pub frequency_max_hz: Option<f64>,
    pub frequency_step_hz: Option<f64>,
    pub resonance_step_hz: Option<f64>,
    pub output_nodes: Option<Vec<i64>>,
    pub averaging_time_s: Option<f64>,
    pub static_twist: Option<bool>,
    /// "app_a" (default) or "nodal".
    pub load_lumping: Option<String>,
    /// "adaptive" (default) or "fixed".
    pub frequency_grid: Option<String>,
    /// Relative error bound of the adaptive integration on the modal variances.
    pub variance_tolerance: Option<f64>,
}
