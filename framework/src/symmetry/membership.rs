//! Partitions with membership: which unit is in which cluster.
//!
//! A [`Partition`] names cluster sizes and, as its short form, puts the first n_1 units in
//! cluster 0, the next n_2 in cluster 1, and so on. A state found by simulation has its
//! clusters wherever the dynamics put them. Under S_N both describe the same isotropy
//! subgroup up to conjugation: the permutation sigma that sorts the units into contiguous
//! clusters ([`Membership::to_contiguous`]) maps a state with this membership onto the short
//! form's fixed subspace, where reductions and integrity exponents work, and since the field
//! is S_N-equivariant, f(sigma x) = sigma f(x) carries every result back.

use super::{Partition, PartitionError, Permutation};

/// The cluster of every unit, with the partition of its cluster sizes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Membership {
    cluster_of_unit: Vec<usize>,
    partition: Partition,
}

impl Membership {
    /// Unit k belongs to cluster `cluster_of_unit[k]`; clusters are numbered 0..k-1 and none
    /// may be empty.
    pub fn new(cluster_of_unit: Vec<usize>) -> Result<Self, PartitionError> {
        let clusters = match cluster_of_unit.iter().max() {
            Some(&largest) => largest + 1,
            None => return Err(PartitionError::Empty),
        };
        let mut sizes = vec![0; clusters];
        for &c in &cluster_of_unit {
            sizes[c] += 1;
        }
        let partition = Partition::new(&sizes)?;
        Ok(Self {
            cluster_of_unit,
            partition,
        })
    }

    /// The short form: clusters of consecutive units, as `partition` orders them.
    pub fn contiguous(partition: &Partition) -> Self {
        Self {
            cluster_of_unit: partition.assignment(),
            partition: partition.clone(),
        }
    }

    /// The cluster sizes.
    pub fn partition(&self) -> &Partition {
        &self.partition
    }

    /// The cluster of unit k.
    pub fn cluster_of(&self, unit: usize) -> usize {
        self.cluster_of_unit[unit]
    }

    /// The units of cluster j, in increasing order.
    pub fn members(&self, cluster: usize) -> impl Iterator<Item = usize> + '_ {
        self.cluster_of_unit
            .iter()
            .enumerate()
            .filter(move |(_, &c)| c == cluster)
            .map(|(k, _)| k)
    }

    /// Whether this is the short form (clusters of consecutive units in cluster order).
    pub fn is_contiguous(&self) -> bool {
        self.cluster_of_unit.windows(2).all(|w| w[0] <= w[1])
    }

    /// The permutation sigma moving each unit to its place in the short form (units of one
    /// cluster keep their relative order): sigma x has contiguous clusters.
    pub fn to_contiguous(&self) -> Permutation {
        let starts = self.partition.first_units();
        let mut next = starts;
        let image = self
            .cluster_of_unit
            .iter()
            .map(|&c| {
                let place = next[c];
                next[c] += 1;
                place
            })
            .collect();
        Permutation::from_images(image).expect("every unit gets its own place")
    }

    /// x with unit k set to the state of its cluster, `clusters` holding one unit state of
    /// `unit_dimension` numbers per cluster.
    pub fn embed(&self, clusters: &[f64], unit_dimension: usize, x: &mut [f64]) {
        let d = unit_dimension;
        for (k, &c) in self.cluster_of_unit.iter().enumerate() {
            x[k * d..(k + 1) * d].copy_from_slice(&clusters[c * d..(c + 1) * d]);
        }
    }

    /// The mean unit state of each cluster.
    pub fn project(&self, x: &[f64], unit_dimension: usize, clusters: &mut [f64]) {
        let d = unit_dimension;
        clusters.fill(0.0);
        for (k, &c) in self.cluster_of_unit.iter().enumerate() {
            for i in 0..d {
                clusters[c * d + i] += x[k * d + i];
            }
        }
        for (c, &n) in self.partition.sizes().iter().enumerate() {
            for i in 0..d {
                clusters[c * d + i] /= n as f64;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn membership_sorts_into_the_short_form() {
        let membership = Membership::new(vec![1, 0, 1, 2, 0, 1]).unwrap();
        assert_eq!(membership.partition().sizes(), [2, 3, 1]);
        assert!(!membership.is_contiguous());
        assert_eq!(membership.members(1).collect::<Vec<_>>(), [0, 2, 5]);
        let sigma = membership.to_contiguous();
        // cluster 0 (units 1, 4) -> places 0, 1; cluster 1 (0, 2, 5) -> 2, 3, 4; unit 3 -> 5.
        assert_eq!(
            (0..6).map(|k| sigma.image(k)).collect::<Vec<_>>(),
            [2, 0, 3, 5, 1, 4]
        );
        let clusters = [10.0, 11.0, 12.0];
        let mut x = [0.0; 6];
        membership.embed(&clusters, 1, &mut x);
        assert_eq!(x, [11.0, 10.0, 11.0, 12.0, 10.0, 11.0]);
        let mut sorted = [0.0; 6];
        sigma.act_on_blocks(1, &x, &mut sorted);
        let mut short = [0.0; 6];
        Membership::contiguous(membership.partition()).embed(&clusters, 1, &mut short);
        assert_eq!(sorted, short);
        let mut back = [0.0; 3];
        membership.project(&x, 1, &mut back);
        assert_eq!(back, clusters);
    }

    #[test]
    fn membership_rejects_an_empty_cluster_number() {
        assert_eq!(
            Membership::new(vec![0, 2, 2]).unwrap_err(),
            PartitionError::EmptyCluster { index: 1 }
        );
        assert_eq!(Membership::new(vec![]).unwrap_err(), PartitionError::Empty);
        assert!(Membership::contiguous(&Partition::new(&[2, 1]).unwrap()).is_contiguous());
    }
}
