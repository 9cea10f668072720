//! A strict reader for CSV files of numbers: one vector per row.
//!
//! Fields are separated by commas and may carry surrounding spaces. Blank lines and lines
//! starting with `#` are skipped. Every field must be a finite number and every row as
//! long as the first; anything else is an error naming the file, the line and the column
//! (both 1-based; the column counts fields).

use std::path::{Path, PathBuf};

/// Rows of numbers, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// Numbers per row.
    pub dim: usize,
    /// `rows × dim` numbers.
    pub data: Vec<f32>,
    /// The header's column names, if the file had a header line.
    pub columns: Option<Vec<String>>,
}

impl Dataset {
    pub fn rows(&self) -> usize {
        self.data.len() / self.dim
    }
    pub fn row(&self, i: usize) -> &[f32] {
        &self.data[i * self.dim..(i + 1) * self.dim]
    }
}

/// Why a CSV file cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum CsvError {
    #[error("cannot read {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{path}: no rows of numbers (the file is empty, or holds only a header, comments and blank lines)")]
    Empty { path: PathBuf },
    #[error("{path}:{line}: column {column}: `{text}` is not a number")]
    NotANumber { path: PathBuf, line: usize, column: usize, text: String },
    #[error("{path}:{line}: column {column}: `{text}` is not finite; remove or replace it")]
    NotFinite { path: PathBuf, line: usize, column: usize, text: String },
    #[error("{path}:{line}: {found} columns, but line {first_line} has {expected}; every row must be as long")]
    Ragged { path: PathBuf, line: usize, found: usize, expected: usize, first_line: usize },
}

/// Reads a CSV file of numbers; with `header`, the first non-blank line names the columns.
pub fn read_csv(path: &Path, header: bool) -> Result<Dataset, CsvError> {
    let text = std::fs::read_to_string(path).map_err(|source| CsvError::Read { path: path.to_owned(), source })?;
    parse_csv(&text, path, header)
}

/// Parses CSV text; `path` only names the source in errors.
pub fn parse_csv(text: &str, path: &Path, header: bool) -> Result<Dataset, CsvError> {
    let mut data = Vec::new();
    let mut dim = 0usize;
    let mut first_line = 0usize;
    let mut columns = None;
    let mut header_pending = header;
    for (n, raw) in text.lines().enumerate() {
        let line = n + 1;
        let t = raw.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        if header_pending {
            header_pending = false;
            columns = Some(t.split(',').map(|s| s.trim().to_owned()).collect());
            continue;
        }
        let mut count = 0usize;
        for (c, field) in t.split(',').enumerate() {
            let f = field.trim();
            let column = c + 1;
            let v: f32 = f.parse().map_err(|_| CsvError::NotANumber {
                path: path.to_owned(),
                line,
                column,
                text: f.to_owned(),
            })?;
            if !v.is_finite() {
                return Err(CsvError::NotFinite { path: path.to_owned(), line, column, text: f.to_owned() });
            }
            data.push(v);
            count += 1;
        }
        if dim == 0 {
            dim = count;
            first_line = line;
        } else if count != dim {
            return Err(CsvError::Ragged { path: path.to_owned(), line, found: count, expected: dim, first_line });
        }
    }
    if dim == 0 {
        return Err(CsvError::Empty { path: path.to_owned() });
    }
    Ok(Dataset { dim, data, columns })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(t: &str, header: bool) -> Result<Dataset, CsvError> {
        parse_csv(t, Path::new("d.csv"), header)
    }

    #[test]
    fn reads_rows_with_spaces_comments_and_a_header() {
        let d = parse("x, y\n# a comment\n1, 2.5\n\n-3e-1,4\n", true).unwrap();
        assert_eq!(d.dim, 2);
        assert_eq!(d.rows(), 2);
        assert_eq!(d.row(1), &[-0.3, 4.0]);
        assert_eq!(d.columns.as_deref(), Some(&["x".to_owned(), "y".to_owned()][..]));
        let d = parse("7\n8\n", false).unwrap();
        assert_eq!(d.data, vec![7.0, 8.0]);
    }

    #[test]
    fn a_non_number_names_line_and_column() {
        let e = parse("1,2\n3,4\n5,abc\n", false).unwrap_err();
        assert!(matches!(&e, CsvError::NotANumber { line: 3, column: 2, text, .. } if text == "abc"), "{e}");
        assert!(e.to_string().starts_with("d.csv:3: column 2"), "{e}");
        // Without --header, a header line is a non-number on line 1.
        let e = parse("x,y\n1,2\n", false).unwrap_err();
        assert!(matches!(e, CsvError::NotANumber { line: 1, column: 1, .. }), "{e}");
        let e = parse("1,,2\n", false).unwrap_err();
        assert!(matches!(e, CsvError::NotANumber { line: 1, column: 2, .. }), "{e}");
    }

    #[test]
    fn ragged_rows_name_both_lines() {
        let e = parse("# c\n1,2\n3,4,5\n", false).unwrap_err();
        assert!(matches!(e, CsvError::Ragged { line: 3, found: 3, expected: 2, first_line: 2, .. }), "{e}");
    }

    #[test]
    fn non_finite_and_empty_are_errors() {
        assert!(matches!(parse("1\nNaN\n", false), Err(CsvError::NotFinite { line: 2, column: 1, .. })));
        assert!(matches!(parse("1\n1e39\n", false), Err(CsvError::NotFinite { line: 2, .. })));
        assert!(matches!(parse("", false), Err(CsvError::Empty { .. })));
        assert!(matches!(parse("a,b\n\n", true), Err(CsvError::Empty { .. })));
    }

    #[test]
    fn missing_file_names_it() {
        let e = read_csv(Path::new("/nonexistent/x.csv"), false).unwrap_err();
        assert!(e.to_string().contains("/nonexistent/x.csv"), "{e}");
    }
}
