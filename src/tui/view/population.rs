//! Screen 5: the population. Side-by-side histograms of each member's minimum `ta` for
//! PI and CLI, the median and 95th percentile marked, members that never settle in a bar
//! of their own; `w` opens the worst member in the seek screen.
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
    let extra = u16::from(pop.between.is_some());
    let info_rows = if area.width < 70 { 9 } else { 7 } + extra;
    let [hist, info] =
        Layout::vertical([Constraint::Min(0), Constraint::Length(info_rows)]).areas(area);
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
    summary(ctx, r, pop, info, buf);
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
    let block = ctx.block(title);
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

fn summary(ctx: &Ctx<'_>, r: &Results, pop: &PopulationResult, area: Rect, buf: &mut Buffer) {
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
    ]);
    Paragraph::new(lines)
        .wrap(Wrap { trim: true })
        .block(ctx.block("population summary"))
        .render(area, buf);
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
