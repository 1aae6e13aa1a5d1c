//! A plotters backend that writes PDF: lines, polygons, circles and text as vector drawing
//! operators on one page, text in the standard Helvetica font (no font embedded).
//!
//! A pixel of the figure is half a point, so a 1430 x 800 figure is a 715 x 400 pt page;
//! text is measured with the bundled font, as for PNG and SVG.

use std::fmt::Write as _;

use plotters::style::FontTransform;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

/// Points per pixel.
const SCALE: f64 = 0.5;

/// The drawing operators of one page, collected into `content`.
pub(crate) struct PdfBackend<'a> {
    content: &'a mut String,
    size: (u32, u32),
}

impl<'a> PdfBackend<'a> {
    /// A page of `size` pixels whose operators go into `content`.
    pub(crate) fn with_string(content: &'a mut String, size: (u32, u32)) -> Self {
        content.push_str("1 j 1 J\n");
        Self { content, size }
    }

    fn point(&self, (x, y): BackendCoord) -> (f64, f64) {
        (
            f64::from(x) * SCALE,
            (f64::from(self.size.1) - f64::from(y)) * SCALE,
        )
    }

    /// Sets the stroke (`RG`) or fill (`rg`) colour; `false` for a transparent one (nothing
    /// to draw). Partial transparency is blended onto the white page.
    fn colour(&mut self, colour: BackendColor, operator: &str) -> bool {
        if colour.alpha <= 0.0 {
            return false;
        }
        let a = colour.alpha.min(1.0);
        let channel = |c: u8| (a * f64::from(c) + (1.0 - a) * 255.0) / 255.0;
        let (r, g, b) = colour.rgb;
        let _ = writeln!(
            self.content,
            "{:.3} {:.3} {:.3} {operator}",
            channel(r),
            channel(g),
            channel(b)
        );
        true
    }

    fn path(&mut self, points: &[BackendCoord]) {
        for (i, &p) in points.iter().enumerate() {
            let (x, y) = self.point(p);
            let operator = if i == 0 { "m" } else { "l" };
            let _ = writeln!(self.content, "{x:.2} {y:.2} {operator}");
        }
    }

    /// Sets up a filled (`fill`) or stroked shape of `style`; `false` when it is invisible.
    fn paint<S: BackendStyle>(&mut self, style: &S, fill: bool) -> bool {
        if fill {
            self.colour(style.color(), "rg")
        } else {
            self.stroke(style)
        }
    }

    fn stroke<S: BackendStyle>(&mut self, style: &S) -> bool {
        if !self.colour(style.color(), "RG") {
            return false;
        }
        let width = f64::from(style.stroke_width()) * SCALE;
        let _ = writeln!(self.content, "{width:.2} w");
        true
    }
}

/// A string in a PDF literal: `(`, `)` and `\` escaped, the ellipsis as WinAnsi 0x85, other
/// characters outside Latin-1 as `?`.
fn literal(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 2);
    for c in text.chars() {
        match c {
            '(' | ')' | '\\' => {
                out.push('\\');
                out.push(c);
            }
            '\u{2026}' => out.push_str("\\205"),
            ' '..='~' => out.push(c),
            c if (c as u32) >= 0xa0 && (c as u32) <= 0xff => {
                let _ = write!(out, "\\{:o}", c as u32);
            }
            _ => out.push('?'),
        }
    }
    out
}

impl DrawingBackend for PdfBackend<'_> {
    type ErrorType = std::convert::Infallible;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        if self.colour(color, "rg") {
            let (x, y) = self.point(point);
            let _ = writeln!(self.content, "{x:.2} {:.2} {SCALE} {SCALE} re f", y - SCALE);
        }
        Ok(())
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        if self.stroke(style) {
            self.path(&[from, to]);
            self.content.push_str("S\n");
        }
        Ok(())
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        if self.paint(style, fill) {
            let (x0, y0) = self.point(upper_left);
            let (x1, y1) = self.point(bottom_right);
            let _ = writeln!(
                self.content,
                "{x0:.2} {y1:.2} {:.2} {:.2} re {}",
                x1 - x0,
                y0 - y1,
                if fill { "f" } else { "S" }
            );
        }
        Ok(())
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let points: Vec<BackendCoord> = path.into_iter().collect();
        if points.len() > 1 && self.stroke(style) {
            self.path(&points);
            self.content.push_str("S\n");
        }
        Ok(())
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        if self.paint(style, fill) {
            // Four cubic Bezier quarters, control points at kappa = 4 (sqrt 2 - 1) / 3.
            let (cx, cy) = self.point(center);
            let r = f64::from(radius) * SCALE;
            let k = 0.552_284_749_8 * r;
            let _ = writeln!(
                self.content,
                "{:.2} {cy:.2} m\n\
                 {:.2} {:.2} {:.2} {:.2} {cx:.2} {:.2} c\n\
                 {:.2} {:.2} {:.2} {:.2} {:.2} {cy:.2} c\n\
                 {:.2} {:.2} {:.2} {:.2} {cx:.2} {:.2} c\n\
                 {:.2} {:.2} {:.2} {:.2} {:.2} {cy:.2} c\n{}",
                cx + r,
                cx + r,
                cy + k,
                cx + k,
                cy + r,
                cy + r,
                cx - k,
                cy + r,
                cx - r,
                cy + k,
                cx - r,
                cx - r,
                cy - k,
                cx - k,
                cy - r,
                cy - r,
                cx + k,
                cy - r,
                cx + r,
                cy - k,
                cx + r,
                if fill { "f" } else { "S" }
            );
        }
        Ok(())
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let points: Vec<BackendCoord> = vert.into_iter().collect();
        if points.len() > 2 && self.colour(style.color(), "rg") {
            self.path(&points);
            self.content.push_str("h f\n");
        }
        Ok(())
    }

    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        if !self.colour(style.color(), "rg") {
            return Ok(());
        }
        // Place the baseline where the bitmap backend puts the glyphs: the layout box's
        // corner at the anchor, the box measured with the bundled font.
        let ((min_x, min_y), (max_x, max_y)) = style.layout_box(text).unwrap_or(((0, 0), (0, 0)));
        let (width, height) = (max_x - min_x, max_y - min_y);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0,
            HPos::Right => -width,
            HPos::Center => -width / 2,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0,
            VPos::Center => -height / 2,
            VPos::Bottom => -height,
        };
        // The bundled font's glyphs sit on a baseline half the text size below the box's top
        // edge (plotters' ab_glyph layout); its size is the font's ascent-to-descent height,
        // about 1.2 em.
        let transform = style.transform();
        let baseline = (style.size() / 2.0).round() as i32;
        let (ox, oy) = transform.transform(dx - min_x, dy - min_y + baseline);
        let (x, y) = self.point((pos.0 + ox, pos.1 + oy));
        let matrix = match transform {
            FontTransform::Rotate90 => "0 -1 1 0",
            FontTransform::Rotate180 => "-1 0 0 -1",
            FontTransform::Rotate270 => "0 1 -1 0",
            _ => "1 0 0 1",
        };
        let _ = writeln!(
            self.content,
            "BT /F1 {:.2} Tf {matrix} {x:.2} {y:.2} Tm ({}) Tj ET",
            style.size() / 1.2 * SCALE,
            literal(text)
        );
        Ok(())
    }
}

/// The PDF file of one page of `size` pixels drawn by `content`.
pub(crate) fn document(content: &str, size: (u32, u32)) -> Vec<u8> {
    let (width, height) = (f64::from(size.0) * SCALE, f64::from(size.1) * SCALE);
    let objects = [
        "<< /Type /Catalog /Pages 2 0 R >>".to_string(),
        "<< /Type /Pages /Kids [3 0 R] /Count 1 >>".to_string(),
        format!(
            "<< /Type /Page /Parent 2 0 R /MediaBox [0 0 {width} {height}] \
             /Resources << /Font << /F1 4 0 R >> >> /Contents 5 0 R >>"
        ),
        "<< /Type /Font /Subtype /Type1 /BaseFont /Helvetica /Encoding /WinAnsiEncoding >>"
            .to_string(),
        format!(
            "<< /Length {} >>\nstream\n{content}endstream",
            content.len()
        ),
    ];
    let mut out = b"%PDF-1.4\n%\xe2\xe3\xcf\xd3\n".to_vec();
    let mut offsets = Vec::with_capacity(objects.len());
    for (i, object) in objects.iter().enumerate() {
        offsets.push(out.len());
        out.extend_from_slice(format!("{} 0 obj\n{object}\nendobj\n", i + 1).as_bytes());
    }
    let xref = out.len();
    let mut table = format!("xref\n0 {}\n0000000000 65535 f \n", objects.len() + 1);
    for offset in offsets {
        let _ = writeln!(table, "{offset:010} 00000 n ");
    }
    let _ = write!(
        table,
        "trailer\n<< /Size {} /Root 1 0 R >>\nstartxref\n{xref}\n%%EOF\n",
        objects.len() + 1
    );
    out.extend_from_slice(table.as_bytes());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_escape_what_pdf_reads_specially() {
        assert_eq!(literal("a(b)c\\"), "a\\(b\\)c\\\\");
        assert_eq!(literal("x\u{2026}"), "x\\205");
        assert_eq!(literal("\u{e9}\u{3bb}"), "\\351?");
    }

    #[test]
    fn the_cross_reference_table_points_at_each_object() {
        let pdf = document("0 0 m 1 1 l S\n", (100, 50));
        let text = String::from_utf8_lossy(&pdf).into_owned();
        let xref: usize = text
            .rsplit("startxref\n")
            .next()
            .unwrap()
            .lines()
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(pdf[xref..].starts_with(b"xref"));
        let entries: Vec<usize> = text[text.find("xref\n").unwrap()..]
            .lines()
            .skip(3)
            .take(5)
            .map(|l| l[..10].parse().unwrap())
            .collect();
        for (i, offset) in entries.iter().enumerate() {
            assert!(
                pdf[*offset..].starts_with(format!("{} 0 obj", i + 1).as_bytes()),
                "object {}",
                i + 1
            );
        }
        assert!(text.contains("/MediaBox [0 0 50 25]"));
    }
}
