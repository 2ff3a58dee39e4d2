//! Reading an input file: regular files only, of bounded size, with a message that says what
//! the path is when it is not a file to read (a folder, a device such as `/dev/zero`, a FIFO).

use super::problems::CaseError;
use std::io::Read;
use std::path::Path;

/// The largest input file read, bytes (a case's largest table, the mode shapes of a few
/// thousand nodes and a hundred modes, is some tens of MB).
pub const MAX_INPUT_BYTES: u64 = 256 << 20;

/// Why a path cannot be read as an input file, as `what it is; expected {expected}` (without
/// the path, which the caller's message carries).
pub fn unreadable(path: &Path, expected: &str) -> Option<String> {
    match std::fs::metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            Some(format!("does not exist; expected {expected}"))
        }
        Err(e) => Some(format!("cannot be read ({e}); expected {expected}")),
        Ok(m) if m.is_dir() => Some(format!("is a folder; expected {expected}")),
        Ok(m) if !m.is_file() => Some(format!(
            "is not a regular file (a device, FIFO or socket); expected {expected}"
        )),
        Ok(m) if m.len() > MAX_INPUT_BYTES => Some(format!(
            "holds {} MB; expected {expected} of at most {} MB",
            m.len() >> 20,
            MAX_INPUT_BYTES >> 20
        )),
        Ok(_) => None,
    }
}

/// Reads the UTF-8 text of an input file: `file: problem` (field "file") if [`unreadable`],
/// or if it grows past [`MAX_INPUT_BYTES`] while read, or is not text.
pub fn read_text(path: &Path, expected: &str) -> Result<String, CaseError> {
    let fail = |m: String| CaseError::single(path, "file", m);
    if let Some(m) = unreadable(path, expected) {
        return Err(fail(m));
    }
    let f = std::fs::File::open(path)
        .map_err(|e| fail(format!("cannot be read ({e}); expected {expected}")))?;
    let mut bytes = Vec::new();
    f.take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| fail(format!("cannot be read ({e}); expected {expected}")))?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(fail(format!(
            "holds more than {} MB; expected {expected} of at most that",
            MAX_INPUT_BYTES >> 20
        )));
    }
    String::from_utf8(bytes).map_err(|e| {
        fail(format!(
            "is not UTF-8 text (byte {}); expected {expected}",
            e.utf8_error().valid_up_to()
        ))
    })
}
