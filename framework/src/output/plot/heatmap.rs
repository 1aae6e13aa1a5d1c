//! Maps of integer counts over a parameter grid, with curves on top.

use std::path::Path;

use plotters::prelude::*;

use super::{render, FAMILY};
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

/// Draws `counts[j * xs.len() + i]` at (`xs[i]`, `ys[j]`) as coloured cells (`None` grey), with
/// `curves` on top and a legend.
pub fn heatmap(
    path: &Path,
    title: &str,
    (x_label, xs): (&str, &[f64]),
    (y_label, ys): (&str, &[f64]),
    counts: &[Option<usize>],
    curves: &[Curve],
) -> Result<(), OutputError> {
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
    render(path, (1000, 820), |root| {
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
            .disable_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style((FAMILY, 16))
            .draw()
            .map_err(e)?;
        chart
            .draw_series(ys.iter().enumerate().flat_map(|(j, &y)| {
                xs.iter().enumerate().map(move |(i, &x)| {
                    let colour = counts[j * xs.len() + i].map_or(MISSING, count_colour);
                    Rectangle::new([(x - hx, y - hy), (x + hx, y + hy)], colour.filled())
                })
            }))
            .map_err(e)?;
        // Legend entries for the counts present, then the curves.
        let mut legend_anchor = chart
            .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
            .map_err(e)?;
        legend_anchor = legend_anchor
            .label("does not exist")
            .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], MISSING.filled()));
        let _ = legend_anchor;
        for count in 0..=largest.unwrap_or(0) {
            if counts.contains(&Some(count)) {
                chart
                    .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
                    .map_err(e)?
                    .label(format!("{count} unstable"))
                    .legend(move |(x, y)| {
                        Rectangle::new([(x, y - 6), (x + 14, y + 6)], count_colour(count).filled())
                    });
            }
        }
        for (k, curve) in curves.iter().enumerate() {
            let colour = CURVE_COLOURS[k % CURVE_COLOURS.len()];
            chart
                .draw_series(
                    curve
                        .segments
                        .iter()
                        .map(|&[a, b]| PathElement::new(vec![a, b], colour.stroke_width(2))),
                )
                .map_err(e)?
                .label(curve.label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FAMILY, 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(e)?;
        Ok(())
    })
}
