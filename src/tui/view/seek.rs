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
    text::{Line, Span},
    widgets::{Paragraph, Widget},
};

use super::{Ctx, sig};
use crate::{
    inverse::Arch,
    seek::{SettleTime, in_band},
    tui::{
        results::Results,
        theme::{BAND_GLYPH, CLI_GLYPH, CURSOR_GLYPH, MARK_GLYPH, PI_GLYPH, YD_GLYPH},
        widgets::plot::{Axis, Plot, Series},
    },
};

/// Rows of the readout block (two borders + three lines).
const READOUT_ROWS: u16 = 5;

pub(super) fn render(ctx: &Ctx<'_>, r: &Results, area: Rect, buf: &mut Buffer) {
    let [plots, readout] =
        Layout::vertical([Constraint::Min(0), Constraint::Length(READOUT_ROWS)]).areas(area);
    let [top, bottom] =
        Layout::vertical([Constraint::Ratio(3, 5), Constraint::Ratio(2, 5)]).areas(plots);
    if let Some(p) = r.unstable_pole() {
        unstable(ctx, r, p, plots, buf);
        return;
    }
    let window = ctx.app.seek_window();
    output_plot(ctx, r, window, top, buf);
    effort_plot(ctx, r, window, bottom, buf);
    cursor_readout(ctx, r, readout, buf);
}

/// An unstable case: what there is to say instead of an empty plot.
fn unstable(ctx: &Ctx<'_>, r: &Results, p: crate::lti::Complex64, area: Rect, buf: &mut Buffer) {
    let case = r
        .study
        .cases()
        .get(ctx.app.selection.case)
        .map_or("", |c| c.name.as_str());
    let others = r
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

fn legend<'a>(
    ctx: &Ctx<'_>,
    what: &'a str,
    items: &[(char, &'a str, ratatui::style::Style)],
) -> Line<'a> {
    let mut spans = vec![Span::styled(format!("{what} "), ctx.theme.title())];
    for &(g, name, style) in items {
        spans.push(Span::styled(format!(" {g} {name}"), style));
    }
    Line::from(spans)
}

/// x axis in normalized units over the shown window.
fn time_axis(r: &Results, window: usize) -> Axis {
    let unit = r.study.time_unit();
    let max = (window.saturating_sub(1)).max(1) as f64 / unit;
    Axis::linear(0.0, max, 5, |v| {
        super::trim_float((v * 100.0).round() / 100.0)
    })
}

fn trace(v: &[f64], window: usize, unit: f64) -> Vec<(f64, f64)> {
    v.iter()
        .take(window)
        .enumerate()
        .map(|(k, &y)| (k as f64 / unit, y))
        .collect()
}

fn output_plot(ctx: &Ctx<'_>, r: &Results, window: usize, area: Rect, buf: &mut Buffer) {
    let app = ctx.app;
    let th = ctx.theme;
    let d = r.study.distance();
    let band = r.study.band() * d.abs();
    let mut items = vec![
        (YD_GLYPH, "yd", th.reference()),
        (BAND_GLYPH, "band", th.band()),
    ];
    for a in app.ui.view.shown() {
        let (g, s) = th.arch(a);
        items.push((g, a.name(), s));
    }
    items.push((MARK_GLYPH, "settled", th.text()));
    let block = ctx.block(legend(ctx, "y", &items));
    let inner = block.inner(area);
    block.render(area, buf);

    let (lo, hi) = y_extent(r, app, window, d, band);
    let pad = 0.05 * (hi - lo).max(f64::MIN_POSITIVE);
    let (lo, hi) = (lo - pad, hi + pad);
    // Enough decimals to tell the band edges apart.
    let decimals = ((-(band.max(1e-12)).log10()).ceil() as i64 + 1).clamp(0, 6) as usize;
    let labels = [lo + pad, d - band, d + band]
        .iter()
        .map(|&v| (v, format!("{v:.decimals$}")))
        .collect();
    let plot = Plot {
        x: time_axis(r, window),
        y: Axis {
            min: lo,
            max: hi,
            labels,
        },
        series: output_series(ctx, r, window, (lo, hi)),
        markers: app.ui.markers,
        ascii: app.ui.ascii,
        axis_style: th.axis(),
    };
    (&plot).render(inner, buf);
}

/// The band, `yd`, each shown `y`, the cursor and the settle marks, in drawing order.
fn output_series(ctx: &Ctx<'_>, r: &Results, window: usize, (lo, hi): (f64, f64)) -> Vec<Series> {
    let (app, th) = (ctx.app, ctx.theme);
    let d = r.study.distance();
    let band = r.study.band() * d.abs();
    let unit = r.study.time_unit();
    let t_end = (window.saturating_sub(1)) as f64 / unit;
    let edge = |v: f64| Series::line(vec![(0.0, v), (t_end, v)], th.band(), BAND_GLYPH);
    let mut series = vec![
        edge(d - band),
        edge(d + band),
        Series::line(
            trace(&r.seek(Arch::Pi).signals.yd, window, unit),
            th.reference(),
            YD_GLYPH,
        ),
    ];
    for a in app.ui.view.shown() {
        let (g, s) = th.arch(a);
        series.push(Series::line(
            trace(&r.seek(a).signals.y, window, unit),
            s,
            g,
        ));
    }
    let cursor_t = app.cursor.k as f64 / unit;
    series.push(Series::line(
        vec![(cursor_t, lo), (cursor_t, hi)],
        th.cursor(),
        CURSOR_GLYPH,
    ));
    for a in app.ui.view.shown() {
        let seek = r.seek(a);
        if let SettleTime::Settled(k) = seek.settle {
            if k < window {
                series.push(Series::glyphs(
                    vec![(k as f64 / unit, seek.signals.y[k])],
                    th.arch(a).1,
                    MARK_GLYPH,
                ));
            }
        }
    }
    series
}

/// The range of `yd`, the band and every shown `y` over the window.
fn y_extent(
    r: &Results,
    app: &crate::tui::app::App,
    window: usize,
    d: f64,
    band: f64,
) -> (f64, f64) {
    let (mut lo, mut hi) = (0.0_f64.min(d), d + band);
    for a in Arch::ALL.iter().copied().filter(|&a| app.ui.view.shows(a)) {
        for &v in r.seek(a).signals.y.iter().take(window) {
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    (lo, hi)
}

fn effort_plot(ctx: &Ctx<'_>, r: &Results, window: usize, area: Rect, buf: &mut Buffer) {
    let app = ctx.app;
    let th = ctx.theme;
    let unit = r.study.time_unit();
    let mut items = Vec::new();
    let mut series = Vec::new();
    let (mut lo, mut hi) = (0.0_f64, 0.0_f64);
    let mut grow = |v: &[f64]| {
        for &x in v.iter().take(window) {
            if x.is_finite() {
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
    };
    if app.ui.view.shows(Arch::Pi) {
        grow(&r.seek(Arch::Pi).signals.u_ff);
    }
    for a in Arch::ALL.iter().copied().filter(|&a| app.ui.view.shows(a)) {
        grow(&r.seek(a).signals.u);
    }
    if app.ui.view.shows(Arch::Pi) {
        items.push(('+', "u_ff PI", th.other(0)));
        series.push(Series::line(
            trace(&r.seek(Arch::Pi).signals.u_ff, window, unit),
            th.other(0),
            '+',
        ));
    }
    for a in Arch::ALL.iter().copied().filter(|&a| app.ui.view.shows(a)) {
        let (g, s) = if a == Arch::Pi {
            (PI_GLYPH, th.pi())
        } else {
            (CLI_GLYPH, th.cli())
        };
        items.push((g, if a == Arch::Pi { "u PI" } else { "u CLI" }, s));
        series.push(Series::line(
            trace(&r.seek(a).signals.u, window, unit),
            s,
            g,
        ));
    }
    let pad = 0.05 * (hi - lo).max(1e-12);
    let (lo, hi) = (lo - pad, hi + pad);
    let cursor_t = app.cursor.k as f64 / unit;
    series.push(Series::line(
        vec![(cursor_t, lo), (cursor_t, hi)],
        th.cursor(),
        CURSOR_GLYPH,
    ));
    let block = ctx.block(legend(ctx, "u", &items));
    let inner = block.inner(area);
    block.render(area, buf);
    let plot = Plot {
        x: time_axis(r, window),
        y: Axis {
            min: lo,
            max: hi,
            labels: vec![
                (lo + pad, sig(lo + pad)),
                (0.0, "0".into()),
                (hi - pad, sig(hi - pad)),
            ],
        },
        series,
        markers: app.ui.markers,
        ascii: app.ui.ascii,
        axis_style: th.axis(),
    };
    (&plot).render(inner, buf);
}

fn cursor_readout(ctx: &Ctx<'_>, r: &Results, area: Rect, buf: &mut Buffer) {
    let app = ctx.app;
    let th = ctx.theme;
    let k = app.cursor.k;
    let unit = r.study.time_unit();
    let d = r.study.distance();
    let block = ctx.block(format!(
        "cursor  {} {}",
        if app.cursor.playing {
            "playing"
        } else {
            "paused"
        },
        app.cursor.rate()
    ));
    let inner = block.inner(area);
    block.render(area, buf);
    let pi = r.seek(Arch::Pi);
    let yd = pi.signals.yd.get(k).copied().unwrap_or(d);
    let mut lines = vec![Line::raw(format!(
        "k {k}  t {:.4} ms = {:.2} units  yd {}",
        k as f64 * 1000.0 / r.study.fs(),
        k as f64 / unit,
        sig(yd)
    ))];
    for a in Arch::ALL {
        let s = r.seek(a);
        let style = if a == Arch::Pi { th.pi() } else { th.cli() };
        let y = s.signals.y.get(k).copied().unwrap_or(f64::NAN);
        let u = s.signals.u.get(k).copied().unwrap_or(f64::NAN);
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
        lines.push(Line::from(vec![
            Span::styled(format!("{:<4}", a.name()), style),
            Span::raw(format!(
                "y {} y-D {} u {} {} {settled}",
                sig(y),
                sig(y - d),
                sig(u),
                if inside { "in" } else { "OUT" }
            )),
        ]));
    }
    Paragraph::new(lines).render(inner, buf);
}
