//! Golden comparison: recorded reports (one JSON file per preset) against a fresh run.
//!
//! Settle times must match to the sample; every other figure to a relative tolerance of
//! [`RELATIVE_TOLERANCE`] (margins come from a bisection refined to machine precision,
//! so 1e-9 leaves only rounding differences between platforms).

use std::{fmt::Write as _, io::Write, path::Path};

use super::{BatchError, Outcome, io_error};
use crate::report::{
    ArchReport, CaseReport, MinimumReport, PopulationReport, PresetReport, Report,
};

/// Relative tolerance for every figure that is not a settle time.
pub const RELATIVE_TOLERANCE: f64 = 1e-9;

/// What moved between a golden and a fresh report, one line per item.
pub fn diff(old: &PresetReport, new: &PresetReport) -> Vec<String> {
    let mut out = Vec::new();
    let id = &new.id;
    for (what, a, b) in [
        ("sample_rate_hz", old.sample_rate_hz, new.sample_rate_hz),
        (
            "time_unit_samples",
            old.time_unit_samples,
            new.time_unit_samples,
        ),
        ("settle_band", old.settle_band, new.settle_band),
        ("distance", old.distance, new.distance),
    ] {
        if !close(a, b) {
            out.push(format!("{id}: {what}: {a} → {b}"));
        }
    }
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
    model_diff(&mut out, id, old, new);
    for c in &new.cases {
        match old.cases.iter().find(|o| o.name == c.name) {
            None => out.push(format!("{id} / {}: new case (not in the golden)", c.name)),
            Some(oc) => case_diff(&mut out, new, oc, c),
        }
    }
    for oc in &old.cases {
        if !new.cases.iter().any(|c| c.name == oc.name) {
            out.push(format!("{id} / {}: case removed", oc.name));
        }
    }
    population_diff(
        &mut out,
        id,
        old.population.as_ref(),
        new.population.as_ref(),
    );
    out
}

/// The inverse design: method, `n`, `d`, preview, the uninvertible zeros and the radius.
fn model_diff(out: &mut Vec<String>, id: &str, old: &PresetReport, new: &PresetReport) {
    let (om, nm) = (&old.model, &new.model);
    if om.method != nm.method {
        out.push(format!(
            "{id}: inversion method {} → {}",
            om.method, nm.method
        ));
    }
    if (om.n, om.d, om.preview) != (nm.n, nm.d, nm.preview) {
        out.push(format!(
            "{id}: model n, d, preview: {}, {}, {} → {}, {}, {}",
            om.n, om.d, om.preview, nm.n, nm.d, nm.preview
        ));
    }
    if !close(om.uninvertible_radius, nm.uninvertible_radius) {
        out.push(format!(
            "{id}: uninvertible radius {} → {}",
            om.uninvertible_radius, nm.uninvertible_radius
        ));
    }
    let zeros_moved = om.uninvertible_zeros.len() != nm.uninvertible_zeros.len()
        || om
            .uninvertible_zeros
            .iter()
            .zip(&nm.uninvertible_zeros)
            .any(|(a, b)| !close(a[0], b[0]) || !close(a[1], b[1]));
    if zeros_moved {
        out.push(format!(
            "{id}: uninvertible zeros {:?} → {:?}",
            om.uninvertible_zeros, nm.uninvertible_zeros
        ));
    }
}

fn population_diff(
    out: &mut Vec<String>,
    id: &str,
    old: Option<&PopulationReport>,
    new: Option<&PopulationReport>,
) {
    let (o, n) = match (old, new) {
        (None, None) => return,
        (Some(_), None) => return out.push(format!("{id} / population: removed")),
        (None, Some(_)) => return out.push(format!("{id} / population: new (not in the golden)")),
        (Some(o), Some(n)) => (o, n),
    };
    if (o.count, o.seed) != (n.count, n.seed) {
        out.push(format!(
            "{id} / population: count, seed {}, {} → {}, {}",
            o.count, o.seed, n.count, n.seed
        ));
        return;
    }
    let show =
        |v: Option<usize>| v.map_or_else(|| "not settled".to_string(), |k| format!("{k} samples"));
    for (what, os, ns) in [
        ("min ta", &o.min_ta, &n.min_ta),
        ("ta at td", &o.ta_at_td, &n.ta_at_td),
    ] {
        for (a, b) in os.values().zip(ns.values()) {
            for (stat, x, y) in [
                ("median", a.median_samples, b.median_samples),
                ("95th percentile", a.p95_samples, b.p95_samples),
                ("worst", a.worst_samples, b.worst_samples),
            ] {
                if x != y {
                    out.push(format!(
                        "{id} / population / {} / {what} {stat}: {} → {}",
                        a.arch.to_uppercase(),
                        show(x),
                        show(y)
                    ));
                }
            }
            if !close(a.settled_fraction, b.settled_fraction) {
                out.push(format!(
                    "{id} / population / {} / {what} settled: {} → {}",
                    a.arch.to_uppercase(),
                    a.settled_fraction,
                    b.settled_fraction
                ));
            }
        }
    }
    for (what, x, y) in [
        ("better", o.cli_better, n.cli_better),
        ("equal", o.cli_equal, n.cli_equal),
        ("worse", o.cli_worse, n.cli_worse),
    ] {
        if !close(x, y) {
            out.push(format!("{id} / population: CLI {what} {x} → {y}"));
        }
    }
}

fn case_diff(out: &mut Vec<String>, new: &PresetReport, oc: &CaseReport, c: &CaseReport) {
    let at = format!("{} / {}", new.id, c.name);
    if oc.stable != c.stable {
        out.push(format!("{at}: stable {} → {}", oc.stable, c.stable));
    }
    if oc.horizon_samples != c.horizon_samples {
        out.push(format!(
            "{at}: horizon {} → {} samples",
            oc.horizon_samples, c.horizon_samples
        ));
    }
    let (ol, nl) = (&oc.loop_margins, &c.loop_margins);
    for (what, a, b) in [
        (
            "phase_margin_deg",
            &ol.phase_margin_deg,
            &nl.phase_margin_deg,
        ),
        (
            "gain_crossover_hz",
            &ol.gain_crossover_hz,
            &nl.gain_crossover_hz,
        ),
        ("gain_margin_db", &ol.gain_margin_db, &nl.gain_margin_db),
        (
            "phase_crossover_hz",
            &ol.phase_crossover_hz,
            &nl.phase_crossover_hz,
        ),
        (
            "delay_margin_samples",
            &ol.delay_margin_samples,
            &nl.delay_margin_samples,
        ),
    ] {
        if a.len() != b.len() || a.iter().zip(b.iter()).any(|(x, y)| !close(*x, *y)) {
            out.push(format!("{at} / loop: {what} {a:?} → {b:?}"));
        }
    }
    if ol.phase_crossover_endpoint != nl.phase_crossover_endpoint {
        out.push(format!(
            "{at} / loop: phase_crossover_endpoint {:?} → {:?}",
            ol.phase_crossover_endpoint, nl.phase_crossover_endpoint
        ));
    }
    let modulus = |l: &super::super::report::LoopReport| (l.modulus_margin, l.modulus_margin_hz);
    let ((ov, of), (nv, nf)) = (modulus(ol), modulus(nl));
    let same = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(x), Some(y)) => close(x, y),
        (None, None) => true,
        _ => false,
    };
    if !same(ov, nv) || !same(of, nf) {
        out.push(format!(
            "{at} / loop: modulus margin {ov:?} @ {of:?} → {nv:?} @ {nf:?}"
        ));
    }
    for (arch, a) in c.arch.iter() {
        arch_diff(
            out,
            &format!("{at} / {}", arch.name()),
            &new.sweep_of,
            &new.sweep,
            &oc.arch[arch],
            a,
        );
    }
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
        let (ua, ub) = (
            old.unconfirmed_samples.get(j).copied().flatten(),
            new.unconfirmed_samples.get(j).copied().flatten(),
        );
        if ua != ub {
            out.push(format!("{at} / {of} {v:.2}: unconfirmed {ua:?} → {ub:?}"));
        }
        let edge = |r: &ArchReport| r.band_edge.get(j).copied().unwrap_or(false);
        if edge(old) != edge(new) {
            out.push(format!(
                "{at} / {of} {v:.2}: decided at the band edge {} → {}",
                edge(old),
                edge(new)
            ));
        }
    }
    let min = |m: &Option<MinimumReport>| {
        m.as_ref()
            .map(|m| (m.samples, m.at.clone(), m.at_sweep_limit))
    };
    if min(&old.minimum) != min(&new.minimum) {
        let fmt = |m: &Option<MinimumReport>| match m {
            None => "not settled".to_string(),
            Some(m) => format!(
                "{:.2} at {of} {:?}{}",
                m.ta,
                m.at,
                if m.at_sweep_limit {
                    " (sweep limit)"
                } else {
                    ""
                }
            ),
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

/// Record the goldens of a report: the whole set is staged and replaces the old one only
/// once every file is written.
pub fn bless(dir: &Path, rep: &Report, err: &mut dyn Write) -> Result<Outcome, BatchError> {
    golden_dir(dir)?;
    std::fs::create_dir_all(dir)
        .map_err(|e| BatchError::Io(format!("cannot create {}: {e}", dir.display())))?;
    let mut set = Vec::with_capacity(rep.presets.len());
    for p in &rep.presets {
        let text = crate::report::json::to_string_pretty(p)
            .map_err(|e| BatchError::Io(format!("cannot encode JSON: {e}")))?;
        set.push((path_for(dir, &p.id), format!("{text}\n").into_bytes()));
    }
    crate::io::write_set(&set).map_err(|e| {
        BatchError::Io(format!(
            "{e}; the goldens in {} are unchanged",
            dir.display()
        ))
    })?;
    writeln!(
        err,
        "recorded {} golden file(s) in {}",
        rep.presets.len(),
        dir.display()
    )
    .map_err(|e| io_error(&e))?;
    Ok(Outcome::Ok)
}

/// Read the golden of preset `id` in `dir`.
fn read_golden(dir: &Path, id: &str) -> Result<PresetReport, BatchError> {
    let path = path_for(dir, id);
    let text = crate::io::read_regular(&path, crate::limits::MAX_FILE_BYTES).map_err(|e| {
        BatchError::Golden(format!(
            "{}: the golden of preset {id} {e}; record it with --bless",
            path.display()
        ))
    })?;
    serde_json::from_str(&text)
        .map_err(|e| BatchError::Golden(format!("{}: not a seekbench golden: {e}", path.display())))
}

/// Compare a report with the goldens in `dir`. The verdict is decided before anything is
/// written, so a closed output can never turn drift into success.
pub fn compare(dir: &Path, rep: &Report, err: &mut dyn Write) -> Result<Outcome, BatchError> {
    golden_dir(dir)?;
    let mut drift = Vec::new();
    for p in &rep.presets {
        drift.extend(diff(&read_golden(dir, &p.id)?, p));
    }
    let outcome = if drift.is_empty() {
        Outcome::Ok
    } else {
        Outcome::Regression
    };
    let text = if drift.is_empty() {
        format!(
            "golden: {} preset(s) match {} (settle times to the sample, other figures to {:e} relative)\n",
            rep.presets.len(),
            dir.display(),
            RELATIVE_TOLERANCE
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
