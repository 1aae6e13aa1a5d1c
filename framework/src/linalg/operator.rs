//! Linear maps given by their action: the matrix-free face of every Jacobian.
//!
//! A [`LinearOperator`] is anything that computes y = A v. Krylov solvers ([`Gmres`],
//! [`KrylovSchur`]) need nothing else, so a field of 10^5 unknowns is solved and its spectrum
//! computed without forming an n x n matrix. A [`Preconditioner`] approximates the inverse of
//! such an operator; models that know the inverse of their linear part supply one.
//!
//! [`Gmres`]: super::Gmres
//! [`KrylovSchur`]: super::KrylovSchur

use nalgebra::DMatrix;

use super::vector::norm;
use super::KrylovError;
use crate::model::VectorField;

/// y = A v for a square linear map A on R^n.
pub trait LinearOperator: Sync {
    /// n.
    fn dimension(&self) -> usize;

    /// Writes A v into `out`; `v.len() == out.len() == self.dimension()`. Fails when the
    /// field behind the operator cannot be evaluated, or an inner solve fails.
    fn apply(&self, v: &[f64], out: &mut [f64]) -> Result<(), KrylovError>;
}

/// An approximation M^-1 of the inverse of an operator, applied as y = M^-1 r.
///
/// Krylov methods converge in a number of iterations governed by the spectrum of A M^-1; a
/// preconditioner that captures the stiff part of A (for a spatially extended model: the
/// inverse of its diffusion operator) makes that number independent of the grid.
pub trait Preconditioner: Sync {
    /// Writes M^-1 r into `out`.
    fn apply(&self, r: &[f64], out: &mut [f64]);
}

/// The identity: no preconditioning.
#[derive(Debug, Clone, Copy, Default)]
pub struct Identity;

impl Preconditioner for Identity {
    fn apply(&self, r: &[f64], out: &mut [f64]) {
        out.copy_from_slice(r);
    }
}

impl<P: Preconditioner + ?Sized> Preconditioner for &P {
    fn apply(&self, r: &[f64], out: &mut [f64]) {
        (**self).apply(r, out)
    }
}

impl<P: Preconditioner + ?Sized> Preconditioner for Box<P> {
    fn apply(&self, r: &[f64], out: &mut [f64]) {
        (**self).apply(r, out)
    }
}

impl<A: LinearOperator + ?Sized> LinearOperator for &A {
    fn dimension(&self) -> usize {
        (**self).dimension()
    }
    fn apply(&self, v: &[f64], out: &mut [f64]) -> Result<(), KrylovError> {
        (**self).apply(v, out)
    }
}

/// A dense matrix as an operator (tests, and the bridge from small assembled Jacobians).
impl LinearOperator for DMatrix<f64> {
    fn dimension(&self) -> usize {
        self.nrows()
    }
    fn apply(&self, v: &[f64], out: &mut [f64]) -> Result<(), KrylovError> {
        out.fill(0.0);
        for (j, &vj) in v.iter().enumerate() {
            if vj != 0.0 {
                for (o, a) in out.iter_mut().zip(self.column(j).iter()) {
                    *o += a * vj;
                }
            }
        }
        Ok(())
    }
}

/// A linear map v -> T v written into its second argument: a symmetry generator.
pub type TangentMap<'a> = dyn Fn(&[f64], &mut [f64]) + Sync + 'a;

/// The Jacobian J(x; p) of a field at one point, as the operator v -> J v, in a frame rotating
/// with the model's continuous symmetries: v -> J v - sum_j omega_j T_j v.
///
/// f(x) is evaluated once, when the operator is built. A field with an analytic J(x)v (see
/// [`VectorField::has_analytic_jacobian_vector_product`]) is asked for it; otherwise each
/// product is the forward difference (f(x + h v) - f(x)) / h with h = sqrt(eps) (1 + |x|) / |v|:
/// one evaluation per product, with an error of order sqrt(eps) relative to |J v|.
pub struct JacobianOperator<'a, F: VectorField + ?Sized> {
    field: &'a F,
    x: &'a [f64],
    p: &'a [f64],
    fx: Vec<f64>,
    frame: Vec<(f64, Box<TangentMap<'a>>)>,
}

impl<'a, F: VectorField + ?Sized> JacobianOperator<'a, F> {
    /// J(x; p) of `field`.
    pub fn new(field: &'a F, x: &'a [f64], p: &'a [f64]) -> Result<Self, crate::model::FieldError> {
        let mut fx = vec![0.0; field.dimension()];
        if !field.has_analytic_jacobian_vector_product() {
            field.eval(x, p, &mut fx)?;
        }
        Ok(Self {
            field,
            x,
            p,
            fx,
            frame: Vec::new(),
        })
    }

    /// Subtracts omega T v from every product, T a linear generator written by `generator`
    /// (`generator(v, out)` writes T v): the linearisation in the frame moving with that
    /// symmetry at speed omega.
    pub fn co_moving(
        mut self,
        omega: f64,
        generator: impl Fn(&[f64], &mut [f64]) + Sync + 'a,
    ) -> Self {
        self.frame.push((omega, Box::new(generator)));
        self
    }

    /// f(x; p), when it was evaluated (for fields without an analytic J(x)v).
    pub fn value(&self) -> Option<&[f64]> {
        (!self.field.has_analytic_jacobian_vector_product()).then_some(&self.fx[..])
    }
}

impl<F: VectorField + ?Sized> LinearOperator for JacobianOperator<'_, F> {
    fn dimension(&self) -> usize {
        self.field.dimension()
    }

    fn apply(&self, v: &[f64], out: &mut [f64]) -> Result<(), KrylovError> {
        if self.field.has_analytic_jacobian_vector_product() {
            self.field.jacobian_vector_product(self.x, self.p, v, out)?;
        } else {
            let v_norm = norm(v);
            if v_norm == 0.0 {
                out.fill(0.0);
            } else {
                let h = SQRT_EPSILON * (1.0 + norm(self.x)) / v_norm;
                let shifted: Vec<f64> = self.x.iter().zip(v).map(|(x, v)| x + h * v).collect();
                self.field.eval(&shifted, self.p, out)?;
                for (o, f) in out.iter_mut().zip(&self.fx) {
                    *o = (*o - f) / h;
                }
            }
        }
        if !self.frame.is_empty() {
            let mut tangent = vec![0.0; v.len()];
            for (omega, generator) in &self.frame {
                generator(v, &mut tangent);
                for (o, t) in out.iter_mut().zip(&tangent) {
                    *o -= omega * t;
                }
            }
        }
        Ok(())
    }
}

/// sqrt(eps) for f64: the forward-difference step that balances truncation against rounding.
pub(crate) const SQRT_EPSILON: f64 = 1.490_116_119_384_765_6e-8;
