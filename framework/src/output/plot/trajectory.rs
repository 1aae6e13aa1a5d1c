//! The plot of a simulation: amplitudes over time and the final state.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{colour, padded, render_figure, Figure, FAMILY};
use crate::model::StateLayout;
use crate::output::OutputError;

/// Most units drawn as individual curves; larger ensembles show an evenly spaced subset.
const MAX_CURVES: usize = 64;

/// Left: |W_k|(t) per unit (or the first coordinate of each unit for real layouts).
/// Right: the final state, W_k in the complex plane (or the first two coordinates). Written
/// in the format `path`'s extension names.
pub fn trajectory(
    path: &Path,
    layout: &StateLayout,
    times: &[f64],
    states: &[f64],
    title: &str,
) -> Result<(), OutputError> {
    render_figure(
        path,
        &Trajectory {
            layout,
            times,
            states,
            title,
        },
    )
}

/// The vertical axis of a trajectory's amplitudes: `|W|` for the first complex component
/// (`Re W`, `Im W`), else the first component's name.
pub(crate) fn amplitude_label(layout: &StateLayout) -> String {
    match layout.complex_offsets.first() {
        Some(&o) => format!("|{}|", layout.component_names[o].trim_start_matches("Re ")),
        None => layout.component_names[0].clone(),
    }
}

/// The picture of [`trajectory`].
struct Trajectory<'a> {
    layout: &'a StateLayout,
    times: &'a [f64],
    states: &'a [f64],
    title: &'a str,
}

impl Figure for Trajectory<'_> {
    fn size(&self) -> (u32, u32) {
        (1400, 600)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let Self {
            layout,
            times,
            states,
            title,
        } = *self;
        let n = layout.dimension();
        let samples = times.len();
        let d = layout.unit_dimension;
        let complex = layout.complex_offsets.first().copied();
        let value = |s: usize, k: usize| -> f64 {
            let unit = &states[s * n + k * d..s * n + (k + 1) * d];
            match complex {
                Some(o) => unit[o].hypot(unit[o + 1]),
                None => unit[0],
            }
        };
        let stride = layout.units.div_ceil(MAX_CURVES).max(1);
        let units: Vec<usize> = (0..layout.units).step_by(stride).collect();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for s in 0..samples {
            for &k in &units {
                let v = value(s, k);
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        let last = &states[(samples - 1) * n..samples * n];
        let (a, b) = match complex {
            Some(o) => (o, o + 1),
            None => (0, 1.min(d - 1)),
        };
        let points: Vec<(f64, f64)> = (0..layout.units)
            .map(|k| (last[k * d + a], last[k * d + b]))
            .collect();
        let extent = points
            .iter()
            .fold(0.0_f64, |m, (x, y)| m.max(x.abs()).max(y.abs()))
            .max(1e-6)
            * 1.15;
        let amplitude_label = amplitude_label(layout);
        let (x_label, y_label) = (
            layout.component_names[a].clone(),
            layout.component_names[b].clone(),
        );
        let t_range = padded(times[0], times[samples - 1]);
        let v_range = padded(lo, hi);

        {
            let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
            let root = root.titled(title, (FAMILY, 24)).map_err(e)?;
            let (left, right) = root.split_horizontally(860);
            let mut chart = ChartBuilder::on(&left)
                .margin(12)
                .x_label_area_size(44)
                .y_label_area_size(64)
                .build_cartesian_2d(t_range.clone(), v_range.clone())
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc("t")
                .y_desc(amplitude_label.as_str())
                .label_style((FAMILY, 16))
                .draw()
                .map_err(e)?;
            for (i, &k) in units.iter().enumerate() {
                chart
                    .draw_series(LineSeries::new(
                        (0..samples).map(|s| (times[s], value(s, k))),
                        colour(i).stroke_width(1),
                    ))
                    .map_err(e)?;
            }
            let mut plane = ChartBuilder::on(&right)
                .margin(12)
                .caption(
                    format!("final state, t = {:.6}", times[samples - 1]),
                    (FAMILY, 18),
                )
                .x_label_area_size(44)
                .y_label_area_size(64)
                .build_cartesian_2d(-extent..extent, -extent..extent)
                .map_err(e)?;
            plane
                .configure_mesh()
                .x_desc(x_label.as_str())
                .y_desc(y_label.as_str())
                .label_style((FAMILY, 16))
                .draw()
                .map_err(e)?;
            plane
                .draw_series(
                    points
                        .iter()
                        .enumerate()
                        .map(|(k, &(x, y))| Circle::new((x, y), 5, colour(k / stride).filled())),
                )
                .map_err(e)?;
            Ok(())
        }
    }
}
