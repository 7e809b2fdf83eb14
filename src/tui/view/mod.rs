//! Views: pure functions of the [`App`] state, one per screen region.
//!
//! ```text
//! wide (≥ 110 columns)                          80 × 24
//! +- header: screens, td, band, view -------+   +- header ----------------------------+
//! | presets | main screen        | metrics  |   | preset < … >   case < … >          |
//! | cases   |                    |          |   | main screen             | metrics   |
//! +- hints / status ------------------------+   +- hints / status --------------------+
//! ```

mod frequency;
mod polezero;
mod population;
mod seek;
mod sweep;

use ratatui::{
    Frame,
    buffer::Buffer,
    layout::{Constraint, Layout, Rect},
    symbols::border,
    text::{Line, Span},
    widgets::{Block, Borders, Clear, Paragraph, Widget, Wrap},
};

use super::{
    app::{App, Focus, Overlay, Screen},
    keymap::KEYMAP,
    theme::Theme,
};
use crate::inverse::Arch;

/// The smallest terminal the bench draws in.
pub const MIN_WIDTH: u16 = 80;
/// The smallest terminal height the bench draws in.
pub const MIN_HEIGHT: u16 = 24;
/// Width from which the preset and case lists get a column of their own.
pub const WIDE: u16 = 110;
/// Width of the list column.
pub const LIST_WIDTH: u16 = 26;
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

    /// `↑`-style arrow, or its ASCII spelling.
    pub fn sym(&self, unicode: &'static str, ascii: &'static str) -> &'static str {
        if self.app.ui.ascii { ascii } else { unicode }
    }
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
    header_line(&ctx, header, buf);
    hint_line(&ctx, hints, buf);
    let main = if area.width >= WIDE {
        let [lists, rest] =
            Layout::horizontal([Constraint::Length(LIST_WIDTH), Constraint::Min(0)]).areas(body);
        preset_lists(&ctx, lists, buf);
        rest
    } else {
        let [sel, rest] = Layout::vertical([Constraint::Length(1), Constraint::Min(0)]).areas(body);
        selector_line(&ctx, sel, buf);
        rest
    };
    let [screen, metrics] =
        Layout::horizontal([Constraint::Min(0), Constraint::Length(METRICS_WIDTH)]).areas(main);
    metrics_panel(&ctx, metrics, buf);
    match (app.study(), app.results.as_ref()) {
        (Some(_), Some(r)) => match app.ui.screen {
            Screen::Seek => seek::render(&ctx, r, screen, buf),
            Screen::Sweep => sweep::render(&ctx, r, screen, buf),
            Screen::Frequency => frequency::render(&ctx, r, screen, buf),
            Screen::PoleZero => polezero::render(&ctx, r, screen, buf),
            Screen::Population => population::render(&ctx, r, screen, buf),
        },
        _ => load_error(&ctx, screen, buf),
    }
    if app.ui.overlay == Overlay::Help {
        help_overlay(&ctx, area, buf);
    }
    if app.ui.ascii {
        ascii_only(area, buf);
    }
}

/// The ASCII guarantee: text from preset files may hold any character; in ASCII mode a
/// cell that is not 7-bit ASCII becomes `?`.
fn ascii_only(area: Rect, buf: &mut Buffer) {
    for y in area.y..area.y + area.height {
        for x in area.x..area.x + area.width {
            let cell = &mut buf[(x, y)];
            if !cell.symbol().is_ascii() {
                cell.set_symbol("?");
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

fn header_line(ctx: &Ctx<'_>, area: Rect, buf: &mut Buffer) {
    let app = ctx.app;
    let mut spans = vec![Span::styled("seekbench ", ctx.theme.title())];
    for s in Screen::ALL {
        let style = if s == app.ui.screen {
            ctx.theme.selected()
        } else {
            ctx.theme.dim()
        };
        let title = if area.width >= WIDE {
            s.title()
        } else {
            s.short_title()
        };
        spans.push(Span::styled(format!(" {title} "), style));
    }
    if let Some(td) = app.sweep_value() {
        let of = app
            .results
            .as_ref()
            .map_or("td", |r| r.study.sweep_of().key());
        spans.push(Span::raw(format!(
            "  {of} {td:.2}  band {}{}%  {}",
            ctx.sym("±", "+/-"),
            trim_float(100.0 * app.band().unwrap_or(0.0)),
            app.ui.view.name(),
        )));
        if let Some(r) = &app.results {
            spans.push(Span::styled(
                format!("  {}", r.study.design().inverse.method.name()),
                ctx.theme.dim(),
            ));
        }
        if area.width >= WIDE {
            spans.push(Span::styled(
                format!("  markers {}", app.ui.markers.name()),
                ctx.theme.dim(),
            ));
        }
    }
    Line::from(spans).render(area, buf);
}

fn hint_line(ctx: &Ctx<'_>, area: Rect, buf: &mut Buffer) {
    let line = if let Some(s) = &ctx.app.status {
        Line::from(vec![
            Span::styled(" > ", ctx.theme.key()),
            Span::raw(s.clone()),
        ])
    } else {
        let keys: [(&str, &str); 10] = [
            ("q", "quit"),
            ("?", "help"),
            ("1-5", "screen"),
            ("a", "PI/CLI"),
            ("[]", "td"),
            ("{}", "band"),
            ("Spc", "play"),
            (ctx.sym("←→", "<>"), "step"),
            ("e", "export"),
            ("m", "markers"),
        ];
        let mut spans = Vec::new();
        let mut used = 0;
        for (k, what) in keys {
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
    cases.iter().map(|c| c.name.clone()).collect()
}

fn case_name(ctx: &Ctx<'_>) -> String {
    case_names(ctx)
        .get(ctx.app.selection.case)
        .cloned()
        .unwrap_or_else(|| "-".to_string())
}

fn selector_line(ctx: &Ctx<'_>, area: Rect, buf: &mut Buffer) {
    let app = ctx.app;
    let (l, r) = (ctx.sym("◂", "<"), ctx.sym("▸", ">"));
    let mut preset = app
        .presets
        .get(app.selection.preset)
        .map_or_else(String::new, super::app::PresetEntry::label);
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

fn preset_lists(ctx: &Ctx<'_>, area: Rect, buf: &mut Buffer) {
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
    let labels: Vec<String> = app
        .presets
        .iter()
        .map(super::app::PresetEntry::label)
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
    let block = ctx.block(title.to_string());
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

/// A float without trailing zeros (`5`, `0.5`, `2.25`).
pub(super) fn trim_float(x: f64) -> String {
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// A settle time as `2.50 (10)`, or `not settled`.
pub(super) fn ta_text(t: crate::seek::SettleTime, unit: f64) -> String {
    match t.samples() {
        Some(k) => format!("{:.2} ({k})", k as f64 / unit),
        None => "not settled".to_string(),
    }
}

fn metrics_panel(ctx: &Ctx<'_>, area: Rect, buf: &mut Buffer) {
    let block = ctx.block("Metrics");
    let inner = block.inner(area);
    block.render(area, buf);
    let Some(r) = ctx.app.results.as_ref() else {
        return;
    };
    let app = ctx.app;
    let s = &r.study;
    let mut lines: Vec<Line> = Vec::new();
    let dim = ctx.theme.dim();
    let head = |t: &str| Line::styled(t.to_string(), ctx.theme.title());
    if let Some(td) = app.sweep_value() {
        let tm = r.seeks.pi.trajectory.duration;
        lines.push(Line::from(vec![
            Span::raw(format!("{} {td:.2}", s.sweep_of().key())),
            Span::styled(format!("  Tm {tm:.2} smp"), dim),
        ]));
    }
    lines.push(Line::styled(
        format!(
            "{} n {} d {} preview {}",
            s.design().inverse.method.name(),
            s.design().n(),
            s.design().d(),
            s.design().preview()
        ),
        dim,
    ));
    lines.push(head("ta at this td [units (smp)]"));
    for a in Arch::ALL {
        let style = if a == Arch::Pi {
            ctx.theme.pi()
        } else {
            ctx.theme.cli()
        };
        let seek = r.seek(a);
        lines.push(Line::from(vec![
            Span::styled(format!(" {:<4}", a.name()), style),
            Span::raw(ta_text(seek.settle, s.time_unit())),
        ]));
    }
    lines.push(head("overshoot | peak |u|"));
    for a in Arch::ALL {
        let style = if a == Arch::Pi {
            ctx.theme.pi()
        } else {
            ctx.theme.cli()
        };
        let m = r.seek(a).metrics;
        lines.push(Line::from(vec![
            Span::styled(format!(" {:<4}", a.name()), style),
            Span::raw(format!("{:>6.2} % | {}", m.overshoot_pct, sig(m.peak_u))),
        ]));
    }
    lines.push(Line::raw(format!(
        " peak |u_ff| {}",
        sig(r.seek(Arch::Pi).metrics.peak_u_ff)
    )));
    sweep_and_margins(ctx, r, &mut lines);
    Paragraph::new(lines).render(inner, buf);
}

/// The minimum of the sweep and the loop margins, for the metrics panel.
fn sweep_and_margins(ctx: &Ctx<'_>, r: &super::results::Results, lines: &mut Vec<Line<'static>>) {
    let app = ctx.app;
    let s = &r.study;
    let dim = ctx.theme.dim();
    let head = |t: &str| Line::styled(t.to_string(), ctx.theme.title());
    lines.push(head("min ta over the sweep"));
    if let Some(cs) = r.analysis.sweep.cases.get(app.selection.case) {
        for (arch, a) in cs.arch.iter() {
            let style = if arch == Arch::Pi {
                ctx.theme.pi()
            } else {
                ctx.theme.cli()
            };
            let txt = a.minimum.as_ref().map_or_else(
                || "not settled".to_string(),
                |m| {
                    let at: Vec<String> = m.at.iter().map(|v| trim_float(*v)).collect();
                    format!("{:.2} @ {}", m.samples as f64 / s.time_unit(), at.join(","))
                },
            );
            lines.push(Line::from(vec![
                Span::styled(format!(" {:<4}", arch.name()), style),
                Span::raw(txt),
            ]));
        }
        if cs.unstable {
            lines.push(Line::styled(" closed loop UNSTABLE", ctx.theme.error()));
        }
    }
    lines.push(head("loop margins"));
    if let Some(m) = r.analysis.margins.get(app.selection.case) {
        match m.phase_margin() {
            Some(pm) => lines.push(Line::raw(format!(
                " PM {:.1} deg @ {}",
                pm.margin,
                hz(pm.hz)
            ))),
            None => lines.push(Line::styled(" PM: no gain crossover", dim)),
        }
        match m.gain_margin() {
            Some(gm) => lines.push(Line::raw(format!(
                " GM {:.2} dB @ {}",
                gm.margin,
                hz(gm.hz)
            ))),
            None => lines.push(Line::styled(" GM: no phase crossover", dim)),
        }
    }
}

/// Four significant digits.
pub(super) fn sig(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x.abs() < 1e-12 {
        return "0".to_string();
    }
    if x.abs() < 1e-3 {
        return format!("{x:.2e}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 6) as usize;
    format!("{x:.digits$}")
}

/// A frequency as `600 Hz` or `2.53 kHz`.
pub(super) fn hz(f: f64) -> String {
    if f >= 1000.0 {
        format!("{:.3} kHz", f / 1000.0)
    } else {
        format!("{f:.1} Hz")
    }
}

fn help_overlay(ctx: &Ctx<'_>, area: Rect, buf: &mut Buffer) {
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
}
