//! The Stuart-Landau model exported through the plugin ABI: the whole of this crate is the
//! entry symbol, so every build of the workspace produces a library `clusterfold inspect` and
//! `[model] path = ...` accept.

clusterfold_framework::export_plugin!(clusterfold_stuart_landau::factory());
