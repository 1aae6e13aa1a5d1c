//! A model at one point in parameter space.

use super::{FieldError, Model, ModelError, Parameters};

/// A model together with values for its parameters: the usual thing to simulate or analyse.
///
/// ```
/// # use clusterfold_framework::model::*;
/// # fn demo<M: Model>(model: M) -> Result<(), ModelError> {
/// let system = System::new(model).with("c2", 2.0)?.with("beta", -2.0)?;
/// # Ok(()) }
/// ```
#[derive(Debug, Clone)]
pub struct System<M> {
    /// The model.
    pub model: M,
    /// Its parameter values.
    pub parameters: Parameters,
}

impl<M: Model> System<M> {
    /// The model at its default parameters.
    pub fn new(model: M) -> Self {
        let parameters = Parameters::defaults(model.parameters());
        Self { model, parameters }
    }

    /// Sets one parameter by name; unknown names and non-finite values are errors.
    pub fn with(mut self, name: &str, value: f64) -> Result<Self, ModelError> {
        self.parameters.set(name, value)?;
        Ok(self)
    }

    /// f(x) at the current parameters.
    pub fn eval(&self, x: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
        self.model.eval(x, self.parameters.values(), dx)
    }

    /// State dimension.
    pub fn dimension(&self) -> usize {
        self.model.dimension()
    }
}
