//! Command-line overrides of a config: `--set model.parameters.beta=-1.9`.
//!
//! An override names a key by its path through the config's tables and replaces (or adds) its
//! value before the config is validated, so an overridden value is checked exactly as one
//! written in the file. Analyses are addressed by name (`analysis.fig6.range`; an unnamed
//! analysis by its kind when that is unique) or by position (`analysis[0].range`). The value is
//! TOML (`-1.9`, `[-3, -1]`, `{ seed = 2 }`, `"rk4"`); a bare word that is not TOML (`rk4`) is
//! taken as a string. Errors in an overridden value point at the `--set` argument instead of a
//! line of the file.

use std::borrow::Cow;
use std::ops::Range;

use toml::de::{DeArray, DeTable, DeValue};
use toml::Spanned;

use super::ConfigError;

/// One `--set PATH=VALUE` argument.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Override {
    argument: String,
    split: usize,
}

impl Override {
    /// Splits `PATH=VALUE` at its first `=`.
    pub fn parse(argument: &str) -> Result<Self, ConfigError> {
        let refuse = |message: &str| ConfigError::Override {
            argument: argument.to_string(),
            message: message.to_string(),
        };
        let split = argument
            .find('=')
            .ok_or_else(|| refuse("expected PATH=VALUE, e.g. model.parameters.beta=-1.9"))?;
        let this = Self {
            argument: argument.to_string(),
            split,
        };
        if this.path().trim().is_empty() {
            return Err(refuse("the key path before `=` is empty"));
        }
        if this.value().trim().is_empty() {
            return Err(refuse("the value after `=` is empty"));
        }
        Ok(this)
    }

    /// The argument as given, `PATH=VALUE`.
    pub fn argument(&self) -> &str {
        &self.argument
    }

    /// The key path, e.g. `analysis.fig6.range`.
    pub fn path(&self) -> &str {
        &self.argument[..self.split]
    }

    /// The value text, e.g. `[-3, -1]`.
    pub fn value(&self) -> &str {
        &self.argument[self.split + 1..]
    }

    fn error(&self, message: impl Into<String>) -> ConfigError {
        ConfigError::Override {
            argument: self.argument.clone(),
            message: message.into(),
        }
    }
}

impl std::str::FromStr for Override {
    type Err = ConfigError;

    fn from_str(argument: &str) -> Result<Self, Self::Err> {
        Self::parse(argument)
    }
}

/// Where each override's value stands in the combined text the config is parsed from: the
/// file's text followed by one line per override value.
#[derive(Debug, Clone)]
pub(crate) struct OverrideRegion {
    /// The byte range of the value in the combined text.
    pub span: Range<usize>,
    /// The argument, `PATH=VALUE`.
    pub argument: String,
    /// The byte offset of the value within the argument.
    pub value_offset: usize,
}

/// The file's text followed by the override values, one per line, and where each value is.
pub(crate) fn combined_text(text: &str, overrides: &[Override]) -> (String, Vec<OverrideRegion>) {
    let mut combined = text.to_string();
    let mut regions = Vec::with_capacity(overrides.len());
    for item in overrides {
        combined.push('\n');
        let start = combined.len();
        combined.push_str(item.value());
        regions.push(OverrideRegion {
            span: start..combined.len(),
            argument: item.argument.clone(),
            value_offset: item.split + 1,
        });
    }
    (combined, regions)
}

/// Applies `item`, whose value stands at `region` of `combined`, to the parsed document.
pub(crate) fn apply<'i>(
    root: &mut DeTable<'i>,
    item: &Override,
    combined: &'i str,
    region: &OverrideRegion,
) -> Result<(), ConfigError> {
    let value = parse_value(item, combined, region.span.clone())?;
    let segments = segments(item)?;
    let (last, parents) = segments.split_last().expect("a path has a segment");
    let mut table = root;
    let mut walked = String::new();
    let mut parents = parents.iter().peekable();
    while let Some(segment) = parents.next() {
        let Segment::Key(key) = segment else {
            unreachable!("segments() puts indices after keys")
        };
        if walked.is_empty() && key == "analysis" {
            let index = match parents.next() {
                Some(Segment::Index(i)) => *i,
                Some(Segment::Key(name)) => analysis_named(table, name, item)?,
                None => return Err(item.error("`analysis` needs an analysis: `analysis.NAME.KEY`")),
            };
            table = analysis_entry(table, index, item)?;
            walked = format!("analysis[{index}]");
            continue;
        }
        walked = join(&walked, key);
        let entry = table
            .entry(Spanned::new(region.span.clone(), Cow::Owned(key.clone())))
            .or_insert_with(|| Spanned::new(region.span.clone(), DeValue::Table(DeTable::new())));
        let mut slot = entry.get_mut();
        while let Some(Segment::Index(i)) = parents.peek() {
            parents.next();
            slot = array_item(slot, *i, &walked, item)?;
            walked = format!("{walked}[{i}]");
        }
        table = match slot {
            DeValue::Table(inner) => inner,
            other => {
                return Err(item.error(format!(
                    "`{walked}` is not a table but a value of type {}, so it has no keys",
                    other.type_str()
                )))
            }
        };
    }
    match last {
        Segment::Key(key) => {
            if walked.is_empty() && key == "analysis" {
                return Err(item.error("name an analysis and a key: `analysis.NAME.KEY`"));
            }
            table.insert(
                Spanned::new(region.span.clone(), Cow::Owned(key.clone())),
                value,
            );
        }
        Segment::Index(_) => unreachable!("segments() refuses a path ending in an index"),
    }
    Ok(())
}

/// A step of a key path: a table key, or an array position written `[i]` after it.
#[derive(Debug, Clone, PartialEq)]
enum Segment {
    Key(String),
    Index(usize),
}

fn segments(item: &Override) -> Result<Vec<Segment>, ConfigError> {
    let mut segments = Vec::new();
    for part in item.path().trim().split('.') {
        let (key, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        let valid = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
        if key.is_empty() || !key.chars().all(valid) {
            return Err(item.error(format!(
                "`{part}` is not a key (keys are letters, digits, `_` and `-`, joined by `.`)"
            )));
        }
        segments.push(Segment::Key(key.to_string()));
        while !rest.is_empty() {
            let index = rest
                .strip_prefix('[')
                .and_then(|r| r.split_once(']'))
                .and_then(|(digits, after)| Some((digits.parse::<usize>().ok()?, after)));
            let Some((index, after)) = index else {
                return Err(item.error(format!(
                    "`{part}`: an array position is written `[0]`, `[1]`, ..."
                )));
            };
            segments.push(Segment::Index(index));
            rest = after;
        }
    }
    if let Some(Segment::Index(_)) = segments.last() {
        return Err(item.error(
            "the path ends in an array position; set a key inside it, or the whole array (`key=[1, 2]`)",
        ));
    }
    Ok(segments)
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

fn array_item<'a, 'i>(
    value: &'a mut DeValue<'i>,
    index: usize,
    walked: &str,
    item: &Override,
) -> Result<&'a mut DeValue<'i>, ConfigError> {
    match value {
        DeValue::Array(items) => {
            let length = items.len();
            items.get_mut(index).map(Spanned::get_mut).ok_or_else(|| {
                item.error(format!(
                    "`{walked}` has {length} entries, so it has no entry [{index}]"
                ))
            })
        }
        other => Err(item.error(format!(
            "`{walked}` is not an array but a value of type {}",
            other.type_str()
        ))),
    }
}

/// The `[[analysis]]` array of the document.
fn analyses<'a, 'i>(root: &'a DeTable<'i>) -> &'a [Spanned<DeValue<'i>>] {
    match root.get("analysis").map(Spanned::get_ref) {
        Some(DeValue::Array(entries)) => entries,
        _ => &[],
    }
}

/// The position of the analysis called `name`: its `name`, or for an unnamed analysis its
/// kind when no other analysis answers to it.
fn analysis_named(root: &DeTable<'_>, name: &str, item: &Override) -> Result<usize, ConfigError> {
    let field = |entry: &Spanned<DeValue<'_>>, key: &str| {
        entry
            .get_ref()
            .as_table()
            .and_then(|t| t.get(key))
            .and_then(|v| v.get_ref().as_str())
            .map(str::to_string)
    };
    let entries = analyses(root);
    let answers: Vec<usize> = (0..entries.len())
        .filter(|&i| {
            let named = field(&entries[i], "name");
            named.as_deref() == Some(name)
                || (named.is_none() && field(&entries[i], "kind").as_deref() == Some(name))
        })
        .collect();
    match answers.as_slice() {
        [index] => Ok(*index),
        [] => {
            let known: Vec<String> = entries
                .iter()
                .enumerate()
                .map(|(i, entry)| {
                    let kind = field(entry, "kind").unwrap_or_else(|| "?".to_string());
                    let name = field(entry, "name").unwrap_or_else(|| kind.clone());
                    format!("{name} [{kind}] (analysis[{i}])")
                })
                .collect();
            Err(item.error(format!(
                "no analysis is called `{name}`; the config has: {}",
                if known.is_empty() {
                    "none".to_string()
                } else {
                    known.join(", ")
                }
            )))
        }
        several => Err(item.error(format!(
            "{} analyses answer to `{name}` (positions {several:?}): address one as `analysis[i]`",
            several.len()
        ))),
    }
}

fn analysis_entry<'a, 'i>(
    root: &'a mut DeTable<'i>,
    index: usize,
    item: &Override,
) -> Result<&'a mut DeTable<'i>, ConfigError> {
    let count = analyses(root).len();
    let entry = match root.get_mut("analysis").map(Spanned::get_mut) {
        Some(DeValue::Array(entries)) => entries.get_mut(index),
        _ => None,
    };
    match entry.map(Spanned::get_mut) {
        Some(DeValue::Table(table)) => Ok(table),
        _ => Err(item.error(format!(
            "the config has {count} analyses, so there is no analysis[{index}]"
        ))),
    }
}

/// The value at `span` of `combined` as TOML, with spans into `combined`; a bare word that is
/// not TOML is a string.
fn parse_value<'i>(
    item: &Override,
    combined: &'i str,
    span: Range<usize>,
) -> Result<Spanned<DeValue<'i>>, ConfigError> {
    let text = &combined[span.clone()];
    match DeValue::parse(text) {
        Ok(value) => Ok(shifted(value, span.start)),
        Err(error) => {
            let bare = text
                .chars()
                .all(|c| c.is_alphanumeric() || "-_.+/:".contains(c));
            if bare {
                Ok(Spanned::new(span, DeValue::String(Cow::Borrowed(text))))
            } else {
                Err(item.error(format!(
                    "the value `{text}` is not TOML: {}",
                    error.message().trim()
                )))
            }
        }
    }
}

/// `value` with every span moved `by` bytes later.
fn shifted(value: Spanned<DeValue<'_>>, by: usize) -> Spanned<DeValue<'_>> {
    let span = value.span();
    let moved = span.start + by..span.end + by;
    let inner = match value.into_inner() {
        DeValue::Array(items) => {
            let mut array = DeArray::new();
            for entry in items.iter() {
                array.push(shifted(entry.clone(), by));
            }
            DeValue::Array(array)
        }
        DeValue::Table(table) => {
            let mut moved_table = DeTable::new();
            for (key, entry) in table {
                let key_span = key.span();
                moved_table.insert(
                    Spanned::new(key_span.start + by..key_span.end + by, key.into_inner()),
                    shifted(entry, by),
                );
            }
            DeValue::Table(moved_table)
        }
        scalar => scalar,
    };
    Spanned::new(moved, inner)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_argument_splits_at_its_first_equals_sign() {
        let item = Override::parse("analysis.a.label=x=y").unwrap();
        assert_eq!(item.path(), "analysis.a.label");
        assert_eq!(item.value(), "x=y");
        assert!(Override::parse("beta").is_err());
        assert!(Override::parse("=1").is_err());
        assert!(Override::parse("beta=").is_err());
    }

    #[test]
    fn paths_split_into_keys_and_positions() {
        let item = Override::parse("analysis[2].initial.seed=3").unwrap();
        assert_eq!(
            segments(&item).unwrap(),
            vec![
                Segment::Key("analysis".into()),
                Segment::Index(2),
                Segment::Key("initial".into()),
                Segment::Key("seed".into()),
            ]
        );
        for bad in [
            "a..b=1",
            "a[x].b=1",
            "a[1=1",
            "a.b[0]=1",
            "analysis[0]=1",
            "a b=1",
        ] {
            let item = Override::parse(bad).unwrap();
            assert!(segments(&item).is_err(), "{bad} was accepted");
        }
    }

    #[test]
    fn a_value_keeps_its_place_in_the_combined_text() {
        let item = Override::parse("x={ a = [1, 2] }").unwrap();
        let (combined, regions) = combined_text("y = 1", std::slice::from_ref(&item));
        let value = parse_value(&item, &combined, regions[0].span.clone()).unwrap();
        assert_eq!(&combined[value.span()], "{ a = [1, 2] }");
        let DeValue::Table(table) = value.get_ref() else {
            panic!("not a table")
        };
        let array = table.get("a").unwrap();
        assert_eq!(&combined[array.span()], "[1, 2]");
        let DeValue::Array(items) = array.get_ref() else {
            panic!("not an array")
        };
        assert_eq!(&combined[items[1].span()], "2");
    }

    #[test]
    fn a_bare_word_is_a_string_and_broken_toml_is_refused() {
        let item = Override::parse("m=rk4").unwrap();
        let (combined, regions) = combined_text("", std::slice::from_ref(&item));
        let value = parse_value(&item, &combined, regions[0].span.clone()).unwrap();
        assert_eq!(value.get_ref().as_str(), Some("rk4"));
        let item = Override::parse("r=[1, 2").unwrap();
        let (combined, regions) = combined_text("", std::slice::from_ref(&item));
        assert!(parse_value(&item, &combined, regions[0].span.clone()).is_err());
    }
}
