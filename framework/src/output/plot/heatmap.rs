//! Maps of integer counts over a parameter grid, with curves on top.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::legend::{self, Entry, Swatch, LEGEND_WIDTH};
use super::{render_figure, Figure, FAMILY};
use crate::output::OutputError;

/// One discrete colour per count; grey marks grid points where the state does not exist.
fn count_colour(count: usize) -> RGBColor {
    const COLOURS: [RGBColor; 8] = [
        RGBColor(33, 64, 154),
        RGBColor(74, 158, 200),
        RGBColor(250, 220, 80),
        RGBColor(240, 140, 50),
        RGBColor(205, 50, 50),
        RGBColor(140, 30, 100),
        RGBColor(80, 30, 60),
        RGBColor(30, 10, 20),
    ];
    COLOURS[count.min(COLOURS.len() - 1)]
}

const MISSING: RGBColor = RGBColor(190, 190, 190);
const CURVE_COLOURS: [RGBColor; 6] = [
    RGBColor(0, 0, 0),
    RGBColor(220, 0, 120),
    RGBColor(0, 150, 60),
    RGBColor(120, 60, 200),
    RGBColor(0, 120, 200),
    RGBColor(200, 100, 0),
];

/// A labelled family of line segments drawn over a map.
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// The segments.
    pub segments: Vec<[(f64, f64); 2]>,
}

/// A map of counts over a grid with curves on top: `counts[j * xs.len() + i]` at
/// (`xs[i]`, `ys[j]`).
struct Heatmap<'a> {
    title: &'a str,
    x: (&'a str, &'a [f64]),
    y: (&'a str, &'a [f64]),
    counts: &'a [Option<usize>],
    curves: &'a [Curve],
}

/// Draws `counts[j * xs.len() + i]` at (`xs[i]`, `ys[j]`) as coloured cells (`None` grey), with
/// `curves` on top and a legend, to `path` in the format its extension names.
pub fn heatmap(
    path: &Path,
    title: &str,
    x: (&str, &[f64]),
    y: (&str, &[f64]),
    counts: &[Option<usize>],
    curves: &[Curve],
) -> Result<(), OutputError> {
    render_figure(
        path,
        &Heatmap {
            title,
            x,
            y,
            counts,
            curves,
        },
    )
}

impl Figure for Heatmap<'_> {
    fn size(&self) -> (u32, u32) {
        (1000 + LEGEND_WIDTH, 820)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let ((x_label, xs), (y_label, ys)) = (self.x, self.y);
        let (counts, curves) = (self.counts, self.curves);
        let half = |v: &[f64]| {
            if v.len() > 1 {
                0.5 * (v[1] - v[0]).abs()
            } else {
                0.5
            }
        };
        let (hx, hy) = (half(xs), half(ys));
        let x_range = xs[0].min(xs[xs.len() - 1]) - hx..xs[0].max(xs[xs.len() - 1]) + hx;
        let y_range = ys[0].min(ys[ys.len() - 1]) - hy..ys[0].max(ys[ys.len() - 1]) + hy;
        let largest = counts.iter().flatten().copied().max();
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let (width, _) = root.dim_in_pixel();
        let (data, legend_area) = root.split_horizontally(width - LEGEND_WIDTH);
        let mut chart = ChartBuilder::on(&data)
            .caption(self.title, (FAMILY, 20))
            .margin(14)
            .x_label_area_size(48)
            .y_label_area_size(64)
            .build_cartesian_2d(x_range.clone(), y_range.clone())
            .map_err(e)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style((FAMILY, 16))
            .draw()
            .map_err(e)?;
        // Each row as runs of one colour, each run one rectangle outlined in its own colour:
        // a vector format then shows no seams between cells (a renderer smooths every edge),
        // and holds a few rectangles per row instead of one per cell.
        let colour_at = |i: usize, j: usize| counts[j * xs.len() + i].map_or(MISSING, count_colour);
        let mut runs = Vec::new();
        for (j, &y) in ys.iter().enumerate() {
            let mut start = 0;
            for i in 1..=xs.len() {
                if i == xs.len() || colour_at(i, j) != colour_at(start, j) {
                    let corners = [(xs[start] - hx, y - hy), (xs[i - 1] + hx, y + hy)];
                    runs.push((corners, colour_at(start, j)));
                    start = i;
                }
            }
        }
        chart
            .draw_series(runs.iter().flat_map(|&(corners, colour)| {
                [
                    Rectangle::new(corners, colour.filled()),
                    Rectangle::new(corners, colour.stroke_width(1)),
                ]
            }))
            .map_err(e)?;
        for (k, curve) in curves.iter().enumerate() {
            let colour = CURVE_COLOURS[k % CURVE_COLOURS.len()];
            chart
                .draw_series(
                    curve
                        .segments
                        .iter()
                        .map(|&[a, b]| PathElement::new(vec![a, b], colour.stroke_width(2))),
                )
                .map_err(e)?;
        }
        // Beside the map: the counts present, then the curves.
        let mut entries = vec![Entry {
            swatch: Swatch::Filled(MISSING),
            text: "does not exist".to_string(),
        }];
        for count in 0..=largest.unwrap_or(0) {
            if counts.contains(&Some(count)) {
                entries.push(Entry {
                    swatch: Swatch::Filled(count_colour(count)),
                    text: format!("{count} unstable"),
                });
            }
        }
        entries.extend(curves.iter().enumerate().map(|(k, curve)| Entry {
            swatch: Swatch::Line(CURVE_COLOURS[k % CURVE_COLOURS.len()]),
            text: curve.label.clone(),
        }));
        legend::draw(&legend_area, &entries)?;
        Ok(())
    }
}
