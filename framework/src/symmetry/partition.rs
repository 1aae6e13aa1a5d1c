//! Isotropy subgroups of S_N: partitions of N units into clusters, and their fixed subspaces.
//!
//! A cluster state in which clusters of n_1, ..., n_k units are internally synchronised has
//! the isotropy subgroup Sigma = S_n1 x ... x S_nk (permutations within each cluster). Its
//! fixed-point subspace Fix(Sigma) = { x : units in one cluster are equal } has dimension k d;
//! the field of an S_N-equivariant model maps it into itself, which is what makes cluster
//! reduction possible.

use std::fmt;

/// A partition that cannot describe clusters of units.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PartitionError {
    /// No clusters at all.
    #[error("a partition needs at least one cluster")]
    Empty,
    /// A cluster of size zero.
    #[error("cluster {index} is empty; every cluster needs at least one unit")]
    EmptyCluster {
        /// Its position.
        index: usize,
    },
    /// Sizes that do not add up to the ensemble.
    #[error("cluster sizes {sizes:?} add up to {total}, the ensemble has {units} units")]
    WrongTotal {
        /// The sizes given.
        sizes: Vec<usize>,
        /// Their sum.
        total: usize,
        /// The ensemble size.
        units: usize,
    },
}

/// A partition of N units into clusters of sizes n_1, ..., n_k (in this order): unit
/// indices 0..n_1 form cluster 0, the next n_2 cluster 1, and so on. It names the isotropy
/// subgroup S_n1 x ... x S_nk of S_N.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Partition {
    sizes: ClusterSizes,
}

/// Partitions with at most this many clusters keep their sizes inline.
const INLINE_CLUSTERS: usize = 6;

/// The cluster sizes of a [`Partition`]: inline up to [`INLINE_CLUSTERS`] clusters, on the
/// heap beyond. Cluster states have few clusters, and a scan names one partition per grid
/// point; compared, ordered, hashed and printed as the slice of sizes.
#[derive(Clone)]
enum ClusterSizes {
    Inline {
        len: usize,
        sizes: [usize; INLINE_CLUSTERS],
    },
    Heap(Vec<usize>),
}

impl ClusterSizes {
    fn from_slice(sizes: &[usize]) -> Self {
        if sizes.len() <= INLINE_CLUSTERS {
            let mut inline = [0; INLINE_CLUSTERS];
            inline[..sizes.len()].copy_from_slice(sizes);
            Self::Inline {
                len: sizes.len(),
                sizes: inline,
            }
        } else {
            Self::Heap(sizes.to_vec())
        }
    }
}

impl std::ops::Deref for ClusterSizes {
    type Target = [usize];

    fn deref(&self) -> &[usize] {
        match self {
            Self::Inline { len, sizes } => &sizes[..*len],
            Self::Heap(sizes) => sizes,
        }
    }
}

impl PartialEq for ClusterSizes {
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl Eq for ClusterSizes {}

impl std::hash::Hash for ClusterSizes {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        (**self).hash(state)
    }
}

impl PartialOrd for ClusterSizes {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for ClusterSizes {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        (**self).cmp(&**other)
    }
}

impl fmt::Debug for ClusterSizes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        (**self).fmt(f)
    }
}

impl Partition {
    /// The partition with these cluster sizes.
    pub fn new(sizes: &[usize]) -> Result<Self, PartitionError> {
        if sizes.is_empty() {
            return Err(PartitionError::Empty);
        }
        if let Some(index) = sizes.iter().position(|&n| n == 0) {
            return Err(PartitionError::EmptyCluster { index });
        }
        Ok(Self {
            sizes: ClusterSizes::from_slice(sizes),
        })
    }

    /// The partition with these sizes, which must add up to `units`.
    pub fn of(units: usize, sizes: &[usize]) -> Result<Self, PartitionError> {
        let partition = Self::new(sizes)?;
        let total = partition.units();
        if total != units {
            return Err(PartitionError::WrongTotal {
                sizes: sizes.to_vec(),
                total,
                units,
            });
        }
        Ok(partition)
    }

    /// The synchronised state's partition: one cluster of all N units.
    pub fn synchronized(units: usize) -> Self {
        Self {
            sizes: ClusterSizes::from_slice(&[units]),
        }
    }

    /// Cluster sizes n_1..n_k.
    pub fn sizes(&self) -> &[usize] {
        &self.sizes
    }

    /// Number of clusters k.
    pub fn clusters(&self) -> usize {
        self.sizes.len()
    }

    /// Number of units N = sum n_j.
    pub fn units(&self) -> usize {
        self.sizes.iter().sum()
    }

    /// Cluster weights w_j = n_j / N, summing to one.
    pub fn weights(&self) -> Vec<f64> {
        let n = self.units() as f64;
        self.sizes.iter().map(|&s| s as f64 / n).collect()
    }

    /// The cluster of each unit.
    pub fn assignment(&self) -> Vec<usize> {
        self.sizes
            .iter()
            .enumerate()
            .flat_map(|(j, &n)| std::iter::repeat_n(j, n))
            .collect()
    }

    /// Index of the first unit of each cluster (its representative).
    pub fn first_units(&self) -> Vec<usize> {
        self.sizes
            .iter()
            .scan(0, |start, &n| {
                let first = *start;
                *start += n;
                Some(first)
            })
            .collect()
    }

    /// Order of the isotropy subgroup, |Sigma| = prod n_j!, as a float.
    pub fn isotropy_order(&self) -> f64 {
        self.sizes.iter().map(|&n| factorial(n)).product()
    }

    /// Size of the group orbit of a state with this isotropy (distinct cluster values):
    /// |S_N| / |Sigma| = N! / prod n_j!, the number of distinct states obtained by permuting
    /// the units. As a float, exact up to 2^53.
    pub fn orbit_size(&self) -> f64 {
        // Multiply binomials to stay in range: N! / prod n_j! = prod_j C(n_1 + .. + n_j, n_j).
        let mut total = 0;
        let mut size = 1.0;
        for &n in self.sizes.iter() {
            total += n;
            size *= binomial(total, n);
        }
        size
    }

    /// Every partition of `units` into exactly `clusters` clusters, up to relabelling: sizes
    /// in non-increasing order, listed from the most balanced... to the most unbalanced
    /// in lexicographic order of the sizes (e.g. 4 into 2: [2, 2], [3, 1]).
    pub fn all(units: usize, clusters: usize) -> Vec<Self> {
        let mut out = Vec::new();
        let mut current = Vec::with_capacity(clusters);
        fn recurse(
            remaining: usize,
            parts: usize,
            largest: usize,
            current: &mut Vec<usize>,
            out: &mut Vec<Partition>,
        ) {
            if parts == 0 {
                if remaining == 0 {
                    out.push(Partition {
                        sizes: ClusterSizes::from_slice(current),
                    });
                }
                return;
            }
            // The first part takes at least ceil(remaining / parts) so the rest can fit.
            let low = remaining.div_ceil(parts);
            for size in low..=largest.min(remaining + 1 - parts) {
                current.push(size);
                recurse(remaining - size, parts - 1, size, current, out);
                current.pop();
            }
        }
        if clusters >= 1 && units >= clusters {
            recurse(units, clusters, units, &mut current, &mut out);
        }
        out
    }

    /// The label used in outputs, such as `12-4` or `2-1-1`.
    pub fn label(&self) -> String {
        self.sizes
            .iter()
            .map(|n| n.to_string())
            .collect::<Vec<_>>()
            .join("-")
    }
}

/// A cluster index (0-based in the code) as every output writes it, counting from 1, and read
/// back: `#[serde(with = "cluster_number")]` on a field holding one.
pub mod cluster_number {
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes index `index` as `index + 1`.
    pub fn serialize<S: Serializer>(index: &usize, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_u64(*index as u64 + 1)
    }

    /// Reads a cluster number (1 or more) back as its index.
    pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<usize, D::Error> {
        let number = usize::deserialize(deserializer)?;
        number
            .checked_sub(1)
            .ok_or_else(|| serde::de::Error::custom("clusters are numbered from 1"))
    }
}

/// As the list of cluster sizes, `[3, 1]`.
impl serde::Serialize for Partition {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(self.sizes())
    }
}

/// From the list of cluster sizes, refused as [`Partition::new`] refuses it.
impl<'de> serde::Deserialize<'de> for Partition {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let sizes = Vec::<usize>::deserialize(deserializer)?;
        Self::new(&sizes).map_err(serde::de::Error::custom)
    }
}

impl fmt::Display for Partition {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.label())
    }
}

fn factorial(n: usize) -> f64 {
    (1..=n).map(|i| i as f64).product()
}

fn binomial(n: usize, k: usize) -> f64 {
    let k = k.min(n - k);
    (0..k)
        .fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
        .round()
}

/// Fix(Sigma) of a partition, for units of dimension d: the subspace where every unit of a
/// cluster holds the same value. Coordinates on it are one unit per cluster (k d numbers).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FixedSubspace {
    partition: Partition,
    unit_dimension: usize,
}

impl FixedSubspace {
    /// Fix(S_n1 x ... x S_nk) for units of dimension `unit_dimension`.
    pub fn new(partition: Partition, unit_dimension: usize) -> Self {
        Self {
            partition,
            unit_dimension,
        }
    }

    /// The partition.
    pub fn partition(&self) -> &Partition {
        &self.partition
    }

    /// Dimension k d.
    pub fn dimension(&self) -> usize {
        self.partition.clusters() * self.unit_dimension
    }

    /// Dimension N d of the ambient state space.
    pub fn ambient_dimension(&self) -> usize {
        self.partition.units() * self.unit_dimension
    }

    /// x = E y: every unit of cluster j set to y_j.
    pub fn embed(&self, y: &[f64], x: &mut [f64]) {
        let d = self.unit_dimension;
        let mut unit = 0;
        for (j, &n) in self.partition.sizes().iter().enumerate() {
            for _ in 0..n {
                x[unit * d..(unit + 1) * d].copy_from_slice(&y[j * d..(j + 1) * d]);
                unit += 1;
            }
        }
    }

    /// y = P x: the mean over each cluster (the orthogonal projection onto Fix(Sigma), in
    /// cluster coordinates). P E = I.
    pub fn project(&self, x: &[f64], y: &mut [f64]) {
        let d = self.unit_dimension;
        y.fill(0.0);
        let mut unit = 0;
        for (j, &n) in self.partition.sizes().iter().enumerate() {
            for _ in 0..n {
                for c in 0..d {
                    y[j * d + c] += x[unit * d + c];
                }
                unit += 1;
            }
            for c in 0..d {
                y[j * d + c] /= n as f64;
            }
        }
    }

    /// Distance of x from Fix(Sigma): the largest deviation of a unit from its cluster mean.
    pub fn distance(&self, x: &[f64]) -> f64 {
        let d = self.unit_dimension;
        let mut y = vec![0.0; self.dimension()];
        self.project(x, &mut y);
        let assignment = self.partition.assignment();
        assignment
            .iter()
            .enumerate()
            .flat_map(|(unit, &j)| (0..d).map(move |c| (unit * d + c, j * d + c)))
            .map(|(i, k)| (x[i] - y[k]).abs())
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partitions_of_four_and_sixteen() {
        let labels: Vec<String> = Partition::all(4, 2).iter().map(Partition::label).collect();
        assert_eq!(labels, ["2-2", "3-1"]);
        let three: Vec<String> = Partition::all(4, 3).iter().map(Partition::label).collect();
        assert_eq!(three, ["2-1-1"]);
        // 16 into two clusters: 8-8, 9-7, ..., 15-1.
        assert_eq!(Partition::all(16, 2).len(), 8);
        // p(16, 3) = 21 partitions of 16 into exactly three parts.
        assert_eq!(Partition::all(16, 3).len(), 21);
        assert!(Partition::all(3, 4).is_empty());
    }

    #[test]
    fn orbit_sizes_are_multinomials() {
        assert_eq!(Partition::new(&[1, 1]).unwrap().orbit_size(), 2.0);
        assert_eq!(Partition::new(&[2, 2]).unwrap().orbit_size(), 6.0);
        assert_eq!(Partition::new(&[12, 4]).unwrap().orbit_size(), 1820.0);
        assert_eq!(Partition::new(&[2, 1, 1]).unwrap().orbit_size(), 12.0);
        assert_eq!(Partition::synchronized(9).orbit_size(), 1.0);
        assert_eq!(Partition::new(&[3, 1]).unwrap().isotropy_order(), 6.0);
    }

    #[test]
    fn embedding_and_projection() {
        let fixed = FixedSubspace::new(Partition::new(&[2, 3]).unwrap(), 2);
        let y = [1.0, 2.0, -3.0, 0.5];
        let mut x = vec![0.0; 10];
        fixed.embed(&y, &mut x);
        assert_eq!(x, [1.0, 2.0, 1.0, 2.0, -3.0, 0.5, -3.0, 0.5, -3.0, 0.5]);
        let mut back = [0.0; 4];
        fixed.project(&x, &mut back);
        assert_eq!(back, y);
        assert_eq!(fixed.distance(&x), 0.0);
        x[9] += 0.3;
        assert!((fixed.distance(&x) - 0.2).abs() < 1e-12);
    }

    #[test]
    fn sizes_compare_hash_and_print_as_slices_inline_or_on_the_heap() {
        let many = Partition::new(&[3, 1, 1, 1, 1, 1, 1, 2]).unwrap();
        assert_eq!(many.sizes(), [3, 1, 1, 1, 1, 1, 1, 2]);
        assert_eq!((many.clusters(), many.units()), (8, 11));
        assert_eq!(many.first_units(), [0, 3, 4, 5, 6, 7, 8, 9]);
        assert_eq!(many.to_string(), "3-1-1-1-1-1-1-2");
        assert_eq!(
            format!("{many:?}"),
            "Partition { sizes: [3, 1, 1, 1, 1, 1, 1, 2] }"
        );
        let six = Partition::new(&[1; 6]).unwrap();
        let seven = Partition::new(&[1; 7]).unwrap();
        assert_eq!(six.to_string(), "1-1-1-1-1-1");
        assert_ne!(six, seven);
        assert!(six < seven && seven < many);
        let (even, odd) = (
            Partition::new(&[2, 2]).unwrap(),
            Partition::new(&[3, 1]).unwrap(),
        );
        assert_ne!(even, odd);
        assert!(even < odd);
        assert_eq!(even, Partition::of(4, &[2, 2]).unwrap());
        let distinct: std::collections::HashSet<Partition> =
            [&even, &odd, &even, &seven, &six, &seven]
                .into_iter()
                .cloned()
                .collect();
        assert_eq!(distinct.len(), 4);
    }

    #[test]
    fn invalid_partitions_are_named() {
        assert_eq!(Partition::new(&[]), Err(PartitionError::Empty));
        assert_eq!(
            Partition::new(&[3, 0]),
            Err(PartitionError::EmptyCluster { index: 1 })
        );
        assert_eq!(
            Partition::of(5, &[3, 1]).unwrap_err().to_string(),
            "cluster sizes [3, 1] add up to 4, the ensemble has 5 units"
        );
    }
}
