//! The plugin side of the ABI: the shims behind [`export_plugin!`](crate::export_plugin).
//!
//! A plugin crate implements the ordinary traits ([`Model`], and optionally
//! [`MeanField`]), describes itself with a
//! [`BuiltinModel`], and calls `export_plugin!(factory())`. Every shim here runs its body
//! inside `catch_unwind` and reports failures through the status code and error buffer.

use std::ffi::{c_char, c_void, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::abi::{
    ErrorBuffer, ModelDeclaration, PluginTable, Status, ABI_VERSION, MAX_COMPLEX_OFFSETS,
};
use super::{BuiltinModel, ModelSpec};
use crate::linalg::DMatrix;
use crate::model::{MeanField, Model, SemilinearField};
use crate::symmetry::GroupFactor;
use nalgebra::Complex;

/// A model owned by the plugin, behind the opaque handle the host holds.
struct Handle {
    model: Box<dyn Model>,
    component_names: Vec<CString>,
    component_pointers: Vec<*const c_char>,
    /// Names and descriptions of the named states, the closed-form conditions and the
    /// parameters.
    listed: Listed,
}

/// What a model lists (named states, conditions, parameters), kept with the pointers the
/// declaration hands out.
struct Listed {
    _strings: Vec<CString>,
    state_names: Vec<*const c_char>,
    state_descriptions: Vec<*const c_char>,
    condition_names: Vec<*const c_char>,
    condition_descriptions: Vec<*const c_char>,
    parameter_names: Vec<*const c_char>,
    parameter_defaults: Vec<f64>,
    parameter_descriptions: Vec<*const c_char>,
    /// The observables' names, for `observable`'s index, and their pointers.
    observables: Vec<String>,
    observable_names: Vec<*const c_char>,
    observable_descriptions: Vec<*const c_char>,
}

impl Listed {
    fn of(model: &dyn Model) -> Self {
        let mut strings = Vec::new();
        let mut pointers = |entries: Vec<(String, String)>| {
            let (mut names, mut descriptions) = (Vec::new(), Vec::new());
            for (name, description) in entries {
                let (name, description) = (c_string(&name), c_string(&description));
                names.push(name.as_ptr());
                descriptions.push(description.as_ptr());
                strings.extend([name, description]);
            }
            (names, descriptions)
        };
        let (state_names, state_descriptions) = pointers(model.named_states());
        let (condition_names, condition_descriptions) = pointers(model.analytic_conditions());
        let observables = model.observables();
        let observable_list = observables.iter().map(|(n, _)| n.clone()).collect();
        let (observable_names, observable_descriptions) = pointers(observables);
        let parameters = model.parameters();
        let (parameter_names, parameter_descriptions) = pointers(
            parameters
                .iter()
                .map(|p| (p.name.clone(), p.description.clone()))
                .collect(),
        );
        Self {
            _strings: strings,
            state_names,
            state_descriptions,
            condition_names,
            condition_descriptions,
            parameter_names,
            parameter_defaults: parameters.iter().map(|p| p.default).collect(),
            parameter_descriptions,
            observables: observable_list,
            observable_names,
            observable_descriptions,
        }
    }
}

/// The table of a plugin, with the strings it points to (kept alive for the process).
pub struct ExportedTable {
    table: PluginTable,
    _strings: Vec<CString>,
    _pointers: Vec<Vec<*const c_char>>,
    _defaults: Vec<f64>,
}

// SAFETY: the table and its strings are immutable after construction and live for the
// process; the raw pointers only ever point into this structure.
unsafe impl Sync for ExportedTable {}
unsafe impl Send for ExportedTable {}

impl ExportedTable {
    /// The C table.
    pub fn table(&self) -> &PluginTable {
        &self.table
    }
}

fn c_string(text: &str) -> CString {
    CString::new(text.replace('\0', " ")).unwrap_or_default()
}

/// Builds the table of `factory`; `create` is the macro-generated shim bound to it.
pub fn table(factory: &BuiltinModel, create: super::abi::CreateFn) -> ExportedTable {
    let parameters = (factory.parameters)();
    let mut strings = vec![
        c_string(factory.name),
        c_string(factory.version),
        c_string(factory.description),
    ];
    let names: Vec<CString> = parameters.iter().map(|p| c_string(&p.name)).collect();
    let descriptions: Vec<CString> = parameters
        .iter()
        .map(|p| c_string(&p.description))
        .collect();
    let name_pointers: Vec<*const c_char> = names.iter().map(|s| s.as_ptr()).collect();
    let description_pointers: Vec<*const c_char> =
        descriptions.iter().map(|s| s.as_ptr()).collect();
    let defaults: Vec<f64> = parameters.iter().map(|p| p.default).collect();
    let table = PluginTable {
        abi_version: ABI_VERSION,
        table_size: std::mem::size_of::<PluginTable>() as u32,
        name: strings[0].as_ptr(),
        version: strings[1].as_ptr(),
        description: strings[2].as_ptr(),
        parameter_count: parameters.len(),
        parameter_names: name_pointers.as_ptr(),
        parameter_defaults: defaults.as_ptr(),
        parameter_descriptions: description_pointers.as_ptr(),
        create,
        destroy,
        declare,
        rhs,
        jacobian: Some(jacobian),
        eval_units: Some(eval_units),
        add_coupling: Some(add_coupling),
        unit_derivatives: Some(unit_derivatives),
        coupling_derivative: Some(coupling_derivative),
        jacobian_vector_product: Some(jacobian_vector_product),
        named_state: Some(named_state),
        analytic_condition: Some(analytic_condition),
        linear_diagonal: Some(linear_diagonal),
        forward_transform: Some(forward_transform),
        inverse_transform: Some(inverse_transform),
        nonlinear: Some(nonlinear),
        precondition: Some(precondition),
        observable: Some(observable),
    };
    strings.extend(names);
    strings.extend(descriptions);
    ExportedTable {
        table,
        _strings: strings,
        _pointers: vec![name_pointers, description_pointers],
        _defaults: defaults,
    }
}

/// Why a shim's body did not succeed: the messages crossing the ABI.
enum Refusal {
    /// [`Status::Error`].
    Error(String),
    /// [`Status::Absent`].
    Absent(String),
}

impl From<String> for Refusal {
    fn from(message: String) -> Self {
        Refusal::Error(message)
    }
}

/// Runs `body`, turning an `Err` into [`Status::Error`] (or [`Status::Absent`]) and a panic
/// into [`Status::Panic`], with the message in `error`. Messages are the one thing that crosses
/// the ABI as text.
fn guard<E: Into<Refusal>>(
    error: *mut ErrorBuffer,
    body: impl FnOnce() -> Result<(), E>,
) -> Status {
    let (status, message) = match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => return Status::Ok,
        Ok(Err(refusal)) => match refusal.into() {
            Refusal::Error(message) => (Status::Error, message),
            Refusal::Absent(message) => (Status::Absent, message),
        },
        Err(payload) => {
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "panic with a non-string payload".to_string());
            (Status::Panic, message)
        }
    };
    if !error.is_null() {
        // SAFETY: the host passes a valid buffer of `capacity` bytes.
        unsafe { (*error).write(&message) };
    }
    status
}

/// # Safety
/// `handle` must come from this plugin's `create` and not be destroyed.
unsafe fn handle<'a>(handle: *const c_void) -> &'a Handle {
    &*(handle as *const Handle)
}

/// The model behind a handle and its mean-field structure, for the mean-field shims.
///
/// # Safety
/// As for [`handle`].
unsafe fn mean_field_of<'a>(
    raw: *const c_void,
) -> Result<(&'a dyn Model, &'a dyn MeanField), String> {
    let model = handle(raw).model.as_ref();
    let mean_field = model
        .mean_field()
        .ok_or("this model has no mean-field structure")?;
    Ok((model, mean_field))
}

/// The `create` shim: parses the TOML text `units = N` / `[options]` and builds the model.
///
/// # Safety
/// `config` points to `length` bytes of UTF-8; `out` and `error` are valid for writes.
pub unsafe fn create(
    factory: &BuiltinModel,
    config: *const u8,
    length: usize,
    out: *mut *mut c_void,
    error: *mut ErrorBuffer,
) -> Status {
    guard(error, || {
        let bytes = std::slice::from_raw_parts(config, length);
        let text = std::str::from_utf8(bytes).map_err(|e| format!("config is not UTF-8: {e}"))?;
        let spec = spec_from_toml(text).map_err(|e| e.to_string())?;
        let model = (factory.create)(&spec).map_err(|e| e.to_string())?;
        let layout = model.layout();
        let component_names: Vec<CString> =
            layout.component_names.iter().map(|n| c_string(n)).collect();
        let component_pointers = component_names.iter().map(|s| s.as_ptr()).collect();
        let listed = Listed::of(model.as_ref());
        let boxed = Box::new(Handle {
            model,
            component_names,
            component_pointers,
            listed,
        });
        *out = Box::into_raw(boxed) as *mut c_void;
        Ok::<(), Refusal>(())
    })
}

/// A `[model]` text the plugin cannot read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelConfigError {
    /// Not TOML.
    #[error("model config: {0}")]
    Syntax(#[from] toml::de::Error),
    /// `units` that is not a non-negative integer (the value as written).
    #[error("`units` must be a non-negative integer, got {0}")]
    Units(toml::Value),
    /// `options` that is not a table (the value as written).
    #[error("`options` must be a table, got {0}")]
    Options(toml::Value),
    /// A key other than `units` and `options`.
    #[error("unexpected key `{0}` in the model config")]
    UnexpectedKey(String),
}

/// Reads the `[model]` text the host passes: `units` and an `options` table.
pub fn spec_from_toml(text: &str) -> Result<ModelSpec, ModelConfigError> {
    let mut table: toml::Table = text.parse()?;
    let units = match table.remove("units") {
        None => None,
        Some(toml::Value::Integer(n)) if n >= 0 => Some(n as usize),
        Some(other) => return Err(ModelConfigError::Units(other)),
    };
    let options = match table.remove("options") {
        None => toml::Table::new(),
        Some(toml::Value::Table(t)) => t,
        Some(other) => return Err(ModelConfigError::Options(other)),
    };
    if let Some(key) = table.keys().next() {
        return Err(ModelConfigError::UnexpectedKey(key.clone()));
    }
    Ok(ModelSpec { units, options })
}

unsafe extern "C" fn destroy(handle: *mut c_void) {
    if !handle.is_null() {
        let _ = catch_unwind(AssertUnwindSafe(|| {
            drop(Box::from_raw(handle as *mut Handle))
        }));
    }
}

unsafe extern "C" fn declare(
    raw: *const c_void,
    out: *mut ModelDeclaration,
    error: *mut ErrorBuffer,
) -> Status {
    guard(error, || {
        let h = handle(raw);
        let model = h.model.as_ref();
        let layout = model.layout();
        if layout.complex_offsets.len() > MAX_COMPLEX_OFFSETS {
            return Err(format!(
                "{} complex coordinates per unit; the ABI carries at most {MAX_COMPLEX_OFFSETS}",
                layout.complex_offsets.len()
            ));
        }
        let mut offsets = [0; MAX_COMPLEX_OFFSETS];
        offsets[..layout.complex_offsets.len()].copy_from_slice(&layout.complex_offsets);
        let factors = model.symmetry().factors();
        let mean_field = model.mean_field();
        let lattice = factors.iter().find_map(|f| match f {
            GroupFactor::LatticeTranslations(l) | GroupFactor::LatticeReflections(l) => Some(l),
            _ => None,
        });
        let has = |wanted: fn(&GroupFactor) -> bool| u8::from(factors.iter().any(wanted));
        let lattice_shape = match lattice.map(|l| l.shape()) {
            None => [0, 0],
            Some(&[n]) => [n, 0],
            Some(&[n, m]) => [n, m],
            Some(shape) => {
                return Err(format!(
                    "a lattice of {} axes; the ABI carries at most 2",
                    shape.len()
                ))
            }
        };
        let domain = model.domain();
        let domain_shape = match domain.as_ref().map(|d| d.shape.as_slice()) {
            None => [0, 0],
            Some(&[n]) => [n, 0],
            Some(&[n, m]) => [n, m],
            Some(shape) => {
                return Err(format!(
                    "a domain of {} axes; the ABI carries at most 2",
                    shape.len()
                ))
            }
        };
        let semilinear = model.semilinear();
        *out = ModelDeclaration {
            dimension: model.dimension(),
            units: layout.units,
            unit_dimension: layout.unit_dimension,
            complex_count: layout.complex_offsets.len(),
            complex_offsets: offsets,
            component_names: h.component_pointers.as_ptr(),
            permutes_units: u8::from(factors.contains(&GroupFactor::SymmetricGroup)),
            phase_rotation: u8::from(factors.contains(&GroupFactor::PhaseRotation)),
            analytic_jacobian: u8::from(model.has_analytic_jacobian()),
            mean_field: u8::from(mean_field.is_some()),
            coupling_dimension: mean_field.map_or(0, |m| m.coupling_dimension()),
            analytic_unit_derivatives: u8::from(
                mean_field.is_some_and(|m| m.has_analytic_unit_derivatives()),
            ),
            analytic_jacobian_vector_product: u8::from(
                model.has_analytic_jacobian_vector_product(),
            ),
            named_state_count: h.listed.state_names.len(),
            named_state_names: h.listed.state_names.as_ptr(),
            named_state_descriptions: h.listed.state_descriptions.as_ptr(),
            condition_count: h.listed.condition_names.len(),
            condition_names: h.listed.condition_names.as_ptr(),
            condition_descriptions: h.listed.condition_descriptions.as_ptr(),
            lattice_axes: lattice.map_or(0, |l| l.shape().len()),
            lattice_shape,
            lattice_translations: has(|f| matches!(f, GroupFactor::LatticeTranslations(_))),
            lattice_reflections: has(|f| matches!(f, GroupFactor::LatticeReflections(_))),
            domain_axes: domain.as_ref().map_or(0, |d| d.shape.len()),
            domain_shape,
            domain_length: domain.as_ref().map_or(0.0, |d| d.length),
            semilinear: u8::from(semilinear.is_some()),
            spectral_size: semilinear.map_or(0, |s| s.spectral_size()),
            preconditioner: u8::from({
                let defaults: Vec<f64> = model.parameters().iter().map(|p| p.default).collect();
                let zero = vec![0.0; model.dimension()];
                model
                    .preconditioner(&zero, &defaults, Complex::new(0.0, 0.0))
                    .is_some()
            }),
            parameter_count: h.listed.parameter_names.len(),
            parameter_names: h.listed.parameter_names.as_ptr(),
            parameter_defaults: h.listed.parameter_defaults.as_ptr(),
            parameter_descriptions: h.listed.parameter_descriptions.as_ptr(),
            observable_count: h.listed.observable_names.len(),
            observable_names: h.listed.observable_names.as_ptr(),
            observable_descriptions: h.listed.observable_descriptions.as_ptr(),
        };
        let _ = &h.component_names;
        Ok(())
    })
}

unsafe extern "C" fn rhs(
    raw: *const c_void,
    x: *const f64,
    p: *const f64,
    dx: *mut f64,
    error: *mut ErrorBuffer,
) -> Status {
    guard(error, || {
        let model = handle(raw).model.as_ref();
        let n = model.dimension();
        let x = std::slice::from_raw_parts(x, n);
        let p = std::slice::from_raw_parts(p, model.parameters().len());
        let dx = std::slice::from_raw_parts_mut(dx, n);
        model.eval(x, p, dx).map_err(|e| e.to_string())
    })
}

unsafe extern "C" fn jacobian(
    raw: *const c_void,
    x: *const f64,
    p: *const f64,
    out: *mut f64,
    error: *mut ErrorBuffer,
) -> Status {
    guard(error, || {
        let model = handle(raw).model.as_ref();
        let n = model.dimension();
        let x = std::slice::from_raw_parts(x, n);
        let p = std::slice::from_raw_parts(p, model.parameters().len());
        let mut matrix = DMatrix::zeros(n, n);
        model
            .jacobian(x, p, &mut matrix)
            .map_err(|e| e.to_string())?;
        std::slice::from_raw_parts_mut(out, n * n).copy_from_slice(matrix.as_slice());
        Ok::<(), Refusal>(())
    })
}

unsafe extern "C" fn jacobian_vector_product(
    raw: *const c_void,
    x: *const f64,
    p: *const f64,
    v: *const f64,
    out: *mut f64,
    error: *mut ErrorBuffer,
) -> Status {
    guard(error, || {
        let model = handle(raw).model.as_ref();
        let n = model.dimension();
        let x = std::slice::from_raw_parts(x, n);
        let v = std::slice::from_raw_parts(v, n);
        let p = std::slice::from_raw_parts(p, model.parameters().len());
        let out = std::slice::from_raw_parts_mut(out, n);
        model
            .jacobian_vector_product(x, p, v, out)
            .map_err(|e| e.to_string())
    })
}

#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn named_state(
    raw: *const c_void,
    index: usize,
    p: *const f64,
    sizes: *mut usize,
    clusters: *mut f64,
    cluster_count: *mut usize,
    frequency: *mut f64,
    error: *mut ErrorBuffer,
) -> Status {
    guard(error, || {
        let model = handle(raw).model.as_ref();
        let names = model.named_states();
        let (name, _) = names
            .get(index)
            .ok_or_else(|| format!("no named state number {index}"))?;
        let p = std::slice::from_raw_parts(p, model.parameters().len());
        let guess = match model.named_state(name, p) {
            Ok(guess) => guess,
            Err(crate::model::ModelError::StateDoesNotExist { reason, .. }) => {
                return Err(Refusal::Absent(reason.into_owned()))
            }
            Err(e) => return Err(Refusal::Error(e.to_string())),
        };
        let layout = model.layout();
        let k = guess.partition.clusters();
        if k > layout.units || guess.clusters.len() != k * layout.unit_dimension {
            return Err(Refusal::Error(format!(
                "named state `{name}`: {k} clusters with {} coordinates do not fit the layout",
                guess.clusters.len()
            )));
        }
        std::slice::from_raw_parts_mut(sizes, k).copy_from_slice(guess.partition.sizes());
        std::slice::from_raw_parts_mut(clusters, guess.clusters.len())
            .copy_from_slice(&guess.clusters);
        *cluster_count = k;
        *frequency = guess.frequency.unwrap_or(f64::NAN);
        Ok(())
    })
}

unsafe extern "C" fn analytic_condition(
    raw: *const c_void,
    index: usize,
    p: *const f64,
    value: *mut f64,
    error: *mut ErrorBuffer,
) -> Status {
    guard(error, || {
        let model = handle(raw).model.as_ref();
        let conditions = model.analytic_conditions();
        let (name, _) = conditions
            .get(index)
            .ok_or_else(|| Refusal::Error(format!("no condition number {index}")))?;
        let p = std::slice::from_raw_parts(p, model.parameters().len());
        *value = model
            .analytic_condition(name, p)
            .ok_or_else(|| Refusal::Absent(format!("`{name}` has no value here")))?;
        Ok::<(), Refusal>(())
    })
}

unsafe extern "C" fn observable(
    raw: *const c_void,
    index: usize,
    x: *const f64,
    p: *const f64,
    value: *mut f64,
    error: *mut ErrorBuffer,
) -> Status {
    guard(error, || {
        let h = handle(raw);
        let model = h.model.as_ref();
        let name = h
            .listed
            .observables
            .get(index)
            .ok_or_else(|| Refusal::Error(format!("no observable number {index}")))?;
        let x = std::slice::from_raw_parts(x, model.dimension());
        let p = std::slice::from_raw_parts(p, model.parameters().len());
        *value = model
            .observable(name, x, p)
            .ok_or_else(|| Refusal::Absent(format!("`{name}` is undefined here")))?;
        Ok::<(), Refusal>(())
    })
}

/// The model behind a handle and its semilinear split, for the semilinear shims.
///
/// # Safety
/// As for [`handle`].
unsafe fn semilinear_of<'a>(
    raw: *const c_void,
) -> Result<(&'a dyn Model, &'a dyn SemilinearField), String> {
    let model = handle(raw).model.as_ref();
    let split = model
        .semilinear()
        .ok_or("this model has no semilinear split")?;
    Ok((model, split))
}

/// Views 2 m values (re, im) as m complex numbers.
///
/// # Safety
/// `data` points to `2 m` valid values; `Complex<f64>` is `repr(C)` (re, im).
unsafe fn complex_slice<'a>(data: *mut f64, m: usize) -> &'a mut [Complex<f64>] {
    std::slice::from_raw_parts_mut(data as *mut Complex<f64>, m)
}

unsafe extern "C" fn linear_diagonal(
    raw: *const c_void,
    p: *const f64,
    diagonal: *mut f64,
    error: *mut ErrorBuffer,
) -> Status {
    guard(error, || {
        let (model, split) = semilinear_of(raw)?;
        let p = std::slice::from_raw_parts(p, model.parameters().len());
        let diagonal = complex_slice(diagonal, split.spectral_size());
        split
            .linear_diagonal(p, diagonal)
            .map_err(|e| e.to_string())
    })
}

unsafe extern "C" fn forward_transform(
    raw: *const c_void,
    x: *const f64,
    spectrum: *mut f64,
    error: *mut ErrorBuffer,
) -> Status {
    guard(error, || {
        let (model, split) = semilinear_of(raw)?;
        let x = std::slice::from_raw_parts(x, model.dimension());
        let spectrum = complex_slice(spectrum, split.spectral_size());
        split
            .forward_transform(x, spectrum)
            .map_err(|e| e.to_string())
    })
}

unsafe extern "C" fn inverse_transform(
    raw: *const c_void,
    spectrum: *mut f64,
    x: *mut f64,
    error: *mut ErrorBuffer,
) -> Status {
    guard(error, || {
        let (model, split) = semilinear_of(raw)?;
        let spectrum = complex_slice(spectrum, split.spectral_size());
        let x = std::slice::from_raw_parts_mut(x, model.dimension());
        split
            .inverse_transform(spectrum, x)
            .map_err(|e| e.to_string())
    })
}

unsafe extern "C" fn nonlinear(
    raw: *const c_void,
    x: *const f64,
    p: *const f64,
    out: *mut f64,
    error: *mut ErrorBuffer,
) -> Status {
    guard(error, || {
        let (model, split) = semilinear_of(raw)?;
        let n = model.dimension();
        let x = std::slice::from_raw_parts(x, n);
        let p = std::slice::from_raw_parts(p, model.parameters().len());
        let out = std::slice::from_raw_parts_mut(out, n);
        split.nonlinear(x, p, out).map_err(|e| e.to_string())
    })
}

#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn precondition(
    raw: *const c_void,
    x: *const f64,
    p: *const f64,
    shift_re: f64,
    shift_im: f64,
    r: *const f64,
    out: *mut f64,
    error: *mut ErrorBuffer,
) -> Status {
    guard(error, || {
        let model = handle(raw).model.as_ref();
        let n = model.dimension();
        let x = std::slice::from_raw_parts(x, n);
        let p = std::slice::from_raw_parts(p, model.parameters().len());
        let r = std::slice::from_raw_parts(r, n);
        let out = std::slice::from_raw_parts_mut(out, n);
        match model.preconditioner(x, p, Complex::new(shift_re, shift_im)) {
            Some(preconditioner) => {
                preconditioner.apply(r, out);
                Ok(())
            }
            None => Err("the model has no preconditioner".to_string()),
        }
    })
}

unsafe extern "C" fn eval_units(
    raw: *const c_void,
    units: usize,
    x: *const f64,
    mean: *const f64,
    p: *const f64,
    dx: *mut f64,
    error: *mut ErrorBuffer,
) -> Status {
    guard(error, || {
        let (model, mean_field) = mean_field_of(raw)?;
        let len = units * mean_field.unit_dimension();
        let x = std::slice::from_raw_parts(x, len);
        let mean = std::slice::from_raw_parts(mean, mean_field.coupling_dimension());
        let p = std::slice::from_raw_parts(p, model.parameters().len());
        let dx = std::slice::from_raw_parts_mut(dx, len);
        mean_field
            .eval_units(x, mean, p, dx)
            .map_err(|e| e.to_string())
    })
}

unsafe extern "C" fn add_coupling(
    raw: *const c_void,
    units: usize,
    x: *const f64,
    sum: *mut f64,
    error: *mut ErrorBuffer,
) -> Status {
    guard(error, || {
        let (_, mean_field) = mean_field_of(raw)?;
        let x = std::slice::from_raw_parts(x, units * mean_field.unit_dimension());
        let sum = std::slice::from_raw_parts_mut(sum, mean_field.coupling_dimension());
        mean_field.add_coupling(x, sum).map_err(|e| e.to_string())
    })
}

unsafe extern "C" fn unit_derivatives(
    raw: *const c_void,
    y: *const f64,
    mean: *const f64,
    p: *const f64,
    by_state: *mut f64,
    by_mean: *mut f64,
    error: *mut ErrorBuffer,
) -> Status {
    guard(error, || {
        let (model, mean_field) = mean_field_of(raw)?;
        let (d, c) = (mean_field.unit_dimension(), mean_field.coupling_dimension());
        let y = std::slice::from_raw_parts(y, d);
        let mean = std::slice::from_raw_parts(mean, c);
        let p = std::slice::from_raw_parts(p, model.parameters().len());
        let by_state = std::slice::from_raw_parts_mut(by_state, d * d);
        let by_mean = std::slice::from_raw_parts_mut(by_mean, d * c);
        mean_field
            .unit_derivatives(y, mean, p, by_state, by_mean)
            .map_err(|e| e.to_string())
    })
}

unsafe extern "C" fn coupling_derivative(
    raw: *const c_void,
    y: *const f64,
    out: *mut f64,
    error: *mut ErrorBuffer,
) -> Status {
    guard(error, || {
        let (_, mean_field) = mean_field_of(raw)?;
        let (d, c) = (mean_field.unit_dimension(), mean_field.coupling_dimension());
        let y = std::slice::from_raw_parts(y, d);
        let out = std::slice::from_raw_parts_mut(out, c * d);
        mean_field
            .coupling_derivative(y, out)
            .map_err(|e| e.to_string())
    })
}

/// Exports a model plugin: `clusterfold_framework::export_plugin!(my_crate::factory());`
///
/// The argument is an expression of type [`BuiltinModel`]. The macro defines the entry symbol
/// `clusterfold_plugin_entry` and the `create` shim; the library must be built as a `cdylib`.
/// Call it once per library: two plugins linked into one binary would define the symbol twice
/// (in-tree plugins therefore export from a separate thin `cdylib` crate, see docs/plugins.md).
#[macro_export]
macro_rules! export_plugin {
    ($factory:expr) => {
        /// The clusterfold plugin entry point: returns the plugin's ABI table.
        #[no_mangle]
        pub extern "C" fn clusterfold_plugin_entry() -> *const $crate::plugin::abi::PluginTable {
            static TABLE: ::std::sync::OnceLock<$crate::plugin::export::ExportedTable> =
                ::std::sync::OnceLock::new();
            unsafe extern "C" fn __clusterfold_create(
                config: *const u8,
                length: usize,
                out: *mut *mut ::std::ffi::c_void,
                error: *mut $crate::plugin::abi::ErrorBuffer,
            ) -> $crate::plugin::abi::Status {
                $crate::plugin::export::create(&$factory, config, length, out, error)
            }
            match ::std::panic::catch_unwind(|| {
                TABLE
                    .get_or_init(|| $crate::plugin::export::table(&$factory, __clusterfold_create))
                    .table() as *const _
            }) {
                Ok(table) => table,
                Err(_) => ::std::ptr::null(),
            }
        }
    };
}
