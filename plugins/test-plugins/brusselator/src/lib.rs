//! The mean-coupled Brusselator ensemble
//! ([`Brusselator`], a framework test
//! model) as a plugin library: `[model] path = ".../libclusterfold_brusselator_plugin.so"`,
//! `units = N`. The periodic-orbit benchmark against AUTO-07p (`benches/peers/orbits_vs_auto.py`)
//! runs it through the CLI; the statically linked model is the reference it is checked against.

use clusterfold_framework::model::{Model, ModelError, ParameterSpec, VectorField};
use clusterfold_framework::plugin::{BuiltinModel, ModelSpec};
use clusterfold_framework::testing::models::Brusselator;

fn parameters() -> Vec<ParameterSpec> {
    Brusselator::new(1).parameters().to_vec()
}

fn create(spec: &ModelSpec) -> Result<Box<dyn Model>, ModelError> {
    spec.reject_options_except(&[])?;
    Ok(Box::new(Brusselator::new(spec.required_units()?)))
}

clusterfold_framework::export_plugin!(BuiltinModel {
    name: "brusselator",
    version: env!("CARGO_PKG_VERSION"),
    description:
        "mean-coupled Brusselator ensemble: x_k' = a - (b + 1) x_k + x_k^2 y_k + kx (<x> - x_k), \
                  y_k' = b x_k - x_k^2 y_k + ky (<y> - y_k); needs `units`",
    parameters,
    create,
});
