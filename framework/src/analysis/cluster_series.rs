//! `clusters.csv`: the clusters detected in every sample of a trajectory.

use std::path::Path;

use crate::clusters::{domain_walls, ClusterDetection, ClusterOrder};
use crate::config::ClustersSection;
use crate::model::{Domain, StateLayout};
use crate::output::csv::{self, Cell};
use crate::output::OutputError;

/// The default resolution on a field: the density of its points is estimated on cells of
/// this fraction of the spread (measured: at 0.01 the wide walls of a 256-point field at
/// d = 1e-4 break into extra clusters in a third of the samples, at 0.03 in a quarter of
/// them with one extra cluster at most).
pub const FIELD_TOLERANCE: f64 = 0.03;

/// The detection a section asks for, with the defaults of a field (clusters by amplitude,
/// wall points dissolved) or of an ensemble (by size, every cluster kept).
pub fn detection(section: Option<&ClustersSection>, field: bool) -> ClusterDetection {
    let defaults = ClusterDetection::default();
    ClusterDetection {
        tolerance: section
            .and_then(|s| s.tolerance)
            .unwrap_or(if field { FIELD_TOLERANCE } else { defaults.tolerance }),
        min_fraction: section.and_then(|s| s.min_fraction).unwrap_or(if field {
            0.02
        } else {
            0.0
        }),
        order: if field {
            ClusterOrder::Amplitude
        } else {
            ClusterOrder::Size
        },
    }
}

/// Most clusters listed per row: a disordered state (a random initial field) has hundreds.
pub const MAX_LISTED: usize = 8;

/// Writes one row per sample: `t`, `clusters` (the number found), `fraction_j` and
/// `amplitude_j` for the first clusters j = 1..K (K the most found in any sample, at most
/// [`MAX_LISTED`]; empty cells where a sample has fewer),
/// and, on a field, `walls` (1D: the number of domain walls; 2D: the interface length).
pub fn write(
    path: &Path,
    detection: &ClusterDetection,
    layout: &StateLayout,
    domain: Option<&Domain>,
    times: &[f64],
    states: &[f64],
) -> Result<(), OutputError> {
    let n = layout.dimension();
    let rows: Vec<(f64, crate::clusters::DetectedClusters)> = times
        .iter()
        .enumerate()
        .filter_map(|(s, &t)| {
            detection
                .detect(&states[s * n..(s + 1) * n], layout.unit_dimension)
                .ok()
                .map(|found| (t, found))
        })
        .collect();
    let most = rows
        .iter()
        .map(|(_, f)| f.clusters.len())
        .max()
        .unwrap_or(0)
        .min(MAX_LISTED);
    let mut header = vec!["t".to_string(), "clusters".to_string()];
    for j in 1..=most {
        header.push(format!("fraction_{j}"));
        header.push(format!("amplitude_{j}"));
    }
    if domain.is_some() {
        header.push("walls".to_string());
    }
    let table: Vec<Vec<Cell>> = rows
        .iter()
        .map(|(t, found)| {
            let mut row = vec![Cell::Number(*t), Cell::Integer(found.clusters.len() as i64)];
            for j in 0..most {
                match found.clusters.get(j) {
                    Some(c) => row.extend([Cell::Number(c.fraction), Cell::Number(c.amplitude)]),
                    None => row.extend([Cell::Empty, Cell::Empty]),
                }
            }
            if let Some(domain) = domain {
                row.push(Cell::Number(domain_walls(
                    &found.membership,
                    &domain.shape,
                    domain.spacing(),
                )));
            }
            row
        })
        .collect();
    csv::write(path, &header, &table)
}
