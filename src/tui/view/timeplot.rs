//! What the seek screen's plots share with the settle zoom: the shown window of samples
//! ([`View`]), plot titles with their legends, the pinned seek's legend, the cursor line
//! and the settle marks.

use ratatui::{
    style::Style,
    text::{Line, Span},
};

use super::Ctx;
use crate::{
    inverse::Arch,
    seek::SettleTime,
    tui::{
        results::{Looped, Results},
        theme::{CURSOR_GLYPH, settle_glyph},
        widgets::plot::{Axis, Series},
    },
};

/// The samples a plot shows, `[start, end)`, and the time unit.
pub(super) struct View {
    /// First sample shown.
    pub start: usize,
    /// One past the last sample shown.
    pub end: usize,
    /// Samples per normalized time unit.
    pub unit: f64,
}

impl View {
    pub fn of(ctx: &Ctx<'_>, r: &Results, l: &Looped) -> Self {
        let start = ctx.app.seek_start();
        let end = (start + ctx.app.seek_window())
            .min(l.seek_len())
            .max(start + 1);
        Self {
            start,
            end,
            unit: r.study.time_unit(),
        }
    }

    /// Time of sample `k`, normalized units.
    pub fn t(&self, k: usize) -> f64 {
        k as f64 / self.unit
    }

    /// The shown part of `v` as plot points.
    pub fn trace(&self, v: &[f64]) -> Vec<(f64, f64)> {
        self.trace_map(v, |x| x)
    }

    /// The shown part of `v` through `f`.
    pub fn trace_map(&self, v: &[f64], f: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
        v.iter()
            .enumerate()
            .take(self.end)
            .skip(self.start)
            .map(|(k, &y)| (self.t(k), f(y)))
            .collect()
    }

    /// The time axis over the shown samples.
    pub fn axis(&self) -> Axis {
        let (t0, t1) = (self.t(self.start), self.t(self.end.saturating_sub(1)));
        let t1 = if t1 > t0 { t1 } else { t0 + 1.0 / self.unit };
        Axis::nice(t0, t1, 6, super::trim_float)
    }

    /// True when sample `k` is shown.
    pub fn shows(&self, k: usize) -> bool {
        (self.start..self.end).contains(&k)
    }
}

/// A plot title: what is plotted, then a legend of exactly what is drawn.
pub(super) fn legend(ctx: &Ctx<'_>, what: &str, items: &[(char, String, Style)]) -> Line<'static> {
    let mut spans = vec![Span::styled(format!("{what} "), ctx.theme.title())];
    for (g, name, style) in items {
        let text = if name.is_empty() {
            format!(" {g}")
        } else {
            format!(" {g} {name}")
        };
        spans.push(Span::styled(text, *style));
    }
    Line::from(spans)
}

/// A plot block with the pinned seek's legend (its glyphs and what it was) on its
/// bottom border.
pub(super) fn with_pinned<'a>(
    ctx: &Ctx<'_>,
    block: ratatui::widgets::Block<'a>,
) -> ratatui::widgets::Block<'a> {
    let pins = &ctx.app.pinned;
    if pins.len() > 1 {
        return block.title_bottom(Line::from(pins_legend(ctx, pins)));
    }
    let Some(p) = pins.first() else {
        return block;
    };
    let mut spans = Vec::new();
    for a in Arch::ALL.into_iter().filter(|&a| p.signals[a].is_some()) {
        let (g, s) = ctx.theme.pinned(a, 0);
        spans.push(Span::styled(format!(" {g} {}", a.name()), s));
    }
    spans.push(Span::styled(
        format!(" pinned: {} ", p.label),
        ctx.theme.text(),
    ));
    // And what the other traces are, so the legend names both: what differs from the
    // pinned seek (case, method, td or band).
    if let Some(now) = ctx.app.seek_label() {
        let pinned: Vec<&str> = p.label.split(", ").collect();
        let differs: Vec<&str> = now.split(", ").filter(|x| !pinned.contains(x)).collect();
        let now = if differs.is_empty() {
            "the same seek".to_string()
        } else {
            differs.join(", ")
        };
        spans.push(Span::styled(format!("| now: {now} "), ctx.theme.dim()));
    }
    block.title_bottom(Line::from(spans))
}

/// Several pinned seeks, each by its glyphs, its number and what sets it apart from the
/// seek on screen (`%& 1: td 1.25  $@ 2: ZMETC`): the header names the current one.
fn pins_legend(ctx: &Ctx<'_>, pins: &[crate::tui::app::Pinned]) -> Vec<Span<'static>> {
    let now = ctx.app.seek_label().unwrap_or_default();
    let now: Vec<&str> = now.split(", ").collect();
    let mut spans = vec![Span::styled(" pinned:", ctx.theme.text())];
    for (i, p) in pins.iter().enumerate() {
        for a in Arch::ALL.into_iter().filter(|&a| p.signals[a].is_some()) {
            let (g, s) = ctx.theme.pinned(a, i);
            spans.push(Span::styled(
                if a == Arch::Pi {
                    format!(" {g}")
                } else {
                    g.to_string()
                },
                s,
            ));
        }
        let differs: Vec<&str> = p.label.split(", ").filter(|x| !now.contains(x)).collect();
        let what = if differs.is_empty() {
            "this seek".to_string()
        } else {
            differs.join(", ")
        };
        spans.push(Span::styled(
            format!(" {}: {what} ", i + 1),
            ctx.theme.text(),
        ));
    }
    spans
}

/// Legend entries of the settle marks of the shown architectures: `X PI settled`, or
/// in a narrow block `X # settled` (each glyph in its architecture's colour; help says
/// which is which).
pub(super) fn settle_legend(ctx: &Ctx<'_>, width: u16) -> Vec<(char, String, Style)> {
    let shown: Vec<Arch> = ctx.app.ui.view.shown().collect();
    let compact = width < 90 && shown.len() > 1;
    shown
        .iter()
        .enumerate()
        .map(|(i, &a)| {
            let name = if !compact {
                format!("{} settled", a.name())
            } else if i + 1 == shown.len() {
                "settled".to_string()
            } else {
                String::new()
            };
            (settle_glyph(a), name, ctx.theme.arch(a).1)
        })
        .collect()
}

/// The cursor's vertical line.
pub(super) fn cursor_line(ctx: &Ctx<'_>, view: &View, lo: f64, hi: f64) -> Series {
    let t = view.t(ctx.app.cursor.k);
    Series::line(vec![(t, lo), (t, hi)], ctx.theme.cursor(), CURSOR_GLYPH)
}

/// The cursor's line and, where one is dropped (`c`) and in view, the reference
/// cursor's, dimmer.
pub(super) fn cursor_lines(ctx: &Ctx<'_>, view: &View, lo: f64, hi: f64) -> Vec<Series> {
    let mut out = Vec::with_capacity(2);
    if let Some(k) = ctx.app.reference.filter(|&k| view.shows(k)) {
        let t = view.t(k);
        out.push(Series::line(
            vec![(t, lo), (t, hi)],
            ctx.theme.dim(),
            CURSOR_GLYPH,
        ));
    }
    out.push(cursor_line(ctx, view, lo, hi));
    out
}

/// The settle marks of the shown architectures at `(ta, f(y(ta)))`.
pub(super) fn settle_marks(
    ctx: &Ctx<'_>,
    l: &Looped,
    view: &View,
    f: impl Fn(f64) -> f64,
) -> Vec<Series> {
    ctx.app
        .ui
        .view
        .shown()
        .filter_map(|a| {
            let seek = l.seek(a);
            let SettleTime::Settled(k) = seek.settle else {
                return None;
            };
            let y = *seek.signals.y.get(k)?;
            view.shows(k).then(|| {
                Series::glyphs(
                    vec![(view.t(k), f(y))],
                    ctx.theme.arch(a).1,
                    settle_glyph(a),
                )
            })
        })
        .collect()
}
