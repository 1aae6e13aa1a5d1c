//! Eigenvalues in the complex plane.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::legend::{self, Entry, Swatch, LEGEND_WIDTH};
use super::{colour, padded, render_figure, Figure, FAMILY};
use crate::output::OutputError;

/// Eigenvalues in the complex plane: system-orbit exponents and, per cluster, integrity
/// exponents.
struct Spectrum<'a> {
    title: &'a str,
    system_orbit: &'a [[f64; 2]],
    integrity: &'a [(String, Vec<[f64; 2]>)],
}

/// System-orbit exponents as circles, each cluster's integrity exponents as crosses, drawn
/// to `path` in the format its extension names.
pub fn spectrum(
    path: &Path,
    title: &str,
    system_orbit: &[[f64; 2]],
    integrity: &[(String, Vec<[f64; 2]>)],
) -> Result<(), OutputError> {
    render_figure(
        path,
        &Spectrum {
            title,
            system_orbit,
            integrity,
        },
    )
}

impl Figure for Spectrum<'_> {
    fn size(&self) -> (u32, u32) {
        (900 + LEGEND_WIDTH, 700)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (title, system_orbit, integrity) = (self.title, self.system_orbit, self.integrity);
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
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let (width, _) = root.dim_in_pixel();
        let (data, legend_area) = root.split_horizontally(width - LEGEND_WIDTH);
        let mut chart = ChartBuilder::on(&data)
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
            .map_err(e)?;
        for (i, (_, values)) in integrity.iter().enumerate() {
            let c = colour(i + 1);
            chart
                .draw_series(
                    values
                        .iter()
                        .map(|z| Cross::new((z[0], z[1]), 6, c.stroke_width(2))),
                )
                .map_err(e)?;
        }
        let entries: Vec<Entry> = std::iter::once(Entry {
            swatch: Swatch::Circle(colour(0)),
            text: "system orbit".to_string(),
        })
        .chain(integrity.iter().enumerate().map(|(i, (label, _))| Entry {
            swatch: Swatch::Cross(colour(i + 1)),
            text: label.clone(),
        }))
        .collect();
        legend::draw(&legend_area, &entries)?;
        Ok(())
    }
}
