//! The tangent and the Newton corrector of a branch of periodic orbits on the arclength
//! hyperplane, with the bordered collocation systems solved by condensation
//! ([`CondensedFactorization`]) instead of dense LU.

use crate::continuation::arclength::{
    arclength_residual, corrector_newton, unit_tangent, CurveEquations,
};
use crate::continuation::ContinuationError;
use crate::equilibria::NewtonSystem;
#[cfg(test)]
use crate::linalg::DMatrix;
use crate::model::FieldError;

use super::condensation::CondensedFactorization;
use super::problem::PeriodicOrbitProblem;

impl CurveEquations for PeriodicOrbitProblem<'_> {
    /// The tangent from [dG; previous^T] t = [0; 1]; the determinant is not computed (NaN):
    /// the fold of cycles is located by the tangent's parameter component instead.
    fn tangent(&self, z: &[f64], previous: &[f64]) -> Result<(Vec<f64>, f64), ContinuationError> {
        let jacobian = self.jacobian_blocks(z)?;
        let factorization = CondensedFactorization::new(&jacobian, previous).map_err(|_| {
            ContinuationError::Singular {
                matrix: "bordered collocation Jacobian [dG; t^T]",
            }
        })?;
        let mut t = vec![0.0; z.len()];
        t[z.len() - 1] = 1.0;
        factorization.solve_in_place(&mut t);
        self.remember(z, factorization.blocks().clone());
        Ok((unit_tangent(t, previous), f64::NAN))
    }

    fn correct(
        &self,
        predicted: &[f64],
        t: &[f64],
        tolerance: f64,
        chord: bool,
    ) -> Option<(Vec<f64>, usize)> {
        let newton = corrector_newton(tolerance, chord);
        let mut system = Corrector {
            problem: self,
            predicted,
            t,
            factorization: None,
        };
        let solution = newton.solve_system(predicted, &mut system).ok()?;
        Some((solution.z, solution.iterations))
    }
}

/// G(w) = 0 with t . (w - predicted) = 0, for Newton.
struct Corrector<'p, 'a> {
    problem: &'p PeriodicOrbitProblem<'a>,
    predicted: &'p [f64],
    t: &'p [f64],
    factorization: Option<CondensedFactorization>,
}

impl NewtonSystem for Corrector<'_, '_> {
    fn residual(&mut self, w: &[f64], g: &mut [f64]) -> Result<(), FieldError> {
        let m = g.len() - 1;
        self.problem.residual(w, &mut g[..m])?;
        g[m] = arclength_residual(self.t, w, self.predicted);
        Ok(())
    }

    fn factor(&mut self, w: &[f64], _g: &mut [f64]) -> Result<bool, FieldError> {
        let jacobian = self.problem.jacobian_blocks(w)?;
        self.factorization = CondensedFactorization::new(&jacobian, self.t).ok();
        Ok(self.factorization.is_some())
    }

    fn solve_in_place(&self, b: &mut [f64]) {
        self.factorization
            .as_ref()
            .expect("factored before solving")
            .solve_in_place(b);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::VectorField;
    use crate::orbits::{monodromy, orbit_from_hopf, CollocationMesh};
    use crate::reduce::ClusterField;
    use crate::symmetry::Partition;
    use crate::testing::models::{NormalForm, NormalFormKind};

    /// The monodromy the tangent's factorization gives is the one of the variational matrices,
    /// for an orbit whose multiplier is not 1.
    #[test]
    fn the_tangents_factorization_gives_the_monodromy_of_the_variational_equation() {
        let model = NormalForm::new(NormalFormKind::Torus);
        let field = ClusterField::new(&model, Partition::new(&[1]).unwrap()).unwrap();
        let mesh = CollocationMesh::uniform(12, 3).unwrap();
        let origin = vec![0.0; model.dimension()];
        let mut problem = PeriodicOrbitProblem::new(field, 0, vec![0.0; 2], mesh, false);
        let (z, t) = orbit_from_hopf(&mut problem, &origin, 0.0, 0.0, 0.3, 1e-11).unwrap();
        let (tangent, _) = problem.tangent(&z, &t).unwrap();
        assert!(tangent.iter().all(|v| v.is_finite()));
        let kept = problem.monodromy(&z).unwrap();
        let matrices = problem.variational_matrices(&z).unwrap();
        let direct = monodromy(problem.mesh(), &matrices).unwrap();
        let difference = (&kept - &direct).abs().max();
        assert!(difference < 1e-10, "{kept} vs {direct}");
        let identity = DMatrix::<f64>::identity(kept.nrows(), kept.ncols());
        assert!((&direct - identity).abs().max() > 1e-2, "{direct}");
        // at another point the kept factorization is not used
        let mut other = z.clone();
        other[0] += 1e-3;
        let fresh = problem.monodromy(&other).unwrap();
        let matrices = problem.variational_matrices(&other).unwrap();
        assert_eq!(fresh, monodromy(problem.mesh(), &matrices).unwrap());
    }
}
