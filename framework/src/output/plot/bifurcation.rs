//! Bifurcation diagrams: branches against the parameter, stable solid, unstable dashed.

use std::path::Path;

use plotters::prelude::*;

use super::{colour, padded, render, FAMILY};
use crate::output::OutputError;

/// One branch to draw: (parameter, value, stable) in order along the branch.
#[derive(Debug, Clone)]
pub struct DiagramBranch {
    /// Legend label (the partition, such as `12-4`); branches with equal labels share a colour.
    pub label: String,
    /// The points.
    pub points: Vec<(f64, f64, bool)>,
}

/// A labelled marker.
#[derive(Debug, Clone)]
pub struct DiagramMark {
    /// Text next to the marker (LP, BP, HB, T).
    pub label: String,
    /// Position.
    pub at: (f64, f64),
}

/// Draws the diagram.
pub fn bifurcation(
    path: &Path,
    title: &str,
    (x_label, y_label): (&str, &str),
    branches: &[DiagramBranch],
    marks: &[DiagramMark],
) -> Result<(), OutputError> {
    let all = branches.iter().flat_map(|b| b.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y, _) in all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let (x_range, y_range) = (padded(x0, x1), padded(y0, y1));
    let mut labels: Vec<&str> = branches.iter().map(|b| b.label.as_str()).collect();
    labels.dedup();
    let mut order: Vec<String> = Vec::new();
    for b in branches {
        if !order.contains(&b.label) {
            order.push(b.label.clone());
        }
    }
    render(path, (1200, 800), |root| {
        let e = |e: DrawingAreaErrorKind<_>| e.to_string();
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FAMILY, 20))
            .margin(14)
            .x_label_area_size(48)
            .y_label_area_size(64)
            .build_cartesian_2d(x_range.clone(), y_range.clone())
            .map_err(e)?;
        chart
            .configure_mesh()
            // Major grid lines only: minor ones clutter a diagram of many branches (and cost a
            // large part of drawing it).
            .max_light_lines(0)
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style((FAMILY, 16))
            .draw()
            .map_err(e)?;
        let mut legend_done: Vec<String> = Vec::new();
        for branch in branches {
            let index = order.iter().position(|l| *l == branch.label).unwrap_or(0);
            let c = colour(index);
            // Split into runs of equal stability.
            let mut start = 0;
            while start + 1 < branch.points.len() {
                let stable = branch.points[start].2;
                let mut end = start + 1;
                while end + 1 < branch.points.len() && branch.points[end].2 == stable {
                    end += 1;
                }
                let run: Vec<(f64, f64)> = branch.points[start..=end]
                    .iter()
                    .map(|&(x, y, _)| (x, y))
                    .collect();
                if stable {
                    let series = chart
                        .draw_series(LineSeries::new(run, c.stroke_width(3)))
                        .map_err(e)?;
                    if !legend_done.contains(&branch.label) {
                        legend_done.push(branch.label.clone());
                        series.label(branch.label.as_str()).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(3))
                        });
                    }
                } else {
                    let series = chart
                        .draw_series(DashedLineSeries::new(run, 5, 4, c.stroke_width(1)))
                        .map_err(e)?;
                    if !legend_done.contains(&branch.label) {
                        legend_done.push(branch.label.clone());
                        series.label(branch.label.as_str()).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(3))
                        });
                    }
                }
                start = end;
            }
        }
        chart
            .draw_series(marks.iter().map(|m| {
                EmptyElement::at(m.at)
                    + Cross::new((0, 0), 5, BLACK.stroke_width(2))
                    + Text::new(m.label.clone(), (6, -14), (FAMILY, 13))
            }))
            .map_err(e)?;
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font((FAMILY, 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(e)?;
        Ok(())
    })
}
