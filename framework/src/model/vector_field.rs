//! The vector field trait: x' = f(x; p) on R^n.

use nalgebra::{Complex, DMatrix};

use super::{finite_difference, FieldError, MeanField, ParameterSpec, SemilinearField};
use crate::linalg::Preconditioner;

/// An autonomous vector field x' = f(x; p) on R^n with named parameters p.
///
/// Implementations are immutable and shared: parameter values arrive with every call, so one
/// field serves many threads at many parameter points. Only `dimension`, `parameters` and
/// `eval` are required; the Jacobian and the parameter derivative default to central finite
/// differences, and a model with analytic forms should override them.
pub trait VectorField: Send + Sync {
    /// n, the length of a state vector.
    fn dimension(&self) -> usize;

    /// The parameters in the order `eval` receives their values.
    fn parameters(&self) -> &[ParameterSpec];

    /// Writes f(x; p) into `dx`. `x.len() == dx.len() == self.dimension()` and
    /// `p.len() == self.parameters().len()`.
    fn eval(&self, x: &[f64], p: &[f64], dx: &mut [f64]) -> Result<(), FieldError>;

    /// The same as [`eval`](Self::eval), for a caller that validates what it computes from
    /// `dx` itself. A field whose `eval` checks its own outputs (a loaded plugin rejecting NaN
    /// and infinite values) may skip that check here. RK4 uses it for its stages: every stage
    /// enters the new state with a positive weight, so a non-finite stage always shows in the
    /// state the solve loop scans, and the step is then replayed with `eval` to name the
    /// failing call. The default is `eval`.
    fn eval_unchecked(&self, x: &[f64], p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
        self.eval(x, p, dx)
    }

    /// Writes the Jacobian J_ij = d f_i / d x_j at (x; p) into the n x n matrix `jacobian`.
    fn jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        jacobian: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        finite_difference::jacobian(self, x, p, jacobian)
    }

    /// Writes the Jacobian-vector product J(x; p) v into `out`: the primitive derivative, all
    /// a matrix-free solver needs. The default is the central difference
    /// (f(x + h v) - f(x - h v)) / (2 h), two evaluations; a model with an analytic form should
    /// override it and [`has_analytic_jacobian_vector_product`](Self::has_analytic_jacobian_vector_product).
    fn jacobian_vector_product(
        &self,
        x: &[f64],
        p: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) -> Result<(), FieldError> {
        finite_difference::jacobian_vector_product(self, x, p, v, out)
    }

    /// Whether `jacobian_vector_product` is analytic. When it is not, the framework's
    /// [`JacobianOperator`](crate::linalg::JacobianOperator) forms products by a forward
    /// difference around a value of f it keeps, one evaluation each.
    fn has_analytic_jacobian_vector_product(&self) -> bool {
        false
    }

    /// An approximation of (J(x; p) - shift)^-1, where the complex `shift` acts on the complex
    /// coordinates of the layout as multiplication by shift (and on real coordinates by its
    /// real part). A co-rotating frame with frequency omega is the shift i omega. Krylov
    /// solvers precondition with it; a spatially extended model returns the inverse of its
    /// stiff linear part (diffusion), which makes iteration counts independent of the grid.
    /// `None` (the default) means no preconditioner.
    fn preconditioner(
        &self,
        x: &[f64],
        p: &[f64],
        shift: Complex<f64>,
    ) -> Option<Box<dyn Preconditioner + '_>> {
        let _ = (x, p, shift);
        None
    }

    /// Writes d f / d p_k at (x; p) into `out`.
    fn parameter_derivative(
        &self,
        x: &[f64],
        p: &[f64],
        k: usize,
        out: &mut [f64],
    ) -> Result<(), FieldError> {
        finite_difference::parameter_derivative(self, x, p, k, out)
    }

    /// Whether `jacobian` is analytic (true) or the finite-difference default (false); recorded
    /// in outputs so a reader knows how derivatives were obtained.
    fn has_analytic_jacobian(&self) -> bool {
        false
    }

    /// The mean-coupled structure x_k' = g(x_k, m), when the field has it.
    fn mean_field(&self) -> Option<&dyn MeanField> {
        None
    }

    /// The split x' = L x + N(x) with diagonal L, when the field has it.
    fn semilinear(&self) -> Option<&dyn SemilinearField> {
        None
    }
}

/// Forwards every method of [`VectorField`] through a pointer type.
macro_rules! forward_vector_field {
    ($pointer:ty) => {
        impl<F: VectorField + ?Sized> VectorField for $pointer {
            fn dimension(&self) -> usize {
                (**self).dimension()
            }
            fn parameters(&self) -> &[ParameterSpec] {
                (**self).parameters()
            }
            fn eval(&self, x: &[f64], p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
                (**self).eval(x, p, dx)
            }
            fn eval_unchecked(
                &self,
                x: &[f64],
                p: &[f64],
                dx: &mut [f64],
            ) -> Result<(), FieldError> {
                (**self).eval_unchecked(x, p, dx)
            }
            fn jacobian(
                &self,
                x: &[f64],
                p: &[f64],
                jacobian: &mut DMatrix<f64>,
            ) -> Result<(), FieldError> {
                (**self).jacobian(x, p, jacobian)
            }
            fn parameter_derivative(
                &self,
                x: &[f64],
                p: &[f64],
                k: usize,
                out: &mut [f64],
            ) -> Result<(), FieldError> {
                (**self).parameter_derivative(x, p, k, out)
            }
            fn jacobian_vector_product(
                &self,
                x: &[f64],
                p: &[f64],
                v: &[f64],
                out: &mut [f64],
            ) -> Result<(), FieldError> {
                (**self).jacobian_vector_product(x, p, v, out)
            }
            fn has_analytic_jacobian_vector_product(&self) -> bool {
                (**self).has_analytic_jacobian_vector_product()
            }
            fn preconditioner(
                &self,
                x: &[f64],
                p: &[f64],
                shift: Complex<f64>,
            ) -> Option<Box<dyn Preconditioner + '_>> {
                (**self).preconditioner(x, p, shift)
            }
            fn has_analytic_jacobian(&self) -> bool {
                (**self).has_analytic_jacobian()
            }
            fn mean_field(&self) -> Option<&dyn MeanField> {
                (**self).mean_field()
            }
            fn semilinear(&self) -> Option<&dyn SemilinearField> {
                (**self).semilinear()
            }
        }
    };
}

forward_vector_field!(&F);
forward_vector_field!(Box<F>);
