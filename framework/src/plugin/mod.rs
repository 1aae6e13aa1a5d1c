//! Model plugins: the registry of models an analysis can be run on.
//!
//! Built-in models register a [`ModelFactory`]; the CLI looks models up by the name in
//! `[model] plugin = "..."`.

mod registry;

pub use registry::{BuiltinModel, ModelFactory, ModelSpec, Registry};
