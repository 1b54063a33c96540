//! The one reader of numeric CSV tables (signal tables, measured trajectories): fields trimmed,
//! `#` comments, a first row that is not all numbers is the header, every other field a finite
//! number; errors name the source and the line.

use std::path::Path;

use crate::error::{Error, Result};

/// A numeric CSV table.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct NumericCsv {
    /// The header row, if the first row was not all numbers.
    pub header: Option<Vec<String>>,
    /// The data rows.
    pub rows: Vec<Row>,
}

/// One data row with its line in the file.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Row {
    /// The line number (1-based).
    pub line: u64,
    /// The values.
    pub values: Vec<f64>,
}

/// An [`Error::Signal`] about `source`.
pub(crate) fn csv_error(source: &str, message: String) -> Error {
    Error::Signal {
        source_name: source.to_string(),
        message,
    }
}

impl NumericCsv {
    /// Reads and parses the file at `path`.
    pub fn from_path(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parses `text`; `source` names it in errors.
    pub fn parse(text: &str, source: &str) -> Result<Self> {
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_reader(text.as_bytes());
        let mut table = NumericCsv {
            header: None,
            rows: Vec::new(),
        };
        for (i, record) in reader.records().enumerate() {
            let record = record.map_err(|e| csv_error(source, e.to_string()))?;
            let line = record.position().map_or(i as u64 + 1, |p| p.line());
            let parsed: Option<Vec<f64>> = record.iter().map(|f| f.parse::<f64>().ok()).collect();
            match parsed {
                Some(values) => {
                    if let Some(j) = values.iter().position(|v| !v.is_finite()) {
                        return Err(csv_error(
                            source,
                            format!(
                                "line {line}: column {} is {}: expected a finite number",
                                j + 1,
                                values[j]
                            ),
                        ));
                    }
                    table.rows.push(Row { line, values });
                }
                None if i == 0 => table.header = Some(record.iter().map(str::to_string).collect()),
                None => {
                    let bad = record.iter().find(|f| f.parse::<f64>().is_err()).unwrap_or_default();
                    return Err(csv_error(source, format!("line {line}: `{bad}` is not a number")));
                }
            }
        }
        Ok(table)
    }

    /// The index of the header column `name`, or an error listing the columns.
    pub fn column(&self, name: &str, source: &str) -> Result<usize> {
        let header = self.header.as_ref().ok_or_else(|| {
            csv_error(
                source,
                format!("no header row: expected column names (looking for `{name}`)"),
            )
        })?;
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| csv_error(source, format!("no column `{name}` (columns: {})", header.join(", "))))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_comments_and_numbers_are_read_with_their_lines() {
        let t = NumericCsv::parse("# a comment\nt, x\n0, 1.5\n0.1,2\n", "mem").unwrap();
        assert_eq!(t.header, Some(vec!["t".to_string(), "x".to_string()]));
        assert_eq!(t.rows.len(), 2);
        assert_eq!(t.rows[1].values, vec![0.1, 2.0]);
        assert_eq!(t.rows[1].line, 4);
        assert_eq!(t.column("x", "mem").unwrap(), 1);
    }

    #[test]
    fn bad_fields_are_errors_that_name_the_line() {
        let e = NumericCsv::parse("t,x\n0,1\n0.1,abc\n", "f.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("f.csv") && e.contains("line 3") && e.contains("abc"), "{e}");
        let e = NumericCsv::parse("0,1\n0.1,nan\n", "f.csv").unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("finite"), "{e}");
        let e = NumericCsv::parse("0,1\n", "f.csv")
            .unwrap()
            .column("t", "f.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("no header"), "{e}");
        let e = NumericCsv::parse("t,x\n0,1\n", "f.csv")
            .unwrap()
            .column("y", "f.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("no column `y`") && e.contains("t, x"), "{e}");
    }
}
