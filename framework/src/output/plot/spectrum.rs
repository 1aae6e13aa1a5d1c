//! Eigenvalues in the complex plane.

use std::path::Path;

use plotters::prelude::*;

use super::{colour, padded, render, FAMILY};
use crate::output::OutputError;

/// System-orbit exponents as circles, each cluster's integrity exponents as crosses.
pub fn spectrum(
    path: &Path,
    title: &str,
    system_orbit: &[[f64; 2]],
    integrity: &[(String, Vec<[f64; 2]>)],
) -> Result<(), OutputError> {
    let all: Vec<[f64; 2]> = system_orbit
        .iter()
        .chain(integrity.iter().flat_map(|(_, v)| v))
        .copied()
        .collect();
    let (re_lo, re_hi) = all
        .iter()
        .fold((0.0f64, 0.0f64), |(lo, hi), z| (lo.min(z[0]), hi.max(z[0])));
    let (im_lo, im_hi) = all
        .iter()
        .fold((0.0f64, 0.0f64), |(lo, hi), z| (lo.min(z[1]), hi.max(z[1])));
    let (x_range, y_range) = (padded(re_lo, re_hi), padded(im_lo, im_hi));
    render(path, (900, 700), |root| {
        let e = |e: DrawingAreaErrorKind<_>| e.to_string();
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FAMILY, 20))
            .margin(14)
            .x_label_area_size(44)
            .y_label_area_size(60)
            .build_cartesian_2d(x_range.clone(), y_range.clone())
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("Re")
            .y_desc("Im")
            .label_style((FAMILY, 15))
            .draw()
            .map_err(e)?;
        chart
            .draw_series(LineSeries::new(
                [(0.0, y_range.start), (0.0, y_range.end)],
                BLACK.stroke_width(1),
            ))
            .map_err(e)?;
        chart
            .draw_series(
                system_orbit
                    .iter()
                    .map(|z| Circle::new((z[0], z[1]), 6, colour(0).stroke_width(2))),
            )
            .map_err(e)?
            .label("system orbit")
            .legend(|(x, y)| Circle::new((x + 10, y), 5, colour(0).stroke_width(2)));
        for (i, (label, values)) in integrity.iter().enumerate() {
            let c = colour(i + 1);
            chart
                .draw_series(
                    values
                        .iter()
                        .map(|z| Cross::new((z[0], z[1]), 6, c.stroke_width(2))),
                )
                .map_err(e)?
                .label(label.as_str())
                .legend(move |(x, y)| Cross::new((x + 10, y), 5, c.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .label_font((FAMILY, 15))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(e)?;
        Ok(())
    })
}
