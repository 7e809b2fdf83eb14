//! Golden comparison: recorded reports (one JSON file per preset) against a fresh run.
//!
//! The comparison walks both JSON trees (`tree.rs`): every field a report records is
//! compared, integers (settle times in samples) exactly, other numbers to
//! [`RELATIVE_TOLERANCE`] (or within [`ABSOLUTE_FLOOR`], the rounding of an exact zero).
//! The set of goldens is written as one ([`crate::io::set`]): a
//! bless killed at any instant leaves the old set or the new one whole, and the next run
//! says which.

mod tree;

use std::{fmt::Write as _, io::Write, path::Path};

pub use tree::{ABSOLUTE_FLOOR, RELATIVE_TOLERANCE};

use super::{BatchError, Outcome, io_error};
use crate::{
    io::set::{self, SetError},
    limits::MAX_GOLDEN_BYTES,
    report::{PresetReport, Report},
};

/// What moved between a golden and a fresh report, one line per item.
pub fn diff(old: &PresetReport, new: &PresetReport) -> Vec<String> {
    match (
        crate::report::json::value(old),
        crate::report::json::value(new),
    ) {
        (Ok(o), Ok(n)) => tree::diff(&new.id, &o, &n),
        (Err(e), _) | (_, Err(e)) => vec![format!("{}: cannot encode JSON: {e}", new.id)],
    }
}

/// The golden file name of a preset id.
fn file_name(id: &str) -> String {
    format!("{id}.json")
}

/// The golden file of a preset id in `dir`.
pub fn path_for(dir: &Path, id: &str) -> std::path::PathBuf {
    dir.join(file_name(id))
}

/// A readable summary of all diffs.
pub fn render(diffs: &[String]) -> String {
    let mut s = String::new();
    for d in diffs {
        let _ = writeln!(s, "  {d}");
    }
    s
}

/// `--golden` names a directory (or, to bless, a path where one can be made).
fn golden_dir(dir: &Path) -> Result<(), BatchError> {
    match std::fs::metadata(dir) {
        Ok(m) if !m.is_dir() => Err(BatchError::Usage(format!(
            "--golden {}: is a file; give the directory of the goldens (one JSON file per preset)",
            dir.display()
        ))),
        _ => Ok(()),
    }
}

fn set_error(dir: &Path, e: SetError) -> BatchError {
    match e {
        SetError::Busy(_) => BatchError::Golden(e.to_string()),
        _ => BatchError::GoldenSet {
            dir: dir.to_path_buf(),
            source: e,
        },
    }
}

/// Say what an interrupted bless had left (a note that cannot be written changes nothing).
fn say_recovery(dir: &Path, r: Option<&set::Recovery>, err: &mut dyn Write) {
    if let Some(r) = r {
        let _ = writeln!(err, "golden: {}: {r}", dir.display());
    }
}

/// Record the goldens of a report as one set (see the module doc).
pub fn bless(dir: &Path, rep: &Report, err: &mut dyn Write) -> Result<Outcome, BatchError> {
    golden_dir(dir)?;
    let mut items = Vec::with_capacity(rep.presets.len());
    for p in &rep.presets {
        let text = crate::report::json::to_string_pretty(p).map_err(BatchError::json)?;
        let bytes = format!("{text}\n").into_bytes();
        if bytes.len() as u64 > MAX_GOLDEN_BYTES {
            return Err(BatchError::Golden(format!(
                "the golden of preset {} would be {} bytes, above the limit of {MAX_GOLDEN_BYTES} \
                 bytes that --golden reads (shorten its sweep or split its cases); the goldens \
                 in {} are unchanged",
                p.id,
                bytes.len(),
                dir.display()
            )));
        }
        items.push((file_name(&p.id), bytes));
    }
    let recovered = set::replace(dir, &items).map_err(|e| set_error(dir, e))?;
    say_recovery(dir, recovered.as_ref(), err);
    writeln!(
        err,
        "recorded {} golden file(s) in {}",
        rep.presets.len(),
        dir.display()
    )
    .map_err(io_error)?;
    Ok(Outcome::Ok)
}

/// Read the golden of preset `id` in `dir` as a JSON tree.
fn read_golden(dir: &Path, id: &str) -> Result<serde_json::Value, BatchError> {
    let path = path_for(dir, id);
    let text = crate::io::read_regular(&path, MAX_GOLDEN_BYTES).map_err(|source| {
        BatchError::GoldenUnreadable {
            path: path.clone(),
            id: id.to_string(),
            source,
        }
    })?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        BatchError::Golden(format!("{}: not a seekbench golden: {e}", path.display()))
    })?;
    if v.get("id").and_then(serde_json::Value::as_str) != Some(id) {
        return Err(BatchError::Golden(format!(
            "{}: not the golden of preset {id} (its id field is {})",
            path.display(),
            v.get("id")
                .map_or_else(|| "missing".into(), ToString::to_string)
        )));
    }
    Ok(v)
}

/// Compare a report with the goldens in `dir`. The verdict is decided before anything is
/// written, so a closed output can never turn drift into success. What an interrupted
/// bless left is finished or discarded first, and said.
pub fn compare(dir: &Path, rep: &Report, err: &mut dyn Write) -> Result<Outcome, BatchError> {
    golden_dir(dir)?;
    let recovered = set::recover(dir).map_err(|e| set_error(dir, e))?;
    say_recovery(dir, recovered.as_ref(), err);
    let mut drift = Vec::new();
    for p in &rep.presets {
        let new = crate::report::json::value(p).map_err(BatchError::json)?;
        drift.extend(tree::diff(&p.id, &read_golden(dir, &p.id)?, &new));
    }
    let outcome = if drift.is_empty() {
        Outcome::Ok
    } else {
        Outcome::Regression
    };
    let text = if drift.is_empty() {
        format!(
            "golden: {} preset(s) match {} (every field: integers exactly, other numbers to {:e} relative or {:e} absolute)\n",
            rep.presets.len(),
            dir.display(),
            RELATIVE_TOLERANCE,
            ABSOLUTE_FLOOR
        )
    } else {
        format!(
            "golden: {} difference(s) from {}:\n{}",
            drift.len(),
            dir.display(),
            render(&drift)
        )
    };
    // A note that cannot be written does not change the verdict.
    let _ = err.write_all(text.as_bytes());
    Ok(outcome)
}
