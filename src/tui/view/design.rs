//! Screen 6: the robust design. The Pareto front of the objective (p95, mean or worst
//! `ta` over the members) against the largest peak `|u|` for PI and CLI, the optimum of
//! each marked, and beneath it the optimum, the best bang-bang (the paper's profile) and
//! the best of every other profile family.
//!
//! ```text
//! +- Pareto: p95 ta [units] against peak |u| -- PI * CLI + (optimum O) ------+
//! | 5 |+                                                                      |
//! |   | ++**                                                                 |
//! |   |      ****O                                                           |
//! +--------------------------------------------------------------------------+
//! +- p95 ta over 1000 population members, ZPETC, no actuator limit ---------+
//! | PI  optimum    bang-bang * EI 5000 Hz ζ 0.1  td 1   4.75 (19)  |u| 59.0  |
//! +--------------------------------------------------------------------------+
//! ```

use ratatui::{
    buffer::Buffer,
    layout::{Constraint, Layout, Rect},
    text::{Line, Span},
    widgets::{Paragraph, Widget, Wrap},
};

use super::{Ctx, trim_float};
use crate::{
    robust::{ArchDesign, DesignPoint, RobustDesign},
    tui::{
        results::{Results, Work},
        widgets::plot::{Axis, Plot, Series},
    },
};

/// The glyph of each architecture's optimum.
const OPTIMUM_GLYPH: char = 'O';

pub(super) fn render(ctx: &Ctx<'_>, r: &Results, area: Rect, buf: &mut Buffer) {
    let Some(d) = r.design.done() else {
        waiting(ctx, r, area, buf);
        return;
    };
    let unit = r.study.time_unit();
    // The table's inner width (the panel's borders off).
    let mut lines = table(ctx, r, d, unit, usize::from(area.width.saturating_sub(2)));
    let rows = (lines.len() as u16 + 2).min(area.height / 2);
    let [plot, list] = Layout::vertical([Constraint::Min(0), Constraint::Length(rows)]).areas(area);
    // What does not fit is counted on the last row, with where to see it.
    let fits = usize::from(list.height.saturating_sub(2));
    if lines.len() > fits && fits > 0 {
        let more = lines.len() - (fits - 1);
        lines.truncate(fits - 1);
        lines.push(Line::from(Span::styled(
            format!("+{more} more rows (a: one arch; --batch --design)"),
            ctx.theme.dim(),
        )));
    }
    pareto(ctx, d, unit, plot, buf);
    let limit = d
        .actuator_limit
        .map_or("no actuator limit".to_string(), |l| {
            format!("peak |u| at most {}", trim_float(l))
        });
    let limit = match d.slew_limit {
        Some(l) => format!("{limit}, |Δu| at most {}", trim_float(l)),
        None => limit,
    };
    // A search that went past the sweep's end says how far.
    let extended = d.extended.last().map_or(String::new(), |v| {
        format!(
            ", swept on to {} {}",
            r.study.sweep_of().key(),
            trim_float(*v)
        )
    });
    // Early in the title: the panel is narrow beside the plot.
    let between = d.between.as_ref().map_or(String::new(), |b| {
        format!(" between the samples ({}/smp)", b.per_sample)
    });
    let title = format!(
        "{} ta{between} over {} {} members, {}, {limit}{extended}",
        d.objective.name(),
        d.members,
        if d.over_population {
            "population"
        } else {
            "case"
        },
        r.study.design().method_label(),
    );
    Paragraph::new(ctx.clip(lines, list.width.saturating_sub(2)))
        .block(ctx.panel(title, list.width))
        .render(list, buf);
}

/// Why there is no design yet.
fn waiting(ctx: &Ctx<'_>, r: &Results, area: Rect, buf: &mut Buffer) {
    let msg = if let Work::Running(job) = &r.design {
        let space = r.study.design_space();
        let passes = crate::robust::RobustSearch::new(&r.study).passes();
        let (methods, done) = match space.final_state.len() {
            0 => (String::new(), format!("{} members done so far", job.done())),
            n => (
                format!(" and {n} final-state methods"),
                format!(
                    "{} of {} member runs done so far (the profiles, then the final-state inputs)",
                    job.done(),
                    job.total
                ),
            ),
        };
        format!(
            "Designing over {} members × {} profiles{methods} × {} sweep values on all \
             cores; {done}. The bench stays live; switching preset, band or method cancels \
             the run.",
            job.total / passes.max(1),
            space.profiles.len(),
            r.study.sweep_values().len(),
        )
    } else if let Some(why) = r.design.refused() {
        format!("The design was not run: {why}.")
    } else {
        "The design has not run (see the status line).".to_string()
    };
    Paragraph::new(msg)
        .wrap(Wrap { trim: false })
        .block(ctx.block("design"))
        .render(area, buf);
}

/// The objective of a point in normalized units.
fn units(p: &DesignPoint, unit: f64) -> Option<f64> {
    p.objective.map(|o| o / unit)
}

/// The Pareto fronts of the architectures on view, each optimum marked.
fn pareto(ctx: &Ctx<'_>, d: &RobustDesign, unit: f64, area: Rect, buf: &mut Buffer) {
    let (app, th) = (ctx.app, ctx.theme);
    let mut title = vec![Span::styled(
        format!(
            "Pareto: {} ta [units] against peak |u| ",
            d.objective.name()
        ),
        th.text(),
    )];
    let mut series = Vec::new();
    let mut marks = Vec::new();
    let (mut x_max, mut y_max) = (0.0_f64, 0.0_f64);
    for arch in app.ui.view.shown() {
        let (g, s) = th.arch(arch);
        let a: &ArchDesign = &d.arch[arch];
        let pts: Vec<(f64, f64)> = a
            .pareto
            .iter()
            .filter_map(|&i| units(&a.points[i], unit).map(|y| (a.points[i].peak_u, y)))
            .collect();
        for &(x, y) in &pts {
            x_max = x_max.max(x);
            y_max = y_max.max(y);
        }
        title.push(Span::styled(format!("{} {g} ", arch.name()), s));
        series.push(Series::line(pts, s, g));
        if let Some(best) = a.best()
            && let Some(y) = units(best, unit)
        {
            marks.push(Series::glyphs(vec![(best.peak_u, y)], s, OPTIMUM_GLYPH));
        }
    }
    title.push(Span::styled(format!("(optimum {OPTIMUM_GLYPH})"), th.dim()));
    let block = ctx.panel(Line::from(title), area.width);
    let inner = block.inner(area);
    block.render(area, buf);
    if !(x_max > 0.0 && y_max > 0.0 && x_max.is_finite()) {
        return;
    }
    series.extend(marks);
    let plot = Plot {
        // Peak |u| in significant digits: the NSS preset's are a few thousandths.
        x: Axis::nice(0.0, x_max * 1.05, 5, super::sig_trim),
        y: Axis::nice(0.0, y_max * 1.1, 4, |v| {
            trim_float((v * 100.0).round() / 100.0)
        }),
        series,
        markers: app.ui.markers,
        ascii: app.ui.ascii,
        axis_style: th.axis(),
    };
    (&plot).render(inner, buf);
}

/// The optimum and bang-bang of each architecture on view, then the best of each other
/// family.
/// The profile column gets what is left of `width` after the others; a name too long
/// for it is given in a shorter form ([`crate::seek::Profile::names`]).
fn table(
    ctx: &Ctx<'_>,
    r: &Results,
    d: &RobustDesign,
    unit: f64,
    width: usize,
) -> Vec<Line<'static>> {
    let th = ctx.theme;
    let of = r.study.sweep_of().key();
    let mut lines = vec![Line::from(Span::styled(
        format!(
            "{:<4}{:<10}{of:<6}{:<11}{:<9}{}profile",
            "",
            "",
            format!("{} ta", d.objective.name()),
            "peak |u|",
            if d.slew_limit.is_some() {
                format!("{:<9}", "|Δu|")
            } else {
                String::new()
            }
        ),
        th.dim(),
    ))];
    // The optimum and bang-bang of every architecture on view first, then the other
    // families: a short panel shows both architectures' answers.
    let mut others = Vec::new();
    for arch in ctx.app.ui.view.shown() {
        let a = &d.arch[arch];
        let style = th.arch(arch).1;
        let row = |label: &str, p: &DesignPoint| {
            let obj = match p.objective {
                Some(o) => format!(
                    "{} ({})",
                    trim_float((o / unit * 100.0).round() / 100.0),
                    trim_float(o)
                ),
                None => "not settled".into(),
            };
            let limit = if p.within_limit { "" } else { " over limit" };
            let columns = format!(
                "{label:<10}{:<6}{obj:<11}{:<9}{}",
                trim_float(p.value),
                super::sig_trim(p.peak_u),
                p.peak_du
                    .map_or(String::new(), |du| format!("{:<9}", super::sig_trim(du)))
            );
            let room = width.saturating_sub(4 + columns.chars().count() + limit.len());
            let names = p.names();
            let name = names
                .iter()
                .find(|n| n.chars().count() <= room)
                .unwrap_or(&names[2]);
            Line::from(vec![
                Span::styled(format!("{:<4}", arch.name()), style),
                Span::styled(
                    format!("{columns}{}{limit}", crate::report::printable(name)),
                    th.text(),
                ),
            ])
        };
        match a.best() {
            Some(p) => lines.push(row("optimum", p)),
            None => lines.push(Line::from(Span::styled(
                format!("{:<4}no point settles within the limit", arch.name()),
                style,
            ))),
        }
        if let Some(p) = a.bang_bang() {
            lines.push(row("bang-bang", p));
        }
        for &i in a.families.iter().skip(1) {
            let p = &a.points[i];
            if Some(p) != a.bang_bang() {
                others.push(row("runner-up", p));
            }
        }
    }
    lines.extend(others);
    lines
}
