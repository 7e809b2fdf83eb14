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

/// One seek to trace: `method`'s input of `steps` steps on a judged `member`.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceRequest {
    /// How the seek runs and is judged.
    pub options: Options,
    /// The method.
    pub method: FscMethod,
    /// The member (its name or `#index`).
    pub member: String,
    /// Input steps N.
    pub steps: usize,
}

/// The final-state-control seeks of every study (only `only`'s rows, if given), in
/// `format`.
pub fn run(
    studies: &[(String, Study)],
    options: Options,
    only: Option<FscMethod>,
    budget: f64,
    format: Format,
    out: &mut dyn Write,
) -> Result<(), BatchError> {
    // Every study's work estimated before any runs, and refused above the budget.
    let mut total = 0.0;
    for (id, s) in studies {
        let run = FeedforwardRun::new(s, options).map_err(|e| BatchError::core(id, e))?;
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
        let mut res = FeedforwardRun::new(s, options)
            .and_then(|r| r.run())
            .map_err(|e| BatchError::core(id, e))?;
        if let Some(m) = only.map(SeekMethod::Fsc) {
            res.rows.retain(|r| r.method == m);
            res.skipped.retain(|r| r.method == m);
            res.residuals.retain(|r| r.0 == m);
        }
        reports.push(FeedforwardReport::new(id, s, &res));
    }
    let text = match format {
        Format::Table => reports
            .iter()
            .map(report::text::feedforward::table)
            .collect::<Vec<_>>()
            .join("\n"),
        Format::Json => report::json::to_string_pretty(&reports)
            .map(|s| format!("{s}\n"))
            .map_err(BatchError::json)?,
        Format::Csv => report::csv::feedforward_string(&reports),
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
    let t = FeedforwardRun::new(study, req.options)
        .and_then(|r| r.trace(req.method, &req.member, req.steps))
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
                "{id} — {} N {} on {} ({}), judged at {m} points per sample: seek time {seek} \
                 samples\n{:>10}  {:>22}  {:>22}\n",
                req.method.key(),
                req.steps,
                report::printable(&t.member),
                if req.options.open_loop {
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
                "steps": req.steps,
                "member": t.member,
                "open_loop": req.options.open_loop,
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
