//! The help overlay: the keymap table itself, two columns.

use ratatui::{
    buffer::Buffer,
    layout::Rect,
    widgets::{Clear, Widget},
};

use super::Ctx;
use crate::tui::keymap::KEYMAP;

pub(super) fn overlay(ctx: &Ctx<'_>, area: Rect, buf: &mut Buffer) {
    let rows = KEYMAP.len().div_ceil(2);
    let h = u16::try_from(rows + 4).unwrap_or(u16::MAX).min(area.height);
    let w = area.width.min(96);
    let rect = Rect {
        x: area.x + (area.width - w) / 2,
        y: area.y + (area.height - h) / 2,
        width: w,
        height: h,
    };
    Clear.render(rect, buf);
    let block = ctx.block("Keys (Esc closes)");
    let inner = block.inner(rect);
    block.render(rect, buf);
    let col_w = inner.width / 2;
    for (i, b) in KEYMAP.iter().enumerate() {
        let (col, row) = (i / rows, i % rows);
        let x = inner.x + u16::try_from(col).unwrap_or(0) * col_w;
        let y = inner.y + u16::try_from(row).unwrap_or(0);
        if y >= inner.y + inner.height {
            continue;
        }
        buf.set_stringn(x, y, format!("{:>8} ", b.label), 9, ctx.theme.key());
        buf.set_stringn(
            x + 9,
            y,
            b.help,
            col_w.saturating_sub(10) as usize,
            ctx.theme.text(),
        );
    }
    let note = "PI: u_ff = Po†·yd, r = q^(n+d)·yd   CLI: r = HCLo†·yd   markers * PI, o CLI";
    let note = if ctx.app.ui.ascii {
        "PI: u_ff = Po~*yd, r = q^(n+d)*yd   CLI: r = HCLo~*yd   markers * PI, o CLI"
    } else {
        note
    };
    buf.set_stringn(
        inner.x,
        inner.y + inner.height.saturating_sub(1),
        note,
        inner.width as usize,
        ctx.theme.dim(),
    );
    buf.set_stringn(
        inner.x,
        inner.y + inner.height.saturating_sub(2),
        "edge: ta decided at the band edge (a sample within 1e-9 of it): a knife edge, not a margin",
        inner.width as usize,
        ctx.theme.dim(),
    );
}
