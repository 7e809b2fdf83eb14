//! Screen 1: the seek. `y` against `yd` inside the settle band, the control effort, a
//! cursor that steps through the seek, and the readout at the cursor.
//!
//! ```text
//! +- y  * PI  o CLI  . yd  - band  X settled --------+
//! |  plot                                           |
//! +- u  * PI  o CLI  + u_ff --------------------------+
//! |  plot                                           |
//! +- cursor ----------------------------------------+
//! | k 12  t 0.800 ms = 3.00 units  yd 1.000         |
//! | PI  y … e … u …  in band   settled at 2.50      |
//! +-------------------------------------------------+
//! ```

use ratatui::{
    buffer::Buffer,
    layout::{Constraint, Layout, Rect},
    style::Style,
    text::{Line, Span},
    widgets::{Paragraph, Widget},
};

use super::{
    Ctx, sig,
    timeplot::{View, cursor_lines, legend, settle_legend, settle_marks, with_pinned},
};
use crate::{
    inverse::Arch,
    seek::{SettleTime, in_band},
    tui::{
        app::{Signal, Zoom},
        results::{Looped, Results},
        theme::{BAND_GLYPH, UFF_GLYPH, YD_GLYPH},
        widgets::plot::{Axis, Plot, Series},
    },
};

/// Rows of the readout block (two borders + three lines).
const READOUT_ROWS: u16 = 5;

pub(super) fn render(ctx: &Ctx<'_>, r: &Results, l: &Looped, area: Rect, buf: &mut Buffer) {
    let [plots, readout] =
        Layout::vertical([Constraint::Min(0), Constraint::Length(READOUT_ROWS)]).areas(area);
    if let Some(p) = l.unstable_pole() {
        unstable(ctx, r, l, p, plots, buf);
        return;
    }
    let view = View::of(ctx, r, l);
    if ctx.app.ui.zoom == Zoom::Off {
        let [top, bottom] =
            Layout::vertical([Constraint::Ratio(3, 5), Constraint::Ratio(2, 5)]).areas(plots);
        output_plot(ctx, r, l, &view, top, buf);
        effort_plot(ctx, l, &view, bottom, buf);
    } else {
        // The zoom takes both plots' rows: this is where PI and CLI are told apart.
        super::zoom::render(ctx, r, l, &view, plots, buf);
    }
    cursor_readout(ctx, r, l, readout, buf);
}

/// An unstable case: what there is to say instead of an empty plot.
fn unstable(
    ctx: &Ctx<'_>,
    r: &Results,
    l: &Looped,
    p: crate::lti::Complex64,
    area: Rect,
    buf: &mut Buffer,
) {
    let case = r
        .study
        .cases()
        .get(ctx.app.selection.case)
        .map_or("", |c| c.name.as_str());
    let others = l
        .loop_poles
        .iter()
        .filter(|q| q.norm() >= 1.0 - crate::inverse::architecture::STABILITY_TOL && q.im >= 0.0)
        .count();
    let text = format!(
        "unstable loop: case \"{}\" with this compensator has a closed-loop pole at z = {} \
         (|z| = {:.6}){}. Nothing settles; the sweep and the margins show the same. Pick \
         another case with Enter and arrows.",
        crate::report::printable(case),
        crate::error::ZFmt(p),
        p.norm(),
        if others > 1 {
            format!(" and {} more on or outside the unit circle", others - 1)
        } else {
            String::new()
        }
    );
    let text = if ctx.app.ui.ascii {
        text.replace('±', "+/-")
    } else {
        text
    };
    Paragraph::new(text)
        .wrap(ratatui::widgets::Wrap { trim: true })
        .style(ctx.theme.error())
        .block(ctx.block("seek"))
        .render(area, buf);
}

fn output_plot(ctx: &Ctx<'_>, r: &Results, l: &Looped, view: &View, area: Rect, buf: &mut Buffer) {
    let app = ctx.app;
    let th = ctx.theme;
    let d = r.study.distance();
    let band = r.study.band() * d.abs();
    let mut items = vec![
        (YD_GLYPH, "yd".to_string(), th.reference()),
        (BAND_GLYPH, "band".to_string(), th.band()),
    ];
    for a in app.ui.view.shown() {
        let (g, s) = th.arch(a);
        items.push((g, a.name().to_string(), s));
    }
    items.extend(settle_legend(ctx, area.width));
    let block = with_pinned(ctx, ctx.panel(legend(ctx, "y", &items), area.width));
    let inner = block.inner(area);
    block.render(area, buf);

    let (lo, hi) = y_extent(l, app, view, d, band);
    let pad = 0.05 * (hi - lo).max(f64::MIN_POSITIVE);
    let (lo, hi) = (lo - pad, hi + pad);
    // Enough decimals to tell the band edges apart.
    let decimals = ((-(band.max(1e-12)).log10()).ceil() as i64 + 1).clamp(0, 6) as usize;
    let labels = [lo + pad, d - band, d + band]
        .iter()
        .map(|&v| (v, format!("{v:.decimals$}")))
        .collect();
    let plot = Plot {
        x: view.axis(),
        y: Axis {
            min: lo,
            max: hi,
            labels,
        },
        series: output_series(ctx, r, l, view, (lo, hi)),
        markers: app.ui.markers,
        ascii: app.ui.ascii,
        axis_style: th.axis(),
    };
    (&plot).render(inner, buf);
}

/// The band, `yd`, the pinned and the shown `y`, the cursor and the settle marks, in
/// drawing order.
fn output_series(
    ctx: &Ctx<'_>,
    r: &Results,
    l: &Looped,
    view: &View,
    (lo, hi): (f64, f64),
) -> Vec<Series> {
    let (app, th) = (ctx.app, ctx.theme);
    let d = r.study.distance();
    let band = r.study.band() * d.abs();
    let (t0, t1) = (view.t(view.start), view.t(view.end.saturating_sub(1)));
    let edge = |v: f64| Series::line(vec![(t0, v), (t1, v)], th.band(), BAND_GLYPH);
    let mut series = vec![
        edge(d - band),
        edge(d + band),
        Series::line(
            view.trace(&l.seek(Arch::Pi).signals.yd),
            th.reference(),
            YD_GLYPH,
        ),
    ];
    for (i, p) in app.pinned.iter().enumerate() {
        for a in Arch::ALL {
            if let Some(sig) = &p.signals[a] {
                let (g, s) = th.pinned(a, i);
                series.push(Series::line(view.trace(&sig.y), s, g));
            }
        }
    }
    for a in app.ui.view.shown() {
        let (g, s) = th.arch(a);
        // Judged between the samples: the continuous head, through every grid point.
        let points = match &l.between {
            Some(fine) => between_trace(view, &fine[a], r.study.intersample()),
            None => view.trace(&l.seek(a).signals.y),
        };
        series.push(Series::line(points, s, g));
    }
    series.extend(cursor_lines(ctx, view, lo, hi));
    series.extend(settle_marks(ctx, l, view, |y| y));
    series
}

/// The shown part of a grid output of `m` points per sample (`y[k·m + i]` at sample
/// `k + i/m`) as plot points.
fn between_trace(view: &View, y: &[f64], m: usize) -> Vec<(f64, f64)> {
    let m = m.max(1);
    y.iter()
        .enumerate()
        .skip(view.start * m)
        .take((view.end.saturating_sub(view.start)).saturating_sub(1) * m + 1)
        .map(|(i, &v)| (i as f64 / (m as f64 * view.unit), v))
        .collect()
}

/// The range of `yd`, the band and every shown `y` (and the pinned ones) over the view.
fn y_extent(l: &Looped, app: &crate::tui::app::App, view: &View, d: f64, band: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (0.0_f64.min(d), d + band);
    let mut grow = |v: &[f64]| {
        for &x in v.iter().take(view.end).skip(view.start) {
            if x.is_finite() {
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
    };
    for a in app.ui.view.shown() {
        grow(&l.seek(a).signals.y);
    }
    for p in &app.pinned {
        for s in p.signals.values().flatten() {
            grow(&s.y);
        }
    }
    (lo, hi)
}

/// The lower plot: the signal chosen with `s` for each shown architecture (and the
/// pinned seek's), with PI's `u_ff` alongside `u`.
fn effort_plot(ctx: &Ctx<'_>, l: &Looped, view: &View, area: Rect, buf: &mut Buffer) {
    let app = ctx.app;
    let th = ctx.theme;
    let signal = app.ui.signal;
    let mut items: Vec<(char, String, Style)> = Vec::new();
    let mut series = Vec::new();
    if signal == Signal::U && app.ui.view.shows(Arch::Pi) {
        items.push((UFF_GLYPH, "u_ff PI".into(), th.other(0)));
        series.push(Series::line(
            view.trace(&l.seek(Arch::Pi).signals.u_ff),
            th.other(0),
            UFF_GLYPH,
        ));
    }
    if signal == Signal::R {
        items.push((YD_GLYPH, "yd".into(), th.reference()));
        series.push(Series::line(
            view.trace(&l.seek(Arch::Pi).signals.yd),
            th.reference(),
            YD_GLYPH,
        ));
    }
    for (i, p) in app.pinned.iter().enumerate() {
        for a in Arch::ALL {
            if let Some(sig) = &p.signals[a] {
                let (g, s) = th.pinned(a, i);
                items.push((g, String::new(), s));
                series.push(Series::line(view.trace(signal.of(sig)), s, g));
            }
        }
    }
    if !app.pinned.is_empty()
        && let Some(last) = items.last_mut()
    {
        last.1 = "pinned".into();
    }
    for a in app.ui.view.shown() {
        let (g, s) = th.arch(a);
        items.push((g, format!("{} {}", signal.name(), a.name()), s));
        series.push(Series::line(
            view.trace(signal.of(&l.seek(a).signals)),
            s,
            g,
        ));
    }
    let (mut lo, mut hi) = (0.0_f64, 0.0_f64);
    for s in &series {
        for &(_, v) in &s.points {
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    let pad = 0.05 * (hi - lo).max(1e-12);
    let (lo, hi) = (lo - pad, hi + pad);
    series.extend(cursor_lines(ctx, view, lo, hi));
    let what = format!("{} [{}]", signal.name(), signal_unit(signal));
    let block = ctx.panel(legend(ctx, &what, &items), area.width);
    let inner = block.inner(area);
    block.render(area, buf);
    let plot = Plot {
        x: view.axis(),
        y: Axis {
            min: lo,
            max: hi,
            // The extremes first: on a plot a few rows high, 0 shares a row with one
            // of them and must not take its label.
            labels: vec![
                (hi - pad, sig(hi - pad)),
                (lo + pad, sig(lo + pad)),
                (0.0, "0".into()),
            ],
        },
        series,
        markers: app.ui.markers,
        ascii: app.ui.ascii,
        axis_style: th.axis(),
    };
    (&plot).render(inner, buf);
}

/// What a lower-plot signal is measured in.
fn signal_unit(s: Signal) -> &'static str {
    match s {
        Signal::U | Signal::Uff => "plant input",
        Signal::R => "as y",
    }
}

fn cursor_readout(ctx: &Ctx<'_>, r: &Results, l: &Looped, area: Rect, buf: &mut Buffer) {
    let app = ctx.app;
    let th = ctx.theme;
    let k = app.cursor.k;
    let unit = r.study.time_unit();
    let d = r.study.distance();
    let block = ctx.panel(
        format!(
            "cursor  {} {}  (1 unit = {})",
            if app.cursor.playing {
                "playing"
            } else {
                "paused"
            },
            app.cursor.rate(),
            crate::report::samples(unit)
        ),
        area.width,
    );
    let inner = block.inner(area);
    block.render(area, buf);
    let pi = l.seek(Arch::Pi);
    let yd = pi.signals.yd.get(k).copied().unwrap_or(d);
    let reference = app.reference.filter(|&k0| k0 < l.seek_len());
    let delta = ctx.sym("Δ", "d");
    let mut lines = vec![Line::raw(match reference {
        // The scope's two cursors: the time between them in samples, ms and units.
        Some(k0) => {
            let dk = k as f64 - k0 as f64;
            format!(
                "k {k} smp  ref {k0}  {delta}t {dk} smp = {:.4} ms = {:.2} units",
                dk * 1000.0 / r.study.fs(),
                dk / unit,
            )
        }
        None => format!(
            "k {k} smp  t {:.4} ms = {:.2} units  of {}  yd {}",
            k as f64 * 1000.0 / r.study.fs(),
            k as f64 / unit,
            l.seek_len(),
            sig(yd)
        ),
    })];
    for a in Arch::ALL {
        let s = l.seek(a);
        let style = th.arch(a).1;
        let y = s.signals.y.get(k).copied().unwrap_or(f64::NAN);
        let shown = app.ui.signal.of(&s.signals).get(k).copied();
        let u = shown.unwrap_or(f64::NAN);
        let inside = in_band(y, d, r.study.band());
        let settled = match s.settle {
            SettleTime::Settled(ts) if k >= ts => format!("settled: ta {:.2}", ts as f64 / unit),
            SettleTime::Settled(_) => "settling".to_string(),
            SettleTime::Unconfirmed(ts) => {
                format!(
                    "unconfirmed past the cap (in band from {:.2})",
                    ts as f64 / unit
                )
            }
            SettleTime::NotSettled => "never settles".to_string(),
        };
        let values = match reference {
            // Δy and Δ of the lower plot's signal from the reference cursor.
            Some(k0) => {
                let y0 = s.signals.y.get(k0).copied().unwrap_or(f64::NAN);
                let u0 = app
                    .ui
                    .signal
                    .of(&s.signals)
                    .get(k0)
                    .copied()
                    .unwrap_or(f64::NAN);
                format!(
                    "y {} {delta}y {} {} {} {delta}{} {} {}",
                    sig(y),
                    sig(y - y0),
                    app.ui.signal.name(),
                    sig(u),
                    app.ui.signal.name(),
                    sig(u - u0),
                    if inside { "in" } else { "OUT" }
                )
            }
            None => format!(
                "y {} e {} {} {} {} {settled}",
                sig(y),
                sig(y - d),
                app.ui.signal.name(),
                sig(u),
                if inside { "in" } else { "OUT" }
            ),
        };
        lines.push(Line::from(vec![
            Span::styled(format!("{:<4}", a.name()), style),
            Span::raw(values),
        ]));
    }
    Paragraph::new(ctx.clip(lines, inner.width)).render(inner, buf);
}
