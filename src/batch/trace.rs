//! `--trace`: one seek sample by sample; `--freq`: a case's frequency responses.

use std::io::Write;

use serde::Serialize;

use super::{BatchError, Format, TraceRequest, io_error};
use crate::{
    lti::{Complex64, margins::wrap_degrees},
    report::{fixed, seek as seek_report},
    study::Study,
};

/// Points of the `--freq` log grid.
pub const FREQ_POINTS: usize = 400;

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

#[derive(Serialize)]
struct FreqJson<'a> {
    schema: &'static str,
    preset: &'a str,
    case: &'a str,
    method: String,
    hz: Vec<f64>,
    loop_mag_db: Vec<f64>,
    loop_phase_deg: Vec<f64>,
    pi_mag_db: Vec<f64>,
    pi_phase_deg: Vec<f64>,
    cli_mag_db: Vec<f64>,
    cli_phase_deg: Vec<f64>,
}

fn db(v: &[Complex64]) -> Vec<f64> {
    v.iter().map(|z| 20.0 * z.norm().log10()).collect()
}

fn deg(v: &[Complex64]) -> Vec<f64> {
    v.iter()
        .map(|z| wrap_degrees(z.arg().to_degrees()))
        .collect()
}

/// Print a case's loop gain and PI/CLI `yd → y` (preview delay removed) on a log grid,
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
        study.frequency_grid(FREQ_POINTS)
    } else {
        hz.to_vec()
    };
    let fr = study.frequency_responses(i, &hz);
    let doc = FreqJson {
        schema: "seekbench.freq/1",
        preset: id,
        case,
        method: study.design().method_label(),
        hz: fr.hz.clone(),
        loop_mag_db: db(&fr.loop_gain),
        loop_phase_deg: deg(&fr.loop_gain),
        pi_mag_db: db(&fr.tracking.pi),
        pi_phase_deg: deg(&fr.tracking.pi),
        cli_mag_db: db(&fr.tracking.cli),
        cli_phase_deg: deg(&fr.tracking.cli),
    };
    if format == Format::Json {
        let text = crate::report::json::to_string(&doc).map_err(BatchError::json)?;
        return writeln!(out, "{text}").map_err(io_error);
    }
    let mut w = std::io::BufWriter::new(out);
    let rows = (|| -> std::io::Result<()> {
        writeln!(w, "# seekbench frequency responses ({})", doc.schema)?;
        writeln!(
            w,
            "# preset: {}; case: {}; inversion: {}",
            crate::report::printable(id),
            crate::report::printable(case),
            doc.method
        )?;
        writeln!(
            w,
            "hz,loop_mag_db,loop_phase_deg,pi_mag_db,pi_phase_deg,cli_mag_db,cli_phase_deg"
        )?;
        for j in 0..doc.hz.len() {
            writeln!(
                w,
                "{},{},{},{},{},{},{}",
                crate::report::num(doc.hz[j]),
                fixed(doc.loop_mag_db[j], 6),
                fixed(doc.loop_phase_deg[j], 6),
                fixed(doc.pi_mag_db[j], 6),
                fixed(doc.pi_phase_deg[j], 6),
                fixed(doc.cli_mag_db[j], 6),
                fixed(doc.cli_phase_deg[j], 6)
            )?;
        }
        w.flush()
    })();
    rows.map_err(io_error)
}
