//! Screen 5: the population. Side-by-side histograms of each member's minimum `ta` for
//! PI and CLI, the median and 95th percentile marked, members that never settle in a bar
//! of their own; `w` opens the worst member in the seek screen. `n` turns them into a
//! scatter of each member's minimum `ta` against a drawn parameter; the arrows move a
//! member cursor through the members (in the order the plot draws them) and `Enter`
//! opens the one under it.
//!
//! ```text
//! +- PI  median 2.50  p95 4.75  worst 5.25 -+ +- CLI ... -+
//! |        #                                | |           |
//! |     #  #  #                             | |           |
//! |  #  #  #  #  #      #                   | |           |
//! | 2.25 2.50 …                 n/s         | |           |
//! +-----------------------------------------+ +-----------+
//! ```

use ratatui::{
    buffer::Buffer,
    layout::{Constraint, Layout, Rect},
    text::{Line, Span},
    widgets::{Paragraph, Widget, Wrap},
};

use super::{Ctx, ta_text};
use crate::tui::{
    theme::CURSOR_GLYPH,
    widgets::plot::{Axis, Plot, Series},
};
use crate::{
    inverse::Arch,
    population::{ArchStats, PopulationResult},
    seek::SettleTime,
    tui::results::{Results, Work},
};

pub(super) fn render(ctx: &Ctx<'_>, r: &Results, area: Rect, buf: &mut Buffer) {
    let Some(pop) = r.population.done().map(|p| &p.result) else {
        let msg = if let Work::Running(job) = &r.population {
            format!(
                "Running {} members × {} sweep values on all cores; {} done so far. The \
                 bench stays live; switching preset, band or method cancels the run.",
                job.total,
                r.study.sweep_values().len(),
                job.done()
            )
        } else if let Some(why) = r.population.refused() {
            format!("The population was not run: {why}.")
        } else if r.study.population().is_some() {
            "The population has not run (see the status line).".to_string()
        } else {
            "This preset declares no population. Add one to the preset, e.g.\n\n  population: (count: 1000, seed: 1,\n    draws: [ModeHz(mode: 0, hz: Uniform(lo: 40.0, hi: 140.0))]),".to_string()
        };
        Paragraph::new(msg)
            .wrap(Wrap { trim: false })
            .block(ctx.block("population"))
            .render(area, buf);
        return;
    };
    // The summary's five lines (six judged between the samples), and a row for each
    // that wraps at this width.
    // The summary's rows as they wrap at this width (word wrap can take a row more
    // than the characters need; one spare), borders included, at most half the screen.
    let lines = summary_lines(ctx, r, pop);
    let text_w = usize::from(area.width.saturating_sub(2)).max(1);
    let wrapped: usize = lines
        .iter()
        .map(|l| l.width().max(1).div_ceil(text_w))
        .sum();
    let info_rows = u16::try_from(wrapped + 3)
        .unwrap_or(u16::MAX)
        .min(area.height / 2);
    let [hist, info] =
        Layout::vertical([Constraint::Min(0), Constraint::Length(info_rows)]).areas(area);
    Paragraph::new(lines)
        .wrap(Wrap { trim: true })
        .block(ctx.block("population summary"))
        .render(info, buf);
    if ctx.app.ui.pop_plot > 0 {
        scatter(ctx, r, pop, usize::from(ctx.app.ui.pop_plot - 1), hist, buf);
        return;
    }
    let [left, right] =
        Layout::horizontal([Constraint::Ratio(1, 2), Constraint::Ratio(1, 2)]).areas(hist);
    let (lo, hi) = span(pop);
    // The same bins on both sides, sized for the narrower pane.
    let width = left.width.min(right.width).saturating_sub(2);
    let slots = usize::from(width).saturating_sub(4).max(1) / 2;
    let per_bin = (hi - lo + 1).div_ceil(slots.max(1)).max(1);
    let n_bins = (hi - lo + 1).div_ceil(per_bin) + 1;
    let col_w = (usize::from(width) / n_bins).clamp(1, 6);
    let bins = Bins {
        lo,
        hi,
        per_bin,
        col_w,
    };
    histogram(ctx, r, pop, Arch::Pi, bins, left, buf);
    histogram(ctx, r, pop, Arch::Cli, bins, right, buf);
}

/// Each member's minimum `ta` (PI and CLI as shown) against drawn parameter `j`; the
/// members that never settle counted in the title; the member cursor marked.
fn scatter(
    ctx: &Ctx<'_>,
    r: &Results,
    pop: &PopulationResult,
    j: usize,
    area: Rect,
    buf: &mut Buffer,
) {
    let th = ctx.theme;
    let unit = r.study.time_unit();
    let Some((param, _)) = pop.members.first().and_then(|m| m.params.get(j)) else {
        return;
    };
    let mut title = vec![Span::styled(
        format!("min ta [units] against {param}"),
        th.title(),
    )];
    let mut series = Vec::new();
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, 0.0_f64);
    for a in ctx.app.ui.view.shown() {
        let (g, s) = th.arch(a);
        let mut unsettled = 0;
        let mut points = Vec::with_capacity(pop.members.len());
        for m in pop.members.iter() {
            let Some(&(_, x)) = m.params.get(j) else {
                continue;
            };
            match m.min[a].samples() {
                Some(k) => {
                    let y = k as f64 / unit;
                    (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
                    points.push((x, y));
                }
                None => unsettled += 1,
            }
        }
        title.push(Span::styled(format!(" {g} {}", a.name()), s));
        if unsettled > 0 {
            title.push(Span::styled(format!(" ({unsettled} n/s)"), th.dim()));
        }
        series.push(Series::glyphs(points, s, g));
    }
    // Nothing settled, or all at one value: a unit around it.
    let around = |lo: f64, hi: f64| {
        if lo.is_finite() && hi > lo {
            (lo, hi)
        } else {
            let c = if lo.is_finite() { lo } else { 0.0 };
            (c - 1.0, c + 1.0)
        }
    };
    (x0, x1) = around(x0, x1);
    (y0, y1) = around(y0, y1);
    // The member under the cursor: its points, and a line at its value.
    if let Some(m) = ctx.app.member.and_then(|i| pop.members.get(i))
        && let Some(&(_, x)) = m.params.get(j)
    {
        series.push(Series::line(
            vec![(x, y0), (x, y1)],
            th.cursor(),
            CURSOR_GLYPH,
        ));
        let pts = ctx
            .app
            .ui
            .view
            .shown()
            .filter_map(|a| m.min[a].samples().map(|k| (x, k as f64 / unit)))
            .collect();
        series.push(Series::glyphs(pts, th.cursor(), 'X'));
        title.push(Span::styled(format!("  X #{}", m.index), th.cursor()));
    }
    let block = ctx.panel(Line::from(title), area.width);
    let inner = block.inner(area);
    block.render(area, buf);
    let rows = usize::from(inner.height.saturating_sub(2)).clamp(3, 6);
    let pad = 0.04 * (y1 - y0);
    let plot = Plot {
        x: Axis::nice(x0, x1, 5, super::sig5),
        y: Axis::nice(y0 - pad, y1 + pad, rows, super::trim_float),
        series,
        markers: ctx.app.ui.markers,
        ascii: ctx.app.ui.ascii,
        axis_style: th.axis(),
    };
    (&plot).render(inner, buf);
}

/// The settled range of minimum `ta` over both architectures, samples.
fn span(p: &PopulationResult) -> (usize, usize) {
    let v = p
        .members
        .iter()
        .flat_map(|m| m.min.values().filter_map(|t| t.samples()));
    let (lo, hi) = v.fold((usize::MAX, 0), |(a, b), k| (a.min(k), b.max(k)));
    if lo > hi { (0, 0) } else { (lo, hi) }
}

/// Histogram bins: samples `lo..=hi`, `per_bin` samples each.
#[derive(Debug, Clone, Copy)]
struct Bins {
    lo: usize,
    hi: usize,
    per_bin: usize,
    col_w: usize,
}

fn histogram(
    ctx: &Ctx<'_>,
    r: &Results,
    pop: &PopulationResult,
    arch: Arch,
    Bins {
        lo,
        hi,
        per_bin,
        col_w,
    }: Bins,
    area: Rect,
    buf: &mut Buffer,
) {
    let st: &ArchStats = &pop.min_stats[arch];
    let unit = r.study.time_unit();
    let style = if arch == Arch::Pi {
        ctx.theme.pi()
    } else {
        ctx.theme.cli()
    };
    let stats = format!(
        "med {} p95 {} worst {}",
        short(st.median, unit),
        short(st.p95, unit),
        short(st.worst, unit)
    );
    // Narrow panes (80 columns) keep the title short and print the statistics on the
    // pane's first rows, so nothing is cut.
    let narrow = area.width < u16::try_from(stats.len() + 16).unwrap_or(u16::MAX);
    let title = if narrow {
        Line::from(Span::styled(
            format!("{} min ta [units]", arch.name()),
            style,
        ))
    } else {
        Line::from(vec![
            Span::styled(format!("{} min ta [units] ", arch.name()), style),
            Span::raw(stats),
        ])
    };
    let block = ctx.panel(title, area.width);
    let inner = block.inner(area);
    block.render(area, buf);
    let text_rows: u16 = if narrow { 2 } else { 0 };
    if inner.height < 3 + text_rows || inner.width < 8 {
        return;
    }
    let bins = (hi - lo + 1).div_ceil(per_bin);
    let counts = counts(pop, arch, lo, per_bin, bins);
    let peak = counts.iter().copied().max().unwrap_or(1).max(1);
    let bar_rows = usize::from(inner.height - 2 - text_rows);
    let w = usize::from(inner.width);
    if narrow {
        let (a, b) = (
            format!("med {} p95 {}", short(st.median, unit), short(st.p95, unit)),
            format!("worst {}  top bar {peak}", short(st.worst, unit)),
        );
        buf.set_stringn(inner.x, inner.y, a, w, ctx.theme.text());
        buf.set_stringn(inner.x, inner.y + 1, b, w, ctx.theme.dim());
    } else {
        buf.set_stringn(
            inner.x + inner.width.saturating_sub(13),
            inner.y,
            format!("top bar {peak:>5}"),
            13,
            ctx.theme.dim(),
        );
    }
    let mut next_label = inner.x;
    let bar_glyph = ctx.sym("█", "#");
    let bin_of = |t: SettleTime| t.samples().map_or(bins, |k| (k - lo) / per_bin);
    let (median_bin, p95_bin) = (bin_of(st.median), bin_of(st.p95));
    for (b, &c) in counts.iter().enumerate() {
        let x = inner.x + u16::try_from(b * col_w).unwrap_or(u16::MAX);
        if x >= inner.x + inner.width {
            break;
        }
        let h = (c * bar_rows).div_ceil(peak).min(bar_rows);
        for row in 0..h {
            let y = inner.y + inner.height - 2 - u16::try_from(row).unwrap_or(0);
            for dx in 0..col_w.saturating_sub(1).max(1) {
                let xx = x + u16::try_from(dx).unwrap_or(0);
                if xx < inner.x + inner.width {
                    buf[(xx, y)].set_symbol(bar_glyph).set_style(style);
                }
            }
        }
        let mark = match (b == median_bin, b == p95_bin) {
            (true, true) => "M9",
            (true, false) => "M",
            (false, true) => "95",
            _ => "",
        };
        if !mark.is_empty() {
            let y = inner.y + inner.height - 2 - u16::try_from(h.min(bar_rows - 1)).unwrap_or(0);
            buf.set_stringn(x, y, mark, col_w.max(2), ctx.theme.key());
        }
        let label = if b == bins {
            "n/s".to_string()
        } else {
            format!("{:.2}", (lo + b * per_bin) as f64 / unit)
        };
        let w = u16::try_from(label.len()).unwrap_or(5);
        if x >= next_label && x + w <= inner.x + inner.width {
            buf.set_stringn(
                x,
                inner.y + inner.height - 1,
                &label,
                label.len(),
                ctx.theme.axis(),
            );
            next_label = x + w + 1;
        }
    }
}

/// Members per bin: one bin per `per_bin` samples from `lo`, then the "n/s" bin.
fn counts(
    pop: &PopulationResult,
    arch: Arch,
    lo: usize,
    per_bin: usize,
    bins: usize,
) -> Vec<usize> {
    let mut counts = vec![0usize; bins + 1];
    for m in pop.members.iter() {
        match m.min[arch].samples() {
            Some(k) => counts[(k - lo) / per_bin] += 1,
            None => counts[bins] += 1,
        }
    }
    counts
}

/// What member `index` drew, as `mode 0 Hz 139.05, gain × 1.02`.
pub(crate) fn drawn(study: &crate::study::Study, index: usize) -> String {
    study
        .population_member(index)
        .map_or_else(String::new, |m| {
            m.params
                .iter()
                .map(|(name, v)| format!("{name} {}", super::sig5(*v)))
                .collect::<Vec<_>>()
                .join(", ")
        })
}

fn short(t: SettleTime, unit: f64) -> String {
    t.samples()
        .map_or_else(|| "n/s".to_string(), |k| format!("{:.2}", k as f64 / unit))
}

fn summary_lines(ctx: &Ctx<'_>, r: &Results, pop: &PopulationResult) -> Vec<Line<'static>> {
    let unit = r.study.time_unit();
    let n = pop.members.len().max(1) as f64;
    let c = &pop.cli_vs_pi;
    let troubled = pop.troubled();
    let worst_pi = pop.worst(Arch::Pi).map(|m| m.index);
    let mut lines = vec![
        Line::raw(format!(
            "{} members; settled PI {:.1} %, CLI {:.1} %",
            pop.members.len(),
            100.0 * pop.min_stats.pi.settled as f64 / n,
            100.0 * pop.min_stats.cli.settled as f64 / n,
        )),
        Line::raw(format!(
            "CLI against PI: better {:.1} %, equal {:.1} %, worse {:.1} %",
            100.0 * c.better as f64 / n,
            100.0 * c.equal as f64 / n,
            100.0 * c.worse as f64 / n,
        )),
        Line::raw(format!(
            "at {} {}: median PI {}, CLI {}",
            r.study.sweep_of().key(),
            super::trim_float(pop.value),
            ta_text(pop.value_stats.pi.median, unit),
            ta_text(pop.value_stats.cli.median, unit)
        )),
    ];
    if let Some(line) = between_line(pop) {
        lines.push(Line::raw(line));
    }
    lines.extend([
        Line::from(vec![
            Span::styled("w", ctx.theme.key()),
            Span::raw(format!(
                " opens the worst, PI #{}{}; {} unstable or never settling",
                worst_pi.map_or_else(|| "-".to_string(), |i| i.to_string()),
                worst_pi
                    .map(|i| format!(" ({})", drawn(&r.study, i)))
                    .unwrap_or_default(),
                troubled.len()
            )),
        ]),
        Line::styled(
            "M median, 95 95th percentile, n/s never settles",
            ctx.theme.dim(),
        ),
        member_line(ctx, r, pop),
    ]);
    lines
}

/// The member under the cursor, or how to pick one.
fn member_line(ctx: &Ctx<'_>, r: &Results, pop: &PopulationResult) -> Line<'static> {
    let unit = r.study.time_unit();
    let keys = ctx.sym("←→", "<>");
    match ctx.app.member.and_then(|i| pop.members.get(i)) {
        Some(m) => Line::from(vec![
            Span::styled(format!("#{}", m.index), ctx.theme.cursor()),
            Span::raw(format!(
                " {}: min ta PI {}, CLI {}  ({keys} browse, Enter opens, n plots)",
                drawn(&r.study, m.index),
                ta_text(m.min.pi, unit),
                ta_text(m.min.cli, unit)
            )),
        ]),
        None => Line::styled(
            format!("{keys} members, Enter opens, n: ta against draws"),
            ctx.theme.dim(),
        ),
    }
}

/// The population judged between the samples (`I`): the worst minimum `ta` of each
/// architecture on the grid, beside the samples' own.
fn between_line(pop: &PopulationResult) -> Option<String> {
    let b = pop.between.as_ref()?;
    let Some(m) = b.per_sample else {
        return Some(format!(
            "between the samples: no member judged ({} at the samples only)",
            b.at_samples_only.0
        ));
    };
    let t = |v: Option<f64>| v.map_or_else(|| "n/s".to_string(), |t| format!("{t:.1}"));
    let k = |v: SettleTime| {
        v.samples()
            .map_or_else(|| "n/s".to_string(), |k| k.to_string())
    };
    Some(format!(
        "between the samples ({m}/smp, {} members): worst min ta PI {}, CLI {} smp (at them {}, {})",
        b.min_stats.pi.count,
        t(b.min_stats.pi.worst),
        t(b.min_stats.cli.worst),
        k(pop.min_stats.pi.worst),
        k(pop.min_stats.cli.worst),
    ))
}
