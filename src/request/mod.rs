//! Requests as values the library checks, once, for every front end: a field out of its range
//! is a [`FieldProblem`] naming the field as the library names it (`speed_m_s`), the value and
//! what is expected; the command line, Python and the page only say the field their own way
//! (`--speed`, `speed_m_s=`) through [`FieldProblem::message`]. The requests themselves stand
//! beside what they ask for (`time::synth::SynthRequest`).

use std::fmt;

/// One field of a request outside its range.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldProblem {
    /// The field as the library names it (`duration_s`).
    pub field: &'static str,
    pub value: f64,
    /// What is expected, with the unit: "1 to 1e7 s".
    pub expected: String,
}

impl FieldProblem {
    /// The message with the field named as a front end names it:
    /// `NAME: value is out of range; expected …`.
    pub fn message(&self, name: &str) -> String {
        format!(
            "{name}: {} is out of range; expected {}",
            fmt_value(self.value),
            self.expected
        )
    }
}

impl fmt::Display for FieldProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message(self.field))
    }
}

/// `value` within [lo, hi] (finite), or the problem of `field` with `lo to hi unit`.
pub fn in_range(
    field: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    unit: &str,
) -> Result<(), FieldProblem> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(FieldProblem {
            field,
            value,
            expected: format!("{} to {} {unit}", fmt_bound(lo), fmt_bound(hi)),
        })
    }
}

/// A value as read, in exponent form when it is huge or tiny (never 300 digits).
pub fn fmt_value(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e6).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// A bound as a person writes it: 0.5, 100, 1e-3, 2e6.
pub fn fmt_bound(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-2..1e5).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_problem_names_the_field_the_front_end_gives_it() {
        let p = in_range("duration_s", 1e300, 1.0, 1e7, "s").unwrap_err();
        assert_eq!(
            p.message("--duration"),
            "--duration: 1e300 is out of range; expected 1 to 1e7 s"
        );
        assert_eq!(
            p.to_string(),
            "duration_s: 1e300 is out of range; expected 1 to 1e7 s"
        );
        assert!(in_range("x", f64::NAN, 0.0, 1.0, "").is_err());
        assert!(in_range("x", 1.0, 0.0, 1.0, "").is_ok());
    }
}
