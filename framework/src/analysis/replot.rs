//! The bifurcation diagram of a branch analysis, drawn from its tables: the one home of the
//! diagram that `continuation` and `atlas` draw as they end and that `clusterfold plot DIR`
//! redraws from the saved `branches.csv`, `special_points.csv` and `record.json`.
//!
//! Both read the same cells (the analysis its rows in memory, the redraw the numbers parsed
//! back from their shortest round-trip text), so a redraw with the defaults is the analysis's
//! own `bifurcation.png`, byte for byte.

use std::borrow::Cow;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use crate::config::{Config, ConfigError};
use crate::model::Model;
use crate::output::csv::Cell;
use crate::output::plot::{self, DiagramBranch, DiagramMark, PlotFormat};
use crate::output::OutputError;

/// Read access to a table's cells by row and column.
pub(crate) trait Cells {
    /// The column names.
    fn header(&self) -> &[String];
    /// The number of rows.
    fn rows(&self) -> usize;
    /// The number in a cell; `None` for an empty cell or text.
    fn number(&self, row: usize, column: usize) -> Option<f64>;
    /// The text of a cell (a number's as written); `None` for an empty cell. Borrowed where
    /// the table holds the text as written (a partition label of every row of an atlas).
    fn text(&self, row: usize, column: usize) -> Option<Cow<'_, str>>;

    /// The index of a column.
    fn column(&self, name: &str) -> Option<usize> {
        self.header().iter().position(|h| h == name)
    }
}

/// A table held as the cells an analysis writes.
pub(crate) struct WrittenTable<'a> {
    pub header: &'a [String],
    pub rows: &'a [Vec<Cell>],
}

impl Cells for WrittenTable<'_> {
    fn header(&self) -> &[String] {
        self.header
    }

    fn rows(&self) -> usize {
        self.rows.len()
    }

    fn number(&self, row: usize, column: usize) -> Option<f64> {
        match self.rows[row].get(column)? {
            Cell::Number(x) => Some(*x),
            Cell::Integer(i) => Some(*i as f64),
            Cell::Text(_) | Cell::Empty => None,
        }
    }

    fn text(&self, row: usize, column: usize) -> Option<Cow<'_, str>> {
        match self.rows[row].get(column)? {
            Cell::Empty => None,
            // Written unquoted, as it stands.
            Cell::Text(text) if !text.contains([',', '"']) => Some(Cow::Borrowed(text)),
            cell => {
                let mut out = Vec::new();
                cell.write_to(&mut out);
                String::from_utf8(out).ok().map(Cow::Owned)
            }
        }
    }
}

/// A table read back from a CSV file an analysis wrote (no quoted cells: branch tables hold
/// numbers, partitions such as `15-1` and kinds such as `LP`).
pub struct SavedTable {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl SavedTable {
    /// Reads `path`.
    pub fn read(path: &Path) -> Result<Self, PlotError> {
        let (header, lines) =
            crate::output::csv::read_lines(path).map_err(|e| PlotError::Unreadable {
                path: path.to_path_buf(),
                message: e.to_string(),
            })?;
        let rows = lines
            .iter()
            .map(|l| crate::output::csv::split_cells(l))
            .collect();
        Ok(Self { header, rows })
    }
}

impl Cells for SavedTable {
    fn header(&self) -> &[String] {
        &self.header
    }

    fn rows(&self) -> usize {
        self.rows.len()
    }

    fn number(&self, row: usize, column: usize) -> Option<f64> {
        self.rows[row].get(column)?.parse().ok()
    }

    fn text(&self, row: usize, column: usize) -> Option<Cow<'_, str>> {
        let text = self.rows[row].get(column)?;
        (!text.is_empty()).then_some(Cow::Borrowed(text.as_str()))
    }
}

/// What a diagram plots against the parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum Coordinate {
    /// One component of one cluster (`x (cluster 1)`, `Re W (cluster 2)`).
    Component {
        /// The component's name, as in the tables' columns.
        name: String,
        /// The cluster, from 1.
        cluster: usize,
    },
    /// The modulus |W| = sqrt(Re W^2 + Im W^2) of a complex component of one cluster.
    Modulus {
        /// The component's name without `Re `/`Im ` (`W`).
        name: String,
        /// The cluster, from 1.
        cluster: usize,
    },
    /// The root mean square over all units, sqrt(sum_c n_c |y_c|^2 / N): the state's norm
    /// per unit, the same for every way of writing it in clusters.
    Norm,
    /// The difference max - min of another coordinate over one cycle of a periodic orbit
    /// (in the frame its profile is stored in, co-rotating for a relative periodic orbit):
    /// the oscillation's amplitude, drawn as one curve per orbit branch instead of two. An
    /// equilibrium's cycle is a single point, so its branches lie at 0 and a Hopf point's
    /// orbits grow out of the axis.
    Range(Box<Coordinate>),
}

impl FromStr for Coordinate {
    type Err = PlotError;

    /// `norm`, `|W|`, `|W| (cluster 2)`, `x`, `Re W (cluster 2)`: the cluster is 1 unless given;
    /// `range ` before any of them gives its max - min over a cycle (`range |W|`).
    fn from_str(text: &str) -> Result<Self, PlotError> {
        let text = text.trim();
        if text == "norm" {
            return Ok(Self::Norm);
        }
        if let Some(inner) = text.strip_prefix("range ") {
            return match inner.parse()? {
                Self::Range(_) => Err(PlotError::Coordinate {
                    given: text.to_string(),
                    problem:
                        "a range is taken of a component, a modulus or the norm, not of a range"
                            .into(),
                }),
                inner => Ok(Self::Range(Box::new(inner))),
            };
        }
        let (name, cluster) = match text
            .strip_suffix(')')
            .and_then(|t| t.rsplit_once(" (cluster "))
        {
            Some((name, number)) => match number.parse::<usize>() {
                Ok(c) if c >= 1 => (name.trim(), c),
                _ => {
                    return Err(PlotError::Coordinate {
                        given: text.to_string(),
                        problem: format!("`{number}` is not a cluster number (1, 2, ...)"),
                    })
                }
            },
            None => (text, 1),
        };
        if name.is_empty() {
            return Err(PlotError::Coordinate {
                given: text.to_string(),
                problem: "no component named".into(),
            });
        }
        Ok(
            match name.strip_prefix('|').and_then(|n| n.strip_suffix('|')) {
                Some(inner) => Self::Modulus {
                    name: inner.trim().to_string(),
                    cluster,
                },
                None => Self::Component {
                    name: name.to_string(),
                    cluster,
                },
            },
        )
    }
}

impl Coordinate {
    /// The axis label: `|W| (cluster 1)`, `x (cluster 2)`, `norm per unit`.
    pub fn label(&self) -> String {
        match self {
            Self::Component { name, cluster } => format!("{name} (cluster {cluster})"),
            Self::Modulus { name, cluster } => format!("|{name}| (cluster {cluster})"),
            Self::Norm => "norm per unit (RMS over the units)".into(),
            Self::Range(inner) => format!("max - min of {} over a cycle", inner.label()),
        }
    }

    /// The columns it reads in a table with `header`, or why there are none.
    fn resolve(&self, header: &[String]) -> Result<Resolved, PlotError> {
        let find = |name: &str| header.iter().position(|h| h == name);
        let missing = || PlotError::Coordinate {
            given: self.label(),
            problem: format!("the table has no such column; it has {}", choices(header)),
        };
        match self {
            Self::Component { name, cluster } => find(&format!("{name} (cluster {cluster})"))
                .map(Resolved::Column)
                .ok_or_else(missing),
            Self::Modulus { name, cluster } => {
                let re = find(&format!("Re {name} (cluster {cluster})"));
                let im = find(&format!("Im {name} (cluster {cluster})"));
                match (re, im) {
                    (Some(re), Some(im)) => Ok(Resolved::Pair(re, im)),
                    _ => Err(missing()),
                }
            }
            Self::Norm => {
                let partition = find("partition").ok_or_else(missing)?;
                let mut clusters: Vec<Vec<usize>> = Vec::new();
                for (i, h) in header.iter().enumerate() {
                    if let Some(c) = cluster_of(h) {
                        if clusters.len() < c {
                            clusters.resize(c, Vec::new());
                        }
                        clusters[c - 1].push(i);
                    }
                }
                Ok(Resolved::Norm {
                    partition,
                    clusters,
                })
            }
            Self::Range(inner) => Ok(Resolved::Range(Box::new(inner.resolve(header)?))),
        }
    }

    /// The candidates for a diagram's default, in order: |W| of cluster 1 for the first
    /// complex component W, then each component of cluster 1.
    fn candidates(header: &[String]) -> Vec<Self> {
        let components: Vec<&str> = header
            .iter()
            .filter(|h| cluster_of(h) == Some(1))
            .map(|h| h.trim_end_matches(" (cluster 1)"))
            .collect();
        let mut candidates: Vec<Self> = Vec::new();
        if let Some(pair) = components
            .iter()
            .find_map(|c| c.strip_prefix("Re "))
            .filter(|name| components.contains(&format!("Im {name}").as_str()))
        {
            candidates.push(Self::Modulus {
                name: pair.to_string(),
                cluster: 1,
            });
        }
        candidates.extend(components.iter().map(|name| Self::Component {
            name: name.to_string(),
            cluster: 1,
        }));
        candidates
    }

    /// The first candidate (the default of a diagram without equilibrium branches).
    fn first(header: &[String]) -> Self {
        Self::candidates(header)
            .into_iter()
            .next()
            .unwrap_or(Self::Norm)
    }

    /// The coordinate a diagram plots by default: the first candidate (see
    /// [`Coordinate::first`]) that is not the same on every row of `branches` (the
    /// Brusselator's x on its synchronized branch is), else the norm.
    fn default_for(branches: &dyn Cells) -> Self {
        let header = branches.header();
        if branches.rows() == 0 {
            return Self::first(header);
        }
        Self::candidates(header)
            .into_iter()
            .find(|c| {
                c.resolve(header)
                    .map(|r| varies(branches, &r))
                    .unwrap_or(false)
            })
            .unwrap_or(Self::Norm)
    }
}

/// The cluster number c of a state column `<component> (cluster c)`.
fn cluster_of(column: &str) -> Option<usize> {
    column
        .strip_suffix(')')?
        .rsplit_once(" (cluster ")?
        .1
        .parse()
        .ok()
}

/// The coordinates a table with `header` offers, for an error message.
fn choices(header: &[String]) -> String {
    let mut offered = vec!["`norm`".to_string()];
    for h in header.iter().filter(|h| cluster_of(h).is_some()) {
        if let Some((name, cluster)) = h.strip_prefix("Re ").and_then(|r| r.split_once(" (")) {
            offered.push(format!("`|{name}| ({cluster}`"));
        }
        offered.push(format!("`{h}`"));
    }
    offered.join(", ")
}

/// A coordinate's columns in one table.
enum Resolved {
    Column(usize),
    Pair(usize, usize),
    Norm {
        partition: usize,
        clusters: Vec<Vec<usize>>,
    },
    Range(Box<Resolved>),
}

impl Resolved {
    /// The value on a row; `None` where its cells are empty (a cluster the row's partition
    /// does not have). A row is one state, so its range over a cycle is 0.
    fn value(&self, table: &dyn Cells, row: usize) -> Option<f64> {
        match self {
            Self::Range(inner) => inner.value(table, row).map(|_| 0.0),
            Self::Column(c) => table.number(row, *c),
            Self::Pair(re, im) => Some(table.number(row, *re)?.hypot(table.number(row, *im)?)),
            Self::Norm {
                partition,
                clusters,
            } => {
                let sizes: Vec<f64> = table
                    .text(row, *partition)?
                    .split('-')
                    .map(|s| s.parse().ok())
                    .collect::<Option<_>>()?;
                let mut sum = 0.0;
                for (size, columns) in sizes.iter().zip(clusters) {
                    let square: f64 = columns
                        .iter()
                        .map(|&c| table.number(row, c).map(|v| v * v))
                        .sum::<Option<f64>>()?;
                    sum += size * square;
                }
                Some((sum / sizes.iter().sum::<f64>()).sqrt())
            }
        }
    }
}

/// Whether a coordinate takes more than one value over the rows (relative to its size).
fn varies(table: &dyn Cells, coordinate: &Resolved) -> bool {
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    for row in 0..table.rows() {
        if let Some(v) = coordinate.value(table, row) {
            low = low.min(v);
            high = high.max(v);
        }
    }
    high - low > 1e-9 * (1.0 + high.abs().max(low.abs()))
}

/// The branches and marks of a diagram from a `branches.csv` and a `special_points.csv`
/// table, plotting `coordinate` (its default when `None`); the coordinate drawn comes back too.
pub(crate) fn diagram(
    branches: &dyn Cells,
    special: &dyn Cells,
    coordinate: Option<&Coordinate>,
) -> Result<(Vec<DiagramBranch>, Vec<DiagramMark>, Coordinate), PlotError> {
    let coordinate = coordinate
        .cloned()
        .unwrap_or_else(|| Coordinate::default_for(branches));
    let table_error = |what: &str| PlotError::NotABranchTable {
        problem: format!("no `{what}` column"),
    };
    let parameter = 3;
    let (branch, partition, stable) = (
        branches
            .column("branch")
            .ok_or_else(|| table_error("branch"))?,
        branches
            .column("partition")
            .ok_or_else(|| table_error("partition"))?,
        branches
            .column("stable")
            .ok_or_else(|| table_error("stable"))?,
    );
    let along = coordinate.resolve(branches.header())?;
    let mut drawn: Vec<DiagramBranch> = Vec::new();
    let mut current = None;
    for row in 0..branches.rows() {
        let number = branches.number(row, branch);
        if current != Some(number) || drawn.is_empty() {
            current = Some(number);
            drawn.push(DiagramBranch {
                label: branches
                    .text(row, partition)
                    .map(Cow::into_owned)
                    .unwrap_or_default(),
                points: Vec::new(),
            });
        }
        let (Some(x), Some(y)) = (branches.number(row, parameter), along.value(branches, row))
        else {
            continue;
        };
        let is_stable = branches.number(row, stable) == Some(1.0);
        if let Some(last) = drawn.last_mut() {
            last.points.push((x, y, is_stable));
        }
    }
    drawn.retain(|b| !b.points.is_empty());
    let mut marks = Vec::new();
    if special.rows() > 0 {
        let at = coordinate.resolve(special.header())?;
        let kind = special.column("kind").ok_or_else(|| table_error("kind"))?;
        let cluster = special.column("cluster");
        for row in 0..special.rows() {
            let (Some(x), Some(y)) = (special.number(row, parameter), at.value(special, row))
            else {
                continue;
            };
            marks.push(DiagramMark {
                label: mark_label(special, row, kind, cluster),
                at: (x, y),
            });
        }
    }
    Ok((drawn, marks, coordinate))
}

/// Orbit profiles as `orbits.npy` holds them: `nodes` x `width` values per orbit (one row of
/// its table), NaN beyond an orbit's own nodes and coordinates.
pub(crate) struct Profiles<'a> {
    /// The values, orbit after orbit.
    pub values: &'a [f64],
    /// Mesh nodes per orbit.
    pub nodes: usize,
    /// Coordinates per node.
    pub width: usize,
}

/// The legend label of a branch of periodic orbits (drawn as two curves, the largest and the
/// smallest value along each orbit): its partition, and where it was born.
pub(crate) fn orbit_label(partition: &str, origin: &str, parameter: f64) -> String {
    format!("{partition} orbits ({origin} {parameter:.4})")
}

/// One node of an orbit profile as a one-row table: the state columns (named as in the
/// branch tables) and the orbit's partition.
struct Node<'a> {
    header: &'a [String],
    values: &'a [f64],
    partition: Option<&'a str>,
}

impl Cells for Node<'_> {
    fn header(&self) -> &[String] {
        self.header
    }

    fn rows(&self) -> usize {
        1
    }

    fn number(&self, _row: usize, column: usize) -> Option<f64> {
        self.values.get(column).copied().filter(|v| !v.is_nan())
    }

    fn text(&self, _row: usize, column: usize) -> Option<Cow<'_, str>> {
        (column == self.values.len())
            .then_some(self.partition)
            .flatten()
            .map(Cow::Borrowed)
    }
}

/// The state columns of an orbit table (`max x (cluster 1)`, `min x (cluster 1)`, ...) as the
/// branch tables name them, in the profiles' order, with `partition` last.
fn node_header(orbits: &dyn Cells) -> Vec<String> {
    let mut header: Vec<String> = orbits
        .header()
        .iter()
        .filter_map(|h| h.strip_prefix("max "))
        .map(str::to_string)
        .collect();
    header.push("partition".into());
    header
}

/// The largest and smallest value of `coordinate` along orbit `row` of `profiles`, an orbit
/// of clusters `partition`.
fn extremes(
    (row, partition): (usize, Option<&str>),
    profiles: &Profiles<'_>,
    (header, coordinate): (&[String], &Resolved),
) -> (f64, f64) {
    let orbit = &profiles.values[row * profiles.nodes * profiles.width..]
        [..profiles.nodes * profiles.width];
    let (mut high, mut low) = (f64::NAN, f64::NAN);
    for values in orbit.chunks_exact(profiles.width) {
        let node = Node {
            header,
            values: &values[..header.len() - 1],
            partition,
        };
        if let Some(v) = coordinate.value(&node, 0) {
            high = high.max(v);
            low = low.min(v);
        }
    }
    (high, low)
}

/// The periodic branches of a diagram as their tables hold them: `orbits.csv` and
/// `orbit_special_points.csv` with their profiles, and the legend label of each branch.
pub(crate) struct OrbitDrawing<'a> {
    /// One row per orbit.
    pub orbits: &'a dyn Cells,
    /// The orbits' profiles.
    pub profiles: Profiles<'a>,
    /// One row per special orbit.
    pub special: &'a dyn Cells,
    /// Their profiles.
    pub special_profiles: Profiles<'a>,
    /// The label of orbit branch k.
    pub labels: &'a [String],
}

/// Periodic branches as an analysis wrote them, kept for its diagram.
pub(crate) struct WrittenOrbits {
    /// `orbits.csv`.
    pub header: Vec<String>,
    /// Its rows.
    pub rows: Vec<Vec<Cell>>,
    /// `orbit_special_points.csv`.
    pub special_header: Vec<String>,
    /// Its rows.
    pub special_rows: Vec<Vec<Cell>>,
    /// `orbits.npy`.
    pub profiles: Vec<f64>,
    /// `orbit_special_points.npy`.
    pub special_profiles: Vec<f64>,
    /// Mesh nodes per orbit in both arrays.
    pub nodes: usize,
    /// Coordinates per node in both arrays.
    pub width: usize,
    /// The label of orbit branch k.
    pub labels: Vec<String>,
}

impl WrittenOrbits {
    /// The curves and marks of [`periodic`].
    pub(crate) fn curves(
        &self,
        parameter: &str,
        coordinate: &Coordinate,
    ) -> Result<(Vec<DiagramBranch>, Vec<DiagramMark>), PlotError> {
        let profiles = |values| Profiles {
            values,
            nodes: self.nodes,
            width: self.width,
        };
        periodic(
            parameter,
            &OrbitDrawing {
                orbits: &WrittenTable {
                    header: &self.header,
                    rows: &self.rows,
                },
                profiles: profiles(&self.profiles),
                special: &WrittenTable {
                    header: &self.special_header,
                    rows: &self.special_rows,
                },
                special_profiles: profiles(&self.special_profiles),
                labels: &self.labels,
            },
            coordinate,
        )
    }
}

/// The curves of the periodic branches of a diagram (the largest and the smallest value of
/// `coordinate` along each orbit, two curves per branch) and the marks of their special
/// points (at the largest value); `parameter` names the parameter's column.
pub(crate) fn periodic(
    parameter: &str,
    drawing: &OrbitDrawing<'_>,
    coordinate: &Coordinate,
) -> Result<(Vec<DiagramBranch>, Vec<DiagramMark>), PlotError> {
    let OrbitDrawing {
        orbits,
        profiles,
        special,
        special_profiles,
        labels,
    } = drawing;
    let (orbits, special) = (*orbits, *special);
    let table_error = |what: &str| PlotError::NotABranchTable {
        problem: format!("no `{what}` column in the orbit tables"),
    };
    let header = node_header(orbits);
    // A range is drawn as one curve per branch, the difference of the other two.
    let (along, range) = match coordinate.resolve(&header)? {
        Resolved::Range(inner) => (*inner, true),
        along => (along, false),
    };
    let curves_per_branch = if range { 1 } else { 2 };
    let column =
        |table: &dyn Cells, name: &str| table.column(name).ok_or_else(|| table_error(name));
    let (branch, x, stable, partition) = (
        column(orbits, "orbit_branch")?,
        column(orbits, parameter)?,
        column(orbits, "stable")?,
        column(orbits, "partition")?,
    );
    // The partition of each orbit branch (the special points' table does not repeat it).
    let partition_of = |k: Option<f64>| {
        (0..orbits.rows())
            .find(|&row| orbits.number(row, branch) == k)
            .and_then(|row| orbits.text(row, partition))
    };
    let mut curves: Vec<DiagramBranch> = Vec::new();
    let mut current = None;
    for row in 0..orbits.rows() {
        let k = orbits.number(row, branch);
        if current != Some(k) || curves.is_empty() {
            current = Some(k);
            let label = k
                .and_then(|k| labels.get(k as usize))
                .cloned()
                .unwrap_or_default();
            for _ in 0..curves_per_branch {
                curves.push(DiagramBranch {
                    label: label.clone(),
                    points: Vec::new(),
                });
            }
        }
        let Some(p) = orbits.number(row, x) else {
            continue;
        };
        let is_stable = orbits.number(row, stable) == Some(1.0);
        let partition = orbits.text(row, partition);
        let (high, low) = extremes((row, partition.as_deref()), profiles, (&header, &along));
        let last = curves.len();
        if range {
            curves[last - 1].points.push((p, high - low, is_stable));
        } else {
            curves[last - 2].points.push((p, high, is_stable));
            curves[last - 1].points.push((p, low, is_stable));
        }
    }
    let mut marks = Vec::new();
    if special.rows() > 0 {
        let (kind, x) = (column(special, "kind")?, column(special, parameter)?);
        let (cluster, of_branch) = (special.column("cluster"), column(special, "orbit_branch")?);
        for row in 0..special.rows() {
            let Some(p) = special.number(row, x) else {
                continue;
            };
            let partition = partition_of(special.number(row, of_branch));
            let (top, bottom) = extremes(
                (row, partition.as_deref()),
                special_profiles,
                (&header, &along),
            );
            marks.push(DiagramMark {
                label: mark_label(special, row, kind, cluster),
                at: (p, if range { top - bottom } else { top }),
            });
        }
    }
    Ok((curves, marks))
}

/// A mark's label: its kind, and for a transverse point the cluster that splits (`T2`).
fn mark_label(table: &dyn Cells, row: usize, kind: usize, cluster: Option<usize>) -> String {
    let mut label = table
        .text(row, kind)
        .map(Cow::into_owned)
        .unwrap_or_default();
    if label == "T" {
        if let Some(c) = cluster.and_then(|c| table.text(row, c)) {
            label.push_str(&c);
        }
    }
    label
}

/// The diagrams' format and coordinate of `config`'s `[output]` (`diagram_format`,
/// `diagram_coordinate`), checked against the components of `model`.
pub(crate) fn diagram_choice(
    config: &Config,
    model: &dyn Model,
) -> Result<(PlotFormat, Option<Coordinate>), ConfigError> {
    let output = &config.output;
    let format = match &output.diagram_format {
        None => PlotFormat::Png,
        Some(name) => PlotFormat::parse(name).ok_or_else(|| {
            config.source.invalid(
                "output.diagram_format",
                name,
                "a diagram is written as `png`, `svg` or `pdf`",
            )
        })?,
    };
    let Some(text) = &output.diagram_coordinate else {
        return Ok((format, None));
    };
    let invalid = |message: String| {
        config
            .source
            .invalid("output.diagram_coordinate", text, message)
    };
    let coordinate: Coordinate = text
        .parse()
        .map_err(|e: PlotError| invalid(e.to_string()))?;
    let names = &model.layout().component_names;
    let has = |name: &str| names.iter().any(|n| n == name);
    let drawn = match &coordinate {
        Coordinate::Range(inner) => inner,
        other => other,
    };
    let known = match drawn {
        Coordinate::Norm | Coordinate::Range(_) => true,
        Coordinate::Component { name, .. } => has(name),
        Coordinate::Modulus { name, .. } => {
            has(&format!("Re {name}")) && has(&format!("Im {name}"))
        }
    };
    if !known {
        return Err(invalid(format!(
            "the model's components are {}; a modulus |W| needs `Re W` and `Im W`, or give `norm`",
            names
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    Ok((format, Some(coordinate)))
}

/// How a plot was drawn, as `record.json` keeps it (`plots`), for a redraw.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlotRecord {
    /// The title.
    pub title: String,
    /// The horizontal axis (the continued parameter).
    pub x: String,
    /// The vertical axis (the coordinate drawn).
    pub y: String,
    /// The names of a map's curves or of a spectrum's series, in order (absent for other
    /// plots): a curve may have no segment in the window, a series no value.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub curves: Vec<String>,
    /// The domain's length of a field's picture (absent for other plots).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// The times of the samples a snapshot picture shows, in its order (absent for other
    /// plots).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub times: Vec<f64>,
    /// A streamed simulation's pictures draw every `sample_stride`-th sample, from the first
    /// (absent: every sample).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_stride: Option<usize>,
    /// A streamed simulation's pictures draw every `unit_stride`-th unit (or grid point of
    /// a 1D field), from the first (absent: every unit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit_stride: Option<usize>,
}

/// Why a plot could not be redrawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// A file could not be read.
    #[error("cannot read {}: {message}", path.display())]
    Unreadable {
        /// The file.
        path: PathBuf,
        /// The system's message.
        message: String,
    },
    /// A saved table holds something it cannot hold.
    #[error("{}, line {line}: {message}", path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// The line, from 1 (the header).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The directory holds no finished analysis.
    #[error("{} holds no finished analysis (no record.json in it or in a directory below it)", path.display())]
    NotAnAnalysis {
        /// The directory.
        path: PathBuf,
    },
    /// The analysis kind has no plot that can be redrawn yet.
    #[error("{}: a `{kind}` analysis has no plot `plot` can redraw (it redraws bifurcation diagrams, two-parameter curves, exponents, sweeps, windows, branches of relative equilibria, scans' maps and spectra, and simulations' pictures)", path.display())]
    Unsupported {
        /// The analysis directory.
        path: PathBuf,
        /// Its kind.
        kind: String,
    },
    /// A table is not a branch table.
    #[error("not a branches.csv/special_points.csv table: {problem}")]
    NotABranchTable {
        /// What is missing.
        problem: String,
    },
    /// The coordinate asked for cannot be drawn.
    #[error("coordinate `{given}`: {problem}")]
    Coordinate {
        /// The coordinate as given.
        given: String,
        /// What is wrong.
        problem: String,
    },
    /// One output file was given for a directory of several analyses.
    #[error("one output file ({}) for {analyses} analyses: give one analysis's directory, or no output file to write each into its own", output.display())]
    OneOutputForMany {
        /// The file given.
        output: PathBuf,
        /// How many analyses the directory holds.
        analyses: usize,
    },
    /// One output file was given for an analysis of several plots.
    #[error("one output file ({}) for the {} plots of {} ({}): choose one with `--only`", output.display(), plots.len(), path.display(), plots.join(", "))]
    OneOutputForSeveralPlots {
        /// The file given.
        output: PathBuf,
        /// The analysis directory.
        path: PathBuf,
        /// Its plots.
        plots: Vec<String>,
    },
    /// The plot asked for is not one of the analysis's.
    #[error("{} has no plot `{name}`; its plots: {}", path.display(), if plots.is_empty() { "none".to_string() } else { plots.join(", ") })]
    NoSuchPlot {
        /// The analysis directory.
        path: PathBuf,
        /// The name asked for.
        name: String,
        /// Its plots.
        plots: Vec<String>,
    },
    /// The plot could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// What `clusterfold plot` draws and where.
#[derive(Debug, Clone, PartialEq)]
pub struct Replot {
    /// The coordinate a bifurcation diagram plots against the parameter; the diagram's
    /// default when `None`. (The other diagrams plot what their analysis drew.)
    pub coordinate: Option<Coordinate>,
    /// The image format.
    pub format: PlotFormat,
    /// Only the plot of this name (`bifurcation`, `curves`, `exponents`, `sweep`, `windows`,
    /// `branch`, `map`, `spectrum`); every plot of the analysis when `None`.
    pub only: Option<String>,
    /// The file to write (for one plot); `<analysis>/<plot>.<format>` when `None`.
    pub output: Option<PathBuf>,
}

impl Default for Replot {
    fn default() -> Self {
        Self {
            coordinate: None,
            format: PlotFormat::Png,
            only: None,
            output: None,
        }
    }
}

/// Redraws the plots of the analysis in `directory`, or of every analysis in the directories
/// right below it (a run's output directory), from their saved files; returns the files
/// written.
pub fn replot(directory: &Path, options: &Replot) -> Result<Vec<PathBuf>, PlotError> {
    if directory.join("record.json").is_file() {
        return replot_one(directory, options);
    }
    let entries = std::fs::read_dir(directory).map_err(|e| PlotError::Unreadable {
        path: directory.to_path_buf(),
        message: e.to_string(),
    })?;
    let mut analyses: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("record.json").is_file())
        .collect();
    analyses.sort();
    if analyses.is_empty() {
        return Err(PlotError::NotAnAnalysis {
            path: directory.to_path_buf(),
        });
    }
    if let (Some(output), true) = (&options.output, analyses.len() > 1) {
        return Err(PlotError::OneOutputForMany {
            output: output.clone(),
            analyses: analyses.len(),
        });
    }
    let mut written = Vec::new();
    for analysis in analyses {
        match replot_one(&analysis, options) {
            Ok(files) => written.extend(files),
            // A run's directory holds analyses of every kind: skip those without a diagram,
            // or without the one asked for.
            Err(PlotError::Unsupported { .. } | PlotError::NoSuchPlot { .. }) => {}
            Err(e) => return Err(e),
        }
    }
    Ok(written)
}

/// The plots of one analysis directory that `plot` redraws: its bifurcation diagram (of a
/// `continuation` or `atlas`) and the diagrams saved with their data.
fn replot_one(directory: &Path, options: &Replot) -> Result<Vec<PathBuf>, PlotError> {
    let record_path = directory.join("record.json");
    let text = std::fs::read_to_string(&record_path).map_err(|e| PlotError::Unreadable {
        path: record_path.clone(),
        message: e.to_string(),
    })?;
    let record: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| PlotError::Unreadable {
            path: record_path.clone(),
            message: e.to_string(),
        })?;
    let kind = record["kind"].as_str().unwrap_or("unknown").to_string();
    // The bifurcation diagram is drawn from the branch tables; every other plot from what
    // `plots` in the record says.
    let mut bifurcation = matches!(kind.as_str(), "continuation" | "atlas");
    let mut saved = Vec::new();
    if let Some(plots) = record["plots"].as_object() {
        for (name, drawn) in plots {
            if name == "bifurcation" {
                continue;
            }
            let drawn: PlotRecord =
                serde_json::from_value(drawn.clone()).map_err(|e| PlotError::Unreadable {
                    path: record_path.clone(),
                    message: format!("plots.{name}: {e}"),
                })?;
            saved.push((name.clone(), drawn));
        }
    }
    let names = |bifurcation: bool, saved: &[(String, PlotRecord)]| -> Vec<String> {
        let first = bifurcation.then(|| "bifurcation".to_string());
        first
            .into_iter()
            .chain(saved.iter().map(|(n, _)| n.clone()))
            .collect()
    };
    if let Some(only) = &options.only {
        if !names(bifurcation, &saved).contains(only) {
            return Err(PlotError::NoSuchPlot {
                path: directory.to_path_buf(),
                name: only.clone(),
                plots: names(bifurcation, &saved),
            });
        }
        bifurcation &= only == "bifurcation";
        saved.retain(|(n, _)| n == only);
    }
    let names = names(bifurcation, &saved);
    if names.is_empty() {
        return Err(PlotError::Unsupported {
            path: directory.to_path_buf(),
            kind,
        });
    }
    if let (Some(output), true) = (&options.output, names.len() > 1) {
        return Err(PlotError::OneOutputForSeveralPlots {
            output: output.clone(),
            path: directory.to_path_buf(),
            plots: names,
        });
    }
    let mut written = Vec::new();
    if bifurcation {
        written.push(bifurcation_diagram(directory, &record, &kind, options)?);
    }
    written.extend(super::diagram_data::redraw(
        directory,
        &saved,
        options.format,
        options.output.as_deref(),
    )?);
    Ok(written)
}

/// Redraws the bifurcation diagram of a `continuation` or `atlas` from its branch tables.
fn bifurcation_diagram(
    directory: &Path,
    record: &serde_json::Value,
    kind: &str,
    options: &Replot,
) -> Result<PathBuf, PlotError> {
    let branches = SavedTable::read(&directory.join("branches.csv"))?;
    let special = SavedTable::read(&directory.join("special_points.csv"))?;
    let parameter = branches.header().get(3).cloned().unwrap_or_default();
    let orbits = saved_orbits(directory, record)?;
    let (mut drawn, mut marks, coordinate) =
        diagram(&branches, &special, options.coordinate.as_ref())?;
    if let Some(saved) = orbits {
        let (curves, orbit_marks) = saved.curves(&parameter, &coordinate)?;
        drawn.extend(curves);
        marks.extend(orbit_marks);
    }
    let title = record["plots"]["bifurcation"]["title"]
        .as_str()
        .map(str::to_string)
        .unwrap_or_else(|| {
            format!(
                "{} ({} units): {} branches in {parameter}",
                record["model"]["name"].as_str().unwrap_or("model"),
                record["model"]["units"],
                kind
            )
        });
    let output = options
        .output
        .clone()
        .unwrap_or_else(|| directory.join(format!("bifurcation.{}", options.format.extension())));
    plot::bifurcation(
        &output,
        &title,
        (&parameter, &coordinate.label()),
        &drawn,
        &marks,
    )?;
    Ok(output)
}

/// The periodic branches a branch analysis saved: `orbits.csv`, `orbit_special_points.csv`
/// and their profiles, with each branch's legend label.
struct SavedOrbits {
    orbits: SavedTable,
    profiles: (Vec<u64>, Vec<f64>),
    special: SavedTable,
    special_profiles: (Vec<u64>, Vec<f64>),
    labels: Vec<String>,
}

/// The saved periodic branches of the analysis in `directory`; `None` when it has none.
fn saved_orbits(
    directory: &Path,
    record: &serde_json::Value,
) -> Result<Option<SavedOrbits>, PlotError> {
    let path = directory.join("orbits.csv");
    if !path.is_file() {
        return Ok(None);
    }
    let orbits = SavedTable::read(&path)?;
    if orbits.rows() == 0 {
        return Ok(None);
    }
    let array = |name: &str| {
        crate::output::npy::read(&directory.join(name)).map_err(|e| PlotError::Unreadable {
            path: directory.join(name),
            message: e.to_string(),
        })
    };
    let (born_at, partition, branch) = (
        orbits.column("born_at"),
        orbits.column("partition"),
        orbits.column("orbit_branch"),
    );
    let starts = record["details"]["orbits"]["branches"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    let labels = starts
        .iter()
        .enumerate()
        .map(|(k, start)| {
            let row = (0..orbits.rows())
                .find(|&r| branch.and_then(|b| orbits.number(r, b)) == Some(k as f64));
            let text = |column: Option<usize>| {
                row.zip(column)
                    .and_then(|(r, c)| orbits.text(r, c))
                    .map(Cow::into_owned)
                    .unwrap_or_default()
            };
            orbit_label(
                &text(partition),
                &text(born_at),
                start["parameter"].as_f64().unwrap_or(f64::NAN),
            )
        })
        .collect();
    Ok(Some(SavedOrbits {
        orbits,
        profiles: array("orbits.npy")?,
        special: SavedTable::read(&directory.join("orbit_special_points.csv"))?,
        special_profiles: array("orbit_special_points.npy")?,
        labels,
    }))
}

impl SavedOrbits {
    fn curves(
        &self,
        parameter: &str,
        coordinate: &Coordinate,
    ) -> Result<(Vec<DiagramBranch>, Vec<DiagramMark>), PlotError> {
        let profiles =
            |(shape, values): &(Vec<u64>, Vec<f64>)| -> Result<(usize, usize), PlotError> {
                match shape.as_slice() {
                [_, nodes, width] => Ok((*nodes as usize, *width as usize)),
                _ => Err(PlotError::NotABranchTable {
                    problem: format!(
                        "an orbit profile array of shape {shape:?} ({} values), not (orbits, nodes, coordinates)",
                        values.len()
                    ),
                }),
            }
            };
        let (nodes, width) = profiles(&self.profiles)?;
        let (special_nodes, special_width) = profiles(&self.special_profiles)?;
        periodic(
            parameter,
            &OrbitDrawing {
                orbits: &self.orbits,
                profiles: Profiles {
                    values: &self.profiles.1,
                    nodes,
                    width,
                },
                special: &self.special,
                special_profiles: Profiles {
                    values: &self.special_profiles.1,
                    nodes: special_nodes,
                    width: special_width,
                },
                labels: &self.labels,
            },
            coordinate,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> SavedTable {
        let mut lines = text.lines();
        let split = |l: &str| l.split(',').map(str::to_string).collect();
        SavedTable {
            header: split(lines.next().unwrap()),
            rows: lines.map(split).collect(),
        }
    }

    #[test]
    fn coordinates_are_read_as_written() {
        let parse = |s: &str| s.parse::<Coordinate>().unwrap();
        assert_eq!(parse("norm"), Coordinate::Norm);
        assert_eq!(
            parse("|W| (cluster 2)"),
            Coordinate::Modulus {
                name: "W".into(),
                cluster: 2
            }
        );
        assert_eq!(
            parse("Re W"),
            Coordinate::Component {
                name: "Re W".into(),
                cluster: 1
            }
        );
        assert_eq!(
            parse("range |W| (cluster 2)"),
            Coordinate::Range(Box::new(Coordinate::Modulus {
                name: "W".into(),
                cluster: 2
            }))
        );
        assert_eq!(
            parse("range norm").label(),
            "max - min of norm per unit (RMS over the units) over a cycle"
        );
        assert!("x (cluster 0)".parse::<Coordinate>().is_err());
        assert!("".parse::<Coordinate>().is_err());
        // A component may itself be called `range`.
        assert_eq!(
            parse("range"),
            Coordinate::Component {
                name: "range".into(),
                cluster: 1
            }
        );
        let nested = "range range x".parse::<Coordinate>().unwrap_err();
        assert!(nested.to_string().contains("not of a range"), "{nested}");
    }

    const BRANCHES: &str = "branch,partition,point,b,stable,frequency,x (cluster 1),y (cluster 1),x (cluster 2),y (cluster 2)\n\
        0,3,0,1.0,1,,2.0,0.5,,\n\
        0,3,1,2.0,0,,2.0,1.0,,\n\
        1,2-1,0,2.0,0,,3.0,1.0,0.0,4.0\n";

    #[test]
    fn a_constant_first_component_gives_way_to_one_that_varies() {
        let branches = table(BRANCHES);
        // x (cluster 1) is 2, 2, 3 (varies); on the sync branch alone it is constant.
        let sync = table(&BRANCHES.lines().take(3).collect::<Vec<_>>().join("\n"));
        assert_eq!(
            Coordinate::default_for(&sync),
            Coordinate::Component {
                name: "y".into(),
                cluster: 1
            }
        );
        assert_eq!(
            Coordinate::default_for(&branches),
            Coordinate::Component {
                name: "x".into(),
                cluster: 1
            }
        );
    }

    #[test]
    fn branches_split_by_number_and_the_norm_weights_clusters_by_size() {
        let branches = table(BRANCHES);
        let special = table("branch,partition,kind,b,unstable_before,unstable_after,frequency,cluster,x (cluster 1),y (cluster 1)\n0,3,T,1.5,0,2,0.0,1,2.0,0.75\n");
        let (drawn, marks, _) = diagram(&branches, &special, Some(&Coordinate::Norm)).unwrap();
        assert_eq!(drawn.len(), 2);
        assert_eq!(drawn[0].label, "3");
        assert_eq!(drawn[0].points[1], (2.0, 5f64.sqrt(), false));
        // (2 (9 + 1) + 1 (0 + 16)) / 3 = 12.
        assert_eq!(drawn[1].points[0].1, 12f64.sqrt());
        assert_eq!(marks[0].label, "T1");
        let missing = diagram(
            &branches,
            &special,
            Some(&Coordinate::Component {
                name: "z".into(),
                cluster: 1,
            }),
        )
        .unwrap_err()
        .to_string();
        assert!(missing.contains("`x (cluster 1)`"), "{missing}");
    }

    #[test]
    fn periodic_branches_are_their_orbits_extremes_and_marks_sit_on_the_top() {
        let nan = f64::NAN;
        let orbits = table(
            "orbit_branch,born_at,partition,point,b,stable,max x (cluster 1),min x (cluster 1),max y (cluster 1),min y (cluster 1)\n\
             0,HB,3,0,1.0,1,,,,\n\
             0,HB,3,1,1.1,0,,,,\n\
             1,T,2-1,0,2.0,1,,,,\n",
        );
        // Three nodes of (x, y) per orbit; the second orbit has two nodes (the third is NaN).
        let profiles = [
            1.0, 0.0, 0.0, 1.0, -1.0, 0.0, //
            2.0, 0.0, 0.0, 2.0, nan, nan, //
            0.5, 0.5, 0.25, 0.0, 0.75, -3.0,
        ];
        let special = table("orbit_branch,kind,b,period,cluster\n0,T,1.05,6.28,2\n1,PD,2.0,1.0,\n");
        let special_profiles = [0.5, 0.0, 3.0, 0.0, nan, nan, 0.0, 0.0, -1.0, 0.0, 0.5, 9.0];
        let labels = ["first".to_string(), "second".to_string()];
        let drawing = OrbitDrawing {
            orbits: &orbits,
            profiles: Profiles {
                values: &profiles,
                nodes: 3,
                width: 2,
            },
            special: &special,
            special_profiles: Profiles {
                values: &special_profiles,
                nodes: 3,
                width: 2,
            },
            labels: &labels,
        };
        let x = Coordinate::Component {
            name: "x".into(),
            cluster: 1,
        };
        let (curves, marks) = periodic("b", &drawing, &x).unwrap();
        assert_eq!(curves.len(), 4);
        assert_eq!(curves[0].label, "first");
        assert_eq!(curves[0].points, [(1.0, 1.0, true), (1.1, 2.0, false)]);
        assert_eq!(curves[1].points, [(1.0, -1.0, true), (1.1, 0.0, false)]);
        assert_eq!(curves[2].label, "second");
        assert_eq!(curves[2].points, [(2.0, 0.75, true)]);
        assert_eq!(curves[3].points, [(2.0, 0.25, true)]);
        assert_eq!(marks.len(), 2);
        assert_eq!((marks[0].label.as_str(), marks[0].at), ("T2", (1.05, 3.0)));
        assert_eq!((marks[1].label.as_str(), marks[1].at), ("PD", (2.0, 0.5)));
        // The norm per unit of a one-cluster orbit is the length of (x, y); the second branch
        // is of (2, 1) states with only its first cluster in the profiles, so 2/3 of its
        // square. A special point takes the partition of its own branch.
        let (curves, marks) = periodic("b", &drawing, &Coordinate::Norm).unwrap();
        assert_eq!(curves[0].points[1], (1.1, 2.0, false));
        assert_eq!(curves[1].points[1], (1.1, 2.0, false));
        let two_thirds = |square: f64| (2.0 * square / 3.0).sqrt();
        assert_eq!(curves[2].points[0].1, two_thirds(0.75 * 0.75 + 9.0));
        assert_eq!(curves[3].points[0].1, two_thirds(0.25 * 0.25));
        assert_eq!(marks[0].at.1, 3.0);
        assert_eq!(marks[1].at.1, two_thirds(81.0 + 0.25));
        // The range over a cycle: one curve per branch, max - min of x along each orbit, and
        // the marks at the range of their own orbit.
        let range = Coordinate::Range(Box::new(x));
        let (curves, marks) = periodic("b", &drawing, &range).unwrap();
        assert_eq!(curves.len(), 2);
        assert_eq!(curves[0].label, "first");
        assert_eq!(curves[0].points, [(1.0, 2.0, true), (1.1, 2.0, false)]);
        assert_eq!(curves[1].label, "second");
        assert_eq!(curves[1].points, [(2.0, 0.5, true)]);
        assert_eq!((marks[0].label.as_str(), marks[0].at), ("T2", (1.05, 2.5)));
        assert_eq!((marks[1].label.as_str(), marks[1].at), ("PD", (2.0, 1.5)));
    }

    #[test]
    fn an_equilibrium_has_no_range_over_a_cycle_where_its_cluster_exists() {
        let branches = table(BRANCHES);
        let special = table("branch,partition,point,b,kind,cluster,x (cluster 1),y (cluster 1),x (cluster 2),y (cluster 2)\n0,3,1,1.5,HB,,2.0,0.7,,\n");
        let range: Coordinate = "range x (cluster 2)".parse().unwrap();
        let (drawn, marks, coordinate) = diagram(&branches, &special, Some(&range)).unwrap();
        assert_eq!(coordinate, range);
        // Only the (2, 1) branch has a second cluster; the sync branch has no point to draw.
        assert_eq!(drawn.len(), 1);
        assert_eq!(drawn[0].points, [(2.0, 0.0, false)]);
        assert!(marks.is_empty());
        let (drawn, marks, _) =
            diagram(&branches, &special, Some(&"range y".parse().unwrap())).unwrap();
        assert_eq!(drawn.len(), 2);
        assert!(drawn.iter().flat_map(|b| &b.points).all(|p| p.1 == 0.0));
        assert_eq!(marks.len(), 1);
        assert_eq!((marks[0].label.as_str(), marks[0].at), ("HB", (1.5, 0.0)));
    }

    #[test]
    fn a_modulus_is_read_from_its_real_and_imaginary_columns() {
        let branches = table(
            "branch,partition,point,beta,stable,Re W (cluster 1),Im W (cluster 1)\n\
             0,2,0,-1.0,1,3.0,4.0\n\
             0,2,1,-0.5,1,3.0,4.0\n",
        );
        let special = table("branch,partition,kind,beta,cluster\n");
        let (drawn, marks, coordinate) = diagram(&branches, &special, None).unwrap();
        // |W| is the same on every row, Re W too: the first that varies is none, so the norm,
        // which is |W| per unit here.
        assert_eq!(coordinate, Coordinate::Norm);
        assert_eq!(drawn[0].points, [(-1.0, 5.0, true), (-0.5, 5.0, true)]);
        assert!(marks.is_empty());
        let modulus = "|W|".parse::<Coordinate>().unwrap();
        let (drawn, _, _) = diagram(&branches, &special, Some(&modulus)).unwrap();
        assert_eq!(drawn[0].points[0].1, 5.0);
        assert_eq!(modulus.label(), "|W| (cluster 1)");
    }

    #[test]
    fn a_change_within_rounding_of_the_values_size_is_not_a_variation() {
        // x moves by 1.0005e-6 at 1000: under 1e-9 (1 + 1000), so x counts as constant and y,
        // which moves, is drawn.
        let branches = table(
            "branch,partition,point,b,stable,x (cluster 1),y (cluster 1)\n\
             0,3,0,1.0,1,1000.0,0.0\n\
             0,3,1,2.0,1,1000.0000010005,1.0\n",
        );
        assert_eq!(
            Coordinate::default_for(&branches),
            Coordinate::Component {
                name: "y".into(),
                cluster: 1
            }
        );
        // 1.002e-6 is over it.
        let moved = table(
            "branch,partition,point,b,stable,x (cluster 1),y (cluster 1)\n\
             0,3,0,1.0,1,1000.0,0.0\n\
             0,3,1,2.0,1,1000.000001002,1.0\n",
        );
        assert_eq!(
            Coordinate::default_for(&moved),
            Coordinate::Component {
                name: "x".into(),
                cluster: 1
            }
        );
    }
}
