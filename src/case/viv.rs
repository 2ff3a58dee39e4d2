//! `[members.viv]` and section-model files (thesis ch. 3) from the schema, with every problem
//! named by file and field.

use super::csvio::read_numeric;
use super::parse::parse_range;
use super::problems::{CaseError, Problems};
use super::schema::{CurveFile, SectionModelFile, SpeedsFile, VivFile};
use crate::aero::Table1d;
use crate::viv::section_model::SectionModel;
use crate::viv::{CurveShape, ReducedCurve, VivCorrelation, VivSection};
use std::path::Path;

/// Builds a member's (or section model's) VIV data; `key` is the TOML path of the table,
/// `default_height_m` the member's depth.
pub fn viv_section(
    v: &VivFile,
    file: &Path,
    key: &str,
    default_height_m: f64,
    pr: &mut Problems,
) -> VivSection {
    let base = file.parent().map(Path::to_path_buf).unwrap_or_default();
    let k = |f: &str| format!("{key}.{f}");
    let mut s = match v.preset.as_deref() {
        None => VivSection {
            c_rms: [ReducedCurve::zero(), ReducedCurve::zero()],
            signature: [ReducedCurve::zero(), ReducedCurve::zero()],
            correlation: VivCorrelation::EhsanBosch {
                a: VivCorrelation::EHSAN_BOSCH,
            },
            ..VivSection::karkinen(default_height_m)
        },
        Some("karkinen") => VivSection::karkinen(default_height_m),
        Some(other) => {
            pr.push(
                file,
                k("preset"),
                format!("'{other}'; expected \"karkinen\" (Table 3 and Eq. 117-118) or no preset"),
            );
            VivSection::karkinen(default_height_m)
        }
    };
    if let Some(h) = v.height_m {
        pr.range(
            file,
            &k("height_m"),
            h,
            1e-3,
            100.0,
            "m (the section depth h)",
        );
        s.height_m = h;
    }
    let pair = |name: &str,
                val: &Option<Vec<f64>>,
                target: &mut [f64; 2],
                lo: f64,
                hi: f64,
                what: &str,
                pr: &mut Problems| {
        if let Some(x) = val {
            if x.len() != 2 {
                pr.push(
                    file,
                    k(name),
                    format!("{} values; expected two, [heave, torsion]", x.len()),
                );
                return;
            }
            for (i, xi) in x.iter().enumerate() {
                if !(xi.is_finite() && *xi >= lo && *xi <= hi) {
                    pr.push(
                        file,
                        format!("{}[{i}]", k(name)),
                        format!("{xi}; expected {what}"),
                    );
                }
            }
            *target = [x[0], x[1]];
        }
    };
    pair(
        "delta0",
        &v.delta0,
        &mut s.delta0,
        0.0,
        2.0,
        "a relative bandwidth in [0, 2] (Eq. 77; 0.05-0.1 typical)",
        pr,
    );
    pair(
        "k_u",
        &v.k_u,
        &mut s.k_u,
        0.0,
        10.0,
        "a constant in [0, 10] (Eq. 76; 1.414-1.665)",
        pr,
    );
    pair(
        "sigma_cr",
        &v.sigma_cr,
        &mut s.sigma_cr,
        1e-9,
        10.0,
        "a positive critical σ: σ_η/h and σ_θ in rad (Eq. 78)",
        pr,
    );
    pair(
        "delta_min",
        &v.delta_min,
        &mut s.delta_min,
        0.0,
        2.0,
        "a relative bandwidth in [0, 2] (Eq. 78)",
        pr,
    );
    pair(
        "gamma",
        &v.gamma,
        &mut s.gamma,
        0.1,
        10.0,
        "an exponent in [0.1, 10] (Eq. 78; 2 in the thesis)",
        pr,
    );
    if let Some(b) = &v.branch {
        s.branch = match b.as_str() {
            "upper" => crate::viv::Branch::Upper,
            "from_rest" => crate::viv::Branch::FromRest,
            other => {
                pr.push(file, k("branch"), format!("'{other}'; expected \"upper\" (the largest stable response) or \"from_rest\""));
                crate::viv::Branch::Upper
            }
        };
    }
    if let Some(t) = v.turbulence_reduction {
        s.turbulence_reduction = t;
    }
    if let Some(c) = &v.correlation {
        s.correlation = match c.as_str() {
            "ehsan_bosch" => {
                let a = match &v.correlation_a {
                    None => VivCorrelation::EHSAN_BOSCH,
                    Some(a) if a.len() == 4 && a.iter().all(|x| x.is_finite() && *x > 0.0) => {
                        [a[0], a[1], a[2], a[3]]
                    }
                    Some(a) => {
                        pr.push(
                            file,
                            k("correlation_a"),
                            format!("{a:?}; expected four positive constants a1..a4 of Eq. 85"),
                        );
                        VivCorrelation::EHSAN_BOSCH
                    }
                };
                VivCorrelation::EhsanBosch { a }
            }
            "exponential" => match v.correlation_c {
                Some(c) if c.is_finite() && c >= 0.0 => VivCorrelation::Exponential { c },
                other => {
                    pr.push(
                        file,
                        k("correlation_c"),
                        format!("{other:?}; expected the decay c ≥ 0 of exp(−c|Δs|/h)"),
                    );
                    VivCorrelation::Full
                }
            },
            "full" => VivCorrelation::Full,
            other => {
                pr.push(
                    file,
                    k("correlation"),
                    format!("'{other}'; expected \"ehsan_bosch\", \"exponential\" or \"full\""),
                );
                VivCorrelation::Full
            }
        };
    }
    if let Some(c) = v.c_s {
        if !(c.is_finite() && c >= 0.0) {
            pr.push(
                file,
                k("c_s"),
                format!("{c}; expected a decay coefficient ≥ 0 (Eq. 44; 4 in Table 3)"),
            );
        }
        s.c_s = c;
    }
    let [c_eta, c_theta] = &mut s.c_rms;
    let [s_vs, s_ms] = &mut s.signature;
    for (name, cf, slot) in [
        ("c_eta", &v.c_eta, c_eta),
        ("c_theta", &v.c_theta, c_theta),
        ("s_vs", &v.s_vs, s_vs),
        ("s_ms", &v.s_ms, s_ms),
    ] {
        if let Some(cf) = cf {
            if let Some(c) = curve(cf, file, &base, &k(name), pr) {
                *slot = c;
            }
        }
    }
    s
}

fn curve(
    c: &CurveFile,
    file: &Path,
    base: &Path,
    key: &str,
    pr: &mut Problems,
) -> Option<ReducedCurve> {
    let given = [
        c.poly.is_some(),
        c.inverse_square.is_some(),
        c.table.is_some(),
    ];
    if given.iter().filter(|x| **x).count() != 1 {
        pr.push(file, key, "expected exactly one of poly = [c0, c1, ...] (ascending powers of U/(hn)), inverse_square = c ((c/U_r)²), table = \"file.csv\" (columns reduced_velocity, value)");
        return None;
    }
    let mut ranges = Vec::new();
    for (i, r) in c.ranges.iter().flatten().enumerate() {
        if r.len() != 2 || !(r[0].is_finite() && r[1].is_finite() && r[0] <= r[1]) {
            pr.push(
                file,
                format!("{key}.ranges[{i}]"),
                format!("{r:?}; expected [low, high] reduced velocities with low ≤ high"),
            );
        } else {
            ranges.push([r[0], r[1]]);
        }
    }
    let shape = if let Some(p) = &c.poly {
        if p.iter().any(|x| !x.is_finite()) {
            pr.push(file, format!("{key}.poly"), "expected finite coefficients");
            return None;
        }
        CurveShape::Polynomial(p.clone())
    } else if let Some(v) = c.inverse_square {
        if !v.is_finite() {
            pr.push(
                file,
                format!("{key}.inverse_square"),
                "expected a finite constant",
            );
            return None;
        }
        CurveShape::InverseSquare(v)
    } else {
        let rel = c.table.as_ref().unwrap();
        let p = base.join(rel);
        let expected =
            "a CSV table of reduced_velocity, value (relative paths start at the file's folder)";
        if rel.trim().is_empty() {
            pr.push(
                file,
                format!("{key}.table"),
                format!("empty; expected {expected}"),
            );
            return None;
        }
        if let Some(why) = super::files::unreadable(&p, expected) {
            pr.push(
                file,
                format!("{key}.table"),
                format!("'{}' {why}", p.display()),
            );
            return None;
        }
        let t = match read_numeric(&p) {
            Ok(t) => t,
            Err(e) => {
                pr.extend(e);
                return None;
            }
        };
        let (Some(x), Some(y)) = (t.column("reduced_velocity"), t.column("value")) else {
            pr.push(&p, "header", "expected columns reduced_velocity, value");
            return None;
        };
        if !(t.require(x, &p, pr) & t.require(y, &p, pr)) {
            return None;
        }
        match Table1d::new(t.values(x), vec![t.values(y)]) {
            Ok(tb) => CurveShape::Table(tb),
            Err(e) => {
                pr.push(&p, "reduced_velocity", e.to_string());
                return None;
            }
        }
    };
    Some(ReducedCurve { shape, ranges })
}

/// A section model and its flow speeds, from a `spanwind viv` file.
pub struct SectionCase {
    pub title: String,
    pub model: SectionModel,
    pub speeds_m_s: Vec<f64>,
}

/// Loads a section-model file (see the README's "Section-model files").
pub fn load_section(path: &Path) -> Result<SectionCase, CaseError> {
    let text = super::files::read_text(path, "a TOML section-model file")?;
    let mut unknown = Vec::new();
    let de = toml::Deserializer::parse(&text).map_err(|e| {
        CaseError::single(
            path,
            "syntax",
            format!("{}; expected TOML", e.message().trim()),
        )
    })?;
    let f: SectionModelFile =
        super::parse::deserialize_located(de, &mut unknown).map_err(|(field, e)| {
            CaseError::single(
                path,
                field.unwrap_or_else(|| "syntax".into()),
                format!(
                    "{}; expected a section-model file (see the README)",
                    e.message().trim()
                ),
            )
        })?;
    let mut pr = Problems::default();
    for u in unknown {
        pr.push(path, &u, "unknown key; expected one of the keys documented in the README's \"Section-model files\"");
    }
    let sf = &f.section;
    let mut m = match sf.preset.as_deref() {
        Some("karkinen") | None => SectionModel::karkinen(),
        Some(other) => {
            pr.push(
                path,
                "section.preset",
                format!("'{other}'; expected \"karkinen\" (thesis Table 1) or no preset"),
            );
            SectionModel::karkinen()
        }
    };
    if sf.preset.is_none() {
        for (name, v) in [
            ("width_m", sf.width_m),
            ("mass_kg_m", sf.mass_kg_m),
            ("inertia_kg_m2_m", sf.inertia_kg_m2_m),
            ("length_m", sf.length_m),
        ] {
            if v.is_none() {
                pr.push(
                    path,
                    format!("section.{name}"),
                    "missing; expected a positive number (or preset = \"karkinen\")",
                );
            }
        }
        if sf.frequency_hz.is_none() || sf.damping.is_none() {
            pr.push(
                path,
                "section.frequency_hz",
                "frequency_hz and damping are required without a preset; expected [heave, torsion]",
            );
        }
    }
    // Plausible ranges: a section model in a tunnel or a bridge deck's full-scale section.
    for (name, v, slot, lo, hi, unit) in [
        ("width_m", sf.width_m, &mut m.width_m, 0.01, 100.0, "m"),
        (
            "mass_kg_m",
            sf.mass_kg_m,
            &mut m.mass_kg_m,
            0.01,
            1e6,
            "kg/m",
        ),
        (
            "inertia_kg_m2_m",
            sf.inertia_kg_m2_m,
            &mut m.inertia_kg_m2_m,
            1e-6,
            1e10,
            "kg m²/m",
        ),
        ("length_m", sf.length_m, &mut m.length_m, 0.01, 1e4, "m"),
        (
            "air_density_kg_m3",
            sf.air_density_kg_m3,
            &mut m.air_density,
            0.5,
            2.0,
            "kg/m³",
        ),
        ("record_s", sf.record_s, &mut m.record_s, 1.0, 1e6, "s"),
    ] {
        if let Some(v) = v {
            pr.range(path, &format!("section.{name}"), v, lo, hi, unit);
            *slot = v;
        }
    }
    if let Some(iu) = sf.iu {
        if !(iu.is_finite() && (0.0..1.0).contains(&iu)) {
            pr.push(
                path,
                "section.iu",
                format!("{iu}; expected a turbulence intensity in [0, 1) (0 = smooth flow)"),
            );
        }
        m.iu = iu;
    }
    for (name, v, slot, lo, hi) in [
        (
            "frequency_hz",
            &sf.frequency_hz,
            &mut m.frequency_hz,
            1e-3,
            200.0,
        ),
        ("damping", &sf.damping, &mut m.damping, 1e-6, 0.5),
    ] {
        if let Some(v) = v {
            if v.len() != 2 || v.iter().any(|x| !(x.is_finite() && *x >= lo && *x <= hi)) {
                pr.push(
                    path,
                    format!("section.{name}"),
                    format!("{v:?}; expected [heave, torsion], each in [{lo}, {hi}]"),
                );
            } else {
                *slot = [v[0], v[1]];
            }
        }
    }
    let h = m.section.height_m;
    // A Kärkinen section model starts from the Kärkinen section data unless [viv] says otherwise.
    let mut vf = f.viv.clone();
    if vf.preset.is_none() && sf.preset.as_deref() == Some("karkinen") {
        vf.preset = Some("karkinen".into());
    }
    m.section = viv_section(&vf, path, "viv", h, &mut pr);
    let speeds = match &f.speeds_m_s {
        SpeedsFile::List(v) => v.clone(),
        SpeedsFile::Range(s) => parse_range(s).unwrap_or_else(|| {
            pr.push(
                path,
                "speeds_m_s",
                format!(
                    "'{s}'; expected \"start:stop:step\" with 0 < step and start ≤ stop, or a list"
                ),
            );
            vec![]
        }),
    };
    if speeds.is_empty()
        || speeds.len() > 100_000
        || speeds
            .iter()
            .any(|u| !(u.is_finite() && *u > 0.0 && *u <= 300.0))
    {
        pr.push(
            path,
            "speeds_m_s",
            format!(
                "{} speeds; expected 1 to 100 000 flow speeds above 0 and at most 300 m/s",
                speeds.len()
            ),
        );
    }
    pr.finish(SectionCase {
        title: f
            .title
            .clone()
            .unwrap_or_else(|| path.display().to_string()),
        model: m,
        speeds_m_s: speeds,
    })
}
