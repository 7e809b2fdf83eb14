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

/// The message log: every status message of the session, newest last, wrapped whole.
pub(super) fn log(ctx: &Ctx<'_>, area: Rect, buf: &mut Buffer) {
    use ratatui::widgets::{Clear, Paragraph, Wrap};
    let w = area.width.saturating_sub(4).max(10);
    let h = area.height.saturating_sub(2).max(3);
    let r = Rect::new(area.x + (area.width - w) / 2, area.y + 1, w, h);
    Clear.render(r, buf);
    let block = ctx.block("Messages (l or Esc closes)");
    let inner = block.inner(r);
    block.render(r, buf);
    let safe = |s: &str| {
        let s = crate::report::printable(s).into_owned();
        if ctx.app.ui.ascii {
            crate::report::ascii_fold(&s)
        } else {
            s
        }
    };
    let lines: Vec<ratatui::text::Line<'_>> = if ctx.app.log.is_empty() {
        vec![ratatui::text::Line::styled(
            "no messages yet",
            ctx.theme.dim(),
        )]
    } else {
        ctx.app
            .log
            .iter()
            .map(|m| ratatui::text::Line::raw(format!("> {}", safe(m))))
            .collect()
    };
    // The newest at the bottom: skip what does not fit, counting wrapped rows.
    let width = usize::from(inner.width.max(1));
    let rows = |l: &ratatui::text::Line<'_>| l.width().div_ceil(width).max(1);
    let mut used = 0;
    let mut first = lines.len();
    while first > 0 && used + rows(&lines[first - 1]) <= usize::from(inner.height) {
        used += rows(&lines[first - 1]);
        first -= 1;
    }
    Paragraph::new(lines[first..].to_vec())
        .wrap(Wrap { trim: false })
        .render(inner, buf);
}
