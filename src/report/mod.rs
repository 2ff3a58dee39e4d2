//! Results as files: CSV tables, JSON, and PNG line charts. Every file is written to a temporary
//! name and renamed into place, so that a failed run leaves no half-written output.

pub mod plot;

use std::io::Write;
use std::path::Path;

/// Errors while writing results.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("{path}: cannot write ({source}); expected a writable output folder")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: cannot draw the chart ({message})")]
    Plot { path: String, message: String },
}

/// Writes `bytes` to `path` atomically (temporary file, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    let err = |e| ReportError::Io {
        path: path.display().to_string(),
        source: e,
    };
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    let mut f = std::fs::File::create(&tmp).map_err(err)?;
    f.write_all(bytes).map_err(err)?;
    f.sync_all().map_err(err)?;
    std::fs::rename(&tmp, path).map_err(err)
}

/// A CSV cell: finite numbers in full precision, anything else empty (never "NaN").
pub fn cell(v: f64) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        String::new()
    }
}
