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
/// number of units.) With a positive `min_fraction` (a field) the clusters are instead the
/// basins of the local maxima of the number of units per cell: a domain wall is a trail of
/// points from one plateau's value to the other's, sparse in the middle and dense near the
/// plateaus, which connectivity would chain into one cluster. Clusters holding less than
/// `min_fraction` of the units are then dissolved into the nearest remaining cluster.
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
        // On a field (a minimum share given) the clusters are the density's peaks: the
        // walls are trails of points between the plateaus that would chain them together.
        let cells = Cells::new(x, d, resolution);
        let mut labels = if self.min_fraction > 0.0 {
            density_basins(&cells)
        } else {
            connected_cells(&cells)
        };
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

/// The cells of side `resolution` the units fall in: each unit's cell index, the cells'
/// integer coordinates, and how many units each holds.
struct Cells {
    of_unit: Vec<usize>,
    coordinates: Vec<Vec<i64>>,
    counts: Vec<usize>,
    index: HashMap<Vec<i64>, usize>,
}

impl Cells {
    fn new(x: &[f64], d: usize, resolution: f64) -> Self {
        let mut cells = Cells {
            of_unit: Vec::with_capacity(x.len() / d),
            coordinates: Vec::new(),
            counts: Vec::new(),
            index: HashMap::new(),
        };
        for unit in x.chunks_exact(d) {
            let key: Vec<i64> = unit
                .iter()
                .map(|v| (v / resolution).floor() as i64)
                .collect();
            let next = cells.coordinates.len();
            let id = *cells.index.entry(key.clone()).or_insert(next);
            if id == next {
                cells.coordinates.push(key);
                cells.counts.push(0);
            }
            cells.counts[id] += 1;
            cells.of_unit.push(id);
        }
        cells
    }

    /// The occupied cells touching `cell` at a face, an edge or a corner, and itself.
    fn neighbourhood(&self, cell: usize) -> impl Iterator<Item = usize> + '_ {
        self.within(cell, 1)
    }

    /// The occupied cells at most `reach` cells away from `cell` along every axis.
    fn within(&self, cell: usize, reach: i64) -> impl Iterator<Item = usize> + '_ {
        let d = self.coordinates[cell].len();
        let width = (2 * reach + 1) as usize;
        (0..width.pow(d as u32)).filter_map(move |code| {
            let mut c = code;
            let key: Vec<i64> = self.coordinates[cell]
                .iter()
                .map(|&k| {
                    let shifted = k + (c % width) as i64 - reach;
                    c /= width;
                    shifted
                })
                .collect();
            self.index.get(&key).copied()
        })
    }

    /// Labels per unit from a label per cell, renumbered 0..k by first unit.
    fn label_units(&self, cell_label: &[usize]) -> Vec<usize> {
        let mut renumber: HashMap<usize, usize> = HashMap::new();
        self.of_unit
            .iter()
            .map(|&cell| {
                let next = renumber.len();
                *renumber.entry(cell_label[cell]).or_insert(next)
            })
            .collect()
    }
}

fn root(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// Labels of the connected components of the occupied cells.
fn connected_cells(cells: &Cells) -> Vec<usize> {
    let mut parent: Vec<usize> = (0..cells.counts.len()).collect();
    for cell in 0..cells.counts.len() {
        for other in cells.neighbourhood(cell) {
            let (a, b) = (root(&mut parent, cell), root(&mut parent, other));
            if a != b {
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let roots: Vec<usize> = (0..parent.len()).map(|c| root(&mut parent, c)).collect();
    cells.label_units(&roots)
}

/// Half-width, in cells, of the box the density of a field's units is counted in.
const SMOOTHING: i64 = 2;

/// Labels of the basins of the density's local maxima: every occupied cell points to the
/// densest cell of its neighbourhood (ties broken by coordinates, so there are no cycles), and
/// the cells that point to themselves are the maxima. Along a smooth domain wall the density
/// of points falls away from each plateau's value, so each plateau is one maximum and the wall
/// points climb to the nearer one.
fn density_basins(cells: &Cells) -> Vec<usize> {
    // The density: units within SMOOTHING cells along every axis, which keeps the count
    // noise of a sparse trail from making maxima of its own.
    let density: Vec<usize> = (0..cells.counts.len())
        .map(|cell| cells.within(cell, SMOOTHING).map(|c| cells.counts[c]).sum())
        .collect();
    let rank = |c: usize| (density[c], std::cmp::Reverse(&cells.coordinates[c]));
    let uphill: Vec<usize> = (0..cells.counts.len())
        .map(|cell| {
            cells
                .neighbourhood(cell)
                .max_by(|&a, &b| rank(a).cmp(&rank(b)))
                .unwrap_or(cell)
        })
        .collect();
    let peaks: Vec<usize> = (0..uphill.len())
        .map(|mut c| {
            while uphill[c] != c {
                c = uphill[c];
            }
            c
        })
        .collect();
    cells.label_units(&peaks)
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

    /// A sweep's states carry noise (1e-5 per step): two groups whose centres are closer
    /// than that noise are one cluster, never split along the noise; groups far apart
    /// compared with the noise stay two, however the noise falls.
    #[test]
    fn clusters_closer_than_the_noise_are_one_and_clusters_beyond_it_two() {
        let noise = 1e-5;
        let closer = two_groups(10, [1.0, 0.0], 6, [1.0, 3e-6], noise);
        let found = ClusterDetection::default().detect(&closer, 2).unwrap();
        assert_eq!(found.membership.partition().sizes(), &[16]);
        assert!(found.clusters[0].radius < 3.0 * noise);
        for separation in [0.02, 0.1, 0.5] {
            let apart = two_groups(10, [1.0, 0.0], 6, [1.0 - separation, 0.0], noise);
            let found = ClusterDetection::default().detect(&apart, 2).unwrap();
            assert_eq!(
                found.membership.partition().sizes(),
                &[10, 6],
                "{separation}"
            );
            assert!((0..10).all(|k| found.membership.cluster_of(k) == 0));
        }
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
    fn a_trail_of_wall_points_does_not_chain_two_plateaus() {
        // A 1D field of 400 points: plateaus at 1 and at i, joined by two smooth walls whose
        // points lie along the arc between them.
        let n = 400;
        let x: Vec<f64> = (0..n)
            .flat_map(|j| {
                let s = j as f64 / n as f64;
                // tanh walls at s = 0.3 and s = 0.7, width 0.02: fraction 0.4 at angle pi/2.
                let profile = 0.5 * (((s - 0.3) / 0.02).tanh() - ((s - 0.7) / 0.02).tanh());
                let angle = std::f64::consts::FRAC_PI_2 * profile;
                [angle.cos(), angle.sin()]
            })
            .collect();
        let connected = ClusterDetection::default().detect(&x, 2).unwrap();
        // By connectivity alone the trail breaks into fragments of a few points each.
        assert!(connected.clusters.len() > 2, "{}", connected.clusters.len());
        let field = ClusterDetection {
            min_fraction: 0.02,
            order: ClusterOrder::Amplitude,
            ..ClusterDetection::default()
        }
        .detect(&x, 2)
        .unwrap();
        assert_eq!(field.clusters.len(), 2);
        let fractions: Vec<f64> = field.clusters.iter().map(|c| c.fraction).collect();
        let (small, large) = (
            fractions[0].min(fractions[1]),
            fractions[0].max(fractions[1]),
        );
        // Each wall point joins the nearer plateau: the split is at the walls' centres.
        assert!(
            (small - 0.4).abs() <= 0.01 && (large - 0.6).abs() <= 0.01,
            "{fractions:?}"
        );
        let walls = super::super::domain_walls(&field.membership, &[n], 1.0 / n as f64);
        assert_eq!(walls, 2.0);
    }

    #[test]
    fn the_resolution_scales_with_the_states_spread() {
        // Spread 100, tau = 1: a group of 50 units spaced 0.01 apart is one cluster (at tau
        // = 1e-4 it would be fifty).
        let mut x: Vec<f64> = (0..50)
            .flat_map(|k| [100.0 + 0.01 * k as f64, 0.0])
            .collect();
        x.extend((0..50).flat_map(|k| [-100.0 - 0.01 * k as f64, 0.0]));
        let found = ClusterDetection::default().detect(&x, 2).unwrap();
        assert_eq!(found.membership.partition().sizes(), &[50, 50]);
        assert!(
            (found.resolution - 1.0).abs() < 1e-2,
            "{}",
            found.resolution
        );
    }

    #[test]
    fn without_a_minimum_share_clusters_are_connected_not_density_peaks() {
        // A chain of points 0.4 tau apart between two dense ends: connected, it is one
        // cluster; its density has peaks (one at each end, and where the chain's points
        // happen to bunch in a cell).
        let mut x: Vec<f64> = (0..40)
            .flat_map(|k| [0.5 + 0.002 * k as f64, 0.0])
            .collect();
        for _ in 0..30 {
            x.extend([0.5, 0.0, 0.578, 0.0]);
        }
        let connected = ClusterDetection::default().detect(&x, 2).unwrap();
        assert_eq!(connected.clusters.len(), 1);
        let peaks = ClusterDetection {
            min_fraction: 0.05,
            ..ClusterDetection::default()
        }
        .detect(&x, 2)
        .unwrap();
        assert!(peaks.clusters.len() >= 2, "{}", peaks.clusters.len());
    }

    #[test]
    fn clusters_all_below_the_minimum_share_are_kept_as_they_are() {
        // Ten clusters of 10% each with a minimum share of 20%: none can absorb the others.
        let x: Vec<f64> = (0..10)
            .flat_map(|c| (0..3).flat_map(move |_| [c as f64, 0.0]))
            .collect();
        let found = ClusterDetection {
            min_fraction: 0.2,
            ..ClusterDetection::default()
        }
        .detect(&x, 2)
        .unwrap();
        assert_eq!(found.clusters.len(), 10);
    }

    #[test]
    fn states_without_units_are_refused() {
        assert!(ClusterDetection::default().detect(&[], 2).is_err());
        assert!(ClusterDetection::default()
            .detect(&[1.0, 2.0, 3.0], 2)
            .is_err());
    }
}
