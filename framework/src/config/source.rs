//! Where each key of a config file stands: key paths mapped to lines and columns.

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::Serialize;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

use super::overrides::OverrideRegion;

/// A position in a config file, 1-based.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Location {
    /// The file.
    pub file: PathBuf,
    /// Line, counting from 1.
    pub line: usize,
    /// Column in characters, counting from 1.
    pub column: usize,
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}:{}", self.file.display(), self.line, self.column)
    }
}

/// Maps key paths such as `analysis[1].initial.seed` to their place in the file.
#[derive(Debug, Clone)]
pub struct SourceMap {
    file: PathBuf,
    text: String,
    spans: BTreeMap<String, Range<usize>>,
    /// Command-line override values, which follow the file's text in `text`.
    overrides: Vec<OverrideRegion>,
}

impl SourceMap {
    /// Indexes every key and value of a parsed document.
    pub(crate) fn new(file: &Path, text: &str, root: &Spanned<DeTable<'_>>) -> Self {
        let mut spans = BTreeMap::new();
        spans.insert(String::new(), root.span());
        index_table(root.get_ref(), "", &mut spans);
        Self {
            file: file.to_path_buf(),
            text: text.to_string(),
            spans,
            overrides: Vec::new(),
        }
    }

    /// Indexes a document parsed from `text`, the file's text followed by the values of
    /// command-line overrides at `overrides`; a location inside one of those values names the
    /// `--set` argument instead of the file.
    pub(crate) fn with_overrides(
        file: &Path,
        text: &str,
        root: &Spanned<DeTable<'_>>,
        overrides: Vec<OverrideRegion>,
    ) -> Self {
        Self {
            overrides,
            ..Self::new(file, text, root)
        }
    }

    /// The file this map describes.
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// The location of the value at `path`; for a key that is absent, the nearest enclosing
    /// table that is present (a missing key is reported where it should have been).
    pub fn locate(&self, path: &str) -> Location {
        let mut key = path;
        loop {
            if let Some(span) = self.spans.get(key) {
                return self.location_of(span.start);
            }
            match key.rfind(['.', '[']) {
                Some(cut) => key = &key[..cut],
                None => return self.location_of(0),
            }
        }
    }

    /// The innermost key path whose value spans `offset` (the empty string for the root).
    pub fn key_at(&self, offset: usize) -> &str {
        self.spans
            .iter()
            .filter(|(_, span)| span.start <= offset && offset < span.end.max(span.start + 1))
            .min_by_key(|(_, span)| span.end - span.start)
            .map_or("", |(key, _)| key.as_str())
    }

    /// The location of a byte offset.
    pub fn location_of(&self, offset: usize) -> Location {
        let offset = offset.min(self.text.len());
        if let Some(region) = self
            .overrides
            .iter()
            .find(|r| r.span.start <= offset && offset <= r.span.end)
        {
            return Location {
                file: PathBuf::from(format!("--set {}", region.argument)),
                line: 1,
                column: region.argument[..region.value_offset].chars().count()
                    + self.text[region.span.start..offset].chars().count()
                    + 1,
            };
        }
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        Location {
            file: self.file.clone(),
            line,
            column: self.text[line_start..offset].chars().count() + 1,
        }
    }
}

fn index_table(table: &DeTable<'_>, prefix: &str, spans: &mut BTreeMap<String, Range<usize>>) {
    for (key, value) in table.iter() {
        let path = if prefix.is_empty() {
            key.get_ref().to_string()
        } else {
            format!("{prefix}.{}", key.get_ref())
        };
        index_value(value, path, spans);
    }
}

fn index_value(
    value: &Spanned<DeValue<'_>>,
    path: String,
    spans: &mut BTreeMap<String, Range<usize>>,
) {
    match value.get_ref() {
        DeValue::Table(table) => index_table(table, &path, spans),
        DeValue::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                index_value(item, format!("{path}[{i}]"), spans);
            }
        }
        _ => {}
    }
    spans.insert(path, value.span());
}
