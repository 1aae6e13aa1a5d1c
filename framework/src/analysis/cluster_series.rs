//! `clusters.csv`: the clusters detected in every sample of a trajectory.

use std::path::Path;

use crate::clusters::{domain_walls, ClusterDetection, ClusterOrder};
use crate::config::ClustersSection;
use crate::model::Domain;
use crate::output::csv::{self, Cell};
use crate::output::OutputError;

/// Most clusters listed per row: a disordered state (a random initial field) has hundreds.
pub const MAX_LISTED: usize = 8;

/// The default resolution on a field: the density of its points is estimated on cells of
/// this fraction of the spread (measured: at 0.01 the wide walls of a 256-point field at
/// d = 1e-4 break into extra clusters in a third of the samples, at 0.03 in a quarter of
/// them with one extra cluster at most).
pub const FIELD_TOLERANCE: f64 = 0.03;

/// The default minimum share of a cluster on a field. Domain walls at weak diffusion are
/// wide (about 0.1 of a unit domain at d = 1e-4), and a smaller share let a density peak
/// inside a wall count as a cluster: measured on a settled two-plateau state (n = 512,
/// beta = -1.7, t from 500 to 2000), 0.05 gave 2 clusters in all 151 samples.
pub const FIELD_MIN_FRACTION: f64 = 0.05;

/// The detection a section asks for, with the defaults of a field (clusters by amplitude,
/// wall points dissolved) or of an ensemble (by size, every cluster kept).
pub fn detection(section: Option<&ClustersSection>, field: bool) -> ClusterDetection {
    let defaults = ClusterDetection::default();
    ClusterDetection {
        tolerance: section.and_then(|s| s.tolerance).unwrap_or(if field {
            FIELD_TOLERANCE
        } else {
            defaults.tolerance
        }),
        min_fraction: section.and_then(|s| s.min_fraction).unwrap_or(if field {
            FIELD_MIN_FRACTION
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

/// One row: time, number of clusters, (fraction, amplitude) of the first listed, walls.
struct Row {
    t: f64,
    units: usize,
    count: usize,
    listed: Vec<(f64, f64)>,
    walls: Option<f64>,
}

/// The clusters of samples pushed one at a time (a streamed run never holds its trajectory).
pub struct ClusterSeries<'a> {
    detection: ClusterDetection,
    unit_dimension: usize,
    domain: Option<&'a Domain>,
    rows: Vec<Row>,
    /// The sample turned into the co-rotating frame of its mean field.
    frame: Vec<f64>,
    /// The name of the first column: `t`, or the parameter along a branch.
    index: String,
}

impl<'a> ClusterSeries<'a> {
    /// An empty series for units of `unit_dimension` on `domain` (when a field).
    pub fn new(
        detection: ClusterDetection,
        unit_dimension: usize,
        domain: Option<&'a Domain>,
    ) -> Self {
        Self {
            detection,
            unit_dimension,
            domain,
            rows: Vec::new(),
            frame: Vec::new(),
            index: "t".to_string(),
        }
    }

    /// The same series with its first column named `name` (a branch's states are pushed at
    /// their parameter values instead of times).
    pub fn indexed_by(mut self, name: &str) -> Self {
        self.index = name.to_string();
        self
    }

    /// The clusters of row `row` as JSON: their number, the listed fractions and amplitudes,
    /// and the walls (null off a grid); `None` for a row that does not exist.
    pub fn summary(&self, row: usize) -> Option<serde_json::Value> {
        let row = self.rows.get(row)?;
        Some(serde_json::json!({
            "clusters": row.count,
            "fractions": row.listed.iter().map(|l| l.0).collect::<Vec<_>>(),
            "amplitudes": row.listed.iter().map(|l| l.1).collect::<Vec<_>>(),
            "walls": row.walls,
        }))
    }

    /// The clusters of the last sample in words: on an ensemble their sizes (`2 clusters of
    /// sizes 11-5`, `1 cluster (synchrony)`), on a field their shares of the domain; `None`
    /// before any sample.
    pub fn describe_last(&self) -> Option<String> {
        let row = self.rows.last()?;
        let more = row.count.saturating_sub(row.listed.len());
        let etc = if more > 0 {
            format!(" and {more} more")
        } else {
            String::new()
        };
        Some(match (self.domain, row.count) {
            (None, 1) => "1 cluster (synchrony)".to_string(),
            (None, count) => {
                let sizes: Vec<String> = row
                    .listed
                    .iter()
                    .map(|&(fraction, _)| format!("{}", (fraction * row.units as f64).round()))
                    .collect();
                format!("{count} clusters of sizes {}{etc}", sizes.join("-"))
            }
            (Some(_), count) => {
                let shares: Vec<String> = row
                    .listed
                    .iter()
                    .map(|&(fraction, _)| format!("{fraction:.2}"))
                    .collect();
                let plural = if count == 1 { "" } else { "s" };
                format!(
                    "{count} cluster{plural}, shares of the domain {}{etc}",
                    shares.join("/")
                )
            }
        })
    }

    /// The share of cluster `j` (0 = the first listed) in row `row`.
    pub fn fraction(&self, row: usize, j: usize) -> Option<f64> {
        self.rows.get(row)?.listed.get(j).map(|l| l.0)
    }

    /// Detects the clusters of the sample `x` at time `t` (a state without units is skipped).
    /// Units of one complex coordinate are first turned so that their mean lies on the
    /// positive real axis: the detection then sees every rotated copy of a state alike (its
    /// cells are fixed in the plane, so without this the phase a state happens to have
    /// reached would move points across cell boundaries).
    pub fn push(&mut self, t: f64, x: &[f64]) {
        let x = if self.unit_dimension == 2 {
            let units = (x.len() / 2) as f64;
            let (re, im) = x
                .chunks_exact(2)
                .fold((0.0, 0.0), |(a, b), w| (a + w[0] / units, b + w[1] / units));
            let norm = re.hypot(im);
            if norm > 0.0 && norm.is_finite() {
                let (c, s) = (re / norm, -im / norm);
                self.frame.clear();
                self.frame.extend(
                    x.chunks_exact(2)
                        .flat_map(|w| [c * w[0] - s * w[1], s * w[0] + c * w[1]]),
                );
                &self.frame[..]
            } else {
                x
            }
        } else {
            x
        };
        let Ok(found) = self.detection.detect(x, self.unit_dimension) else {
            return;
        };
        self.rows.push(Row {
            t,
            units: x.len() / self.unit_dimension.max(1),
            count: found.clusters.len(),
            listed: found
                .clusters
                .iter()
                .take(MAX_LISTED)
                .map(|c| (c.fraction, c.amplitude))
                .collect(),
            walls: self
                .domain
                .map(|d| domain_walls(&found.membership, &d.shape, d.spacing())),
        });
    }

    /// Writes one row per sample: `t` (or the index named by [`indexed_by`](Self::indexed_by)), `clusters` (the number found), `fraction_j` and
    /// `amplitude_j` for the first clusters j = 1..K (K the most found in any sample, at most
    /// [`MAX_LISTED`]; empty cells where a sample has fewer), and, on a field, `walls` (1D: the
    /// number of domain walls; 2D: the interface length).
    pub fn write(&self, path: &Path) -> Result<(), OutputError> {
        let most = self.rows.iter().map(|r| r.listed.len()).max().unwrap_or(0);
        let mut header = vec![self.index.clone(), "clusters".to_string()];
        for j in 1..=most {
            header.push(format!("fraction_{j}"));
            header.push(format!("amplitude_{j}"));
        }
        if self.domain.is_some() {
            header.push("walls".to_string());
        }
        let table: Vec<Vec<Cell>> = self
            .rows
            .iter()
            .map(|row| {
                let mut cells = vec![Cell::Number(row.t), Cell::Integer(row.count as i64)];
                for j in 0..most {
                    match row.listed.get(j) {
                        Some(&(f, a)) => cells.extend([Cell::Number(f), Cell::Number(a)]),
                        None => cells.extend([Cell::Empty, Cell::Empty]),
                    }
                }
                if let Some(w) = row.walls {
                    cells.push(Cell::Number(w));
                }
                cells
            })
            .collect();
        csv::write(path, &header, &table)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rotated_copy_of_a_field_gives_the_same_row() {
        // Two smooth plateaus with wide walls: without turning to the mean field's frame,
        // points near cell boundaries switch clusters as the state rotates.
        let n = 512;
        let field: Vec<f64> = (0..n)
            .flat_map(|j| {
                let s = j as f64 / n as f64;
                let profile = 0.5 * (((s - 0.3) / 0.05).tanh() - ((s - 0.72) / 0.05).tanh());
                let (r, angle) = (1.05 - 0.25 * profile, -0.4 * profile);
                [r * angle.cos(), r * angle.sin()]
            })
            .collect();
        let domain = Domain {
            shape: vec![n],
            length: 1.0,
        };
        let mut series = ClusterSeries::new(detection(None, true), 2, Some(&domain));
        for k in 0..40 {
            let phi = 0.157 * k as f64;
            let (c, s) = (phi.cos(), phi.sin());
            let rotated: Vec<f64> = field
                .chunks_exact(2)
                .flat_map(|w| [c * w[0] - s * w[1], s * w[0] + c * w[1]])
                .collect();
            series.push(k as f64, &rotated);
        }
        let first = &series.rows[0];
        assert_eq!((first.count, first.walls), (2, Some(2.0)));
        for row in &series.rows {
            assert_eq!((row.count, row.walls), (first.count, first.walls));
            for (a, b) in row.listed.iter().zip(&first.listed) {
                assert!(
                    (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12,
                    "{a:?} {b:?}"
                );
            }
        }
    }
    #[test]
    fn the_last_sample_is_described_by_its_cluster_sizes_or_shares() {
        let mut series = ClusterSeries::new(detection(None, false), 2, None);
        assert_eq!(series.describe_last(), None);
        series.push(0.0, &[1.0, 0.0, 1.0, 0.0, 1.0, 0.0]);
        assert_eq!(series.describe_last().unwrap(), "1 cluster (synchrony)");
        // Three units at one point, one at another: sizes, largest first.
        series.push(1.0, &[0.2, 0.9, 1.0, 0.0, 0.2, 0.9, 0.2, 0.9]);
        assert_eq!(series.describe_last().unwrap(), "2 clusters of sizes 3-1");
        // Ten units all apart: the first eight sizes and how many more.
        let apart: Vec<f64> = (0..10)
            .flat_map(|k| [(0.6 * k as f64).cos(), (0.6 * k as f64).sin()])
            .collect();
        series.push(2.0, &apart);
        assert_eq!(
            series.describe_last().unwrap(),
            "10 clusters of sizes 1-1-1-1-1-1-1-1 and 2 more"
        );
        // A field: shares of the domain, largest amplitude first.
        let domain = Domain {
            shape: vec![8],
            length: 1.0,
        };
        let mut field = ClusterSeries::new(detection(None, true), 2, Some(&domain));
        let x: Vec<f64> = (0..8)
            .flat_map(|j| if j < 6 { [1.0, 0.0] } else { [0.0, 0.5] })
            .collect();
        field.push(0.0, &x);
        assert_eq!(
            field.describe_last().unwrap(),
            "2 clusters, shares of the domain 0.75/0.25"
        );
    }
}
