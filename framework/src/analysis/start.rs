//! Resolving `start = { ... }` into a cluster state guess for a model.

use std::path::{Path, PathBuf};

use super::saved_point::{RowChoice, SavedOrbit, SavedPoint, SavedPointError};
use super::AnalysisError;
use crate::config::{Config, ConfigError, StartSection};
use crate::continuation::Continuation;
use crate::equilibria::{ClusterState, Newton};
use crate::model::{ClusterGuess, Model, Parameters};
use crate::symmetry::Partition;

/// The partition, per-cluster guess and frequency guess that `start` (at key path `key`)
/// describes for `model` at parameters `p`.
pub fn cluster_guess(
    start: &StartSection,
    key: &str,
    model: &dyn Model,
    p: &[f64],
    config: &Config,
) -> Result<ClusterGuess, AnalysisError> {
    let source = &config.source;
    let layout = model.layout();
    if let Some(from) = &start.from {
        // The run reads a saved start once ([`read_saved_start`]) and hands it to the two
        // analyses that take one; validation refuses `from` everywhere else.
        return Err(source
            .invalid(
                &format!("{key}.from"),
                format!("\"{from}\""),
                "only a `stability` or `continuation` starts from a saved row",
            )
            .into());
    }
    let mut guess = match (&start.state, &start.partition, &start.guess) {
        (Some(name), _, _) => model.named_state(name, p).map_err(|e| {
            source.invalid(
                &format!("{key}.state"),
                format!("\"{name}\""),
                e.to_string(),
            )
        })?,
        (None, Some(sizes), Some(values)) => {
            let partition = Partition::of(layout.units, sizes).map_err(|e| {
                source.invalid(
                    &format!("{key}.partition"),
                    format!("{sizes:?}"),
                    e.to_string(),
                )
            })?;
            for (j, value) in values.iter().enumerate() {
                if value.len() != layout.unit_dimension {
                    return Err(source
                        .invalid(
                            &format!("{key}.guess[{j}]"),
                            format!("{value:?}"),
                            format!(
                                "a unit of this model has {} coordinates ({}), got {}",
                                layout.unit_dimension,
                                layout.component_names.join(", "),
                                value.len()
                            ),
                        )
                        .into());
                }
            }
            ClusterGuess {
                partition,
                clusters: values.iter().flatten().copied().collect(),
                frequency: None,
            }
        }
        _ => unreachable!("validated: a start names a state or gives partition and guess"),
    };
    if let Some(omega) = start.frequency {
        guess.frequency = Some(omega);
    }
    Ok(guess)
}

/// A start read from a table an earlier run saved: a point of a branch of equilibria
/// (`special_points.csv`, `branches.csv`) or a periodic orbit (`orbits.csv`,
/// `orbit_special_points.csv`). Read once per run, before the analysis is prepared, so the
/// parameter it sets and the state it starts from come from one reading of the file.
#[derive(Debug, Clone)]
pub enum SavedStart {
    /// A saved point of a branch of equilibria.
    Point(SavedPoint),
    /// A saved periodic orbit.
    Orbit(SavedOrbit),
}

impl SavedStart {
    /// The continued parameter of the branch it was saved on, and its value on the row.
    pub fn parameter(&self) -> &(String, f64) {
        match self {
            Self::Point(point) => &point.parameter,
            Self::Orbit(orbit) => &orbit.parameter,
        }
    }

    /// The cluster state guess of a saved point; a saved orbit is refused at `{key}.from`
    /// (it starts a branch of periodic orbits, which `stability` does not follow).
    pub fn point_guess(
        &self,
        start: &StartSection,
        key: &str,
        config: &Config,
    ) -> Result<ClusterGuess, AnalysisError> {
        match self {
            Self::Point(point) => Ok(point.guess.clone()),
            Self::Orbit(_) => Err(config
                .source
                .invalid(
                    &format!("{key}.from"),
                    format!("\"{}\"", start.from.as_deref().unwrap_or_default()),
                    "a saved orbit (a row of orbits.csv or orbit_special_points.csv) starts a \
                     branch of periodic orbits: a `continuation` with `[analysis.orbits]`",
                )
                .into()),
        }
    }
}

/// The start `start.from` names at `start.row` and/or `start.label`, read as a state of
/// `model`: a saved orbit when the table is an orbit table, else a saved point; `None` without
/// `from`. An error at `{key}.from`, `{key}.row` or `{key}.label` otherwise.
pub fn read_saved_start(
    start: &StartSection,
    key: &str,
    model: &dyn Model,
    config: &Config,
) -> Result<Option<SavedStart>, AnalysisError> {
    if start.from.is_none() {
        return Ok(None);
    }
    let (path, choice) = saved_row(start, config);
    let read = if SavedOrbit::is_orbit_table(&path) {
        SavedOrbit::read(&path, choice, model).map(SavedStart::Orbit)
    } else {
        SavedPoint::read(&path, choice, model).map(SavedStart::Point)
    };
    read.map(Some)
        .map_err(|e| saved_error(e, start, key, config))
}

/// The resolved path and the row choice of a saved start (`from` validated present).
fn saved_row<'s>(start: &'s StartSection, config: &Config) -> (PathBuf, RowChoice<'s>) {
    let Some(from) = &start.from else {
        unreachable!("validated: a saved start has `from`")
    };
    (
        config.resolve(Path::new(from)),
        RowChoice {
            row: start.row,
            label: start.label.as_deref(),
        },
    )
}

/// A saved start's error, at the key it concerns.
fn saved_error(
    e: SavedPointError,
    start: &StartSection,
    key: &str,
    config: &Config,
) -> AnalysisError {
    let label = || format!("\"{}\"", start.label.as_deref().unwrap_or_default());
    let (field, value) = match e {
        SavedPointError::NoSuchRow { row, .. } | SavedPointError::WrongLabel { row, .. } => {
            ("row", row.to_string())
        }
        SavedPointError::NoSuchLabel { .. }
        | SavedPointError::AmbiguousLabel { .. }
        | SavedPointError::Unlabelled { .. } => ("label", label()),
        _ => (
            "from",
            format!("\"{}\"", start.from.as_deref().unwrap_or_default()),
        ),
    };
    config
        .source
        .invalid(&format!("{key}.{field}"), value, e.to_string())
        .into()
}

/// The guess of the synchronized state from an optional `start` (default `{ state = "sync" }`),
/// checked to be a single cluster of all units: the analyses that start from sync (`atlas`,
/// `singularity`) share it.
pub fn synchronized_guess(
    start: Option<&StartSection>,
    key: &str,
    model: &dyn Model,
    p: &[f64],
    config: &Config,
) -> Result<ClusterGuess, AnalysisError> {
    let default = StartSection {
        from: None,
        row: None,
        label: None,
        state: Some("sync".into()),
        partition: None,
        guess: None,
        frequency: None,
    };
    let guess = cluster_guess(start.unwrap_or(&default), key, model, p, config)?;
    if guess.partition.clusters() != 1 {
        return Err(config
            .source
            .invalid(
                key,
                guess.partition.label(),
                "this analysis starts from the synchronized state: a single cluster of all units",
            )
            .into());
    }
    Ok(guess)
}

/// The cluster state `start` (at key path `key`) describes, solved by Newton at parameters
/// `p`; a failure is a config error at `key` (the state a run starts from does not exist
/// there).
pub(super) fn solved_cluster_state(
    start: &StartSection,
    key: &str,
    model: &dyn Model,
    p: &[f64],
    config: &Config,
) -> Result<ClusterState, AnalysisError> {
    let guess = cluster_guess(start, key, model, p, config)?;
    ClusterState::solve(
        model,
        guess.partition.clone(),
        &guess.clusters,
        guess.frequency,
        p,
        &Newton::default(),
    )
    .map_err(|e| {
        config
            .source
            .invalid(
                key,
                guess.partition.label(),
                format!("the cluster state could not be solved: {e}"),
            )
            .into()
    })
}

/// The index of the parameter `name`, written at key path `key`; a located error naming the
/// model's parameters otherwise.
pub(super) fn parameter_index(
    parameters: &Parameters,
    name: &str,
    key: &str,
    config: &Config,
) -> Result<usize, ConfigError> {
    parameters.index_of(name).map_err(|e| {
        config
            .source
            .invalid(key, format!("\"{name}\""), e.to_string())
    })
}

/// The continued parameter `name` (key `{key}.parameter`), the synchronized state's guess
/// at the start of its `range`, and the continuation options of `range`, `step`, `max_step`:
/// how the analyses that follow branches out of sync (`atlas`, `windows`) begin.
pub(super) fn synchronized_branch_start(
    (name, range, start, step, max_step): (
        &str,
        [f64; 2],
        Option<&StartSection>,
        Option<f64>,
        Option<f64>,
    ),
    key: &str,
    model: &dyn Model,
    parameters: &Parameters,
    config: &Config,
) -> Result<(usize, ClusterGuess, Continuation), AnalysisError> {
    let parameter = parameter_index(parameters, name, &format!("{key}.parameter"), config)?;
    let mut p = parameters.values().to_vec();
    p[parameter] = range[0];
    let guess = synchronized_guess(start, &format!("{key}.start"), model, &p, config)?;
    let continuation = super::continuation::options(range, step, max_step, None, key, config)?;
    Ok((parameter, guess, continuation))
}

/// Refuses, at `range_key`, a branch whose start value `parameter = value` lies outside its
/// `range`.
pub fn check_start_in_range(
    parameter: &str,
    value: f64,
    range: [f64; 2],
    range_key: &str,
    config: &Config,
) -> Result<(), AnalysisError> {
    let [low, high] = range;
    if !(low..=high).contains(&value) {
        return Err(config
            .source
            .invalid(
                range_key,
                format!("{range:?}"),
                format!("the start value {parameter} = {value} lies outside the range"),
            )
            .into());
    }
    Ok(())
}
