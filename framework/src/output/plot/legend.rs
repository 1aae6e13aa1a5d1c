//! Legends drawn beside a plot's data, never over it: one line per entry, a swatch and its
//! text, a text too long for the legend's width cut with an ellipsis.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::FAMILY;

/// The width in pixels of a legend beside the data.
pub(crate) const LEGEND_WIDTH: u32 = 230;

/// What stands before an entry's text.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Swatch {
    /// A filled square (a map's cell colour).
    Filled(RGBColor),
    /// A line (a curve).
    Line(RGBColor),
    /// A circle (a point).
    Circle(RGBColor),
    /// A cross (a point).
    Cross(RGBColor),
}

/// One line of a legend.
#[derive(Debug, Clone)]
pub(crate) struct Entry {
    /// The swatch.
    pub swatch: Swatch,
    /// The text.
    pub text: String,
}

/// `text` cut, with an ellipsis, until it is at most `room` pixels wide in `font`.
pub(crate) fn fitted<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    font: &TextStyle<'_>,
    room: i32,
) -> Result<String, String> {
    let mut shown = text.to_string();
    while shown.chars().count() > 1
        && area
            .estimate_text_size(&shown, font)
            .map_err(|e| e.to_string())?
            .0 as i32
            > room
    {
        shown.pop();
        shown.pop();
        shown.push('\u{2026}');
    }
    Ok(shown)
}

/// Draws `entries` down the area `area` (a strip [`LEGEND_WIDTH`] wide beside the data).
pub(crate) fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let font = TextStyle::from((FAMILY, 14).into_font());
    let room = LEGEND_WIDTH as i32 - 56;
    let mut y = 60;
    for entry in entries {
        match entry.swatch {
            Swatch::Filled(c) => area.draw(&Rectangle::new([(19, y - 7), (33, y + 7)], c.filled())),
            Swatch::Line(c) => {
                area.draw(&PathElement::new(vec![(12, y), (40, y)], c.stroke_width(2)))
            }
            Swatch::Circle(c) => area.draw(&Circle::new((26, y), 5, c.stroke_width(2))),
            Swatch::Cross(c) => area.draw(&Cross::new((26, y), 5, c.stroke_width(2))),
        }
        .map_err(e)?;
        let shown = fitted(area, &entry.text, &font, room)?;
        area.draw(&Text::new(shown, (48, y - 8), font.clone()))
            .map_err(e)?;
        y += 20;
    }
    Ok(())
}
