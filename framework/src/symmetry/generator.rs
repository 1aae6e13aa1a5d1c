//! Generators of the continuous symmetries: the tangent T x of a group orbit.
//!
//! A relative equilibrium moves along its group orbit, x(t) = exp(t sum_j omega_j T_j) x, and
//! is an equilibrium of f(x) - sum_j omega_j T_j x. Each continuous factor of a
//! [`SymmetryGroup`](super::SymmetryGroup) contributes one generator T_j and one neutral mode
//! T_j x of every relative equilibrium.

use nalgebra::Complex;

use super::phase_rotation;
use crate::model::StateLayout;

/// One generator of a continuous symmetry.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Generator {
    /// T W = i W on every complex coordinate: the phase rotation S^1.
    PhaseRotation,
}

impl Generator {
    /// Writes T x into `out` (T is linear, so this is also T applied to a direction).
    pub fn apply(&self, layout: &StateLayout, x: &[f64], out: &mut [f64]) {
        match self {
            Generator::PhaseRotation => phase_rotation::generator(layout, x, out),
        }
    }

    /// The complex shift that -omega T is on the complex coordinates, when it is one: the
    /// phase rotation's co-rotating frame multiplies each W by -i omega. A preconditioner of
    /// J - omega T is then one of J - shift, see
    /// [`VectorField::preconditioner`](crate::model::VectorField::preconditioner).
    pub fn frame_shift(&self, omega: f64) -> Option<Complex<f64>> {
        match self {
            Generator::PhaseRotation => Some(Complex::new(0.0, omega)),
        }
    }

    /// A short name for records and errors.
    pub fn name(&self) -> &'static str {
        match self {
            Generator::PhaseRotation => "phase rotation",
        }
    }
}
