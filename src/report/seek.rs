//! One seek, sample by sample (`k, t_ms, yd, r, u_ff, u, y`), with a header that names
//! everything the numbers depend on: preset, case, architecture, inversion method, band
//! and sweep value. `--trace` and the bench's export both write it here, so the same seek
//! gives the same file, byte for byte.
//!
//! CSV: `#` comment lines (the header), then the column row and one row per sample, each
//! number in the shortest form that reads back to the same `f64`. JSON: schema
//! `seekbench.trace/1`, the same fields.

use std::io::{self, Write};

use serde::Serialize;

use super::num;
use crate::{inverse::Arch, seek::Seek, study::Study};

/// The JSON schema identifier of a trace.
pub const TRACE_SCHEMA: &str = "seekbench.trace/1";

/// What a seek trace is of.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeekHeader {
    /// Always [`TRACE_SCHEMA`].
    pub schema: &'static str,
    /// Preset id.
    pub preset: String,
    /// Bench name.
    pub name: String,
    /// Case name.
    pub case: String,
    /// `pi` or `cli`.
    pub arch: &'static str,
    /// Inversion method.
    pub method: String,
    /// The preview (wait before the seek moves), samples.
    pub preview: usize,
    /// Settle band, fraction of the move.
    pub band: f64,
    /// Its half-width in output units, when the bench gave it so.
    pub band_absolute: Option<f64>,
    /// `td` or `tm`.
    pub sweep_of: &'static str,
    /// The sweep value, normalized units.
    pub value: f64,
    /// Samples per normalized unit.
    pub time_unit_samples: f64,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Trajectory duration, samples.
    pub duration_samples: f64,
    /// Samples simulated.
    pub horizon_samples: usize,
    /// Settle time, samples (`null`: not settled).
    pub settle_samples: Option<usize>,
    /// Settle time, ms.
    pub settle_ms: Option<f64>,
    /// Settle time, normalized units.
    pub settle: Option<f64>,
}

impl SeekHeader {
    /// The header of `seek`, run on case `case` of `study` (preset `id`) at sweep value
    /// `value`.
    pub fn new(id: &str, study: &Study, case: usize, value: f64, seek: &Seek) -> Self {
        Self {
            schema: TRACE_SCHEMA,
            preset: id.to_string(),
            name: study.name().to_string(),
            case: study
                .cases()
                .get(case)
                .map_or_else(String::new, |c| c.name.clone()),
            arch: seek.arch.key(),
            method: study.design().method_label(),
            preview: study.design().preview(),
            band: study.band(),
            band_absolute: study.band_is_absolute().then(|| study.band_width()),
            sweep_of: study.sweep_of().key(),
            value,
            time_unit_samples: study.time_unit(),
            sample_rate_hz: study.fs(),
            duration_samples: seek.trajectory.duration,
            horizon_samples: seek.horizon.samples,
            settle_samples: seek.settle.samples(),
            settle_ms: seek.settle.ms(study.fs()),
            settle: seek.settle.normalized(study.time_unit()),
        }
    }

    fn lines(&self) -> Vec<String> {
        let arch = Arch::from_key(self.arch).map_or(self.arch, Arch::name);
        let settle = match (self.settle_samples, self.settle, self.settle_ms) {
            (Some(k), Some(u), Some(ms)) => {
                format!("{k} samples = {} units = {} ms", num(u), num(ms))
            }
            _ => "not settled".to_string(),
        };
        vec![
            format!("seekbench trace ({})", self.schema),
            format!("preset: {} ({})", self.preset, self.name),
            format!("case: {}", self.case),
            format!("architecture: {arch}"),
            format!(
                "inversion: {} (preview {} samples)",
                self.method, self.preview
            ),
            match self.band_absolute {
                None => format!(
                    "band: {} of the move (±{} %)",
                    num(self.band),
                    num(100.0 * self.band)
                ),
                Some(w) => format!(
                    "band: ±{} in output units ({} of the move, ±{} %)",
                    num(w),
                    num(self.band),
                    num(100.0 * self.band)
                ),
            },
            format!(
                "{}: {} units (1 unit = {} at {} Hz; trajectory {} samples)",
                self.sweep_of,
                num(self.value),
                super::samples(self.time_unit_samples),
                num(self.sample_rate_hz),
                num(self.duration_samples)
            ),
            format!("settle: {settle}; horizon {} samples", self.horizon_samples),
        ]
    }
}

/// One line of text safe inside a `#` comment: control characters escaped.
fn comment_safe(s: &str) -> String {
    super::printable(s).into_owned()
}

/// Write `seek` as CSV: the header as `#` lines, then `k,t_ms,yd,r,u_ff,u,y`.
pub fn write_csv(out: &mut dyn Write, header: &SeekHeader, seek: &Seek) -> io::Result<()> {
    let mut w = io::BufWriter::new(out);
    for line in header.lines() {
        writeln!(w, "# {}", comment_safe(&line))?;
    }
    writeln!(w, "k,t_ms,yd,r,u_ff,u,y")?;
    let s = &seek.signals;
    let ms = 1000.0 / header.sample_rate_hz;
    for k in 0..s.len() {
        writeln!(
            w,
            "{k},{},{},{},{},{},{}",
            num(k as f64 * ms),
            num(s.yd[k]),
            num(s.r[k]),
            num(s.u_ff[k]),
            num(s.u[k]),
            num(s.y[k])
        )?;
    }
    w.flush()
}

#[derive(Serialize)]
struct TraceJson<'a> {
    #[serde(flatten)]
    header: &'a SeekHeader,
    k: Vec<usize>,
    t_ms: Vec<f64>,
    yd: &'a [f64],
    r: &'a [f64],
    u_ff: &'a [f64],
    u: &'a [f64],
    y: &'a [f64],
}

/// Write `seek` as one JSON document.
pub fn write_json(out: &mut dyn Write, header: &SeekHeader, seek: &Seek) -> io::Result<()> {
    let s = &seek.signals;
    let ms = 1000.0 / header.sample_rate_hz;
    let doc = TraceJson {
        header,
        k: (0..s.len()).collect(),
        t_ms: (0..s.len()).map(|k| k as f64 * ms).collect(),
        yd: &s.yd,
        r: &s.r,
        u_ff: &s.u_ff,
        u: &s.u,
        y: &s.y,
    };
    let text = super::json::to_string(&doc).map_err(io::Error::other)?;
    out.write_all(text.as_bytes())?;
    writeln!(out)
}

/// A file name for the seek: `seekbench-<preset>-<case>-<arch>-<of><value>` (slugged).
pub fn file_stem(header: &SeekHeader) -> String {
    format!(
        "seekbench-{}-{}-{}-{}{}",
        slug(&header.preset),
        slug(&header.case),
        header.arch,
        header.sweep_of,
        num(header.value)
    )
}

/// Lower-case ASCII letters and digits, the rest folded into single dashes.
pub fn slug(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('-') {
            out.push('-');
        }
    }
    out.trim_matches('-').to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slugs_and_comments() {
        assert_eq!(slug("Unmodeled 3.5 kHz mode"), "unmodeled-3-5-khz-mode");
        assert_eq!(comment_safe("a\nb\u{1b}[31m"), "a\\nb\\u{1b}[31m");
    }
}
