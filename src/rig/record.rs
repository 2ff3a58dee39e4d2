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
            .map_err(|e| RecordError::Meta(format!("line 2: {e}")))?;
        lines.next(); // header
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
            times.push(v[0]);
            samples.push([v[1], v[2]]);
        }
        if samples.len() < 16 {
            return Err(RecordError::TooShort(samples.len()));
        }
        let dt_s = 1.0 / meta.instruments.sample_rate_hz;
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
