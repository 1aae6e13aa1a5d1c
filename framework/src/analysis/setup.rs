//! Building the model of a config through the registry, with located errors.

use crate::config::{Config, ConfigError};
use crate::model::{Model, ModelError, Parameters};
use crate::plugin::{ModelSpec, Registry};

/// The model of `[model]` and its parameter values.
pub fn build_model(
    config: &Config,
    registry: &Registry,
) -> Result<(Box<dyn Model>, Parameters), ConfigError> {
    let section = &config.model;
    let located = |error: ModelError| -> ConfigError {
        let source = &config.source;
        match &error {
            ModelError::UnknownParameter { name, .. }
            | ModelError::NonFiniteParameter { name, .. } => {
                let key = format!("model.parameters.{name}");
                let value = section
                    .parameters
                    .get(name)
                    .map_or("(missing)".to_string(), |v| v.to_string());
                source.invalid(&key, value, error.to_string())
            }
            ModelError::InvalidOption { key, message } => {
                let path = format!("model.{key}");
                let value = if key == "units" {
                    section
                        .units
                        .map_or("(missing)".to_string(), |n| n.to_string())
                } else {
                    key.strip_prefix("options.")
                        .and_then(|k| section.options.get(k))
                        .map_or("(missing)".to_string(), |v| v.to_string())
                };
                source.invalid(&path, value, message.clone())
            }
            ModelError::UnknownModel { name, .. } => {
                source.invalid("model.plugin", format!("\"{name}\""), error.to_string())
            }
        }
    };
    let model = match (&section.plugin, &section.path) {
        (Some(name), _) => {
            let factory = registry.get(name).map_err(located)?;
            let spec = ModelSpec {
                units: section.units,
                options: section.options.clone(),
            };
            factory.create(&spec).map_err(located)?
        }
        (None, Some(path)) => {
            return Err(config.source.invalid(
                "model.path",
                format!("\"{}\"", path.display()),
                "loading model plugins from shared libraries is not available in this build; use a built-in `plugin`",
            ))
        }
        (None, None) => unreachable!("validated: a model names a plugin or a path"),
    };
    let mut parameters = Parameters::defaults(model.parameters());
    for (name, &value) in &section.parameters {
        parameters.set(name, value).map_err(located)?;
    }
    Ok((model, parameters))
}
