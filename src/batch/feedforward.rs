//! `--final-state`: final-state-control seeks of each preset (`fsc`, `fsc-shaped`,
//! `fsc-robust` at every N of its sweep), feedforward alone (`--open-loop`) or through
//! the loop, judged between the samples (`--intersample M`), as a table, JSON or CSV.

use std::io::Write;

use super::{BatchError, Format, io_error};
use crate::{
    feedforward::{FeedforwardRun, Options},
    report::{self, feedforward::FeedforwardReport},
    study::Study,
};

/// The final-state-control seeks of every study, in `format`.
pub fn run(
    studies: &[(String, Study)],
    options: Options,
    format: Format,
    out: &mut dyn Write,
) -> Result<(), BatchError> {
    let mut reports = Vec::new();
    for (id, s) in studies {
        let res = FeedforwardRun::new(s, options)
            .and_then(|r| r.run())
            .map_err(|e| BatchError::core(id, e))?;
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
