//! Screen 4: the z-plane (unit circle, plant poles and zeros with the uninvertible ones
//! marked apart, closed-loop poles) and the ZPETC filters: `n`, `d`, `Bu`, `Bu*`, `Bc`.

use ratatui::{
    buffer::Buffer,
    layout::{Constraint, Layout, Rect},
    text::{Line, Span},
    widgets::{Paragraph, Widget, Wrap},
};

use super::{Ctx, sig};
use crate::{
    lti::{Complex64, Poly},
    tui::{
        results::{Looped, Results},
        widgets::plot::{Axis, Plot, Series},
    },
};

/// `1 + 1.822 q + 1.139 q^2`.
fn poly_text(p: &Poly, ascii: bool) -> String {
    let mut terms = Vec::new();
    for (i, &c) in p.coeffs().iter().enumerate() {
        if c == 0.0 && p.degree() > 0 {
            continue;
        }
        let coef = sig(c);
        terms.push(match i {
            0 => coef,
            1 => format!("{coef} q"),
            _ if ascii => format!("{coef} q^{i}"),
            _ => format!("{coef} q{}", superscript(i)),
        });
    }
    terms.join(" + ").replace("+ -", "- ")
}

fn superscript(i: usize) -> String {
    const S: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    i.to_string()
        .chars()
        .filter_map(|c| c.to_digit(10).map(|d| S[d as usize]))
        .collect()
}

fn roots_text(z: &[Complex64]) -> String {
    if z.is_empty() {
        return "none".into();
    }
    z.iter()
        .filter(|p| p.im >= 0.0)
        .map(|p| {
            if p.im == 0.0 {
                sig(p.re)
            } else {
                format!("{}+/-{}j", sig(p.re), sig(p.im))
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

pub(super) fn render(ctx: &Ctx<'_>, r: &Results, l: &Looped, area: Rect, buf: &mut Buffer) {
    let [plane, text] =
        Layout::horizontal([Constraint::Percentage(45), Constraint::Percentage(55)]).areas(area);
    z_plane(ctx, r, l, plane, buf);
    filters(ctx, r, l, text, buf);
}

/// The farthest the z-plane reaches, in |re| and |im|.
const MAX_REACH: f64 = 3.0;

/// The z-plane's block with its legend: in the title where it fits, else on two rows
/// under the plot. Returns the plot's area.
fn framed(ctx: &Ctx<'_>, area: Rect, buf: &mut Buffer) -> Rect {
    let th = ctx.theme;
    let items = [
        Span::styled(" x Po poles", th.pi()),
        Span::styled(" o zeros", th.cli()),
        Span::styled(" @ uninvertible", th.error()),
        Span::styled(" + closed loop", th.cursor()),
    ];
    let legend_w: usize = items.iter().map(Span::width).sum::<usize>() + 10;
    let below = legend_w > usize::from(area.width.saturating_sub(2));
    let title = if below {
        Line::styled("z-plane", th.title())
    } else {
        let mut spans = vec![Span::styled("z-plane ", th.title())];
        spans.extend(items.iter().cloned());
        Line::from(spans)
    };
    let block = ctx.panel(title, area.width);
    let inner = block.inner(area);
    block.render(area, buf);
    if below && inner.height > 8 {
        let [plot, legend] =
            Layout::vertical([Constraint::Min(0), Constraint::Length(3)]).areas(inner);
        let rows = vec![
            Line::from(items[..2].to_vec()),
            Line::from(items[2].clone()),
            Line::from(items[3].clone()),
        ];
        Paragraph::new(ctx.clip(rows, legend.width)).render(legend, buf);
        plot
    } else {
        inner
    }
}

fn z_plane(ctx: &Ctx<'_>, r: &Results, l: &Looped, area: Rect, buf: &mut Buffer) {
    let th = ctx.theme;
    let d = &r.study.design();
    let part = d.partition();
    // The plot reaches |z| = 3 at most (farther, the unit circle would shrink to a dot);
    // what lies beyond is drawn on the edge and named in the title.
    let all: Vec<(char, Complex64)> = d
        .nominal()
        .poles
        .iter()
        .map(|z| ('x', *z))
        .chain(part.invertible.iter().map(|z| ('o', *z)))
        .chain(part.uninvertible.iter().map(|z| ('@', *z)))
        .chain(l.loop_poles.iter().map(|z| ('+', *z)))
        .collect();
    let off: Vec<String> = all
        .iter()
        .filter(|(_, z)| (z.re.abs().max(z.im.abs()) > MAX_REACH) && z.im >= 0.0)
        .map(|(g, z)| format!("{g} {}", crate::error::ZFmt(*z)))
        .collect();
    let inner = framed(ctx, area, buf);
    if inner.width < 8 || inner.height < 5 {
        return;
    }
    // Cells are about twice as tall as wide: scale the axes so the unit circle looks
    // round, and wide enough for every marked point (up to |z| = 3).
    let aspect = f64::from(inner.width) * 0.5 / f64::from(inner.height.max(1));
    let reach = d
        .nominal()
        .poles
        .iter()
        .chain(&part.invertible)
        .chain(&part.uninvertible)
        .chain(&l.loop_poles)
        .flat_map(|z| [z.re.abs(), z.im.abs()])
        .fold(1.0_f64, f64::max)
        .min(MAX_REACH)
        * 1.15;
    let (x_half, y_half) = if reach * aspect >= reach {
        (reach * aspect, reach)
    } else {
        (reach, reach / aspect)
    };
    let circle: Vec<(f64, f64)> = (0..=120)
        .map(|i| {
            let t = std::f64::consts::TAU * f64::from(i) / 120.0;
            (t.cos(), t.sin())
        })
        .collect();
    // A point beyond the plot is drawn where the ray to it leaves the plot.
    let edge = |z: &Complex64| {
        let over = (z.re.abs() / x_half).max(z.im.abs() / y_half);
        if over > 1.0 {
            let s = 0.999 / over;
            (z.re * s, z.im * s)
        } else {
            (z.re, z.im)
        }
    };
    let pts = |v: &[Complex64]| v.iter().map(edge).collect::<Vec<_>>();
    let series = vec![
        Series::line(vec![(-x_half, 0.0), (x_half, 0.0)], th.dim(), '-'),
        Series::line(vec![(0.0, -y_half), (0.0, y_half)], th.dim(), ':'),
        Series::line(circle, th.reference(), '.'),
        Series::glyphs(pts(&l.loop_poles), th.cursor(), '+'),
        Series::glyphs(pts(&d.nominal().poles), th.pi(), 'x'),
        Series::glyphs(pts(&part.invertible), th.cli(), 'o'),
        Series::glyphs(pts(&part.uninvertible), th.error(), '@'),
    ];
    let plot = Plot {
        x: Axis::linear(-x_half, x_half, 3, |v| format!("{v:.1}")),
        y: Axis::linear(-y_half, y_half, 3, |v| format!("{v:.1}")),
        series,
        markers: ctx.app.ui.markers,
        ascii: ctx.app.ui.ascii,
        axis_style: th.axis(),
    };
    (&plot).render(inner, buf);
    if !off.is_empty() {
        // Named on the plot's top row, over the axis labels' side.
        let note = format!("off plot, on its edge: {}", off.join(", "));
        let note = if ctx.app.ui.ascii {
            note.replace('±', "+/-")
        } else {
            note
        };
        buf.set_stringn(inner.x, inner.y, note, inner.width as usize, th.error());
    }
}

fn filters(ctx: &Ctx<'_>, r: &Results, l: &Looped, area: Rect, buf: &mut Buffer) {
    let th = ctx.theme;
    let ascii = ctx.app.ui.ascii;
    let d = &r.study.design();
    let part = d.partition();
    let dagger = if ascii { "~" } else { "†" };
    let head = |t: String| Line::styled(t, th.title());
    let mut lines = vec![
        head(format!("Po: n = {} uninvertible, d = {}", d.n(), d.d())),
        Line::raw(format!(" Bu(q)  = {}", poly_text(&part.bu(), ascii))),
        Line::raw(format!(" Bu*(q) = {}", poly_text(&part.bu_star(), ascii))),
        Line::raw(format!(" Bu(1)  = {}", sig(part.bu_at_one()))),
        Line::raw(format!(" Bc(q)  = {}", poly_text(&part.bc(), ascii))),
        Line::raw(format!(
            " uninvertible |z| >= {}: {}",
            sig(part.radius),
            roots_text(&part.uninvertible)
        )),
        Line::raw(format!(" invertible: {}", roots_text(&part.invertible))),
        head(format!(
            "PI: Po{dagger} by {}, preview {}",
            d.method_label(),
            d.preview()
        )),
        Line::raw(format!(
            " poles: {}",
            roots_text(d.inverse().filter.poles())
        )),
        Line::raw(format!(" DC gain {}", sig(d.inverse().filter.dc_gain()))),
        head(format!(
            "CLI: HCLo{dagger} = C^-1 Po{dagger} + Po Po{dagger}"
        )),
        Line::raw(format!(
            " poles: {}",
            roots_text(&d.feedforward_poles(crate::inverse::Arch::Cli))
        )),
        head("closed loop, this case".to_string()),
        Line::raw(format!(
            " max |pole| {}",
            sig(l.loop_poles.iter().map(|p| p.norm()).fold(0.0, f64::max))
        )),
    ];
    if let Some(c) = r.study.cases().get(ctx.app.selection.case) {
        lines.push(Line::raw(format!(
            " plant poles: {}",
            roots_text(&c.plant.poles)
        )));
    }
    let block = ctx.block("inverse filters");
    Paragraph::new(lines)
        .wrap(Wrap { trim: false })
        .block(block)
        .render(area, buf);
}
