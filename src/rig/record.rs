//! A rig record: two acceleration channels with their metadata (flow speed, rig, instruments,
//! seed and the true derivatives), as CSV text: `#`-lines carry the metadata as JSON, then a
//! header and one row per sample. Reading and writing files is the caller's (the CLI's).

use super::instruments::Instruments;
use super::truth::Truth;
use serde::{Deserialize, Serialize};

/// What a record carries besides its samples.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RecordMeta {
    pub speed_m_s: f64,
    pub seed: u64,
    /// "rapier" or "state_space".
    pub simulator: String,
    /// Rig data needed by the identifier: B, m, J, ρ, still-air frequencies (Hz) and damping.
    pub width_m: f64,
    pub mass_kg_m: f64,
    pub inertia_kg_m2_m: f64,
    pub air_density: f64,
    pub frequency_hz: [f64; 2],
    pub damping: [f64; 2],
    /// The trigger's initial (η, θ) in m and rad (Table 2 "initial deflection / twisting").
    pub initial_state: [f64; 2],
    pub instruments: Instruments,
    /// The full range used by the converter, m/s².
    pub range_m_s2: f64,
    /// The truth (derivatives at the in-wind frequencies).
    pub truth: Truth,
    /// The derivative source, as text.
    pub derivatives: String,
}

/// A record.
#[derive(Clone, Debug)]
pub struct Record {
    pub meta: RecordMeta,
    /// Sampling interval, s.
    pub dt_s: f64,
    /// (channel 1 windward, channel 2 leeward), m/s².
    pub samples: Vec<[f64; 2]>,
}

/// Why a record could not be read.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error(
        "line 1: no '# spanwind rig record' line; expected a record written by `spanwind rig`"
    )]
    NotARecord,
    #[error("metadata: {0}")]
    Meta(String),
    #[error("line {line}: {what}")]
    Row { line: usize, what: String },
    #[error("the record has {0} samples; expected at least 16")]
    TooShort(usize),
}

/// The sample columns of a record, by name.
pub const COLUMNS: [&str; 3] = ["time_s", "acc_windward_m_s2", "acc_leeward_m_s2"];

/// A JSON error as a person reads it: a line cut short is "ends early", not serde's "EOF".
fn json_problem(e: &serde_json::Error) -> String {
    if e.is_eof() {
        format!(
            "the metadata JSON ends early (at column {}); expected a complete '# meta: {{...}}' line as `spanwind rig` writes it",
            e.column()
        )
    } else {
        format!("{e}; expected the metadata JSON `spanwind rig` writes")
    }
}

impl RecordMeta {
    /// Every number of the metadata against its plausible range (the identifier divides by
    /// them): `field: value is out of range; expected lo to hi unit`.
    pub fn check(&self) -> Result<(), String> {
        let r = |name: &str, v: f64, lo: f64, hi: f64, unit: &str| {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(format!(
                    "{name}: {} is out of range; expected {lo:e} to {hi:e} {unit}",
                    crate::case::problems::fmt_value(v)
                ))
            }
        };
        r("speed_m_s", self.speed_m_s, 0.0, 300.0, "m/s")?;
        r("width_m", self.width_m, 1e-3, 100.0, "m")?;
        r("mass_kg_m", self.mass_kg_m, 1e-3, 1e7, "kg/m")?;
        r(
            "inertia_kg_m2_m",
            self.inertia_kg_m2_m,
            1e-6,
            1e10,
            "kg m²/m",
        )?;
        r("air_density", self.air_density, 0.1, 5.0, "kg/m³")?;
        for k in 0..2 {
            r(
                &format!("frequency_hz[{k}]"),
                self.frequency_hz[k],
                0.01,
                200.0,
                "Hz",
            )?;
            r(
                &format!("damping[{k}]"),
                self.damping[k],
                0.0,
                0.99,
                "(ratio)",
            )?;
            r(
                &format!("initial_state[{k}]"),
                self.initial_state[k],
                -10.0,
                10.0,
                "(m, rad)",
            )?;
        }
        let i = &self.instruments;
        r("instruments.offset_m", i.offset_m, 1e-3, 10.0, "m")?;
        let top = self.frequency_hz[0].max(self.frequency_hz[1]);
        let lo = super::file::MIN_SAMPLES_PER_PERIOD * top;
        if !(i.sample_rate_hz.is_finite() && i.sample_rate_hz >= lo && i.sample_rate_hz <= 1e5) {
            return Err(format!(
                "instruments.sample_rate_hz: {} is out of range; expected {} to 1e5 Hz ({} × the highest frequency)",
                crate::case::problems::fmt_value(i.sample_rate_hz),
                crate::case::problems::fmt_value(lo),
                super::file::MIN_SAMPLES_PER_PERIOD
            ));
        }
        r("range_m_s2", self.range_m_s2, 1e-9, 1e9, "m/s²")?;
        Ok(())
    }
}

impl Record {
    /// The record as CSV text.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("# spanwind rig record\n# meta: ");
        s += &serde_json::to_string(&self.meta).unwrap_or_default();
        s += "\ntime_s,acc_windward_m_s2,acc_leeward_m_s2\n";
        for (k, v) in self.samples.iter().enumerate() {
            s += &format!("{:.6},{:.9e},{:.9e}\n", k as f64 * self.dt_s, v[0], v[1]);
        }
        s
    }

    /// Reads CSV text written by [`Record::to_csv`].
    pub fn from_csv(text: &str) -> Result<Self, RecordError> {
        let mut lines = text.lines().enumerate();
        match lines.next() {
            Some((_, l)) if l.trim() == "# spanwind rig record" => {}
            _ => return Err(RecordError::NotARecord),
        }
        let meta_line = lines
            .next()
            .and_then(|(_, l)| l.strip_prefix("# meta: "))
            .ok_or_else(|| RecordError::Meta("line 2: expected '# meta: {json}'".into()))?;
        let meta: RecordMeta = serde_json::from_str(meta_line)
            .map_err(|e| RecordError::Meta(format!("line 2: {}", json_problem(&e))))?;
        meta.check()
            .map_err(|e| RecordError::Meta(format!("line 2: {e}")))?;
        // The channels by their names, in any order: a correctly labelled file with the
        // columns swapped must not be read as the other channel.
        let (hl, header) = lines.next().ok_or(RecordError::TooShort(0))?;
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        let mut at = [0usize; 3];
        for (k, want) in COLUMNS.iter().enumerate() {
            at[k] = names
                .iter()
                .position(|n| n == want)
                .ok_or_else(|| RecordError::Row {
                    line: hl + 1,
                    what: format!(
                        "header '{header}' has no column {want}; expected the columns {} (in any order)",
                        COLUMNS.join(", ")
                    ),
                })?;
        }
        if let Some(extra) = names.iter().find(|n| !COLUMNS.contains(n)) {
            return Err(RecordError::Row {
                line: hl + 1,
                what: format!(
                    "unknown column '{extra}'; expected only {}",
                    COLUMNS.join(", ")
                ),
            });
        }
        let mut samples = Vec::new();
        let mut times = Vec::new();
        for (i, l) in lines {
            if l.trim().is_empty() {
                continue;
            }
            let v: Vec<f64> = l
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|e| RecordError::Row {
                    line: i + 1,
                    what: format!("{e}; expected three numbers"),
                })?;
            if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
                return Err(RecordError::Row {
                    line: i + 1,
                    what: "expected three finite numbers: time, windward, leeward".into(),
                });
            }
            times.push(v[at[0]]);
            samples.push([v[at[1]], v[at[2]]]);
        }
        if samples.len() < 16 {
            return Err(RecordError::TooShort(samples.len()));
        }
        let dt_s = 1.0 / meta.instruments.sample_rate_hz;
        // The time column against the metadata's sample rate (times are written to 1e-6 s).
        let n = times.len();
        let spacing = (times[n - 1] - times[0]) / (n - 1) as f64;
        if !((spacing - dt_s).abs() <= 1e-3 * dt_s + 2e-6 / (n - 1) as f64) {
            return Err(RecordError::Row {
                line: hl + 2,
                what: format!(
                    "time_s runs in steps of {} s on average; expected 1/instruments.sample_rate_hz = {} s of the metadata",
                    crate::case::problems::fmt_value(spacing),
                    crate::case::problems::fmt_value(dt_s)
                ),
            });
        }
        Ok(Record {
            meta,
            dt_s,
            samples,
        })
    }

    /// Heave and torsion accelerations at the centre of gravity from the two channels:
    /// η̈ = (a1 + a2)/2, θ̈ = (a2 − a1)/(2e) (thesis §4.1.2).
    pub fn heave_torsion(&self) -> Vec<[f64; 2]> {
        let e = self.meta.instruments.offset_m;
        self.samples
            .iter()
            .map(|v| [0.5 * (v[0] + v[1]), (v[1] - v[0]) / (2.0 * e)])
            .collect()
    }
}
