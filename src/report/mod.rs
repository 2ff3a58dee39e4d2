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
    #[error("{path}: {what}; expected {expected}")]
    Target {
        path: String,
        what: String,
        expected: String,
    },
    #[error("{path}: another spanwind run ({holder}) is writing here; expected one run per output at a time: wait for it to finish, or choose another output")]
    Busy { path: String, holder: String },
}

fn io_error(path: &Path) -> impl Fn(std::io::Error) -> ReportError + '_ {
    move |e| ReportError::Io {
        path: path.display().to_string(),
        source: e,
    }
}

/// What a path names, for the output checks: nothing yet, a regular file, a folder, a
/// character device (`/dev/null`, `/dev/full`) or another special file (a FIFO, a socket).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathKind {
    Missing,
    File,
    Dir,
    CharDevice,
    Special,
}

/// The kind of `path` (following symbolic links).
pub fn path_kind(path: &Path) -> PathKind {
    match std::fs::metadata(path) {
        Err(_) => PathKind::Missing,
        Ok(m) if m.is_file() => PathKind::File,
        Ok(m) if m.is_dir() => PathKind::Dir,
        Ok(m) => {
            #[cfg(unix)]
            {
                use std::os::unix::fs::FileTypeExt;
                if m.file_type().is_char_device() {
                    return PathKind::CharDevice;
                }
            }
            let _ = m;
            PathKind::Special
        }
    }
}

/// Writes `bytes` to `path` atomically: a temporary file of this process beside it, then a
/// rename over it, so that a failed run never leaves a half-written file. A rename replaces
/// only a regular file: a character device (`/dev/null`) is written directly (an error such
/// as a full disk is reported, not swallowed), and a folder or any other special file is
/// refused.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    let err = io_error(path);
    match path_kind(path) {
        PathKind::Missing | PathKind::File => {}
        PathKind::CharDevice => {
            let mut f = std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(&err)?;
            return f.write_all(bytes).and_then(|_| f.flush()).map_err(err);
        }
        PathKind::Dir => {
            return Err(ReportError::Target {
                path: path.display().to_string(),
                what: "is a folder".into(),
                expected: "a file name to write".into(),
            })
        }
        PathKind::Special => {
            return Err(ReportError::Target {
                path: path.display().to_string(),
                what: "is a special file (a FIFO or a socket)".into(),
                expected: "a regular file name to write".into(),
            })
        }
    }
    let tmp = temporary_beside(path);
    let mut f = std::fs::File::create(&tmp).map_err(&err)?;
    let written = f.write_all(bytes).and_then(|_| f.sync_all());
    drop(f);
    if let Err(e) = written.and_then(|_| std::fs::rename(&tmp, path)) {
        let _ = std::fs::remove_file(&tmp);
        return Err(err(e));
    }
    Ok(())
}

/// A temporary name beside `path` that no other process or call uses:
/// `.NAME.PID.N.tmp`.
pub(crate) fn temporary_beside(path: &Path) -> std::path::PathBuf {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(
        ".{name}.{}.{}.tmp",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ))
}

/// An exclusive, advisory lock held while a run writes an output (released when dropped,
/// and by the operating system if the process dies): a second run on the same output is
/// refused with [`ReportError::Busy`] instead of mixing its files with the first's.
#[derive(Debug)]
pub struct OutputLock {
    _file: std::fs::File,
}

impl OutputLock {
    /// Takes the lock file `path` (created if missing, left in place afterwards: removing it
    /// would let two runs lock two different files). `who` names the run in the message a
    /// second run gets.
    pub fn acquire(path: &Path, who: &str) -> Result<Self, ReportError> {
        let f = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(path)
            .map_err(io_error(path))?;
        match f.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                let holder = std::fs::read_to_string(path).unwrap_or_default();
                let holder = holder.trim();
                return Err(ReportError::Busy {
                    path: path
                        .parent()
                        .filter(|p| !p.as_os_str().is_empty())
                        .map(|p| p.display().to_string())
                        .unwrap_or_else(|| path.display().to_string()),
                    holder: if holder.is_empty() {
                        "its lock file is held".into()
                    } else {
                        holder.to_string()
                    },
                });
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(io_error(path)(e)),
        }
        let _ = f.set_len(0);
        let _ = (&f).write_all(format!("{who}, process {}\n", std::process::id()).as_bytes());
        Ok(OutputLock { _file: f })
    }
}

/// The marker a folder holds while a command writes into it (and after a run that failed
/// part-way): its outputs are then not one consistent set.
pub const INCOMPLETE_MARKER: &str = "INCOMPLETE";

/// The lock file of an output folder (see [`OutputLock`]).
pub const LOCK_FILE: &str = ".spanwind.lock";

/// An output folder being written by one command: locked, emptied of that command's earlier
/// outputs, and marked [`INCOMPLETE_MARKER`] until [`finish_output`].
#[derive(Debug)]
pub struct OutputDir {
    dir: std::path::PathBuf,
    manifest: std::path::PathBuf,
    before: std::collections::BTreeSet<std::ffi::OsString>,
    started: std::time::SystemTime,
    _lock: OutputLock,
}

fn manifest_name(command: &str) -> String {
    let short = command.rsplit(' ').next().unwrap_or(command);
    format!(".spanwind-{short}.outputs")
}

fn reserved(name: &std::ffi::OsStr) -> bool {
    let n = name.to_string_lossy();
    n == INCOMPLETE_MARKER
        || n == LOCK_FILE
        || (n.starts_with(".spanwind-") && n.ends_with(".outputs"))
        || (n.starts_with('.') && (n.ends_with(".tmp") || n.ends_with(".tmp.png")))
}

fn regular_files(
    dir: &Path,
) -> Result<Vec<(std::ffi::OsString, std::time::SystemTime)>, ReportError> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).map_err(io_error(dir))? {
        let e = e.map_err(io_error(dir))?;
        if let Ok(m) = e.metadata() {
            if m.is_file() && !reserved(&e.file_name()) {
                out.push((e.file_name(), m.modified().unwrap_or(std::time::UNIX_EPOCH)));
            }
        }
    }
    Ok(out)
}

/// Opens `dir` (created if missing) for `command`'s outputs: takes its lock
/// ([`LOCK_FILE`]), removes the files the same command wrote there last time (listed in its
/// manifest `.spanwind-COMMAND.outputs`; nothing else is touched), and writes the
/// [`INCOMPLETE_MARKER`]. A run that fails before [`finish_output`] leaves the marker, so a
/// folder never silently mixes new tables with an earlier run's charts.
pub fn begin_output(dir: &Path, command: &str) -> Result<OutputDir, ReportError> {
    match path_kind(dir) {
        PathKind::Missing | PathKind::Dir => {}
        _ => {
            return Err(ReportError::Target {
                path: dir.display().to_string(),
                what: "is not a folder".into(),
                expected: "an output folder (created if missing)".into(),
            })
        }
    }
    std::fs::create_dir_all(dir).map_err(io_error(dir))?;
    let lock = OutputLock::acquire(&dir.join(LOCK_FILE), &format!("`{command}`"))?;
    let manifest = dir.join(manifest_name(command));
    if let Ok(text) = std::fs::read_to_string(&manifest) {
        for name in text.lines().map(str::trim).filter(|n| !n.is_empty()) {
            // Names only, never a path: a manifest cannot reach outside the folder.
            if name.contains('/') || name.contains('\\') || name == ".." {
                continue;
            }
            let p = dir.join(name);
            if path_kind(&p) == PathKind::File {
                std::fs::remove_file(&p).map_err(io_error(&p))?;
            }
        }
    }
    write_atomic(
        &dir.join(INCOMPLETE_MARKER),
        format!("`{command}` is writing this folder, or stopped before it finished: the files here are not one consistent set of results.\n").as_bytes(),
    )?;
    let started = std::time::SystemTime::now();
    let before = regular_files(dir)?.into_iter().map(|(n, _)| n).collect();
    Ok(OutputDir {
        dir: dir.to_path_buf(),
        manifest,
        before,
        started,
        _lock: lock,
    })
}

/// Ends [`begin_output`]: lists the files this run wrote in the command's manifest (the ones
/// new to the folder, or modified since it began), removes the marker and releases the lock.
pub fn finish_output(o: OutputDir) -> Result<(), ReportError> {
    let mut names: Vec<String> = regular_files(&o.dir)?
        .into_iter()
        .filter(|(n, t)| !o.before.contains(n) || *t >= o.started)
        .map(|(n, _)| n.to_string_lossy().into_owned())
        .collect();
    names.sort();
    write_atomic(&o.manifest, (names.join("\n") + "\n").as_bytes())?;
    let p = o.dir.join(INCOMPLETE_MARKER);
    match std::fs::remove_file(&p) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(io_error(&p)(e)),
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
