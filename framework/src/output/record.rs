//! `record.json`: what was run, with which versions, seed and outcome.

use std::path::Path;

use serde::Serialize;

use super::{atomic, OutputError};

/// Writes any serializable record as pretty JSON, atomically.
pub fn write<T: Serialize>(path: &Path, record: &T) -> Result<(), OutputError> {
    let bytes = serde_json::to_vec_pretty(record).map_err(|e| OutputError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e),
    })?;
    atomic::write_bytes(path, &bytes)
}
