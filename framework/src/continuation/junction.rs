//! Junctions: where a branch of cluster states runs into a state with two of its clusters
//! merged.
//!
//! A branch of the partition (.., n_i, .., n_j, ..) that reaches a state with y_i = y_j meets
//! there a branch of the coarser partition with the merged cluster of n_i + n_j units (sync,
//! for two clusters). In the finer reduction that is a branch point; in the coarser one it is
//! a transverse point: an integrity exponent of the merged cluster vanishes, the direction that
//! splits it into n_i and n_j units. The coarse description is the regular one, so a junction
//! is located, and continued in two parameters, as that transverse point:
//!
//! ```text
//! G_coarse(y, omega, lambda) = 0,   det(A_merged(y, omega, lambda) - omega T) = 0,
//! ```
//!
//! m + 1 equations in the m + 1 unknowns (y, omega, lambda) of the coarse branch.

use super::{ClusterBranchProblem, SpecialKind, SpecialPoint};
use crate::equilibria::{ClusterState, Newton};
use crate::linalg::DMatrix;
use crate::model::{FieldError, Model as _, VectorField as _};
use crate::reduce::ClusterField;
use crate::symmetry::Partition;

pub(super) use crate::tolerance::JUNCTION;

/// The closest pair of clusters (i < j) and their distance max |y_i - y_j| relative to
/// 1 + max |y|.
pub(super) fn closest_pair(d: usize, clusters: &[f64]) -> Option<(usize, usize, f64)> {
    let k = clusters.len() / d;
    let scale = 1.0 + clusters.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let unit = |c: usize| &clusters[c * d..(c + 1) * d];
    (0..k)
        .flat_map(|i| (i + 1..k).map(move |j| (i, j)))
        .map(|(i, j)| {
            let distance = unit(i)
                .iter()
                .zip(unit(j))
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            (i, j, distance / scale)
        })
        .min_by(|a, b| a.2.total_cmp(&b.2))
}

/// The co-rotating integrity matrix A_j - omega T of `cluster` at z of `problem`.
pub(super) fn co_rotating_integrity(
    problem: &ClusterBranchProblem<'_>,
    z: &[f64],
    cluster: usize,
) -> Result<DMatrix<f64>, FieldError> {
    let p = problem.parameters_at(z);
    let field = problem.field();
    let (a, _) = problem.state(z).co_rotating_integrity(
        problem.model(),
        &field.weights(&p),
        field.model_parameters(&p),
        cluster,
    )?;
    Ok(a)
}

/// A junction of a branch of `fine` with the branch of the coarser partition in which
/// clusters `first` and `other` are one.
pub(super) struct Junction<'a> {
    /// The coarse branch problem (same continued parameter and base point).
    pub(super) problem: ClusterBranchProblem<'a>,
    /// The merged cluster's index in the coarse partition (= `first`).
    pub(super) cluster: usize,
    first: usize,
    other: usize,
    fine: Partition,
    unit_dimension: usize,
}

impl<'a> Junction<'a> {
    /// The junction near z of `problem` at clusters `first` < `other` (nearly equal there), and
    /// the coarse z: the merged cluster at the mean of the two. `None` for a reduction whose
    /// cluster fraction is a parameter (the coarse reduction would have no fraction).
    pub(super) fn near(
        problem: &ClusterBranchProblem<'a>,
        z: &[f64],
        first: usize,
        other: usize,
    ) -> Option<(Self, Vec<f64>)> {
        let field = problem.field();
        if field.has_cluster_fraction() {
            return None;
        }
        let d = field.layout().unit_dimension;
        let state = problem.state(z);
        let mut sizes = state.partition.sizes().to_vec();
        sizes[first] += sizes.remove(other);
        let coarse = ClusterField::new(field.model(), Partition::new(&sizes).ok()?).ok()?;
        let mut clusters = state.clusters.clone();
        for c in 0..d {
            clusters[first * d + c] = 0.5 * (clusters[first * d + c] + clusters[other * d + c]);
        }
        clusters.drain(other * d..(other + 1) * d);
        let coarse_problem = ClusterBranchProblem::new(
            coarse,
            problem.parameter(),
            problem.parameters_at(z),
            &clusters,
        );
        let coarse_state = ClusterState {
            partition: coarse_problem.field().partition().clone(),
            clusters,
            frequency: state.frequency,
            residual: 0.0,
        };
        let coarse_z = coarse_problem.pack(&coarse_state, z[z.len() - 1]);
        Some((
            Self {
                problem: coarse_problem,
                cluster: first,
                first,
                other,
                fine: state.partition,
                unit_dimension: d,
            },
            coarse_z,
        ))
    }

    /// The kind of the coarse branch's special point at the junction.
    pub(super) fn transverse_kind(&self) -> SpecialKind {
        SpecialKind::Transverse {
            cluster: self.cluster,
            frequency: 0.0,
        }
    }

    /// A coarse state written in the fine partition's clusters (the merged cluster's state in
    /// both places).
    pub(super) fn split(&self, state: ClusterState) -> ClusterState {
        let d = self.unit_dimension;
        let mut clusters = state.clusters;
        let merged: Vec<f64> = clusters[self.first * d..(self.first + 1) * d].to_vec();
        clusters.splice(self.other * d..self.other * d, merged);
        ClusterState {
            partition: self.fine.clone(),
            clusters,
            ..state
        }
    }

    /// Newton from the coarse `z` on G_coarse = 0, det(A_merged - omega T) = 0, the parameter
    /// free: the junction's coarse z.
    pub(super) fn locate(&self, z: &[f64]) -> Option<Vec<f64>> {
        let m = self.problem.unknowns();
        let residual = |w: &[f64], g: &mut [f64]| -> Result<(), FieldError> {
            self.problem.residual(w, &mut g[..m])?;
            g[m] = co_rotating_integrity(&self.problem, w, self.cluster)?.determinant();
            Ok(())
        };
        let newton = Newton {
            tolerance: 1e-10,
            max_iterations: 30,
            ..Newton::default()
        };
        let solution = newton.solve(z, |w, g, jacobian| {
            residual(w, g)?;
            if let Some(jacobian) = jacobian {
                let (mut shifted, mut plus, mut minus) =
                    (w.to_vec(), vec![0.0; m + 1], vec![0.0; m + 1]);
                for j in 0..=m {
                    let h = 6.055_454_452_393_339_5e-6 * w[j].abs().max(1.0);
                    shifted[j] = w[j] + h;
                    residual(&shifted, &mut plus)?;
                    shifted[j] = w[j] - h;
                    residual(&shifted, &mut minus)?;
                    shifted[j] = w[j];
                    for i in 0..=m {
                        jacobian[(i, j)] = (plus[i] - minus[i]) / (2.0 * h);
                    }
                }
            }
            Ok(())
        });
        solution.ok().map(|s| s.z)
    }
}

/// The junction a branch of `problem` ran into near z (two clusters merged), located as the
/// transverse point of the merged cluster and reported as a branch point of the branch, in its
/// own clusters; `unstable` is the count at the last point before it (the branch ends there, so
/// it is also the count recorded after).
pub(super) fn junction_point(
    problem: &ClusterBranchProblem<'_>,
    z: &[f64],
    tangent: &[f64],
    unstable: usize,
) -> Option<SpecialPoint> {
    let d = problem.field().layout().unit_dimension;
    let n = problem.field().dimension();
    // The branch stopped because two clusters met: the closest pair is the one merging.
    let (first, other, _) = closest_pair(d, &z[..n])?;
    let (junction, coarse_z) = Junction::near(problem, z, first, other)?;
    let located = junction.locate(&coarse_z)?;
    let lambda = located[located.len() - 1];
    // The located point must be the junction this branch was heading for, not another one.
    if (lambda - z[z.len() - 1]).abs() > 0.1 * (1.0 + lambda.abs()) {
        return None;
    }
    let state = junction.split(junction.problem.state(&located));
    Some(SpecialPoint {
        kind: SpecialKind::BranchPoint,
        parameter: lambda,
        z: problem.pack(&state, lambda),
        state,
        unstable_before: unstable,
        unstable_after: unstable,
        tangent: tangent.to_vec(),
        refinement: super::Refinement::Converged,
    })
}
