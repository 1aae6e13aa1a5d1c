//! What a run may plan to hold in memory and write to disk, checked before anything is
//! allocated.
//!
//! Every size that drives memory (units, samples, grid points, branch points) is turned into
//! an estimate in bytes when the analysis is prepared, by `check` and `run` alike, and a run
//! whose estimate exceeds `[limits] memory_gb` (default [`DEFAULT_MEMORY_GB`]) or, for the
//! files it writes, `[limits] disk_gb` (default [`DEFAULT_DISK_GB`]) is refused with the
//! estimate, the limit and what to change. The estimates count the large arrays only (states,
//! samples, grid rows); they are lower bounds of what a run takes, so a refused run would
//! certainly not have fitted.

use crate::config::{AnalysisSection, Config, ConfigError};
use crate::model::Model;

/// Memory a run may plan to use unless `[limits] memory_gb` says otherwise, in GB.
pub const DEFAULT_MEMORY_GB: f64 = 8.0;

/// Disk a run may plan to write unless `[limits] disk_gb` says otherwise, in GB.
pub const DEFAULT_DISK_GB: f64 = 100.0;

/// Copies of the state an integrator or a solver keeps at once (stages, error estimate,
/// Newton's step and residual, ...): a state alone must fit this many times.
pub const STATE_COPIES: f64 = 16.0;

/// Bytes kept per point of a branch besides its state: parameter, counts, frequency, and the
/// row of the table it becomes.
pub const BYTES_PER_BRANCH_POINT: f64 = 256.0;

/// Bytes kept per grid point of a scan besides its state: counts and the row of `grid.csv`.
pub const BYTES_PER_GRID_POINT: f64 = 200.0;

/// Which limit an estimate is held against.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Resource {
    /// Held in memory while the analysis runs.
    Memory,
    /// Written to the output directory.
    Disk,
}

/// The limits of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    memory_bytes: f64,
    disk_bytes: f64,
}

impl Budget {
    /// The limits `[limits]` of `config` sets, or the defaults.
    pub fn of(config: &Config) -> Self {
        Self {
            memory_bytes: config.limits.memory_gb.unwrap_or(DEFAULT_MEMORY_GB) * 1e9,
            disk_bytes: config.limits.disk_gb.unwrap_or(DEFAULT_DISK_GB) * 1e9,
        }
    }

    /// Refuses `bytes` of `resource` for `what` when over the limit; the error stands at
    /// `key` (the config key whose value drives the size) and says what to lower.
    #[allow(clippy::too_many_arguments)]
    pub fn check(
        &self,
        config: &Config,
        key: &str,
        value: impl std::fmt::Display,
        resource: Resource,
        bytes: f64,
        what: &str,
        lower: &str,
    ) -> Result<(), ConfigError> {
        let (limit, name, of) = match resource {
            Resource::Memory => (self.memory_bytes, "memory_gb", "memory"),
            Resource::Disk => (self.disk_bytes, "disk_gb", "disk"),
        };
        if bytes <= limit {
            return Ok(());
        }
        Err(config.source.invalid(
            key,
            value,
            format!(
                "{what} would take {} of {of}, over the limit of {} (`[limits] {name}`): {lower}, or raise the limit",
                human(bytes),
                human(limit)
            ),
        ))
    }
}

impl Budget {
    /// The most branch points the memory limit holds, each with a state of `state_bytes`
    /// besides its [`BYTES_PER_BRANCH_POINT`] (an atlas's limit on the points of all its
    /// branches).
    pub fn branch_points(&self, state_bytes: f64) -> usize {
        (self.memory_bytes / (state_bytes + BYTES_PER_BRANCH_POINT)) as usize
    }

    /// The memory limit in bytes.
    pub fn memory_bytes(&self) -> f64 {
        self.memory_bytes
    }
}

/// Refuses `units` (the value of config key `key`) before a model of that many units is built:
/// each unit has at least one coordinate, kept [`STATE_COPIES`] times.
pub fn check_units(
    budget: &Budget,
    config: &Config,
    units: Option<usize>,
    key: &str,
) -> Result<(), ConfigError> {
    let Some(units) = units else {
        return Ok(());
    };
    budget.check(
        config,
        key,
        units,
        Resource::Memory,
        units as f64 * 8.0 * STATE_COPIES,
        &format!("the states of {units} units"),
        "lower `units`",
    )
}

/// Refuses `section` (at config key `key`) when what it would hold or write is over the
/// limits: the model's state, a simulation's samples (held, or streamed to disk), a scan's
/// grid, a continuation's branch points.
pub fn check_section(
    budget: &Budget,
    config: &Config,
    section: &AnalysisSection,
    key: &str,
    model: &dyn Model,
) -> Result<(), ConfigError> {
    let n = model.dimension() as f64;
    let state = 8.0 * n;
    let units_key = match section.units() {
        Some(_) => format!("{key}.units"),
        None => "model.units".to_string(),
    };
    budget.check(
        config,
        &units_key,
        model.layout().units,
        Resource::Memory,
        state * STATE_COPIES,
        &format!("the working states of a model of dimension {n}"),
        "lower `units` or the model's size options",
    )?;
    match section {
        AnalysisSection::Simulate(s) => {
            let Some(samples) = super::simulate::expected_samples(s) else {
                return Ok(());
            };
            let (sample_key, value) = match s.sample_every {
                Some(k) => (format!("{key}.sample_every"), k.to_string()),
                None => (
                    format!("{key}.samples"),
                    s.samples
                        .unwrap_or(super::simulate::DEFAULT_SAMPLES)
                        .to_string(),
                ),
            };
            let lower = "lower `samples` (or raise `sample_every`)";
            budget.check(
                config,
                &sample_key,
                &value,
                Resource::Memory,
                8.0 * samples,
                &format!("the times of {samples:.0} samples"),
                lower,
            )?;
            let trajectory = samples * state;
            let what = format!("a trajectory of {samples:.0} samples of dimension {n}");
            budget.check(
                config,
                &sample_key,
                &value,
                Resource::Disk,
                trajectory,
                &what,
                lower,
            )?;
            if !super::simulate::streams(s, model.dimension()) {
                budget.check(
                    config,
                    &sample_key,
                    &value,
                    Resource::Memory,
                    trajectory,
                    &what,
                    "stream it to disk (`stream = true`), lower `samples`",
                )?;
            }
        }
        AnalysisSection::Scan(s) => {
            let points = s.x.points as f64 * s.y.points as f64;
            budget.check(
                config,
                &format!("{key}.x.points"),
                s.x.points,
                Resource::Memory,
                points * (state + BYTES_PER_GRID_POINT),
                &format!("a grid of {} x {} points", s.x.points, s.y.points),
                "lower `x.points` or `y.points`",
            )?;
        }
        AnalysisSection::Continuation(s) => {
            // Both directions, each up to `max_points` (the continuation's default when unset).
            let per_direction = s.max_points.unwrap_or(
                crate::continuation::Continuation::within(s.range[0], s.range[1]).max_points,
            );
            let points = 2.0 * per_direction as f64;
            budget.check(
                config,
                &format!("{key}.max_points"),
                per_direction,
                Resource::Memory,
                points * (state + BYTES_PER_BRANCH_POINT),
                &format!("a branch of {points:.0} points"),
                "lower `max_points`",
            )?;
        }
        _ => {}
    }
    Ok(())
}

/// A byte count for people: `8.0 TB`, `512 MB`, in powers of 1000.
pub fn human(bytes: f64) -> String {
    const UNITS: [&str; 7] = ["bytes", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut value = bytes;
    let mut unit = 0;
    while value >= 1000.0 && unit + 1 < UNITS.len() {
        value /= 1000.0;
        unit += 1;
    }
    if unit == 0 {
        format!("{value:.0} bytes")
    } else if value < 10.0 {
        format!("{value:.1} {}", UNITS[unit])
    } else {
        format!("{value:.0} {}", UNITS[unit])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_estimate_over_a_limit_is_refused_with_the_size_and_the_way_out() {
        let config = Config::parse(
            "[model]\nplugin = \"stuart-landau\"\nunits = 4\n[limits]\nmemory_gb = 2\n\
             [[analysis]]\nkind = \"simulate\"\nt_end = 1\nsamples = 10\n\
             initial = { kind = \"sync\" }\n",
            std::path::Path::new("run.toml"),
        )
        .unwrap();
        let budget = Budget::of(&config);
        let check = |bytes: f64, resource| {
            budget.check(
                &config,
                "analysis[0].samples",
                10,
                resource,
                bytes,
                "the samples",
                "lower `samples`",
            )
        };
        assert!(check(2e9, Resource::Memory).is_ok());
        let message = check(2.1e9, Resource::Memory).unwrap_err().to_string();
        assert_eq!(
            message,
            "run.toml:9:11: `analysis[0].samples` = 10: the samples would take 2.1 GB of \
             memory, over the limit of 2.0 GB (`[limits] memory_gb`): lower `samples`, or \
             raise the limit"
        );
        // Disk keeps its default, 100 GB.
        assert!(check(1e11, Resource::Disk).is_ok());
        assert!(check(1.01e11, Resource::Disk).is_err());
    }

    #[test]
    fn sizes_read_in_powers_of_a_thousand() {
        assert_eq!(human(512.0), "512 bytes");
        assert_eq!(human(8e12), "8.0 TB");
        assert_eq!(human(2.56e8), "256 MB");
        assert_eq!(human(1e9), "1.0 GB");
        assert_eq!(human(3e30), "3000000000000 EB");
    }
}
