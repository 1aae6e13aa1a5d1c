//! `clusterfold._native`: the Rust side of the Python package (`pysrc/clusterfold`).
//!
//! A thin layer: runs of TOML configs through the same runner as the CLI, and models of the
//! built-in registry (or of a plugin library) with their field, Jacobian, cluster states,
//! stability and branches. Results cross as NumPy arrays, or as the JSON the framework's own
//! serde types write (a cluster state, its stability, a branch), which the Python side turns
//! into dicts and arrays. Errors become `clusterfold.ClusterfoldError` carrying the message
//! the CLI prints.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyKeyboardInterrupt};
use pyo3::prelude::*;

use clusterfold::framework::analysis::{self, Interrupt, RunOptions, RunStatus};
use clusterfold::framework::config::{Config, Override};
use clusterfold::framework::continuation::{continue_branch, ClusterBranchProblem, Continuation};
use clusterfold::framework::equilibria::{ClusterState, Newton};
use clusterfold::framework::model::{Model, Parameters};
use clusterfold::framework::nalgebra::DMatrix;
use clusterfold::framework::plugin::{DynamicPlugin, ModelFactory, ModelSpec, Registry};
use clusterfold::framework::reduce::ClusterField;
use clusterfold::framework::symmetry::Partition;

create_exception!(
    clusterfold,
    ClusterfoldError,
    PyException,
    "A config, model or computation clusterfold refused, with the message the CLI prints."
);

/// An error and its causes as the CLI prints them, `outer: inner: innermost`, leaving out a
/// cause whose text the message already holds (a transparent wrapper's).
pub fn error_message(error: &dyn std::error::Error) -> String {
    let mut message = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        let text = cause.to_string();
        if !message.contains(&text) {
            message.push_str(": ");
            message.push_str(&text);
        }
        source = cause.source();
    }
    message
}

/// `error` as a `ClusterfoldError` with its [`error_message`].
fn refused(error: &dyn std::error::Error) -> PyErr {
    ClusterfoldError::new_err(error_message(error))
}

/// Runs every analysis of the config `text` (read from, or standing for, the file `file`,
/// which names it in errors and anchors its relative paths) into the directory `out`, as
/// `clusterfold run` does. Returns one dict per analysis: name, kind, status, summary and
/// directory. Ctrl-C stops the run as it stops the CLI (the running analysis writes what it
/// has, marked interrupted) and then raises KeyboardInterrupt.
#[pyfunction]
#[pyo3(signature = (text, file, out, overrides = Vec::new(), resume = false, progress = false))]
fn run(
    py: Python<'_>,
    text: &str,
    file: &str,
    out: &str,
    overrides: Vec<String>,
    resume: bool,
    progress: bool,
) -> PyResult<Vec<Py<PyAny>>> {
    let overrides = overrides
        .iter()
        .map(|o| Override::parse(o))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| refused(&e))?;
    let config =
        Config::parse_with_overrides(text, Path::new(file), &overrides).map_err(|e| refused(&e))?;
    let registry = clusterfold::builtin_registry();
    let options = RunOptions {
        show_progress: progress,
        resume,
        ..RunOptions::for_config(&config, PathBuf::from(out))
    };
    let interrupt = Interrupt::new();
    let mut signalled = false;
    // The run goes on in a thread of its own, without the interpreter; this one watches for
    // Ctrl-C (Python's handler only records it) and hands it to the run as an interrupt.
    let reports = std::thread::scope(|scope| {
        let running =
            scope.spawn(|| analysis::run(&config, &registry, &options, &interrupt, &mut |_| {}));
        while !running.is_finished() {
            py.detach(|| std::thread::sleep(std::time::Duration::from_millis(50)));
            if !signalled && py.check_signals().is_err() {
                signalled = true;
                interrupt.request();
            }
        }
        running.join()
    })
    .map_err(|_| ClusterfoldError::new_err("the run panicked"))?
    .map_err(|e| refused(&e))?;
    if signalled {
        return Err(PyKeyboardInterrupt::new_err(
            "interrupted: the running analysis saved what it had computed",
        ));
    }
    reports
        .iter()
        .map(|report| {
            let status = match report.status {
                RunStatus::Completed => "completed",
                RunStatus::Interrupted => "interrupted",
                RunStatus::Failed => "failed",
            };
            let dict = pyo3::types::PyDict::new(py);
            dict.set_item("name", &report.name)?;
            dict.set_item("kind", report.kind)?;
            dict.set_item("status", status)?;
            dict.set_item("summary", &report.summary)?;
            dict.set_item("directory", report.directory.display().to_string())?;
            Ok(dict.into_any().unbind())
        })
        .collect()
}

/// Plugin libraries loaded so far, by path: a library is loaded once per process.
static PLUGINS: Mutex<Vec<(PathBuf, &'static DynamicPlugin)>> = Mutex::new(Vec::new());

/// The plugin library at `path`, loaded on first use.
fn plugin(path: &Path) -> PyResult<&'static DynamicPlugin> {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut loaded = PLUGINS.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, plugin)) = loaded.iter().find(|(p, _)| *p == absolute) {
        return Ok(plugin);
    }
    let plugin: &'static DynamicPlugin = Box::leak(Box::new(
        DynamicPlugin::load(&absolute).map_err(|e| refused(&e))?,
    ));
    loaded.push((absolute, plugin));
    Ok(plugin)
}

/// A model built in (by name) or from a plugin library, with its parameter values.
#[pyclass(name = "NativeModel", module = "clusterfold._native")]
struct NativeModel {
    model: Box<dyn Model>,
    parameters: Parameters,
}

impl NativeModel {
    /// A state of the model's dimension from `x`, or an error naming both lengths.
    fn state<'a>(&self, x: &'a PyReadonlyArray1<'_, f64>, what: &str) -> PyResult<&'a [f64]> {
        let x = x
            .as_slice()
            .map_err(|_| ClusterfoldError::new_err(format!("{what} must be contiguous")))?;
        let n = self.model.dimension();
        if x.len() != n {
            return Err(ClusterfoldError::new_err(format!(
                "{what} has {} values; the model's dimension is {n}",
                x.len()
            )));
        }
        Ok(x)
    }

    fn index(&self, parameter: &str) -> PyResult<usize> {
        self.parameters.index_of(parameter).map_err(|e| refused(&e))
    }
}

#[pymethods]
impl NativeModel {
    /// Builds model `name` of the built-in registry (`stuart-landau`, `ginzburg-landau`), or
    /// the model of the plugin library at `plugin`, with `units` units, model options given
    /// as TOML text (`[model.options]`'s body) and parameter values by name (the others keep
    /// their defaults).
    #[new]
    #[pyo3(signature = (name = None, plugin = None, units = None, options = "", parameters = Vec::new()))]
    fn new(
        name: Option<&str>,
        plugin: Option<&str>,
        units: Option<usize>,
        options: &str,
        parameters: Vec<(String, f64)>,
    ) -> PyResult<Self> {
        let options: toml::Table = toml::from_str(options)
            .map_err(|e| ClusterfoldError::new_err(format!("model options: {e}")))?;
        let spec = ModelSpec { units, options };
        let model = match (name, plugin) {
            (_, Some(path)) => self::plugin(Path::new(path))?.create(&spec),
            (Some(name), None) => {
                let registry = clusterfold::builtin_registry();
                let factory = registry.get(name).map_err(|e| refused(&e))?;
                factory.create(&spec)
            }
            (None, None) => {
                return Err(ClusterfoldError::new_err(
                    "a model needs a name (a built-in model) or a plugin (a library path)",
                ))
            }
        }
        .map_err(|e| refused(&e))?;
        let mut values = Parameters::defaults(model.parameters());
        for (key, value) in &parameters {
            values.set(key, *value).map_err(|e| refused(&e))?;
        }
        Ok(Self {
            model,
            parameters: values,
        })
    }

    /// The model's registry name.
    #[getter]
    fn name(&self) -> String {
        self.model.info().name.clone()
    }

    /// n, the length of a state.
    #[getter]
    fn dimension(&self) -> usize {
        self.model.dimension()
    }

    /// (units, coordinates per unit, component names).
    #[getter]
    fn layout(&self) -> (usize, usize, Vec<String>) {
        let layout = self.model.layout();
        (
            layout.units,
            layout.unit_dimension,
            layout.component_names.clone(),
        )
    }

    /// The parameters in order, with their values.
    #[getter]
    fn parameters(&self) -> Vec<(String, f64)> {
        self.parameters
            .iter()
            .map(|(name, value)| (name.to_string(), value))
            .collect()
    }

    /// Sets parameter `name` to `value`.
    fn set_parameter(&mut self, name: &str, value: f64) -> PyResult<()> {
        self.parameters.set(name, value).map_err(|e| refused(&e))
    }

    /// The named states the model can guess (name, description).
    fn named_states(&self) -> Vec<(String, String)> {
        self.model.named_states()
    }

    /// f(x; p) at the current parameters.
    fn eval<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = self.state(&x, "the state")?;
        let mut dx = vec![0.0; x.len()];
        self.model
            .eval(x, self.parameters.values(), &mut dx)
            .map_err(|e| refused(&e))?;
        Ok(dx.into_pyarray(py))
    }

    /// The Jacobian df/dx at x (n x n; the model's analytic one where it has one).
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let x = self.state(&x, "the state")?;
        let n = x.len();
        let mut jacobian = DMatrix::zeros(n, n);
        self.model
            .jacobian(x, self.parameters.values(), &mut jacobian)
            .map_err(|e| refused(&e))?;
        let rows: Vec<Vec<f64>> = (0..n)
            .map(|i| jacobian.row(i).iter().copied().collect())
            .collect();
        PyArray2::from_vec2(py, &rows).map_err(|e| ClusterfoldError::new_err(e.to_string()))
    }

    /// The model's guess of named state `name` (`sync`, `two-cluster`, ...) at the current
    /// parameters, as cluster-state JSON (not solved: residual 0).
    fn named_guess(&self, name: &str) -> PyResult<String> {
        let guess = self
            .model
            .named_state(name, self.parameters.values())
            .map_err(|e| refused(&e))?;
        let state = ClusterState {
            partition: guess.partition,
            clusters: guess.clusters,
            frequency: guess.frequency,
            residual: 0.0,
        };
        Ok(serde_json::to_string(&state).expect("a state serializes"))
    }

    /// Solves for the cluster state of cluster sizes `partition` near `guess` (one unit
    /// state per cluster) with rotation frequency `frequency` (a relative equilibrium) or
    /// none; returns the state as JSON.
    #[pyo3(signature = (partition, guess, frequency = None))]
    fn solve(
        &self,
        partition: Vec<usize>,
        guess: Vec<f64>,
        frequency: Option<f64>,
    ) -> PyResult<String> {
        let partition = Partition::new(&partition).map_err(|e| refused(&e))?;
        let state = ClusterState::solve(
            self.model.as_ref(),
            partition,
            &guess,
            frequency,
            self.parameters.values(),
            &Newton::default(),
        )
        .map_err(|e| refused(&e))?;
        Ok(serde_json::to_string(&state).expect("a state serializes"))
    }

    /// The full stability (system-orbit eigenvalues, integrity exponents, unstable counts) of
    /// the cluster state given as JSON, as JSON.
    fn stability(&self, state: &str) -> PyResult<String> {
        let state: ClusterState = serde_json::from_str(state)
            .map_err(|e| ClusterfoldError::new_err(format!("not a cluster state: {e}")))?;
        let field = ClusterField::new(self.model.as_ref(), state.partition.clone())
            .map_err(|e| refused(&e))?;
        let stability = state
            .stability(&field, self.parameters.values(), 1e-9)
            .map_err(|e| refused(&e))?;
        Ok(serde_json::to_string(&stability).expect("a stability serializes"))
    }

    /// The branch through the cluster state given as JSON (solved at the current parameters)
    /// in parameter `parameter` over `bounds`, leaving towards increasing values for
    /// `direction` > 0: points, special points and why it ended, as JSON.
    #[pyo3(signature = (state, parameter, bounds, direction = 1.0, step = None, max_step = None, max_points = None))]
    #[allow(clippy::too_many_arguments)]
    fn continue_branch(
        &self,
        py: Python<'_>,
        state: &str,
        parameter: &str,
        bounds: (f64, f64),
        direction: f64,
        step: Option<f64>,
        max_step: Option<f64>,
        max_points: Option<usize>,
    ) -> PyResult<String> {
        let state: ClusterState = serde_json::from_str(state)
            .map_err(|e| ClusterfoldError::new_err(format!("not a cluster state: {e}")))?;
        let index = self.index(parameter)?;
        let mut options = Continuation::within(bounds.0, bounds.1);
        options.step = step.unwrap_or(options.step);
        options.max_step = max_step.unwrap_or(options.max_step);
        options.max_points = max_points.unwrap_or(options.max_points);
        options.validate().map_err(|e| refused(&e))?;
        let field = ClusterField::new(self.model.as_ref(), state.partition.clone())
            .map_err(|e| refused(&e))?;
        let p = self.parameters.values().to_vec();
        let lambda = p[index];
        let branch = py.detach(|| {
            let mut problem = ClusterBranchProblem::new(field, index, p, &state.clusters);
            let z = problem.pack(&state, lambda);
            let mut along = vec![0.0; z.len()];
            along[z.len() - 1] = direction.signum();
            continue_branch(&mut problem, &z, &along, &options)
        });
        Ok(serde_json::to_string(&branch).expect("a branch serializes"))
    }
}

/// The version of the clusterfold crates this module was built from.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

/// Redraws the diagrams of the finished analysis in `directory` (or of every analysis in a
/// run's directory) from its saved files, as `clusterfold plot` does; returns the files
/// written.
#[pyfunction]
#[pyo3(signature = (directory, coordinate = None, format = "png", output = None, only = None))]
fn plot(
    py: Python<'_>,
    directory: &str,
    coordinate: Option<&str>,
    format: &str,
    output: Option<&str>,
    only: Option<&str>,
) -> PyResult<Vec<String>> {
    use clusterfold::framework::analysis::replot::{replot, Replot};
    use clusterfold::framework::output::plot::PlotFormat;
    let format = PlotFormat::parse(format).ok_or_else(|| {
        ClusterfoldError::new_err(format!(
            "format `{format}`: not a format plot writes (png, svg, pdf)"
        ))
    })?;
    let options = Replot {
        coordinate: coordinate
            .map(str::parse)
            .transpose()
            .map_err(|e| refused(&e))?,
        format,
        only: only.map(str::to_string),
        output: output.map(PathBuf::from),
    };
    let written = py
        .detach(|| replot(Path::new(directory), &options))
        .map_err(|e| refused(&e))?;
    Ok(written
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect())
}

/// The names of the built-in models.
#[pyfunction]
fn models() -> Vec<String> {
    let registry: Registry = clusterfold::builtin_registry();
    registry.names()
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ClusterfoldError", m.py().get_type::<ClusterfoldError>())?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add_function(wrap_pyfunction!(models, m)?)?;
    m.add_function(wrap_pyfunction!(plot, m)?)?;
    m.add_class::<NativeModel>()?;
    Ok(())
}
