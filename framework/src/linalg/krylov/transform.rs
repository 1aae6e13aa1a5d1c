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
    /// `moved_to`. A mode of zero length, or one that the modes before it span (what is left
    /// of it after orthogonalisation is below sqrt(eps) = 1.5e-8 of its length: rounding, not a
    /// direction), is skipped: normalising that remainder would deflate a direction of noise.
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
            if length > f64::EPSILON.sqrt() * norm(mode) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::Identity;
    use nalgebra::DMatrix;

    fn diagonal(values: &[f64]) -> DMatrix<f64> {
        DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(values))
    }

    fn unit(n: usize, i: usize) -> Vec<f64> {
        (0..n).map(|j| f64::from(u8::from(i == j))).collect()
    }

    #[test]
    fn shift_invert_maps_each_eigenvalue_to_one_over_its_distance_from_the_shift() {
        let values = [1.0, 2.0, 3.0, -4.0];
        let a = diagonal(&values);
        let inverse = ShiftInvert::new(&a, &Identity, 2.5, Gmres::new(10, 100, 1e-13).unwrap());
        assert_eq!(inverse.dimension(), 4);
        let mut out = vec![0.0; 4];
        for (i, lambda) in values.iter().enumerate() {
            inverse.apply(&unit(4, i), &mut out).unwrap();
            let theta = 1.0 / (lambda - 2.5);
            for (j, value) in out.iter().enumerate() {
                let expected = if i == j { theta } else { 0.0 };
                assert!((value - expected).abs() < 1e-12, "column {i}: {out:?}");
            }
            let back = inverse.eigenvalue_of_operator(Complex::new(theta, 0.0));
            assert!((back - Complex::new(*lambda, 0.0)).norm() < 1e-14, "{back}");
        }
        // A complex theta maps back through 1 / theta as well.
        let back = inverse.eigenvalue_of_operator(Complex::new(0.0, 0.5));
        assert!((back - Complex::new(2.5, -2.0)).norm() < 1e-15, "{back}");
    }

    #[test]
    fn a_failed_inner_solve_is_reported_as_such() {
        // (A - 0) on a spread diagonal needs more than one GMRES product per solve.
        let a = diagonal(&[1.0, 2.0, 3.0, 5.0]);
        let inverse = ShiftInvert::new(&a, &Identity, 0.0, Gmres::new(1, 1, 1e-12).unwrap());
        let mut out = vec![0.0; 4];
        let error = inverse.apply(&[1.0; 4], &mut out).unwrap_err();
        assert!(
            matches!(&error, KrylovError::InnerSolve(inner) if matches!(**inner, KrylovError::NotConverged { .. })),
            "{error}"
        );
    }

    #[test]
    fn deflation_moves_the_spanned_modes_and_leaves_the_rest() {
        // A = diag(0, 0, 2, 3): its null space is spanned by e0 and e1, given here as
        // (2, 2, 0, 0) and (1, 0, 0, 0), plus a dependent copy and a zero vector that are
        // skipped.
        let a = diagonal(&[0.0, 0.0, 2.0, 3.0]);
        let modes = vec![
            vec![2.0, 2.0, 0.0, 0.0],
            vec![1.0, 0.0, 0.0, 0.0],
            vec![3.0, 3.0, 0.0, 0.0],
            vec![0.0; 4],
        ];
        let deflated = Deflated::new(&a, &modes, -0.75);
        assert_eq!((deflated.deflated(), deflated.dimension()), (2, 4));
        let mut out = vec![0.0; 4];
        for (i, expected) in [-0.75, -0.75, 2.0, 3.0].iter().enumerate() {
            deflated.apply(&unit(4, i), &mut out).unwrap();
            for (j, value) in out.iter().enumerate() {
                let want = if i == j { *expected } else { 0.0 };
                assert!((value - want).abs() < 1e-15, "column {i}: {out:?}");
            }
        }
    }
}
