//! Models: vector fields with named parameters, their symmetry and metadata.
//!
//! A [`VectorField`] states the mathematics x' = f(x; p). A [`Model`] adds what the
//! framework derives everything else from: the state layout, the declared
//! [`SymmetryGroup`]. A field may also expose structure that
//! algorithms exploit: [`MeanField`] (mean-coupled units: weighted cluster reduction, fused
//! integrators) and [`SemilinearField`] (a diagonal linear part: exponential integrators).
//! A [`System`] is a model at one point in parameter space, the form most callers hold.

mod domain;
mod ensemble;
mod finite;
pub mod finite_difference;
mod layout;
mod parameters;
mod semilinear;
mod system;
mod vector_field;

pub use domain::Domain;
pub use ensemble::MeanField;
pub use finite::first_non_finite;
pub use layout::StateLayout;
pub use parameters::{ParameterSpec, Parameters};
pub use semilinear::SemilinearField;
pub use system::System;
pub use vector_field::VectorField;

use std::borrow::Cow;

use crate::symmetry::SymmetryGroup;

/// Descriptive metadata of a model.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelInfo {
    /// Registry name, e.g. `"stuart-landau"`.
    pub name: String,
    /// Version of the model implementation (the plugin crate's version).
    pub version: String,
    /// One paragraph for `clusterfold models`.
    pub description: String,
}

/// A vector field together with its state layout and symmetry: everything an analysis needs.
pub trait Model: VectorField {
    /// Name, version and description.
    fn info(&self) -> &ModelInfo;

    /// How the state vector splits into units and complex coordinates.
    fn layout(&self) -> &StateLayout;

    /// The group the field is equivariant under: f(g x) = g f(x) for every g.
    fn symmetry(&self) -> &SymmetryGroup;

    /// Cluster states this model knows by name (`state = "sync"` in a config), with a line
    /// describing each.
    fn named_states(&self) -> Vec<(String, String)> {
        Vec::new()
    }

    /// The cluster state called `name` at parameters `p`, as a partition and a guess (exact
    /// where the model knows the closed form).
    fn named_state(&self, name: &str, p: &[f64]) -> Result<ClusterGuess, ModelError> {
        let _ = p;
        Err(ModelError::UnknownState {
            name: name.to_string(),
            known: self.named_states().into_iter().map(|(n, _)| n).collect(),
        })
    }

    /// Closed-form conditions g(p) = 0 this model knows (bifurcation curves), with a line
    /// describing each; plots draw their zero sets.
    fn analytic_conditions(&self) -> Vec<(String, String)> {
        Vec::new()
    }

    /// g(p) of the condition called `name`, `None` when unknown.
    fn analytic_condition(&self, name: &str, p: &[f64]) -> Option<f64> {
        let _ = (name, p);
        None
    }

    /// The spatial grid whose points are the units, for a discretised field; `None` (the
    /// default) for an ensemble.
    fn domain(&self) -> Option<Domain> {
        None
    }

    /// Named scalar functions of the state this model defines (observables: a total
    /// population, an energy, an order parameter), with a line describing each. A
    /// continuation can stop where one reaches a value (`stop_at = [{ observable = "..." }]`).
    fn observables(&self) -> Vec<(String, String)> {
        Vec::new()
    }

    /// The observable `name` at the full state `x` (n values) and parameters `p`; `None` when
    /// the model has no such observable or it is undefined at `x`.
    fn observable(&self, name: &str, x: &[f64], p: &[f64]) -> Option<f64> {
        let _ = (name, x, p);
        None
    }
}

/// A cluster state as a model describes it: which units cluster, one unit state per cluster,
/// and the rotation frequency when known.
#[derive(Debug, Clone, PartialEq)]
pub struct ClusterGuess {
    /// Cluster sizes.
    pub partition: crate::symmetry::Partition,
    /// One unit state per cluster, k d numbers.
    pub clusters: Vec<f64>,
    /// Rotation frequency of a relative equilibrium, when known.
    pub frequency: Option<f64>,
}

impl<M: Model + ?Sized> Model for Box<M> {
    fn info(&self) -> &ModelInfo {
        (**self).info()
    }
    fn layout(&self) -> &StateLayout {
        (**self).layout()
    }
    fn symmetry(&self) -> &SymmetryGroup {
        (**self).symmetry()
    }
    fn named_states(&self) -> Vec<(String, String)> {
        (**self).named_states()
    }
    fn named_state(&self, name: &str, p: &[f64]) -> Result<ClusterGuess, ModelError> {
        (**self).named_state(name, p)
    }
    fn analytic_conditions(&self) -> Vec<(String, String)> {
        (**self).analytic_conditions()
    }
    fn analytic_condition(&self, name: &str, p: &[f64]) -> Option<f64> {
        (**self).analytic_condition(name, p)
    }
    fn domain(&self) -> Option<Domain> {
        (**self).domain()
    }
    fn observables(&self) -> Vec<(String, String)> {
        (**self).observables()
    }
    fn observable(&self, name: &str, x: &[f64], p: &[f64]) -> Option<f64> {
        (**self).observable(name, x, p)
    }
}

/// A failed evaluation of a field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FieldError {
    /// The state lies outside the field's domain (for example R_k = 0 in polar coordinates).
    #[error("state outside the domain of the field: {0}")]
    Domain(String),
    /// A dynamically loaded plugin reported an error from one of its calls.
    #[error("plugin `{plugin}` failed in `{call}`: {message}")]
    Plugin {
        /// The plugin's model name.
        plugin: String,
        /// The ABI call, e.g. `rhs`.
        call: &'static str,
        /// The plugin's own message.
        message: String,
    },
    /// A dynamically loaded plugin panicked; the panic was caught at the ABI boundary.
    #[error("plugin `{plugin}` panicked in `{call}`: {message}")]
    Panic {
        /// The plugin's model name.
        plugin: String,
        /// The ABI call, e.g. `rhs`.
        call: &'static str,
        /// The panic payload, when it was a string.
        message: String,
    },
    /// A plugin returned NaN or infinity.
    #[error(
        "plugin `{plugin}` returned a non-finite value from `{call}` at component {component}"
    )]
    NonFiniteOutput {
        /// The plugin's model name.
        plugin: String,
        /// The ABI call, e.g. `rhs`.
        call: &'static str,
        /// Index of the first non-finite output.
        component: usize,
    },
}

/// A model could not be built or configured.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A parameter name the model does not declare.
    #[error("unknown parameter `{name}` (this model has: {})", known.join(", "))]
    UnknownParameter {
        /// The name asked for.
        name: String,
        /// The names the model declares.
        known: Vec<String>,
    },
    /// A parameter value that is NaN or infinite.
    #[error("parameter `{name}` must be finite, got {value}")]
    NonFiniteParameter {
        /// The parameter.
        name: String,
        /// The value given.
        value: f64,
    },
    /// A model option (a key of `[model.options]`, or `units`) that is missing or invalid.
    #[error("model option `{key}`: {message}")]
    InvalidOption {
        /// The option's key.
        key: String,
        /// What is wrong with it.
        message: String,
    },
    /// A state name the model does not know.
    #[error("unknown state `{name}` (this model knows: {})", if known.is_empty() { "none".to_string() } else { known.join(", ") })]
    UnknownState {
        /// The name asked for.
        name: String,
        /// The names it knows.
        known: Vec<String>,
    },
    /// A named state that does not exist at these parameters.
    #[error("state `{name}` does not exist here: {reason}")]
    StateDoesNotExist {
        /// The state.
        name: Cow<'static, str>,
        /// Why not.
        reason: Cow<'static, str>,
    },
    /// A dynamically loaded plugin could not create its model.
    #[error("plugin `{plugin}`: {message}")]
    Plugin {
        /// The plugin's name.
        plugin: String,
        /// Its message.
        message: String,
    },
    /// No model of that name in the registry.
    #[error("no model named `{name}` (available: {})", available.join(", "))]
    UnknownModel {
        /// The name asked for.
        name: String,
        /// Registered names.
        available: Vec<String>,
    },
}
