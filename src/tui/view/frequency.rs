//! Screen 3: loop gain `|C·P|` of every case (the paper's Fig. 5) and, for the current
//! case (key `n`), the `yd → y` magnitude and phase of PI and CLI, preview delay removed
//! (Figs. 10, 13); or the loop's phase `∠C·P` beside `|S|` and `|T|`; or the Nyquist
//! plot of `C·P` around −1. Frequencies on a log axis labelled by decade.

use ratatui::{
    buffer::Buffer,
    layout::{Constraint, Layout, Rect},
    style::Style,
    text::{Line, Span},
    widgets::{Paragraph, Widget},
};

use super::{Ctx, fixed2, hz, trim_float};
use crate::study::FrequencyResponses;
use crate::tui::modes::FreqPlot;
use crate::{
    lti::{Complex64, margins::wrap_degrees},
    tui::{
        results::{Looped, Results},
        theme::{BAND_GLYPH, CURSOR_GLYPH},
        widgets::plot::{Axis, Plot, Series},
    },
};

/// Decade labels `10`, `100`, `1k`, … within `[lo, hi]` (log10 units).
fn decades(lo: f64, hi: f64) -> Vec<(f64, String)> {
    let mut out = Vec::new();
    let mut e = lo.ceil() as i32;
    while f64::from(e) <= hi {
        let v = 10f64.powi(e);
        let label = if v >= 1000.0 {
            format!("{}k", trim_float(v / 1000.0))
        } else {
            trim_float(v)
        };
        out.push((f64::from(e), label));
        e += 1;
    }
    out
}

fn db(z: Complex64) -> f64 {
    20.0 * z.norm().log10()
}

fn range(series: &[Series], floor: f64, ceil: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &(_, y) in &s.points {
            if y.is_finite() {
                lo = lo.min(y);
                hi = hi.max(y);
            }
        }
    }
    let (lo, hi) = (lo.max(floor), hi.min(ceil));
    if hi > lo {
        (lo, hi + 0.02 * (hi - lo))
    } else {
        (lo - 1.0, lo + 1.0)
    }
}

#[allow(clippy::too_many_arguments)]
fn plot_block(
    ctx: &Ctx<'_>,
    title: Line<'_>,
    mut series: Vec<Series>,
    x: &Axis,
    floor: f64,
    ceil: f64,
    unit: &str,
    area: Rect,
    buf: &mut Buffer,
) {
    let block = ctx.panel(title, area.width);
    let inner = block.inner(area);
    block.render(area, buf);
    let rows = usize::from(inner.height.saturating_sub(2));
    let y = if unit == "deg" {
        // ±180 and the quarter turns, as many as there are rows for.
        let step = if rows >= 7 { 90.0 } else { 180.0 };
        let labels = (-2..=2)
            .map(|i| f64::from(i) * 90.0)
            .filter(|v| (v / step).fract() == 0.0)
            .map(|v| (v, format!("{v:.0}")))
            .collect();
        Axis {
            min: -180.0,
            max: 180.0,
            labels,
        }
    } else {
        let (lo, hi) = range(&series, floor, ceil);
        Axis::nice(lo, hi, rows.saturating_sub(1).clamp(3, 6), |v| {
            trim_float(v.round())
        })
    };
    if let Some(f) = ctx.app.freq_cursor_hz() {
        let lf = f.log10();
        series.push(Series::line(
            vec![(lf, y.min), (lf, y.max)],
            ctx.theme.cursor(),
            CURSOR_GLYPH,
        ));
    }
    let plot = Plot {
        x: x.clone(),
        y,
        series,
        markers: ctx.app.ui.markers,
        ascii: ctx.app.ui.ascii,
        axis_style: ctx.theme.axis(),
    };
    (&plot).render(inner, buf);
}

/// The readout at the frequency cursor, computed there (not read off the grid): the loop
/// gain and each architecture's `yd → y`, as `--batch --freq CASE --hz F` prints them.
fn readout(ctx: &Ctx<'_>, r: &Results, area: Rect, buf: &mut Buffer) {
    let th = ctx.theme;
    let block = ctx.panel(
        format!(
            "cursor: {} 1/24 decade, PgUp/PgDn a decade",
            ctx.sym("←→", "<>")
        ),
        area.width,
    );
    let inner = block.inner(area);
    block.render(area, buf);
    let Some(f) = ctx.app.freq_cursor_hz() else {
        return;
    };
    let at = r.study.frequency_responses(ctx.app.selection.case, &[f]);
    let deg = |z: Complex64| fixed2(wrap_degrees(z.arg().to_degrees()));
    let mut lines = Vec::new();
    let Some(&l) = at.loop_gain.first() else {
        return;
    };
    lines.push(Line::from(vec![
        Span::styled(format!("f {}", hz(f)), th.cursor()),
        Span::raw(format!("  |C P| {} dB  {} deg", fixed2(db(l)), deg(l))),
    ]));
    if ctx.app.ui.freq_plot == FreqPlot::Tracking {
        for a in crate::inverse::Arch::ALL {
            if let Some(&z) = at.tracking[a].first() {
                lines.push(Line::styled(
                    format!("{:<4}yd->y {} dB  {} deg", a.name(), fixed2(db(z)), deg(z)),
                    th.arch(a).1,
                ));
            }
        }
    } else {
        // The loop's own readings: the sensitivities, and the point on the Nyquist curve
        // with its distance to -1.
        let (s, t) = (at.sensitivity()[0], at.complementary_sensitivity()[0]);
        lines.push(Line::raw(format!(
            "|S| {} dB  |T| {} dB",
            fixed2(db(s)),
            fixed2(db(t))
        )));
        lines.push(Line::raw(format!(
            "C P = {} {} {}j  |1 + C P| {}",
            super::sig(l.re),
            if l.im < 0.0 { "-" } else { "+" },
            super::sig(l.im.abs()),
            super::sig((1.0 + l).norm())
        )));
    }
    Paragraph::new(ctx.clip(lines, inner.width)).render(inner, buf);
}

/// The loop gains of every case; the current one drawn last, in full colour.
fn loop_gains(
    ctx: &Ctx<'_>,
    r: &Results,
    l: &Looped,
    lf: &[f64],
    x: &Axis,
    area: Rect,
    buf: &mut Buffer,
) {
    let app = ctx.app;
    let th = ctx.theme;
    let (x0, x1) = (x.min, x.max);
    let mut series = Vec::new();
    let mut spans = vec![Span::styled("|C P| [dB] over f [Hz]  ", th.title())];
    let mut order: Vec<usize> = (0..l.freq.len())
        .filter(|&i| i != app.selection.case)
        .collect();
    order.push(app.selection.case);
    for &i in &order {
        let glyph = char::from_digit(u32::try_from(i + 1).unwrap_or(9) % 10, 10).unwrap_or('#');
        let style: Style = if i == app.selection.case {
            th.pi()
        } else {
            th.other(i)
        };
        let pts = lf
            .iter()
            .zip(&l.freq[i].loop_gain)
            .map(|(&x, &z)| (x, db(z)))
            .collect();
        series.push(Series::line(pts, style, glyph));
    }
    for (i, c) in r.study.cases().iter().enumerate() {
        let glyph = char::from_digit(u32::try_from(i + 1).unwrap_or(9) % 10, 10).unwrap_or('#');
        let style = if i == app.selection.case {
            th.pi()
        } else {
            th.other(i)
        };
        let name = crate::report::printable(&c.name);
        spans.push(Span::styled(format!("{glyph} {name}  "), style));
    }
    series.insert(
        0,
        Series::line(vec![(x0, 0.0), (x1, 0.0)], th.band(), BAND_GLYPH),
    );
    plot_block(
        ctx,
        Line::from(spans),
        series,
        x,
        -80.0,
        80.0,
        "",
        area,
        buf,
    );
}

pub(super) fn render(ctx: &Ctx<'_>, r: &Results, l: &Looped, area: Rect, buf: &mut Buffer) {
    let Some(cur) = l.freq.get(ctx.app.selection.case) else {
        return;
    };
    let lf: Vec<f64> = cur.hz.iter().map(|f| f.log10()).collect();
    let (x0, x1) = (
        lf.first().copied().unwrap_or(0.0),
        lf.last().copied().unwrap_or(1.0),
    );
    let x = Axis {
        min: x0,
        max: x1,
        labels: decades(x0, x1),
    };
    let [plots, cursor] =
        Layout::vertical([Constraint::Min(0), Constraint::Length(READOUT_ROWS)]).areas(area);
    readout(ctx, r, cursor, buf);
    // Tall: three plots stacked. Short: the two yd -> y plots side by side, so each
    // keeps rows enough for its labels.
    let (top, mag, phase) = if plots.height >= TALL {
        let [t, m, p] = Layout::vertical([
            Constraint::Ratio(2, 5),
            Constraint::Ratio(3, 10),
            Constraint::Ratio(3, 10),
        ])
        .areas(plots);
        (t, m, p)
    } else {
        let [t, b] =
            Layout::vertical([Constraint::Ratio(1, 2), Constraint::Ratio(1, 2)]).areas(plots);
        let [m, p] =
            Layout::horizontal([Constraint::Ratio(1, 2), Constraint::Ratio(1, 2)]).areas(b);
        (t, m, p)
    };
    loop_gains(ctx, r, l, &lf, &x, top, buf);
    match ctx.app.ui.freq_plot {
        FreqPlot::Tracking => tracking_plots(ctx, cur, &lf, &x, [mag, phase], buf),
        FreqPlot::Loop => loop_plots(ctx, r, l, &lf, &x, [mag, phase], buf),
        FreqPlot::Nyquist => nyquist(ctx, r, l, cur, mag.union(phase), buf),
    }
}

/// PI's and CLI's `yd → y`, magnitude and phase.
fn tracking_plots(
    ctx: &Ctx<'_>,
    cur: &FrequencyResponses,
    lf: &[f64],
    x: &Axis,
    [mag, phase]: [Rect; 2],
    buf: &mut Buffer,
) {
    let (x0, x1) = (x.min, x.max);
    let tracking = |what: &'static str, f: fn(Complex64) -> f64, range: (f64, f64), unit| {
        let th = ctx.theme;
        let mut title = vec![Span::styled(what, th.title())];
        let mut series = vec![Series::line(
            vec![(x0, 0.0), (x1, 0.0)],
            th.band(),
            BAND_GLYPH,
        )];
        for a in ctx.app.ui.view.shown() {
            let (g, s) = th.arch(a);
            title.push(Span::styled(format!(" {g} {}", a.name()), s));
            let pts = lf
                .iter()
                .zip(&cur.tracking[a])
                .map(|(&x, &z)| (x, f(z)))
                .collect();
            series.push(Series::line(pts, s, g));
        }
        title.push(Span::styled("  f [Hz], preview delay removed", th.dim()));
        (Line::from(title), series, range, unit)
    };
    for ((title, series, (lo, hi), unit), area) in [
        (tracking("yd -> y [dB]", db, (-40.0, 20.0), ""), mag),
        (
            tracking("yd -> y [deg]", phase_deg, (-180.0, 180.0), "deg"),
            phase,
        ),
    ] {
        plot_block(ctx, title, series, x, lo, hi, unit, area, buf);
    }
}

fn phase_deg(z: Complex64) -> f64 {
    wrap_degrees(z.arg().to_degrees())
}

/// The current case's loop: `∠C P` (the −180° line marked), and `|S|`, `|T|` with the
/// sensitivity peak `Ms = 1 / MM` named.
fn loop_plots(
    ctx: &Ctx<'_>,
    r: &Results,
    l: &Looped,
    lf: &[f64],
    x: &Axis,
    [upper, lower]: [Rect; 2],
    buf: &mut Buffer,
) {
    let Some(cur) = l.freq.get(ctx.app.selection.case) else {
        return;
    };
    let th = ctx.theme;
    let (x0, x1) = (x.min, x.max);
    let name = crate::report::printable(&r.study.cases()[ctx.app.selection.case].name);
    let phase: Vec<(f64, f64)> = lf
        .iter()
        .zip(&cur.loop_gain)
        .map(|(&x, &z)| (x, phase_deg(z)))
        .collect();
    let series = vec![
        Series::line(vec![(x0, -180.0), (x1, -180.0)], th.band(), BAND_GLYPH),
        Series::line(phase, th.pi(), '*'),
    ];
    let title = Line::from(vec![
        Span::styled("angle C P [deg]", th.title()),
        Span::styled(format!("  {name}  f [Hz]"), th.dim()),
    ]);
    plot_block(ctx, title, series, x, -180.0, 180.0, "deg", upper, buf);
    let curve = |v: Vec<Complex64>| -> Vec<(f64, f64)> {
        lf.iter().zip(&v).map(|(&x, &z)| (x, db(z))).collect()
    };
    // Drawn with S and T where the markers are glyphs, named in their colours.
    let (s_glyph, t_glyph) = ('S', 'T');
    let mut title = vec![
        Span::styled("|S|", th.pi()),
        Span::raw(" "),
        Span::styled("|T|", th.cli()),
        Span::styled(" dB", th.title()),
    ];
    if let Some(m) = modulus(ctx, l) {
        title.push(Span::styled(
            format!("  Ms {} dB @ {}", fixed2(-20.0 * m.value.log10()), hz(m.hz)),
            th.dim(),
        ));
    }
    let series = vec![
        Series::line(vec![(x0, 0.0), (x1, 0.0)], th.band(), BAND_GLYPH),
        Series::line(curve(cur.complementary_sensitivity()), th.cli(), t_glyph),
        Series::line(curve(cur.sensitivity()), th.pi(), s_glyph),
    ];
    plot_block(
        ctx,
        Line::from(title),
        series,
        x,
        -60.0,
        20.0,
        "",
        lower,
        buf,
    );
}

/// The current case's modulus margin (`min |1 + C P|`), as the metrics panel gives it.
fn modulus(ctx: &Ctx<'_>, l: &Looped) -> Option<crate::lti::Modulus> {
    l.analysis.margins.get(ctx.app.selection.case)?.modulus
}

/// The Nyquist plot of the current case's `C P` for `0 < f < fs/2` (its mirror dim),
/// in a window around −1 whose scale is the same on both axes (a terminal cell is twice
/// as tall as wide), the unit circle to read the phase margin off and −1 marked.
fn nyquist(
    ctx: &Ctx<'_>,
    r: &Results,
    l: &Looped,
    cur: &FrequencyResponses,
    area: Rect,
    buf: &mut Buffer,
) {
    let th = ctx.theme;
    let name = crate::report::printable(&r.study.cases()[ctx.app.selection.case].name);
    let mut title = vec![
        Span::styled("Nyquist C P", th.title()),
        Span::styled(format!("  {name}"), th.dim()),
        Span::styled("  X -1", th.cursor()),
    ];
    if let Some(m) = modulus(ctx, l) {
        title.push(Span::styled(
            format!("  MM {} @ {}", fixed2(m.value), hz(m.hz)),
            th.dim(),
        ));
    }
    title.push(Span::styled("  unit circle dim", th.dim()));
    let block = ctx.panel(Line::from(title), area.width);
    let inner = block.inner(area);
    block.render(area, buf);
    let (re, im) = nyquist_window(inner);
    let circle: Vec<(f64, f64)> = (0..=120)
        .map(|i| {
            let a = std::f64::consts::TAU * f64::from(i) / 120.0;
            (a.cos(), a.sin())
        })
        .collect();
    let positive: Vec<(f64, f64)> = cur.loop_gain.iter().map(|z| (z.re, z.im)).collect();
    let mirror: Vec<(f64, f64)> = cur.loop_gain.iter().map(|z| (z.re, -z.im)).collect();
    let mut series = vec![
        Series::line(vec![(re.0, 0.0), (re.1, 0.0)], th.band(), BAND_GLYPH),
        Series::line(vec![(0.0, im.0), (0.0, im.1)], th.band(), BAND_GLYPH),
        Series::line(circle, th.dim(), '.'),
        Series::line(mirror, th.dim(), ','),
        Series::line(positive, th.pi(), '*'),
        Series::glyphs(vec![(-1.0, 0.0)], th.cursor(), 'X'),
    ];
    // The frequency cursor's point on the curve.
    if let Some(f) = ctx.app.freq_cursor_hz() {
        let at = r.study.frequency_responses(ctx.app.selection.case, &[f]);
        if let Some(l) = at.loop_gain.first() {
            series.push(Series::glyphs(
                vec![(l.re, l.im)],
                th.cursor(),
                CURSOR_GLYPH,
            ));
        }
    }
    let rows = usize::from(inner.height.saturating_sub(2)).clamp(3, 6);
    let plot = Plot {
        x: Axis::nice(re.0, re.1, 5, trim_float),
        y: Axis::nice(im.0, im.1, rows, trim_float),
        series,
        markers: ctx.app.ui.markers,
        ascii: ctx.app.ui.ascii,
        axis_style: th.axis(),
    };
    (&plot).render(inner, buf);
}

/// The Nyquist window for a plot in `inner`: at least `Re ∈ [−2.5, 1.5]`,
/// `Im ∈ [−2, 2]`, one axis widened so a circle is drawn round (a terminal cell is
/// about twice as tall as wide), but by at most [`NYQUIST_WIDEST`]: a flat area keeps
/// the −1 neighbourhood readable rather than round.
fn nyquist_window(inner: Rect) -> ((f64, f64), (f64, f64)) {
    // The axes' labels and the x-label rows off (about).
    let cols = f64::from(inner.width.saturating_sub(6).max(1));
    let rows = f64::from(inner.height.saturating_sub(2).max(1));
    // Round: data per column `dx`, per row `2 dx`.
    let dx = (4.0 / cols).max(4.0 / (2.0 * rows));
    let w = (dx * cols).min(4.0 * NYQUIST_WIDEST);
    let h = (2.0 * dx * rows).min(4.0 * NYQUIST_WIDEST);
    ((-0.5 - w / 2.0, -0.5 + w / 2.0), (-h / 2.0, h / 2.0))
}

/// The most the Nyquist window is widened on one axis to keep a circle round.
const NYQUIST_WIDEST: f64 = 1.5;

/// Rows of the cursor readout (two borders, three lines).
const READOUT_ROWS: u16 = 5;
/// Rows from which the three plots are stacked.
const TALL: u16 = 30;
