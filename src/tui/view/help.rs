//! The help overlay: the keymap table itself, two columns.

use ratatui::{
    buffer::Buffer,
    layout::Rect,
    widgets::{Clear, Widget},
};

use super::Ctx;
use crate::tui::keymap::KEYMAP;

/// The terms the screens use, explained (the help's notes; the second page of `?` when
/// the key table leaves no room for them).
fn notes(ctx: &Ctx<'_>) -> [&'static str; 5] {
    [
        "units: times in the preset's time unit (the cursor box says 1 unit = N samples); smp = samples",
        "Tm: the trajectory's move time, smp   X PI settles, # CLI settles   P, C: sweep minima",
        "edge: ta decided at the band edge (a sample within 1e-9 of it): a knife edge, not a margin",
        if ctx.app.ui.ascii {
            "PI: u_ff = Po~*yd, r = q^(n+d)*yd   CLI: r = HCLo~*yd   traces * PI, o CLI, % & pinned"
        } else {
            "PI: u_ff = Po†·yd, r = q^(n+d)·yd   CLI: r = HCLo†·yd   traces * PI, o CLI, % & pinned"
        },
        "e = y - D: the error to the target; the settle band is |e| <= band x |D|",
    ]
}

/// Widest key help text, characters.
fn widest_help() -> usize {
    KEYMAP
        .iter()
        .map(|b| b.help.chars().count())
        .max()
        .unwrap_or(0)
}

/// Columns of a key row: the label, a space, the help.
const LABEL_W: u16 = 9;

/// The key table in two columns where they hold every help text whole, else one column
/// that scrolls (Up/Down, PgUp/PgDn) and says which rows it shows; the notes under it
/// when there is room; with `terms`, the notes alone.
pub(super) fn overlay(ctx: &Ctx<'_>, area: Rect, buf: &mut Buffer, terms: bool) {
    let need = LABEL_W + u16::try_from(widest_help()).unwrap_or(u16::MAX) + 1;
    let w = area.width.min(2 * need + 2);
    let two = w >= 2 * need + 2;
    let rows = if two {
        KEYMAP.len().div_ceil(2)
    } else {
        KEYMAP.len()
    };
    let notes = notes(ctx);
    let note_rows = u16::try_from(notes.len()).unwrap_or(0);
    let keys_h = u16::try_from(rows + 2).unwrap_or(u16::MAX);
    let fits = keys_h + note_rows < area.height;
    let h = if terms {
        note_rows + 2
    } else if fits {
        keys_h + note_rows + 1
    } else {
        keys_h.min(area.height)
    };
    let rect = Rect {
        x: area.x + (area.width - w) / 2,
        y: area.y + (area.height.saturating_sub(h)) / 2,
        width: w,
        height: h,
    };
    Clear.render(rect, buf);
    let shown = usize::from(h.saturating_sub(2));
    let first = usize::from(ctx.app.ui.help_scroll).min(rows.saturating_sub(shown));
    let title = if terms {
        "Terms and glyphs (? or Esc closes)".to_string()
    } else if fits {
        "Keys (Esc closes)".to_string()
    } else if two {
        "Keys (? again: terms and glyphs; Esc closes)".to_string()
    } else {
        format!(
            "Keys {}-{} of {rows} (Up/Down, PgUp/PgDn scroll; ? terms; Esc closes)",
            first + 1,
            (first + shown).min(rows)
        )
    };
    let block = ctx.block(title);
    let inner = block.inner(rect);
    block.render(rect, buf);
    let mut y = inner.y;
    if !terms {
        let col_w = if two { inner.width / 2 } else { inner.width };
        for (i, b) in KEYMAP.iter().enumerate() {
            let (col, row) = (i / rows, i % rows);
            let Some(row) = row.checked_sub(first) else {
                continue;
            };
            let x = inner.x + u16::try_from(col).unwrap_or(0) * col_w;
            let y = inner.y + u16::try_from(row).unwrap_or(u16::MAX);
            if y >= inner.y + inner.height {
                continue;
            }
            buf.set_stringn(x, y, format!("{:>8} ", b.label), 9, ctx.theme.key());
            buf.set_stringn(
                x + LABEL_W,
                y,
                b.help,
                col_w.saturating_sub(LABEL_W + 1) as usize,
                ctx.theme.text(),
            );
        }
        if !fits {
            return;
        }
        y = inner.y + u16::try_from(rows + 1).unwrap_or(0);
    }
    for note in notes {
        if y >= inner.y + inner.height {
            break;
        }
        buf.set_stringn(inner.x, y, note, inner.width as usize, ctx.theme.dim());
        y += 1;
    }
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
