//! Reading numeric CSV tables with located errors.

use super::problems::{CaseError, Problems};
use std::path::Path;

/// A numeric CSV table: header names and rows of numbers.
#[derive(Clone, Debug)]
pub struct NumericCsv {
    pub headers: Vec<String>,
    /// Cells that are not finite numbers are NaN here and listed in `bad`.
    pub rows: Vec<Vec<f64>>,
    /// (row number in the file, column index, cell text) of every cell that is not a number.
    pub bad: Vec<(usize, usize, String)>,
}

impl NumericCsv {
    /// A table from named columns of numbers (arrays of a caller, not a file): every value
    /// that is not finite is listed in `bad` as a CSV cell would be, so that the case reports
    /// it where it is used. Rows are numbered from 2, as in a file with a header line.
    pub fn from_rows(headers: Vec<String>, rows: Vec<Vec<f64>>) -> Self {
        let mut bad = Vec::new();
        for (r, row) in rows.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                if !v.is_finite() {
                    bad.push((r + 2, c, format!("{v}")));
                }
            }
        }
        NumericCsv { headers, rows, bad }
    }

    /// Index of a column by name (exact, after trimming).
    pub fn column(&self, name: &str) -> Option<usize> {
        self.headers.iter().position(|h| h == name)
    }

    /// Records a problem for every cell of column `c` that is not a finite number; true if
    /// the column is clean. Only the columns a case uses are checked, so text columns (such as
    /// a `dominant` label) may stand beside the numbers.
    pub fn require(&self, c: usize, path: &Path, pr: &mut Problems) -> bool {
        let mut ok = true;
        for (row, col, text) in &self.bad {
            if *col == c {
                ok = false;
                pr.push(
                    path,
                    format!("row {row}, column {}", self.headers[c]),
                    format!("'{text}' is not a finite number; expected a number"),
                );
            }
        }
        ok
    }

    /// The values of column `c`.
    pub fn values(&self, c: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r[c]).collect()
    }
}

/// Reads a CSV file whose cells are all numbers. Every cell that is not a finite number is
/// reported as `file: row R, column NAME: ...`.
pub fn read_numeric(path: &Path) -> Result<NumericCsv, CaseError> {
    let text = super::files::read_text(path, "a CSV file")?;
    parse_numeric(&text, path)
}

/// Parses CSV text whose cells are all numbers (as [`read_numeric`]; `path` labels the
/// messages): the browser build and other callers without files use it.
pub fn parse_numeric(text: &str, path: &Path) -> Result<NumericCsv, CaseError> {
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let headers: Vec<String> = rdr
        .headers()
        .map_err(|e| CaseError::single(path, "header", format!("{e}; expected a header row")))?
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut rows = Vec::new();
    let mut bad = Vec::new();
    let mut err = CaseError::default();
    for (i, rec) in rdr.records().enumerate() {
        let row_no = i + 2;
        let rec = match rec {
            Ok(r) => r,
            Err(e) => {
                err.problems.extend(
                    CaseError::single(path, format!("row {row_no}"), format!("{e}")).problems,
                );
                continue;
            }
        };
        if rec.len() != headers.len() {
            err.problems.extend(
                CaseError::single(
                    path,
                    format!("row {row_no}"),
                    format!(
                        "has {} cells; expected {} as in the header",
                        rec.len(),
                        headers.len()
                    ),
                )
                .problems,
            );
            continue;
        }
        let mut row = Vec::with_capacity(rec.len());
        for (c, cell) in rec.iter().enumerate() {
            match cell.parse::<f64>() {
                Ok(v) if v.is_finite() => row.push(v),
                _ => {
                    bad.push((row_no, c, cell.to_string()));
                    row.push(f64::NAN);
                }
            }
        }
        rows.push(row);
    }
    if rows.is_empty() && err.problems.is_empty() {
        return Err(CaseError::single(
            path,
            "rows",
            "the table has no data rows; expected at least one",
        ));
    }
    if err.problems.is_empty() {
        Ok(NumericCsv { headers, rows, bad })
    } else {
        Err(err)
    }
}
