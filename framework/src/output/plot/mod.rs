//! Plots drawn with plotters and a bundled font (no system packages needed): PNG, and SVG or
//! PDF for the bifurcation diagram (a figure any plotters backend draws).

mod bifurcation;
pub mod contour;
mod field;
mod heatmap;
mod legend;
mod pdf;
mod spectrum;
mod trajectory;

pub use bifurcation::{bifurcation, DiagramBranch, DiagramMark};

pub use field::{field, snapshots};
pub use heatmap::{heatmap, Curve};
pub use spectrum::spectrum;
pub(crate) use trajectory::amplitude_label;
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

/// A figure that any plotters backend can draw: written as PNG or SVG by [`render_figure`].
pub(crate) trait Figure {
    /// Its size in pixels.
    fn size(&self) -> (u32, u32);
    /// Draws it on `root`.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), String>;
}

/// The image formats a figure is written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlotFormat {
    /// Portable Network Graphics (pixels).
    Png,
    /// Scalable Vector Graphics (lines and text).
    Svg,
    /// Portable Document Format (lines and text, for papers).
    Pdf,
}

impl PlotFormat {
    /// Every format, by its file extension.
    pub const ALL: [Self; 3] = [Self::Png, Self::Svg, Self::Pdf];

    /// The file extension (`png`, `svg`).
    pub fn extension(self) -> &'static str {
        match self {
            Self::Png => "png",
            Self::Svg => "svg",
            Self::Pdf => "pdf",
        }
    }

    /// The format a path's extension names: SVG for `.svg`, PDF for `.pdf`, PNG otherwise.
    pub fn of(path: &Path) -> Self {
        path.extension()
            .and_then(|e| e.to_str())
            .and_then(Self::parse)
            .unwrap_or(Self::Png)
    }

    /// The format of an extension name, `None` for one not supported.
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|f| f.extension().eq_ignore_ascii_case(name))
    }
}

/// Draws `figure` to `path` in the format its extension names, written atomically.
pub(crate) fn render_figure(path: &Path, figure: &impl Figure) -> Result<(), OutputError> {
    let fail = |message: String| OutputError::Plot {
        path: path.to_path_buf(),
        message,
    };
    match PlotFormat::of(path) {
        PlotFormat::Png => render(path, figure.size(), |root| figure.draw(root)),
        PlotFormat::Svg => {
            register_font();
            let mut text = String::new();
            {
                let root = SVGBackend::with_string(&mut text, figure.size()).into_drawing_area();
                root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
                figure.draw(&root).map_err(fail)?;
                root.present().map_err(|e| fail(e.to_string()))?;
            }
            atomic::write_bytes(path, text.as_bytes())
        }
        PlotFormat::Pdf => {
            register_font();
            let mut content = String::new();
            {
                let root =
                    pdf::PdfBackend::with_string(&mut content, figure.size()).into_drawing_area();
                root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
                figure.draw(&root).map_err(fail)?;
            }
            atomic::write_bytes(path, &pdf::document(&content, figure.size()))
        }
    }
}

/// A tick label: the value to six decimals without trailing zeros, and never `-0`.
pub(crate) fn tick(v: f64) -> String {
    let rounded = (v * 1e6).round() / 1e6;
    // -0.0 == 0.0: this turns a negative zero into a positive one.
    let rounded = if rounded == 0.0 { 0.0 } else { rounded };
    format!("{rounded}")
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_have_no_negative_zero_and_no_rounding_noise() {
        assert_eq!(tick(-0.0), "0");
        assert_eq!(tick(-1e-9), "0");
        assert_eq!(tick(0.1 + 0.2), "0.3");
        assert_eq!(tick(-2.5), "-2.5");
        assert_eq!(tick(1.05), "1.05");
        assert_eq!(tick(-4.0), "-4");
    }

    #[test]
    fn a_format_is_named_by_its_extension() {
        assert_eq!(PlotFormat::of(Path::new("a/b.svg")), PlotFormat::Svg);
        assert_eq!(PlotFormat::of(Path::new("a/b.SVG")), PlotFormat::Svg);
        assert_eq!(PlotFormat::of(Path::new("a/b.png")), PlotFormat::Png);
        assert_eq!(PlotFormat::parse("svg"), Some(PlotFormat::Svg));
        assert_eq!(PlotFormat::of(Path::new("a/b.pdf")), PlotFormat::Pdf);
        assert_eq!(PlotFormat::parse("eps"), None);
    }
}
