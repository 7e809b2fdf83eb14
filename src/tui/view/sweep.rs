//! Screen 2: `ta` against `td` for PI and CLI with the ideal `ta = td` line, as in the
//! paper's Figs. 6, 8 and 11; each minimum marked, the current `td` highlighted.

use ratatui::{
    buffer::Buffer,
    layout::Rect,
    text::{Line, Span},
    widgets::Widget,
};

use super::{Ctx, trim_float};
use crate::{
    inverse::Arch,
    tui::{
        results::Results,
        theme::{CLI_GLYPH, CURSOR_GLYPH, PI_GLYPH, YD_GLYPH},
        widgets::plot::{Axis, Plot, Series},
    },
};

pub(super) fn render(ctx: &Ctx<'_>, r: &Results, area: Rect, buf: &mut Buffer) {
    let app = ctx.app;
    let th = ctx.theme;
    let unit = r.study.time_unit();
    let Some(cs) = r.analysis.sweep.cases.get(app.selection.case) else {
        return;
    };
    let of = r.analysis.sweep.of.key();
    let title = Line::from(vec![
        Span::styled(format!("ta against {of}, {} ", cs.case), th.title()),
        Span::styled(format!(" {PI_GLYPH} PI"), th.pi()),
        Span::styled(format!(" {CLI_GLYPH} CLI"), th.cli()),
        Span::styled(format!(" {YD_GLYPH} ta = {of}"), th.reference()),
        Span::styled(" P/C min", th.text()),
        Span::styled(format!(" {CURSOR_GLYPH} current"), th.cursor()),
    ]);
    let block = ctx.block(title);
    let inner = block.inner(area);
    block.render(area, buf);
    let (xmin, xmax) = r
        .analysis
        .sweep
        .values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if xmax <= xmin || !xmax.is_finite() {
        return;
    }
    let mut ymax = xmax;
    for a in cs.arch.values() {
        for t in &a.ta {
            if let Some(v) = t.normalized(unit) {
                ymax = ymax.max(v);
            }
        }
    }
    let ymax = ymax * 1.05;
    let mut series = vec![Series::line(
        vec![(0.0, 0.0), (xmax, xmax)],
        th.reference(),
        YD_GLYPH,
    )];
    let mut marks = Vec::new();
    for (arch, a) in cs.arch.iter() {
        if !app.ui.view.shows(arch) {
            continue;
        }
        let (g, s, m) = if arch == Arch::Pi {
            (PI_GLYPH, th.pi(), 'P')
        } else {
            (CLI_GLYPH, th.cli(), 'C')
        };
        // Gaps where a seek never settles.
        let mut run: Vec<(f64, f64)> = Vec::new();
        for (v, t) in r.analysis.sweep.values.iter().zip(&a.ta) {
            match t.normalized(unit) {
                Some(ta) => run.push((*v, ta)),
                None => {
                    if !run.is_empty() {
                        series.push(Series::line(std::mem::take(&mut run), s, g));
                    }
                }
            }
        }
        if !run.is_empty() {
            series.push(Series::line(run, s, g));
        }
        if let Some(min) = &a.minimum {
            let pts = min
                .at
                .iter()
                .map(|&v| (v, min.samples as f64 / unit))
                .collect();
            marks.push(Series::glyphs(pts, s, m));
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
