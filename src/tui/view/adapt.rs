//! Screen 7: seeks that learn, on the selected case at the selected td. Above, `ta` seek by
//! seek for the model learner (the architecture's glyph), the model learner that chooses
//! its td as well (`#` PI, `@` CLI) and ILC (`+` PI, `x` CLI) against the oracle (`.`); in
//! the middle, the true position of the seek under the cursor for each run; below, that
//! seek's figures, the model learners' estimate and the td model-td ran it at. `←`/`→`
//! step through the seeks.
//!
//! ```text
//! +- ta [samples] per seek: PI model * PI model-td # PI ilc +, ... . oracle ---+
//! | 20|*                                                                      |
//! | 10| ******* . . .                                                         |
//! +- y at seek 3 -------------------------------------------------------------+
//! +- seek 3/10 (<> step), ta in samples, noise 0.1 % --------------------------+
//! | PI  model    ta 10  oracle 10  fixed 20  designed from mode0.hz 40         |
//! | PI  model-td ta  9  oracle 10  fixed 20  at td 1.25, designed from ...     |
//! +---------------------------------------------------------------------------+
//! ```

use ratatui::{
    buffer::Buffer,
    layout::{Constraint, Layout, Rect},
    text::{Line, Span},
    widgets::{Paragraph, Widget, Wrap},
};

use super::{Ctx, trim_float};
use crate::{
    adapt::{AdaptBetween, AdaptResult, Learner, LearnerRun},
    inverse::Arch,
    tui::{
        app::ADAPT_NOISE,
        results::Results,
        theme::{BAND_GLYPH, YD_GLYPH},
        widgets::plot::{Axis, Plot, Series},
    },
};

/// The glyph of a learner's trace for an architecture: the model learner takes the
/// architecture's own, the others their own pair, so that without colour every run is
/// told apart.
fn learner_glyph(learner: Learner, arch: Arch, own: char) -> char {
    match (learner, arch) {
        (Learner::Ilc, Arch::Pi) => '+',
        (Learner::Ilc, Arch::Cli) => 'x',
        (Learner::ModelTd, Arch::Pi) => '#',
        (Learner::ModelTd, Arch::Cli) => '@',
        (Learner::Shaping, Arch::Pi) => '%',
        (Learner::Shaping, Arch::Cli) => '&',
        (Learner::Model, _) => own,
    }
}

pub(super) fn render(ctx: &Ctx<'_>, r: &Results, area: Rect, buf: &mut Buffer) {
    let result = match r.adapt.as_ref().map(|(_, _, a)| a) {
        Some(Ok(a)) => a,
        Some(Err(e)) => {
            message(
                ctx,
                &format!("Seeks that learn cannot run on this bench: {e}."),
                area,
                buf,
            );
            return;
        }
        None => {
            message(
                ctx,
                "The seeks have not run (see the status line).",
                area,
                buf,
            );
            return;
        }
    };
    let k = ctx.app.adapt_seek.min(
        result
            .runs
            .first()
            .map_or(0, |x| x.seeks.len())
            .saturating_sub(1),
    );
    let lines = table(ctx, result, k);
    let rows = (lines.len() as u16 + 2).min(area.height / 3);
    let [top, mid, bottom] = Layout::vertical([
        Constraint::Ratio(1, 2),
        Constraint::Ratio(1, 2),
        Constraint::Length(rows),
    ])
    .areas(area);
    per_seek(ctx, result, k, top, buf);
    position(ctx, r, result, k, mid, buf);
    Paragraph::new(ctx.clip(lines, area.width.saturating_sub(2)))
        .block(ctx.panel(
            format!(
                // Short enough for the panel at 80 columns (the header names the method).
                "seek {}/{} ({} step), ta in samples, noise {} %",
                k + 1,
                result.runs.first().map_or(0, |x| x.seeks.len()),
                ctx.sym("←→", "<>"),
                trim_float(100.0 * ADAPT_NOISE),
            ),
            bottom.width,
        ))
        .render(bottom, buf);
}

fn message(ctx: &Ctx<'_>, msg: &str, area: Rect, buf: &mut Buffer) {
    Paragraph::new(msg.to_string())
        .wrap(Wrap { trim: false })
        .block(ctx.block("adapt"))
        .render(area, buf);
}

fn runs<'a>(ctx: &Ctx<'_>, a: &'a AdaptResult) -> Vec<&'a LearnerRun> {
    let shown: Vec<Arch> = ctx.app.ui.view.shown().collect();
    a.runs.iter().filter(|r| shown.contains(&r.arch)).collect()
}

/// `ta` seek by seek, every run, and the oracle.
fn per_seek(ctx: &Ctx<'_>, a: &AdaptResult, k: usize, area: Rect, buf: &mut Buffer) {
    let th = ctx.theme;
    let grid = matches!(a.between, Some(AdaptBetween::Judged(_)));
    // On the grid where the run judges between the samples, else at the samples.
    let judged = |at: crate::seek::SettleTime, between: Option<f64>| {
        if grid {
            between
        } else {
            at.samples().map(|t| t as f64)
        }
    };
    let mut title = vec![Span::styled(
        if grid {
            "ta between the samples [samples] per seek: "
        } else {
            "ta [samples] per seek: "
        },
        th.text(),
    )];
    let mut series = Vec::new();
    let mut y_max = 1.0_f64;
    let n = a.runs.first().map_or(0, |x| x.seeks.len());
    for run in runs(ctx, a) {
        let (g, s) = th.arch(run.arch);
        let glyph = learner_glyph(run.learner, run.arch, g);
        let pts: Vec<(f64, f64)> = run
            .seeks
            .iter()
            .enumerate()
            .filter_map(|(i, x)| judged(x.ta, x.ta_between).map(|t| ((i + 1) as f64, t)))
            .collect();
        y_max = pts.iter().map(|p| p.1).fold(y_max, f64::max);
        title.push(Span::styled(
            format!("{} {} {glyph}  ", run.arch.name(), run.learner.name()),
            s,
        ));
        series.push(Series::line(pts, s, glyph));
        if run.learner == Learner::Model {
            let oracle: Vec<(f64, f64)> = run
                .seeks
                .iter()
                .enumerate()
                .filter_map(|(i, x)| {
                    judged(x.oracle, x.oracle_between).map(|t| ((i + 1) as f64, t))
                })
                .collect();
            series.insert(0, Series::glyphs(oracle, th.reference(), YD_GLYPH));
        }
    }
    title.push(Span::styled(format!("{YD_GLYPH} oracle"), th.dim()));
    series.push(Series::line(
        vec![((k + 1) as f64, 0.0), ((k + 1) as f64, y_max * 1.1)],
        th.cursor(),
        '|',
    ));
    let block = ctx.panel(Line::from(title), area.width);
    let inner = block.inner(area);
    block.render(area, buf);
    let plot = Plot {
        // Whole seeks at an even step (1, 2 or 5 seeks).
        x: Axis::nice(1.0, n.max(2) as f64, n.clamp(2, 6), |v| {
            trim_float(v.round())
        }),
        y: Axis::nice(0.0, y_max * 1.1, 3, |v| trim_float(v.round())),
        series,
        markers: ctx.app.ui.markers,
        ascii: ctx.app.ui.ascii,
        axis_style: th.axis(),
    };
    (&plot).render(inner, buf);
}

/// The true position of seek `k` of every run, with the band.
fn position(ctx: &Ctx<'_>, r: &Results, a: &AdaptResult, k: usize, area: Rect, buf: &mut Buffer) {
    let th = ctx.theme;
    let d = r.study.distance();
    let unit = r.study.time_unit();
    let window = (a.trajectory.length() as f64 * 4.0 + 4.0 * unit) as usize;
    let block = ctx.panel(format!("y at seek {} [units of time]", k + 1), area.width);
    let inner = block.inner(area);
    block.render(area, buf);
    let mut series = Vec::new();
    let (mut lo, mut hi) = (0.0_f64.min(d), 0.0_f64.max(d));
    let band = r.study.band_width();
    for edge in [d - band, d + band] {
        series.push(Series::line(
            vec![(0.0, edge), (window as f64 / unit, edge)],
            th.band(),
            BAND_GLYPH,
        ));
    }
    for run in runs(ctx, a) {
        let Some(seek) = run.seeks.get(k) else {
            continue;
        };
        let (g, s) = th.arch(run.arch);
        let glyph = learner_glyph(run.learner, run.arch, g);
        let pts: Vec<(f64, f64)> = seek
            .y
            .iter()
            .take(window)
            .enumerate()
            .map(|(i, &y)| (i as f64 / unit, y))
            .collect();
        for p in &pts {
            lo = lo.min(p.1);
            hi = hi.max(p.1);
        }
        series.push(Series::line(pts, s, glyph));
    }
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return;
    }
    let plot = Plot {
        x: Axis::nice(0.0, window as f64 / unit, 6, super::sig_trim),
        y: Axis::linear(lo, hi, 3, |v| trim_float((v * 100.0).round() / 100.0)),
        series,
        markers: ctx.app.ui.markers,
        ascii: ctx.app.ui.ascii,
        axis_style: th.axis(),
    };
    (&plot).render(inner, buf);
}

/// Seek `k`'s figures, run by run.
fn table(ctx: &Ctx<'_>, a: &AdaptResult, k: usize) -> Vec<Line<'static>> {
    let th = ctx.theme;
    let ta = |t: crate::seek::SettleTime| t.samples().map_or("n/s".into(), |k| k.to_string());
    let grid = match &a.between {
        Some(AdaptBetween::Judged(m)) => Some(*m),
        _ => None,
    };
    // On the grid, then at the samples in brackets, where the run judges between them.
    let both = |at: crate::seek::SettleTime, between: Option<Option<f64>>| match between {
        Some(b) => format!(
            "{} [{}]",
            b.map_or("n/s".into(), |t| trim_float((t * 100.0).round() / 100.0)),
            ta(at)
        ),
        None => ta(at),
    };
    let mut lines = Vec::new();
    for run in runs(ctx, a) {
        let Some(s) = run.seeks.get(k) else { continue };
        let on_grid = |v: Option<f64>| grid.map(|_| v);
        let fixed = a.fixed[run.arch].get(k).copied().map_or("-".into(), |t| {
            both(
                t,
                on_grid(a.fixed_between[run.arch].get(k).copied().flatten()),
            )
        });
        let estimate = if matches!(run.learner, Learner::Model | Learner::ModelTd) {
            let v: Vec<String> = a
                .names
                .iter()
                .zip(&s.params)
                .map(|(n, v)| format!("{n} {}", trim_float(*v)))
                .collect();
            format!("  designed from {}", v.join(", "))
        } else {
            String::new()
        };
        // The td the seek ran at, where the learner chose it.
        let at = s
            .value
            .map_or(String::new(), |v| format!("  at td {}", trim_float(v)));
        lines.push(Line::from(vec![
            Span::styled(
                format!("{:<4}{:<9}", run.arch.name(), run.learner.name()),
                th.arch(run.arch).1,
            ),
            Span::styled(
                format!(
                    "ta {:>4}  oracle {:>4}  fixed {:>4}{at}{estimate}",
                    both(s.ta, on_grid(s.ta_between)),
                    both(s.oracle, on_grid(s.oracle_between)),
                    fixed
                ),
                th.text(),
            ),
        ]));
    }
    lines.extend(notes(ctx, a));
    lines
}

/// Under the table: the nominal and true parameters, what the oracle is, and where the
/// seeks are judged.
fn notes(ctx: &Ctx<'_>, a: &AdaptResult) -> Vec<Line<'static>> {
    let th = ctx.theme;
    let mut out = Vec::new();
    let nominal: Vec<String> = a
        .names
        .iter()
        .zip(&a.nominal)
        .map(|(n, v)| format!("{n} {}", trim_float(*v)))
        .collect();
    let truth = a.truth.as_ref().map_or(
        "the case's parameters are not drawn (w opens a population member)".to_string(),
        |t| {
            let v: Vec<String> = a
                .names
                .iter()
                .zip(t)
                .map(|(n, v)| format!("{n} {}", trim_float(*v)))
                .collect();
            format!("truth {}", v.join(", "))
        },
    );
    out.push(Line::from(Span::styled(
        format!(
            "nominal {}; {truth}; oracle: designed from the true plant",
            nominal.join(", ")
        ),
        th.dim(),
    )));
    // The oracle inverts the true plant approximately (ZPETC); a learned input is not
    // bound by that approximation.
    let ilc_beats = a.runs.iter().any(|run| {
        run.learner == crate::adapt::Learner::Ilc
            && run
                .seeks
                .last()
                .is_some_and(|s| s.ta.samples() < s.oracle.samples() && s.ta.is_settled())
    });
    if ilc_beats {
        out.push(Line::from(Span::styled(
            "ILC can beat the oracle: it learns u itself, the oracle inverts approximately"
                .to_string(),
            th.dim(),
        )));
    }
    match &a.between {
        Some(AdaptBetween::Judged(m)) => out.push(Line::from(Span::styled(
            format!(
                "ta on the true head between the samples, {m} points per sample [at the samples]"
            ),
            th.dim(),
        ))),
        Some(AdaptBetween::AtSamplesOnly(why)) => out.push(Line::from(Span::styled(
            format!("judged at the samples only: the true plant {why}"),
            th.dim(),
        ))),
        None => {}
    }
    out
}
