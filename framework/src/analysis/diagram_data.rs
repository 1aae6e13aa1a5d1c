//! Diagrams drawn from results that no table of the analysis holds in the form the diagram
//! reads: running exponents over time, a sweep's legs, stability windows, the curves of
//! special points in two parameters, a relative equilibrium's branch. Their data is written
//! beside the picture as `<name>_diagram.csv`, so `clusterfold plot DIR` redraws them in any
//! format and a researcher can redraw them with their own tools.
//!
//! The table has the columns `curve,label,x,y,stable`: the points of each curve in order,
//! `curve` its index from 0 (curves with the same label share a colour) and `stable` 1 for a
//! solid and 0 for a dashed line; then the markers, with `curve` and `stable` empty and the
//! marker's kind (`LP`, `T1`, `BP+T`) as its label. Numbers are written in shortest
//! round-trip form, so a redraw is the analysis's own picture, byte for byte.

use std::path::{Path, PathBuf};

use super::record::RecordBuilder;
use super::replot::{Cells, PlotError, PlotRecord, SavedTable};
use crate::output::csv::{self, Cell};
use crate::output::plot::{self, DiagramBranch, DiagramMark, PlotFormat};
use crate::output::OutputError;

/// The columns of a diagram's data table.
const HEADER: [&str; 5] = ["curve", "label", "x", "y", "stable"];

/// A diagram with its title and axes, to be drawn and saved as its data.
#[derive(Debug, Clone)]
pub(crate) struct DiagramData {
    /// The file stem of the picture and of its table (`exponents`).
    pub name: String,
    /// The title and the axes' names.
    pub drawn: PlotRecord,
    /// The curves.
    pub branches: Vec<DiagramBranch>,
    /// The markers.
    pub marks: Vec<DiagramMark>,
}

/// The name of the data table of the diagram `name`.
pub(crate) fn table_name(name: &str) -> String {
    format!("{name}_diagram.csv")
}

impl DiagramData {
    /// A diagram `name` titled `title` with `axes` (horizontal, vertical).
    pub fn new(
        name: &str,
        title: String,
        axes: (&str, &str),
        branches: Vec<DiagramBranch>,
        marks: Vec<DiagramMark>,
    ) -> Self {
        Self {
            name: name.to_string(),
            drawn: PlotRecord {
                title,
                x: axes.0.to_string(),
                y: axes.1.to_string(),
            },
            branches,
            marks,
        }
    }

    /// Writes the data table and the picture `<name>.<format>` into `directory`, and notes
    /// both files and how the picture was drawn in `record`.
    pub fn write(
        &self,
        directory: &Path,
        format: PlotFormat,
        record: &mut RecordBuilder,
    ) -> Result<(), OutputError> {
        let table = table_name(&self.name);
        let header: Vec<String> = HEADER.iter().map(|h| h.to_string()).collect();
        csv::write(&directory.join(&table), &header, &self.rows())?;
        record.file(&table);
        let picture = format!("{}.{}", self.name, format.extension());
        self.draw(&directory.join(&picture))?;
        record.file(&picture);
        record.plot(&self.name, self.drawn.clone());
        Ok(())
    }

    /// Draws the picture to `path`, in the format its extension names.
    pub fn draw(&self, path: &Path) -> Result<(), OutputError> {
        plot::bifurcation(
            path,
            &self.drawn.title,
            (&self.drawn.x, &self.drawn.y),
            &self.branches,
            &self.marks,
        )
    }

    /// The table's rows: every curve's points, then the markers.
    fn rows(&self) -> Vec<Vec<Cell>> {
        let points = self.branches.iter().enumerate().flat_map(|(c, branch)| {
            branch.points.iter().map(move |&(x, y, stable)| {
                vec![
                    Cell::Integer(c as i64),
                    Cell::Text(branch.label.clone()),
                    Cell::Number(x),
                    Cell::Number(y),
                    Cell::Integer(i64::from(stable)),
                ]
            })
        });
        let marks = self.marks.iter().map(|mark| {
            vec![
                Cell::Empty,
                Cell::Text(mark.label.clone()),
                Cell::Number(mark.at.0),
                Cell::Number(mark.at.1),
                Cell::Empty,
            ]
        });
        points.chain(marks).collect()
    }

    /// Reads the diagram `name` back from its table in `directory`, drawn as `drawn` says.
    pub fn read(directory: &Path, name: &str, drawn: &PlotRecord) -> Result<Self, PlotError> {
        let path = directory.join(table_name(name));
        let table = SavedTable::read(&path)?;
        let bad = |line: usize, message: String| PlotError::Malformed {
            path: path.clone(),
            line,
            message,
        };
        if table.header() != HEADER {
            return Err(bad(
                1,
                format!("the columns are not `{}`", HEADER.join(",")),
            ));
        }
        let mut branches: Vec<DiagramBranch> = Vec::new();
        let mut marks = Vec::new();
        for row in 0..table.rows() {
            let label = table
                .text(row, 1)
                .map(|t| t.into_owned())
                .unwrap_or_default();
            // The header is line 1.
            let line = row + 2;
            let number = |column: usize| {
                table.number(row, column).ok_or_else(|| {
                    bad(
                        line,
                        format!(
                            "`{}` is not a number",
                            table.text(row, column).unwrap_or_default()
                        ),
                    )
                })
            };
            let at = (number(2)?, number(3)?);
            let Some(curve) = table.text(row, 0) else {
                marks.push(DiagramMark { label, at });
                continue;
            };
            let index: usize = curve
                .parse()
                .map_err(|_| bad(line, format!("curve `{curve}` is not an index")))?;
            let stable = match table.text(row, 4).as_deref() {
                Some("1") => true,
                Some("0") => false,
                other => {
                    return Err(bad(
                        line,
                        format!("stable `{}` is neither 0 nor 1", other.unwrap_or_default()),
                    ))
                }
            };
            match index.cmp(&branches.len()) {
                std::cmp::Ordering::Less if index + 1 == branches.len() => {}
                std::cmp::Ordering::Equal => branches.push(DiagramBranch {
                    label,
                    points: Vec::new(),
                }),
                _ => {
                    return Err(bad(
                        line,
                        format!(
                            "curve {index} does not follow curve {} (curves are written whole, in order)",
                            branches.len().saturating_sub(1)
                        ),
                    ))
                }
            }
            branches[index].points.push((at.0, at.1, stable));
        }
        Ok(Self {
            name: name.to_string(),
            drawn: drawn.clone(),
            branches,
            marks,
        })
    }
}

/// Redraws every saved diagram of the analysis in `directory` listed in `plots` (its
/// `record.json`'s), as `<name>.<format>` there or at `output`; returns the files written.
pub(crate) fn redraw(
    directory: &Path,
    plots: &[(String, PlotRecord)],
    format: PlotFormat,
    output: Option<&Path>,
) -> Result<Vec<PathBuf>, PlotError> {
    let mut written = Vec::new();
    for (name, drawn) in plots {
        let diagram = DiagramData::read(directory, name, drawn)?;
        let path = output
            .map(Path::to_path_buf)
            .unwrap_or_else(|| directory.join(format!("{name}.{}", format.extension())));
        diagram.draw(&path)?;
        written.push(path);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "clusterfold-diagram-data-{name}-{}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn write_table(directory: &Path, diagram: &DiagramData) {
        let header: Vec<String> = HEADER.iter().map(|h| h.to_string()).collect();
        csv::write(
            &directory.join(table_name(&diagram.name)),
            &header,
            &diagram.rows(),
        )
        .unwrap();
    }

    #[test]
    fn a_diagram_reads_back_from_its_table_as_it_was_drawn() {
        let dir = scratch("round-trip");
        let diagram = DiagramData::new(
            "sweep",
            "a title".into(),
            ("beta", "amplitude"),
            vec![
                DiagramBranch {
                    label: "alpha = 1.1, up".into(),
                    points: vec![(-2.76, 0.1 + 0.2, true), (-2.74, -0.0, false)],
                },
                DiagramBranch {
                    label: "N = 16".into(),
                    points: vec![(1e-300, f64::MAX, true)],
                },
                // The same label again: a curve of its own, in its place.
                DiagramBranch {
                    label: "N = 16".into(),
                    points: vec![(5.0, 6.0, false), (7.0, 8.0, true)],
                },
            ],
            vec![
                DiagramMark {
                    label: "T1".into(),
                    at: (-2.75, 0.25),
                },
                DiagramMark {
                    label: "CS".into(),
                    at: (-1.866, 1.232),
                },
            ],
        );
        write_table(&dir, &diagram);
        // The name docs/config.md gives it.
        assert!(dir.join("sweep_diagram.csv").is_file());
        let back = DiagramData::read(&dir, "sweep", &diagram.drawn).unwrap();
        assert_eq!(back.branches.len(), 3);
        for (a, b) in back.branches.iter().zip(&diagram.branches) {
            assert_eq!(a.label, b.label);
            assert_eq!(a.points.len(), b.points.len());
            for (p, q) in a.points.iter().zip(&b.points) {
                assert_eq!(
                    (p.0.to_bits(), p.1.to_bits(), p.2),
                    (q.0.to_bits(), q.1.to_bits(), q.2)
                );
            }
        }
        let marks: Vec<(&str, (f64, f64))> = back
            .marks
            .iter()
            .map(|m| (m.label.as_str(), m.at))
            .collect();
        assert_eq!(marks, [("T1", (-2.75, 0.25)), ("CS", (-1.866, 1.232))]);
    }

    #[test]
    fn a_table_that_is_not_a_diagrams_is_refused_at_its_line() {
        let dir = scratch("malformed");
        let drawn = PlotRecord {
            title: String::new(),
            x: String::new(),
            y: String::new(),
        };
        let refused = |text: &str| {
            std::fs::write(dir.join(table_name("d")), text).unwrap();
            match DiagramData::read(&dir, "d", &drawn) {
                Err(PlotError::Malformed { line, message, .. }) => (line, message),
                other => panic!("{text:?}: {other:?}"),
            }
        };
        let (line, message) = refused("curve,label,x,y\n0,a,1,2\n");
        assert_eq!(line, 1, "{message}");
        let (line, message) = refused("curve,label,x,y,stable\n0,a,1,2,1\n0,a,1,x,1\n");
        assert_eq!(line, 3);
        assert!(message.contains("`x`"), "{message}");
        let (line, message) = refused("curve,label,x,y,stable\n0,a,1,2,2\n");
        assert_eq!(line, 2);
        assert!(message.contains("stable `2`"), "{message}");
        // Curves come whole and in order: 0, 1, 0 or 0, 2 is not a table this module wrote.
        let (line, _) = refused("curve,label,x,y,stable\n0,a,1,2,1\n1,b,1,2,1\n0,a,3,4,1\n");
        assert_eq!(line, 4);
        let (line, _) = refused("curve,label,x,y,stable\n0,a,1,2,1\n2,b,1,2,1\n");
        assert_eq!(line, 3);
        let (line, message) = refused("curve,label,x,y,stable\nfirst,a,1,2,1\n");
        assert_eq!(line, 2);
        assert!(message.contains("`first`"), "{message}");
    }
}
