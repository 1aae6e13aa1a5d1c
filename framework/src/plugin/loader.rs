//! The host side of the ABI: loading a plugin library and using its models.
//!
//! A loaded library is never unloaded: thread-local destructors and function pointers handed
//! out by the plugin would dangle, so the library handle is leaked on purpose.

use crate::linalg::Preconditioner;
use std::ffi::{c_char, c_void, CStr};
use std::path::{Path, PathBuf};

use super::abi::{ErrorBuffer, ModelDeclaration, PluginTable, Status, ABI_VERSION, ENTRY_SYMBOL};
use super::{ModelFactory, ModelSpec};
use crate::linalg::DMatrix;
use crate::model::{
    finite_difference, first_non_finite, ClusterGuess, Domain, FieldError, MeanField, Model,
    ModelError, ModelInfo, ParameterSpec, SemilinearField, StateLayout, VectorField,
};
use crate::symmetry::{GroupFactor, Lattice, SymmetryGroup};
use nalgebra::Complex;

/// A plugin library could not be loaded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PluginError {
    /// No file at the path.
    #[error("plugin file {} does not exist", path.display())]
    NotFound {
        /// The path given.
        path: PathBuf,
    },
    /// Something is at the path, but not a regular file.
    #[error("plugin path {} is {what}, not a shared library file", path.display())]
    NotAFile {
        /// The path given.
        path: PathBuf,
        /// What is there: `a directory`, `a device, socket or FIFO`.
        what: &'static str,
    },
    /// The file is not a loadable shared library.
    #[error("{} is not a loadable shared library: {message}", path.display())]
    NotALibrary {
        /// The path given.
        path: PathBuf,
        /// The dynamic loader's message.
        message: String,
    },
    /// The library does not export the entry symbol.
    #[error("{} is a shared library but not a clusterfold plugin: it exports no `clusterfold_plugin_entry` symbol", path.display())]
    MissingEntry {
        /// The path given.
        path: PathBuf,
    },
    /// The plugin was built against another ABI version.
    #[error("{}: plugin ABI version {found}, this clusterfold speaks version {expected}; rebuild the plugin against this clusterfold", path.display())]
    AbiVersion {
        /// The path given.
        path: PathBuf,
        /// The plugin's version.
        found: u32,
        /// The host's version.
        expected: u32,
    },
    /// The plugin's table has another size than the host's.
    #[error("{}: plugin table has {found} bytes, expected {expected} (ABI mismatch)", path.display())]
    TableSize {
        /// The path given.
        path: PathBuf,
        /// The plugin's size.
        found: u32,
        /// The host's size.
        expected: u32,
    },
    /// The entry returned no table, or a table with unusable contents.
    #[error("{}: invalid plugin table: {message}", path.display())]
    InvalidTable {
        /// The path given.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// A plugin library: a factory of models like a built-in one.
#[derive(Debug, Clone)]
pub struct DynamicPlugin {
    path: PathBuf,
    table: &'static PluginTable,
    name: String,
    version: String,
    description: String,
    parameters: Vec<ParameterSpec>,
}

// SAFETY: the table is immutable and lives for the process (the library is never unloaded);
// the plugin's functions are required to be thread-safe (its models are `Send + Sync`).
unsafe impl Send for DynamicPlugin {}
unsafe impl Sync for DynamicPlugin {}

/// # Safety
/// `text` is null or a NUL-terminated string.
unsafe fn text(pointer: *const c_char) -> Option<String> {
    (!pointer.is_null()).then(|| CStr::from_ptr(pointer).to_string_lossy().into_owned())
}

impl DynamicPlugin {
    /// Loads the plugin library at `path` and checks its ABI version and table size.
    pub fn load(path: &Path) -> Result<Self, PluginError> {
        // Absolute, so the dynamic loader opens this file: a bare name (`libmodel.so`) would
        // otherwise be searched for on the system's library path.
        let path = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
        match std::fs::metadata(&path) {
            Err(_) => return Err(PluginError::NotFound { path }),
            Ok(meta) if meta.is_dir() => {
                return Err(PluginError::NotAFile {
                    path,
                    what: "a directory",
                })
            }
            Ok(meta) if !meta.is_file() => {
                return Err(PluginError::NotAFile {
                    path,
                    what: "a device, socket or FIFO",
                })
            }
            Ok(_) => {}
        }
        // SAFETY: loading a library runs its initialisers; a clusterfold plugin has none that
        // matter, and we accept that risk for any library the user names.
        let library =
            unsafe { libloading::Library::new(&path) }.map_err(|e| PluginError::NotALibrary {
                path: path.clone(),
                message: e.to_string(),
            })?;
        let library: &'static libloading::Library = Box::leak(Box::new(library));
        // SAFETY: the symbol, if present, has the documented signature.
        let entry =
            unsafe { library.get::<unsafe extern "C" fn() -> *const PluginTable>(ENTRY_SYMBOL) }
                .map_err(|_| PluginError::MissingEntry { path: path.clone() })?;
        // SAFETY: calling the entry has no preconditions.
        let table = unsafe { entry() };
        if table.is_null() {
            return Err(PluginError::InvalidTable {
                path,
                message: "the entry returned a null table".into(),
            });
        }
        // SAFETY: non-null; the first two fields are read before trusting the rest.
        let (version, size) = unsafe { ((*table).abi_version, (*table).table_size) };
        if version != ABI_VERSION {
            return Err(PluginError::AbiVersion {
                path,
                found: version,
                expected: ABI_VERSION,
            });
        }
        let expected = std::mem::size_of::<PluginTable>() as u32;
        if size != expected {
            return Err(PluginError::TableSize {
                path,
                found: size,
                expected,
            });
        }
        // SAFETY: version and size match: the table has this layout and lives forever.
        let table: &'static PluginTable = unsafe { &*table };
        let invalid = |message: &str| PluginError::InvalidTable {
            path: path.clone(),
            message: message.into(),
        };
        // SAFETY: strings and arrays are as documented in `abi`.
        let (name, version, description, parameters) = unsafe {
            let name = text(table.name).ok_or_else(|| invalid("no model name"))?;
            let version = text(table.version).unwrap_or_default();
            let description = text(table.description).unwrap_or_default();
            let parameters = parameter_list(
                table.parameter_count,
                table.parameter_names,
                table.parameter_defaults,
                table.parameter_descriptions,
            )
            .map_err(|e| invalid(&e.to_string()))?;
            (name, version, description, parameters)
        };
        Ok(Self {
            path,
            table,
            name,
            version,
            description,
            parameters,
        })
    }

    /// The library's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The model version the plugin reports.
    pub fn version(&self) -> &str {
        &self.version
    }
}

/// Reads a list of `count` parameters (names, defaults, descriptions) a plugin hands over.
///
/// # Safety
/// Each pointer is null or points to `count` entries; names and descriptions are null or
/// NUL-terminated.
unsafe fn parameter_list(
    count: usize,
    names: *const *const c_char,
    defaults: *const f64,
    descriptions: *const *const c_char,
) -> Result<Vec<ParameterSpec>, DeclarationError> {
    if count > 0 && (names.is_null() || defaults.is_null()) {
        return Err(DeclarationError::Parameter {
            index: 0,
            problem: "names or defaults missing".into(),
        });
    }
    let mut parameters: Vec<ParameterSpec> = Vec::with_capacity(count);
    for index in 0..count {
        let problem = |problem: String| DeclarationError::Parameter { index, problem };
        let name = text(*names.add(index)).ok_or_else(|| problem("no name".into()))?;
        if name.is_empty() || parameters.iter().any(|p| p.name == name) {
            return Err(problem(format!("the name `{name}` is empty or repeated")));
        }
        let default = *defaults.add(index);
        if !default.is_finite() {
            return Err(problem(format!("`{name}` has the default {default}")));
        }
        let about = if descriptions.is_null() {
            None
        } else {
            text(*descriptions.add(index))
        };
        parameters.push(ParameterSpec::new(name, default, about.unwrap_or_default()));
    }
    Ok(parameters)
}

/// Capacity of the error message buffer handed to every call.
const MESSAGE_CAPACITY: usize = 1024;

/// Runs `call` with an uninitialised stack buffer for the plugin's error message; returns the
/// status and, on failure, the message.
fn with_message(call: impl FnOnce(*mut ErrorBuffer) -> Status) -> Result<(), (Status, String)> {
    let mut bytes = std::mem::MaybeUninit::<[u8; MESSAGE_CAPACITY]>::uninit();
    let mut buffer = ErrorBuffer {
        data: bytes.as_mut_ptr() as *mut u8,
        capacity: MESSAGE_CAPACITY,
        length: 0,
    };
    match call(&mut buffer) {
        Status::Ok => Ok(()),
        status => {
            // SAFETY: the plugin wrote `length` (<= capacity) bytes at the start of the buffer.
            let written = unsafe {
                std::slice::from_raw_parts(buffer.data, buffer.length.min(MESSAGE_CAPACITY))
            };
            Err((status, String::from_utf8_lossy(written).into_owned()))
        }
    }
}

impl ModelFactory for DynamicPlugin {
    fn name(&self) -> &str {
        &self.name
    }

    fn description(&self) -> &str {
        &self.description
    }

    fn parameters(&self) -> Vec<ParameterSpec> {
        self.parameters.clone()
    }

    fn create(&self, spec: &ModelSpec) -> Result<Box<dyn Model>, ModelError> {
        let mut config = toml::Table::new();
        if let Some(units) = spec.units {
            config.insert("units".into(), toml::Value::Integer(units as i64));
        }
        config.insert("options".into(), toml::Value::Table(spec.options.clone()));
        let config = toml::to_string(&config).map_err(|e| self.error(e.to_string()))?;
        let mut handle: *mut c_void = std::ptr::null_mut();
        // SAFETY: buffers are valid for the call; the plugin writes the handle on success.
        let created = with_message(|buffer| unsafe {
            (self.table.create)(config.as_ptr(), config.len(), &mut handle, buffer)
        });
        match created {
            Ok(()) if !handle.is_null() => {}
            Ok(()) => return Err(self.error("create returned no model".into())),
            Err((Status::Panic, message)) => {
                return Err(self.error(format!("panicked in create: {message}")))
            }
            Err((_, message)) => return Err(self.error(message)),
        }
        let model = DynamicModel {
            table: self.table,
            handle,
            info: ModelInfo {
                name: self.name.clone(),
                version: self.version.clone(),
                description: self.description.clone(),
            },
            parameters: Vec::new(),
            symmetry: SymmetryGroup::trivial(StateLayout::real_units(1, &["x"])),
            dimension: 0,
            analytic_jacobian: false,
            mean_field: None,
            analytic_unit_derivatives: false,
            analytic_jacobian_vector_product: false,
            named_states: Vec::new(),
            conditions: Vec::new(),
            observables: Vec::new(),
            spectral_size: None,
            domain: None,
            preconditioner: false,
        };
        let model = model.declared().map_err(|e| self.error(e.to_string()))?;
        Ok(Box::new(model))
    }
}

impl DynamicPlugin {
    fn error(&self, message: String) -> ModelError {
        ModelError::Plugin {
            plugin: self.name.clone(),
            message,
        }
    }
}

/// What is wrong with the layout and symmetry a plugin declares.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DeclarationError {
    /// The plugin's `declare` call reported an error.
    #[error("declare failed: {0}")]
    Failed(String),
    /// Units, unit dimension and state dimension do not fit together.
    #[error("inconsistent declaration: {units} units of dimension {unit_dimension} but state dimension {dimension}")]
    Dimensions {
        /// Declared number of units.
        units: usize,
        /// Declared dimension of one unit.
        unit_dimension: usize,
        /// Declared state dimension.
        dimension: usize,
    },
    /// A complex coordinate (re, im) that does not fit inside one unit.
    #[error("complex coordinate offsets outside the unit")]
    ComplexOffsets,
    /// A phase rotation needs complex coordinates to rotate.
    #[error("declares a phase rotation but no complex coordinates")]
    PhaseRotationWithoutComplex,
    /// A lattice or domain whose shape does not hold the units.
    #[error("declares a {what} of shape {shape:?}, which does not hold its {units} units")]
    Shape {
        /// `"lattice"` or `"domain"`.
        what: &'static str,
        /// The declared points per axis.
        shape: Vec<usize>,
        /// The declared units.
        units: usize,
    },
    /// A semilinear split whose spectral size does not match the state dimension.
    #[error("declares a semilinear split of {spectral_size} complex coefficients for a state of dimension {dimension}")]
    SpectralSize {
        /// Declared m.
        spectral_size: usize,
        /// Declared n.
        dimension: usize,
    },
    /// A parameter declared without a name, with a repeated name or a non-finite default.
    #[error("parameter {index}: {problem}")]
    Parameter {
        /// Its position in the list.
        index: usize,
        /// What is wrong with it.
        problem: String,
    },
    /// A named state or condition listed without a name.
    #[error("entry {index} of a list of named states or conditions has no name")]
    UnnamedEntry {
        /// Its position.
        index: usize,
    },
}

/// A model living in a plugin library.
pub struct DynamicModel {
    table: &'static PluginTable,
    handle: *mut c_void,
    info: ModelInfo,
    parameters: Vec<ParameterSpec>,
    symmetry: SymmetryGroup,
    dimension: usize,
    analytic_jacobian: bool,
    /// (unit dimension, coupling dimension) when the plugin offers the mean-field calls.
    mean_field: Option<(usize, usize)>,
    /// Whether the plugin differentiates its unit law analytically.
    analytic_unit_derivatives: bool,
    /// Whether the plugin's J(x)v is analytic.
    analytic_jacobian_vector_product: bool,
    /// Named states and closed-form conditions the plugin lists: (name, description).
    named_states: Vec<(String, String)>,
    conditions: Vec<(String, String)>,
    /// The observables the plugin lists: (name, description).
    observables: Vec<(String, String)>,
    /// m, when the plugin offers the semilinear calls.
    spectral_size: Option<usize>,
    /// The spatial domain, for a field on a grid.
    domain: Option<Domain>,
    /// Whether the plugin offers `precondition`.
    preconditioner: bool,
}

// SAFETY: plugin models implement `Send + Sync` on their side; the handle is only passed to
// the plugin's own thread-safe calls, and destroyed once, in `Drop`.
unsafe impl Send for DynamicModel {}
unsafe impl Sync for DynamicModel {}

impl Drop for DynamicModel {
    fn drop(&mut self) {
        // SAFETY: the handle came from `create` and is destroyed exactly once.
        unsafe { (self.table.destroy)(self.handle) };
    }
}

impl DynamicModel {
    /// Reads the plugin's declaration of layout and symmetry into this model.
    fn declared(mut self) -> Result<Self, DeclarationError> {
        let mut declaration = std::mem::MaybeUninit::<ModelDeclaration>::zeroed();
        // SAFETY: valid handle and buffers.
        with_message(|buffer| unsafe {
            (self.table.declare)(self.handle, declaration.as_mut_ptr(), buffer)
        })
        .map_err(|(_, message)| DeclarationError::Failed(message))?;
        // SAFETY: the plugin filled the declaration (and it was zeroed before).
        let d = unsafe { declaration.assume_init() };
        if d.units == 0 || d.unit_dimension == 0 || d.units * d.unit_dimension != d.dimension {
            return Err(DeclarationError::Dimensions {
                units: d.units,
                unit_dimension: d.unit_dimension,
                dimension: d.dimension,
            });
        }
        if d.complex_count > d.complex_offsets.len()
            || d.complex_offsets[..d.complex_count]
                .iter()
                .any(|&o| o + 1 >= d.unit_dimension)
        {
            return Err(DeclarationError::ComplexOffsets);
        }
        let component_names = (0..d.unit_dimension)
            .map(|i| {
                // SAFETY: the plugin declares `unit_dimension` names, valid until destroy.
                unsafe {
                    if d.component_names.is_null() {
                        None
                    } else {
                        text(*d.component_names.add(i))
                    }
                }
                .unwrap_or_else(|| format!("x{i}"))
            })
            .collect();
        let layout = StateLayout {
            units: d.units,
            unit_dimension: d.unit_dimension,
            complex_offsets: d.complex_offsets[..d.complex_count].to_vec(),
            component_names,
        };
        let mut factors = Vec::new();
        if d.permutes_units == 1 {
            factors.push(GroupFactor::SymmetricGroup);
        }
        let shape_of = |what: &'static str, axes: usize, shape: [usize; 2]| {
            let shape = shape[..axes.min(2)].to_vec();
            if axes > 2 || shape.iter().product::<usize>() != d.units || shape.contains(&0) {
                return Err(DeclarationError::Shape {
                    what,
                    shape,
                    units: d.units,
                });
            }
            Ok(shape)
        };
        if d.lattice_axes > 0 {
            let lattice = match shape_of("lattice", d.lattice_axes, d.lattice_shape)?[..] {
                [n] => Lattice::ring(n),
                [n, m] => Lattice::torus(n, m),
                _ => unreachable!("one or two axes"),
            };
            if d.lattice_translations == 1 {
                factors.push(GroupFactor::LatticeTranslations(lattice.clone()));
            }
            if d.lattice_reflections == 1 {
                factors.push(GroupFactor::LatticeReflections(lattice));
            }
        }
        if d.domain_axes > 0 {
            let shape = shape_of("domain", d.domain_axes, d.domain_shape)?;
            if !(d.domain_length.is_finite() && d.domain_length > 0.0) {
                return Err(DeclarationError::Shape {
                    what: "domain (of non-positive length)",
                    shape,
                    units: d.units,
                });
            }
            self.domain = Some(Domain {
                shape,
                length: d.domain_length,
            });
        }
        let table = self.table;
        if d.semilinear == 1
            && table.linear_diagonal.is_some()
            && table.forward_transform.is_some()
            && table.inverse_transform.is_some()
            && table.nonlinear.is_some()
        {
            if 2 * d.spectral_size != d.dimension {
                return Err(DeclarationError::SpectralSize {
                    spectral_size: d.spectral_size,
                    dimension: d.dimension,
                });
            }
            self.spectral_size = Some(d.spectral_size);
        }
        if d.phase_rotation == 1 {
            if d.complex_count == 0 {
                return Err(DeclarationError::PhaseRotationWithoutComplex);
            }
            factors.push(GroupFactor::PhaseRotation);
        }
        self.symmetry = SymmetryGroup::new(layout, factors);
        self.dimension = d.dimension;
        self.analytic_jacobian = d.analytic_jacobian == 1 && self.table.jacobian.is_some();
        self.mean_field = (d.mean_field == 1
            && self.table.eval_units.is_some()
            && self.table.add_coupling.is_some())
        .then_some((d.unit_dimension, d.coupling_dimension));
        self.analytic_unit_derivatives = self.mean_field.is_some()
            && d.analytic_unit_derivatives == 1
            && self.table.unit_derivatives.is_some()
            && self.table.coupling_derivative.is_some();
        self.analytic_jacobian_vector_product =
            d.analytic_jacobian_vector_product == 1 && self.table.jacobian_vector_product.is_some();
        self.preconditioner = d.preconditioner == 1 && self.table.precondition.is_some();
        // SAFETY: the plugin declares `count` names and descriptions, valid until destroy.
        let listed = |count: usize, names: *const *const c_char, about: *const *const c_char| {
            (0..count)
                .map(|i| unsafe {
                    let name = if names.is_null() {
                        None
                    } else {
                        text(*names.add(i))
                    };
                    let line = if about.is_null() {
                        None
                    } else {
                        text(*about.add(i))
                    };
                    name.map(|name| (name, line.unwrap_or_default()))
                        .ok_or(DeclarationError::UnnamedEntry { index: i })
                })
                .collect::<Result<Vec<_>, _>>()
        };
        // SAFETY: the plugin declares `parameter_count` entries, valid until destroy.
        self.parameters = unsafe {
            parameter_list(
                d.parameter_count,
                d.parameter_names,
                d.parameter_defaults,
                d.parameter_descriptions,
            )
        }?;
        if self.table.observable.is_some() {
            self.observables = listed(
                d.observable_count,
                d.observable_names,
                d.observable_descriptions,
            )?;
        }
        if self.table.named_state.is_some() {
            self.named_states = listed(
                d.named_state_count,
                d.named_state_names,
                d.named_state_descriptions,
            )?;
        }
        if self.table.analytic_condition.is_some() {
            self.conditions = listed(
                d.condition_count,
                d.condition_names,
                d.condition_descriptions,
            )?;
        }
        Ok(self)
    }

    fn failure(&self, call: &'static str, (status, message): (Status, String)) -> FieldError {
        let plugin = self.info.name.clone();
        match status {
            Status::Panic => FieldError::Panic {
                plugin,
                call,
                message,
            },
            _ => FieldError::Plugin {
                plugin,
                call,
                message,
            },
        }
    }

    fn missing(&self, call: &'static str) -> FieldError {
        FieldError::Plugin {
            plugin: self.info.name.clone(),
            call,
            message: "the plugin's table has no such call".into(),
        }
    }

    fn check_finite_complex(
        &self,
        call: &'static str,
        values: &[Complex<f64>],
    ) -> Result<(), FieldError> {
        match values
            .iter()
            .position(|z| !(z.re.is_finite() && z.im.is_finite()))
        {
            Some(index) => Err(FieldError::NonFiniteOutput {
                plugin: self.info.name.clone(),
                call,
                component: index,
            }),
            None => Ok(()),
        }
    }

    fn check_finite(&self, call: &'static str, values: &[f64]) -> Result<(), FieldError> {
        if let Some((component, _)) = first_non_finite(values) {
            return Err(FieldError::NonFiniteOutput {
                plugin: self.info.name.clone(),
                call,
                component,
            });
        }
        Ok(())
    }
}

/// Calls a plugin function with a fresh message buffer and maps its status.
macro_rules! call {
    ($self:ident, $name:literal, |$buffer:ident| $call:expr) => {
        // SAFETY: the handle is live and every buffer has the length the ABI requires.
        with_message(|$buffer| unsafe { $call }).map_err(|failure| $self.failure($name, failure))?
    };
}

impl VectorField for DynamicModel {
    fn dimension(&self) -> usize {
        self.dimension
    }

    fn parameters(&self) -> &[ParameterSpec] {
        &self.parameters
    }

    fn eval(&self, x: &[f64], p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
        self.eval_unchecked(x, p, dx)?;
        self.check_finite("rhs", dx)
    }

    fn eval_unchecked(&self, x: &[f64], p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
        call!(self, "rhs", |buffer| (self.table.rhs)(
            self.handle,
            x.as_ptr(),
            p.as_ptr(),
            dx.as_mut_ptr(),
            buffer
        ));
        Ok(())
    }

    fn jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        jacobian: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        match self.table.jacobian {
            Some(f) if self.analytic_jacobian => {
                call!(self, "jacobian", |buffer| f(
                    self.handle,
                    x.as_ptr(),
                    p.as_ptr(),
                    jacobian.as_mut_slice().as_mut_ptr(),
                    buffer
                ));
                self.check_finite("jacobian", jacobian.as_slice())
            }
            _ => finite_difference::jacobian(self, x, p, jacobian),
        }
    }

    fn has_analytic_jacobian(&self) -> bool {
        self.analytic_jacobian
    }

    fn jacobian_vector_product(
        &self,
        x: &[f64],
        p: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) -> Result<(), FieldError> {
        match self.table.jacobian_vector_product {
            Some(f) if self.analytic_jacobian_vector_product => {
                call!(self, "jacobian_vector_product", |buffer| f(
                    self.handle,
                    x.as_ptr(),
                    p.as_ptr(),
                    v.as_ptr(),
                    out.as_mut_ptr(),
                    buffer
                ));
                self.check_finite("jacobian_vector_product", out)
            }
            _ => finite_difference::jacobian_vector_product(self, x, p, v, out),
        }
    }

    fn has_analytic_jacobian_vector_product(&self) -> bool {
        self.analytic_jacobian_vector_product
    }

    fn preconditioner(
        &self,
        x: &[f64],
        p: &[f64],
        shift: Complex<f64>,
    ) -> Option<Box<dyn Preconditioner + '_>> {
        let call = self.table.precondition.filter(|_| self.preconditioner)?;
        Some(Box::new(LoadedPreconditioner {
            model: self,
            call,
            x: x.to_vec(),
            p: p.to_vec(),
            shift,
        }))
    }

    fn mean_field(&self) -> Option<&dyn MeanField> {
        self.mean_field.map(|_| self as &dyn MeanField)
    }

    fn semilinear(&self) -> Option<&dyn SemilinearField> {
        self.spectral_size.map(|_| self as &dyn SemilinearField)
    }
}

/// A plugin's preconditioner at one (x, p, shift): each application is one `precondition`
/// call. A failed call fills the output with NaN, so the Krylov solve that used it fails with
/// a non-finite residual instead of going on with a wrong operator.
struct LoadedPreconditioner<'a> {
    model: &'a DynamicModel,
    call: super::abi::PreconditionFn,
    x: Vec<f64>,
    p: Vec<f64>,
    shift: Complex<f64>,
}

impl Preconditioner for LoadedPreconditioner<'_> {
    fn apply(&self, r: &[f64], out: &mut [f64]) {
        let f = self.call;
        let model = self.model;
        let applied = (|| -> Result<(), FieldError> {
            call!(model, "precondition", |buffer| f(
                model.handle,
                self.x.as_ptr(),
                self.p.as_ptr(),
                self.shift.re,
                self.shift.im,
                r.as_ptr(),
                out.as_mut_ptr(),
                buffer
            ));
            Ok(())
        })();
        if applied.is_err() {
            out.fill(f64::NAN);
        }
    }
}

/// The semilinear calls of a plugin that declared them (their presence was checked then).
impl SemilinearField for DynamicModel {
    fn spectral_size(&self) -> usize {
        self.spectral_size.unwrap_or(0)
    }

    fn linear_diagonal(&self, p: &[f64], diagonal: &mut [Complex<f64>]) -> Result<(), FieldError> {
        let f = self
            .table
            .linear_diagonal
            .ok_or_else(|| self.missing("linear_diagonal"))?;
        call!(self, "linear_diagonal", |buffer| f(
            self.handle,
            p.as_ptr(),
            diagonal.as_mut_ptr() as *mut f64,
            buffer
        ));
        self.check_finite_complex("linear_diagonal", diagonal)
    }

    fn forward_transform(
        &self,
        x: &[f64],
        spectrum: &mut [Complex<f64>],
    ) -> Result<(), FieldError> {
        let f = self
            .table
            .forward_transform
            .ok_or_else(|| self.missing("forward_transform"))?;
        call!(self, "forward_transform", |buffer| f(
            self.handle,
            x.as_ptr(),
            spectrum.as_mut_ptr() as *mut f64,
            buffer
        ));
        Ok(())
    }

    fn inverse_transform(
        &self,
        spectrum: &mut [Complex<f64>],
        x: &mut [f64],
    ) -> Result<(), FieldError> {
        let f = self
            .table
            .inverse_transform
            .ok_or_else(|| self.missing("inverse_transform"))?;
        call!(self, "inverse_transform", |buffer| f(
            self.handle,
            spectrum.as_mut_ptr() as *mut f64,
            x.as_mut_ptr(),
            buffer
        ));
        Ok(())
    }

    fn nonlinear(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        let f = self
            .table
            .nonlinear
            .ok_or_else(|| self.missing("nonlinear"))?;
        call!(self, "nonlinear", |buffer| f(
            self.handle,
            x.as_ptr(),
            p.as_ptr(),
            out.as_mut_ptr(),
            buffer
        ));
        Ok(())
    }
}

impl MeanField for DynamicModel {
    fn unit_dimension(&self) -> usize {
        self.mean_field.map_or(0, |(d, _)| d)
    }

    fn coupling_dimension(&self) -> usize {
        self.mean_field.map_or(0, |(_, c)| c)
    }

    fn add_coupling(&self, x: &[f64], sum: &mut [f64]) -> Result<(), FieldError> {
        let f = self.table.add_coupling.expect("checked when declared");
        let units = x.len() / self.unit_dimension();
        call!(self, "add_coupling", |buffer| f(
            self.handle,
            units,
            x.as_ptr(),
            sum.as_mut_ptr(),
            buffer
        ));
        self.check_finite("add_coupling", sum)
    }

    fn eval_units(
        &self,
        x: &[f64],
        mean: &[f64],
        p: &[f64],
        dx: &mut [f64],
    ) -> Result<(), FieldError> {
        let f = self.table.eval_units.expect("checked when declared");
        let units = x.len() / self.unit_dimension();
        call!(self, "eval_units", |buffer| f(
            self.handle,
            units,
            x.as_ptr(),
            mean.as_ptr(),
            p.as_ptr(),
            dx.as_mut_ptr(),
            buffer
        ));
        self.check_finite("eval_units", dx)
    }

    fn has_analytic_unit_derivatives(&self) -> bool {
        self.analytic_unit_derivatives
    }

    fn unit_derivatives(
        &self,
        y: &[f64],
        mean: &[f64],
        p: &[f64],
        by_state: &mut [f64],
        by_mean: &mut [f64],
    ) -> Result<(), FieldError> {
        let Some(f) = self
            .table
            .unit_derivatives
            .filter(|_| self.analytic_unit_derivatives)
        else {
            return finite_difference::unit_derivatives(self, y, mean, p, by_state, by_mean);
        };
        call!(self, "unit_derivatives", |buffer| f(
            self.handle,
            y.as_ptr(),
            mean.as_ptr(),
            p.as_ptr(),
            by_state.as_mut_ptr(),
            by_mean.as_mut_ptr(),
            buffer
        ));
        self.check_finite("unit_derivatives", by_state)?;
        self.check_finite("unit_derivatives", by_mean)
    }

    fn coupling_derivative(&self, y: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        let Some(f) = self
            .table
            .coupling_derivative
            .filter(|_| self.analytic_unit_derivatives)
        else {
            return finite_difference::coupling_derivative(self, y, out);
        };
        call!(self, "coupling_derivative", |buffer| f(
            self.handle,
            y.as_ptr(),
            out.as_mut_ptr(),
            buffer
        ));
        self.check_finite("coupling_derivative", out)
    }
}

impl Model for DynamicModel {
    fn info(&self) -> &ModelInfo {
        &self.info
    }

    fn layout(&self) -> &StateLayout {
        self.symmetry.layout()
    }

    fn symmetry(&self) -> &SymmetryGroup {
        &self.symmetry
    }

    fn named_states(&self) -> Vec<(String, String)> {
        self.named_states.clone()
    }

    fn named_state(&self, name: &str, p: &[f64]) -> Result<ClusterGuess, ModelError> {
        let (Some(f), Some(index)) = (
            self.table.named_state,
            self.named_states.iter().position(|(n, _)| n == name),
        ) else {
            return Err(ModelError::UnknownState {
                name: name.to_string(),
                known: self.named_states.iter().map(|(n, _)| n.clone()).collect(),
            });
        };
        let layout = self.symmetry.layout();
        let mut sizes = vec![0usize; layout.units];
        let mut clusters = vec![0.0; self.dimension];
        let (mut count, mut frequency) = (0usize, f64::NAN);
        // SAFETY: the buffers have the lengths the ABI promises the plugin.
        let called = with_message(|buffer| unsafe {
            f(
                self.handle,
                index,
                p.as_ptr(),
                sizes.as_mut_ptr(),
                clusters.as_mut_ptr(),
                &mut count,
                &mut frequency,
                buffer,
            )
        });
        let plugin_error = |message: String| ModelError::Plugin {
            plugin: self.info.name.clone(),
            message: format!("named state `{name}`: {message}"),
        };
        match called {
            Ok(()) => {}
            Err((Status::Absent, reason)) => {
                return Err(ModelError::StateDoesNotExist {
                    name: name.to_string().into(),
                    reason: reason.into(),
                })
            }
            Err((_, message)) => return Err(plugin_error(message)),
        }
        if count == 0 || count > layout.units {
            return Err(plugin_error(format!("{count} clusters")));
        }
        let partition = crate::symmetry::Partition::of(layout.units, &sizes[..count])
            .map_err(|e| plugin_error(e.to_string()))?;
        clusters.truncate(count * layout.unit_dimension);
        if let Some((component, _)) = first_non_finite(&clusters) {
            return Err(plugin_error(format!(
                "non-finite cluster coordinate {component}"
            )));
        }
        Ok(ClusterGuess {
            partition,
            clusters,
            frequency: frequency.is_finite().then_some(frequency),
        })
    }

    fn domain(&self) -> Option<Domain> {
        self.domain.clone()
    }

    fn analytic_conditions(&self) -> Vec<(String, String)> {
        self.conditions.clone()
    }

    fn observables(&self) -> Vec<(String, String)> {
        self.observables.clone()
    }

    fn observable(&self, name: &str, x: &[f64], p: &[f64]) -> Option<f64> {
        let f = self.table.observable?;
        let index = self.observables.iter().position(|(n, _)| n == name)?;
        let mut value = f64::NAN;
        // SAFETY: x has n values, p the parameter count; the plugin writes one value.
        with_message(|buffer| unsafe {
            f(
                self.handle,
                index,
                x.as_ptr(),
                p.as_ptr(),
                &mut value,
                buffer,
            )
        })
        .ok()?;
        value.is_finite().then_some(value)
    }

    fn analytic_condition(&self, name: &str, p: &[f64]) -> Option<f64> {
        let f = self.table.analytic_condition?;
        let index = self.conditions.iter().position(|(n, _)| n == name)?;
        let mut value = f64::NAN;
        // SAFETY: the plugin writes one value.
        with_message(|buffer| unsafe { f(self.handle, index, p.as_ptr(), &mut value, buffer) })
            .ok()?;
        Some(value)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CString;

    /// `parameter_list` over owned names, descriptions and defaults.
    fn read(names: &[&str], defaults: &[f64]) -> Result<Vec<ParameterSpec>, DeclarationError> {
        let names: Vec<CString> = names.iter().map(|n| CString::new(*n).unwrap()).collect();
        let pointers: Vec<*const c_char> = names.iter().map(|n| n.as_ptr()).collect();
        // SAFETY: `pointers` and `defaults` hold `defaults.len()` valid entries.
        unsafe {
            parameter_list(
                defaults.len(),
                pointers.as_ptr(),
                defaults.as_ptr(),
                std::ptr::null(),
            )
        }
    }

    #[test]
    fn a_declared_parameter_list_is_read_and_bad_entries_are_named() {
        let read_back = read(&["mu", "eps"], &[0.5, -1.0]).unwrap();
        assert_eq!(
            read_back,
            [
                ParameterSpec::new("mu", 0.5, ""),
                ParameterSpec::new("eps", -1.0, "")
            ]
        );
        assert_eq!(read(&[], &[]).unwrap(), []);
        let problem = |names: &[&str], defaults: &[f64]| read(names, defaults).unwrap_err();
        assert_eq!(
            problem(&["mu", "mu"], &[0.0, 1.0]).to_string(),
            "parameter 1: the name `mu` is empty or repeated"
        );
        assert_eq!(
            problem(&["mu", ""], &[0.0, 1.0]).to_string(),
            "parameter 1: the name `` is empty or repeated"
        );
        assert_eq!(
            problem(&["mu", "eps"], &[0.0, f64::NAN]).to_string(),
            "parameter 1: `eps` has the default NaN"
        );
        // SAFETY: a count with null arrays is refused before any read.
        let missing =
            unsafe { parameter_list(2, std::ptr::null(), std::ptr::null(), std::ptr::null()) };
        assert!(matches!(
            missing,
            Err(DeclarationError::Parameter { index: 0, .. })
        ));
    }
}
