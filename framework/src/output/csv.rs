//! CSV tables with a header row; numbers in shortest round-trip form.

use std::io::Write;
use std::path::Path;

use super::{atomic, OutputError};

/// One cell of a table.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A number, written so that parsing it gives back the same f64.
    Number(f64),
    /// An integer.
    Integer(i64),
    /// Text (quoted when it contains a comma or quote).
    Text(String),
    /// An empty cell.
    Empty,
}

impl std::fmt::Display for Cell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Cell::Number(x) if x.is_finite() => f.write_str(ryu::Buffer::new().format_finite(*x)),
            Cell::Number(x) => write!(f, "{x:?}"),
            Cell::Integer(i) => write!(f, "{i}"),
            Cell::Text(s) if s.contains([',', '"', '\n']) => {
                write!(f, "\"{}\"", s.replace('"', "\"\""))
            }
            Cell::Text(s) => f.write_str(s),
            Cell::Empty => Ok(()),
        }
    }
}

/// Writes `header` and `rows` to `path` atomically.
pub fn write<I, R>(path: &Path, header: &[String], rows: I) -> Result<(), OutputError>
where
    I: IntoIterator<Item = R>,
    R: AsRef<[Cell]>,
{
    atomic::write(path, |w| {
        writeln!(w, "{}", header.join(","))?;
        for row in rows {
            let mut first = true;
            for cell in row.as_ref() {
                if !first {
                    w.write_all(b",")?;
                }
                first = false;
                write!(w, "{cell}")?;
            }
            w.write_all(b"\n")?;
        }
        Ok(())
    })
}

/// Reads a table of numbers: every row of `path` that parses as comma-separated floats
/// (a header row, if any, is skipped). Returns the rows.
pub fn read_numbers(path: &Path) -> Result<Vec<Vec<f64>>, OutputError> {
    let text = std::fs::read_to_string(path).map_err(|source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let parsed: Result<Vec<f64>, _> =
            line.split(',').map(|c| c.trim().parse::<f64>()).collect();
        match parsed {
            Ok(row) => rows.push(row),
            Err(_) if i == 0 => continue,
            Err(e) => {
                return Err(OutputError::BadArray {
                    path: path.to_path_buf(),
                    message: format!("line {}: {e}", i + 1),
                })
            }
        }
    }
    Ok(rows)
}
