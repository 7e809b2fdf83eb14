//! The knobs panel (`t`): the selected preset's numbers by field, the selected one
//! marked, each tuned one with `*` and the file's value beside it; over the left of the
//! screen, so the readouts on the right stay in view while a knob turns.

use ratatui::{
    buffer::Buffer,
    layout::Rect,
    text::{Line, Span},
    widgets::{Clear, Paragraph, Widget},
};

use super::Ctx;
use crate::tui::knobs::KnobPanel;

/// The panel's widest, columns.
const WIDTH: u16 = 46;

/// The panel, at most [`WIDTH`] columns and half the screen.
pub(super) fn overlay(ctx: &Ctx<'_>, area: Rect, buf: &mut Buffer) {
    let Some(p) = ctx.app.knobs.as_ref() else {
        return;
    };
    let w = WIDTH.min(area.width / 2 + 6).min(area.width);
    // Below the header, above the hint line.
    let rect = Rect::new(area.x, area.y + 1, w, area.height.saturating_sub(2));
    Clear.render(rect, buf);
    let block = ctx.panel(
        format!(
            "Knobs {}/{}, {} tuned",
            p.selected + 1,
            p.knobs.len(),
            p.changes()
        ),
        rect.width,
    );
    let inner = block.inner(rect);
    block.render(rect, buf);
    let help = if ctx.app.ui.ascii {
        "<> turn, S-<> fine, Enter type, W write"
    } else {
        "←→ turn, Shift fine, Enter type, W write"
    };
    let rows = usize::from(inner.height.saturating_sub(1));
    let mut lines = rows_of(ctx, p, rows, usize::from(inner.width));
    lines.push(Line::from(Span::styled(help, ctx.theme.dim())));
    Paragraph::new(ctx.clip(lines, inner.width)).render(inner, buf);
}

/// `rows` knob rows around the selected one, `width` columns: `*name value was v`, a
/// name cut at its front (with an ellipsis) where the values would not fit beside it.
fn rows_of<'a>(ctx: &Ctx<'_>, p: &'a KnobPanel, rows: usize, width: usize) -> Vec<Line<'a>> {
    let n = p.knobs.len();
    let first = p
        .selected
        .saturating_sub(rows / 2)
        .min(n.saturating_sub(rows));
    let name_w = p
        .knobs
        .iter()
        .map(|k| k.name.chars().count())
        .max()
        .unwrap_or(0)
        .min(width.saturating_sub(20))
        .max(4);
    (first..n.min(first + rows))
        .map(|i| {
            let k = &p.knobs[i];
            let changed = p.changed(i);
            let mark = if changed.is_some() { "*" } else { " " };
            let style = if i == p.selected {
                ctx.theme.selected()
            } else {
                ctx.theme.text()
            };
            let mut name = k.name.clone();
            let len = name.chars().count();
            if len > name_w {
                // Cut from the front: the field and its index tell knobs apart.
                let tail: String = name.chars().skip(len + 1 - name_w).collect();
                name = format!("{}{tail}", ctx.sym("…", "~"));
            }
            let mut spans = vec![Span::styled(
                format!("{mark}{name:<name_w$} {}", k.literal(k.value)),
                style,
            )];
            if let Some(was) = changed {
                spans.push(Span::styled(
                    format!(" was {}", k.literal(was)),
                    ctx.theme.dim(),
                ));
            }
            Line::from(spans)
        })
        .collect()
}
