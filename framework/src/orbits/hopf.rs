//! The first periodic orbit of the branch born at a Hopf point.
//!
//! At a Hopf point the (co-rotating) Jacobian A = D f(y0) - omega R has eigenvalues +- i beta.
//! With A v = i beta v, v = a + i b, the orbits born there are to first order
//!
//! ```text
//! x(tau) = y0 + eps Re(v e^(2 pi i tau)) = y0 + eps (a cos 2 pi tau - b sin 2 pi tau),
//! T = 2 pi / beta,
//! ```
//!
//! and the branch of orbits leaves the family of constant orbits y0 along that profile, on
//! either side of the Hopf parameter (super- or subcritical): the corrector, on the hyperplane
//! through the predicted orbit normal to the profile, finds the orbit of amplitude eps on
//! whichever side it lies.

use crate::continuation::arclength::CurveEquations;
use crate::linalg::{eigenvalues, DMatrix, LuFactorization};
use crate::model::{Model, VectorField};

use super::problem::PeriodicOrbitProblem;
use super::OrbitError;

/// The orbit of (L2, over the period) amplitude `amplitude` born at the Hopf point of the equilibrium `y0`
/// (rotating with `frequency` in the co-rotating frame) at parameter `lambda`, corrected onto
/// the collocation equations, with the unit tangent it leaves along; the problem's reference
/// is moved to it.
pub fn orbit_from_hopf(
    problem: &mut PeriodicOrbitProblem<'_>,
    y0: &[f64],
    frequency: f64,
    lambda: f64,
    amplitude: f64,
    tolerance: f64,
) -> Result<(Vec<f64>, Vec<f64>), OrbitError> {
    let n = problem.dimension();
    let p = problem.parameters_at(&[lambda]);
    let mut a = DMatrix::zeros(n, n);
    problem.field().jacobian(y0, &p, &mut a)?;
    if problem.is_co_rotating() {
        a -=
            frequency * crate::symmetry::phase_rotation::generator_matrix(problem.field().layout());
    }
    let beta = hopf_frequency(&a)?;
    let (re, im) = critical_eigenvector(&a, beta)?;
    let mesh = problem.mesh().clone();
    let mut shape = vec![0.0; problem.profile_length()];
    for node in 0..mesh.nodes() {
        let angle = 2.0 * std::f64::consts::PI * mesh.node_time(node);
        let (s, c) = angle.sin_cos();
        for i in 0..n {
            shape[node * n + i] = re[i] * c - im[i] * s;
        }
    }
    let period = 2.0 * std::f64::consts::PI / beta;
    let constant: Vec<f64> = (0..mesh.nodes()).flat_map(|_| y0.iter().copied()).collect();
    let base = problem.pack(&constant, period, frequency, lambda);
    leave_along(problem, &base, &shape, amplitude, tolerance).ok_or(OrbitError::HopfStart {
        lambda,
        reason: "the corrector did not converge onto the orbit of the chosen amplitude".into(),
    })
}

/// The first orbit of a branch that leaves the solution family through `base` (a branch point
/// of the collocation equations: constant orbits at a Hopf point, the orbit traversed twice at
/// a period doubling) along the node profile `shape`: the solution on the hyperplane through
/// base + amplitude t normal to t, with t the shape as a unit vector in z, and t. The
/// problem's reference is moved to the solution; `None` where the corrector fails.
pub(super) fn leave_along(
    problem: &mut PeriodicOrbitProblem<'_>,
    base: &[f64],
    shape: &[f64],
    amplitude: f64,
    tolerance: f64,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let mut tangent = problem.pack(shape, 0.0, 0.0, 0.0);
    let length = tangent.iter().map(|v| v * v).sum::<f64>().sqrt();
    tangent.iter_mut().for_each(|v| *v /= length);
    let predicted: Vec<f64> = base
        .iter()
        .zip(&tangent)
        .map(|(z, t)| z + amplitude * t)
        .collect();
    problem.set_reference(&predicted);
    let (z, _) = problem.correct(&predicted, &tangent, tolerance, false)?;
    problem.set_reference(&z);
    Some((z, tangent))
}

/// beta > 0 of the eigenvalue pair of `a` closest to the imaginary axis (zero eigenvalues of
/// the symmetry are not a pair).
fn hopf_frequency(a: &DMatrix<f64>) -> Result<f64, OrbitError> {
    let values = eigenvalues(a).map_err(|e| OrbitError::HopfStart {
        lambda: f64::NAN,
        reason: e.to_string(),
    })?;
    values
        .iter()
        .filter(|mu| mu.im > 1e-8)
        .min_by(|x, y| x.re.abs().total_cmp(&y.re.abs()))
        .map(|mu| mu.im)
        .ok_or_else(|| OrbitError::HopfStart {
            lambda: f64::NAN,
            reason: "the Jacobian has no complex eigenvalue pair".into(),
        })
}

/// (a, b) with A (a + i b) = i beta (a + i b), the kernel of the real form
/// [[A, beta I], [-beta I, A]] (whose kernel is two-dimensional: v and i v), by inverse
/// iteration with a small shift.
fn critical_eigenvector(a: &DMatrix<f64>, beta: f64) -> Result<(Vec<f64>, Vec<f64>), OrbitError> {
    let n = a.nrows();
    let mut lu = LuFactorization::new(2 * n);
    let shift = 1e-9 * (a.norm() + beta);
    {
        let k = lu.matrix_mut();
        for i in 0..n {
            for j in 0..n {
                k[(i, j)] = a[(i, j)];
                k[(n + i, n + j)] = a[(i, j)];
            }
            k[(i, n + i)] = beta;
            k[(n + i, i)] = -beta;
            k[(i, i)] -= shift;
            k[(n + i, n + i)] -= shift;
        }
    }
    lu.factor().map_err(|_| OrbitError::HopfStart {
        lambda: f64::NAN,
        reason: "the critical eigenvector could not be computed (exactly singular shift)".into(),
    })?;
    let mut w: Vec<f64> = (0..2 * n).map(|i| 1.0 + 0.1 * i as f64).collect();
    for _ in 0..3 {
        lu.solve_in_place(&mut w);
        let norm = w.iter().map(|v| v * v).sum::<f64>().sqrt();
        w.iter_mut().for_each(|v| *v /= norm);
    }
    Ok((w[..n].to_vec(), w[n..].to_vec()))
}
