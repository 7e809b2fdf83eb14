//! `--final-state`: final-state-control seeks of each preset (`fsc`, `fsc-shaped`,
//! `fsc-robust` at every N of its sweep), feedforward alone (`--open-loop`) or through
//! the loop, judged between the samples (`--intersample M`), as a table, JSON or CSV.

use std::{fmt::Write as _, io::Write};

use super::{BatchError, Format, io_error};
use crate::{
    feedforward::{FeedforwardRun, FscMethod, Options, SeekMethod},
    report::{self, feedforward::FeedforwardReport},
    study::Study,
};

/// One seek to trace on a judged `member`: a final-state method's input of `value`
/// steps, or PI (CLI through the loop) at sweep value `value`.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceRequest {
    /// How the seek runs and is judged (a bench with `feedback: false` runs it
    /// feedforward alone whatever this says).
    pub options: Requested,
    /// The method.
    pub method: SeekMethod,
    /// The member (its name or `#index`).
    pub member: String,
    /// Input steps N of a final-state method (samples), or the sweep value `td` of PI
    /// and CLI (normalized units).
    pub value: f64,
}

/// What a final-state job prints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Output {
    /// Only this method's rows.
    pub only: Option<FscMethod>,
    /// The residual vibration's spectra, every bin, instead of the rows.
    pub residual: bool,
}

/// The final-state-control seeks of every study (only `what.only`'s rows, if given), in
/// `format`: feedforward alone for a bench without a loop, judged at the asked grid, the
/// bench's own, or 10 points per sample ([`Options::for_study`]).
pub fn run(
    studies: &[(String, Study)],
    options: Requested,
    what: Output,
    budget: f64,
    format: Format,
    out: &mut dyn Write,
) -> Result<(), BatchError> {
    // Every study's work estimated before any runs, and refused above the budget.
    let mut total = 0.0;
    for (id, s) in studies {
        let run =
            FeedforwardRun::new(s, options_for(s, options)).map_err(|e| BatchError::core(id, e))?;
        let work = run.work().map_err(|e| BatchError::core(id, e))?;
        total += work;
        if total > budget {
            let members = run.judged_count();
            return Err(BatchError::core(
                id,
                crate::error::Error::OverBudget {
                    what: format!("the final-state seeks of {:?}", s.name()),
                    members,
                    per_member: work / members.max(1) as f64,
                    work: total,
                    budget,
                },
            ));
        }
    }
    let mut reports = Vec::new();
    for (id, s) in studies {
        let mut res = FeedforwardRun::new(s, options_for(s, options))
            .and_then(|r| r.run())
            .map_err(|e| BatchError::core(id, e))?;
        if let Some(m) = what.only.map(SeekMethod::Fsc) {
            res.rows.retain(|r| r.method == m);
            res.skipped.retain(|r| r.method == m);
            res.residuals.retain(|r| r.0 == m);
        }
        reports.push(FeedforwardReport::new(id, s, &res));
    }
    let text = match (format, what.residual) {
        (Format::Table, false) => reports
            .iter()
            .map(report::text::feedforward::table)
            .collect::<Vec<_>>()
            .join("\n"),
        (Format::Table, true) => reports
            .iter()
            .map(report::text::feedforward::residual_table)
            .collect::<Vec<_>>()
            .join("\n"),
        (Format::Json, false) => report::json::to_string_pretty(&reports)
            .map(|s| format!("{s}\n"))
            .map_err(BatchError::json)?,
        (Format::Json, true) => {
            let v: Vec<serde_json::Value> = reports
                .iter()
                .map(|r| {
                    serde_json::json!({
                        "preset": r.preset,
                        "open_loop": r.open_loop,
                        "intersample": r.intersample,
                        "residual": r.residual,
                    })
                })
                .collect();
            report::json::to_string_pretty(&v)
                .map(|s| format!("{s}\n"))
                .map_err(BatchError::json)?
        }
        (Format::Csv, false) => report::csv::feedforward_string(&reports),
        (Format::Csv, true) => report::csv::residual_string(&reports),
    };
    out.write_all(text.as_bytes()).map_err(io_error)
}

/// One final-state-control seek, point by point on the judge's grid: `t` in samples, the
/// head position `y` and the plant input `u` (held for the sample, before the delay).
pub fn trace(
    id: &str,
    study: &Study,
    req: &TraceRequest,
    format: Format,
    out: &mut dyn Write,
) -> Result<(), BatchError> {
    let options = options_for(study, req.options);
    let t = FeedforwardRun::new(study, options)
        .and_then(|r| r.trace(req.method, &req.member, req.value))
        .map_err(|e| BatchError::core(id, e))?;
    let m = t.per_sample;
    let at = |i: usize| i as f64 / m as f64;
    let u_at = |i: usize| t.u.get(i / m).copied().unwrap_or(0.0);
    let seek = t
        .verdict
        .seek
        .map_or("not settled".to_string(), report::num);
    let text = match format {
        Format::Table => {
            let mut s = format!(
                "{id} — {} {} {} on {} ({}), judged at {m} points per sample: seek time {seek} \
                 samples\n{:>10}  {:>22}  {:>22}\n",
                req.method.key(),
                match req.method {
                    SeekMethod::Fsc(_) => "N",
                    SeekMethod::Paper(_) => "td",
                },
                report::num(req.value),
                report::printable(&t.member),
                if options.open_loop {
                    "feedforward alone"
                } else {
                    "through the loop"
                },
                "t [samples]",
                "y",
                "u"
            );
            for (i, y) in t.y.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "{:>10}  {:>22}  {:>22}",
                    report::fixed(at(i), 2),
                    report::num(*y),
                    report::num(u_at(i))
                );
            }
            s
        }
        Format::Csv => {
            let mut s = String::from("t_samples,y,u\n");
            for (i, y) in t.y.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "{},{},{}",
                    report::num(at(i)),
                    report::num(*y),
                    report::num(u_at(i))
                );
            }
            s
        }
        Format::Json => {
            let v = serde_json::json!({
                "preset": id,
                "method": req.method.key(),
                value_name(req.method): req.value,
                "member": t.member,
                "open_loop": options.open_loop,
                "per_sample": m,
                "seek_samples": t.verdict.seek,
                "seek_at_samples": t.verdict.sampled,
                "overshoot": t.verdict.overshoot,
                "peak_u": t.verdict.peak_u,
                "y": t.y,
                "u": t.u,
            });
            report::json::to_string_pretty(&v)
                .map(|s| format!("{s}\n"))
                .map_err(BatchError::json)?
        }
    };
    out.write_all(text.as_bytes()).map_err(io_error)
}

/// What a trace's value is: a final-state input's steps `N`, or PI's and CLI's `td`.
fn value_name(method: SeekMethod) -> &'static str {
    match method {
        SeekMethod::Fsc(_) => "steps",
        SeekMethod::Paper(_) => "td",
    }
}

/// `options` for `study` ([`Options::for_study`]).
pub fn options_for(study: &Study, options: Requested) -> Options {
    Options::for_study(study, options.intersample, options.open_loop)
}

/// What the command line asks of a final-state job.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Requested {
    /// Grid points per sample (`--intersample`), if given.
    pub intersample: Option<usize>,
    /// Feedforward alone (`--open-loop`).
    pub open_loop: bool,
}
