//! Cluster states: (relative) equilibria in a fixed subspace, and their full stability.

use serde::Serialize;

use super::{Equilibrium, EquilibriumError, Newton, RelativeEquilibrium, Spectrum};
use crate::exponents::{
    integrity_matrix, synchronized_transverse_matrix, IntegrityRoute, TransverseError,
};
use crate::linalg::{
    eigenvalues, unstable_count, unstable_count_without_null, DMatrix, SmallVector,
};
use crate::model::Model;
use crate::reduce::ClusterField;
use crate::symmetry::{phase_rotation, Partition};

/// A cluster state: units in each cluster of `partition` share one value; for models with the
/// phase rotation a relative equilibrium rotating at `frequency`, otherwise an equilibrium.
///
/// Solved in the reduction to the partition's fixed subspace (k clusters: k d unknowns, not
/// N d), its stability in the full ensemble comes from the system-orbit exponents (the reduced
/// Jacobian) and each cluster's integrity exponents (perturbations that split it):
///
/// ```
/// use clusterfold_framework::equilibria::{ClusterState, Newton};
/// use clusterfold_framework::model::VectorField as _;
/// use clusterfold_framework::reduce::ClusterField;
/// use clusterfold_framework::symmetry::Partition;
/// use clusterfold_stuart_landau::StuartLandau;
///
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// // 16 mean-coupled Stuart-Landau oscillators at the paper's c2 = 2, alpha = 1.12.
/// let system = StuartLandau::ensemble(16)
///     .with("c2", 2.0)?
///     .with("alpha", 1.12)?
///     .with("beta", -2.0)?;
/// let p = system.parameters.values();
/// let newton = Newton::default();
///
/// // Synchrony, W_k = e^{-i c2 t}: a relative equilibrium rotating at omega = -c2.
/// let sync = ClusterState::solve_named(&system.model, "sync", p, &newton)?;
/// assert!((sync.frequency.unwrap() + 2.0).abs() < 1e-12);
/// // At beta = -2, between the transverse bifurcations of sync (beta ~ -2.71 and -1.29),
/// // its one cluster is unstable to splitting, with multiplicity N - 1 = 15 per exponent.
/// let field = ClusterField::new(&system.model, sync.partition.clone())?;
/// let stability = sync.stability(&field, p, 1e-9)?;
/// assert_eq!(stability.unstable_reduced, 0);
/// assert_eq!(stability.unstable_integrity, 15);
///
/// // A two-cluster state 12-4 from a guess, one unit state per cluster: stable at beta = -2.
/// // A worse guess converges to the trivial state W = 0, where the clusters coincide: a state
/// // of larger symmetry, which `solve` refuses.
/// let worse = ClusterState::solve(
///     &system.model,
///     Partition::new(&[12, 4])?,
///     &[1.0, 0.0, -0.6, 0.5],
///     None,
///     p,
///     &newton,
/// );
/// assert!(matches!(
///     worse,
///     Err(clusterfold_framework::equilibria::EquilibriumError::MergedClusters { first: 1, second: 2, .. })
/// ));
/// let state = ClusterState::solve(
///     &system.model,
///     Partition::new(&[12, 4])?,
///     &[0.82, 0.24, 1.10, -0.22],
///     None,
///     p,
///     &newton,
/// )?;
/// assert!(state.residual < 1e-10 && state.cluster_separation(2) > 0.1);
/// let field = ClusterField::new(&system.model, state.partition.clone())?;
/// assert_eq!(state.stability(&field, p, 1e-9)?.unstable, 0);
/// let full = state.full_state(2); // back to the 32 coordinates of the ensemble
/// assert_eq!(full.len(), system.model.dimension());
/// assert_eq!(&full[..2], &state.clusters[..2]);
/// # Ok(()) }
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct ClusterState {
    /// Which units cluster together.
    pub partition: Partition,
    /// One unit state per cluster (k d numbers).
    pub clusters: Vec<f64>,
    /// Rotation frequency, for relative equilibria.
    pub frequency: Option<f64>,
    /// Residual of the defining equations.
    pub residual: f64,
}

/// Integrity exponents of one cluster.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClusterIntegrity {
    /// Cluster index, counting from 0 (written counting from 1, as every output numbers
    /// clusters: `cluster` in special_points.csv, `Re W (cluster 1)` in headers).
    #[serde(serialize_with = "crate::symmetry::cluster_number::serialize")]
    pub cluster: usize,
    /// Its size n_j.
    pub size: usize,
    /// Multiplicity n_j - 1 of each exponent (1 on the transverse route).
    pub multiplicity: usize,
    /// The d exponents (eigenvalues of A_j - omega T in the co-rotating frame); on the
    /// transverse route of a model without S_N, all (N - 1) d transverse exponents.
    pub exponents: Spectrum,
    /// Exponents with positive real part, times the multiplicity.
    pub unstable: usize,
    /// How A_j was computed.
    pub route: IntegrityRoute,
}

/// Full stability of a cluster state.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClusterStability {
    /// Eigenvalues of the reduced field on Fix(Sigma) (co-rotating frame), neutral modes removed.
    pub system_orbit: Spectrum,
    /// The removed neutral eigenvalues (one per continuous symmetry), for the record.
    pub neutral: Spectrum,
    /// Integrity exponents of every cluster of size >= 2.
    pub integrity: Vec<ClusterIntegrity>,
    /// Unstable system-orbit directions.
    pub unstable_reduced: usize,
    /// Unstable transverse directions, over all clusters, with multiplicity.
    pub unstable_integrity: usize,
    /// All unstable directions of the full N-unit system.
    pub unstable: usize,
    /// Number of distinct states in the group orbit under S_N (N! / prod n_j!).
    pub orbit_size: f64,
}

impl ClusterState {
    /// Solves for the cluster state of `partition` near `guess` (one unit state per cluster),
    /// at parameters `p` of `model`.
    pub fn solve(
        model: &dyn Model,
        partition: Partition,
        guess: &[f64],
        frequency_guess: Option<f64>,
        p: &[f64],
        newton: &Newton,
    ) -> Result<Self, EquilibriumError> {
        let field = ClusterField::new(model, partition)?;
        Self::solve_reduced(&field, guess, frequency_guess, p, newton)
    }

    /// The model's named state (`sync`, `balanced`, ...) at parameters `p`: Newton from the
    /// model's own guess for it.
    pub fn solve_named(
        model: &dyn Model,
        name: &str,
        p: &[f64],
        newton: &Newton,
    ) -> Result<Self, EquilibriumError> {
        let guess = model.named_state(name, p)?;
        Self::solve(
            model,
            guess.partition,
            &guess.clusters,
            guess.frequency,
            p,
            newton,
        )
    }

    /// The same on an existing reduction (which may carry the cluster fraction `eps` in `p`).
    pub fn solve_reduced(
        field: &ClusterField<'_>,
        guess: &[f64],
        frequency_guess: Option<f64>,
        p: &[f64],
        newton: &Newton,
    ) -> Result<Self, EquilibriumError> {
        let partition = field.partition().clone();
        let rotating = field.symmetry().has_phase_rotation();
        let state = if rotating {
            let state = RelativeEquilibrium::solve(field, p, guess, frequency_guess, newton)?;
            Self {
                partition,
                clusters: state.state,
                frequency: Some(state.frequency),
                residual: state.residual,
            }
        } else {
            let state = Equilibrium::solve(field, p, guess, newton)?;
            Self {
                partition,
                clusters: state.state,
                frequency: None,
                residual: state.residual,
            }
        };
        state.check_isotropy(field.layout().unit_dimension, rotating)?;
        Ok(state)
    }

    /// A solution is the state asked for only if no two clusters coincide and, with the phase
    /// rotation, it is not the origin (which the rotation fixes): both within
    /// [`MERGED_STATE`](crate::tolerance::MERGED_STATE).
    fn check_isotropy(
        &self,
        unit_dimension: usize,
        rotating: bool,
    ) -> Result<(), EquilibriumError> {
        use crate::tolerance::MERGED_STATE;
        if let Some((first, second, distance)) = self.closest_clusters(unit_dimension) {
            if distance < MERGED_STATE {
                return Err(EquilibriumError::MergedClusters {
                    partition: self.partition.label(),
                    first: first + 1,
                    second: second + 1,
                    distance,
                });
            }
        }
        let size = self.clusters.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if rotating && size < MERGED_STATE {
            return Err(EquilibriumError::AtTheOrigin {
                partition: self.partition.label(),
                size,
            });
        }
        Ok(())
    }

    /// The full N-unit state.
    pub fn full_state(&self, unit_dimension: usize) -> Vec<f64> {
        let fixed = crate::symmetry::FixedSubspace::new(self.partition.clone(), unit_dimension);
        let mut x = vec![0.0; fixed.ambient_dimension()];
        fixed.embed(&self.clusters, &mut x);
        x
    }

    /// The smallest distance between two clusters' unit states: near zero when the state has
    /// collapsed onto a state of larger isotropy (for example two clusters merged into sync);
    /// infinite for one cluster.
    pub fn cluster_separation(&self, unit_dimension: usize) -> f64 {
        self.closest_clusters(unit_dimension)
            .map_or(f64::INFINITY, |(_, _, distance)| distance)
    }

    /// The two nearest clusters (numbered from 0) and their Euclidean distance; `None` for one
    /// cluster.
    fn closest_clusters(&self, unit_dimension: usize) -> Option<(usize, usize, f64)> {
        let unit = |k: usize| &self.clusters[k * unit_dimension..(k + 1) * unit_dimension];
        let clusters = self.clusters.len() / unit_dimension;
        let mut closest: Option<(usize, usize, f64)> = None;
        for i in 0..clusters {
            for j in i + 1..clusters {
                let distance = unit(i)
                    .iter()
                    .zip(unit(j))
                    .map(|(a, b)| (a - b).powi(2))
                    .sum::<f64>()
                    .sqrt();
                if closest.is_none_or(|(_, _, d)| distance < d) {
                    closest = Some((i, j, distance));
                }
            }
        }
        closest
    }

    /// Pairs of equal-size clusters whose unit states are related by a symmetry of the unit
    /// (equal, or, with the phase rotation, equal up to a common rotation of the complex
    /// coordinates). Such a pair means the state is also fixed by a swap of the two clusters
    /// (combined with a rotation): a larger, spatio-temporal isotropy, like the anti-phase state
    /// W_2 = -W_1 compared with the asymmetric states of the same partition.
    pub fn related_clusters(&self, model: &dyn Model, tolerance: f64) -> Vec<(usize, usize)> {
        related_clusters(model, self.partition.sizes(), &self.clusters, tolerance)
    }

    /// The co-rotating system-orbit Jacobian D_y f - omega T of the reduction at this state.
    fn system_orbit_matrix(
        &self,
        field: &ClusterField<'_>,
        p: &[f64],
    ) -> Result<DMatrix<f64>, EquilibriumError> {
        let n = field.dimension();
        let mut jacobian = DMatrix::zeros(n, n);
        field.jacobian(&self.clusters, p, &mut jacobian)?;
        if let Some(omega) = self.frequency {
            phase_rotation::co_rotate(field.layout(), omega, &mut jacobian);
        }
        Ok(jacobian)
    }

    /// The co-rotating integrity matrix A_j - omega T of `cluster`, for cluster weights
    /// `weights` (n_i / N, or a continuous fraction) and model parameters `q`, and how A_j was
    /// computed.
    pub fn co_rotating_integrity(
        &self,
        model: &dyn Model,
        weights: &[f64],
        q: &[f64],
        cluster: usize,
    ) -> Result<(DMatrix<f64>, IntegrityRoute), crate::model::FieldError> {
        let (mut a, route) =
            integrity_matrix(model, &self.partition, weights, &self.clusters, q, cluster)?;
        if let Some(omega) = self.frequency {
            phase_rotation::co_rotate(model.layout(), omega, &mut a);
        }
        Ok((a, route))
    }

    /// The co-rotating integrity matrix A_j - omega T of every cluster of size >= 2.
    fn integrity_matrices(
        &self,
        field: &ClusterField<'_>,
        p: &[f64],
    ) -> Result<Vec<IntegrityMatrix>, EquilibriumError> {
        let model = field.model();
        let weights = field.weights(p);
        let q = field.model_parameters(p);
        if !model.symmetry().permutes_units() {
            // Without S_N only the synchronized state reduces (ClusterField refuses the rest),
            // and its transverse modes are not copies of one small matrix.
            let units = self.partition.units();
            if units < 2 {
                return Ok(Vec::new());
            }
            let a = synchronized_transverse_matrix(model, &self.clusters, q, self.frequency)
                .map_err(|e| match e {
                    TransverseError::Field(e) => EquilibriumError::Field(e),
                    too_large => EquilibriumError::Transverse(too_large),
                })?;
            return Ok(vec![(0, units, a, 1, IntegrityRoute::Transverse)]);
        }
        let mut matrices = Vec::new();
        for (cluster, &size) in self.partition.sizes().iter().enumerate() {
            if size < 2 {
                continue;
            }
            let (a, route) = self.co_rotating_integrity(model, &weights, q, cluster)?;
            matrices.push((cluster, size, a, size - 1, route));
        }
        Ok(matrices)
    }

    /// System-orbit and integrity exponents at parameters `p` (model parameters, plus `eps`
    /// last when `field` has the cluster fraction).
    pub fn stability(
        &self,
        field: &ClusterField<'_>,
        p: &[f64],
        tolerance: f64,
    ) -> Result<ClusterStability, EquilibriumError> {
        let jacobian = self.system_orbit_matrix(field, p)?;
        let mut system_orbit = Spectrum::new(eigenvalues(&jacobian)?);
        let neutral =
            Spectrum::new(system_orbit.remove_neutral(field.symmetry().continuous_dimension()));
        let unstable_reduced = system_orbit.unstable(tolerance);
        let mut integrity = Vec::new();
        for (cluster, size, a, multiplicity, route) in self.integrity_matrices(field, p)? {
            let exponents = Spectrum::new(eigenvalues(&a)?);
            integrity.push(ClusterIntegrity {
                cluster,
                size,
                multiplicity,
                unstable: exponents.unstable(tolerance) * multiplicity,
                exponents,
                route,
            });
        }
        let unstable_integrity = integrity.iter().map(|c| c.unstable).sum();
        Ok(ClusterStability {
            system_orbit,
            neutral,
            unstable_reduced,
            unstable_integrity,
            unstable: unstable_reduced + unstable_integrity,
            integrity,
            orbit_size: self.partition.orbit_size(),
        })
    }

    /// Only the unstable counts of [`stability`](Self::stability): (system orbit, integrity with
    /// multiplicity), the exponents with real part above `tolerance`. Counted by the
    /// Routh-Hurwitz criterion (`linalg::unstable_count`) instead of computed, and with the
    /// neutral mode of the phase rotation removed exactly (the quotient by T y) rather than as
    /// the eigenvalue closest to zero: for stability maps, where only the counts are kept.
    pub fn unstable_counts(
        &self,
        field: &ClusterField<'_>,
        p: &[f64],
        tolerance: f64,
    ) -> Result<(usize, usize), EquilibriumError> {
        let jacobian = self.system_orbit_matrix(field, p)?;
        let reduced = if self.frequency.is_some() {
            let mut tangent = SmallVector::<32>::zeros(self.clusters.len());
            phase_rotation::generator(field.layout(), &self.clusters, &mut tangent);
            unstable_count_without_null(&jacobian, &tangent, tolerance)?
        } else {
            unstable_count(&jacobian, tolerance)?
        };
        let mut integrity = 0;
        for (_, _, a, multiplicity, _) in self.integrity_matrices(field, p)? {
            integrity += unstable_count(&a, tolerance)? * multiplicity;
        }
        Ok((reduced, integrity))
    }
}

/// [`ClusterState::related_clusters`] for unit states `clusters` of clusters of `sizes`,
/// without building a state (a scan asks this of every guess).
pub fn related_clusters(
    model: &dyn Model,
    sizes: &[usize],
    clusters: &[f64],
    tolerance: f64,
) -> Vec<(usize, usize)> {
    let layout = model.layout();
    let d = layout.unit_dimension;
    let rotate = model.symmetry().has_phase_rotation();
    let unit = |k: usize| &clusters[k * d..(k + 1) * d];
    let mut pairs = Vec::new();
    let mut rotated = SmallVector::<16>::zeros(d);
    for i in 0..sizes.len() {
        for j in i + 1..sizes.len() {
            if sizes[i] != sizes[j] {
                continue;
            }
            let (a, b) = (unit(i), unit(j));
            rotated.copy_from_slice(a);
            if rotate {
                // The rotation taking a's first complex coordinate onto b's.
                if let Some(&o) = layout.complex_offsets.first() {
                    // e^{i angle} = b_o conj(a_o) / (|a_o| |b_o|), no trigonometry.
                    let (re, im) = (
                        b[o] * a[o] + b[o + 1] * a[o + 1],
                        b[o + 1] * a[o] - b[o] * a[o + 1],
                    );
                    let norm = re.hypot(im);
                    let (cos, sin) = if norm > 0.0 {
                        (re / norm, im / norm)
                    } else {
                        (1.0, 0.0)
                    };
                    for &o in &layout.complex_offsets {
                        rotated[o] = cos * a[o] - sin * a[o + 1];
                        rotated[o + 1] = sin * a[o] + cos * a[o + 1];
                    }
                }
            }
            let scale = 1.0 + b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if rotated
                .iter()
                .zip(b)
                .all(|(x, y)| (x - y).abs() <= tolerance * scale)
            {
                pairs.push((i, j));
            }
        }
    }
    pairs
}

/// (cluster index, cluster size, co-rotating integrity matrix, how it was computed).
/// (cluster, size, co-rotating integrity matrix, multiplicity of each of its eigenvalues, route).
type IntegrityMatrix = (usize, usize, DMatrix<f64>, usize, IntegrityRoute);

use crate::model::VectorField as _;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::models::Brusselator;

    /// The nearest pair of clusters, counted from 0, the first of equally near pairs (in the
    /// order i < j): the pair a merged-clusters error names.
    #[test]
    fn the_closest_clusters_are_the_nearest_pair_and_the_first_of_equals() {
        let state = |sizes: &[usize], clusters: Vec<f64>| ClusterState {
            partition: Partition::new(sizes).unwrap(),
            clusters,
            frequency: None,
            residual: 0.0,
        };
        // Units (0, 0), (3, 4), (3, 4.5): pair (1, 2) at 0.5, the others at 5 and 5.41.
        let three = state(&[1, 1, 1], vec![0.0, 0.0, 3.0, 4.0, 3.0, 4.5]);
        assert_eq!(three.closest_clusters(2), Some((1, 2, 0.5)));
        assert_eq!(three.cluster_separation(2), 0.5);
        // Nearest first: (0, 0), (3, 4.5), (3, 4) puts the near pair last as well.
        let reordered = state(&[1, 1, 1], vec![3.0, 4.0, 0.0, 0.0, 3.0, 4.5]);
        assert_eq!(reordered.closest_clusters(2), Some((0, 2, 0.5)));
        // On a line at 0, 1, 2: (0, 1) and (1, 2) are both 1 apart; the first is named.
        let line = state(&[1, 1, 1], vec![0.0, 0.0, 1.0, 0.0, 2.0, 0.0]);
        assert_eq!(line.closest_clusters(2), Some((0, 1, 1.0)));
        // One cluster has no pair.
        let one = state(&[3], vec![1.0, 2.0]);
        assert_eq!(one.closest_clusters(2), None);
        assert_eq!(one.cluster_separation(2), f64::INFINITY);
    }

    #[test]
    fn a_solution_of_larger_symmetry_than_asked_is_refused() {
        // The Brusselator has no phase rotation: equal clusters of a 1-1 guess at the
        // synchronized equilibrium solve the reduced equations at once, but they are sync.
        let model = Brusselator::new(2);
        let p: Vec<f64> = model.parameters().iter().map(|s| s.default).collect();
        let [x, y] = Brusselator::equilibrium(&p);
        let newton = Newton::default();
        let merged = ClusterState::solve(
            &model,
            Partition::new(&[1, 1]).unwrap(),
            &[x, y, x, y],
            None,
            &p,
            &newton,
        );
        match merged {
            Err(EquilibriumError::MergedClusters {
                first: 1,
                second: 2,
                distance,
                ..
            }) => assert!(distance < 1e-12),
            other => panic!("expected merged clusters, got {other:?}"),
        }
        // The threshold: clusters 2e-6 apart pass, 5e-7 apart do not (MERGED_STATE = 1e-6).
        let apart = ClusterState {
            partition: Partition::new(&[1, 1]).unwrap(),
            clusters: vec![x, y, x + 2e-6, y],
            frequency: None,
            residual: 0.0,
        };
        assert!(apart.check_isotropy(2, false).is_ok());
        let closer = ClusterState {
            clusters: vec![x, y, x + 5e-7, y],
            ..apart.clone()
        };
        assert!(closer.check_isotropy(2, false).is_err());
        // With the phase rotation, the origin is fixed by it: refused, whatever the
        // partition; a state just off it is not.
        let origin = ClusterState {
            partition: Partition::new(&[2]).unwrap(),
            clusters: vec![5e-7, -5e-7],
            frequency: Some(0.0),
            residual: 0.0,
        };
        match origin.check_isotropy(2, true) {
            Err(EquilibriumError::AtTheOrigin { size, .. }) => assert_eq!(size, 5e-7),
            other => panic!("expected the origin, got {other:?}"),
        }
        assert!(origin.check_isotropy(2, false).is_ok());
        let off = ClusterState {
            clusters: vec![2e-6, 0.0],
            ..origin
        };
        assert!(off.check_isotropy(2, true).is_ok());
    }
}
