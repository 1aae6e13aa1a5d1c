//! A family of one-unit normal forms in one plugin library, for the ABI's test that a model's
//! parameters may depend on its options.
//!
//! `[model.options] form` picks the normal form (`"transcritical"`, the default,
//! `"pitchfork"`, `"fold-beside-pitchfork"`, `"isola"`, `"isolated-point"`,
//! `"tilted-transcritical"`, `"joined-pitchforks"`, `"hopf"`, `"subcritical-hopf"`, `"torus"`,
//! `"cycle-branch-point"`, `"domain-end"`; see
//! [`NormalFormKind`]); `imperfect = true`
//! unfolds it with a third parameter `epsilon`. The models are the framework's test models,
//! so the statically linked forms are the reference the loaded ones are checked against.

use clusterfold_framework::model::{Model, ModelError, ParameterSpec, VectorField};
use clusterfold_framework::plugin::{BuiltinModel, ModelSpec};
use clusterfold_framework::testing::models::{NormalForm, NormalFormKind};

/// The parameters with default options: the perfect transcritical form.
fn parameters() -> Vec<ParameterSpec> {
    NormalForm::new(NormalFormKind::ALL[0])
        .parameters()
        .to_vec()
}

fn create(spec: &ModelSpec) -> Result<Box<dyn Model>, ModelError> {
    spec.reject_options_except(&["form", "imperfect"])?;
    if spec.units.is_some_and(|n| n != 1) {
        return Err(ModelError::InvalidOption {
            key: "units".into(),
            message: "a normal form is one unit: leave `units` out or set it to 1".into(),
        });
    }
    let forms = NormalFormKind::ALL.map(|kind| kind.name());
    let form = spec.choice_option("form", &forms)?;
    let kind = NormalFormKind::ALL[forms.iter().position(|f| *f == form).unwrap_or(0)];
    let imperfect = match spec.options.get("imperfect") {
        None => false,
        Some(toml::Value::Boolean(b)) => *b,
        Some(other) => {
            return Err(ModelError::InvalidOption {
                key: "options.imperfect".into(),
                message: format!("expected true or false, got {other}"),
            })
        }
    };
    Ok(Box::new(if imperfect {
        NormalForm::imperfect(kind)
    } else {
        NormalForm::new(kind)
    }))
}

clusterfold_framework::export_plugin!(BuiltinModel {
    name: "normal-forms",
    version: env!("CARGO_PKG_VERSION"),
    description:
        "one-unit normal forms of branch points, folds and Hopf points; options `form` and \
                  `imperfect` (which adds the parameter `epsilon`)",
    parameters,
    create,
});
