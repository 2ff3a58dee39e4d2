//! Located, explained input problems: `file: field: what is wrong; what was expected`.

use std::fmt;
use std::path::{Path, PathBuf};

/// One problem found in an input file.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    pub file: PathBuf,
    /// The field, as a dotted path (`members[2].width_m`), a CSV column, or a row.
    pub field: String,
    /// What is wrong and what was expected.
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {}: {}",
            self.file.display(),
            self.field,
            self.message
        )
    }
}

/// Every problem found while loading a case; loading fails if there is at least one.
#[derive(Clone, Debug, Default, PartialEq, thiserror::Error)]
pub struct CaseError {
    pub problems: Vec<Problem>,
}

impl fmt::Display for CaseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, p) in self.problems.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{p}")?;
        }
        Ok(())
    }
}

impl CaseError {
    /// A single problem.
    pub fn single(file: &Path, field: impl Into<String>, message: impl Into<String>) -> Self {
        CaseError {
            problems: vec![Problem {
                file: file.to_path_buf(),
                field: field.into(),
                message: message.into(),
            }],
        }
    }
}

/// Collects problems during loading.
#[derive(Debug, Default)]
pub struct Problems {
    pub list: Vec<Problem>,
    /// Choices the loader made where the input was silent (a coefficient not given, taken as
    /// zero): not errors, but reported with the case's warnings.
    pub notes: Vec<Problem>,
}

impl Problems {
    /// Records a problem.
    pub fn push(&mut self, file: &Path, field: impl Into<String>, message: impl Into<String>) {
        self.list.push(Problem {
            file: file.to_path_buf(),
            field: field.into(),
            message: message.into(),
        });
    }

    /// Records a stated choice (see [`Problems::notes`]).
    pub fn note(&mut self, file: &Path, field: impl Into<String>, message: impl Into<String>) {
        self.notes.push(Problem {
            file: file.to_path_buf(),
            field: field.into(),
            message: message.into(),
        });
    }

    /// Records every problem of a [`CaseError`].
    pub fn extend(&mut self, e: CaseError) {
        self.list.extend(e.problems);
    }

    /// Checks `lo < v < hi` style ranges and records a problem if `ok` is false.
    pub fn check(&mut self, ok: bool, file: &Path, field: &str, value: f64, expected: &str) {
        if !ok {
            self.push(
                file,
                field,
                format!("{} is out of range; expected {expected}", fmt_value(value)),
            );
        }
    }

    /// A finite number in the plausible physical range [lo, hi] (`what` names the unit and
    /// the quantity): `file: field: value is out of range; expected lo to hi unit`.
    pub fn range(&mut self, file: &Path, field: &str, value: f64, lo: f64, hi: f64, what: &str) {
        self.check(
            value.is_finite() && value >= lo && value <= hi,
            file,
            field,
            value,
            &format!("{} to {} {what}", fmt_bound(lo), fmt_bound(hi)),
        );
    }

    /// A positive finite number.
    pub fn positive(&mut self, file: &Path, field: &str, value: f64, unit: &str) {
        self.check(
            value.is_finite() && value > 0.0,
            file,
            field,
            value,
            &format!("a positive number in {unit}"),
        );
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// Ends loading: `Ok(value)` if there were no problems.
    pub fn finish<T>(self, value: T) -> Result<T, CaseError> {
        if self.list.is_empty() {
            Ok(value)
        } else {
            Err(CaseError {
                problems: self.list,
            })
        }
    }
}

use crate::request::fmt_bound;

pub use crate::request::fmt_value;
