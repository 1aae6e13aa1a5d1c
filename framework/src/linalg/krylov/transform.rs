//! Spectral transforms: operators whose dominant eigenvalues are the wanted ones of another.
//!
//! The rightmost eigenvalues of a stiff operator (a discretised diffusion term reaches
//! -4 d / dx^2) are tiny in magnitude next to its leftmost ones, so a Krylov method applied to
//! the operator itself finds the wrong end. Shift-invert maps lambda to
//! theta = 1 / (lambda - sigma): the eigenvalues nearest sigma become the largest. Neutral
//! modes of a symmetry (eigenvalue exactly 0 along the group orbit) are moved out of the way
//! by Wielandt deflation before the transform.

use nalgebra::Complex;

use super::{Gmres, KrylovError};
use crate::linalg::{axpy, dot, norm};
use crate::linalg::{LinearOperator, Preconditioner};

/// (A - sigma I)^-1, applied by preconditioned GMRES.
pub struct ShiftInvert<'a, A: ?Sized, P: ?Sized> {
    operator: &'a A,
    preconditioner: &'a P,
    sigma: f64,
    solver: Gmres,
}

struct Shifted<'a, A: ?Sized> {
    operator: &'a A,
    sigma: f64,
}

impl<A: LinearOperator + ?Sized> LinearOperator for Shifted<'_, A> {
    fn dimension(&self) -> usize {
        self.operator.dimension()
    }
    fn apply(&self, v: &[f64], out: &mut [f64]) -> Result<(), KrylovError> {
        self.operator.apply(v, out)?;
        axpy(-self.sigma, v, out);
        Ok(())
    }
}

impl<'a, A: LinearOperator + ?Sized, P: Preconditioner + ?Sized> ShiftInvert<'a, A, P> {
    /// (A - sigma)^-1 with inner solves by `solver`, preconditioned by `preconditioner` (an
    /// approximation of (A - sigma)^-1). The inner tolerance bounds the accuracy of the
    /// eigenvalues: choose it a little below the eigensolver's.
    pub fn new(operator: &'a A, preconditioner: &'a P, sigma: f64, solver: Gmres) -> Self {
        Self {
            operator,
            preconditioner,
            sigma,
            solver,
        }
    }

    /// lambda = sigma + 1 / theta: an eigenvalue of A from one of the transformed operator.
    pub fn eigenvalue_of_operator(&self, theta: Complex<f64>) -> Complex<f64> {
        Complex::new(self.sigma, 0.0) + theta.inv()
    }
}

impl<A: LinearOperator + ?Sized, P: Preconditioner + ?Sized> LinearOperator
    for ShiftInvert<'_, A, P>
{
    fn dimension(&self) -> usize {
        self.operator.dimension()
    }

    fn apply(&self, v: &[f64], out: &mut [f64]) -> Result<(), KrylovError> {
        let shifted = Shifted {
            operator: self.operator,
            sigma: self.sigma,
        };
        out.fill(0.0);
        self.solver
            .solve(&shifted, self.preconditioner, v, out)
            .map_err(|e| KrylovError::InnerSolve(Box::new(e)))?;
        Ok(())
    }
}

/// A - s V V^T (Wielandt deflation) for orthonormalised neutral modes V with A V = 0: the
/// eigenvalue 0 of each mode moves to -s, every other eigenvalue of A stays where it is.
pub struct Deflated<'a, A: ?Sized> {
    operator: &'a A,
    modes: Vec<Vec<f64>>,
    moved_to: f64,
}

impl<'a, A: LinearOperator + ?Sized> Deflated<'a, A> {
    /// Deflates `modes` (null vectors of `operator`, orthonormalised here) to the eigenvalue
    /// `moved_to`; a mode of zero length is an error of the caller and is skipped.
    pub fn new(operator: &'a A, modes: &[Vec<f64>], moved_to: f64) -> Self {
        let mut orthonormal: Vec<Vec<f64>> = Vec::with_capacity(modes.len());
        for mode in modes {
            let mut v = mode.clone();
            for _ in 0..2 {
                for u in &orthonormal {
                    axpy(-dot(u, &v), u, &mut v);
                }
            }
            let length = norm(&v);
            if length > 0.0 {
                v.iter_mut().for_each(|x| *x /= length);
                orthonormal.push(v);
            }
        }
        Self {
            operator,
            modes: orthonormal,
            moved_to,
        }
    }

    /// The number of modes deflated.
    pub fn deflated(&self) -> usize {
        self.modes.len()
    }
}

impl<A: LinearOperator + ?Sized> LinearOperator for Deflated<'_, A> {
    fn dimension(&self) -> usize {
        self.operator.dimension()
    }

    fn apply(&self, v: &[f64], out: &mut [f64]) -> Result<(), KrylovError> {
        self.operator.apply(v, out)?;
        for mode in &self.modes {
            axpy(self.moved_to * dot(mode, v), mode, out);
        }
        Ok(())
    }
}
