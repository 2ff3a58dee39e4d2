//! One-dimensional tables with linear interpolation.
//!
//! Rule outside the table: the end values are held; [`Table1d::contains`] tells a caller that
//! wants another rule (the derivative tables extrapolate quasi-steadily by default:
//! [`crate::aero::DerivativeTable`]).

/// A table of several columns against one ascending abscissa.
#[derive(Clone, Debug, PartialEq)]
pub struct Table1d {
    x: Vec<f64>,
    columns: Vec<Vec<f64>>,
}

/// Why a table was rejected.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum TableError {
    #[error("the table has no rows; expected at least one")]
    Empty,
    #[error("row {row}: the abscissa {value} is not larger than the one before; expected strictly ascending values")]
    NotAscending { row: usize, value: f64 },
    #[error("row {row}, column {column}: {value} is not a finite number")]
    NotFinite {
        row: usize,
        column: usize,
        value: f64,
    },
    #[error("column {column} has {got} values; expected {expected}")]
    Length {
        column: usize,
        got: usize,
        expected: usize,
    },
}

impl Table1d {
    /// Builds a table; `x` must be strictly ascending and every value finite.
    pub fn new(x: Vec<f64>, columns: Vec<Vec<f64>>) -> Result<Self, TableError> {
        if x.is_empty() {
            return Err(TableError::Empty);
        }
        for (row, v) in x.iter().enumerate() {
            if !v.is_finite() {
                return Err(TableError::NotFinite {
                    row: row + 1,
                    column: 0,
                    value: *v,
                });
            }
            if row > 0 && *v <= x[row - 1] {
                return Err(TableError::NotAscending {
                    row: row + 1,
                    value: *v,
                });
            }
        }
        for (c, col) in columns.iter().enumerate() {
            if col.len() != x.len() {
                return Err(TableError::Length {
                    column: c + 1,
                    got: col.len(),
                    expected: x.len(),
                });
            }
            if let Some((row, v)) = col.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(TableError::NotFinite {
                    row: row + 1,
                    column: c + 1,
                    value: *v,
                });
            }
        }
        Ok(Table1d { x, columns })
    }

    /// The abscissa.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// Number of value columns.
    pub fn width(&self) -> usize {
        self.columns.len()
    }

    /// Whether `x` lies within the tabulated range.
    pub fn contains(&self, x: f64) -> bool {
        x >= self.x[0] && x <= self.x[self.x.len() - 1]
    }

    /// Linear interpolation of column `column` at `x`, holding the end values outside.
    pub fn at(&self, column: usize, x: f64) -> f64 {
        let (i, t) = self.locate(x);
        let c = &self.columns[column];
        if t == 0.0 {
            c[i]
        } else {
            c[i] + t * (c[i + 1] - c[i])
        }
    }

    /// All columns at `x` into `out` (length [`Table1d::width`]).
    pub fn all_at(&self, x: f64, out: &mut [f64]) {
        let (i, t) = self.locate(x);
        for (o, c) in out.iter_mut().zip(&self.columns) {
            *o = if t == 0.0 {
                c[i]
            } else {
                c[i] + t * (c[i + 1] - c[i])
            };
        }
    }

    fn locate(&self, x: f64) -> (usize, f64) {
        let n = self.x.len();
        if n == 1 || x <= self.x[0] || x.is_nan() {
            return (0, 0.0);
        }
        if x >= self.x[n - 1] {
            return (n - 1, 0.0);
        }
        let i = self.x.partition_point(|v| *v <= x) - 1;
        (i, (x - self.x[i]) / (self.x[i + 1] - self.x[i]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_holds() {
        let t = Table1d::new(vec![1.0, 2.0, 4.0], vec![vec![10.0, 20.0, 0.0]]).unwrap();
        assert_eq!(t.at(0, 1.5), 15.0);
        assert_eq!(t.at(0, 3.0), 10.0);
        assert_eq!(t.at(0, -5.0), 10.0);
        assert_eq!(t.at(0, 9.0), 0.0);
        assert!(t.contains(2.0) && !t.contains(4.1));
    }

    #[test]
    fn rejects_bad_tables() {
        assert_eq!(
            Table1d::new(vec![1.0, 1.0], vec![]),
            Err(TableError::NotAscending { row: 2, value: 1.0 })
        );
        assert!(matches!(
            Table1d::new(vec![1.0, 2.0], vec![vec![1.0, f64::NAN]]),
            Err(TableError::NotFinite {
                row: 2,
                column: 1,
                ..
            })
        ));
    }
}
