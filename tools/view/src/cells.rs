//! Writing into the view's buffer, clipped: one glyph at a cell of an area, or a string.
//! Not for: where things go (see `viewport`).

use ratatui::buffer::Buffer;
use ratatui::layout::{Position, Rect};
use ratatui::style::Style;

/// Writes `ch` in `style` at cell (column, row) of `area`, if the cell exists.
pub(super) fn put(buf: &mut Buffer, area: Rect, (c, r): (u16, u16), ch: char, style: Style) {
    if let Some(cell) = buf.cell_mut(Position::new(area.x + c, area.y + r)) {
        cell.set_char(ch).set_style(style);
    }
}

/// Writes at most `max` columns of `s` at (x, y).
pub(super) fn put_str(buf: &mut Buffer, x: u16, y: u16, s: &str, max: u16, style: Style) {
    buf.set_stringn(x, y, s, max as usize, style);
}
