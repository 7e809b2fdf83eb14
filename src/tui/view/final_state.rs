//! Screen 8: final-state control, the NSS benchmark's question. The inputs `fsc`,
//! `fsc-shaped` and `fsc-robust` at every N of the sweep, feedforward alone, each member
//! judged on the continuous output at 10 points per sample: each method's best row, the
//! residual vibration of its worst member, then every N as far as the screen holds —
//! the same table `--batch ID --final-state --open-loop` prints, from the same report.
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
    layout::Rect,
    text::Line,
    widgets::{Paragraph, Widget, Wrap},
};

use super::Ctx;
use crate::{
    report::{feedforward::FeedforwardReport, text::feedforward::table},
    tui::results::{Results, Work},
};

pub(super) fn render(ctx: &Ctx<'_>, r: &Results, area: Rect, buf: &mut Buffer) {
    let Some(done) = r.final_state.done() else {
        waiting(ctx, r, area, buf);
        return;
    };
    let report = FeedforwardReport::new(r.study.name(), &r.study, done);
    // The bench's name is on the header bar, the column legend in docs/formats.md.
    let text = table(&report);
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
        lines.push(Line::raw(
            "more rows below: every N with --batch --final-state --open-loop",
        ));
    }
    let title = format!(
        "final-state control: feedforward alone on {} members, judged at {} points per sample",
        report.members.len(),
        report.intersample
    );
    Paragraph::new(ctx.clip(lines, area.width.saturating_sub(2)))
        .block(ctx.block(title))
        .render(area, buf);
}

/// Why there is nothing to show yet.
fn waiting(ctx: &Ctx<'_>, r: &Results, area: Rect, buf: &mut Buffer) {
    let msg = if let Work::Running(_) = &r.final_state {
        "Designing fsc, fsc-shaped and fsc-robust inputs at every N of the sweep and judging \
         each member between the samples, feedforward alone. The bench stays live; switching \
         preset, band or method cancels the run."
            .to_string()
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
