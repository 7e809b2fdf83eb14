//! The seek screen's settle zoom (key `z`): the error `e = y − D` around the settle band,
//! where one decides whether PI or CLI settles first.
//!
//! - **linear**: `e` over ±k band widths, k chosen from the rows there are so that the band
//!   edges lie at least three rows apart; the time axis starts where the first shown seek
//!   comes within k band widths.
//! - **log**: `log10 |e|` over the whole window with the band as a line, the usual settle
//!   plot for disk drives; decades labelled.
//!
//! ```text
//! +- e = y - D  (band ±0.05) - band  * PI  o CLI  X PI settled  # CLI settled ---+
//! |  0.05 |------------**oooooooooooooooooooooooooooooooooooooooooo--------------|
//! |     0 |      ***X#oo                                                          |
//! | -0.05 |-----*o---------------------------------------------------------------|
//! ```

use ratatui::{buffer::Buffer, layout::Rect, widgets::Widget};

use super::{
    Ctx, sig_trim as sig,
    timeplot::{View, cursor_lines, legend, settle_legend, settle_marks, with_pinned},
};
use crate::{
    inverse::Arch,
    tui::{
        app::Zoom,
        results::{Looped, Results},
        theme::BAND_GLYPH,
        widgets::plot::{Axis, Plot, Series},
    },
};

/// Rows between the band edges the linear zoom aims for (at least three).
const EDGE_ROWS: f64 = 4.0;
/// Decades below the band the log zoom shows.
const DECADES_BELOW: f64 = 3.0;

/// Band widths shown either side of the target with `rows` rows to draw in: the band
/// edges `EDGE_ROWS` rows apart where the rows allow, between 1.25 and 5 band widths.
pub(super) fn band_widths(rows: u16) -> f64 {
    (f64::from(rows.saturating_sub(1)) / EDGE_ROWS).clamp(1.25, 5.0)
}

pub(super) fn render(
    ctx: &Ctx<'_>,
    r: &Results,
    l: &Looped,
    view: &View,
    area: Rect,
    buf: &mut Buffer,
) {
    let th = ctx.theme;
    let d = r.study.distance();
    let band = r.study.band() * d.abs();
    let log = ctx.app.ui.zoom == Zoom::Log;
    // The band is named in the title and labelled on the axis: the legend keeps its
    // room for the traces and the settle marks.
    let mut items = Vec::new();
    for a in ctx.app.ui.view.shown() {
        let (g, s) = th.arch(a);
        items.push((g, a.name().to_string(), s));
    }
    items.extend(settle_legend(ctx, area.width));
    let what = if log {
        format!("log10 |y-D| (band {})", sig(band))
    } else {
        format!("e = y-D (band {}{})", ctx.sym("±", "+/-"), sig(band))
    };
    let block = with_pinned(ctx, ctx.panel(legend(ctx, &what, &items), area.width));
    let inner = block.inner(area);
    block.render(area, buf);
    let plot = if log {
        log_plot(ctx, r, l, view, band)
    } else {
        linear_plot(ctx, r, l, view, band, inner.height.saturating_sub(2))
    };
    (&plot).render(inner, buf);
}

/// Every shown error trace (and the pinned ones): `(samples, D, glyph, style)`.
fn errors<'a>(
    ctx: &'a Ctx<'_>,
    r: &'a Results,
    l: &'a Looped,
) -> Vec<(&'a [f64], f64, char, ratatui::style::Style)> {
    let th = ctx.theme;
    let mut out = Vec::new();
    for (i, p) in ctx.app.pinned.iter().enumerate() {
        for a in Arch::ALL {
            if let Some(s) = &p.signals[a] {
                let (g, st) = th.pinned(a, i);
                out.push((s.y.as_slice(), p.distance, g, st));
            }
        }
    }
    let d = r.study.distance();
    for a in ctx.app.ui.view.shown() {
        let (g, st) = th.arch(a);
        out.push((l.seek(a).signals.y.as_slice(), d, g, st));
    }
    out
}

fn linear_plot(ctx: &Ctx<'_>, r: &Results, l: &Looped, view: &View, band: f64, rows: u16) -> Plot {
    let th = ctx.theme;
    let k = band_widths(rows);
    let reach = k * band;
    let traces = errors(ctx, r, l);
    // From a little before the first shown seek comes within reach (the cursor's
    // following window, when it has moved past the seek window, stays as it is).
    let first_near = traces
        .iter()
        .filter_map(|(y, dist, ..)| {
            (view.start..view.end).find(|&i| y.get(i).is_some_and(|v| (v - dist).abs() <= reach))
        })
        .min()
        .unwrap_or(view.start);
    let margin = (view.end - view.start) / 20;
    let zoomed = View {
        start: first_near.saturating_sub(margin).max(view.start),
        end: view.end,
        unit: view.unit,
    };
    let (t0, t1) = (
        zoomed.t(zoomed.start),
        zoomed.t(zoomed.end.saturating_sub(1)),
    );
    let edge = |v: f64| Series::line(vec![(t0, v), (t1, v)], th.band(), BAND_GLYPH);
    let mut series = vec![edge(-band), edge(band)];
    for (y, dist, g, st) in traces {
        series.push(Series::line(zoomed.trace_map(y, |v| v - dist), st, g));
    }
    series.extend(cursor_lines(ctx, &zoomed, -reach, 2.0 * reach));
    let d = r.study.distance();
    series.extend(settle_marks(ctx, l, &zoomed, |y| y - d));
    // e = 0 (where a settled seek sits) exactly on a dot row, so that round-off noise
    // around it does not flicker between two rows: the range is whole dot rows either
    // side of 0.
    let dots = usize::from(rows.max(1)) * ctx.app.ui.markers.subcells().1;
    let per_dot = reach / ((dots.saturating_sub(1) / 2).max(1) as f64);
    let max = -reach + per_dot * dots.saturating_sub(1).max(1) as f64;
    Plot {
        x: zoomed.axis(),
        y: Axis {
            min: -reach,
            max,
            labels: vec![(band, sig(band)), (0.0, "0".into()), (-band, sig(-band))],
        },
        series,
        markers: ctx.app.ui.markers,
        ascii: ctx.app.ui.ascii,
        axis_style: th.axis(),
    }
}

fn log_plot(ctx: &Ctx<'_>, r: &Results, l: &Looped, view: &View, band: f64) -> Plot {
    let th = ctx.theme;
    let traces = errors(ctx, r, l);
    let band_log = band.log10();
    let floor = band_log - DECADES_BELOW;
    let top = traces
        .iter()
        .flat_map(|(y, dist, ..)| {
            y.iter()
                .take(view.end)
                .skip(view.start)
                .map(move |v| (v - dist).abs())
        })
        .filter(|e| e.is_finite() && *e > 0.0)
        .fold(band * 10.0, f64::max)
        .log10();
    // An error of exactly zero (or below the floor) is drawn on the floor.
    let lg = |e: f64| e.abs().log10().max(floor);
    let (t0, t1) = (view.t(view.start), view.t(view.end.saturating_sub(1)));
    let mut series = vec![Series::line(
        vec![(t0, band_log), (t1, band_log)],
        th.band(),
        BAND_GLYPH,
    )];
    for (y, dist, g, st) in traces {
        series.push(Series::line(view.trace_map(y, |v| lg(v - dist)), st, g));
    }
    series.extend(cursor_lines(ctx, view, floor, top));
    let d = r.study.distance();
    series.extend(settle_marks(ctx, l, view, |y| lg(y - d)));
    let mut labels: Vec<(f64, String)> = (floor.ceil() as i32..=top.floor() as i32)
        .map(|e| (f64::from(e), format!("1e{e}")))
        .collect();
    // The band's own label goes first, so that it wins its row.
    labels.insert(0, (band_log, sig(band)));
    Plot {
        x: view.axis(),
        y: Axis {
            min: floor,
            max: top + 0.02 * (top - floor),
            labels,
        },
        series,
        markers: ctx.app.ui.markers,
        ascii: ctx.app.ui.ascii,
        axis_style: th.axis(),
    }
}
