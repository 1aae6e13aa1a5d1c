//! The layout of a state vector: identical units, each with complex coordinates.

/// How a state vector of length `units * unit_dimension` is organised.
///
/// Unit k occupies `x[k * unit_dimension .. (k + 1) * unit_dimension]`. Within a unit, each
/// offset in `complex_offsets` starts a complex coordinate stored as (real, imaginary) at
/// (offset, offset + 1). A model without units (a single ODE) has `units = 1`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StateLayout {
    /// Number of units N.
    pub units: usize,
    /// Real coordinates per unit d.
    pub unit_dimension: usize,
    /// Offsets, within a unit, of the real parts of its complex coordinates.
    pub complex_offsets: Vec<usize>,
    /// Names of a unit's real coordinates, e.g. `["Re W", "Im W"]`.
    pub component_names: Vec<String>,
}

impl StateLayout {
    /// N units of one complex coordinate each, stored (Re W_k, Im W_k).
    pub fn complex_units(units: usize, name: &str) -> Self {
        Self {
            units,
            unit_dimension: 2,
            complex_offsets: vec![0],
            component_names: vec![format!("Re {name}"), format!("Im {name}")],
        }
    }

    /// Whether every coordinate belongs to a complex one, stored as consecutive (re, im)
    /// pairs (offsets 0, 2, 4, ...): then a whole state vector is a sequence of complex
    /// numbers, and the phase rotation acts on it pair by pair.
    pub fn is_all_complex(&self) -> bool {
        2 * self.complex_offsets.len() == self.unit_dimension
            && self
                .complex_offsets
                .iter()
                .enumerate()
                .all(|(k, &offset)| offset == 2 * k)
    }

    /// N units of `component_names.len()` real coordinates, no complex structure.
    pub fn real_units(units: usize, component_names: &[&str]) -> Self {
        Self {
            units,
            unit_dimension: component_names.len(),
            complex_offsets: Vec::new(),
            component_names: component_names.iter().map(|s| s.to_string()).collect(),
        }
    }

    /// Total state dimension n = N d.
    pub fn dimension(&self) -> usize {
        self.units * self.unit_dimension
    }

    /// The slice of unit k.
    pub fn unit<'a>(&self, x: &'a [f64], k: usize) -> &'a [f64] {
        &x[k * self.unit_dimension..(k + 1) * self.unit_dimension]
    }

    /// Column names of a full state: `"Re W[0]", "Im W[0]", ...`.
    pub fn column_names(&self) -> Vec<String> {
        (0..self.units)
            .flat_map(|k| {
                self.component_names
                    .iter()
                    .map(move |name| format!("{name}[{k}]"))
            })
            .collect()
    }
}
