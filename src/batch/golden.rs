//! Golden comparison: recorded reports (one JSON file per preset) against a fresh run.
//!
//! Settle times must match to the sample; every other figure to a relative tolerance of
//! [`RELATIVE_TOLERANCE`] (margins come from a bisection refined to machine precision,
//! so 1e-9 leaves only rounding differences between platforms).

use std::{fmt::Write, path::Path};

use super::report::{ArchReport, PresetReport};

/// Relative tolerance for every figure that is not a settle time.
pub const RELATIVE_TOLERANCE: f64 = 1e-9;

/// What moved between a golden and a fresh report, one line per item.
pub fn diff(old: &PresetReport, new: &PresetReport) -> Vec<String> {
    let mut out = Vec::new();
    let id = &new.id;
    let mut num = |what: &str, a: f64, b: f64| {
        if !close(a, b) {
            out.push(format!("{id}: {what}: {a} → {b}"));
        }
    };
    num("sample_rate_hz", old.sample_rate_hz, new.sample_rate_hz);
    num(
        "time_unit_samples",
        old.time_unit_samples,
        new.time_unit_samples,
    );
    num("settle_band", old.settle_band, new.settle_band);
    num("distance", old.distance, new.distance);
    let mut out = out;
    if old.sweep_of != new.sweep_of
        || old.sweep.len() != new.sweep.len()
        || old
            .sweep
            .iter()
            .zip(&new.sweep)
            .any(|(a, b)| !close(*a, *b))
    {
        out.push(format!(
            "{id}: the sweep changed ({} {:?} → {} {:?})",
            old.sweep_of, old.sweep, new.sweep_of, new.sweep
        ));
        return out;
    }
    if (old.model.n, old.model.d, old.model.preview)
        != (new.model.n, new.model.d, new.model.preview)
    {
        out.push(format!(
            "{id}: model n, d, preview: {}, {}, {} → {}, {}, {}",
            old.model.n,
            old.model.d,
            old.model.preview,
            new.model.n,
            new.model.d,
            new.model.preview
        ));
    }
    for c in &new.cases {
        let Some(oc) = old.cases.iter().find(|o| o.name == c.name) else {
            out.push(format!("{id} / {}: new case (not in the golden)", c.name));
            continue;
        };
        if oc.stable != c.stable {
            out.push(format!(
                "{id} / {}: stable {} → {}",
                c.name, oc.stable, c.stable
            ));
        }
        if oc.horizon_samples != c.horizon_samples {
            out.push(format!(
                "{id} / {}: horizon {} → {} samples",
                c.name, oc.horizon_samples, c.horizon_samples
            ));
        }
        let lists = [
            (
                "phase_margin_deg",
                &oc.loop_margins.phase_margin_deg,
                &c.loop_margins.phase_margin_deg,
            ),
            (
                "gain_crossover_hz",
                &oc.loop_margins.gain_crossover_hz,
                &c.loop_margins.gain_crossover_hz,
            ),
            (
                "gain_margin_db",
                &oc.loop_margins.gain_margin_db,
                &c.loop_margins.gain_margin_db,
            ),
            (
                "phase_crossover_hz",
                &oc.loop_margins.phase_crossover_hz,
                &c.loop_margins.phase_crossover_hz,
            ),
        ];
        for (what, a, b) in lists {
            if a.len() != b.len() || a.iter().zip(b.iter()).any(|(x, y)| !close(*x, *y)) {
                out.push(format!("{id} / {} / loop: {what} {a:?} → {b:?}", c.name));
            }
        }
        for a in &c.arch {
            match oc.arch.iter().find(|o| o.arch == a.arch) {
                None => out.push(format!("{id} / {} / {}: new architecture", c.name, a.arch)),
                Some(oa) => arch_diff(
                    &mut out,
                    &format!("{id} / {} / {}", c.name, a.arch.to_uppercase()),
                    &new.sweep_of,
                    &new.sweep,
                    oa,
                    a,
                ),
            }
        }
    }
    for oc in &old.cases {
        if !new.cases.iter().any(|c| c.name == oc.name) {
            out.push(format!("{id} / {}: case removed", oc.name));
        }
    }
    out
}

fn arch_diff(
    out: &mut Vec<String>,
    at: &str,
    of: &str,
    sweep: &[f64],
    old: &ArchReport,
    new: &ArchReport,
) {
    let show =
        |t: Option<usize>| t.map_or_else(|| "not settled".to_string(), |k| format!("{k} samples"));
    for (j, v) in sweep.iter().enumerate() {
        let (a, b) = (
            old.ta_samples.get(j).copied().flatten(),
            new.ta_samples.get(j).copied().flatten(),
        );
        if a != b {
            out.push(format!("{at} / {of} {v:.2}: ta {} → {}", show(a), show(b)));
        }
    }
    let min =
        |m: &Option<super::report::MinimumReport>| m.as_ref().map(|m| (m.samples, m.at.clone()));
    if min(&old.minimum) != min(&new.minimum) {
        let fmt = |m: &Option<super::report::MinimumReport>| match m {
            None => "not settled".to_string(),
            Some(m) => format!("{:.2} at {of} {:?}", m.ta, m.at),
        };
        out.push(format!(
            "{at}: minimum ta {} → {}",
            fmt(&old.minimum),
            fmt(&new.minimum)
        ));
    }
}

fn close(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= RELATIVE_TOLERANCE * a.abs().max(b.abs())
}

/// The golden file of a preset id in `dir`.
pub fn path_for(dir: &Path, id: &str) -> std::path::PathBuf {
    dir.join(format!("{id}.json"))
}

/// A readable summary of all diffs.
pub fn render(diffs: &[String]) -> String {
    let mut s = String::new();
    for d in diffs {
        let _ = writeln!(s, "  {d}");
    }
    s
}
