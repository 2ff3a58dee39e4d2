//! The cases the lessons compute: ordinary spanwind case files (TOML and CSV text) written from
//! the sliders, so that the page runs exactly what `spanwind flutter` or `spanwind run` would
//! run on the same files, and can offer them for download.

use serde::Deserialize;
use spanwind::case::csvio::parse_numeric;
use spanwind::case::Case;
use std::collections::HashMap;
use std::path::Path;

/// The measured derivatives of the bundled box girder (U/(nB) 0.2-40, corrected signs).
pub const BOX_GIRDER_TABLE: &str =
    include_str!("../../data/box-girder-section/flutter_derivatives.csv");

/// A case as files: the TOML text and the CSV tables it names.
#[derive(Clone, Debug)]
pub struct CaseFiles {
    pub name: String,
    pub toml: String,
    pub tables: Vec<(String, String)>,
}

impl CaseFiles {
    /// Loads and validates the case as `spanwind` loads it from files.
    pub fn load(&self) -> Result<Case, String> {
        let mut t = HashMap::new();
        for (name, text) in &self.tables {
            let csv = parse_numeric(text, Path::new(name)).map_err(|e| e.to_string())?;
            t.insert(name.clone(), csv);
        }
        spanwind::case::load_with_tables(&self.toml, Path::new(&self.name), &t)
            .map_err(|e| e.to_string())
    }

    /// The files as a JSON object {name: text} (the page's download and the browser test).
    pub fn to_json(&self) -> serde_json::Value {
        let mut m = serde_json::Map::new();
        m.insert(self.name.clone(), self.toml.clone().into());
        for (n, t) in &self.tables {
            m.insert(n.clone(), t.clone().into());
        }
        serde_json::Value::Object(m)
    }
}

/// Checks `v` lies in [lo, hi]; the message names the slider's field, the value and the range.
pub fn in_range(field: &'static str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<f64, String> {
    // The library's range check and message, as the CLI and Python give them.
    spanwind::request::in_range(field, v, lo, hi, unit)
        .map(|_| v)
        .map_err(|p| p.to_string())
}

/// The aerodynamics of the section.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Aero {
    /// Theodorsen's flat plate (thesis §2.4.3) with its quasi-steady static coefficients.
    FlatPlate,
    /// The bundled box girder's measured derivatives and static coefficients.
    BoxGirder,
}

/// A rigid section on heave and torsion springs (thesis §2.4, the section of Fig. 9 kind).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SectionParams {
    pub width_m: f64,
    pub mass_kg_m: f64,
    pub inertia_kg_m2_m: f64,
    pub heave_hz: f64,
    pub torsion_hz: f64,
    pub damping_ratio: f64,
    pub aero: Aero,
    /// Top of the speed range the branches are drawn to, m/s (the search goes 30 % further).
    pub speed_max_m_s: f64,
}

impl Default for SectionParams {
    fn default() -> Self {
        SectionParams {
            width_m: 31.0,
            mass_kg_m: 22740.0,
            inertia_kg_m2_m: 2.47e6,
            heave_hz: 0.100,
            torsion_hz: 0.278,
            damping_ratio: 0.003,
            aero: Aero::BoxGirder,
            speed_max_m_s: 100.0,
        }
    }
}

impl SectionParams {
    /// Every slider within its range (the page's ranges; the message names the field).
    pub fn validate(&self) -> Result<(), String> {
        in_range("width_m", self.width_m, 1.0, 80.0, "m")?;
        in_range("mass_kg_m", self.mass_kg_m, 100.0, 1e6, "kg/m")?;
        in_range(
            "inertia_kg_m2_m",
            self.inertia_kg_m2_m,
            100.0,
            1e9,
            "kg m²/m",
        )?;
        in_range("heave_hz", self.heave_hz, 0.01, 5.0, "Hz")?;
        in_range("torsion_hz", self.torsion_hz, 0.01, 5.0, "Hz")?;
        in_range("damping_ratio", self.damping_ratio, 0.0, 0.1, "")?;
        in_range("speed_max_m_s", self.speed_max_m_s, 5.0, 300.0, "m/s")?;
        Ok(())
    }
}

const COEFF_FLAT: &str =
    "cd = 0.0\ndcd = 0.0\ncl = 0.0\ndcl = 6.283185307179586\ncm = 0.0\ndcm = 1.5707963267948966\n";
const COEFF_BOX: &str = "cd = 0.077\ndcd = 0.27\ncl = 0.067\ndcl = 4.37\ncm = 0.028\ndcm = 1.17\n";

/// The site block: uniform mean wind (no roughness length), von Kármán turbulence,
/// exponential coherence.
#[allow(clippy::too_many_arguments)]
fn site(iu: f64, iw: f64, xlu: f64, xlw: f64, cy: f64) -> String {
    format!(
        "[site]\nlatitude_deg = 60.0\nreference_height_m = 60.0\nwind_along = \"y\"\nair_density_kg_m3 = 1.25\nuw_cospectrum = \"none\"\n\n\
         [site.turbulence]\nmodel = \"von_karman\"\niu = {iu:?}\niw = {iw:?}\nxlu_m = {xlu:?}\nxlw_m = {xlw:?}\n\n\
         [site.coherence]\nmodel = \"exponential\"\ncu = [0.0, {cy:?}, 10.0]\ncw = [0.0, {:?}, 3.0]\n\n",
        0.65 * cy
    )
}

fn flutter_block(aero: Aero) -> (&'static str, String) {
    match aero {
        Aero::FlatPlate => (
            COEFF_FLAT,
            "[members.flutter]\nsource = \"flat_plate\"\napparent_mass = \"full\"\n".into(),
        ),
        Aero::BoxGirder => (
            COEFF_BOX,
            "[members.flutter]\nsource = \"table\"\nfile = \"flutter_derivatives.csv\"\n".into(),
        ),
    }
}

/// The flutter lesson's case: a 1 m section, two modes (pure heave, pure torsion) with the
/// member's mass and inertia as generalised masses, speeds 1 m/s to the top in 60 steps.
pub fn section_case(p: &SectionParams) -> Result<CaseFiles, String> {
    p.validate()?;
    let (coeff, flutter) = flutter_block(p.aero);
    let step = (p.speed_max_m_s - 1.0) / 60.0;
    let toml = format!(
        "title = \"Section lesson: B = {b} m, f_eta = {fh} Hz, f_theta = {ft} Hz\"\n\n{site}\
         [nodes]\nfile = \"section.csv\"\n\n\
         [[members]]\nname = \"section\"\nkind = \"deck\"\nnodes = [1, 2]\nwidth_m = {b:?}\ndepth_m = {d:?}\nmass_kg_m = {m:?}\ninertia_kg_m2_m = {j:?}\n\n\
         [members.coefficients]\naxes = \"wind\"\n{coeff}\n{flutter}\n\
         [modes]\nshapes = \"section.csv\"\nfrequencies_hz = [{fh:?}, {ft:?}]\ndamping_ratio = {z:?}\nmodal_mass = \"from-members\"\n\n\
         [analysis]\nwind_speeds = \"1:{top:?}:{step:?}\"\nfrequency_max_hz = {fmax:?}\nfrequency_step_hz = {fstep:?}\nresonance_step_hz = {rstep:?}\noutput_nodes = [1]\n",
        b = p.width_m,
        d = p.width_m / 10.0,
        m = p.mass_kg_m,
        j = p.inertia_kg_m2_m,
        fh = p.heave_hz,
        ft = p.torsion_hz,
        z = p.damping_ratio,
        top = 1.0 + 60.0 * step,
        site = site(0.10, 0.05, 200.0, 20.0, 10.0),
        fmax = 4.0 * p.heave_hz.max(p.torsion_hz),
        fstep = p.heave_hz.max(p.torsion_hz) / 100.0,
        rstep = p.heave_hz.min(p.torsion_hz) / 500.0,
    );
    let csv = "node,x,y,z,mode1_xi,mode1_eta,mode1_theta,mode2_xi,mode2_eta,mode2_theta\n\
               1,-0.5,0,60,0,1,0,0,0,1\n2,0.5,0,60,0,1,0,0,0,1\n";
    let mut tables = vec![("section.csv".to_string(), csv.to_string())];
    if p.aero == Aero::BoxGirder {
        tables.push(("flutter_derivatives.csv".into(), BOX_GIRDER_TABLE.into()));
    }
    Ok(CaseFiles {
        name: "section.toml".into(),
        toml,
        tables,
    })
}

/// Admittance of the buffeting loads (thesis §2.2.3).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum AdmittanceChoice {
    Unity,
    Sears,
    SearsHorlock,
    Davenport,
}

impl AdmittanceChoice {
    fn block(self) -> &'static str {
        match self {
            AdmittanceChoice::Unity => "[members.admittance]\nmodel = \"unity\"\n",
            AdmittanceChoice::Sears => "[members.admittance]\nmodel = \"sears\"\n",
            AdmittanceChoice::SearsHorlock => "[members.admittance]\nmodel = \"sears_horlock\"\n",
            AdmittanceChoice::Davenport => {
                "[members.admittance]\nmodel = \"davenport\"\ndecay = 7.0\n"
            }
        }
    }
}

/// The buffeting and time-domain lessons' deck: a straight, rigid segment of the box girder
/// (span `span_m`, 11 nodes, three uniform modes ξ, η, θ) in turbulent wind at one speed.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpanParams {
    pub speed_m_s: f64,
    pub iu: f64,
    pub iw: f64,
    pub xlu_m: f64,
    /// Exponential coherence decay of u along the span (w takes 0.65 of it).
    pub coherence_decay: f64,
    pub span_m: f64,
    pub admittance: AdmittanceChoice,
    /// Whether the deck has its lateral mode (0.052 Hz): the time-domain lesson leaves it out,
    /// its decay time (about 1000 s) would need a start-up of an hour.
    #[serde(default = "yes")]
    pub lateral_mode: bool,
}

fn yes() -> bool {
    true
}

impl Default for SpanParams {
    fn default() -> Self {
        SpanParams {
            speed_m_s: 30.0,
            iu: 0.10,
            iw: 0.05,
            xlu_m: 200.0,
            coherence_decay: 10.0,
            span_m: 100.0,
            admittance: AdmittanceChoice::SearsHorlock,
            lateral_mode: true,
        }
    }
}

impl SpanParams {
    pub fn validate(&self) -> Result<(), String> {
        in_range("speed_m_s", self.speed_m_s, 1.0, 70.0, "m/s")?;
        in_range("iu", self.iu, 0.01, 0.3, "")?;
        in_range("iw", self.iw, 0.005, 0.2, "")?;
        in_range("xlu_m", self.xlu_m, 10.0, 1000.0, "m")?;
        in_range("coherence_decay", self.coherence_decay, 1.0, 40.0, "")?;
        in_range("span_m", self.span_m, 1.0, 1000.0, "m")?;
        Ok(())
    }
}

/// The deck of the buffeting lessons as case files.
pub fn span_case(p: &SpanParams) -> Result<CaseFiles, String> {
    p.validate()?;
    let s = SectionParams::default();
    let (coeff, flutter) = flutter_block(Aero::BoxGirder);
    let toml = format!(
        "title = \"Buffeting lesson: box girder, span {l} m, U = {u} m/s\"\n\n{site}\
         [nodes]\nfile = \"deck.csv\"\n\n\
         [[members]]\nname = \"deck\"\nkind = \"deck\"\nnodes = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11]\nwidth_m = {b:?}\ndepth_m = 3.0\nmass_kg_m = {m:?}\ninertia_kg_m2_m = {j:?}\n\n\
         [members.coefficients]\naxes = \"wind\"\n{coeff}\n{flutter}\n{adm}\n\
         [modes]\nshapes = \"deck.csv\"\nfrequencies_hz = [{freqs}]\ndamping_ratio = {z:?}\nmodal_mass = \"from-members\"\n\n\
         [analysis]\nwind_speeds_m_s = [{u:?}]\nfrequency_max_hz = 1.0\nfrequency_step_hz = 0.002\nresonance_step_hz = 0.0005\noutput_nodes = [6]\n",
        l = p.span_m,
        u = p.speed_m_s,
        b = s.width_m,
        m = s.mass_kg_m,
        j = s.inertia_kg_m2_m,
        z = s.damping_ratio,
        adm = p.admittance.block(),
        freqs = if p.lateral_mode {
            format!("0.052, {:?}, {:?}", s.heave_hz, s.torsion_hz)
        } else {
            format!("{:?}, {:?}", s.heave_hz, s.torsion_hz)
        },
        site = site(p.iu, p.iw, p.xlu_m, p.xlu_m / 10.0, p.coherence_decay),
    );
    let (mut csv, row) = if p.lateral_mode {
        (
            String::from("node,x,y,z,mode1_xi,mode1_eta,mode1_theta,mode2_xi,mode2_eta,mode2_theta,mode3_xi,mode3_eta,mode3_theta\n"),
            "1,0,0,0,1,0,0,0,1",
        )
    } else {
        (
            String::from(
                "node,x,y,z,mode1_xi,mode1_eta,mode1_theta,mode2_xi,mode2_eta,mode2_theta\n",
            ),
            "0,1,0,0,0,1",
        )
    };
    for k in 0..11 {
        let x = p.span_m * (k as f64 / 10.0 - 0.5);
        csv.push_str(&format!("{},{x:?},0,60,{row}\n", k + 1));
    }
    Ok(CaseFiles {
        name: "deck.toml".into(),
        toml,
        tables: vec![
            ("deck.csv".into(), csv),
            ("flutter_derivatives.csv".into(), BOX_GIRDER_TABLE.into()),
        ],
    })
}
