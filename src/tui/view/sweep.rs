//! Screen 2: `ta` against `td` for PI and CLI with the ideal `ta = td` line, as in the
//! paper's Figs. 6, 8 and 11; each minimum marked, the current `td` highlighted.

use ratatui::{
    buffer::Buffer,
    layout::{Constraint, Layout, Rect},
    text::{Line, Span},
    widgets::{Paragraph, Widget},
};

use super::{Ctx, ta_text, trim_float};
use crate::{
    inverse::Arch,
    tui::{
        results::{Looped, Results},
        theme::{CURSOR_GLYPH, YD_GLYPH},
        widgets::plot::{Axis, Plot, Series},
    },
};

/// Rows of the td cursor's readout (two borders, one line).
const READOUT_ROWS: u16 = 3;

pub(super) fn render(ctx: &Ctx<'_>, r: &Results, l: &Looped, area: Rect, buf: &mut Buffer) {
    let [area, cursor] =
        Layout::vertical([Constraint::Min(0), Constraint::Length(READOUT_ROWS)]).areas(area);
    readout(ctx, r, l, cursor, buf);
    let app = ctx.app;
    let th = ctx.theme;
    let unit = r.study.time_unit();
    let Some(cs) = l.analysis.sweep.cases.get(app.selection.case) else {
        return;
    };
    let of = l.analysis.sweep.of.key();
    let title = title(ctx, of, &cs.case);
    let block = ctx.panel(title, area.width);
    let inner = block.inner(area);
    block.render(area, buf);
    let values = &l.analysis.sweep.values;
    let (xmin, xmax) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if xmax <= xmin || !xmax.is_finite() {
        return;
    }
    let ymax = cs
        .arch
        .values()
        .flat_map(|a| a.ta.iter().filter_map(|t| t.normalized(unit)))
        .fold(xmax, f64::max)
        * 1.05;
    let mut series = vec![Series::line(
        vec![(0.0, 0.0), (xmax, xmax)],
        th.reference(),
        YD_GLYPH,
    )];
    let mut marks = Vec::new();
    for arch in app.ui.view.shown() {
        let (g, s) = th.arch(arch);
        let a = &cs.arch[arch];
        series.extend(settled_runs(values, &a.ta, unit, s, g));
        if let Some(min) = &a.minimum {
            let pts = min
                .at
                .iter()
                .map(|&v| (v, min.samples as f64 / unit))
                .collect();
            marks.push(Series::glyphs(pts, s, min_glyph(arch)));
        }
    }
    if let Some(td) = app.sweep_value() {
        series.push(Series::line(
            vec![(td, 0.0), (td, ymax)],
            th.cursor(),
            CURSOR_GLYPH,
        ));
    }
    series.extend(marks);
    let plot = Plot {
        x: Axis::linear(xmin.min(0.0), xmax, 5, |v| {
            trim_float((v * 100.0).round() / 100.0)
        }),
        y: Axis::linear(0.0, ymax, 4, |v| trim_float((v * 10.0).round() / 10.0)),
        series,
        markers: app.ui.markers,
        ascii: app.ui.ascii,
        axis_style: th.axis(),
    };
    (&plot).render(inner, buf);
}

/// The td cursor's readout: `ta` of both architectures at the current sweep value.
fn readout(ctx: &Ctx<'_>, r: &Results, l: &Looped, area: Rect, buf: &mut Buffer) {
    let app = ctx.app;
    let block = ctx.panel(
        format!(
            "cursor {} PgUp/PgDn, Enter: seek  ta [units (smp)]",
            ctx.sym("←→", "<>")
        ),
        area.width,
    );
    let inner = block.inner(area);
    block.render(area, buf);
    let (Some(cs), Some(v)) = (
        l.analysis.sweep.cases.get(app.selection.case),
        app.sweep_value(),
    ) else {
        return;
    };
    let unit = r.study.time_unit();
    let mut spans = vec![Span::styled(
        format!("{} {}: ", l.analysis.sweep.of.key(), trim_float(v)),
        ctx.theme.cursor(),
    )];
    for a in Arch::ALL {
        let t = cs.arch[a].ta.get(app.selection.sweep_index).copied();
        if let Some(t) = t {
            spans.push(Span::styled(
                format!(" {} {} ", a.name(), ta_text(t, unit)),
                ctx.theme.arch(a).1,
            ));
        }
    }
    Paragraph::new(ctx.clip(vec![Line::from(spans)], inner.width)).render(inner, buf);
}

/// The title: what is plotted and a legend of exactly what is drawn.
fn title(ctx: &Ctx<'_>, of: &str, case: &str) -> Line<'static> {
    let (app, th) = (ctx.app, ctx.theme);
    let mut title = vec![Span::styled(
        format!("ta against {of}, {case} "),
        th.title(),
    )];
    for a in app.ui.view.shown() {
        let (g, s) = th.arch(a);
        title.push(Span::styled(format!(" {g} {}", a.name()), s));
    }
    title.push(Span::styled(
        format!(" {YD_GLYPH} ta = {of}"),
        th.reference(),
    ));
    let mins: String = app.ui.view.shown().map(min_glyph).collect();
    title.push(Span::styled(format!(" {mins} min"), th.text()));
    title.push(Span::styled(
        format!(" {CURSOR_GLYPH} current"),
        th.cursor(),
    ));
    Line::from(title)
}

/// The glyph marking an architecture's minimum.
fn min_glyph(arch: Arch) -> char {
    match arch {
        Arch::Pi => 'P',
        Arch::Cli => 'C',
    }
}

/// `ta` against the sweep value as lines, broken where a seek never settles.
fn settled_runs(
    values: &[f64],
    ta: &[crate::seek::SettleTime],
    unit: f64,
    style: ratatui::style::Style,
    glyph: char,
) -> Vec<Series> {
    let mut out = Vec::new();
    let mut run: Vec<(f64, f64)> = Vec::new();
    for (v, t) in values.iter().zip(ta) {
        match t.normalized(unit) {
            Some(ta) => run.push((*v, ta)),
            None if !run.is_empty() => {
                out.push(Series::line(std::mem::take(&mut run), style, glyph));
            }
            None => {}
        }
    }
    if !run.is_empty() {
        out.push(Series::line(run, style, glyph));
    }
    out
}
