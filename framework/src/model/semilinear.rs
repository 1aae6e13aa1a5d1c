//! Semilinear fields x' = L x + N(x) with a diagonal linear part.

use super::FieldError;

/// A field split as x' = L x + N(x; p) where L is diagonal in the state's coordinates.
///
/// Spectral discretisations of PDEs (such as the Ginzburg-Landau equation in Fourier space)
/// have this form; exponential integrators (ETDRK4) treat L exactly. L acts on the complex
/// coordinates of the layout: entry j multiplies the j-th complex number of the state.
pub trait SemilinearField: Send + Sync {
    /// Writes the diagonal of L, one complex entry (re, im) per complex coordinate.
    fn linear_diagonal(&self, p: &[f64], diagonal: &mut [(f64, f64)]);

    /// Writes N(x; p) into `out`.
    fn nonlinear(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError>;
}
