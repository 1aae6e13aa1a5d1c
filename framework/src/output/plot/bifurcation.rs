//! Bifurcation diagrams: branches against the parameter, stable solid and unstable dashed,
//! special points as markers of their kind, with a legend beside the data that says so.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::legend::{self, LEGEND_WIDTH};
use super::{colour, padded, render_figure, tick, Figure, FAMILY};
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
    /// Text next to the marker: the kind (LP, BP, HB, T, ...), for a transverse point with the
    /// cluster that splits (`T1`). Its leading letters choose the marker's shape.
    pub label: String,
    /// Position.
    pub at: (f64, f64),
}

/// The marker shapes, by the leading letters of a mark's label.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Marker {
    Cross,
    Circle,
    Triangle,
    Square,
    Diamond,
}

impl Marker {
    fn of(kind: &str) -> Self {
        match kind {
            "LP" | "LPC" => Self::Cross,
            "BP" | "BPC" => Self::Circle,
            "HB" => Self::Triangle,
            "T" => Self::Square,
            _ => Self::Diamond,
        }
    }
}

/// The kind of a mark: its label's leading letters (`T1` is a `T`).
fn kind(label: &str) -> &str {
    let end = label
        .find(|c: char| !c.is_ascii_alphabetic())
        .unwrap_or(label.len());
    &label[..end]
}

/// What a kind means, for the legend.
fn meaning(kind: &str) -> &'static str {
    match kind {
        "LP" => "fold",
        "BP" => "branch point",
        "HB" => "Hopf point",
        "T" => "transverse: cluster n splits",
        "LPC" => "fold of cycles",
        "BPC" => "branch point of cycles",
        "PD" => "period doubling",
        "NS" => "Neimark-Sacker",
        "GH" => "generalized Hopf",
        "BT" => "Bogdanov-Takens",
        "CP" => "cusp",
        "ZH" => "zero-Hopf",
        "HH" => "double Hopf",
        "CS" => "cluster singularity",
        _ => "special point",
    }
}

/// Draws a marker of `shape` centred at pixel `at`.
fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    shape: Marker,
    (x, y): (i32, i32),
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let style = BLACK.stroke_width(2);
    let r = MARKER_RADIUS;
    match shape {
        Marker::Cross => area.draw(&Cross::new((x, y), r as u32, style)).map_err(e),
        Marker::Circle => area.draw(&Circle::new((x, y), r, style)).map_err(e),
        Marker::Triangle => area
            .draw(&Polygon::new(
                vec![(x, y - r - 1), (x - r, y + r - 1), (x + r, y + r - 1)],
                BLACK.filled(),
            ))
            .map_err(e),
        Marker::Square => area
            .draw(&Rectangle::new(
                [(x - r + 1, y - r + 1), (x + r - 1, y + r - 1)],
                style,
            ))
            .map_err(e),
        Marker::Diamond => area
            .draw(&Polygon::new(
                vec![(x, y - r), (x + r, y), (x, y + r), (x - r, y)],
                BLACK.filled(),
            ))
            .map_err(e),
    }
}

/// The markers' half width in pixels.
const MARKER_RADIUS: i32 = 5;

/// Two pixel boxes (left, top, right, bottom) overlap.
fn overlap(a: (i32, i32, i32, i32), b: (i32, i32, i32, i32)) -> bool {
    a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
}

/// Most branch labels the legend lists (the rest are counted).
const LEGEND_BRANCHES: usize = 24;

/// A bifurcation diagram: the branches, the marks, the title and the axis names.
struct Diagram<'a> {
    title: &'a str,
    axes: (&'a str, &'a str),
    branches: &'a [DiagramBranch],
    marks: &'a [DiagramMark],
}

impl Diagram<'_> {
    /// The branch labels in order of first appearance: colour i is label i's.
    fn labels(&self) -> Vec<&str> {
        let mut order: Vec<&str> = Vec::new();
        for b in self.branches {
            if !order.contains(&b.label.as_str()) {
                order.push(&b.label);
            }
        }
        order
    }

    fn ranges(&self) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y, _) in self.branches.iter().flat_map(|b| b.points.iter()) {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        (padded(x0, x1), padded(y0, y1))
    }

    fn legend<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        labels: &[&str],
    ) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let font = TextStyle::from((FAMILY, 14).into_font());
        let line = 20;
        let mut y = 60;
        let text = |s: String, x: i32, y: i32| Text::new(s, (x, y - 8), font.clone());
        area.draw(&PathElement::new(
            vec![(12, y), (40, y)],
            BLACK.stroke_width(3),
        ))
        .map_err(e)?;
        area.draw(&text("stable".into(), 48, y)).map_err(e)?;
        y += line;
        let mut x = 12;
        while x < 40 {
            area.draw(&PathElement::new(
                vec![(x, y), ((x + 5).min(40), y)],
                BLACK.stroke_width(1),
            ))
            .map_err(e)?;
            x += 9;
        }
        area.draw(&text("unstable".into(), 48, y)).map_err(e)?;
        y += line + 6;
        let room = LEGEND_WIDTH as i32 - 56;
        for (i, label) in labels.iter().take(LEGEND_BRANCHES).enumerate() {
            area.draw(&PathElement::new(
                vec![(12, y), (40, y)],
                colour(i).stroke_width(3),
            ))
            .map_err(e)?;
            // A label too long for the legend is cut, with an ellipsis.
            let shown = legend::fitted(area, label, &font, room)?;
            area.draw(&text(shown, 48, y)).map_err(e)?;
            y += line;
        }
        if labels.len() > LEGEND_BRANCHES {
            let more = labels.len() - LEGEND_BRANCHES;
            area.draw(&text(format!("and {more} more"), 48, y))
                .map_err(e)?;
            y += line;
        }
        y += 6;
        let mut kinds: Vec<&str> = Vec::new();
        for m in self.marks {
            let k = kind(&m.label);
            if !kinds.contains(&k) {
                kinds.push(k);
            }
        }
        for k in kinds {
            draw_marker(area, Marker::of(k), (26, y))?;
            area.draw(&text(format!("{k}  {}", meaning(k)), 48, y))
                .map_err(e)?;
            y += line;
        }
        Ok(())
    }
}

impl Figure for Diagram<'_> {
    fn size(&self) -> (u32, u32) {
        (1200 + LEGEND_WIDTH, 800)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let (width, _) = root.dim_in_pixel();
        let (data, legend) = root.split_horizontally(width - LEGEND_WIDTH);
        let (x_range, y_range) = self.ranges();
        let labels = self.labels();
        let mut chart = ChartBuilder::on(&data)
            .caption(self.title, (FAMILY, 20))
            .margin(14)
            .x_label_area_size(48)
            .y_label_area_size(72)
            .build_cartesian_2d(x_range, y_range)
            .map_err(e)?;
        chart
            .configure_mesh()
            // Major grid lines only: minor ones clutter a diagram of many branches (and cost a
            // large part of drawing it).
            .max_light_lines(0)
            .x_desc(self.axes.0)
            .y_desc(self.axes.1)
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .label_style((FAMILY, 16))
            .draw()
            .map_err(e)?;
        for branch in self.branches {
            let index = labels.iter().position(|l| *l == branch.label).unwrap_or(0);
            let c = colour(index);
            // Runs of equal stability, each sharing its end point with the next.
            let mut start = 0;
            while start + 1 < branch.points.len() {
                let stable = branch.points[start].2;
                let mut end = start + 1;
                while end + 1 < branch.points.len() && branch.points[end].2 == stable {
                    end += 1;
                }
                let run = branch.points[start..=end].iter().map(|&(x, y, _)| (x, y));
                if stable {
                    chart
                        .draw_series(LineSeries::new(run, c.stroke_width(3)))
                        .map_err(e)?;
                } else {
                    chart
                        .draw_series(DashedLineSeries::new(run, 5, 4, c.stroke_width(1)))
                        .map_err(e)?;
                }
                start = end;
            }
        }
        // Every marker once per pixel (many branches meet at one transverse point); a label
        // only where it covers no marker and no label placed before it (the legend names the
        // marker shapes, so a crowded corner stays readable).
        let font = TextStyle::from((FAMILY, 13).into_font());
        let (px, py) = chart.plotting_area().get_pixel_range();
        let inside = |b: (i32, i32, i32, i32)| {
            b.0 >= px.start && b.2 <= px.end && b.1 >= py.start && b.3 <= py.end
        };
        let mut drawn: Vec<(&str, (i32, i32))> = Vec::new();
        for mark in self.marks {
            let at = chart.backend_coord(&mark.at);
            if !drawn.contains(&(mark.label.as_str(), at)) {
                drawn.push((&mark.label, at));
            }
        }
        let r = MARKER_RADIUS + 1;
        let mut placed: Vec<(i32, i32, i32, i32)> = drawn
            .iter()
            .map(|(_, (x, y))| (x - r, y - r, x + r, y + r))
            .collect();
        for &(label, (x, y)) in &drawn {
            draw_marker(&data, Marker::of(kind(label)), (x, y))?;
            let (w, h) = data.estimate_text_size(label, &font).map_err(e)?;
            let (w, h) = (w as i32, h as i32);
            let spot = [(7, -h - 5), (7, 5), (-7 - w, -h - 5), (-7 - w, 5)]
                .into_iter()
                .map(|(dx, dy)| (x + dx, y + dy, x + dx + w, y + dy + h))
                .find(|b| inside(*b) && placed.iter().all(|p| !overlap(*p, *b)));
            if let Some(b) = spot {
                data.draw(&Text::new(label.to_string(), (b.0, b.1), font.clone()))
                    .map_err(e)?;
                placed.push(b);
            }
        }
        self.legend(&legend, &labels)
    }
}

/// Draws the diagram to `path`: SVG for a `.svg` path, PNG otherwise.
pub fn bifurcation(
    path: &Path,
    title: &str,
    axes: (&str, &str),
    branches: &[DiagramBranch],
    marks: &[DiagramMark],
) -> Result<(), OutputError> {
    render_figure(
        path,
        &Diagram {
            title,
            axes,
            branches,
            marks,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mark_is_of_the_kind_its_label_begins_with() {
        assert_eq!(kind("T12"), "T");
        assert_eq!(kind("LPC"), "LPC");
        assert_eq!(kind("HB"), "HB");
        assert_eq!(Marker::of(kind("T3")), Marker::Square);
        assert_eq!(Marker::of("LP"), Marker::Cross);
        assert_eq!(Marker::of("BP"), Marker::Circle);
    }

    #[test]
    fn boxes_overlap_only_when_they_share_area() {
        assert!(overlap((0, 0, 10, 10), (5, 5, 15, 15)));
        assert!(!overlap((0, 0, 10, 10), (10, 0, 20, 10)));
        assert!(!overlap((0, 0, 10, 10), (0, 11, 10, 20)));
    }
}
