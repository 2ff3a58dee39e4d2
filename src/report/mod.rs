//! Results as files: CSV tables, JSON, and PNG line charts. Every file is written to a temporary
//! name and renamed into place, so that a failed run leaves no half-written output.

pub mod flutter;
pub mod identify;
pub mod plot;
pub mod run;
pub mod synth;
pub mod verify;
pub mod viv;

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

/// The marker a folder holds while a command writes into it (and after a run that failed
/// part-way): its outputs are then not one consistent set.
pub const INCOMPLETE_MARKER: &str = "INCOMPLETE";

/// Marks `dir` as being written (the file [`INCOMPLETE_MARKER`] with an explanation); call
/// [`finish_output`] when every output is written. A run that fails in between leaves the
/// marker, so a folder never silently mixes new tables with old charts.
pub fn begin_output(dir: &Path, command: &str) -> Result<(), ReportError> {
    write_atomic(
        &dir.join(INCOMPLETE_MARKER),
        format!("`{command}` is writing this folder, or stopped before it finished: the files here are not one consistent set of results.\n").as_bytes(),
    )
}

/// Removes the marker of [`begin_output`]: every output of the command is written.
pub fn finish_output(dir: &Path) -> Result<(), ReportError> {
    let p = dir.join(INCOMPLETE_MARKER);
    match std::fs::remove_file(&p) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(ReportError::Io {
            path: p.display().to_string(),
            source: e,
        }),
    }
}

/// A CSV cell: finite numbers in full precision, anything else empty (never "NaN").
pub fn cell(v: f64) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        String::new()
    }
}
