//! The bars around the screen: the header (screens, sweep value, band, method, running
//! jobs), the hint or status line, and the preset and case lists (a column when wide, a
//! one-line selector at 80 columns).

use ratatui::{
    buffer::Buffer,
    layout::{Constraint, Layout, Rect},
    text::{Line, Span},
    widgets::Widget,
};

use super::{Ctx, WIDE, trim_float};
use crate::tui::app::{Focus, Screen};

/// How the screen tabs are named: in full, short, or by number with only the screen on
/// view named — the widest that leaves the status fields room.
#[derive(Clone, Copy)]
enum Tabs {
    Full,
    Short,
    Numbers,
}

fn tab_spans(ctx: &Ctx<'_>, tabs: Tabs) -> Vec<Span<'static>> {
    let app = ctx.app;
    Screen::ALL
        .iter()
        .map(|&s| {
            let on = s == app.ui.screen;
            let style = if on {
                ctx.theme.selected()
            } else {
                ctx.theme.dim()
            };
            let title = match tabs {
                Tabs::Full => s.title(),
                Tabs::Short => s.short_title(),
                Tabs::Numbers if on => s.short_title(),
                Tabs::Numbers => &s.short_title()[..1],
            };
            Span::styled(format!(" {title} "), style)
        })
        .collect()
}

pub(super) fn header_line(ctx: &Ctx<'_>, area: Rect, buf: &mut Buffer) {
    let app = ctx.app;
    let mut status: Vec<Span<'static>> = Vec::new();
    if let Some(td) = app.sweep_value() {
        let of = app
            .results
            .as_ref()
            .map_or("td", |r| r.study.sweep_of().key());
        let pm = ctx.sym("±", "+/-");
        let pct = trim_float(100.0 * app.band().unwrap_or(0.0));
        // In the units the bench gave it: output units with the fraction beside.
        let band = match app.study() {
            Some(s) if s.band_is_absolute() => {
                format!("{pm}{} ({pct}%)", super::sig_trim(s.band_width()))
            }
            _ => format!("{pm}{pct}%"),
        };
        status.push(Span::raw(format!(
            "  {of} {td:.2}  band {band}  {}",
            app.ui.view.name(),
        )));
        if let Some(r) = &app.results {
            status.push(Span::styled(
                format!("  {}", r.study.design().method_label()),
                ctx.theme.dim(),
            ));
        }
    }
    let width = usize::from(area.width);
    let head = Span::styled("seekbench ", ctx.theme.title());
    let needs = |tabs: &[Span<'_>]| {
        head.width()
            + tabs.iter().map(Span::width).sum::<usize>()
            + status.iter().map(Span::width).sum::<usize>()
    };
    let tabs = [Tabs::Full, Tabs::Short, Tabs::Numbers]
        .into_iter()
        .map(|t| tab_spans(ctx, t))
        .find(|t| needs(t) <= width)
        .unwrap_or_else(|| tab_spans(ctx, Tabs::Numbers));
    // Still too wide (an absolute band names its fraction too): the method label, which
    // the metrics panel repeats, goes first.
    if needs(&tabs) > width && status.len() > 1 {
        status.pop();
    }
    let mut spans = vec![head];
    spans.extend(tabs);
    spans.extend(status);
    // The marker set only where it fits whole (a header cut mid-word reads wrong).
    let used: usize = spans.iter().map(Span::width).sum();
    let markers = format!("  markers {}", app.ui.markers.name());
    if app.sweep_value().is_some() && area.width >= WIDE && used + markers.chars().count() <= width
    {
        spans.push(Span::styled(markers, ctx.theme.dim()));
    }
    if let Some(j) = app.describe_jobs() {
        spans.push(Span::styled(format!("  [{j}]"), ctx.theme.key()));
    }
    Line::from(spans).render(area, buf);
}

pub(super) fn hint_line(ctx: &Ctx<'_>, area: Rect, buf: &mut Buffer) {
    let line = if let Some(p) = &ctx.app.prompt {
        // The end of a long path stays in view.
        let room = usize::from(area.width).saturating_sub(48).max(8);
        let text = crate::report::printable(&p.text).into_owned();
        let n = text.chars().count();
        let shown: String = if n > room {
            text.chars().skip(n - room).collect()
        } else {
            text
        };
        let (label, enter) = match p.purpose {
            crate::tui::modes::PromptFor::Open => (" open preset file: ".to_string(), "opens"),
            crate::tui::modes::PromptFor::KnobValue => (
                format!(
                    " {} = ",
                    ctx.app
                        .knobs
                        .as_ref()
                        .and_then(|k| k.knobs.get(k.selected))
                        .map_or("value", |k| k.name.as_str())
                ),
                "sets it",
            ),
        };
        Line::from(vec![
            Span::styled(label, ctx.theme.key()),
            Span::raw(shown),
            Span::styled("_", ctx.theme.cursor()),
            Span::styled(
                if n >= crate::limits::MAX_PROMPT_CHARS {
                    // Keys past the limit are dropped: say so where the user looks.
                    format!(
                        "   full: at most {} characters; Enter {enter}, Esc cancels",
                        crate::limits::MAX_PROMPT_CHARS
                    )
                } else {
                    format!("   Enter {enter}, Esc cancels")
                },
                ctx.theme.dim(),
            ),
        ])
    } else if let Some(s) = &ctx.app.status {
        Line::from(vec![
            Span::styled(" > ", ctx.theme.key()),
            Span::raw({
                let s = crate::report::printable(s).into_owned();
                if ctx.app.ui.ascii {
                    crate::report::ascii_fold(&s)
                } else {
                    s
                }
            }),
        ])
    } else {
        let step = ctx.sym("←→", "<>");
        let looped = [
            ("q", "quit"),
            ("?", "help"),
            ("1-8", "screen"),
            ("a", "PI/CLI"),
            ("[]", "td"),
            ("{}", "band"),
            ("Spc", "play"),
            (step, "step"),
            ("e", "export"),
            ("m", "markers"),
        ];
        // A bench without a loop has its seeks on screen 8 alone.
        let alone = [
            ("q", "quit"),
            ("?", "help"),
            ("8", "its seeks (no loop)"),
            ("{}", "band"),
            ("e", "export (8)"),
            ("o", "open"),
        ];
        let keys: &[(&str, &str)] = if ctx.app.results.as_ref().is_some_and(|r| r.looped.is_none())
        {
            &alone
        } else {
            &looped
        };
        let mut spans = Vec::new();
        let mut used = 0;
        for &(k, what) in keys {
            used += k.chars().count() + what.chars().count() + 2;
            if used > area.width as usize {
                break;
            }
            spans.push(Span::styled(format!(" {k}"), ctx.theme.key()));
            spans.push(Span::styled(format!(" {what}"), ctx.theme.dim()));
        }
        Line::from(spans)
    };
    line.render(area, buf);
}

/// The cases shown: the results' (population members opened as cases included).
fn case_names(ctx: &Ctx<'_>) -> Vec<String> {
    let Some(study) = ctx.app.study().or_else(|| ctx.app.preset_study()) else {
        return Vec::new();
    };
    let cases = study.cases();
    cases
        .iter()
        .map(|c| crate::report::printable(&c.name).into_owned())
        .collect()
}

fn case_name(ctx: &Ctx<'_>) -> String {
    case_names(ctx)
        .get(ctx.app.selection.case)
        .cloned()
        .unwrap_or_else(|| "-".to_string())
}

pub(super) fn selector_line(ctx: &Ctx<'_>, area: Rect, buf: &mut Buffer) {
    let app = ctx.app;
    let (l, r) = (ctx.sym("◂", "<"), ctx.sym("▸", ">"));
    let mut preset = app
        .presets
        .get(app.selection.preset)
        .map_or_else(String::new, crate::tui::app::PresetEntry::label);
    // Leave room for the case name on one line.
    let room = (area.width as usize)
        .saturating_sub(30 + case_name(ctx).chars().count())
        .max(12);
    if preset.chars().count() > room {
        preset = preset.chars().take(room - 1).collect::<String>() + ctx.sym("…", "~");
    }
    let style = |f: Focus| {
        if app.ui.focus == f {
            ctx.theme.selected()
        } else {
            ctx.theme.text()
        }
    };
    let line = Line::from(vec![
        Span::styled(" preset ", ctx.theme.dim()),
        Span::styled(format!("{l} {preset} {r}"), style(Focus::Presets)),
        Span::styled(
            format!(" {}/{}", app.selection.preset + 1, app.presets.len()),
            ctx.theme.dim(),
        ),
        Span::styled("  case ", ctx.theme.dim()),
        Span::styled(format!("{l} {} {r}", case_name(ctx)), style(Focus::Cases)),
    ]);
    line.render(area, buf);
}

pub(super) fn preset_lists(ctx: &Ctx<'_>, area: Rect, buf: &mut Buffer) {
    let app = ctx.app;
    let cases = case_names(ctx);
    let want = u16::try_from(cases.len() + 2)
        .unwrap_or(u16::MAX)
        .min(area.height / 2);
    let [top, bottom] =
        Layout::vertical([Constraint::Min(0), Constraint::Length(want.max(3))]).areas(area);
    let marker = |f: Focus| {
        if app.ui.focus == f {
            ctx.sym("▶ ", "> ")
        } else {
            "  "
        }
    };
    // Cut each name to the column and keep its tag, so every row stays told apart.
    let width = usize::from(top.width.saturating_sub(2));
    let labels: Vec<String> = app
        .presets
        .iter()
        .map(|p| {
            let (name, tag) = p.name_and_tag();
            let room = width.saturating_sub(tag.chars().count());
            if name.chars().count() > room {
                let cut: String = name.chars().take(room.saturating_sub(1)).collect();
                format!("{cut}{}{tag}", ctx.sym("…", "~"))
            } else {
                format!("{name}{tag}")
            }
        })
        .collect();
    list(
        ctx,
        top,
        buf,
        &format!("{}Presets", marker(Focus::Presets)),
        &labels,
        app.selection.preset,
    );
    list(
        ctx,
        bottom,
        buf,
        &format!("{}Cases", marker(Focus::Cases)),
        &cases,
        app.selection.case,
    );
}

fn list(
    ctx: &Ctx<'_>,
    area: Rect,
    buf: &mut Buffer,
    title: &str,
    items: &[String],
    selected: usize,
) {
    let block = ctx.panel(title.to_string(), area.width);
    let inner = block.inner(area);
    block.render(area, buf);
    let rows = inner.height as usize;
    let first = selected.saturating_sub(rows.saturating_sub(1));
    for (row, (i, item)) in items.iter().enumerate().skip(first).take(rows).enumerate() {
        let style = if i == selected {
            ctx.theme.selected()
        } else {
            ctx.theme.text()
        };
        let y = inner.y + u16::try_from(row).unwrap_or(0);
        buf.set_stringn(
            inner.x,
            y,
            format!("{item:<w$}", w = inner.width as usize),
            inner.width as usize,
            style,
        );
    }
}
