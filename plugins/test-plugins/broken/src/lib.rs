//! A model plugin that fails on purpose, for the host's robustness tests.
//!
//! The field is x_k' = -x_k on N one-dimensional units; `[model.options] fault` picks how it
//! misbehaves: `"none"`, `"panic-rhs"`, `"nan-rhs"`, `"nan-late"` (NaN in the last component
//! once x_0 < 0.5, at t = ln 2 from x_0 = 1), `"error-rhs"`, `"panic-create"` or
//! `"error-create"`.

use clusterfold_framework::model::{
    FieldError, Model, ModelError, ModelInfo, ParameterSpec, StateLayout, VectorField,
};
use clusterfold_framework::plugin::{BuiltinModel, ModelSpec};
use clusterfold_framework::symmetry::{GroupFactor, SymmetryGroup};

#[derive(Debug, Clone, Copy, PartialEq)]
enum Fault {
    None,
    PanicRhs,
    NanRhs,
    NanLate,
    ErrorRhs,
}

struct Broken {
    fault: Fault,
    info: ModelInfo,
    parameters: Vec<ParameterSpec>,
    symmetry: SymmetryGroup,
}

fn parameters() -> Vec<ParameterSpec> {
    vec![ParameterSpec::new("rate", 1.0, "decay rate")]
}

fn create(spec: &ModelSpec) -> Result<Box<dyn Model>, ModelError> {
    spec.reject_options_except(&["fault"])?;
    let fault = match spec
        .options
        .get("fault")
        .and_then(|v| v.as_str())
        .unwrap_or("none")
    {
        "none" => Fault::None,
        "panic-rhs" => Fault::PanicRhs,
        "nan-rhs" => Fault::NanRhs,
        "nan-late" => Fault::NanLate,
        "error-rhs" => Fault::ErrorRhs,
        "panic-create" => panic!("deliberate panic in create"),
        "error-create" => {
            return Err(ModelError::InvalidOption {
                key: "options.fault".into(),
                message: "deliberate failure in create".into(),
            })
        }
        other => {
            return Err(ModelError::InvalidOption {
                key: "options.fault".into(),
                message: format!("unknown fault `{other}`"),
            })
        }
    };
    let units = spec.required_units()?;
    Ok(Box::new(Broken {
        fault,
        info: ModelInfo {
            name: "broken".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            description: "deliberately faulty test plugin".into(),
        },
        parameters: parameters(),
        symmetry: SymmetryGroup::new(
            StateLayout::real_units(units, &["x"]),
            vec![GroupFactor::SymmetricGroup],
        ),
    }))
}

impl VectorField for Broken {
    fn dimension(&self) -> usize {
        self.symmetry.layout().units
    }
    fn parameters(&self) -> &[ParameterSpec] {
        &self.parameters
    }
    fn eval(&self, x: &[f64], p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
        match self.fault {
            Fault::PanicRhs => panic!("deliberate panic in rhs"),
            Fault::ErrorRhs => return Err(FieldError::Domain("deliberate error in rhs".into())),
            Fault::NanRhs | Fault::NanLate | Fault::None => {}
        }
        for (d, v) in dx.iter_mut().zip(x) {
            *d = -p[0] * v;
        }
        if self.fault == Fault::NanRhs || (self.fault == Fault::NanLate && x[0] < 0.5) {
            dx[dx.len() - 1] = f64::NAN;
        }
        Ok(())
    }
}

impl Model for Broken {
    fn info(&self) -> &ModelInfo {
        &self.info
    }
    fn layout(&self) -> &StateLayout {
        self.symmetry.layout()
    }
    fn symmetry(&self) -> &SymmetryGroup {
        &self.symmetry
    }
}

clusterfold_framework::export_plugin!(BuiltinModel {
    name: "broken",
    version: env!("CARGO_PKG_VERSION"),
    description: "deliberately faulty test plugin",
    parameters,
    create,
});
