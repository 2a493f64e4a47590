//! Column tables in CSV: a header row naming each column (with its unit, e.g. `x_d_m`),
//! then numbers. Errors name the line and the column.

use crate::IoError;

/// A table of named f64 columns of equal length.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Columns {
    /// Column names from the header.
    pub names: Vec<String>,
    /// Values by column.
    pub columns: Vec<Vec<f64>>,
}

impl Columns {
    /// The column called `name`, or an error listing the columns there are.
    pub fn get(&self, name: &str, file: &str) -> Result<&[f64], IoError> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|k| self.columns[k].as_slice())
            .ok_or_else(|| IoError::Csv {
                path: file.into(),
                message: format!(
                    "missing column `{name}`; the header has: {}",
                    self.names.join(", ")
                ),
            })
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }
}

/// Parse CSV text with a header row. Every field must be a finite number; blank lines
/// are skipped.
pub fn parse(text: &str, file: &str) -> Result<Columns, IoError> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(text.as_bytes());
    let headers = rdr
        .headers()
        .map_err(|e| IoError::Csv {
            path: file.into(),
            message: format!("cannot read the header: {e}"),
        })?
        .clone();
    let names: Vec<String> = headers.iter().map(str::to_string).collect();
    if names.is_empty() || names.iter().all(String::is_empty) {
        return Err(IoError::Csv {
            path: file.into(),
            message: "empty file: no header row".into(),
        });
    }
    if let Some(k) = names.iter().position(String::is_empty) {
        return Err(IoError::Csv {
            path: file.into(),
            message: format!("header column {} has no name", k + 1),
        });
    }
    let mut columns = vec![Vec::new(); names.len()];
    for (row, rec) in rdr.records().enumerate() {
        let line = row + 2;
        let rec = rec.map_err(|e| IoError::Csv {
            path: file.into(),
            message: format!("line {line}: {e}"),
        })?;
        if rec.iter().all(str::is_empty) {
            continue;
        }
        if rec.len() != names.len() {
            return Err(IoError::Csv {
                path: file.into(),
                message: format!(
                    "line {line}: {} fields, the header has {}",
                    rec.len(),
                    names.len()
                ),
            });
        }
        for (k, field) in rec.iter().enumerate() {
            let v: f64 = field.parse().map_err(|_| IoError::Csv {
                path: file.into(),
                message: format!(
                    "line {line}, column `{}`: `{field}` is not a number",
                    names[k]
                ),
            })?;
            if !v.is_finite() {
                return Err(IoError::Csv {
                    path: file.into(),
                    message: format!("line {line}, column `{}`: {v} is not finite", names[k]),
                });
            }
            columns[k].push(v);
        }
    }
    Ok(Columns { names, columns })
}

/// Read a CSV file.
pub fn read(path: &std::path::Path) -> Result<Columns, IoError> {
    let bytes = std::fs::read(path).map_err(|e| IoError::File {
        path: path.display().to_string(),
        cause: e,
    })?;
    let text = String::from_utf8(bytes).map_err(|_| IoError::Csv {
        path: path.display().to_string(),
        message: "not UTF-8 text".into(),
    })?;
    parse(&text, &path.display().to_string())
}

/// Format columns as CSV text (full precision).
pub fn format(names: &[&str], columns: &[&[f64]]) -> String {
    let mut s = names.join(",");
    s.push('\n');
    let n = columns.iter().map(|c| c.len()).min().unwrap_or(0);
    for r in 0..n {
        let row: Vec<String> = columns.iter().map(|c| format!("{:e}", c[r])).collect();
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}
