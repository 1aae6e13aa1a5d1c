//! NPY arrays (numpy's `.npy` format), written atomically and read back.

use std::path::Path;

use npyz::WriterBuilder;

use super::{atomic, OutputError};

/// Writes a C-ordered `f64` array of the given shape.
pub fn write(path: &Path, shape: &[u64], data: &[f64]) -> Result<(), OutputError> {
    debug_assert_eq!(shape.iter().product::<u64>() as usize, data.len());
    atomic::write(path, |w| {
        let mut writer = npyz::WriteOptions::<f64>::new()
            .default_dtype()
            .shape(shape)
            .writer(w)
            .begin_nd()?;
        writer.extend(data.iter().copied())?;
        writer.finish()
    })
}

/// Reads an `f64` array: its shape and C-ordered data.
pub fn read(path: &Path) -> Result<(Vec<u64>, Vec<f64>), OutputError> {
    let bad = |message: String| OutputError::BadArray {
        path: path.to_path_buf(),
        message,
    };
    let bytes = std::fs::read(path).map_err(|source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let file =
        npyz::NpyFile::new(&bytes[..]).map_err(|e| bad(format!("not a valid .npy file: {e}")))?;
    let shape = file.shape().to_vec();
    if file.order() == npyz::Order::Fortran && shape.len() > 1 {
        return Err(bad(
            "Fortran-ordered arrays are not supported; save with numpy's default C order".into(),
        ));
    }
    let data: Vec<f64> = file
        .into_vec()
        .map_err(|e| bad(format!("expected an array of float64: {e}")))?;
    Ok((shape, data))
}

/// The rows of an `f64` array of shape (rows, tail...) on disk, read one at a time where they
/// are asked for, so that a few rows of an array larger than memory can be read (the samples
/// a picture of a long simulation draws).
pub struct RowReader {
    path: std::path::PathBuf,
    shape: Vec<u64>,
    row_length: u64,
    data: npyz::NpyReader<f64, std::io::BufReader<std::fs::File>>,
}

impl RowReader {
    /// Opens the array at `path` and reads its header.
    pub fn open(path: &Path) -> Result<Self, OutputError> {
        let bad = |message: String| OutputError::BadArray {
            path: path.to_path_buf(),
            message,
        };
        let file = std::fs::File::open(path).map_err(|source| OutputError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let file = npyz::NpyFile::new(std::io::BufReader::new(file))
            .map_err(|e| bad(format!("not a valid .npy file: {e}")))?;
        let shape = file.shape().to_vec();
        if shape.is_empty() {
            return Err(bad("a scalar, not an array of rows".into()));
        }
        if file.order() == npyz::Order::Fortran && shape.len() > 1 {
            return Err(bad(
                "Fortran-ordered arrays are not supported; save with numpy's default C order"
                    .into(),
            ));
        }
        let data = file
            .data::<f64>()
            .map_err(|e| bad(format!("expected an array of float64: {e}")))?;
        Ok(Self {
            path: path.to_path_buf(),
            row_length: shape[1..].iter().product(),
            shape,
            data,
        })
    }

    /// The array's shape, rows first.
    pub fn shape(&self) -> &[u64] {
        &self.shape
    }

    /// The number of rows.
    pub fn rows(&self) -> u64 {
        self.shape[0]
    }

    /// The values of one row, `row_length = product of the tail shape` of them.
    pub fn row_length(&self) -> usize {
        self.row_length as usize
    }

    /// Row `k` (from 0), in C order.
    pub fn read(&mut self, k: u64) -> Result<Vec<f64>, OutputError> {
        let bad = |message: String| OutputError::BadArray {
            path: self.path.clone(),
            message,
        };
        if k >= self.rows() {
            return Err(bad(format!(
                "no row {k}: the array has {} rows",
                self.rows()
            )));
        }
        let io = |source| OutputError::Io {
            path: self.path.clone(),
            source,
        };
        self.data.seek_to(k * self.row_length).map_err(io)?;
        let row: Vec<f64> = (&mut self.data)
            .take(self.row_length as usize)
            .collect::<std::io::Result<_>>()
            .map_err(|e| {
                bad(format!(
                    "row {k} cannot be read ({e}): is the file cut short?"
                ))
            })?;
        if row.len() != self.row_length as usize {
            return Err(bad(format!("row {k} is cut short")));
        }
        Ok(row)
    }
}

/// An `f64` array of shape (rows, tail...) written row by row, for outputs too large to hold
/// in memory (the samples of a long 2D simulation).
///
/// Rows go to a hidden temporary sibling file; [`finish`](Self::finish) writes the header
/// with the number of rows appended and renames the file into place, so the array on disk is
/// complete or absent. The header is written at its final length from the start, padded for
/// a row count of up to 20 digits, so finishing rewrites it in place.
pub struct NpyStream {
    path: std::path::PathBuf,
    temporary: std::path::PathBuf,
    writer: std::io::BufWriter<std::fs::File>,
    tail: Vec<u64>,
    row_length: usize,
    rows: u64,
    header_length: usize,
}

/// The NPY 1.0 header of a little-endian f64 C-ordered array, padded to `length` bytes when
/// given (else to the next multiple of 64).
fn npy_header(shape: &[u64], length: Option<usize>) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape_text = match dims.len() {
        1 => format!("({},)", dims[0]),
        _ => format!("({})", dims.join(", ")),
    };
    let mut dict = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': {shape_text}, }}");
    let total = |dict: &str| 10 + dict.len() + 1;
    let target = length.unwrap_or_else(|| total(&dict).div_ceil(64) * 64);
    while total(&dict) < target {
        dict.push(' ');
    }
    dict.push('\n');
    let mut header = b"\x93NUMPY\x01\x00".to_vec();
    header.extend_from_slice(&((dict.len()) as u16).to_le_bytes());
    header.extend_from_slice(dict.as_bytes());
    header
}

impl NpyStream {
    /// A stream of rows of shape `tail` into `path`.
    pub fn create(path: &Path, tail: &[u64]) -> Result<Self, OutputError> {
        use std::io::Write;
        let temporary = atomic::temporary_path(path);
        let io = |source| OutputError::Io {
            path: path.to_path_buf(),
            source,
        };
        let mut longest = vec![u64::MAX];
        longest.extend_from_slice(tail);
        let header = npy_header(&longest, None);
        let mut writer = std::io::BufWriter::new(std::fs::File::create(&temporary).map_err(io)?);
        writer.write_all(&header).map_err(io)?;
        Ok(Self {
            path: path.to_path_buf(),
            temporary,
            writer,
            tail: tail.to_vec(),
            row_length: tail.iter().product::<u64>() as usize,
            rows: 0,
            header_length: header.len(),
        })
    }

    /// Appends one row (`row.len()` must be the product of the tail shape).
    pub fn append(&mut self, row: &[f64]) -> Result<(), OutputError> {
        use std::io::Write;
        debug_assert_eq!(row.len(), self.row_length);
        let mut bytes = Vec::with_capacity(8 * row.len());
        for v in row {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        self.writer
            .write_all(&bytes)
            .map_err(|source| OutputError::Io {
                path: self.path.clone(),
                source,
            })?;
        self.rows += 1;
        Ok(())
    }

    /// Rows appended so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Writes the header with the final row count and moves the file into place.
    pub fn finish(mut self) -> Result<(), OutputError> {
        use std::io::{Seek, SeekFrom, Write};
        let path = self.path.clone();
        let io = |source| OutputError::Io {
            path: path.clone(),
            source,
        };
        let mut shape = vec![self.rows];
        shape.extend_from_slice(&self.tail);
        let header = npy_header(&shape, Some(self.header_length));
        let result = (|| {
            self.writer.flush()?;
            let file = self.writer.get_mut();
            file.seek(SeekFrom::Start(0))?;
            file.write_all(&header)?;
            file.sync_all()?;
            std::fs::rename(&self.temporary, &self.path)
        })();
        if result.is_err() {
            let _ = std::fs::remove_file(&self.temporary);
        }
        result.map_err(io)
    }
}

#[cfg(test)]
mod stream_tests {
    use super::*;

    #[test]
    fn a_streamed_array_reads_back_with_its_final_row_count() {
        let dir =
            std::env::temp_dir().join(format!("clusterfold-npy-stream-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("rows.npy");
        let mut stream = NpyStream::create(&path, &[3, 2]).unwrap();
        assert!(!path.exists(), "the array appears only when finished");
        for r in 0..5 {
            let row: Vec<f64> = (0..6).map(|k| (10 * r + k) as f64 + 0.5).collect();
            stream.append(&row).unwrap();
        }
        stream.finish().unwrap();
        let (shape, data) = read(&path).unwrap();
        assert_eq!(shape, vec![5, 3, 2]);
        assert_eq!(data.len(), 30);
        assert_eq!((data[0], data[29]), (0.5, 45.5));
        // The same bytes as the array written at once.
        let whole = dir.join("whole.npy");
        write(&whole, &[5, 3, 2], &data).unwrap();
        assert_eq!(read(&whole).unwrap(), (shape, data));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn rows_are_read_where_they_are_asked_for_and_a_short_file_is_named() {
        let dir = crate::testing::scratch_directory("npy-rows");
        let path = dir.join("rows.npy");
        let data: Vec<f64> = (0..24).map(|k| k as f64 * 0.25 - 1.0).collect();
        write(&path, &[4, 3, 2], &data).unwrap();
        let mut rows = RowReader::open(&path).unwrap();
        assert_eq!(
            (rows.shape(), rows.rows(), rows.row_length()),
            (&[4, 3, 2][..], 4, 6)
        );
        // Out of order, and the same row twice.
        for k in [2, 0, 3, 3, 1] {
            assert_eq!(
                rows.read(k).unwrap(),
                &data[6 * k as usize..6 * (k as usize + 1)]
            );
        }
        let refused = rows.read(4).unwrap_err().to_string();
        assert!(
            refused.contains("no row 4") && refused.contains("4 rows"),
            "{refused}"
        );

        // The last row cut in half: the rows before it still read.
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 24]).unwrap();
        let mut rows = RowReader::open(&path).unwrap();
        assert_eq!(rows.read(2).unwrap(), &data[12..18]);
        let refused = rows.read(3).unwrap_err().to_string();
        assert!(
            refused.contains("row 3") && refused.contains("rows.npy"),
            "{refused}"
        );
        std::fs::write(&path, b"not an array").unwrap();
        assert!(RowReader::open(&path).is_err());
    }
}
