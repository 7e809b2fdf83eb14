//! `--trace`: one seek sample by sample; `--freq`: a case's frequency responses.

use std::io::Write;

use serde::Serialize;

use super::{BatchError, Format, TraceRequest, fixed};
use crate::{lti::margins::wrap_degrees, study::Study};

/// Points of the `--freq` log grid.
pub const FREQ_POINTS: usize = 400;

fn io(e: &std::io::Error) -> BatchError {
    super::io_error(e)
}

fn case_index(study: &Study, case: &str) -> Result<usize, BatchError> {
    study.case_index(case).ok_or_else(|| {
        BatchError::BadInput(format!(
            "no case named \"{case}\" in {}; its cases are: {}",
            study.name,
            study
                .cases
                .iter()
                .map(|c| format!("\"{}\"", c.name))
                .collect::<Vec<_>>()
                .join(", ")
        ))
    })
}

#[derive(Serialize)]
struct TraceJson<'a> {
    schema: &'static str,
    preset: &'a str,
    case: &'a str,
    arch: &'static str,
    sweep_of: &'static str,
    value: f64,
    duration_samples: f64,
    horizon_samples: usize,
    settle_samples: Option<usize>,
    settle_ms: Option<f64>,
    settle: Option<f64>,
    k: Vec<usize>,
    t_ms: Vec<f64>,
    yd: &'a [f64],
    r: &'a [f64],
    u_ff: &'a [f64],
    u: &'a [f64],
    y: &'a [f64],
}

/// Print one seek: CSV `k,t_ms,yd,r,u_ff,u,y` (shortest round-trip precision), or JSON.
pub fn trace(
    id: &str,
    study: &Study,
    t: &TraceRequest,
    format: Format,
    out: &mut dyn Write,
) -> Result<(), BatchError> {
    if !(t.value.is_finite() && t.value > 0.0) {
        return Err(BatchError::BadInput(format!(
            "--td must be a positive number of normalized units, not {}",
            t.value
        )));
    }
    let case = case_index(study, &t.case)?;
    let seek = study
        .seek(case, t.arch, t.value)
        .map_err(|e| BatchError::BadInput(e.to_string()))?;
    let s = &seek.signals;
    let ms_per_sample = 1000.0 / study.fs;
    if format == Format::Json {
        let doc = TraceJson {
            schema: "seekbench.trace/1",
            preset: id,
            case: &t.case,
            arch: t.arch.key(),
            sweep_of: study.sweep_of.key(),
            value: t.value,
            duration_samples: seek.trajectory.duration,
            horizon_samples: seek.horizon.samples,
            settle_samples: seek.settle.samples(),
            settle_ms: seek.settle.ms(study.fs),
            settle: seek.settle.normalized(study.time_unit),
            k: (0..s.len()).collect(),
            t_ms: (0..s.len()).map(|k| k as f64 * ms_per_sample).collect(),
            yd: &s.yd,
            r: &s.r,
            u_ff: &s.u_ff,
            u: &s.u,
            y: &s.y,
        };
        let text = serde_json::to_string(&doc)
            .map_err(|e| BatchError::Io(format!("cannot encode JSON: {e}")))?;
        writeln!(out, "{text}").map_err(|e| io(&e))?;
        return Ok(());
    }
    let mut w = std::io::BufWriter::new(out);
    writeln!(w, "k,t_ms,yd,r,u_ff,u,y").map_err(|e| io(&e))?;
    for k in 0..s.len() {
        writeln!(
            w,
            "{k},{},{},{},{},{},{}",
            k as f64 * ms_per_sample,
            s.yd[k],
            s.r[k],
            s.u_ff[k],
            s.u[k],
            s.y[k]
        )
        .map_err(|e| io(&e))?;
    }
    w.flush().map_err(|e| io(&e))
}

#[derive(Serialize)]
struct FreqJson<'a> {
    schema: &'static str,
    preset: &'a str,
    case: &'a str,
    hz: Vec<f64>,
    loop_mag_db: Vec<f64>,
    loop_phase_deg: Vec<f64>,
    pi_mag_db: Vec<f64>,
    pi_phase_deg: Vec<f64>,
    cli_mag_db: Vec<f64>,
    cli_phase_deg: Vec<f64>,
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
    if let Some(f) = hz
        .iter()
        .find(|f| !(f.is_finite() && **f > 0.0 && **f < study.fs / 2.0))
    {
        return Err(BatchError::BadInput(format!(
            "--hz {f}: a frequency must be above 0 and below Nyquist ({} Hz)",
            study.fs / 2.0
        )));
    }
    let hz = if hz.is_empty() {
        study.frequency_grid(FREQ_POINTS)
    } else {
        hz.to_vec()
    };
    let fr = study.frequency_responses(i, &hz);
    let db = |v: &[num_complex::Complex64]| {
        v.iter()
            .map(|z| 20.0 * z.norm().log10())
            .collect::<Vec<_>>()
    };
    let deg = |v: &[num_complex::Complex64]| {
        v.iter()
            .map(|z| wrap_degrees(z.arg().to_degrees()))
            .collect::<Vec<_>>()
    };
    let doc = FreqJson {
        schema: "seekbench.freq/1",
        preset: id,
        case,
        hz: fr.hz.clone(),
        loop_mag_db: db(&fr.loop_gain),
        loop_phase_deg: deg(&fr.loop_gain),
        pi_mag_db: db(&fr.pi),
        pi_phase_deg: deg(&fr.pi),
        cli_mag_db: db(&fr.cli),
        cli_phase_deg: deg(&fr.cli),
    };
    if format == Format::Json {
        let text = serde_json::to_string(&doc)
            .map_err(|e| BatchError::Io(format!("cannot encode JSON: {e}")))?;
        return writeln!(out, "{text}").map_err(|e| io(&e));
    }
    let mut w = std::io::BufWriter::new(out);
    writeln!(
        w,
        "hz,loop_mag_db,loop_phase_deg,pi_mag_db,pi_phase_deg,cli_mag_db,cli_phase_deg"
    )
    .map_err(|e| io(&e))?;
    for j in 0..doc.hz.len() {
        writeln!(
            w,
            "{},{},{},{},{},{},{}",
            fixed(doc.hz[j], 6),
            fixed(doc.loop_mag_db[j], 6),
            fixed(doc.loop_phase_deg[j], 6),
            fixed(doc.pi_mag_db[j], 6),
            fixed(doc.pi_phase_deg[j], 6),
            fixed(doc.cli_mag_db[j], 6),
            fixed(doc.cli_phase_deg[j], 6)
        )
        .map_err(|e| io(&e))?;
    }
    w.flush().map_err(|e| io(&e))
}
