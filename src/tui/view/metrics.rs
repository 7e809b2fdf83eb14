//! The metrics panel: the sweep value and method, `ta` at it, overshoot and effort, the
//! step metrics (rise, peak, undershoot, settling extremes), the sweep's minimum and the
//! loop margins.

use ratatui::{
    buffer::Buffer,
    layout::Rect,
    text::{Line, Span},
    widgets::{Paragraph, Widget},
};

use super::{Ctx, hz, sig, ta_text, trim_float};
use crate::inverse::Arch;

pub(super) fn panel(ctx: &Ctx<'_>, area: Rect, buf: &mut Buffer) {
    let block = ctx.block("Metrics");
    let inner = block.inner(area);
    block.render(area, buf);
    let Some(r) = ctx.app.results.as_ref() else {
        return;
    };
    let app = ctx.app;
    let s = &r.study;
    let mut lines: Vec<Line> = Vec::new();
    let dim = ctx.theme.dim();
    let head = |t: &str| Line::styled(t.to_string(), ctx.theme.title());
    if let Some(td) = app.sweep_value() {
        let mut spans = vec![Span::raw(format!("{} {td:.2}", s.sweep_of().key()))];
        if let Some(l) = r.looped.as_ref() {
            let tm = l.seeks.pi.trajectory.duration;
            spans.push(Span::styled(format!("  Tm {tm:.2} smp"), dim));
        }
        lines.push(Line::from(spans));
    }
    // The method on a line of its own: a series' length would push the preview off.
    lines.push(Line::styled(s.design().method_label(), dim));
    lines.push(Line::styled(
        format!(
            " n {}  d {}  preview {} smp",
            s.design().n(),
            s.design().d(),
            s.design().preview()
        ),
        dim,
    ));
    let Some(l) = r.looped.as_ref() else {
        // A bench without a loop: its seeks are screen 8's.
        lines.push(head("no loop (feedback: false)"));
        lines.push(Line::raw(" seeks feedforward alone,"));
        lines.push(Line::raw(" u = u_ff: screen 8"));
        Paragraph::new(ctx.clip(lines, inner.width)).render(inner, buf);
        return;
    };
    lines.push(head("ta at this td [units (smp)]"));
    for a in Arch::ALL {
        let style = if a == Arch::Pi {
            ctx.theme.pi()
        } else {
            ctx.theme.cli()
        };
        let seek = l.seek(a);
        let edge = l
            .analysis
            .band_edge
            .get(ctx.app.selection.case)
            .and_then(|e| e[a].get(ctx.app.selection.sweep_index))
            .copied()
            .unwrap_or(false);
        lines.push(Line::from(vec![
            Span::styled(format!(" {:<4}", a.name()), style),
            Span::raw(ta_text(seek.settle, s.time_unit())),
            Span::styled(if edge { " edge" } else { "" }, ctx.theme.dim()),
        ]));
    }
    between_lines(ctx, l, &mut lines);
    // A band given in output units (the NSS benchmark's ±0.1 track) states the
    // overshoot in them too (its "< 0.5 track"); else in % of the move.
    let absolute = s.band_is_absolute();
    lines.push(head(if absolute {
        "overshoot [y] | peak |u|"
    } else {
        "overshoot | peak |u|"
    }));
    if l.unstable_pole().is_some() {
        lines.push(Line::styled(" unstable loop", ctx.theme.error()));
    }
    for a in Arch::ALL
        .into_iter()
        .filter(|_| l.unstable_pole().is_none())
    {
        let style = if a == Arch::Pi {
            ctx.theme.pi()
        } else {
            ctx.theme.cli()
        };
        let m = l.seek(a).metrics;
        lines.push(Line::from(vec![
            Span::styled(format!(" {:<4}", a.name()), style),
            Span::raw(if absolute {
                let over = m.overshoot_pct / 100.0 * s.distance().abs();
                format!("{:>8} | {}", sig(over), sig(m.peak_u))
            } else {
                format!("{:>6.2} % | {}", m.overshoot_pct, sig(m.peak_u))
            }),
        ]));
    }
    lines.push(Line::raw(format!(
        " peak |u_ff| {}",
        sig(l.seek(Arch::Pi).metrics.peak_u_ff)
    )));
    let mut step = Vec::new();
    step_lines(ctx, l, &mut step);
    let mut rest = Vec::new();
    sweep_and_margins(ctx, r, l, &mut rest);
    // The step metrics where they fit with the minimum and the margins (whose verdict
    // must stay in view); on a short terminal `--batch` prints them.
    if lines.len() + step.len() + rest.len() <= usize::from(inner.height) {
        lines.extend(step);
    }
    lines.extend(rest);
    Paragraph::new(ctx.clip(lines, inner.width)).render(inner, buf);
}

/// The seeks' step metrics as `stepinfo` gives them ([`crate::seek::StepInfo`]): rise
/// time, peak and its sample, undershoot; then the settling extremes.
fn step_lines(ctx: &Ctx<'_>, l: &crate::tui::results::Looped, lines: &mut Vec<Line<'static>>) {
    let head = |t: &str| Line::styled(t.to_string(), ctx.theme.title());
    let style = |a: Arch| {
        if a == Arch::Pi {
            ctx.theme.pi()
        } else {
            ctx.theme.cli()
        }
    };
    let level = |x: Option<f64>| x.map_or("-".to_string(), sig);
    lines.push(head("rise | peak @ | under [smp]"));
    for a in Arch::ALL {
        let txt = l.seek(a).metrics.step.map_or_else(
            || "-".to_string(),
            |m| {
                format!(
                    "{} | {} @{} | {:.2} %",
                    m.rise_samples.map_or("-".to_string(), |k| k.to_string()),
                    sig(m.peak),
                    m.peak_samples,
                    m.undershoot_pct
                )
            },
        );
        lines.push(Line::from(vec![
            Span::styled(format!(" {:<4}", a.name()), style(a)),
            Span::raw(txt),
        ]));
    }
    lines.push(head("settling min .. max"));
    for a in Arch::ALL {
        let txt = l.seek(a).metrics.step.map_or_else(
            || "-".to_string(),
            |m| format!("{} .. {}", level(m.settling_min), level(m.settling_max)),
        );
        lines.push(Line::from(vec![
            Span::styled(format!(" {:<4}", a.name()), style(a)),
            Span::raw(txt),
        ]));
    }
}

/// The minimum of the sweep and the loop margins, for the metrics panel.
fn sweep_and_margins(
    ctx: &Ctx<'_>,
    r: &crate::tui::results::Results,
    l: &crate::tui::results::Looped,
    lines: &mut Vec<Line<'static>>,
) {
    let app = ctx.app;
    let s = &r.study;
    let dim = ctx.theme.dim();
    let head = |t: &str| Line::styled(t.to_string(), ctx.theme.title());
    lines.push(head("min ta over the sweep"));
    if let Some(cs) = l.analysis.sweep.cases.get(app.selection.case) {
        for (arch, a) in cs.arch.iter() {
            let style = if arch == Arch::Pi {
                ctx.theme.pi()
            } else {
                ctx.theme.cli()
            };
            let txt = a.minimum.as_ref().map_or_else(
                || "not settled".to_string(),
                |m| {
                    let at: Vec<String> = m.at.iter().map(|v| trim_float(*v)).collect();
                    let limit = if m.at_sweep_limit { " (limit)" } else { "" };
                    let edge = l
                        .analysis
                        .band_edge
                        .get(app.selection.case)
                        .is_some_and(|e| {
                            a.ta.iter()
                                .zip(&e[arch])
                                .any(|(t, &x)| x && t.samples() == Some(m.samples))
                        });
                    let limit = if edge {
                        format!("{limit} edge")
                    } else {
                        limit.to_string()
                    };
                    format!(
                        "{:.2} @ {}{limit}",
                        m.samples as f64 / s.time_unit(),
                        at.join(",")
                    )
                },
            );
            lines.push(Line::from(vec![
                Span::styled(format!(" {:<4}", arch.name()), style),
                Span::raw(txt),
            ]));
        }
        if cs.unstable {
            lines.push(Line::styled(" closed loop UNSTABLE", ctx.theme.error()));
        }
    }
    // The verdict in the heading: margins read off an unstable loop are no robustness.
    match l.analysis.sweep.cases.get(app.selection.case) {
        Some(cs) if cs.unstable => lines.push(Line::from(vec![
            Span::styled("margins (all), ", ctx.theme.title()),
            Span::styled("UNSTABLE", ctx.theme.error()),
        ])),
        Some(_) => lines.push(head("margins (all), stable")),
        None => lines.push(head("loop margins (every one)")),
    }
    if let Some(m) = l.analysis.margins.get(app.selection.case) {
        if m.gain_crossovers.is_empty() {
            lines.push(Line::styled(" PM: no gain crossover", dim));
        }
        for c in &m.gain_crossovers {
            lines.push(Line::raw(format!(" PM {:.1} deg @ {}", c.margin, hz(c.hz))));
        }
        if let Some(dm) = m.delay_margins.iter().copied().reduce(f64::min) {
            lines.push(Line::raw(format!(" DM {dm:.2} smp (smallest)")));
        }
        if m.phase_crossovers.is_empty() {
            lines.push(Line::styled(" GM: no phase crossover", dim));
        }
        for c in &m.phase_crossovers {
            lines.push(Line::raw(format!(
                " GM {:.2} dB @ {}{}",
                c.margin,
                hz(c.hz),
                if c.endpoint.is_some() { " (end)" } else { "" }
            )));
        }
        if let Some(md) = m.modulus {
            lines.push(Line::raw(format!(" MM {:.3} @ {}", md.value, hz(md.hz))));
        }
    }
}

/// Judged between the samples: each architecture's settle time on the continuous head at
/// this td, flagged where the samples call it settled sooner.
fn between_lines(ctx: &Ctx<'_>, l: &crate::tui::results::Looped, lines: &mut Vec<Line<'_>>) {
    use crate::study::{BetweenSamples, CaseBetween};
    let Some(b) = l.analysis.between.as_ref() else {
        return;
    };
    let (case, j) = (ctx.app.selection.case, ctx.app.selection.sweep_index);
    lines.push(Line::styled(
        format!("between samples ({}/smp)", b.per_sample),
        ctx.theme.title(),
    ));
    match b.cases.get(case) {
        Some(CaseBetween::Judged(t)) => {
            for a in Arch::ALL {
                let style = if a == Arch::Pi {
                    ctx.theme.pi()
                } else {
                    ctx.theme.cli()
                };
                let fine = t[a].get(j).copied().flatten();
                let sampled = l.seek(a).settle.samples();
                let differs = BetweenSamples::differs(sampled, fine);
                lines.push(Line::from(vec![
                    Span::styled(format!(" {:<4}", a.name()), style),
                    Span::raw(fine.map_or("not settled".into(), |t| format!("{t:.1} smp"))),
                    Span::styled(if differs { " differs" } else { "" }, ctx.theme.error()),
                ]));
            }
        }
        _ => lines.push(Line::styled(" at the samples only", ctx.theme.dim())),
    }
}
