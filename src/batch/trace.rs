//! `--trace`: one seek sample by sample; `--freq`: a case's frequency responses.

use std::io::Write;

use super::{BatchError, Format, TraceRequest, io_error};
use crate::{report::seek as seek_report, study::Study};

fn case_index(study: &Study, case: &str) -> Result<usize, BatchError> {
    study.case_index(case).ok_or_else(|| {
        BatchError::Usage(format!(
            "no case named \"{case}\" in {}; its cases are: {}",
            study.name(),
            study
                .cases()
                .iter()
                .map(|c| format!("\"{}\"", c.name))
                .collect::<Vec<_>>()
                .join(", ")
        ))
    })
}

/// Print one seek: CSV (a `#` header naming preset, case, architecture, method, band and
/// sweep value, then `k,t_ms,yd,r,u_ff,u,y`), or JSON.
pub fn trace(
    id: &str,
    study: &Study,
    t: &TraceRequest,
    format: Format,
    out: &mut dyn Write,
) -> Result<(), BatchError> {
    if !(t.value.is_finite() && t.value > 0.0) {
        return Err(BatchError::Usage(format!(
            "--td must be a positive number of normalized units, not {}",
            crate::error::Short(t.value)
        )));
    }
    let case = case_index(study, &t.case)?;
    let seek = study
        .seek(case, t.arch, t.value)
        .map_err(|e| BatchError::core(id, e))?;
    let header = seek_report::SeekHeader::new(id, study, case, t.value, &seek);
    let written = if format == Format::Json {
        seek_report::write_json(out, &header, &seek)
    } else {
        seek_report::write_csv(out, &header, &seek)
    };
    written.map_err(io_error)
}

/// Print a case's loop gain, `|S|`, `|T|` and PI/CLI `yd → y` (preview delay removed) on a log grid,
/// or at the frequencies `hz`.
pub fn frequency(
    id: &str,
    study: &Study,
    case: &str,
    hz: &[f64],
    format: Format,
    out: &mut dyn Write,
) -> Result<(), BatchError> {
    let i = case_index(study, case)?;
    let nyquist = study.fs() / 2.0;
    let lowest = study.fs() * crate::limits::MIN_FREQUENCY_FRACTION;
    if let Some(f) = hz
        .iter()
        .find(|f| !(f.is_finite() && **f >= lowest && **f <= nyquist))
    {
        return Err(BatchError::Usage(format!(
            "--hz {}: a frequency must be from {} Hz ({} of the sample rate: below it \
             z = e^(jωT) cannot be told from 1) to Nyquist ({} Hz)",
            crate::error::Short(*f),
            crate::error::Short(lowest),
            crate::error::Short(crate::limits::MIN_FREQUENCY_FRACTION),
            crate::error::Short(nyquist)
        )));
    }
    let hz = if hz.is_empty() {
        study.frequency_grid(crate::report::freq::POINTS)
    } else {
        hz.to_vec()
    };
    let fr = study.frequency_responses(i, &hz);
    let doc = crate::report::freq::FreqReport::new(id, study, case, &fr);
    if format == Format::Json {
        let text = crate::report::json::to_string(&doc).map_err(BatchError::json)?;
        return writeln!(out, "{text}").map_err(io_error);
    }
    doc.write_csv(out).map_err(io_error)
}
