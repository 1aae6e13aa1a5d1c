//! Writing branches and special points: the outputs shared by `continuation` and `atlas`.

use std::path::Path;

use super::replot::{self, PlotRecord, WrittenOrbits, WrittenTable};
use super::AnalysisError;
use crate::continuation::{Branch, SpecialKind};
use crate::model::Model;
use crate::output::csv::{self, Cell};
use crate::output::plot;
use crate::output::OutputError;

/// What was written.
pub struct Written {
    /// Points and special points written.
    pub counts: (usize, usize),
}

/// Writes `branches.csv`, `special_points.csv` and `bifurcation.png` for `branches`, noting
/// each file in `record`; the diagram also draws the `periodic` branches (the largest and
/// smallest value of its coordinate along each orbit) with their special points.
#[allow(clippy::too_many_arguments)]
pub fn write(
    record: &mut super::record::RecordBuilder,
    directory: &Path,
    analysis: &str,
    model: &dyn Model,
    parameter: &str,
    branches: &[&Branch],
    options: &super::RunOptions,
    title: &str,
    periodic: Option<&WrittenOrbits>,
) -> Result<Written, AnalysisError> {
    let write_error = |source| AnalysisError::Output {
        analysis: analysis.to_string(),
        source,
    };
    let layout = model.layout();
    let d = layout.unit_dimension;
    // The title names the parameters held fixed, so that a figure says where it was drawn.
    let fixed: Vec<String> = record
        .parameters()
        .iter()
        .filter(|(name, _)| name.as_str() != parameter)
        .map(|(name, value)| format!("{name} = {value}"))
        .collect();
    let title = if fixed.is_empty() {
        title.to_string()
    } else {
        format!("{title} at {}", fixed.join(", "))
    };
    let clusters = branches
        .iter()
        .flat_map(|b| b.points.first())
        .map(|p| p.state.partition.clusters())
        .max()
        .unwrap_or(1);
    let state_columns = |header: &mut Vec<String>| {
        for c in 0..clusters {
            for name in &layout.component_names {
                header.push(format!("{name} (cluster {})", c + 1));
            }
        }
    };
    let state_cells = |row: &mut Vec<Cell>, values: &[f64]| {
        for i in 0..clusters * d {
            row.push(values.get(i).map_or(Cell::Empty, |&v| Cell::Number(v)));
        }
    };
    let mut header: Vec<String> = [
        "branch",
        "partition",
        "point",
        parameter,
        "stable",
        "unstable",
        "unstable_reduced",
        "unstable_integrity",
        "frequency",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    state_columns(&mut header);
    let mut rows = Vec::new();
    for (b, branch) in branches.iter().enumerate() {
        for (i, point) in branch.points.iter().enumerate() {
            let mut row = vec![
                Cell::Integer(b as i64),
                Cell::Text(point.state.partition.label()),
                Cell::Integer(i as i64),
                Cell::Number(point.parameter),
                Cell::Integer(i64::from(point.unstable == 0)),
                Cell::Integer(point.unstable as i64),
                Cell::Integer(point.unstable_reduced as i64),
                Cell::Integer(point.unstable_integrity as i64),
                point.state.frequency.map_or(Cell::Empty, Cell::Number),
            ];
            state_cells(&mut row, &point.state.clusters);
            rows.push(row);
        }
    }
    let branches_header = header;

    let mut header: Vec<String> = [
        "branch",
        "partition",
        "kind",
        parameter,
        "unstable_before",
        "unstable_after",
        "frequency",
        "cluster",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    state_columns(&mut header);
    let special_header = header;
    let mut special_rows = Vec::new();
    for (b, branch) in branches.iter().enumerate() {
        for special in &branch.special {
            let (frequency, cluster) = match special.kind {
                SpecialKind::Hopf { frequency } => (Cell::Number(frequency), Cell::Empty),
                SpecialKind::Transverse { cluster, frequency } => {
                    (Cell::Number(frequency), Cell::Integer(cluster as i64 + 1))
                }
                _ => (Cell::Empty, Cell::Empty),
            };
            let mut row = vec![
                Cell::Integer(b as i64),
                Cell::Text(special.state.partition.label()),
                Cell::Text(special.kind.label().to_string()),
                Cell::Number(special.parameter),
                Cell::Integer(special.unstable_before as i64),
                Cell::Integer(special.unstable_after as i64),
                frequency,
                cluster,
            ];
            state_cells(&mut row, &special.state.clusters);
            special_rows.push(row);
        }
    }
    let files = ["branches.csv", "special_points.csv"];
    // The tables and the diagram are independent: write them side by side (the diagram takes
    // as long as the tables and the computation of a small atlas together).
    let tables = || -> Result<(), AnalysisError> {
        csv::write(&directory.join("branches.csv"), &branches_header, &rows)
            .map_err(write_error)?;
        csv::write(
            &directory.join("special_points.csv"),
            &special_header,
            &special_rows,
        )
        .map_err(write_error)
    };
    let diagram = || -> Result<Option<(String, PlotRecord)>, AnalysisError> {
        if !options.plots {
            return Ok(None);
        }
        let file = format!("bifurcation.{}", options.diagram_format.extension());
        let failed = |e: replot::PlotError| {
            write_error(OutputError::Plot {
                path: directory.join(&file),
                message: e.to_string(),
            })
        };
        let (mut diagram, mut marks, coordinate) = replot::diagram(
            &WrittenTable {
                header: &branches_header,
                rows: &rows,
            },
            &WrittenTable {
                header: &special_header,
                rows: &special_rows,
            },
            options.diagram_coordinate.as_ref(),
        )
        .map_err(failed)?;
        if let Some(orbits) = periodic {
            let (curves, orbit_marks) = orbits.curves(parameter, &coordinate).map_err(failed)?;
            diagram.extend(curves);
            marks.extend(orbit_marks);
        }
        let drawn = PlotRecord {
            title: title.clone(),
            x: parameter.to_string(),
            y: coordinate.label(),
            curves: Vec::new(),
            ..PlotRecord::default()
        };
        plot::bifurcation(
            &directory.join(&file),
            &drawn.title,
            (&drawn.x, &drawn.y),
            &diagram,
            &marks,
        )
        .map_err(write_error)?;
        Ok(Some((file, drawn)))
    };
    let (tables, diagram) = rayon::join(tables, diagram);
    tables?;
    let mut files: Vec<String> = files.into_iter().map(str::to_string).collect();
    if let Some((file, drawn)) = diagram? {
        record.plot("bifurcation", drawn);
        files.push(file);
    }
    for file in &files {
        record.file(file);
    }
    Ok(Written {
        counts: (rows.len(), special_rows.len()),
    })
}

/// Writes `record.json` for a finished branch analysis (completed, or interrupted with the
/// branches found so far) and its report.
pub fn complete(
    record: super::record::RecordBuilder,
    context: &super::Context<'_>,
    kind: &'static str,
    status: super::RunStatus,
    summary: String,
) -> Result<super::AnalysisReport, AnalysisError> {
    record
        .write(&context.directory, status, None)
        .map_err(|source| AnalysisError::Output {
            analysis: context.name.to_string(),
            source,
        })?;
    Ok(super::AnalysisReport {
        name: context.name.to_string(),
        kind,
        directory: context.directory.clone(),
        status,
        summary,
        final_state: None,
    })
}

/// Interrupted when a stop was asked for during the run (the branches and orbits then end
/// where they were), completed otherwise.
pub fn status_after(context: &super::Context<'_>) -> super::RunStatus {
    if context.interrupt.is_requested() {
        super::RunStatus::Interrupted
    } else {
        super::RunStatus::Completed
    }
}
