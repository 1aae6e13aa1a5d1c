//! `start = { from = "run/special_points.csv", row = N }` (or `label = "HB"`): a point an
//! earlier run saved, read back as the start of an analysis (AUTO's restart from a labelled
//! solution).
//!
//! Both tables a branch analysis writes can be read: `special_points.csv` (a row is a located
//! special point, whose `kind` column says which) and `branches.csv` (a row is a point of a
//! branch). Either heads its columns `branch, partition, <kind or point>, <parameter>, ...`
//! and names the state columns `"<component> (cluster c)"` and `frequency`; the reader finds
//! them by name, so it follows the files' layout, not a column count.

use std::path::{Path, PathBuf};

use crate::model::{ClusterGuess, Model};
use crate::output::npy;
use crate::symmetry::Partition;

/// A point read back from a saved table.
#[derive(Debug, Clone, PartialEq)]
pub struct SavedPoint {
    /// The special point's label (`LP`, `BP`, `HB`, `T`) of a `special_points.csv` row;
    /// `None` for a row of `branches.csv`.
    pub kind: Option<String>,
    /// The continued parameter of the run that saved it (the table's fourth column) and its
    /// value on the row.
    pub parameter: (String, f64),
    /// The partition, the cluster coordinates and the frequency on the row.
    pub guess: ClusterGuess,
}

/// Why a saved point could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SavedPointError {
    /// The file could not be read.
    #[error("cannot read {}: {message}", path.display())]
    Unreadable {
        /// The resolved path.
        path: PathBuf,
        /// The system's message.
        message: String,
    },
    /// The file is not a table a branch analysis writes.
    #[error("{} is not a branches.csv, special_points.csv, orbits.csv or orbit_special_points.csv (its header is `{header}`)", path.display())]
    NotABranchTable {
        /// The resolved path.
        path: PathBuf,
        /// Its first line.
        header: String,
    },
    /// No row of the table has the label asked for.
    #[error("{} has no row of kind `{label}` (its kinds: {kinds})", path.display())]
    NoSuchLabel {
        /// The resolved path.
        path: PathBuf,
        /// The label asked for.
        label: String,
        /// The kinds the table has, comma-separated (`none` for none).
        kinds: String,
    },
    /// Several rows have the label asked for, and no `row` says which.
    #[error(
        "{} has {} rows of kind `{label}` (rows {}): give `row` as well to say which",
        path.display(),
        rows.len(),
        rows.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")
    )]
    AmbiguousLabel {
        /// The resolved path.
        path: PathBuf,
        /// The label asked for.
        label: String,
        /// The rows that have it.
        rows: Vec<usize>,
    },
    /// The row asked for has another label than the one asked for.
    #[error("{}, row {row}, is of kind `{kind}`, not `{label}`", path.display())]
    WrongLabel {
        /// The resolved path.
        path: PathBuf,
        /// The row.
        row: usize,
        /// The label asked for.
        label: String,
        /// The row's own kind.
        kind: String,
    },
    /// A label was asked of a table without labels (a `branches.csv`).
    #[error("{} has no `kind` column to find label `{label}` in: labels are the kinds of a special_points.csv or an orbit_special_points.csv", path.display())]
    Unlabelled {
        /// The resolved path.
        path: PathBuf,
        /// The label asked for.
        label: String,
    },
    /// The profile of a saved orbit is missing or does not fit its table.
    #[error("the profile of {}, row {row}: {message}", path.display())]
    Profile {
        /// The resolved path of the table.
        path: PathBuf,
        /// The row.
        row: usize,
        /// What is wrong (the array's own path included).
        message: String,
    },
    /// The row asked for is not in the file.
    #[error("{} has rows 1 to {rows} under its header, not row {row}", path.display())]
    NoSuchRow {
        /// The resolved path.
        path: PathBuf,
        /// The row asked for (1: the first under the header).
        row: usize,
        /// How many rows it has.
        rows: usize,
    },
    /// A cell of the row that is missing or not what its column holds.
    #[error("{}, row {row}, column `{column}`: {problem}", path.display())]
    Cell {
        /// The resolved path.
        path: PathBuf,
        /// The row.
        row: usize,
        /// The column's header.
        column: String,
        /// What is wrong.
        problem: String,
    },
}

/// Which row of a saved table to read: by number, by label (the `kind` of a special point,
/// which must then be unique in the table), or both (the row, checked to have the label).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RowChoice<'a> {
    /// The row, 1 being the first under the header.
    pub row: Option<usize>,
    /// The special point's kind, as in the table's `kind` column (`HB`, `LP`, `BP`, `T`).
    pub label: Option<&'a str>,
}

impl From<usize> for RowChoice<'_> {
    fn from(row: usize) -> Self {
        Self {
            row: Some(row),
            label: None,
        }
    }
}

/// A saved table: its header and its non-empty rows.
struct Table {
    path: PathBuf,
    header: Vec<String>,
    rows: Vec<String>,
}

/// One row of a [`Table`], read by column name.
struct Row<'t> {
    table: &'t Table,
    /// 1 for the first under the header.
    number: usize,
    cells: Vec<&'t str>,
}

impl Table {
    fn read(path: &Path) -> Result<Self, SavedPointError> {
        let (header, rows) =
            crate::output::csv::read_lines(path).map_err(|e| SavedPointError::Unreadable {
                path: path.to_path_buf(),
                message: e.to_string(),
            })?;
        Ok(Self {
            path: path.to_path_buf(),
            header,
            rows,
        })
    }

    /// Whether the header starts with these columns.
    fn starts_with(&self, columns: &[&str]) -> bool {
        self.header.len() > columns.len() && self.header.iter().zip(columns).all(|(h, c)| h == c)
    }

    fn not_a_branch_table(&self) -> SavedPointError {
        SavedPointError::NotABranchTable {
            path: self.path.clone(),
            header: self.header.join(","),
        }
    }

    /// The row `choice` names.
    fn row(&self, choice: RowChoice<'_>) -> Result<Row<'_>, SavedPointError> {
        let header: Vec<&str> = self.header.iter().map(String::as_str).collect();
        let rows: Vec<&str> = self.rows.iter().map(String::as_str).collect();
        let number = choose_row(&self.path, &header, &rows, choice)?;
        let line =
            number
                .checked_sub(1)
                .and_then(|i| rows.get(i))
                .ok_or(SavedPointError::NoSuchRow {
                    path: self.path.clone(),
                    row: number,
                    rows: rows.len(),
                })?;
        Ok(Row {
            table: self,
            number,
            cells: line.split(',').collect(),
        })
    }
}

impl Row<'_> {
    fn problem(&self, column: &str, problem: String) -> SavedPointError {
        SavedPointError::Cell {
            path: self.table.path.clone(),
            row: self.number,
            column: column.to_string(),
            problem,
        }
    }

    fn cell(&self, column: &str) -> Result<&str, SavedPointError> {
        let index = self
            .table
            .header
            .iter()
            .position(|h| h == column)
            .ok_or_else(|| self.problem(column, "the table has no such column".into()))?;
        Ok(self.cells.get(index).copied().unwrap_or("").trim())
    }

    /// The number in `column`; `None` for an empty cell.
    fn number(&self, column: &str) -> Result<Option<f64>, SavedPointError> {
        let text = self.cell(column)?;
        if text.is_empty() {
            return Ok(None);
        }
        text.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .map(Some)
            .ok_or_else(|| self.problem(column, format!("`{text}` is not a finite number")))
    }

    /// The number in `column`, which must not be empty (`what` names it).
    fn required(&self, column: &str, what: &str) -> Result<f64, SavedPointError> {
        self.number(column)?
            .ok_or_else(|| self.problem(column, format!("the {what} is empty")))
    }

    /// The partition in column `partition`, of the model's units.
    fn partition(&self, model: &dyn Model) -> Result<Partition, SavedPointError> {
        let label = self.cell("partition")?;
        let sizes: Vec<usize> = label
            .split('-')
            .map(|s| s.parse::<usize>())
            .collect::<Result<_, _>>()
            .map_err(|_| {
                self.problem("partition", format!("`{label}` is not a partition label"))
            })?;
        Partition::of(model.layout().units, &sizes)
            .map_err(|e| self.problem("partition", format!("`{label}`: {e}")))
    }
}

impl SavedPoint {
    /// Reads the row `choice` names (a row number, 1 being the first under the header, and/or
    /// a special point's label) of the table at `path` as a state of `model`.
    pub fn read<'a>(
        path: &Path,
        choice: impl Into<RowChoice<'a>>,
        model: &dyn Model,
    ) -> Result<Self, SavedPointError> {
        let table = Table::read(path)?;
        if !table.starts_with(&["branch", "partition"]) || table.header.len() < 4 {
            return Err(table.not_a_branch_table());
        }
        let row = table.row(choice.into())?;
        let partition = row.partition(model)?;
        let layout = model.layout();
        let parameter = table.header[3].clone();
        let value = row.required(&parameter, "parameter value")?;
        let mut clusters = Vec::with_capacity(partition.clusters() * layout.unit_dimension);
        for c in 1..=partition.clusters() {
            for name in &layout.component_names {
                clusters.push(row.required(&format!("{name} (cluster {c})"), "coordinate")?);
            }
        }
        let kind = if table.header.iter().any(|h| h == "kind") {
            Some(row.cell("kind")?.to_string())
        } else {
            None
        };
        Ok(Self {
            kind,
            parameter: (parameter, value),
            guess: ClusterGuess {
                partition,
                clusters,
                frequency: row.number("frequency")?,
            },
        })
    }
}

/// A periodic orbit read back from a saved `orbits.csv` or `orbit_special_points.csv` row,
/// with its profile from the arrays written beside the table (`orbits.npy` and
/// `orbit_times.npy`, or `orbit_special_points.npy` and `orbit_special_times.npy`).
#[derive(Debug, Clone, PartialEq)]
pub struct SavedOrbit {
    /// The special point's label (`LPC`, `PD`, `NS`, `BPC`, `T`) of an
    /// `orbit_special_points.csv` row; `None` for a row of `orbits.csv`.
    pub kind: Option<String>,
    /// The continued parameter of the run that saved it and its value on the row.
    pub parameter: (String, f64),
    /// The partition the orbit lives in.
    pub partition: Partition,
    /// The period.
    pub period: f64,
    /// The frame's frequency (relative periodic orbits; for a special point, that of the
    /// nearest orbit of its branch, a guess the correction refines).
    pub frequency: Option<f64>,
    /// The orbit's values at its mesh nodes, one cluster state per node.
    pub profile: Vec<f64>,
    /// The rescaled times of the nodes.
    pub times: Vec<f64>,
}

impl SavedOrbit {
    /// Whether the table at `path` is one of the orbit tables (its header starts with
    /// `orbit_branch`); false for any other file or a missing one.
    pub fn is_orbit_table(path: &Path) -> bool {
        std::fs::read_to_string(path)
            .map(|text| text.starts_with("orbit_branch,"))
            .unwrap_or(false)
    }

    /// Reads the row `choice` names of the orbit table at `path`, with its profile, as an
    /// orbit of `model`.
    pub fn read<'a>(
        path: &Path,
        choice: impl Into<RowChoice<'a>>,
        model: &dyn Model,
    ) -> Result<Self, SavedPointError> {
        let table = Table::read(path)?;
        let orbits = table.starts_with(&["orbit_branch", "born_at", "partition", "point"]);
        let special = table.starts_with(&["orbit_branch", "kind"]);
        if !(orbits && table.header.len() > 6 || special && table.header.len() > 3) {
            return Err(table.not_a_branch_table());
        }
        let row = table.row(choice.into())?;
        let directory = path.parent().unwrap_or(Path::new("."));
        let (parameter, kind, partition, frequency, arrays) = if orbits {
            let parameter = table.header[4].clone();
            let value = row.required(&parameter, "parameter value")?;
            (
                (parameter, value),
                None,
                row.partition(model)?,
                row.number("frequency")?,
                ("orbits.npy", "orbit_times.npy"),
            )
        } else {
            let parameter = table.header[2].clone();
            let value = row.required(&parameter, "parameter value")?;
            // The partition and the frame's frequency are those of the special point's branch
            // in the orbits.csv beside it (the orbit nearest in the parameter).
            let branch = row.cell("orbit_branch")?.to_string();
            let others = Table::read(&directory.join("orbits.csv"))?;
            let nearest = (1..=others.rows.len())
                .filter_map(|r| others.row(RowChoice::from(r)).ok())
                .filter(|r| r.cell("orbit_branch").is_ok_and(|b| b == branch))
                .filter_map(|r| Some((r.number(&parameter).ok()??, r)))
                .min_by(|a, b| (a.0 - value).abs().total_cmp(&(b.0 - value).abs()))
                .map(|(_, r)| r)
                .ok_or_else(|| {
                    row.problem(
                        "orbit_branch",
                        format!(
                            "orbits.csv beside it has no orbit of branch {branch} in `{parameter}`"
                        ),
                    )
                })?;
            (
                (parameter, value),
                Some(row.cell("kind")?.to_string()),
                nearest.partition(model)?,
                nearest.number("frequency")?,
                ("orbit_special_points.npy", "orbit_special_times.npy"),
            )
        };
        let profile_error = |message: String| SavedPointError::Profile {
            path: path.to_path_buf(),
            row: row.number,
            message,
        };
        let array = |name: &str| {
            let file = directory.join(name);
            npy::read(&file).map_err(|e| profile_error(e.to_string()))
        };
        let ((profile_shape, profiles), (times_shape, all_times)) =
            (array(arrays.0)?, array(arrays.1)?);
        let rows = table.rows.len() as u64;
        if profile_shape.len() != 3
            || times_shape.len() != 2
            || profile_shape[0] != rows
            || times_shape[..2] != profile_shape[..2]
        {
            return Err(profile_error(format!(
                "{} has shape {profile_shape:?} and {} {times_shape:?}: not (rows, nodes, \
                 coordinates) and (rows, nodes) for the table's {rows} rows",
                arrays.0, arrays.1
            )));
        }
        let (nodes, width) = (profile_shape[1] as usize, profile_shape[2] as usize);
        let own = partition.clusters() * model.layout().unit_dimension;
        let index = row.number - 1;
        let times: Vec<f64> = all_times[index * nodes..(index + 1) * nodes]
            .iter()
            .copied()
            .take_while(|t| !t.is_nan())
            .collect();
        let mut profile = Vec::with_capacity(times.len() * own);
        for node in 0..times.len() {
            let at = (index * nodes + node) * width;
            profile.extend_from_slice(&profiles[at..at + own.min(width)]);
        }
        if own > width || times.is_empty() || profile.iter().any(|v| !v.is_finite()) {
            return Err(profile_error(format!(
                "{} holds no complete orbit of {own} coordinates for this row",
                arrays.0
            )));
        }
        Ok(Self {
            kind,
            parameter,
            partition,
            period: row.required("period", "period")?,
            frequency,
            profile,
            times,
        })
    }
}

/// The row number `choice` names in a table of `rows` under `header`.
fn choose_row(
    path: &Path,
    header: &[&str],
    rows: &[&str],
    choice: RowChoice<'_>,
) -> Result<usize, SavedPointError> {
    let Some(label) = choice.label else {
        return Ok(choice.row.expect("a row choice names a row or a label"));
    };
    let Some(column) = header.iter().position(|h| *h == "kind") else {
        return Err(SavedPointError::Unlabelled {
            path: path.to_path_buf(),
            label: label.to_string(),
        });
    };
    let kind_of = |line: &str| line.split(',').nth(column).unwrap_or("").trim().to_string();
    let labelled: Vec<usize> = (1..=rows.len())
        .filter(|&r| kind_of(rows[r - 1]) == label)
        .collect();
    match (choice.row, labelled.as_slice()) {
        (Some(row), _) if labelled.contains(&row) => Ok(row),
        (Some(row), _) if row >= 1 && row <= rows.len() => Err(SavedPointError::WrongLabel {
            path: path.to_path_buf(),
            row,
            label: label.to_string(),
            kind: kind_of(rows[row - 1]),
        }),
        // out of the table: reported as such by the caller
        (Some(row), _) => Ok(row),
        (None, [row]) => Ok(*row),
        (None, []) => {
            let mut kinds: Vec<String> = rows.iter().map(|l| kind_of(l)).collect();
            kinds.sort();
            kinds.dedup();
            Err(SavedPointError::NoSuchLabel {
                path: path.to_path_buf(),
                label: label.to_string(),
                kinds: if kinds.is_empty() {
                    "none".into()
                } else {
                    kinds.join(", ")
                },
            })
        }
        (None, several) => Err(SavedPointError::AmbiguousLabel {
            path: path.to_path_buf(),
            label: label.to_string(),
            rows: several.to_vec(),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::models::{NormalForm, NormalFormKind};

    fn saved<'a>(text: &str, row: impl Into<RowChoice<'a>>) -> Result<SavedPoint, SavedPointError> {
        // One file per call: the tests run in parallel.
        static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let path = std::env::temp_dir().join(format!(
            "clusterfold-saved-point-{}-{call}.csv",
            std::process::id()
        ));
        std::fs::write(&path, text).unwrap();
        let model = NormalForm::new(NormalFormKind::FoldBesidePitchfork);
        let point = SavedPoint::read(&path, row, &model);
        std::fs::remove_file(&path).unwrap();
        point.map_err(|e| match e {
            SavedPointError::Cell {
                row,
                column,
                problem,
                ..
            } => SavedPointError::Cell {
                path: PathBuf::new(),
                row,
                column,
                problem,
            },
            other => other,
        })
    }

    const SPECIAL: &str = "branch,partition,kind,lambda,unstable_before,unstable_after,\
                           frequency,cluster,x (cluster 1),y (cluster 1)\n\
                           0,1,LP,1.5e-12,0,1,,,0.0,2.5e-7\n\
                           0,1,BP,0.0625,1,2,,,-1e-13,0.25\n";

    #[test]
    fn a_row_is_read_by_its_column_names() {
        let point = saved(SPECIAL, 2).unwrap();
        assert_eq!(point.kind.as_deref(), Some("BP"));
        assert_eq!(point.parameter, ("lambda".to_string(), 0.0625));
        assert_eq!(point.guess.clusters, [-1e-13, 0.25]);
        assert_eq!(point.guess.frequency, None);
        assert_eq!(point.guess.partition.sizes(), [1]);
        assert_eq!(saved(SPECIAL, 1).unwrap().parameter.1, 1.5e-12);
        // A branches.csv row has no kind, and its columns in another order.
        let branch = "branch,partition,point,lambda,stable,unstable,unstable_reduced,\
                      unstable_integrity,frequency,y (cluster 1),x (cluster 1)\n\
                      3,1,7,0.5,1,0,0,0,2.0,0.7,0.1\n";
        let point = saved(branch, 1).unwrap();
        assert_eq!(point.kind, None);
        assert_eq!(point.guess.clusters, [0.1, 0.7]);
        assert_eq!(point.guess.frequency, Some(2.0));
    }

    fn by_label(label: &str, row: Option<usize>) -> Result<SavedPoint, SavedPointError> {
        saved(
            SPECIAL,
            RowChoice {
                row,
                label: Some(label),
            },
        )
    }

    #[test]
    fn a_row_is_found_by_its_label_which_must_be_unique_or_agree_with_the_row() {
        assert_eq!(by_label("BP", None).unwrap(), saved(SPECIAL, 2).unwrap());
        assert_eq!(by_label("LP", None).unwrap(), saved(SPECIAL, 1).unwrap());
        assert_eq!(by_label("LP", Some(1)).unwrap(), saved(SPECIAL, 1).unwrap());
        match by_label("HB", None) {
            Err(SavedPointError::NoSuchLabel { label, kinds, .. }) => {
                assert_eq!((label.as_str(), kinds.as_str()), ("HB", "BP, LP"));
            }
            other => panic!("{other:?}"),
        }
        match by_label("LP", Some(5)) {
            Err(SavedPointError::NoSuchRow { row, rows, .. }) => assert_eq!((row, rows), (5, 2)),
            other => panic!("{other:?}"),
        }
        match by_label("LP", Some(2)) {
            Err(SavedPointError::WrongLabel { row, kind, .. }) => {
                assert_eq!((row, kind.as_str()), (2, "BP"))
            }
            other => panic!("{other:?}"),
        }
        let twice = format!("{SPECIAL}0,1,LP,0.75,1,0,,,0.0,0.5\n");
        let ambiguous = saved(
            &twice,
            RowChoice {
                row: None,
                label: Some("LP"),
            },
        );
        match ambiguous {
            Err(e @ SavedPointError::AmbiguousLabel { .. }) => {
                assert!(
                    e.to_string().contains("2 rows of kind `LP` (rows 1, 3)"),
                    "{e}"
                );
            }
            other => panic!("{other:?}"),
        }
        let third = saved(
            &twice,
            RowChoice {
                row: Some(3),
                label: Some("LP"),
            },
        );
        assert_eq!(third.unwrap().parameter.1, 0.75);
        let branch = "branch,partition,point,lambda,x (cluster 1),y (cluster 1)\n0,1,0,0.5,0,1\n";
        let unlabelled = saved(
            branch,
            RowChoice {
                row: None,
                label: Some("LP"),
            },
        );
        assert!(
            matches!(unlabelled, Err(SavedPointError::Unlabelled { .. })),
            "{unlabelled:?}"
        );
    }

    #[test]
    fn a_bad_row_or_table_is_named() {
        assert!(matches!(
            saved(SPECIAL, 3),
            Err(SavedPointError::NoSuchRow {
                row: 3,
                rows: 2,
                ..
            })
        ));
        assert!(matches!(
            saved(SPECIAL, 0),
            Err(SavedPointError::NoSuchRow { row: 0, .. })
        ));
        for table in [
            "curve,kind,point,a,b\n0,LP,0,1,2\n",
            "branch,kind,point,a,b\n0,LP,0,1,2\n",
            "curve,partition,point,a,b\n0,1,0,1,2\n",
            "branch,partition,kind\n0,1,LP\n",
        ] {
            assert!(
                matches!(
                    saved(table, 1),
                    Err(SavedPointError::NotABranchTable { .. })
                ),
                "{table}"
            );
        }
        // Four columns make a table, here one without the model's state columns.
        assert!(matches!(
            saved("branch,partition,point,lambda\n0,1,0,0.5\n", 1),
            Err(SavedPointError::Cell { column, .. }) if column == "x (cluster 1)"
        ));
        let cell = |text: &str| saved(text, 1).unwrap_err().to_string();
        assert_eq!(
            cell(
                &SPECIAL
                    .replace("-1e-13", "abc")
                    .replace("0,1,LP,1.5e-12,0,1,,,0.0,2.5e-7\n", "")
            ),
            ", row 1, column `x (cluster 1)`: `abc` is not a finite number"
        );
        assert!(cell(&SPECIAL.replace("0,1,LP", "0,1-1,LP"))
            .starts_with(", row 1, column `partition`: `1-1`: "));
        assert_eq!(
            cell(&SPECIAL.replace("y (cluster 1)", "z (cluster 1)")),
            ", row 1, column `y (cluster 1)`: the table has no such column"
        );
        assert_eq!(
            cell(&SPECIAL.replace("0,1,LP,1.5e-12", "0,1,LP,")),
            ", row 1, column `lambda`: the parameter value is empty"
        );
    }
}
