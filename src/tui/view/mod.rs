//! Views: pure functions of the [`App`] state, one per screen region.
//!
//! ```text
//! wide (≥ 110 columns)                          80 × 24
//! +- header: screens, td, band, view -------+   +- header ----------------------------+
//! | presets | main screen        | metrics  |   | preset < … >   case < … >          |
//! | cases   |                    |          |   | main screen             | metrics   |
//! +- hints / status ------------------------+   +- hints / status --------------------+
//! ```

mod adapt;
mod bars;
mod design;
mod final_state;

mod frequency;
mod help;
mod knobs;
mod metrics;
mod polezero;
mod population;
mod seek;
mod sweep;
mod timeplot;
mod zoom;

pub(super) use super::format::{fixed2, hz, sig, sig_trim, sig5, ta_text, trim_float};

use ratatui::{
    Frame,
    buffer::Buffer,
    layout::{Constraint, Layout, Rect},
    symbols::border,
    text::Line,
    widgets::{Block, Borders, Paragraph, Widget, Wrap},
};

use super::{
    app::{App, Overlay, Screen},
    theme::Theme,
};

/// The smallest terminal the bench draws in.
pub const MIN_WIDTH: u16 = 80;
/// The smallest terminal height the bench draws in.
pub const MIN_HEIGHT: u16 = 24;
/// Width from which the preset and case lists get a column of their own.
pub const WIDE: u16 = 110;
/// Width of the list column at 110 columns; wider terminals give it more (see
/// [`list_width`]).
pub const LIST_WIDTH: u16 = 26;

/// The list column's width at `width` columns: 26 at 110, growing with the terminal to
/// 40 (so preset names are not cut where there is room for them).
pub fn list_width(width: u16) -> u16 {
    (LIST_WIDTH + width.saturating_sub(WIDE) / 5).min(40)
}
/// Width of the metrics panel.
pub const METRICS_WIDTH: u16 = 29;

/// Borders in plain ASCII.
pub const ASCII_BORDER: border::Set<'static> = border::Set {
    top_left: "+",
    top_right: "+",
    bottom_left: "+",
    bottom_right: "+",
    vertical_left: "|",
    vertical_right: "|",
    horizontal_top: "-",
    horizontal_bottom: "-",
};

/// Shared drawing context.
pub(super) struct Ctx<'a> {
    pub app: &'a App,
    pub theme: Theme,
}

impl Ctx<'_> {
    /// A bordered block with a title.
    pub fn block<'b>(&self, title: impl Into<Line<'b>>) -> Block<'b> {
        let b = Block::default()
            .borders(Borders::ALL)
            .title(title)
            .title_style(self.theme.title())
            .border_style(self.theme.dim());
        if self.app.ui.ascii {
            b.border_set(ASCII_BORDER)
        } else {
            b
        }
    }

    /// [`Ctx::block`] for an area `width` columns wide: a title longer than its top
    /// border holds is cut with an ellipsis, never silently.
    pub fn panel<'b>(&self, title: impl Into<Line<'b>>, width: u16) -> Block<'b> {
        let room = usize::from(width.saturating_sub(2));
        self.block(clip_line(title.into(), room, self.sym("…", "~")))
    }

    /// `↑`-style arrow, or its ASCII spelling.
    pub fn sym(&self, unicode: &'static str, ascii: &'static str) -> &'static str {
        if self.app.ui.ascii { ascii } else { unicode }
    }

    /// `lines` fitted to `width` columns: a line that does not fit is cut one column
    /// short and ends with an ellipsis (`…`, `~` in ASCII), so a cut never passes for the
    /// end of a sentence.
    pub fn clip<'b>(&self, lines: Vec<Line<'b>>, width: u16) -> Vec<Line<'b>> {
        let mark = self.sym("…", "~");
        lines
            .into_iter()
            .map(|line| clip_line(line, usize::from(width), mark))
            .collect()
    }
}

/// One line cut to `width` columns with `mark` at the cut (see [`Ctx::clip`]).
fn clip_line<'b>(line: Line<'b>, width: usize, mark: &'static str) -> Line<'b> {
    if line.width() <= width {
        return line;
    }
    let room = width.saturating_sub(1);
    let mut used = 0;
    let mut spans = Vec::new();
    let mut last_style = line.style;
    for span in line.spans {
        if used >= room {
            break;
        }
        last_style = span.style;
        let mut text = String::new();
        for c in span.content.chars() {
            let w = ratatui::text::Span::raw(c.to_string()).width();
            if used + w > room {
                break;
            }
            used += w;
            text.push(c);
        }
        spans.push(ratatui::text::Span::styled(text, span.style));
    }
    if width > 0 {
        spans.push(ratatui::text::Span::styled(mark, last_style));
    }
    let mut out = Line::from(spans).style(line.style);
    out.alignment = line.alignment;
    out
}

/// Draw the whole bench.
pub fn render(app: &App, frame: &mut Frame) {
    let area = frame.area();
    render_to(app, area, frame.buffer_mut());
}

/// Draw the whole bench into a buffer area (what `render` does; usable without a terminal).
pub fn render_to(app: &App, area: Rect, buf: &mut Buffer) {
    let ctx = Ctx {
        app,
        theme: Theme {
            color: app.ui.color,
        },
    };
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        too_small(&ctx, area, buf);
        return;
    }
    let [header, body, hints] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Min(0),
        Constraint::Length(1),
    ])
    .areas(area);
    bars::header_line(&ctx, header, buf);
    bars::hint_line(&ctx, hints, buf);
    let main = if area.width >= WIDE {
        let [lists, rest] = Layout::horizontal([
            Constraint::Length(list_width(area.width)),
            Constraint::Min(0),
        ])
        .areas(body);
        bars::preset_lists(&ctx, lists, buf);
        rest
    } else {
        let [sel, rest] = Layout::vertical([Constraint::Length(1), Constraint::Min(0)]).areas(body);
        bars::selector_line(&ctx, sel, buf);
        rest
    };
    let [screen, metrics] =
        Layout::horizontal([Constraint::Min(0), Constraint::Length(METRICS_WIDTH)]).areas(main);
    metrics::panel(&ctx, metrics, buf);
    match (app.study(), app.results.as_ref()) {
        (Some(_), Some(r)) => match (app.ui.screen, &r.looped) {
            (Screen::FinalState, _) => final_state::render(&ctx, r, screen, buf),
            (Screen::Seek, Some(l)) => seek::render(&ctx, r, l, screen, buf),
            (Screen::Sweep, Some(l)) => sweep::render(&ctx, r, l, screen, buf),
            (Screen::Frequency, Some(l)) => frequency::render(&ctx, r, l, screen, buf),
            (Screen::PoleZero, Some(l)) => polezero::render(&ctx, r, l, screen, buf),
            (Screen::Population, Some(_)) => population::render(&ctx, r, screen, buf),
            (Screen::Design, Some(_)) => design::render(&ctx, r, screen, buf),
            (Screen::Adapt, Some(_)) => adapt::render(&ctx, r, screen, buf),
            (_, None) => no_loop(&ctx, screen, buf),
        },
        _ => load_error(&ctx, screen, buf),
    }
    match app.ui.overlay {
        Overlay::Help => help::overlay(&ctx, area, buf, false),
        Overlay::Terms => help::overlay(&ctx, area, buf, true),
        Overlay::Log => help::log(&ctx, area, buf),
        Overlay::Knobs => knobs::overlay(&ctx, area, buf),
        Overlay::None => {}
    }
    if app.ui.ascii {
        ascii_only(area, buf);
    }
}

/// The ASCII guarantee: text from preset files may hold any character; in ASCII mode a
/// cell that is not 7-bit ASCII becomes the first character of its ASCII spelling
/// ([`crate::report::ascii_fold`]), `?` for what has none.
fn ascii_only(area: Rect, buf: &mut Buffer) {
    for y in area.y..area.y + area.height {
        for x in area.x..area.x + area.width {
            let cell = &mut buf[(x, y)];
            if !cell.symbol().is_ascii() {
                // One cell, one character: the first of its ASCII spelling (`≥` → `>`).
                let folded = crate::report::ascii_fold(cell.symbol());
                let mut one = [0u8; 4];
                let c = folded.chars().next().unwrap_or('?');
                cell.set_symbol(c.encode_utf8(&mut one));
            }
        }
    }
}

fn too_small(ctx: &Ctx<'_>, area: Rect, buf: &mut Buffer) {
    let msg = format!(
        "terminal too small: {}x{}, the bench needs {MIN_WIDTH}x{MIN_HEIGHT}",
        area.width, area.height
    );
    let p = Paragraph::new(msg)
        .style(ctx.theme.error())
        .wrap(Wrap { trim: true });
    p.render(area, buf);
}

/// Screens 1–7 on a bench without a loop: what there is instead, and where its seeks are.
fn no_loop(ctx: &Ctx<'_>, area: Rect, buf: &mut Buffer) {
    let msg = "This bench has no loop: it runs its seeks feedforward alone (feedback: false) \
               and names no compensator, so there is no closed loop to seek through, sweep, \
               analyse in frequency or in the z-plane, or design and learn on (screens 1-7).\n\n\
               Its seeks are on screen 8 (press 8): the final-state inputs and PI's plant \
               inverse, each driving the plant alone, judged on its continuous output. \
               To compare with a loop, add a compensator to the bench file.";
    Paragraph::new(msg)
        .wrap(Wrap { trim: true })
        .block(ctx.block("no loop"))
        .render(area, buf);
}

fn load_error(ctx: &Ctx<'_>, area: Rect, buf: &mut Buffer) {
    let msg = match ctx
        .app
        .presets
        .get(ctx.app.selection.preset)
        .map(|p| &p.study)
    {
        Some(Err(e)) => format!("This preset does not load:\n\n{e}"),
        _ => "Nothing to show.".to_string(),
    };
    let block = ctx.block("error");
    Paragraph::new(msg)
        .style(ctx.theme.error())
        .wrap(Wrap { trim: false })
        .block(block)
        .render(area, buf);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tui::app::PresetEntry;

    fn top_row(block: Block<'_>, width: u16) -> String {
        let area = Rect::new(0, 0, width, 3);
        let mut buf = Buffer::empty(area);
        block.render(area, &mut buf);
        (0..width)
            .map(|x| buf[(x, 0)].symbol().to_string())
            .collect()
    }

    /// A panel's title that does not fit its border is cut with the ellipsis, the
    /// border's corner kept; one that fits is drawn whole.
    #[test]
    fn a_cut_title_says_so() {
        for ascii in [true, false] {
            let presets = crate::preset::builtin()
                .into_iter()
                .take(1)
                .map(PresetEntry::load)
                .collect();
            let app = App::new(presets, ascii, false);
            let ctx = Ctx {
                app: &app,
                theme: Theme { color: false },
            };
            let mark = if ascii { "~" } else { "…" };
            let long = "a title far longer than the panel it names";
            let row = top_row(ctx.panel(long, 20), 20);
            assert_eq!(row.chars().count(), 20, "{row}");
            assert!(
                row.ends_with(&format!("{mark}{}", if ascii { "+" } else { "┐" })),
                "{row}"
            );
            assert!(row.contains("a title far long"), "{row}");
            let row = top_row(ctx.panel("short", 20), 20);
            assert!(row.contains("short") && !row.contains(mark), "{row}");
        }
    }
}
