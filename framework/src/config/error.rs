//! Errors of reading and validating a config file.

use std::path::PathBuf;

use super::Location;

/// A config file that cannot be used, with the place in it that is wrong.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read config file {}: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// Not valid TOML, or a value of the wrong type or an unknown key.
    #[error("{location}: {message}")]
    Syntax {
        /// Where the parser stopped.
        location: Location,
        /// The parser's message.
        message: String,
    },
    /// Well-formed TOML whose values cannot be used.
    #[error("{location}: `{key}` = {value}: {message}")]
    Invalid {
        /// Where the offending value stands.
        location: Location,
        /// Its key path, e.g. `analysis[0].dt`.
        key: String,
        /// The value as written (or `(missing)`).
        value: String,
        /// What is wrong and what would be right.
        message: String,
    },
    /// A command-line override (`--set PATH=VALUE`) that cannot be applied.
    #[error("--set {argument}: {message}")]
    Override {
        /// The argument as given.
        argument: String,
        /// What is wrong with it.
        message: String,
    },
}

impl ConfigError {
    /// The location in the file, when there is one.
    pub fn location(&self) -> Option<&Location> {
        match self {
            Self::Io { .. } | Self::Override { .. } => None,
            Self::Syntax { location, .. } | Self::Invalid { location, .. } => Some(location),
        }
    }
}
