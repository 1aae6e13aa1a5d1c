//! Which units of a state form clusters: the partition with membership, from the state alone.

use std::collections::HashMap;

use crate::symmetry::{Membership, PartitionError};

/// How clusters are told apart.
///
/// Units are points in R^d (d = the unit dimension; the complex plane for one complex
/// coordinate). With the resolution tau = `tolerance` x s, where s is the state's spread (the
/// largest distance of a unit from the mean unit, or the root-mean-square unit norm if that
/// is larger, so that a synchronized state is not split by rounding), units closer than tau
/// always share a cluster and units farther apart than 2 sqrt(d) tau share one only through
/// a chain of closer units. (The grouping is by connected cells of side tau, linear in the
/// number of units.) Clusters holding less than `min_fraction` of the units are then
/// dissolved into the nearest remaining cluster: on a field, the few points inside a domain
/// wall lie between the plateaus and belong to neither.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClusterDetection {
    /// The resolution relative to the state's spread.
    pub tolerance: f64,
    /// Clusters with a smaller share of the units are merged into their nearest neighbour.
    pub min_fraction: f64,
    /// How the clusters are numbered.
    pub order: ClusterOrder,
}

impl Default for ClusterDetection {
    /// tolerance 1e-2, no minimum fraction, numbered by size.
    fn default() -> Self {
        Self {
            tolerance: 1e-2,
            min_fraction: 0.0,
            order: ClusterOrder::Size,
        }
    }
}

/// The order of the detected clusters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClusterOrder {
    /// Largest number of units first (ties: larger amplitude first).
    Size,
    /// Largest amplitude |mean| first (ties: more units first).
    Amplitude,
}

/// One detected cluster.
#[derive(Debug, Clone, PartialEq)]
pub struct DetectedCluster {
    /// Number of units.
    pub size: usize,
    /// size / N.
    pub fraction: f64,
    /// The mean unit state of its members (d numbers).
    pub mean: Vec<f64>,
    /// The Euclidean norm of `mean` (|W| for a complex unit).
    pub amplitude: f64,
    /// The largest distance of a member from `mean`.
    pub radius: f64,
}

/// The clusters of a state.
#[derive(Debug, Clone, PartialEq)]
pub struct DetectedClusters {
    /// Which unit is in which cluster (clusters numbered as `clusters`).
    pub membership: Membership,
    /// The clusters in the requested order.
    pub clusters: Vec<DetectedCluster>,
    /// The resolution tau that was used.
    pub resolution: f64,
}

impl ClusterDetection {
    /// The clusters of the state `x` of units of dimension `d`.
    pub fn detect(&self, x: &[f64], d: usize) -> Result<DetectedClusters, PartitionError> {
        if d == 0 || x.is_empty() || !x.len().is_multiple_of(d) {
            return Err(PartitionError::Empty);
        }
        let units = x.len() / d;
        let unit = |k: usize| &x[k * d..(k + 1) * d];
        let mut mean = vec![0.0; d];
        for k in 0..units {
            for (m, v) in mean.iter_mut().zip(unit(k)) {
                *m += v / units as f64;
            }
        }
        let (mut spread, mut norm_squared): (f64, f64) = (0.0, 0.0);
        for k in 0..units {
            spread = spread.max(distance(unit(k), &mean));
            norm_squared += unit(k).iter().map(|v| v * v).sum::<f64>() / units as f64;
        }
        let scale = spread.max(norm_squared.sqrt());
        let resolution = if scale > 0.0 && scale.is_finite() {
            self.tolerance * scale
        } else {
            f64::MIN_POSITIVE
        };
        let mut labels = connected_cells(x, d, resolution);
        let mut clusters = summarize(x, d, &labels);
        // Dissolve clusters below the minimum share into the nearest kept one.
        let keep: Vec<bool> = clusters
            .iter()
            .map(|c| c.fraction >= self.min_fraction)
            .collect();
        if keep.iter().any(|&k| k) && keep.iter().any(|&k| !k) {
            for k in 0..units {
                if !keep[labels[k]] {
                    labels[k] = (0..clusters.len())
                        .filter(|&c| keep[c])
                        .min_by(|&a, &b| {
                            distance(unit(k), &clusters[a].mean)
                                .total_cmp(&distance(unit(k), &clusters[b].mean))
                        })
                        .expect("a kept cluster");
                }
            }
            clusters = summarize(x, d, &labels);
        }
        // Renumber in the requested order, dropping emptied clusters.
        let mut order: Vec<usize> = (0..clusters.len())
            .filter(|&c| clusters[c].size > 0)
            .collect();
        let by_size = |a: &DetectedCluster, b: &DetectedCluster| b.size.cmp(&a.size);
        let by_amplitude =
            |a: &DetectedCluster, b: &DetectedCluster| b.amplitude.total_cmp(&a.amplitude);
        order.sort_by(|&a, &b| {
            let (a, b) = (&clusters[a], &clusters[b]);
            match self.order {
                ClusterOrder::Size => by_size(a, b).then(by_amplitude(a, b)),
                ClusterOrder::Amplitude => by_amplitude(a, b).then(by_size(a, b)),
            }
        });
        let mut rank = vec![usize::MAX; clusters.len()];
        for (new, &old) in order.iter().enumerate() {
            rank[old] = new;
        }
        let membership = Membership::new(labels.iter().map(|&l| rank[l]).collect())?;
        let mut taken: Vec<Option<DetectedCluster>> = clusters.into_iter().map(Some).collect();
        let clusters = order
            .iter()
            .map(|&old| taken[old].take().expect("each cluster once"))
            .collect();
        Ok(DetectedClusters {
            membership,
            clusters,
            resolution,
        })
    }
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(u, v)| (u - v) * (u - v))
        .sum::<f64>()
        .sqrt()
}

/// Labels 0..k of the connected components of the occupied cells of side `resolution`
/// (cells touching at a face, an edge or a corner are connected), numbered by first unit.
fn connected_cells(x: &[f64], d: usize, resolution: f64) -> Vec<usize> {
    let units = x.len() / d;
    let cell_of = |k: usize| -> Vec<i64> {
        x[k * d..(k + 1) * d]
            .iter()
            .map(|v| (v / resolution).floor() as i64)
            .collect()
    };
    let mut cells: HashMap<Vec<i64>, usize> = HashMap::new();
    let mut unit_cell = Vec::with_capacity(units);
    for k in 0..units {
        let next = cells.len();
        unit_cell.push(*cells.entry(cell_of(k)).or_insert(next));
    }
    let mut parent: Vec<usize> = (0..cells.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let offsets = 3usize.pow(d as u32);
    let mut neighbour = vec![0i64; d];
    for (cell, &id) in &cells {
        for code in 0..offsets {
            let mut c = code;
            for (axis, n) in neighbour.iter_mut().enumerate() {
                *n = cell[axis] + (c % 3) as i64 - 1;
                c /= 3;
            }
            if let Some(&other) = cells.get(&neighbour) {
                let (a, b) = (root(&mut parent, id), root(&mut parent, other));
                if a != b {
                    parent[a.max(b)] = a.min(b);
                }
            }
        }
    }
    let mut label_of_root: HashMap<usize, usize> = HashMap::new();
    unit_cell
        .iter()
        .map(|&cell| {
            let r = root(&mut parent, cell);
            let next = label_of_root.len();
            *label_of_root.entry(r).or_insert(next)
        })
        .collect()
}

/// Size, fraction, mean, amplitude and radius of each label.
fn summarize(x: &[f64], d: usize, labels: &[usize]) -> Vec<DetectedCluster> {
    let count = labels.iter().max().map_or(0, |&m| m + 1);
    let units = labels.len();
    let mut clusters = vec![
        DetectedCluster {
            size: 0,
            fraction: 0.0,
            mean: vec![0.0; d],
            amplitude: 0.0,
            radius: 0.0,
        };
        count
    ];
    for (k, &l) in labels.iter().enumerate() {
        clusters[l].size += 1;
        for (m, v) in clusters[l].mean.iter_mut().zip(&x[k * d..(k + 1) * d]) {
            *m += v;
        }
    }
    for c in &mut clusters {
        if c.size > 0 {
            c.mean.iter_mut().for_each(|m| *m /= c.size as f64);
        }
        c.fraction = c.size as f64 / units as f64;
        c.amplitude = c.mean.iter().map(|v| v * v).sum::<f64>().sqrt();
    }
    for (k, &l) in labels.iter().enumerate() {
        let r = distance(&x[k * d..(k + 1) * d], &clusters[l].mean);
        clusters[l].radius = clusters[l].radius.max(r);
    }
    clusters
}

#[cfg(test)]
mod tests {
    use super::*;

    /// n1 units at a, n2 at b, each moved by a deterministic jitter of size `noise`.
    fn two_groups(n1: usize, a: [f64; 2], n2: usize, b: [f64; 2], noise: f64) -> Vec<f64> {
        (0..n1 + n2)
            .flat_map(|k| {
                let centre = if k < n1 { a } else { b };
                let phase = k as f64 * 2.399;
                [
                    centre[0] + noise * phase.cos(),
                    centre[1] + noise * phase.sin(),
                ]
            })
            .collect()
    }

    #[test]
    fn two_groups_are_found_with_their_sizes_means_and_amplitudes() {
        let x = two_groups(5, [1.0, 0.0], 11, [-0.3, 0.4], 1e-6);
        let found = ClusterDetection::default().detect(&x, 2).unwrap();
        assert_eq!(found.membership.partition().sizes(), &[11, 5]);
        let (first, second) = (&found.clusters[0], &found.clusters[1]);
        assert_eq!((first.size, second.size), (11, 5));
        assert!((first.amplitude - 0.5).abs() < 1e-5);
        assert!((second.amplitude - 1.0).abs() < 1e-5);
        assert!((first.fraction - 11.0 / 16.0).abs() < 1e-15);
        // The jitter has radius 1e-6 about the centre, whose distance from the mean is less.
        assert!(
            first.radius < 2e-6 && first.radius > 0.5e-6,
            "radius {}",
            first.radius
        );
        // Units 0..5 are the small cluster, numbered 1 in size order.
        assert!((0..5).all(|k| found.membership.cluster_of(k) == 1));
        assert!((5..16).all(|k| found.membership.cluster_of(k) == 0));
        let by_amplitude = ClusterDetection {
            order: ClusterOrder::Amplitude,
            ..ClusterDetection::default()
        }
        .detect(&x, 2)
        .unwrap();
        assert_eq!(by_amplitude.clusters[0].size, 5);
    }

    #[test]
    fn a_synchronized_state_with_rounding_noise_is_one_cluster() {
        let x = two_groups(8, [0.6, -0.8], 8, [0.6, -0.8], 1e-13);
        let found = ClusterDetection::default().detect(&x, 2).unwrap();
        assert_eq!(found.clusters.len(), 1);
        assert_eq!(found.clusters[0].size, 16);
    }

    #[test]
    fn groups_closer_than_the_resolution_merge_and_farther_ones_do_not() {
        // Spread ~ 0.5: tau = 5e-3. Groups 1e-3 apart merge; 0.05 apart stay apart.
        let close = two_groups(4, [1.0, 0.0], 4, [1.0, 1e-3], 0.0);
        assert_eq!(
            ClusterDetection::default()
                .detect(&close, 2)
                .unwrap()
                .clusters
                .len(),
            1
        );
        let mut far = two_groups(4, [1.0, 0.0], 4, [1.0, 0.05], 0.0);
        far.extend([-1.0, 0.0]);
        assert_eq!(
            ClusterDetection::default()
                .detect(&far, 2)
                .unwrap()
                .clusters
                .len(),
            3
        );
    }

    #[test]
    fn small_clusters_dissolve_into_the_nearest_large_one() {
        // 20 units at 1, 18 at -1, and two "wall" units at 0.8 and -0.6.
        let mut x = two_groups(20, [1.0, 0.0], 18, [-1.0, 0.0], 0.0);
        x.extend([0.8, 0.0, -0.6, 0.0]);
        let plain = ClusterDetection::default().detect(&x, 2).unwrap();
        assert_eq!(plain.clusters.len(), 4);
        let merged = ClusterDetection {
            min_fraction: 0.05,
            ..ClusterDetection::default()
        }
        .detect(&x, 2)
        .unwrap();
        assert_eq!(merged.membership.partition().sizes(), &[21, 19]);
        assert_eq!(merged.membership.cluster_of(38), 0);
        assert_eq!(merged.membership.cluster_of(39), 1);
    }

    #[test]
    fn states_without_units_are_refused() {
        assert!(ClusterDetection::default().detect(&[], 2).is_err());
        assert!(ClusterDetection::default()
            .detect(&[1.0, 2.0, 3.0], 2)
            .is_err());
    }
}
