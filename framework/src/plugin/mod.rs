//! Model plugins: the registry of models an analysis can be run on.
//!
//! Built-in models register a [`ModelFactory`]; the CLI looks models up by the name in
//! `[model] plugin = "..."`. A model in a shared library (`[model] path = "..."`) is loaded
//! through the C ABI of [`abi`] by [`DynamicPlugin`] and becomes a model like any other; a
//! plugin crate produces that library with [`export_plugin!`](crate::export_plugin).

pub mod abi;
pub mod export;
mod loader;
mod registry;

pub use loader::{DeclarationError, DynamicModel, DynamicPlugin, PluginError};
pub use registry::{BuiltinModel, ModelFactory, ModelSpec, Registry};
