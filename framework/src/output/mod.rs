//! Result files: NPY arrays for numpy, CSV tables, JSON records and PNG plots.
//!
//! Every writer goes through [`atomic`]: the data is written to a temporary file in the same
//! directory and renamed into place, so a file either exists complete or not at all, even if
//! the run is interrupted or fails half way.

pub mod atomic;
pub mod csv;
pub mod npy;
pub mod plot;
pub mod record;

use std::path::PathBuf;

/// A result file could not be written (or an input array could not be read).
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// An I/O failure on a named file.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A plot could not be drawn.
    #[error("plot {}: {message}", path.display())]
    Plot {
        /// The image file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// An input array file with unusable contents.
    #[error("{}: {message}", path.display())]
    BadArray {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
}
