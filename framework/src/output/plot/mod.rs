//! PNG plots drawn with plotters and a bundled font (no system packages needed).

mod bifurcation;
pub mod contour;
mod field;
mod heatmap;
mod spectrum;
mod trajectory;

pub use bifurcation::{bifurcation, DiagramBranch, DiagramMark};
pub use field::{field, snapshots};
pub use heatmap::{heatmap, Curve};
pub use spectrum::spectrum;
pub use trajectory::trajectory;

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;

use super::{atomic, OutputError};

/// DejaVu Sans (Bitstream Vera license, see `assets/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");

/// The font family every plot uses.
pub(crate) const FAMILY: &str = "sans-serif";

fn register_font() {
    static REGISTER: Once = Once::new();
    REGISTER.call_once(|| {
        // The bundled font is valid; a failure here would be a packaging bug.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

/// A palette of distinguishable colours, cycled by index.
pub(crate) fn colour(i: usize) -> RGBColor {
    const PALETTE: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ];
    PALETTE[i % PALETTE.len()]
}

/// Draws a PNG of `size` pixels with `draw`, written atomically to `path`.
pub(crate) fn render<F>(path: &Path, size: (u32, u32), draw: F) -> Result<(), OutputError>
where
    F: FnOnce(&DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> Result<(), String>,
{
    register_font();
    let fail = |message: String| OutputError::Plot {
        path: path.to_path_buf(),
        message,
    };
    let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
        draw(&root).map_err(fail)?;
        root.present().map_err(|e| fail(e.to_string()))?;
    }
    let image = image_png(&pixels, size).map_err(|e| fail(e.to_string()))?;
    atomic::write_bytes(path, &image)
}

fn image_png(pixels: &[u8], (width, height): (u32, u32)) -> Result<Vec<u8>, image::ImageError> {
    let mut bytes = Vec::new();
    // Fast deflate: a diagram of flat colours compresses well anyway, and the default level
    // made encoding a large part of a short run (a quarter of the N = 16 atlas).
    image::codecs::png::PngEncoder::new_with_quality(
        &mut bytes,
        image::codecs::png::CompressionType::Fast,
        image::codecs::png::FilterType::Sub,
    )
    .write_image(pixels, width, height, image::ColorType::Rgb8)?;
    Ok(bytes)
}

use image::ImageEncoder as _;

/// Pads a data range so that curves do not touch the frame; a flat range gets a unit width.
pub(crate) fn padded(min: f64, max: f64) -> std::ops::Range<f64> {
    if !(min.is_finite() && max.is_finite()) {
        return -1.0..1.0;
    }
    let span = max - min;
    if span <= 1e-12 * max.abs().max(1.0) {
        return (min - 0.5)..(max + 0.5);
    }
    (min - 0.05 * span)..(max + 0.05 * span)
}
