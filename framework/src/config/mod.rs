//! The TOML config of a run: schema, parsing with locations, validation.
//!
//! ```toml
//! [model]
//! plugin = "stuart-landau"
//! units = 16
//! parameters = { c2 = 2.0, alpha = 1.12, beta = -2.0 }
//!
//! [[analysis]]
//! kind = "simulate"
//! t_end = 100.0
//! initial = { kind = "random", seed = 1 }
//! ```
//!
//! [`Config::parse`] rejects unknown keys and invalid values with a [`ConfigError`] naming the
//! file, line, column, key and value. Checks that need the model (parameter names, the state
//! dimension) happen when the analysis builds it, through the same [`SourceMap`].

mod error;
mod overrides;
mod schema;
mod source;
mod validate;

use std::path::{Path, PathBuf};

pub use error::ConfigError;
pub use overrides::Override;
pub use schema::{
    AcrossSection, AtlasSection, AxisSection, BranchSection, ClustersSection, ContinuationSection,
    ExponentsSection, InitialKind, InitialSection, LimitsSection, Method, ModelSection,
    OrbitsSection, OutputSection, RelativeEquilibriumSection, ScanSection, SimulateSection,
    SingularitySection, StabilitySection, StartSection, StationarySection, SweepPathSection,
    SweepSection, WindowsSection, ANALYSIS_KINDS,
};
pub use source::{Location, SourceMap};
pub use validate::DEFAULT_CAP_FACTOR;

use serde::de::IntoDeserializer;
use serde::Deserialize;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// One `[[analysis]]` entry, by kind.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(untagged)]
pub enum AnalysisSection {
    /// `kind = "simulate"`.
    Simulate(SimulateSection),
    /// `kind = "stability"`.
    Stability(StabilitySection),
    /// `kind = "scan"`.
    Scan(ScanSection),
    /// `kind = "continuation"`.
    Continuation(ContinuationSection),
    /// `kind = "atlas"`.
    Atlas(AtlasSection),
    /// `kind = "singularity"`.
    Singularity(SingularitySection),
    /// `kind = "relative-equilibrium"`.
    RelativeEquilibrium(RelativeEquilibriumSection),
    /// `kind = "sweep"`.
    Sweep(Box<SweepSection>),
    /// `kind = "exponents"`.
    Exponents(Box<ExponentsSection>),
    /// `kind = "windows"`.
    Windows(WindowsSection),
}

impl AnalysisSection {
    /// The kind, as written in the config.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Simulate(_) => "simulate",
            Self::Stability(_) => "stability",
            Self::Scan(_) => "scan",
            Self::Continuation(_) => "continuation",
            Self::Atlas(_) => "atlas",
            Self::Singularity(_) => "singularity",
            Self::RelativeEquilibrium(_) => "relative-equilibrium",
            Self::Sweep(_) => "sweep",
            Self::Exponents(_) => "exponents",
            Self::Windows(_) => "windows",
        }
    }

    /// The output name: `name`, or the kind when no name was given.
    pub fn name(&self) -> &str {
        let name = match self {
            Self::Simulate(s) => &s.name,
            Self::Stability(s) => &s.name,
            Self::Scan(s) => &s.name,
            Self::Continuation(s) => &s.name,
            Self::Atlas(s) => &s.name,
            Self::Singularity(s) => &s.name,
            Self::RelativeEquilibrium(s) => &s.name,
            Self::Sweep(s) => &s.name,
            Self::Exponents(s) => &s.name,
            Self::Windows(s) => &s.name,
        };
        name.as_deref().unwrap_or(self.kind())
    }

    /// The ensemble size this analysis asks for instead of `[model] units`, if any.
    pub fn units(&self) -> Option<usize> {
        match self {
            Self::Simulate(_) => None,
            Self::Stability(s) => s.units,
            Self::Scan(s) => s.units,
            Self::Continuation(s) => s.units,
            Self::Atlas(s) => s.units,
            Self::Singularity(s) => s.units,
            Self::RelativeEquilibrium(_) => None,
            Self::Sweep(s) => s.units,
            Self::Exponents(s) => s.units,
            Self::Windows(_) => None,
        }
    }

    /// Parameter values this analysis sets on top of `[model] parameters`.
    pub fn parameters(&self) -> Option<&std::collections::BTreeMap<String, f64>> {
        match self {
            Self::Simulate(_) => None,
            Self::Stability(s) => Some(&s.parameters),
            Self::Scan(s) => Some(&s.parameters),
            Self::Continuation(s) => Some(&s.parameters),
            Self::Atlas(s) => Some(&s.parameters),
            Self::Singularity(s) => Some(&s.parameters),
            Self::RelativeEquilibrium(s) => Some(&s.parameters),
            Self::Sweep(s) => Some(&s.parameters),
            Self::Exponents(s) => Some(&s.parameters),
            Self::Windows(s) => Some(&s.parameters),
        }
    }
}

/// A parsed and validated config file.
#[derive(Debug, Clone)]
pub struct Config {
    /// `[model]`.
    pub model: ModelSection,
    /// `[output]`.
    pub output: OutputSection,
    /// `[limits]`.
    pub limits: LimitsSection,
    /// The `[[analysis]]` entries in file order.
    pub analyses: Vec<AnalysisSection>,
    /// The text as read, recorded with every result.
    pub text: String,
    /// The command-line overrides applied on top of `text`, as given (`PATH=VALUE`), in order.
    pub overrides: Vec<String>,
    /// Locations of every key, for errors found later (for example by the model).
    pub source: SourceMap,
}

impl Config {
    /// Reads and validates a config file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        Self::parse(&read_text(path)?, path)
    }

    /// Reads a config file, applies command-line overrides in order, and validates the result.
    pub fn load_with_overrides(path: &Path, overrides: &[Override]) -> Result<Self, ConfigError> {
        Self::parse_with_overrides(&read_text(path)?, path, overrides)
    }

    /// Parses and validates config text; `file` names it in errors and anchors relative paths.
    pub fn parse(text: &str, file: &Path) -> Result<Self, ConfigError> {
        Self::parse_with_overrides(text, file, &[])
    }

    /// Parses config text, applies command-line overrides in order (each replaces or adds one
    /// key, see [`Override`]), and validates the result as if the values had been written in
    /// the file; errors in an overridden value name the `--set` argument.
    pub fn parse_with_overrides(
        text: &str,
        file: &Path,
        overrides: &[Override],
    ) -> Result<Self, ConfigError> {
        let (combined, regions) = overrides::combined_text(text, overrides);
        let mut root =
            DeTable::parse(&combined[..text.len()]).map_err(|e| syntax_error(file, text, &e))?;
        for (item, region) in overrides.iter().zip(&regions) {
            overrides::apply(root.get_mut(), item, &combined, region)?;
        }
        let source = SourceMap::with_overrides(file, &combined, &root, regions);
        let table = root.get_ref();

        for (key, _) in table.iter() {
            let key = key.get_ref();
            if !["model", "output", "limits", "analysis"].contains(&key.as_ref()) {
                return Err(source.invalid(
                    key,
                    "(table)",
                    "unknown top-level key; expected `model`, `output`, `limits` or `analysis`",
                ));
            }
        }

        let model_value = table.get("model").ok_or_else(|| {
            source.invalid("model", "(missing)", "a config needs a [model] table")
        })?;
        let model: ModelSection = deserialize(model_value, &source)?;

        let output = match table.get("output") {
            Some(value) => deserialize(value, &source)?,
            None => OutputSection::default(),
        };

        let limits = match table.get("limits") {
            Some(value) => deserialize(value, &source)?,
            None => LimitsSection::default(),
        };

        let mut analyses = Vec::new();
        match table.get("analysis").map(|v| v.get_ref()) {
            None => {}
            Some(DeValue::Array(entries)) => {
                for (i, entry) in entries.iter().enumerate() {
                    analyses.push(analysis(entry, i, &source)?);
                }
            }
            Some(_) => {
                return Err(source.invalid(
                    "analysis",
                    "(not an array)",
                    "write each analysis as an [[analysis]] table",
                ))
            }
        }
        if analyses.is_empty() {
            return Err(source.invalid(
                "analysis",
                "(missing)",
                "a config needs at least one [[analysis]] table",
            ));
        }

        let config = Self {
            model,
            output,
            limits,
            analyses,
            text: text.to_string(),
            overrides: overrides.iter().map(|o| o.argument().to_string()).collect(),
            source,
        };
        validate::config(&config)?;
        Ok(config)
    }

    /// The directory relative paths in the config are anchored to.
    pub fn base_directory(&self) -> PathBuf {
        self.source
            .file()
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default()
    }

    /// A path from the config, resolved against its directory.
    pub fn resolve(&self, path: &Path) -> PathBuf {
        if path.is_absolute() {
            path.to_path_buf()
        } else {
            self.base_directory().join(path)
        }
    }
}

impl SourceMap {
    /// An [`ConfigError::Invalid`] located at `key`.
    pub fn invalid(
        &self,
        key: &str,
        value: impl std::fmt::Display,
        message: impl Into<String>,
    ) -> ConfigError {
        ConfigError::Invalid {
            location: self.locate(key),
            key: key.to_string(),
            value: abbreviated(value.to_string()),
            message: message.into(),
        }
    }
}

/// A number as an error shows it: in exponent form when very small or very large (Rust's
/// `Display` writes 1e-300 as a 0 and 300 digits), else as written.
pub fn shown_number(value: f64) -> String {
    if value != 0.0 && (value.abs() < 1e-4 || value.abs() >= 1e16) {
        format!("{value:e}")
    } else {
        value.to_string()
    }
}

/// Values longer than this many characters are shown cut in errors.
const LONGEST_SHOWN_VALUE: usize = 100;

/// `value` as an error shows it: whole when short; an array as its first three and last two
/// elements with its length (`[1, 2, 3, ..., 9, 10] (10 elements)`); any other long text as
/// its beginning and end with its length.
fn abbreviated(value: String) -> String {
    // A float `Display` wrote out in full (1e-12 as 0.000000000001, 1e300 as 301 digits)
    // reads better in exponent form; integers that fit 64 bits stay exact.
    if value.contains('.') || value.len() > 20 {
        if let Ok(number) = value.parse::<f64>() {
            let shown = shown_number(number);
            if shown.len() < value.len() {
                return shown;
            }
        }
    }
    let length = value.chars().count();
    if length <= LONGEST_SHOWN_VALUE {
        return value;
    }
    if let Some(inner) = value.strip_prefix('[').and_then(|v| v.strip_suffix(']')) {
        // Split at the commas outside nested brackets, braces and quotes.
        let (mut depth, mut quoted, mut start) = (0i32, false, 0);
        let mut elements = Vec::new();
        for (i, c) in inner.char_indices() {
            match c {
                '"' => quoted = !quoted,
                '[' | '{' if !quoted => depth += 1,
                ']' | '}' if !quoted => depth -= 1,
                ',' if !quoted && depth == 0 => {
                    elements.push(inner[start..i].trim());
                    start = i + 1;
                }
                _ => {}
            }
        }
        elements.push(inner[start..].trim());
        let short = elements.iter().all(|e| e.chars().count() <= 20);
        if elements.len() > 5 && short {
            let count = elements.len();
            return format!(
                "[{}, ..., {}] ({count} elements)",
                elements[..3].join(", "),
                elements[count - 2..].join(", ")
            );
        }
    }
    let head: String = value.chars().take(60).collect();
    let tail: String = value.chars().skip(length - 20).collect();
    format!("{head} ... {tail} ({length} characters)")
}

/// The largest config file read: 4 MB.
pub const MAX_CONFIG_BYTES: u64 = 4_000_000;

/// The text of a config file; a byte sequence that is not UTF-8 is refused at its line and
/// column (TOML files are UTF-8).
fn read_text(path: &Path) -> Result<String, ConfigError> {
    let io = |source| ConfigError::Io {
        file: path.to_path_buf(),
        source,
    };
    // A config is a page of keys; a file far larger is data (a million-element array takes
    // gigabytes once parsed) or the wrong file: refused before it is read.
    let size = std::fs::metadata(path).map_err(io)?.len();
    if size > MAX_CONFIG_BYTES {
        return Err(io(std::io::Error::other(format!(
            "{} is larger than a config can be ({}); put large data in an .npy or .csv file \
             and name it in the config",
            crate::analysis::budget::human(size as f64),
            crate::analysis::budget::human(MAX_CONFIG_BYTES as f64)
        ))));
    }
    let bytes = std::fs::read(path).map_err(io)?;
    String::from_utf8(bytes).map_err(|e| {
        let bad = e.utf8_error().valid_up_to();
        let valid = String::from_utf8_lossy(&e.as_bytes()[..bad]).into_owned();
        let root = Spanned::new(0..0, DeTable::default());
        ConfigError::Syntax {
            location: SourceMap::new(path, &valid, &root).location_of(bad),
            message: format!(
                "byte 0x{:02x} is not valid UTF-8 (a TOML file is UTF-8 text)",
                e.as_bytes()[bad]
            ),
        }
    })
}

fn syntax_error(file: &Path, text: &str, error: &toml::de::Error) -> ConfigError {
    let offset = error.span().map_or(0, |s| s.start);
    // A throwaway map only to turn the offset into line and column.
    let root = Spanned::new(0..0, DeTable::default());
    ConfigError::Syntax {
        location: SourceMap::new(file, text, &root).location_of(offset),
        message: error.message().trim().to_string(),
    }
}

fn deserialize<'de, T: Deserialize<'de>>(
    value: &Spanned<DeValue<'de>>,
    source: &SourceMap,
) -> Result<T, ConfigError> {
    T::deserialize(value.clone().into_deserializer()).map_err(|e| {
        let offset = e.span().map_or(value.span().start, |s| s.start);
        let key = source.key_at(offset);
        let message = e.message().trim();
        ConfigError::Syntax {
            location: source.location_of(offset),
            message: if key.is_empty() {
                message.to_string()
            } else {
                format!("in `{key}`: {message}")
            },
        }
    })
}

fn analysis(
    entry: &Spanned<DeValue<'_>>,
    index: usize,
    source: &SourceMap,
) -> Result<AnalysisSection, ConfigError> {
    let path = format!("analysis[{index}]");
    let kind = entry
        .get_ref()
        .as_table()
        .and_then(|t| t.get("kind"))
        .and_then(|k| k.get_ref().as_str())
        .ok_or_else(|| {
            source.invalid(
                &format!("{path}.kind"),
                "(missing)",
                format!(
                    "each analysis needs `kind`, one of: {}",
                    ANALYSIS_KINDS.join(", ")
                ),
            )
        })?;
    match kind {
        "simulate" => Ok(AnalysisSection::Simulate(deserialize(entry, source)?)),
        "stability" => Ok(AnalysisSection::Stability(deserialize(entry, source)?)),
        "scan" => Ok(AnalysisSection::Scan(deserialize(entry, source)?)),
        "continuation" => Ok(AnalysisSection::Continuation(deserialize(entry, source)?)),
        "atlas" => Ok(AnalysisSection::Atlas(deserialize(entry, source)?)),
        "singularity" => Ok(AnalysisSection::Singularity(deserialize(entry, source)?)),
        "relative-equilibrium" => Ok(AnalysisSection::RelativeEquilibrium(deserialize(
            entry, source,
        )?)),
        "sweep" => Ok(AnalysisSection::Sweep(Box::new(deserialize(
            entry, source,
        )?))),
        "exponents" => Ok(AnalysisSection::Exponents(Box::new(deserialize(
            entry, source,
        )?))),
        "windows" => Ok(AnalysisSection::Windows(deserialize(entry, source)?)),
        other => Err(source.invalid(
            &format!("{path}.kind"),
            format!("\"{other}\""),
            format!(
                "unknown analysis kind; expected one of: {}",
                ANALYSIS_KINDS.join(", ")
            ),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::abbreviated;

    #[test]
    fn long_values_are_cut_with_their_length() {
        assert_eq!(abbreviated("[1, 2]".into()), "[1, 2]");
        let array = format!(
            "[{}]",
            (1..=40)
                .map(|k| format!("{k}.5"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        assert_eq!(
            abbreviated(array),
            "[1.5, 2.5, 3.5, ..., 39.5, 40.5] (40 elements)"
        );
        let nested = format!("[{}]", vec!["[1, 2]"; 30].join(", "));
        assert_eq!(
            abbreviated(nested),
            "[[1, 2], [1, 2], [1, 2], ..., [1, 2], [1, 2]] (30 elements)"
        );
        let text = "x".repeat(150);
        assert_eq!(
            abbreviated(format!("\"{text}\"")),
            format!("\"{} ... {}\" (152 characters)", &text[..59], &text[..19])
        );
        // Floats written out in full come back in exponent form; integers stay exact.
        assert_eq!(abbreviated(1e-12.to_string()), "1e-12");
        assert_eq!(abbreviated(1e300.to_string()), "1e300");
        assert_eq!(abbreviated(0.25.to_string()), "0.25");
        assert_eq!(abbreviated(u64::MAX.to_string()), "18446744073709551615");
    }
}
