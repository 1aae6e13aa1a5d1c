//! Result files: NPY arrays for numpy, CSV tables, JSON records and PNG plots.
//!
//! Every writer goes through [`atomic`]: the data is written to a temporary file in the same
//! directory and renamed into place, so a file either exists complete or not at all, even if
//! the run is interrupted or fails half way; and every analysis' set of files goes through
//! [`set`]: staged beside the previous set and put in its place whole.

pub mod atomic;
pub mod csv;
pub mod npy;
pub mod plot;
pub mod record;
pub mod set;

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
    /// Another run, still running, writes into the output directory.
    #[error(
        "{}: another clusterfold run (pid {pid}) is writing into this directory; wait for it, \
         choose another with --out, or remove {} if that process is not a clusterfold run",
        directory.display(),
        directory.join(set::LOCK_FILE).display()
    )]
    Locked {
        /// The output directory.
        directory: PathBuf,
        /// The process holding its lock.
        pid: u32,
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
