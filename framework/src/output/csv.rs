//! CSV tables with a header row; numbers in shortest round-trip form.

use std::io::Write;
use std::path::Path;

use rayon::prelude::*;

use super::{atomic, OutputError};

/// Reads back a table this module wrote: the header's cells and the non-empty lines under
/// it, each still whole, for [`split_cells`]. (Text with a line break in it would be cut:
/// no table read back holds one.)
pub fn read_lines(path: &Path) -> std::io::Result<(Vec<String>, Vec<String>)> {
    let text = std::fs::read_to_string(path)?;
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines.next().map(split_cells).unwrap_or_default();
    Ok((header, lines.map(str::to_string).collect()))
}

/// A line's cells, split at commas and trimmed; a cell in double quotes (as [`Cell::write_to`]
/// writes text holding a comma or a quote) is taken whole, with `""` read as `"`.
pub fn split_cells(line: &str) -> Vec<String> {
    if !line.contains('"') {
        return line.split(',').map(|c| c.trim().to_string()).collect();
    }
    let mut cells = Vec::new();
    let mut cell = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cell.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => cells.push(std::mem::take(&mut cell).trim().to_string()),
            (c, _) => cell.push(c),
        }
    }
    cells.push(cell.trim().to_string());
    cells
}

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

impl Cell {
    /// Appends the cell's text to `out`.
    pub fn write_to(&self, out: &mut Vec<u8>) {
        match self {
            Cell::Number(x) => write_number(out, *x),
            Cell::Integer(i) => write_integer(out, *i),
            Cell::Text(s) if s.contains([',', '"', '\n']) => {
                out.push(b'"');
                out.extend_from_slice(s.replace('"', "\"\"").as_bytes());
                out.push(b'"');
            }
            Cell::Text(s) => out.extend_from_slice(s.as_bytes()),
            Cell::Empty => {}
        }
    }
}

/// The text of a number cell: shortest round-trip form, `NaN` and `inf` as Rust writes them.
fn write_number(out: &mut Vec<u8>, x: f64) {
    if x.is_finite() {
        out.extend_from_slice(zmij::Buffer::new().format_finite(x).as_bytes())
    } else {
        out.extend_from_slice(format!("{x:?}").as_bytes())
    }
}

/// The text of an integer cell.
fn write_integer(out: &mut Vec<u8>, i: i64) {
    match i {
        // Flags and counts, most of a scan's integers, are one digit.
        0..=9 => out.push(b'0' + i as u8),
        _ => out.extend_from_slice(itoa::Buffer::new().format(i).as_bytes()),
    }
}

/// Appends one row to a buffer cell by cell, commas between, without building [`Cell`]s
/// first: for tables written a row at a time in a hot loop (a scan writes one per grid point).
/// [`finish`](Self::finish) ends the row.
pub struct RowWriter<'a> {
    out: &'a mut Vec<u8>,
    cells: usize,
}

impl<'a> RowWriter<'a> {
    /// Starts a row at the end of `out`.
    pub fn new(out: &'a mut Vec<u8>) -> Self {
        Self { out, cells: 0 }
    }

    fn next_cell(&mut self) -> &mut Vec<u8> {
        if self.cells > 0 {
            self.out.push(b',');
        }
        self.cells += 1;
        self.out
    }

    /// A number cell, as [`Cell::Number`].
    pub fn number(&mut self, x: f64) -> &mut Self {
        write_number(self.next_cell(), x);
        self
    }

    /// An integer cell, as [`Cell::Integer`].
    pub fn integer(&mut self, i: i64) -> &mut Self {
        write_integer(self.next_cell(), i);
        self
    }

    /// An empty cell.
    pub fn empty(&mut self) -> &mut Self {
        self.next_cell();
        self
    }

    /// A cell whose text is already formatted (a value repeated down a column, say).
    pub fn formatted(&mut self, text: &[u8]) -> &mut Self {
        self.next_cell().extend_from_slice(text);
        self
    }

    /// Any cell.
    pub fn cell(&mut self, cell: &Cell) -> &mut Self {
        cell.write_to(self.next_cell());
        self
    }

    /// Ends the row with a newline.
    pub fn finish(self) {
        self.out.push(b'\n');
    }
}

impl std::fmt::Display for Cell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut bytes = Vec::new();
        self.write_to(&mut bytes);
        f.write_str(std::str::from_utf8(&bytes).expect("cells are written as UTF-8"))
    }
}

/// Rows formatted per block, in parallel: a scan's table has 10^5 rows and more.
const BLOCK: usize = 4096;

/// Appends one row (cells separated by commas, then a newline) to `out`.
pub fn write_row(out: &mut Vec<u8>, cells: &[Cell]) {
    let mut row = RowWriter::new(out);
    for cell in cells {
        row.cell(cell);
    }
    row.finish();
}

/// Writes a state one row per unit (`unit`, then the layout's component names), atomically:
/// the form `initial = { kind = "file" }` reads back.
pub fn write_state(
    path: &Path,
    layout: &crate::model::StateLayout,
    x: &[f64],
) -> Result<(), OutputError> {
    let d = layout.unit_dimension;
    let mut header = vec!["unit".to_string()];
    header.extend(layout.component_names.iter().cloned());
    let rows: Vec<Vec<Cell>> = x
        .chunks(d.max(1))
        .enumerate()
        .map(|(k, unit)| {
            // Units count from 1, as clusters do in every output.
            let mut row = vec![Cell::Integer(k as i64 + 1)];
            row.extend(unit.iter().map(|&v| Cell::Number(v)));
            row
        })
        .collect();
    write(path, &header, &rows)
}

/// Writes `header` and `rows` to `path` atomically.
pub fn write<R>(path: &Path, header: &[String], rows: &[R]) -> Result<(), OutputError>
where
    R: AsRef<[Cell]> + Sync,
{
    let blocks: Vec<Vec<u8>> = rows
        .par_chunks(BLOCK)
        .map(|block| {
            let mut out = Vec::with_capacity(block.len() * 64);
            for row in block {
                write_row(&mut out, row.as_ref());
            }
            out
        })
        .collect();
    write_blocks(path, header, &blocks)
}

/// Writes `header` and rows already formatted (with [`write_row`]) as consecutive blocks of
/// bytes to `path` atomically: for callers that format their rows in parallel themselves.
pub fn write_blocks(path: &Path, header: &[String], blocks: &[Vec<u8>]) -> Result<(), OutputError> {
    atomic::write(path, |w| {
        writeln!(w, "{}", header.join(","))?;
        for block in blocks {
            w.write_all(block)?;
        }
        Ok(())
    })
}

/// Writes `header`, then whatever `rows` writes (rows already formatted with [`write_row`]),
/// to `path` atomically: for tables produced piece by piece, too large to hold at once.
pub fn write_streamed<F>(path: &Path, header: &[String], rows: F) -> Result<(), OutputError>
where
    F: FnOnce(&mut StreamedTable<'_>) -> std::io::Result<()>,
{
    atomic::write(path, |w| {
        writeln!(w, "{}", header.join(","))?;
        rows(&mut StreamedTable {
            writer: w,
            written: 0,
            handed_over: 0,
        })
    })
}

/// Written bytes are handed to the disk in pieces of at least this size.
const HAND_OVER: u64 = 1 << 20;

/// The file a streamed table is written to. Every megabyte or so it asks the kernel to start
/// writing what it has to disk, without waiting (Linux `sync_file_range`), so the sync that
/// completes the atomic write at the end finds most of a large table already written.
pub struct StreamedTable<'w> {
    writer: &'w mut std::io::BufWriter<std::fs::File>,
    written: u64,
    handed_over: u64,
}

impl StreamedTable<'_> {
    /// Appends formatted rows.
    pub fn write_all(&mut self, rows: &[u8]) -> std::io::Result<()> {
        self.writer.write_all(rows)?;
        self.written += rows.len() as u64;
        if self.written - self.handed_over >= HAND_OVER {
            self.writer.flush()?;
            start_writeback(self.writer.get_ref(), self.handed_over, self.written);
            self.handed_over = self.written;
        }
        Ok(())
    }
}

/// Starts writing bytes `from..to` of the table (after its header) to disk. Only a hint: the
/// final sync still guarantees the file, so failures are ignored.
#[cfg(target_os = "linux")]
fn start_writeback(file: &std::fs::File, from: u64, to: u64) {
    use std::os::fd::AsRawFd;
    // SAFETY: a plain system call on an open descriptor; it reads no memory of ours.
    unsafe {
        libc::sync_file_range(
            file.as_raw_fd(),
            from as libc::off64_t,
            (to - from) as libc::off64_t,
            libc::SYNC_FILE_RANGE_WRITE,
        );
    }
}

#[cfg(not(target_os = "linux"))]
fn start_writeback(_file: &std::fs::File, _from: u64, _to: u64) {}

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

#[cfg(test)]
mod tests {
    use super::{split_cells, write_row, Cell, RowWriter};

    #[test]
    fn cells_split_back_as_written_quoted_text_whole() {
        let cells = [
            Cell::Text("beta = -1.5, up".into()),
            Cell::Number(-0.25),
            Cell::Empty,
            Cell::Text("say \"T1\"".into()),
            Cell::Text("N = 16".into()),
        ];
        let mut line = Vec::new();
        write_row(&mut line, &cells);
        let line = String::from_utf8(line).unwrap();
        assert_eq!(
            split_cells(line.trim_end()),
            ["beta = -1.5, up", "-0.25", "", "say \"T1\"", "N = 16"]
        );
        assert_eq!(split_cells("1, 2,,x"), ["1", "2", "", "x"]);
    }

    #[test]
    fn a_row_written_cell_by_cell_equals_the_row_of_cells() {
        let cells = [
            Cell::Number(-2.583838383838384),
            Cell::Integer(7),
            Cell::Integer(-12),
            Cell::Integer(12345),
            Cell::Empty,
            Cell::Number(1e16),
            Cell::Number(f64::NAN),
            Cell::Number(f64::NEG_INFINITY),
            Cell::Text("a, \"b\"".into()),
        ];
        let mut expected = Vec::new();
        write_row(&mut expected, &cells);
        assert_eq!(
            String::from_utf8(expected.clone()).unwrap(),
            "-2.583838383838384,7,-12,12345,,1e+16,NaN,-inf,\"a, \"\"b\"\"\"\n"
        );
        let mut written = Vec::new();
        let mut row = RowWriter::new(&mut written);
        row.number(-2.583838383838384)
            .integer(7)
            .integer(-12)
            .integer(12345)
            .empty()
            .formatted(b"1e+16")
            .number(f64::NAN)
            .number(f64::NEG_INFINITY)
            .cell(&Cell::Text("a, \"b\"".into()));
        row.finish();
        assert_eq!(written, expected);
    }

    #[test]
    fn numbers_read_back_as_the_same_f64() {
        // Every magnitude, both signs, subnormals: the text parses to the very same bits.
        let mut bits: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..100_000 {
            bits ^= bits << 13;
            bits ^= bits >> 7;
            bits ^= bits << 17;
            let x = f64::from_bits(bits);
            if !x.is_finite() {
                continue;
            }
            let mut text = Vec::new();
            RowWriter::new(&mut text).number(x);
            let parsed: f64 = std::str::from_utf8(&text).unwrap().parse().unwrap();
            assert_eq!(parsed.to_bits(), x.to_bits(), "{x:e}");
        }
    }
}
