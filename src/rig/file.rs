//! Rig files (TOML): a preset and optional overrides of the rig, the instruments, the
//! excitation and the flutter derivatives of the section (thesis §4.1, Table 2).

use super::{Instruments, Rig};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Samples per period of the rig's highest still-air frequency that a record must have at
/// least (the same bound is checked on a record's metadata when it is read back).
pub const MIN_SAMPLES_PER_PERIOD: f64 = 4.0;

/// A rig file that cannot be used, with the file, the field and what was expected.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{0}")]
pub struct RigFileError(pub String);

impl From<crate::case::CaseError> for RigFileError {
    fn from(e: crate::case::CaseError) -> Self {
        RigFileError(e.to_string())
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RigFile {
    preset: String,
    #[serde(default)]
    rig: RigOverrides,
    #[serde(default)]
    instruments: Option<Instruments>,
    #[serde(default)]
    excitation: Option<crate::rig::sim::Excitation>,
    #[serde(default)]
    flutter: Option<FlutterTable>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FlutterTable {
    /// "flat_plate", "table" or "rational_fit".
    source: String,
    /// The table (CSV: reduced_velocity and any of P1..A6; missing columns are zero), relative to
    /// the rig file; for "table", and for "rational_fit" of a table.
    file: Option<PathBuf>,
    /// For "rational_fit": the number of lags (1-4, default 3).
    lags: Option<usize>,
    /// Outside the table's range: "quasi_steady" (default) or "hold".
    extrapolate: Option<String>,
}

fn read_table(
    path: &Path,
    shown: &str,
    extrapolate: crate::aero::Extrapolation,
) -> Result<crate::aero::DerivativeSource, RigFileError> {
    let at = |what: String| RigFileError(format!("{shown}: {what}"));
    if let Some(why) = crate::case::files::unreadable(path, "a CSV derivative table") {
        return Err(at(why));
    }
    let mut rd = csv::Reader::from_path(path).map_err(|e| at(format!("cannot read ({e})")))?;
    let head: Vec<String> = rd
        .headers()
        .map_err(|e| at(e.to_string()))?
        .iter()
        .map(|h| h.trim().to_string())
        .collect();
    let names = [
        "P1", "P2", "P3", "P4", "P5", "P6", "H1", "H2", "H3", "H4", "H5", "H6", "A1", "A2", "A3",
        "A4", "A5", "A6",
    ];
    let xcol = head.iter().position(|h| h == "reduced_velocity").ok_or_else(|| at("header: no reduced_velocity column; expected reduced_velocity and derivative columns P1..A6".into()))?;
    let cols: Vec<Option<usize>> = names
        .iter()
        .map(|n| head.iter().position(|h| h == n))
        .collect();
    let (mut x, mut v) = (Vec::new(), vec![Vec::new(); 18]);
    for (i, row) in rd.records().enumerate() {
        let row = row.map_err(|e| at(format!("row {}: {e}", i + 2)))?;
        let num = |c: usize| -> Result<f64, RigFileError> {
            row.get(c)
                .and_then(|s| s.trim().parse::<f64>().ok())
                .filter(|f| f.is_finite())
                .ok_or_else(|| {
                    at(format!(
                        "row {}, column {}: expected a finite number",
                        i + 2,
                        head[c]
                    ))
                })
        };
        x.push(num(xcol)?);
        for (k, c) in cols.iter().enumerate() {
            v[k].push(match c {
                Some(c) => num(*c)?,
                None => 0.0,
            });
        }
    }
    let t = crate::aero::table::Table1d::new(x, v).map_err(|e| at(e.to_string()))?;
    Ok(crate::aero::DerivativeSource::Table(
        crate::aero::DerivativeTable::new(t).with_extrapolation(extrapolate),
    ))
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RigOverrides {
    length_m: Option<f64>,
    width_m: Option<f64>,
    mass_kg_m: Option<f64>,
    inertia_kg_m2_m: Option<f64>,
    frequency_hz: Option<[f64; 2]>,
    damping: Option<[f64; 2]>,
    trigger_lift_m: Option<f64>,
    spring_angle_deg: Option<f64>,
}

/// Reads a rig file; every problem names the file and the field.
pub fn load_rig(
    path: &Path,
) -> Result<(Rig, Instruments, Option<crate::rig::sim::Excitation>), RigFileError> {
    let at = |what: String| RigFileError(format!("{}: {what}", path.display()));
    let text = crate::case::files::read_text(path, "a TOML rig file")?;
    let (f, _unknown): (RigFile, Vec<String>) =
        crate::case::parse_toml(&text, path, "a rig file (see the README)")?;
    if f.preset != "karkinen" {
        return Err(at(format!("preset: '{}'; expected \"karkinen\"", f.preset)));
    }
    let mut rig = Rig::karkinen();
    let o = &f.rig;
    // Plausible ranges of a wind-tunnel section model.
    let pos = |name: &str, v: f64| {
        let (lo, hi, unit) = match name {
            "length_m" | "width_m" => (0.01, 20.0, "m"),
            "mass_kg_m" => (0.01, 1e5, "kg/m"),
            "inertia_kg_m2_m" => (1e-6, 1e6, "kg m²/m"),
            "frequency_hz" => (0.01, 200.0, "Hz"),
            "trigger_lift_m" => (1e-6, 1.0, "m"),
            _ => (f64::MIN_POSITIVE, f64::MAX, ""),
        };
        if v.is_finite() && v >= lo && v <= hi {
            Ok(v)
        } else {
            Err(at(format!(
                "rig.{name}: {} is out of range; expected {lo} to {hi} {unit}",
                crate::case::problems::fmt_value(v)
            )))
        }
    };
    if let Some(v) = o.length_m {
        rig.length_m = pos("length_m", v)?;
    }
    if let Some(v) = o.width_m {
        rig.width_m = pos("width_m", v)?;
    }
    if let Some(v) = o.mass_kg_m {
        rig.mass_kg_m = pos("mass_kg_m", v)?;
    }
    if let Some(v) = o.inertia_kg_m2_m {
        rig.inertia_kg_m2_m = pos("inertia_kg_m2_m", v)?;
    }
    if let Some(v) = o.frequency_hz {
        rig.frequency_hz = [pos("frequency_hz", v[0])?, pos("frequency_hz", v[1])?];
    }
    if let Some(v) = o.damping {
        for z in v {
            if !(z.is_finite() && (0.0..1.0).contains(&z)) {
                return Err(at(format!("rig.damping: {z}; expected a ratio in [0, 1)")));
            }
        }
        rig.damping = v;
    }
    if let Some(v) = o.trigger_lift_m {
        rig.trigger_lift_m = pos("trigger_lift_m", v)?;
    }
    if let Some(v) = o.spring_angle_deg {
        if !(v.is_finite() && (0.0..80.0).contains(&v)) {
            return Err(at(format!("rig.spring_angle_deg: {v}; expected 0 to 80")));
        }
        rig.spring_angle_rad = v.to_radians();
    }
    if let Some(fl) = &f.flutter {
        let base = path.parent().unwrap_or(Path::new("."));
        let extrapolate = crate::aero::Extrapolation::from_name(fl.extrapolate.as_deref())
            .map_err(|e| at(format!("flutter.extrapolate: {e}")))?;
        let table = |fl: &FlutterTable| {
            match &fl.file {
            Some(file) if file.as_os_str().is_empty() => Err(at(
                "flutter.file: empty; expected the derivative table (CSV; relative paths start at the rig file's folder)".into(),
            )),
            Some(file) => read_table(
                &base.join(file),
                &format!(
                    "{}: flutter.file '{}'",
                    path.display(),
                    base.join(file).display()
                ),
                extrapolate,
            ),
            None => Err(at(
                "flutter.file: missing; expected the derivative table (CSV)".into(),
            )),
        }
        };
        match fl.source.as_str() {
            "flat_plate" => {}
            "table" => rig.derivatives = table(fl)?,
            "rational_fit" => {
                if fl.file.is_some() {
                    rig.derivatives = table(fl)?;
                }
                let lags = fl.lags.unwrap_or(3);
                if !(1..=4).contains(&lags) {
                    return Err(at(format!("flutter.lags: {lags}; expected 1 to 4")));
                }
                // K from U/(nB) = 30 to 1.
                let pi2 = 2.0 * std::f64::consts::PI;
                rig.rational_fit = Some(crate::time::rfa::fit(
                    &rig.derivatives,
                    pi2 / 30.0,
                    pi2,
                    lags,
                ));
            }
            other => {
                return Err(at(format!(
                "flutter.source: '{other}'; expected \"flat_plate\", \"table\" or \"rational_fit\""
            )))
            }
        }
    }
    let inst = f.instruments.unwrap_or_default();
    let range = |name: &str, v: f64, lo: f64, hi: f64, what: &str| {
        if v.is_finite() && v >= lo && v <= hi {
            Ok(())
        } else {
            Err(at(format!(
                "instruments.{name}: {v} is out of range; expected {lo} to {hi} {what}"
            )))
        }
    };
    range("offset_m", inst.offset_m, 1e-3, 10.0, "m")?;
    range("sample_rate_hz", inst.sample_rate_hz, 1.0, 1e5, "Hz")?;
    range(
        "averaging",
        inst.averaging as f64,
        1.0,
        1e4,
        "readings per sample",
    )?;
    range(
        "bits",
        inst.bits as f64,
        0.0,
        32.0,
        "bits (0: no quantisation)",
    )?;
    if let Some(v) = inst.snr_db {
        range("snr_db", v, -20.0, 200.0, "dB")?;
    }
    if let Some(v) = inst.range_m_s2 {
        range("range_m_s2", v, 1e-6, 1e6, "m/s²")?;
    }
    for (k, g) in inst.gain_error.iter().enumerate() {
        range(
            &format!("gain_error[{k}]"),
            *g,
            -0.5,
            0.5,
            "(relative gain error)",
        )?;
    }
    // The free decays must be sampled well above Nyquist: below 2 × the torsion frequency the
    // records alias and the identifier fits nonsense.
    let f_top = rig.frequency_hz[0].max(rig.frequency_hz[1]);
    if inst.sample_rate_hz < MIN_SAMPLES_PER_PERIOD * f_top {
        return Err(at(format!(
            "instruments.sample_rate_hz: {} Hz is too low for the rig's {} Hz mode; expected at least {MIN_SAMPLES_PER_PERIOD} × its frequency ({} Hz): twice it is the Nyquist limit, the rest is room for the in-wind frequency shift and the identifier's band",
            crate::case::problems::fmt_value(inst.sample_rate_hz),
            crate::case::problems::fmt_value(f_top),
            crate::case::problems::fmt_value(MIN_SAMPLES_PER_PERIOD * f_top),
        )));
    }
    if let Some(e) = &f.excitation {
        let ok = [
            e.turbulence_intensity_w,
            e.turbulence_scale_m,
            e.vortex_c_rms[0],
            e.vortex_c_rms[1],
            e.strouhal,
        ]
        .iter()
        .all(|v| v.is_finite() && *v >= 0.0);
        if !ok {
            return Err(at(
                "excitation: every field must be a finite number ≥ 0".into()
            ));
        }
    }
    Ok((rig, inst, f.excitation))
}
