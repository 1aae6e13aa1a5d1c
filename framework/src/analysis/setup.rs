//! Building the model of a config through the registry, with located errors.

use crate::config::{Config, ConfigError};
use crate::model::{Model, ModelError, Parameters};
use crate::plugin::{DynamicPlugin, ModelFactory, ModelSpec, Registry};

/// The model of `[model]` and its parameter values.
pub fn build_model(
    config: &Config,
    registry: &Registry,
) -> Result<(Box<dyn Model>, Parameters), ConfigError> {
    build_model_with_units(config, registry, config.model.units, "model.units")
}

/// The model of `[model]` with `units` in place of `[model] units` (an analysis' own
/// `units`, whose key path `units_key` names it in errors).
pub fn build_model_with_units(
    config: &Config,
    registry: &Registry,
    units: Option<usize>,
    units_key: &str,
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
                let path = if key == "units" {
                    units_key.to_string()
                } else {
                    format!("model.{key}")
                };
                let value = if key == "units" {
                    units.map_or("(missing)".to_string(), |n| n.to_string())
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
            ModelError::UnknownState { .. } | ModelError::StateDoesNotExist { .. } => {
                source.invalid("model", "(model)", error.to_string())
            }
            ModelError::Plugin { .. } => {
                let key = if section.path.is_some() {
                    "model.path"
                } else {
                    "model.plugin"
                };
                let value = section
                    .path
                    .as_ref()
                    .map(|p| format!("\"{}\"", p.display()))
                    .or_else(|| section.plugin.as_ref().map(|n| format!("\"{n}\"")))
                    .unwrap_or_default();
                source.invalid(key, value, error.to_string())
            }
        }
    };
    let spec = ModelSpec {
        units,
        options: section.options.clone(),
    };
    let model = match (&section.plugin, &section.path) {
        (Some(name), _) => registry
            .get(name)
            .map_err(located)?
            .create(&spec)
            .map_err(located)?,
        (None, Some(path)) => {
            let plugin = DynamicPlugin::load(&config.resolve(path)).map_err(|e| {
                config.source.invalid(
                    "model.path",
                    format!("\"{}\"", path.display()),
                    e.to_string(),
                )
            })?;
            plugin.create(&spec).map_err(located)?
        }
        (None, None) => unreachable!("validated: a model names a plugin or a path"),
    };
    let mut parameters = Parameters::defaults(model.parameters());
    for (name, &value) in &section.parameters {
        parameters.set(name, value).map_err(located)?;
    }
    Ok((model, parameters))
}
