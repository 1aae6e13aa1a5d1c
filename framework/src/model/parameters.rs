//! Named parameters of a vector field and a point in parameter space.

use super::ModelError;

/// Declaration of one parameter: its name, the value a new model starts from, and what it means.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterSpec {
    /// The name used in configs and by `Parameters::get` / `set`, e.g. `"c2"`.
    pub name: String,
    /// Value used when a config does not set the parameter.
    pub default: f64,
    /// One line for `clusterfold models` and the docs.
    pub description: String,
}

impl ParameterSpec {
    /// A parameter declaration.
    pub fn new(name: impl Into<String>, default: f64, description: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            default,
            description: description.into(),
        }
    }
}

/// Values for every parameter of one field, addressable by name.
///
/// The field itself never stores parameter values: every evaluation receives them as a slice
/// (`Parameters::values`), so one model can be shared by many threads at many parameter points.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameters {
    names: Vec<String>,
    values: Vec<f64>,
}

impl Parameters {
    /// The defaults of the given declarations.
    pub fn defaults(specs: &[ParameterSpec]) -> Self {
        Self {
            names: specs.iter().map(|s| s.name.clone()).collect(),
            values: specs.iter().map(|s| s.default).collect(),
        }
    }

    /// Position of `name` in the value slice.
    pub fn index_of(&self, name: &str) -> Result<usize, ModelError> {
        self.names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| ModelError::UnknownParameter {
                name: name.to_string(),
                known: self.names.clone(),
            })
    }

    /// The value of `name`.
    pub fn get(&self, name: &str) -> Result<f64, ModelError> {
        Ok(self.values[self.index_of(name)?])
    }

    /// Sets `name` to a finite `value`.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ModelError> {
        let index = self.index_of(name)?;
        if !value.is_finite() {
            return Err(ModelError::NonFiniteParameter {
                name: name.to_string(),
                value,
            });
        }
        self.values[index] = value;
        Ok(())
    }

    /// Builder form of [`Parameters::set`].
    pub fn with(mut self, name: &str, value: f64) -> Result<Self, ModelError> {
        self.set(name, value)?;
        Ok(self)
    }

    /// Parameter names, in declaration order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Parameter values, in declaration order: what `VectorField::eval` receives.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Mutable values, for algorithms that move through parameter space (continuation, scans).
    pub fn values_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }

    /// `(name, value)` pairs in declaration order.
    pub fn iter(&self) -> impl Iterator<Item = (&str, f64)> {
        self.names
            .iter()
            .map(String::as_str)
            .zip(self.values.iter().copied())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn specs() -> Vec<ParameterSpec> {
        vec![
            ParameterSpec::new("a", 1.0, "first"),
            ParameterSpec::new("b", -2.0, "second"),
        ]
    }

    #[test]
    fn get_and_set_by_name() {
        let p = Parameters::defaults(&specs()).with("b", 3.5).unwrap();
        assert_eq!(p.get("a").unwrap(), 1.0);
        assert_eq!(p.get("b").unwrap(), 3.5);
        assert_eq!(p.values(), &[1.0, 3.5]);
    }

    #[test]
    fn unknown_name_lists_the_known_ones() {
        let err = Parameters::defaults(&specs()).get("c").unwrap_err();
        assert_eq!(
            err.to_string(),
            "unknown parameter `c` (this model has: a, b)"
        );
    }

    #[test]
    fn non_finite_value_is_refused() {
        let err = Parameters::defaults(&specs())
            .with("a", f64::NAN)
            .unwrap_err();
        assert!(matches!(err, ModelError::NonFiniteParameter { .. }));
    }
}
