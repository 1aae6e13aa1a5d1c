//! Factories of models by name.

use crate::model::{Model, ModelError, ParameterSpec};

/// What a config says about the model besides its name and parameters.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ModelSpec {
    /// `[model] units`, the ensemble size N, if given.
    pub units: Option<usize>,
    /// `[model.options]`, model-specific keys; a model rejects keys it does not know.
    pub options: toml::Table,
}

impl ModelSpec {
    /// The ensemble size, or an error naming the key when it is missing.
    pub fn required_units(&self) -> Result<usize, ModelError> {
        match self.units {
            Some(n) if n >= 1 => Ok(n),
            Some(n) => Err(ModelError::InvalidOption {
                key: "units".into(),
                message: format!("need at least one unit, got {n}"),
            }),
            None => Err(ModelError::InvalidOption {
                key: "units".into(),
                message: "this model is an ensemble: set `units` to the number of units N".into(),
            }),
        }
    }

    /// The integer option `key`, `default` when absent, refused below `minimum` or above
    /// `maximum`.
    pub fn integer_option(
        &self,
        key: &str,
        default: usize,
        minimum: usize,
        maximum: usize,
    ) -> Result<usize, ModelError> {
        let invalid = |message: String| ModelError::InvalidOption {
            key: format!("options.{key}"),
            message,
        };
        let value = match self.options.get(key) {
            None => return Ok(default),
            Some(toml::Value::Integer(v)) => *v,
            Some(other) => return Err(invalid(format!("expected an integer, got {other}"))),
        };
        usize::try_from(value)
            .ok()
            .filter(|v| (minimum..=maximum).contains(v))
            .ok_or_else(|| invalid(format!("must be from {minimum} to {maximum}, got {value}")))
    }

    /// The real option `key` (an integer is accepted as a real), `default` when absent,
    /// refused unless finite and positive.
    pub fn positive_option(&self, key: &str, default: f64) -> Result<f64, ModelError> {
        let invalid = |message: String| ModelError::InvalidOption {
            key: format!("options.{key}"),
            message,
        };
        let value = match self.options.get(key) {
            None => return Ok(default),
            Some(toml::Value::Float(v)) => *v,
            Some(toml::Value::Integer(v)) => *v as f64,
            Some(other) => return Err(invalid(format!("expected a number, got {other}"))),
        };
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else {
            Err(invalid(format!("must be positive and finite, got {value}")))
        }
    }

    /// The string option `key`, one of `allowed` (the first is the default).
    pub fn choice_option<'a>(&self, key: &str, allowed: &[&'a str]) -> Result<&'a str, ModelError> {
        let invalid = |message: String| ModelError::InvalidOption {
            key: format!("options.{key}"),
            message,
        };
        match self.options.get(key) {
            None => Ok(allowed[0]),
            Some(toml::Value::String(v)) => allowed
                .iter()
                .find(|a| **a == v.as_str())
                .copied()
                .ok_or_else(|| invalid(format!("`{v}` is not one of: {}", allowed.join(", ")))),
            Some(other) => Err(invalid(format!("expected a string, got {other}"))),
        }
    }

    /// Fails on any option key the model does not take.
    pub fn reject_options_except(&self, known: &[&str]) -> Result<(), ModelError> {
        match self.options.keys().find(|k| !known.contains(&k.as_str())) {
            Some(key) => Err(ModelError::InvalidOption {
                key: format!("options.{key}"),
                message: if known.is_empty() {
                    "this model takes no options".into()
                } else {
                    format!("unknown option; this model takes: {}", known.join(", "))
                },
            }),
            None => Ok(()),
        }
    }
}

/// Creates models of one kind.
pub trait ModelFactory: Send + Sync {
    /// The registry name, e.g. `"stuart-landau"`.
    fn name(&self) -> &str;
    /// One paragraph for `clusterfold models`.
    fn description(&self) -> &str;
    /// The parameters, with their defaults, of a model built with default options: what
    /// `clusterfold models` lists. A factory may choose a model's parameters from its options
    /// (one library holding a family of related models); the created model's
    /// [`parameters`](crate::model::VectorField::parameters) are what runs use.
    fn parameters(&self) -> Vec<ParameterSpec>;
    /// A model as the config describes it.
    fn create(&self, spec: &ModelSpec) -> Result<Box<dyn Model>, ModelError>;
}

/// A factory made of plain functions: what a statically linked plugin registers.
#[derive(Debug, Clone, Copy)]
pub struct BuiltinModel {
    /// Registry name.
    pub name: &'static str,
    /// Version of the model implementation (the plugin crate's `CARGO_PKG_VERSION`).
    pub version: &'static str,
    /// Description.
    pub description: &'static str,
    /// The parameters of a model built with default options (for listing).
    pub parameters: fn() -> Vec<ParameterSpec>,
    /// The constructor.
    pub create: fn(&ModelSpec) -> Result<Box<dyn Model>, ModelError>,
}

impl ModelFactory for BuiltinModel {
    fn name(&self) -> &str {
        self.name
    }
    fn description(&self) -> &str {
        self.description
    }
    fn parameters(&self) -> Vec<ParameterSpec> {
        (self.parameters)()
    }
    fn create(&self, spec: &ModelSpec) -> Result<Box<dyn Model>, ModelError> {
        (self.create)(spec)
    }
}

/// The models available to a run, by name.
#[derive(Default)]
pub struct Registry {
    factories: Vec<Box<dyn ModelFactory>>,
}

impl Registry {
    /// An empty registry.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a factory (a later one with the same name replaces the earlier).
    pub fn register(&mut self, factory: impl ModelFactory + 'static) {
        self.factories.retain(|f| f.name() != factory.name());
        self.factories.push(Box::new(factory));
    }

    /// The factory of `name`.
    pub fn get(&self, name: &str) -> Result<&dyn ModelFactory, ModelError> {
        self.factories
            .iter()
            .find(|f| f.name() == name)
            .map(|f| f.as_ref())
            .ok_or_else(|| ModelError::UnknownModel {
                name: name.to_string(),
                available: self.names(),
            })
    }

    /// Registered names, in registration order.
    pub fn names(&self) -> Vec<String> {
        self.factories
            .iter()
            .map(|f| f.name().to_string())
            .collect()
    }

    /// All factories.
    pub fn iter(&self) -> impl Iterator<Item = &dyn ModelFactory> {
        self.factories.iter().map(|f| f.as_ref())
    }
}
