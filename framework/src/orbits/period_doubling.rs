//! The first orbit of the branch born at a period doubling.
//!
//! At a period doubling the monodromy has the eigenvalue -1 with eigenvector v0; the Floquet
//! mode v(tau) (the solution of the variational equation from v0) changes sign over one period,
//! v(1) = -v0, so over two periods it is periodic. The orbit traversed twice, on the mesh of
//! [0, 1] halved and repeated, is a solution of the collocation equations with period 2T, and
//! the branch of period-doubled orbits leaves it along
//!
//! ```text
//! phi(tau) = v(2 tau) on [0, 1/2],   phi(tau) = -v(2 tau - 1) on [1/2, 1].
//! ```

use crate::linalg::null_vectors;

use super::floquet::{monodromy, propagate};
use super::hopf::leave_along;
use super::mesh::CollocationMesh;
use super::problem::PeriodicOrbitProblem;
use super::{OrbitError, OrbitSpecialKind, OrbitSpecialPoint};

/// The problem on the doubled mesh and the orbit of amplitude `amplitude` (L2 over the doubled
/// period) of the branch born at the period doubling `point` of a branch of `problem`, with
/// the unit tangent it leaves along.
pub fn orbit_from_period_doubling<'a>(
    problem: &PeriodicOrbitProblem<'a>,
    point: &OrbitSpecialPoint,
    amplitude: f64,
    tolerance: f64,
) -> Result<(PeriodicOrbitProblem<'a>, Vec<f64>, Vec<f64>), OrbitError> {
    let lambda = point.z[point.z.len() - 1];
    let failure = |reason: &str| OrbitError::PeriodDoublingStart {
        lambda,
        reason: reason.into(),
    };
    if point.kind != OrbitSpecialKind::PeriodDoubling {
        return Err(failure("the point is not a period doubling"));
    }
    let single = problem.with_mesh(point.mesh.clone());
    let n = single.dimension();
    let matrices = single.variational_matrices(&point.z)?;
    let mut shifted = monodromy(&point.mesh, &matrices)?;
    for i in 0..n {
        shifted[(i, i)] += 1.0;
    }
    let (v0, _) = null_vectors(&shifted).ok_or_else(|| failure("no eigenvector of -1"))?;
    let mode = propagate(&point.mesh, &matrices, &v0)?;
    let breakpoints = point.mesh.breakpoints();
    let doubled_breakpoints: Vec<f64> = breakpoints
        .iter()
        .map(|b| 0.5 * b)
        .chain(breakpoints[1..].iter().map(|b| 0.5 + 0.5 * b))
        .collect();
    let mesh = CollocationMesh::new(doubled_breakpoints, point.mesh.degree())?;
    let mut doubled = problem.with_mesh(mesh);
    let profile = single.profile(&point.z);
    let twice: Vec<f64> = profile.iter().chain(&profile).copied().collect();
    let shape: Vec<f64> = mode
        .iter()
        .copied()
        .chain(mode.iter().map(|v| -v))
        .collect();
    let base = doubled.pack(
        &twice,
        2.0 * single.period(&point.z),
        single.frequency(&point.z),
        lambda,
    );
    let (z, tangent) = leave_along(&mut doubled, &base, &shape, amplitude, tolerance)
        .ok_or_else(|| failure("the corrector did not converge onto the doubled orbit"))?;
    Ok((doubled, z, tangent))
}
