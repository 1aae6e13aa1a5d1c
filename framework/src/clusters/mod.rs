//! Cluster detection in states found by simulation: which units (or grid points) form
//! clusters, each cluster's share, mean state and amplitude, and on a field the domain walls
//! between them.
//!
//! The numerics the `simulate` analysis uses to write `clusters.csv` and that persistence
//! sweeps use to follow the partition along a parameter path.

mod detection;
mod walls;

pub use detection::{ClusterDetection, ClusterOrder, DetectedCluster, DetectedClusters};
pub use walls::domain_walls;
