//! Final-state-control seeks as text (`--batch --final-state`).

use std::fmt::Write as _;

use super::TextTable;
use crate::{
    error::Short,
    report::{
        self,
        feedforward::{FeedforwardReport, RowReport},
    },
};

fn cells(r: &RowReport) -> Vec<String> {
    let t = |x: Option<f64>| x.map_or("not settled".into(), |v| report::fixed(v, 1));
    vec![
        r.method.clone(),
        if r.value.fract() == 0.0 {
            r.steps.to_string()
        } else {
            report::fixed(r.value, 2)
        },
        t(r.worst),
        t(r.median),
        r.worst_sampled
            .map_or("not settled".into(), |k| k.to_string()),
        r.sampled_differs.to_string(),
        report::magnitude(r.overshoot, 3),
        report::magnitude(r.peak_u, 3),
        report::magnitude(r.peak_du, 3),
        r.floor.map_or(String::new(), |f| report::fixed(f, 1)),
    ]
}

fn header() -> Vec<String> {
    [
        "method",
        "N / td",
        "worst",
        "median",
        "at samples",
        "differ",
        "overshoot",
        "peak |u|",
        "peak |Δu|",
        "floor",
    ]
    .map(String::from)
    .to_vec()
}

/// Each method's best row, and the methods that ran without one.
fn best_rows(s: &mut String, r: &FeedforwardReport) {
    let mut best = TextTable::new(header());
    for b in &r.best {
        best.row(cells(b));
    }
    let _ = writeln!(s, "\nbest");
    s.push_str(&best.render(2));
    // Through the loop with gain errors: what the feedforward leaves, what the loop takes.
    let split: Vec<String> = r
        .best
        .iter()
        .filter_map(|b| {
            let (z, e) = (b.worst_at_zero_gain?, b.worst_with_gain_error?);
            Some(format!(
                "{} {} / {}",
                b.method,
                report::fixed(z, 1),
                report::fixed(e, 1)
            ))
        })
        .collect();
    if !split.is_empty() {
        let _ = writeln!(
            s,
            "  the split, worst at loop gain 0 % / with a loop-gain error: {}",
            split.join(", ")
        );
    }
    // A method that ran but has no admissible row is named, not dropped.
    let mut ran: Vec<&str> = Vec::new();
    for x in &r.rows {
        if !ran.contains(&x.method.as_str()) {
            ran.push(&x.method);
        }
    }
    for m in ran
        .iter()
        .filter(|m| !r.best.iter().any(|b| b.method == **m))
    {
        let _ = writeln!(
            s,
            "  {m}: no row settles within the overshoot{}{} limit",
            if r.actuator_limit.is_some() {
                " and peak |u|"
            } else {
                ""
            },
            if r.slew_limit.is_some() {
                " and peak |Δu|"
            } else {
                ""
            }
        );
    }
}

/// One preset's feedforward seeks as text: each method's best, then every row.
pub fn table(r: &FeedforwardReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} — PI and CLI with the bench's design, and final-state control, {} {}, judged {}",
        report::printable(&r.name),
        if r.open_loop {
            "feedforward alone on"
        } else {
            "through the loop on"
        },
        if r.members.len() == 1 {
            "1 plant".to_string()
        } else {
            format!("{} plants", r.members.len())
        },
        if r.intersample == 1 {
            "at the samples".to_string()
        } else {
            format!("at {} points per sample", r.intersample)
        },
    );
    let _ = writeln!(
        s,
        "move {}, band ±{}; times in samples (1 sample = {} ms); best: overshoot < {}{}{}",
        Short(r.distance),
        Short(r.band),
        report::magnitude(1000.0 / r.fs, 4),
        Short(r.overshoot_limit),
        r.actuator_limit
            .map_or(String::new(), |l| format!(", peak |u| ≤ {}", Short(l))),
        r.slew_limit
            .map_or(String::new(), |l| format!(", peak |Δu| ≤ {}", Short(l))),
    );
    let _ = writeln!(
        s,
        "N / td: fsc's input steps N, or PI's and CLI's sweep value; worst/median over the plants; 'at samples': the worst judged at the samples only, \
         'differ': plants the samples call settled before the head is (an excursion between samples); floor: time-optimal bang-bang rest to \
         rest over the whole move on the rigid body at the row's peak |u| (a band is entered \
         sooner)"
    );
    if !r.not_judged.is_empty() {
        let names: Vec<String> = r
            .not_judged
            .iter()
            .map(|n| report::printable(n).into_owned())
            .collect();
        let _ = writeln!(
            s,
            "not judged (known by their samples only, no continuous model): {}",
            names.join(", ")
        );
    }
    best_rows(&mut s, r);
    let mut all = TextTable::new(header());
    for row in &r.rows {
        all.row(cells(row));
    }
    residuals(&mut s, r);
    let _ = writeln!(s, "\nevery N");
    s.push_str(&all.render(2));
    for k in &r.skipped {
        let _ = match k.steps {
            Some(n) => writeln!(
                s,
                "  {} N {n}: not designed: {}",
                k.method,
                report::printable(&k.why)
            ),
            None => writeln!(s, "  {}: not run: {}", k.method, report::printable(&k.why)),
        };
    }
    s
}

/// The residual vibration of each best row's worst plant: its largest spectral peaks.
fn residuals(s: &mut String, r: &FeedforwardReport) {
    if !r.residual.is_empty() {
        let _ = writeln!(
            s,
            "\nresidual vibration of each best row's worst plant, from its seek time to 10 ms \
         later (largest spectral peaks; every bin in --format json)"
        );
        for v in &r.residual {
            let peaks: Vec<String> = v
                .peaks
                .iter()
                .map(|[f, a]| format!("{} Hz {}", report::fixed(*f, 0), report::magnitude(*a, 4)))
                .collect();
            let _ = writeln!(
                s,
                "  {} {} {} ({}, from {}): {}",
                v.method,
                value_label(&v.method),
                v.steps,
                report::printable(&v.member),
                report::fixed(v.from_samples, 1),
                if peaks.is_empty() {
                    "no spectral peak above DC".to_string()
                } else {
                    peaks.join(", ")
                }
            );
        }
    }
}

/// One preset's residual vibration spectra as text: for each best row's worst member,
/// every bin (`--final-state --residual`).
pub fn residual_table(r: &FeedforwardReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} — residual vibration of each best row's worst plant, {}, from its seek time to \
         10 ms later: one-sided amplitude spectrum, output units",
        report::printable(&r.name),
        if r.open_loop {
            "feedforward alone"
        } else {
            "through the loop"
        }
    );
    for v in &r.residual {
        let _ = writeln!(
            s,
            "\n{} {} {} on {}, from {} samples",
            v.method,
            value_label(&v.method),
            v.steps,
            report::printable(&v.member),
            report::fixed(v.from_samples, 1)
        );
        let mut t = TextTable::new(vec!["Hz".into(), "amplitude".into()]);
        for (f, a) in v.hz.iter().zip(&v.amplitude) {
            t.row(vec![report::fixed(*f, 0), report::magnitude(*a, 4)]);
        }
        s.push_str(&t.render(2));
    }
    s
}

/// What a row's value is called: PI's and CLI's sweep value `td`, else the steps `N`.
fn value_label(method: &str) -> &'static str {
    if method == "PI" || method == "CLI" {
        "td"
    } else {
        "N"
    }
}
