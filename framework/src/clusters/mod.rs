//! Cluster detection in states found by simulation: which units (or grid points) form
//! clusters, each cluster's share, mean state and amplitude, on a field the domain walls
//! between them, and whether the state has come to rest in its co-moving frame.
//!
//! The numerics the `simulate` analysis uses to write `clusters.csv` and that persistence
//! sweeps use to follow the partition along a parameter path.

mod detection;
mod order;
mod stationarity;
mod walls;

pub use detection::{ClusterDetection, ClusterOrder, DetectedCluster, DetectedClusters};
pub use order::order_parameter;
pub use stationarity::{
    co_moving_fit, same_grouping, CoMovingFit, Stationarity, StationarityWatch,
};
pub use walls::domain_walls;
