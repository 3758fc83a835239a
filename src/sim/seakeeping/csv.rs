//! The plain comma-separated text both seakeeping formats are written in: a header line of
//! column names, each with its unit in parentheses (`heave (m)`), then one row of numbers
//! per line. Lines starting with `#` and blank lines are skipped (but counted, so that a
//! row's number is its line in the file).

use super::error::{DataError, Problem};
use std::path::Path;

/// A file's text, read whole, and the name its errors give.
pub(super) fn read(path: &Path) -> Result<(String, String), super::SeaError> {
    let file = path.display().to_string();
    match std::fs::read_to_string(path) {
        Ok(text) => Ok((file, text)),
        Err(source) => Err(super::SeaError::Read { file, source }),
    }
}

/// A column of the header: its name (lower case) and unit (`""` when none is given).
#[derive(Debug, Clone)]
pub(super) struct Column {
    /// As written, for errors.
    pub written: String,
    pub name: String,
    pub unit: String,
}

/// The header and the data rows (line number, fields), comments and blank lines skipped.
pub(super) struct Table<'a> {
    pub file: &'a str,
    pub header_row: usize,
    pub columns: Vec<Column>,
    pub rows: Vec<(usize, Vec<&'a str>)>,
}

impl<'a> Table<'a> {
    /// Split `text`; `file` names it in errors.
    pub fn parse(file: &'a str, text: &'a str) -> Result<Self, DataError> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let Some((header_row, header)) = lines.next() else {
            return Err(DataError {
                file: file.to_string(),
                row: 1,
                column: String::new(),
                problem: Problem::TooFewRows { rows: 0, needed: 1 },
            });
        };
        let columns = header.split(',').map(column).collect();
        let rows = lines
            .map(|(i, l)| (i, l.split(',').map(str::trim).collect()))
            .collect();
        Ok(Self {
            file,
            header_row,
            columns,
            rows,
        })
    }

    /// An error at `row` in column `c`.
    pub fn error(&self, row: usize, c: usize, problem: Problem) -> DataError {
        self.error_named(row, &self.columns[c].written, problem)
    }

    /// An error at `row` in the column named `column`.
    pub fn error_named(&self, row: usize, column: &str, problem: Problem) -> DataError {
        DataError {
            file: self.file.to_string(),
            row,
            column: column.to_string(),
            problem,
        }
    }

    /// The index of the column named `name`, or the error of its absence.
    pub fn find(&self, name: &str) -> Result<usize, DataError> {
        self.columns
            .iter()
            .position(|c| c.name == name)
            .ok_or_else(|| self.error_named(self.header_row, name, Problem::MissingColumn))
    }

    /// No two columns share a name.
    pub fn check_unique(&self) -> Result<(), DataError> {
        for (i, c) in self.columns.iter().enumerate() {
            if self.columns[..i].iter().any(|d| d.name == c.name) {
                return Err(self.error(self.header_row, i, Problem::DuplicateColumn));
            }
        }
        Ok(())
    }

    /// The text of column `c` in a row (an error when the row is too short or it is empty).
    pub fn text(&self, row: &(usize, Vec<&'a str>), c: usize) -> Result<&'a str, DataError> {
        match row.1.get(c) {
            Some(s) if !s.is_empty() => Ok(s),
            _ => Err(self.error(row.0, c, Problem::MissingValue)),
        }
    }

    /// The finite number in column `c` of a row.
    pub fn number(&self, row: &(usize, Vec<&'a str>), c: usize) -> Result<f64, DataError> {
        let s = self.text(row, c)?;
        let v: f64 = s
            .parse()
            .map_err(|_| self.error(row.0, c, Problem::NotANumber(s.to_string())))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.error(row.0, c, Problem::NotFinite(v)))
        }
    }
}

/// `name (unit)` or `name`, lower-cased and trimmed.
fn column(cell: &str) -> Column {
    let written = cell.trim().to_string();
    let (name, unit) = match written.split_once('(') {
        Some((n, rest)) => (n, rest.trim_end().trim_end_matches(')')),
        None => (written.as_str(), ""),
    };
    Column {
        name: name.trim().to_ascii_lowercase(),
        unit: unit.trim().to_string(),
        written: written.clone(),
    }
}
