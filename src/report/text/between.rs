//! The sweep judged between the samples, as text: per case and architecture, the
//! shortest settle time on the continuous output beside the one at the samples, and
//! where the two verdicts differ.

use std::fmt::Write;

use super::TextTable;
use crate::report::{PresetReport, fixed, printable};

/// The between-sample section of preset `p`'s table (nothing when judged at the
/// samples only).
pub(super) fn between_section(o: &mut String, p: &PresetReport) {
    let Some(m) = p.intersample else {
        return;
    };
    let _ = writeln!(
        o,
        "  judged between the samples, {m} points per sample on each case's continuous model \
         (ta in samples; 'differ': sweep values the samples call settled before the head is)"
    );
    let mut t = TextTable::new(
        [
            "case",
            "arch",
            "min ta between",
            "@",
            "min ta at samples",
            "differ",
        ]
        .map(String::from)
        .to_vec(),
    );
    let mut judged = false;
    for c in &p.cases {
        if let Some(why) = &c.at_samples_only {
            let _ = writeln!(
                o,
                "    {}: at the samples only: {}",
                printable(&c.name),
                printable(why)
            );
            continue;
        }
        for a in c.arch.values() {
            let best = a
                .ta_between_samples
                .iter()
                .filter_map(|t| *t)
                .fold(f64::INFINITY, f64::min);
            let at: Vec<String> = p
                .sweep
                .iter()
                .zip(&a.ta_between_samples)
                .filter(|(_, t)| t.is_some_and(|t| t == best))
                .map(|(v, _)| format!("{v}"))
                .collect();
            let differ = a.between_differs.iter().filter(|d| **d).count();
            judged = true;
            t.row(vec![
                printable(&c.name).into_owned(),
                a.arch.to_uppercase(),
                if best.is_finite() {
                    fixed(best, 1)
                } else {
                    "not settled".into()
                },
                at.join(","),
                a.minimum
                    .as_ref()
                    .map_or("not settled".into(), |m| m.samples.to_string()),
                format!("{differ} of {}", p.sweep.len()),
            ]);
        }
    }
    if judged {
        o.push_str(&t.render(4));
    }
}

/// The population judged between the samples: the same statistics as at the samples,
/// on the grid (nothing when judged at the samples only).
pub(super) fn population_section(o: &mut String, p: &crate::report::population::PopulationReport) {
    let Some(b) = &p.between else {
        return;
    };
    let Some(m) = b.per_sample else {
        let _ = writeln!(
            o,
            "  between the samples: none of the {} swept members could be judged there: {}",
            b.at_samples_only,
            printable(b.why.as_deref().unwrap_or(""))
        );
        return;
    };
    let _ = writeln!(
        o,
        "  judged between the samples, {m} points per sample, on {} members' continuous \
         models (ta in samples on the grid; never settled counts as +inf):",
        b.judged
    );
    if b.at_samples_only > 0 {
        let _ = writeln!(
            o,
            "    {} member(s) at the samples only: {}",
            b.at_samples_only,
            printable(b.why.as_deref().unwrap_or(""))
        );
    }
    let ta = |v: Option<f64>| v.map_or_else(|| "not settled".to_string(), |t| fixed(t, 1));
    let mut t = TextTable::new(
        ["", "arch", "settled", "median", "95th pct", "worst"]
            .map(String::from)
            .to_vec(),
    );
    for (what, stats) in [("minimum ta", &b.min_ta), ("ta at td", &b.ta_at_td)] {
        for s in stats.values() {
            t.row(vec![
                what.to_string(),
                s.arch.to_uppercase(),
                format!("{:.1} %", 100.0 * s.settled_fraction),
                ta(s.median_samples),
                ta(s.p95_samples),
                ta(s.worst_samples),
            ]);
        }
    }
    o.push_str(&t.render(4));
}
