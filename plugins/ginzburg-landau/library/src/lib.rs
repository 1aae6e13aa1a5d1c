//! The Ginzburg-Landau model exported through the plugin ABI: `[model] path = ...` loads it.

clusterfold_framework::export_plugin!(clusterfold_ginzburg_landau::factory());
