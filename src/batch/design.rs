//! `--design`: the robust design of each preset (the profile, its shape parameter and td
//! that minimize the objective over the members), as a table, JSON or CSV.
//!
//! ```text
//! Disk drive, 4th-order NMP — robust design over 1000 population members (ZPETC)
//! objective p95 of ta; no actuator limit; 13 profiles × 29 td
//!
//! PI        profile           td     p95 ta [samples]  [ms]     peak |u|
//! optimum   s-curve 0.3       2.25   …
//! ```

use std::io::Write;

use super::{BatchError, Format, io_error};
use crate::{
    report::{self, design::DesignReport},
    robust::RobustSearch,
    study::Study,
};

/// The design of every study, in `format`; each study's work is held to `budget`
/// (members: `members` or the population's count).
pub fn run(
    studies: &[(String, Study)],
    members: Option<usize>,
    budget: f64,
    format: Format,
    out: &mut dyn Write,
) -> Result<(), BatchError> {
    let mut total = 0.0;
    let mut jobs = Vec::new();
    for (id, s) in studies {
        let count = members.unwrap_or_else(|| s.design_members());
        let work = RobustSearch::new(s).work(count);
        total += work;
        if total > budget {
            return Err(BatchError::core(
                id,
                crate::error::Error::OverBudget {
                    what: format!("the robust design of {:?}", s.name()),
                    members: count,
                    per_member: work / count.max(1) as f64,
                    work: total,
                    budget,
                },
            ));
        }
        jobs.push((id, s, count));
    }
    let reports: Vec<DesignReport> = jobs
        .iter()
        .map(|(id, s, count)| DesignReport::new(id, s, &RobustSearch::new(s).run(*count)))
        .collect();
    let text = match format {
        Format::Table => reports
            .iter()
            .map(report::text::design::table)
            .collect::<Vec<_>>()
            .join("\n"),
        Format::Json => report::json::to_string_pretty(&reports)
            .map(|s| format!("{s}\n"))
            .map_err(BatchError::json)?,
        Format::Csv => report::csv::design_string(&reports),
    };
    out.write_all(text.as_bytes()).map_err(io_error)
}
