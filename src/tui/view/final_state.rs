//! Screen 8: final-state control, the NSS benchmark's question. The inputs `fsc`,
//! `fsc-shaped` and `fsc-robust` at every N of the sweep, and PI and CLI with the bench's
//! design, feedforward alone (or through the loop, `f`), each member judged on the
//! continuous output at the bench's grid or 10 points per sample: each method's best row,
//! the residual vibration of its worst member, then every N as far as the screen holds —
//! the same table `--batch ID --final-state [--open-loop]` prints, from the same report —
//! and, where there are rows for it, the residual vibration's spectra plotted.
//!
//! ```text
//! +- final-state control: feedforward alone, judged at 10 points per sample -+
//! | move 10, band ±0.1; times in samples (1 sample = 0.03788 ms); best: …    |
//! | best                                                                      |
//! |   method       N  worst  median  at samples  differ  overshoot  peak |u| …|
//! |   fsc-robust  18   16.5    14.9          17       0     0.1780   0.03000 …|
//! +---------------------------------------------------------------------------+
//! ```

use ratatui::{
    buffer::Buffer,
    layout::{Constraint, Layout, Rect},
    text::{Line, Span},
    widgets::{Paragraph, Widget, Wrap},
};

use super::Ctx;
use crate::{
    report::{
        feedforward::{FeedforwardReport, ResidualReport},
        text::feedforward::table,
    },
    tui::{
        results::{Results, Work},
        widgets::plot::{Axis, Plot, Series},
    },
};

/// Rows below which the screen is the table alone.
const PLOT_FROM_ROWS: u16 = 24;

pub(super) fn render(ctx: &Ctx<'_>, r: &Results, area: Rect, buf: &mut Buffer) {
    let Some(done) = r.final_state.done() else {
        waiting(ctx, r, area, buf);
        return;
    };
    let report = FeedforwardReport::new(r.study.name(), &r.study, done);
    if area.height >= PLOT_FROM_ROWS && !report.residual.is_empty() {
        let plot_rows = (area.height / 3).clamp(8, 16);
        let [top, bottom] =
            Layout::vertical([Constraint::Min(0), Constraint::Length(plot_rows)]).areas(area);
        rows(ctx, &report, r.study.feedback(), top, buf);
        spectra(ctx, &report, r.study.fs(), bottom, buf);
    } else {
        rows(ctx, &report, r.study.feedback(), area, buf);
    }
}

/// The table, as far as it fits, with a pointer to the batch job for the rest (and, on
/// a bench with a loop, to `f` for the other mode).
fn rows(ctx: &Ctx<'_>, report: &FeedforwardReport, has_loop: bool, area: Rect, buf: &mut Buffer) {
    // The bench's name is on the header bar, the column legend in docs/formats.md.
    let text = table(report);
    let mut lines: Vec<Line<'_>> = text
        .lines()
        .enumerate()
        .filter(|(i, _)| *i != 0 && *i != 2)
        .map(|(_, l)| {
            Line::raw(if ctx.app.ui.ascii {
                crate::report::ascii_fold(l)
            } else {
                l.to_string()
            })
        })
        .collect();
    let room = usize::from(area.height.saturating_sub(2));
    if lines.len() > room && room > 0 {
        lines.truncate(room - 1);
        lines.push(Line::raw(format!(
            "more rows below: every N with --batch --final-state{}",
            if report.open_loop { " --open-loop" } else { "" }
        )));
    }
    let title = format!(
        "final-state control: {} on {} members, judged {}{}",
        mode(report.open_loop),
        report.members.len(),
        if report.intersample == 1 {
            "at the samples".to_string()
        } else {
            format!("at {} points per sample", report.intersample)
        },
        if has_loop {
            format!("; f: {}", mode(!report.open_loop))
        } else {
            " (feedback: false)".to_string()
        },
    );
    Paragraph::new(ctx.clip(lines, area.width.saturating_sub(2)))
        .block(ctx.panel(title, area.width))
        .render(area, buf);
}

fn mode(open_loop: bool) -> &'static str {
    if open_loop {
        "feedforward alone"
    } else {
        "through the loop"
    }
}

/// The residual vibration of each method's best row (its worst member), from its seek
/// time to 10 ms later: amplitude against frequency, up to the sample rate (the
/// continuous output's spectrum goes on above the samples' Nyquist frequency).
fn spectra(ctx: &Ctx<'_>, report: &FeedforwardReport, fs: f64, area: Rect, buf: &mut Buffer) {
    let th = ctx.theme;
    let khz = fs / 1000.0;
    let shown = |v: &ResidualReport| -> Vec<(f64, f64)> {
        v.hz.iter()
            .zip(&v.amplitude)
            .filter(|(f, _)| **f <= fs)
            .map(|(f, a)| (f / 1000.0, *a))
            .collect()
    };
    let top = report
        .residual
        .iter()
        .flat_map(|v| shown(v).into_iter().map(|p| p.1))
        .fold(0.0_f64, f64::max);
    let top = if top > 0.0 { top } else { 1.0 };
    let mut title = vec![Span::styled(
        "residual vibration [output units] over f [kHz], from each best row's seek time, 10 ms:",
        th.title(),
    )];
    let mut series = Vec::new();
    for (i, v) in report.residual.iter().enumerate() {
        let glyph = char::from_digit(u32::try_from(i + 1).unwrap_or(9) % 10, 10).unwrap_or('#');
        let style = th.other(i);
        title.push(Span::styled(format!(" {glyph} {}", v.method), style));
        series.push(Series::line(shown(v), style, glyph));
    }
    let block = ctx.panel(Line::from(title), area.width);
    let inner = block.inner(area);
    block.render(area, buf);
    let rows = usize::from(inner.height.saturating_sub(2));
    let plot = Plot {
        x: Axis::nice(0.0, khz, 8, super::trim_float),
        y: Axis::nice(0.0, top, rows.clamp(2, 5), amplitude_label),
        series,
        markers: ctx.app.ui.markers,
        ascii: ctx.app.ui.ascii,
        axis_style: th.axis(),
    };
    (&plot).render(inner, buf);
}

/// An amplitude tick: its round value in as few digits as it needs (`0.005`, `0.01`,
/// `2e-5`), never rounded to 0.
fn amplitude_label(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() < 1e-4 {
        format!("{v:.0e}")
    } else {
        let s = format!("{v:.6}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// Why there is nothing to show yet.
fn waiting(ctx: &Ctx<'_>, r: &Results, area: Rect, buf: &mut Buffer) {
    let alone = !ctx.app.ui.through_loop || !r.study.feedback();
    let msg = if let Work::Running(_) = &r.final_state {
        format!(
            "Designing fsc, fsc-shaped and fsc-robust inputs at every N of the sweep and judging \
             each member between the samples, {}. The bench stays live; switching preset, \
             band or method cancels the run.",
            mode(alone)
        )
    } else if let Some(why) = r.final_state.refused() {
        format!("Final-state control was not run: {why}.")
    } else {
        "Final-state control has not run (see the status line).".to_string()
    };
    Paragraph::new(msg)
        .wrap(Wrap { trim: false })
        .block(ctx.block("final-state control"))
        .render(area, buf);
}
