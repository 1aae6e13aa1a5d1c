//! Semilinear fields x' = L x + N(x) with L diagonal in a spectral basis.

use nalgebra::Complex;

use super::FieldError;

/// A field split as x' = F^-1 (Lambda (F x)) + N(x; p), where F is a linear change of basis
/// to m complex spectral coefficients (a Fourier transform) and Lambda is diagonal.
///
/// Spectral discretisations of PDEs have this form: for the Ginzburg-Landau equation F is the
/// FFT of the grid values W_j = x_{2j} + i x_{2j+1}, Lambda_k = 1 - d |k|^2 - kappa [k != 0]
/// (diffusion and the global coupling are both diagonal in Fourier space) and N is the local
/// cubic term. Exponential integrators ([`Etdrk4`](crate::integrate::Etdrk4)) treat Lambda
/// exactly and work on the coefficients, going back to grid values only to evaluate N.
///
/// Every call returns `Err` only where the field is evaluated by someone who can fail (a
/// loaded plugin).
///
/// The split must add up to the field: `eval(x) = inverse_transform(Lambda forward_transform(x)) +
/// nonlinear(x)`; the conformance harness checks it.
pub trait SemilinearField: Send + Sync {
    /// m, the number of complex spectral coefficients (the state has 2 m real components).
    fn spectral_size(&self) -> usize;

    /// Writes the diagonal Lambda(p), one complex entry per spectral coefficient.
    fn linear_diagonal(&self, p: &[f64], diagonal: &mut [Complex<f64>]) -> Result<(), FieldError>;

    /// Writes the coefficients F x of the state `x` (length 2 m) into `spectrum` (length m).
    fn forward_transform(&self, x: &[f64], spectrum: &mut [Complex<f64>])
        -> Result<(), FieldError>;

    /// Writes the state F^-1 c of the coefficients c into `x`; `spectrum` holds c on entry
    /// and may be overwritten.
    fn inverse_transform(
        &self,
        spectrum: &mut [Complex<f64>],
        x: &mut [f64],
    ) -> Result<(), FieldError>;

    /// Writes N(x; p) into `out` (both of length 2 m).
    fn nonlinear(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError>;

    /// Writes F N(F^-1 c; p) into `out` for the coefficients c in `stage`: the nonlinear
    /// term as an exponential integrator needs it. `grid` and `values` are scratch of 2 m
    /// values each. The default goes through the state; a field may fuse the passes (the
    /// result must be the same bits).
    fn nonlinear_transform(
        &self,
        stage: &[Complex<f64>],
        p: &[f64],
        out: &mut [Complex<f64>],
        grid: &mut [f64],
        values: &mut [f64],
    ) -> Result<(), FieldError> {
        step_by_step(self, stage, p, out, grid, values)
    }

    /// [`nonlinear_transform`](Self::nonlinear_transform) that also writes the state
    /// x = F^-1 c into `x` (2 m values): an exponential integrator needs both at the end of
    /// every step. `values` is scratch of 2 m values. The default takes the steps of
    /// `nonlinear_transform`'s default one by one; a field may fuse the passes (the results
    /// must be the same bits).
    fn nonlinear_transform_keeping_state(
        &self,
        stage: &[Complex<f64>],
        p: &[f64],
        out: &mut [Complex<f64>],
        x: &mut [f64],
        values: &mut [f64],
    ) -> Result<(), FieldError> {
        // The steps themselves, not `nonlinear_transform`: a field that fuses that one has no
        // grid values left to keep.
        step_by_step(self, stage, p, out, x, values)
    }
}

/// out = F N(F^-1 stage) through the state: the inverse transform into `x`, N(x) into
/// `values`, the forward transform into `out`. The default of both nonlinear transforms.
fn step_by_step<F: SemilinearField + ?Sized>(
    field: &F,
    stage: &[Complex<f64>],
    p: &[f64],
    out: &mut [Complex<f64>],
    x: &mut [f64],
    values: &mut [f64],
) -> Result<(), FieldError> {
    out.copy_from_slice(stage);
    field.inverse_transform(out, x)?;
    field.nonlinear(x, p, values)?;
    field.forward_transform(values, out)
}
