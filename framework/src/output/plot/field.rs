//! Plots of a field on a grid: space-time maps in 1D, images in 2D, and the field's values in
//! the complex plane, where its clusters show as dense spots.

use std::f64::consts::PI;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{render_figure, Figure, FAMILY};
use crate::model::Domain;
use crate::output::OutputError;

/// Most rows (times) and columns (points) a map draws; larger data are subsampled evenly.
const MAX_ROWS: usize = 300;
const MAX_COLUMNS: usize = 512;

/// A sequential colour for v in [0, 1]: dark blue through teal to yellow.
fn sequential(v: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let v = if v.is_finite() {
        v.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let scaled = v * (STOPS.len() - 1) as f64;
    let i = (scaled.floor() as usize).min(STOPS.len() - 2);
    let s = scaled - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |x: f64, y: f64| (x + s * (y - x)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The 1st and 99th percentiles of finite values ((0, 1) when there are none).
fn percentiles(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let mut v: Vec<f64> = values.filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return (0.0, 1.0);
    }
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
    (at(0.01), at(0.99))
}

/// |W| and the phase of W relative to the spatial mean <W> (the co-rotating frame of the
/// mean field) at every point of one sample.
fn amplitude_and_phase(state: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let points = state.len() / 2;
    let (mut re, mut im) = (0.0, 0.0);
    for w in state.chunks_exact(2) {
        re += w[0] / points as f64;
        im += w[1] / points as f64;
    }
    let reference = im.atan2(re);
    state
        .chunks_exact(2)
        .map(|w| {
            let phase = w[1].atan2(w[0]) - reference;
            (w[0].hypot(w[1]), (phase + PI).rem_euclid(2.0 * PI) - PI)
        })
        .unzip()
}

/// Evenly spaced indices 0..n, at most `most` of them.
fn subsample(n: usize, most: usize) -> Vec<usize> {
    let stride = n.div_ceil(most).max(1);
    (0..n).step_by(stride).collect()
}

/// The plot of a field of one complex value per grid point (`states`: samples x 2 points).
/// In 1D: |W|(x, t) and `arg(W / <W>)`(x, t) as maps, and the last sample in the complex
/// plane coloured by x. In 2D: |W| and `arg(W / <W>)` of the last sample as images, and the
/// same complex plane.
/// Written in the format `path`'s extension names.
pub fn field(
    path: &Path,
    domain: &Domain,
    times: &[f64],
    states: &[f64],
    title: &str,
) -> Result<(), OutputError> {
    render_figure(
        path,
        &Field {
            domain,
            times,
            states,
            title,
        },
    )
}

/// The picture of [`field`].
struct Field<'a> {
    domain: &'a Domain,
    times: &'a [f64],
    states: &'a [f64],
    title: &'a str,
}

impl Figure for Field<'_> {
    fn size(&self) -> (u32, u32) {
        (1500, 540)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let Self {
            domain,
            times,
            states,
            title,
        } = *self;
        let n = 2 * domain.points();
        let samples = times.len();
        let last = &states[(samples - 1) * n..samples * n];
        let (last_amplitude, last_phase) = amplitude_and_phase(last);
        let length = domain.length;
        let h = domain.spacing();
        // Map cells: (x0, x1, y0, y1, amplitude, phase).
        let mut cells: Vec<(f64, f64, f64, f64, f64, f64)> = Vec::new();
        let (vertical, vertical_label) = match domain.shape[..] {
            [points] => {
                let rows = subsample(samples, MAX_ROWS);
                let columns = subsample(points, MAX_COLUMNS);
                let dx = h * points.div_ceil(MAX_COLUMNS).max(1) as f64;
                for (r, &s) in rows.iter().enumerate() {
                    let (amplitude, phase) = amplitude_and_phase(&states[s * n..(s + 1) * n]);
                    let t0 = times[s];
                    let t1 = rows
                        .get(r + 1)
                        .map_or(times[samples - 1], |&next| times[next]);
                    let t1 = if t1 > t0 { t1 } else { t0 + 1e-9 };
                    for &j in &columns {
                        let x = j as f64 * h;
                        cells.push((x, x + dx, t0, t1, amplitude[j], phase[j]));
                    }
                }
                ((times[0], times[samples - 1]), "t")
            }
            [nx, ny] => {
                let stride_x = nx.div_ceil(MAX_COLUMNS).max(1);
                let stride_y = ny.div_ceil(MAX_COLUMNS).max(1);
                for iy in (0..ny).step_by(stride_y) {
                    for ix in (0..nx).step_by(stride_x) {
                        let k = iy * nx + ix;
                        let (x, y) = (ix as f64 * h, iy as f64 * h);
                        cells.push((
                            x,
                            x + stride_x as f64 * h,
                            y,
                            y + stride_y as f64 * h,
                            last_amplitude[k],
                            last_phase[k],
                        ));
                    }
                }
                ((0.0, length), "y")
            }
            _ => return Ok(()),
        };
        // Colour ranges from the 1st to the 99th percentile, so that the disordered start of a
        // run does not wash out the structure that forms.
        let (lo, hi) = percentiles(cells.iter().map(|c| c.4));
        let (phase_lo, phase_hi) = percentiles(cells.iter().map(|c| c.5));
        let span = if hi > lo { hi - lo } else { 1.0 };
        let phase_span = if phase_hi > phase_lo {
            phase_hi - phase_lo
        } else {
            1.0
        };
        let extent = last.iter().fold(0.0_f64, |m, v| m.max(v.abs())).max(1e-6) * 1.15;
        let points = domain.points();
        let plane: Vec<(f64, f64, f64)> = subsample(points, 4096)
            .into_iter()
            .map(|k| (last[2 * k], last[2 * k + 1], k as f64 / points as f64))
            .collect();
        let one_d = domain.dimension() == 1;
        let captions = if one_d {
            [
                format!("|W|, from {lo:.3} (dark) to {hi:.3} (yellow)"),
                format!("arg(W / <W>), from {phase_lo:.3} to {phase_hi:.3}"),
            ]
        } else {
            [
                format!("|W| at t = {:.3}: {lo:.3} to {hi:.3}", times[samples - 1]),
                format!(
                    "arg(W / <W>) at t = {:.3}: {phase_lo:.3} to {phase_hi:.3}",
                    times[samples - 1]
                ),
            ]
        };

        {
            let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
            let root = root.titled(title, (FAMILY, 22)).map_err(e)?;
            let panels = root.split_evenly((1, 3));
            for (panel, (area, caption)) in panels.iter().take(2).zip(&captions).enumerate() {
                let mut chart = ChartBuilder::on(area)
                    .margin(10)
                    .caption(caption, (FAMILY, 16))
                    .x_label_area_size(40)
                    .y_label_area_size(56)
                    .build_cartesian_2d(0.0..length, vertical.0..vertical.1)
                    .map_err(e)?;
                chart
                    .configure_mesh()
                    .disable_mesh()
                    .x_desc("x")
                    .y_desc(vertical_label)
                    .label_style((FAMILY, 14))
                    .draw()
                    .map_err(e)?;
                chart
                    .draw_series(cells.iter().map(|&(x0, x1, y0, y1, a, phase)| {
                        let style = if panel == 0 {
                            sequential((a - lo) / span).filled()
                        } else {
                            sequential((phase - phase_lo) / phase_span).filled()
                        };
                        Rectangle::new([(x0, y0), (x1, y1)], style)
                    }))
                    .map_err(e)?;
            }
            let mut chart = ChartBuilder::on(&panels[2])
                .margin(10)
                .caption(
                    format!(
                        "W at t = {:.3}, coloured by {}",
                        times[samples - 1],
                        if one_d { "x" } else { "point index" }
                    ),
                    (FAMILY, 16),
                )
                .x_label_area_size(40)
                .y_label_area_size(56)
                .build_cartesian_2d(-extent..extent, -extent..extent)
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc("Re W")
                .y_desc("Im W")
                .label_style((FAMILY, 14))
                .draw()
                .map_err(e)?;
            chart
                .draw_series(
                    plane
                        .iter()
                        .map(|&(x, y, s)| Circle::new((x, y), 3, sequential(s).filled())),
                )
                .map_err(e)?;
            Ok(())
        }
    }
}

/// The states `picked` ((time, state) pairs of complex units) in the complex plane, one panel
/// each, in the frame of their mean field (every W multiplied by `conj(<W>) / |<W>|`, so the
/// panels are comparable although the state rotates), points coloured by their index (the
/// position x on a 1D field: `colour` names it).
///
/// Written in the format `path`'s extension names.
pub fn snapshots(
    path: &Path,
    title: &str,
    colour: &str,
    picked: &[(f64, &[f64])],
) -> Result<(), OutputError> {
    let turned: Vec<(f64, Vec<(f64, f64)>)> = picked
        .iter()
        .map(|&(t, x)| {
            let units = (x.len() / 2).max(1) as f64;
            let (re, im) = x
                .chunks_exact(2)
                .fold((0.0, 0.0), |(a, b), w| (a + w[0] / units, b + w[1] / units));
            let norm = re.hypot(im);
            let (c, s) = if norm > 0.0 && norm.is_finite() {
                (re / norm, -im / norm)
            } else {
                (1.0, 0.0)
            };
            let points = x
                .chunks_exact(2)
                .map(|w| (c * w[0] - s * w[1], s * w[0] + c * w[1]))
                .collect();
            (t, points)
        })
        .collect();
    let extent = turned
        .iter()
        .flat_map(|(_, p)| p.iter().map(|&(a, b)| a.abs().max(b.abs())))
        .filter(|v| v.is_finite())
        .fold(0.0_f64, f64::max)
        .max(1e-6)
        * 1.15;
    let columns = turned.len().min(4);
    let rows = turned.len().div_ceil(columns.max(1));
    render_figure(
        path,
        &Snapshots {
            title,
            colour,
            turned: &turned,
            extent,
            grid: (rows, columns),
        },
    )
}

/// The picture of [`snapshots`]: each state turned into its mean field's frame.
struct Snapshots<'a> {
    title: &'a str,
    colour: &'a str,
    turned: &'a [(f64, Vec<(f64, f64)>)],
    extent: f64,
    /// Rows and columns of panels.
    grid: (usize, usize),
}

impl Figure for Snapshots<'_> {
    fn size(&self) -> (u32, u32) {
        let (rows, columns) = self.grid;
        (420 * columns as u32, 420 * rows as u32 + 40)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let Self {
            title,
            colour,
            turned,
            extent,
            grid: (rows, columns),
        } = *self;
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let root = root.titled(title, (FAMILY, 20)).map_err(e)?;
        let panels = root.split_evenly((rows, columns));
        for (area, (t, points)) in panels.iter().zip(turned) {
            let mut chart = ChartBuilder::on(area)
                .margin(10)
                .caption(
                    format!("t = {t:.4}, W / (<W> / |<W>|), colour: {colour}"),
                    (FAMILY, 14),
                )
                .x_label_area_size(36)
                .y_label_area_size(48)
                .build_cartesian_2d(-extent..extent, -extent..extent)
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc("Re")
                .y_desc("Im")
                .label_style((FAMILY, 12))
                .draw()
                .map_err(e)?;
            let n = points.len().max(1) as f64;
            let shown = subsample(points.len(), 4096);
            chart
                .draw_series(shown.into_iter().map(|k| {
                    let (a, b) = points[k];
                    Circle::new((a, b), 3, sequential(k as f64 / n).filled())
                }))
                .map_err(e)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phases_are_measured_from_the_mean_field() {
        // Two points at angles 0.3 + 0.2 and 0.3 - 0.2 around a mean of angle 0.3.
        let state: Vec<f64> = [0.5_f64, 0.1]
            .iter()
            .flat_map(|&a| [a.cos() * 2.0, a.sin() * 2.0])
            .collect();
        let (amplitude, phase) = amplitude_and_phase(&state);
        assert!((amplitude[0] - 2.0).abs() < 1e-15);
        assert!((phase[0] - 0.2).abs() < 1e-12 && (phase[1] + 0.2).abs() < 1e-12);
    }

    #[test]
    fn colour_maps_cover_their_ends() {
        assert_eq!(sequential(0.0), RGBColor(68, 1, 84));
        assert_eq!(sequential(1.0), RGBColor(253, 231, 37));
        assert_eq!(sequential(f64::NAN), sequential(0.0));
        let values = (0..=100).map(f64::from);
        assert_eq!(percentiles(values), (1.0, 99.0));
        assert_eq!(percentiles(std::iter::empty()), (0.0, 1.0));
    }
}
