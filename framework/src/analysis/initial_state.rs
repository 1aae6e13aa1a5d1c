//! Initial states from a config: synchronized, random, a partition into clusters, or a file.

use std::path::Path;

use crate::config::{Config, ConfigError, InitialKind, InitialSection};
use crate::model::StateLayout;
use crate::output::{csv, npy};
use crate::random::Random;

/// The initial state described by `section` (found at key path `key`) for `layout`.
pub fn initial_state(
    section: &InitialSection,
    key: &str,
    layout: &StateLayout,
    config: &Config,
) -> Result<Vec<f64>, ConfigError> {
    let source = &config.source;
    let d = layout.unit_dimension;
    let n = layout.dimension();
    let at = |k: &str| format!("{key}.{k}");
    let unit_length = |k: &str, value: &[f64]| -> Result<(), ConfigError> {
        if value.len() == d {
            Ok(())
        } else {
            Err(source.invalid(
                &at(k),
                format!("{value:?}"),
                format!(
                    "a unit of this model has {d} coordinates ({}), got {}",
                    layout.component_names.join(", "),
                    value.len()
                ),
            ))
        }
    };
    let mut rng = Random::seeded(section.seed.unwrap_or(0));
    let mut x = match section.kind {
        InitialKind::Sync => {
            let value = match &section.value {
                Some(v) => {
                    unit_length("value", v)?;
                    v.clone()
                }
                None => {
                    let mut v = vec![0.0; d];
                    v[0] = 1.0;
                    v
                }
            };
            value.iter().copied().cycle().take(n).collect()
        }
        InitialKind::Random => {
            let amplitude = section.amplitude.unwrap_or(1.0);
            (0..n)
                .map(|_| rng.uniform_in(-amplitude, amplitude))
                .collect()
        }
        InitialKind::Partition => {
            let sizes = section.sizes.as_deref().unwrap_or_default();
            let values = section.values.as_deref().unwrap_or_default();
            let total: usize = sizes.iter().sum();
            if total != layout.units {
                return Err(source.invalid(
                    &at("sizes"),
                    format!("{sizes:?}"),
                    format!(
                        "cluster sizes sum to {total}, the model has {} units",
                        layout.units
                    ),
                ));
            }
            let mut x = Vec::with_capacity(n);
            for (j, (&size, value)) in sizes.iter().zip(values).enumerate() {
                unit_length(&format!("values[{j}]"), value)?;
                for _ in 0..size {
                    x.extend_from_slice(value);
                }
            }
            x
        }
        InitialKind::File => {
            let path = section.path.as_deref().unwrap_or(Path::new(""));
            let resolved = config.resolve(path);
            read_state(&resolved, layout).map_err(|message| {
                source.invalid(&at("path"), format!("\"{}\"", path.display()), message)
            })?
        }
    };
    if let Some(sigma) = section.noise.filter(|&s| s > 0.0) {
        x.iter_mut().for_each(|v| *v += sigma * rng.normal());
    }
    Ok(x)
}

/// Reads a state of `layout` from `.npy` (1-D of length n, or 2-D whose last row has length n)
/// or `.csv` (one row or column of n numbers; N rows of d numbers; or N rows of `unit, ...`
/// with d numbers after the unit index, as `final_state.csv` is written).
fn read_state(path: &Path, layout: &StateLayout) -> Result<Vec<f64>, String> {
    let n = layout.dimension();
    let d = layout.unit_dimension;
    let extension = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    let state = match extension {
        "npy" => {
            let (shape, data) = npy::read(path).map_err(|e| e.to_string())?;
            match shape.as_slice() {
                [_] => data,
                [rows, cols] if *rows > 0 => {
                    let cols = *cols as usize;
                    data[data.len() - cols..].to_vec()
                }
                _ => {
                    return Err(format!(
                        "expected a 1-D state or a 2-D trajectory, found shape {shape:?}"
                    ))
                }
            }
        }
        "csv" => {
            let rows = csv::read_numbers(path).map_err(|e| e.to_string())?;
            let widths: Vec<usize> = rows.iter().map(Vec::len).collect();
            if rows.len() == layout.units && widths.iter().all(|&w| w == d + 1) {
                rows.into_iter()
                    .flat_map(|r| r.into_iter().skip(1))
                    .collect()
            } else {
                rows.into_iter().flatten().collect()
            }
        }
        _ => return Err("expected a .npy or .csv file".into()),
    };
    if state.len() != n {
        return Err(format!(
            "the file holds {} numbers, a state of this model has {n} ({} units x {d})",
            state.len(),
            layout.units
        ));
    }
    if let Some(i) = state.iter().position(|v| !v.is_finite()) {
        return Err(format!("component {i} is {}", state[i]));
    }
    Ok(state)
}

/// Where an analysis' state comes from: the final state of an earlier analysis of the same
/// run (`from`, taken when that analysis has run, never from an older output), or a state
/// built at preparation from an `initial` description.
#[derive(Clone)]
pub(super) enum StartState {
    /// The final state of the earlier analysis of this name.
    Earlier(String),
    /// A state read or built at preparation.
    State(Vec<f64>),
}

impl StartState {
    /// From the section's `from` or `initial` (validated: exactly one is given).
    pub(super) fn prepare(
        (from, initial): (Option<&str>, Option<&InitialSection>),
        key: &str,
        layout: &StateLayout,
        config: &Config,
    ) -> Result<Self, ConfigError> {
        match (from, initial) {
            (Some(name), _) => Ok(Self::Earlier(name.to_string())),
            (None, Some(initial)) => Ok(Self::State(initial_state(
                initial,
                &format!("{key}.initial"),
                layout,
                config,
            )?)),
            (None, None) => unreachable!("validated: `from` or `initial`"),
        }
    }

    /// The state, with the earlier analyses of the run in `earlier`; `Err` names the
    /// analysis that left none.
    pub(super) fn resolve(self, earlier: &[super::AnalysisReport]) -> Result<Vec<f64>, String> {
        match self {
            Self::State(x) => Ok(x),
            Self::Earlier(name) => earlier
                .iter()
                .find(|r| r.name == name)
                .and_then(|r| r.final_state.clone())
                .ok_or_else(|| format!("analysis `{name}` left no final state")),
        }
    }
}
