//! Plots written with the data they are drawn from ([`SavedPlot`]), so that
//! `clusterfold plot DIR` redraws them in any format and a researcher can redraw them with
//! their own tools:
//!
//! - diagrams drawn from results that no table of the analysis holds in the form the diagram
//!   reads (running exponents over time, a sweep's legs, stability windows, the curves of
//!   special points in two parameters, a relative equilibrium's branch): [`DiagramData`],
//!   saved as `<name>_diagram.csv`;
//! - a scan's map ([`MapData`]): its counts are read back from `grid.csv`, the closed-form
//!   curves on top are saved as `map_curves.csv`;
//! - a spectrum ([`SpectrumData`]), saved as `spectrum_eigenvalues.csv`.
//!
//! Every table is a diagram table with the columns `curve,label,x,y,stable`: the points of
//! each curve in order, `curve` its index from 0 (curves with the same label share a colour)
//! and `stable` 1 for a solid and 0 for a dashed line; then the markers, with `curve` and
//! `stable` empty and the marker's kind (`LP`, `T1`, `BP+T`) as its label. Numbers are
//! written in shortest round-trip form, so a redraw is the analysis's own picture, byte for
//! byte.

use std::path::{Path, PathBuf};

use super::record::RecordBuilder;
use super::replot::{Cells, PlotError, PlotRecord, SavedTable};
use super::simulation_plots;
use crate::output::csv::{self, Cell};
use crate::output::plot::{self, Curve, DiagramBranch, DiagramMark, PlotFormat};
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

/// A plot written with the data it is drawn from, and redrawn from that data.
pub(crate) trait SavedPlot {
    /// The picture's file stem, and its key under `plots` in `record.json`.
    fn name(&self) -> &str;
    /// The file name of its data table.
    fn table(&self) -> String;
    /// How it is drawn: title, axes, the names of its series.
    fn drawn(&self) -> &PlotRecord;
    /// Writes its data table to `path`.
    fn write_data(&self, path: &Path) -> Result<(), OutputError>;
    /// Draws it to `path`, in the format the extension names.
    fn draw(&self, path: &Path) -> Result<(), OutputError>;

    /// Writes the data table and the picture `<name>.<format>` into `directory`, and notes
    /// both files and how the picture was drawn in `record`.
    fn write(
        &self,
        directory: &Path,
        format: PlotFormat,
        record: &mut RecordBuilder,
    ) -> Result<(), OutputError> {
        let table = self.table();
        self.write_data(&directory.join(&table))?;
        record.file(&table);
        let picture = format!("{}.{}", self.name(), format.extension());
        self.draw(&directory.join(&picture))?;
        record.file(&picture);
        record.plot(self.name(), self.drawn().clone());
        Ok(())
    }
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
                curves: Vec::new(),
                ..PlotRecord::default()
            },
            branches,
            marks,
        }
    }

    /// Reads the diagram `name` back from its table in `directory`, drawn as `drawn` says.
    pub fn read(directory: &Path, name: &str, drawn: &PlotRecord) -> Result<Self, PlotError> {
        let (branches, marks) = read_table(&directory.join(table_name(name)))?;
        Ok(Self {
            name: name.to_string(),
            drawn: drawn.clone(),
            branches,
            marks,
        })
    }
}

impl SavedPlot for DiagramData {
    fn name(&self) -> &str {
        &self.name
    }

    fn table(&self) -> String {
        table_name(&self.name)
    }

    fn drawn(&self) -> &PlotRecord {
        &self.drawn
    }

    fn write_data(&self, path: &Path) -> Result<(), OutputError> {
        write_table(path, &self.branches, &self.marks)
    }

    fn draw(&self, path: &Path) -> Result<(), OutputError> {
        plot::bifurcation(
            path,
            &self.drawn.title,
            (&self.drawn.x, &self.drawn.y),
            &self.branches,
            &self.marks,
        )
    }
}

/// Writes a diagram's table to `path`: every curve's points, then the markers.
pub(crate) fn write_table(
    path: &Path,
    branches: &[DiagramBranch],
    marks: &[DiagramMark],
) -> Result<(), OutputError> {
    let points = branches.iter().enumerate().flat_map(|(c, branch)| {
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
    let marks = marks.iter().map(|mark| {
        vec![
            Cell::Empty,
            Cell::Text(mark.label.clone()),
            Cell::Number(mark.at.0),
            Cell::Number(mark.at.1),
            Cell::Empty,
        ]
    });
    let rows: Vec<Vec<Cell>> = points.chain(marks).collect();
    let header: Vec<String> = HEADER.iter().map(|h| h.to_string()).collect();
    csv::write(path, &header, &rows)
}

/// Reads a diagram's table back from `path`: its curves and markers.
pub(crate) fn read_table(path: &Path) -> Result<(Vec<DiagramBranch>, Vec<DiagramMark>), PlotError> {
    let table = SavedTable::read(path)?;
    let bad = |line: usize, message: String| PlotError::Malformed {
        path: path.to_path_buf(),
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
    Ok((branches, marks))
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
    let mut samples = None;
    for (name, drawn) in plots {
        let path = output
            .map(Path::to_path_buf)
            .unwrap_or_else(|| directory.join(format!("{name}.{}", format.extension())));
        if name == MAP {
            MapData::read(directory, drawn)?.draw(&path)?;
        } else if name == SPECTRUM {
            SpectrumData::read(directory, drawn)?.draw(&path)?;
        } else if simulation_plots::is_simulation_picture(name) {
            // The trajectory is read once for all of a simulation's pictures.
            let saved = match &mut samples {
                Some(saved) => saved,
                None => samples.insert(simulation_plots::SavedSamples::read(directory)?),
            };
            simulation_plots::redraw(directory, saved, name, drawn, &path)?;
        } else {
            DiagramData::read(directory, name, drawn)?.draw(&path)?;
        }
        written.push(path);
    }
    Ok(written)
}

/// The name of a scan's map (`map.png`, `map_curves.csv`).
pub(crate) const MAP: &str = "map";

/// The map of a scan: the unstable count at every grid point (`None` where the state does not
/// exist or its stability failed), with closed-form curves on top. The counts are read back
/// from `grid.csv` (its first two columns the axes, row by row with x fastest, and its
/// `unstable` column); the curves are saved as `map_curves.csv`, a diagram table in which
/// every segment is a curve of two points labelled with its curve's name, and the names of
/// all curves, in order, are kept in `record.json` (`plots.map.curves`: a curve may have no
/// segment in the window).
pub(crate) struct MapData {
    /// The title and the axes' names.
    pub drawn: PlotRecord,
    /// The grid's x values.
    pub xs: Vec<f64>,
    /// The grid's y values.
    pub ys: Vec<f64>,
    /// The counts, `counts[j * xs.len() + i]` at (xs[i], ys[j]).
    pub counts: Vec<Option<usize>>,
    /// The curves.
    pub curves: Vec<Curve>,
}

impl MapData {
    /// The map titled `title` of `counts` over the grid `x` x `y` (axis names and values),
    /// with `curves` on top.
    pub fn new(
        title: String,
        (x, xs): (&str, Vec<f64>),
        (y, ys): (&str, Vec<f64>),
        counts: Vec<Option<usize>>,
        curves: Vec<Curve>,
    ) -> Self {
        Self {
            drawn: PlotRecord {
                title,
                x: x.to_string(),
                y: y.to_string(),
                curves: curves.iter().map(|c| c.label.clone()).collect(),
                ..PlotRecord::default()
            },
            xs,
            ys,
            counts,
            curves,
        }
    }

    /// Reads the map of the scan in `directory` back from `grid.csv` and `map_curves.csv`.
    pub fn read(directory: &Path, drawn: &PlotRecord) -> Result<Self, PlotError> {
        let path = directory.join("grid.csv");
        let grid = SavedTable::read(&path)?;
        let bad = |line: usize, message: String| PlotError::Malformed {
            path: path.clone(),
            line,
            message,
        };
        let unstable = grid
            .column("unstable")
            .ok_or_else(|| bad(1, "no `unstable` column".to_string()))?;
        let number = |row: usize, column: usize| {
            grid.number(row, column).ok_or_else(|| {
                bad(
                    row + 2,
                    format!(
                        "`{}` is not a number",
                        grid.text(row, column).unwrap_or_default()
                    ),
                )
            })
        };
        let rows = grid.rows();
        if rows == 0 {
            return Err(bad(1, "no grid points".to_string()));
        }
        // x runs fastest: the first row of y values is as long as the grid is wide.
        let y0 = number(0, 1)?;
        let mut width = 0;
        while width < rows && number(width, 1)? == y0 {
            width += 1;
        }
        if rows % width != 0 {
            return Err(bad(
                rows + 1,
                format!("{rows} points are not whole rows of {width}"),
            ));
        }
        let xs = (0..width)
            .map(|i| number(i, 0))
            .collect::<Result<Vec<_>, _>>()?;
        let ys = (0..rows / width)
            .map(|j| number(j * width, 1))
            .collect::<Result<Vec<_>, _>>()?;
        let counts = (0..rows)
            .map(|row| match grid.text(row, unstable) {
                None => Ok(None),
                Some(text) => text
                    .parse()
                    .map(Some)
                    .map_err(|_| bad(row + 2, format!("unstable count `{text}` is not a count"))),
            })
            .collect::<Result<Vec<_>, _>>()?;
        let (segments, _) = read_table(&directory.join(format!("{MAP}_curves.csv")))?;
        let curves = drawn
            .curves
            .iter()
            .map(|label| Curve {
                label: label.clone(),
                segments: segments
                    .iter()
                    .filter(|s| &s.label == label && s.points.len() == 2)
                    .map(|s| {
                        [
                            (s.points[0].0, s.points[0].1),
                            (s.points[1].0, s.points[1].1),
                        ]
                    })
                    .collect(),
            })
            .collect();
        Ok(Self {
            drawn: drawn.clone(),
            xs,
            ys,
            counts,
            curves,
        })
    }
}

impl SavedPlot for MapData {
    fn name(&self) -> &str {
        MAP
    }

    fn table(&self) -> String {
        format!("{MAP}_curves.csv")
    }

    fn drawn(&self) -> &PlotRecord {
        &self.drawn
    }

    fn write_data(&self, path: &Path) -> Result<(), OutputError> {
        let segments: Vec<DiagramBranch> = self
            .curves
            .iter()
            .flat_map(|curve| {
                curve.segments.iter().map(|&[a, b]| DiagramBranch {
                    label: curve.label.clone(),
                    points: vec![(a.0, a.1, true), (b.0, b.1, true)],
                })
            })
            .collect();
        write_table(path, &segments, &[])
    }

    fn draw(&self, path: &Path) -> Result<(), OutputError> {
        plot::heatmap(
            path,
            &self.drawn.title,
            (&self.drawn.x, &self.xs),
            (&self.drawn.y, &self.ys),
            &self.counts,
            &self.curves,
        )
    }
}

/// The name of a spectrum's picture (`spectrum.png`, `spectrum_eigenvalues.csv`).
pub(crate) const SPECTRUM: &str = "spectrum";

/// Eigenvalues in the complex plane, in named series: the system-orbit exponents, then each
/// cluster's integrity exponents. Saved as `spectrum_eigenvalues.csv`, a diagram table with
/// one curve per series (x = Re, y = Im), the series' names in order kept in `record.json`
/// (`plots.spectrum.curves`: a series may be empty).
pub(crate) struct SpectrumData {
    /// The title, the axes and the series' names.
    pub drawn: PlotRecord,
    /// The system-orbit exponents as (Re, Im).
    pub system_orbit: Vec<[f64; 2]>,
    /// The integrity exponents, a named series per cluster.
    pub integrity: Vec<(String, Vec<[f64; 2]>)>,
}

/// The name of the system-orbit series.
const SYSTEM_ORBIT: &str = "system orbit";

impl SpectrumData {
    /// A spectrum titled `title`.
    pub fn new(
        title: String,
        system_orbit: Vec<[f64; 2]>,
        integrity: Vec<(String, Vec<[f64; 2]>)>,
    ) -> Self {
        let curves = std::iter::once(SYSTEM_ORBIT.to_string())
            .chain(integrity.iter().map(|(label, _)| label.clone()))
            .collect();
        Self {
            drawn: PlotRecord {
                title,
                x: "Re".to_string(),
                y: "Im".to_string(),
                curves,
                ..PlotRecord::default()
            },
            system_orbit,
            integrity,
        }
    }

    /// Reads the spectrum in `directory` back from `spectrum_eigenvalues.csv`.
    pub fn read(directory: &Path, drawn: &PlotRecord) -> Result<Self, PlotError> {
        let (curves, _) = read_table(&directory.join(format!("{SPECTRUM}_eigenvalues.csv")))?;
        let values = |label: &str| -> Vec<[f64; 2]> {
            curves
                .iter()
                .filter(|c| c.label == label)
                .flat_map(|c| c.points.iter().map(|&(re, im, _)| [re, im]))
                .collect()
        };
        Ok(Self {
            drawn: drawn.clone(),
            system_orbit: values(SYSTEM_ORBIT),
            integrity: drawn
                .curves
                .iter()
                .skip(1)
                .map(|label| (label.clone(), values(label)))
                .collect(),
        })
    }
}

impl SavedPlot for SpectrumData {
    fn name(&self) -> &str {
        SPECTRUM
    }

    fn table(&self) -> String {
        format!("{SPECTRUM}_eigenvalues.csv")
    }

    fn drawn(&self) -> &PlotRecord {
        &self.drawn
    }

    fn write_data(&self, path: &Path) -> Result<(), OutputError> {
        let series = |label: &str, values: &[[f64; 2]]| DiagramBranch {
            label: label.to_string(),
            points: values.iter().map(|z| (z[0], z[1], true)).collect(),
        };
        let curves: Vec<DiagramBranch> = std::iter::once(series(SYSTEM_ORBIT, &self.system_orbit))
            .chain(self.integrity.iter().map(|(l, v)| series(l, v)))
            .filter(|c| !c.points.is_empty())
            .collect();
        write_table(path, &curves, &[])
    }

    fn draw(&self, path: &Path) -> Result<(), OutputError> {
        plot::spectrum(path, &self.drawn.title, &self.system_orbit, &self.integrity)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        crate::testing::scratch_directory(&format!("diagram-data-{name}"))
    }

    fn write_table(directory: &Path, diagram: &DiagramData) {
        super::write_table(
            &directory.join(table_name(&diagram.name)),
            &diagram.branches,
            &diagram.marks,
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
        let drawn = PlotRecord::default();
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

    #[test]
    fn a_map_reads_back_its_counts_from_the_grid_and_its_curves_by_name() {
        let dir = scratch("map");
        // Three by two points, x fastest; a missing state and a failed stability are `None`.
        std::fs::write(
            dir.join("grid.csv"),
            "beta,alpha,exists,unstable_reduced,unstable_integrity,unstable,frequency\n\
             -3.0,0.5,0,,,,\n-2.5,0.5,1,1,0,1,0.25\n-2.0,0.5,1,,,,0.5\n\
             -3.0,0.75,1,0,0,0,1.0\n-2.5,0.75,1,0,2,2,1.5\n-2.0,0.75,1,0,0,0,2.0\n",
        )
        .unwrap();
        let map = MapData::new(
            "m".into(),
            ("beta", vec![-3.0, -2.5, -2.0]),
            ("alpha", vec![0.5, 0.75]),
            vec![None, Some(1), None, Some(0), Some(2), Some(0)],
            vec![
                Curve {
                    label: "sync-transverse".into(),
                    segments: vec![[(-3.0, 0.5), (-2.9, 0.6)], [(-2.9, 0.6), (-2.8, 0.7)]],
                },
                // Outside the window: no segment, still in the legend.
                Curve {
                    label: "far away".into(),
                    segments: Vec::new(),
                },
                Curve {
                    label: "balanced-existence".into(),
                    segments: vec![[(-2.1, 0.5), (-2.0, 0.75)]],
                },
            ],
        );
        map.write_data(&dir.join(map.table())).unwrap();
        assert_eq!(map.table(), "map_curves.csv");
        let back = MapData::read(&dir, map.drawn()).unwrap();
        assert_eq!(back.xs, map.xs);
        assert_eq!(back.ys, map.ys);
        assert_eq!(back.counts, map.counts);
        assert_eq!(back.curves.len(), map.curves.len());
        for (a, b) in back.curves.iter().zip(&map.curves) {
            assert_eq!((&a.label, &a.segments), (&b.label, &b.segments));
        }
        // Rows that do not fill the grid, and a count that is not one, are refused at their
        // line.
        std::fs::write(
            dir.join("grid.csv"),
            "beta,alpha,unstable\n-3.0,0.5,1\n-2.5,0.5,1\n-3.0,0.75,1\n",
        )
        .unwrap();
        match MapData::read(&dir, map.drawn()) {
            Err(PlotError::Malformed { line, message, .. }) => {
                assert_eq!(line, 4, "{message}");
                assert!(message.contains("whole rows of 2"), "{message}");
            }
            other => panic!("{:?}", other.map(|m| m.counts)),
        }
        std::fs::write(
            dir.join("grid.csv"),
            "beta,alpha,unstable\n-3.0,0.5,1\n-2.5,0.5,-1\n",
        )
        .unwrap();
        match MapData::read(&dir, map.drawn()) {
            Err(PlotError::Malformed { line, message, .. }) => {
                assert_eq!(line, 3, "{message}");
                assert!(message.contains("`-1`"), "{message}");
            }
            other => panic!("{:?}", other.map(|m| m.counts)),
        }
    }

    #[test]
    fn a_spectrum_reads_back_series_by_series_an_empty_one_kept() {
        let dir = scratch("spectrum");
        let spectrum = SpectrumData::new(
            "s".into(),
            vec![[-1.0, 0.5], [-1.0, -0.5], [0.0, 0.0]],
            vec![
                ("integrity, cluster 1 (x3)".into(), vec![[-0.25, 0.0]]),
                ("integrity, cluster 2 (x0)".into(), Vec::new()),
                (
                    "integrity, cluster 3 (x1)".into(),
                    vec![[0.125, 2.0], [0.125, -2.0]],
                ),
            ],
        );
        spectrum.write_data(&dir.join(spectrum.table())).unwrap();
        assert_eq!(spectrum.table(), "spectrum_eigenvalues.csv");
        let back = SpectrumData::read(&dir, spectrum.drawn()).unwrap();
        assert_eq!(back.system_orbit, spectrum.system_orbit);
        assert_eq!(back.integrity, spectrum.integrity);
        assert_eq!((back.drawn.x.as_str(), back.drawn.y.as_str()), ("Re", "Im"));
    }
}
