//! The human-readable tables of `--batch` (its `table` format): aligned columns, units in
//! the headers, fixed precision, "not settled" spelled out. Beside the JSON and CSV
//! writers, from the same report types.
//!
//! - this module: the sweep, every method, the population;
//! - [`design`]: the robust design; [`adapt`]: seeks that learn.

pub mod adapt;
mod between;
pub mod design;
pub mod feedforward;

use std::fmt::Write;

use crate::report::{ArchReport, PopulationReport, PresetReport, Report, fixed};

/// A simple aligned text table (first column left-aligned, others right-aligned).
pub struct TextTable {
    rows: Vec<Vec<String>>,
}

impl TextTable {
    /// A table with a header row.
    pub fn new(header: Vec<String>) -> Self {
        Self { rows: vec![header] }
    }

    /// Append a row.
    pub fn row(&mut self, r: Vec<String>) {
        self.rows.push(r);
    }

    /// Render with `indent` spaces before each line.
    pub fn render(&self, indent: usize) -> String {
        let cols = self.rows.iter().map(Vec::len).max().unwrap_or(0);
        let width: Vec<usize> = (0..cols)
            .map(|c| {
                self.rows
                    .iter()
                    .filter_map(|r| r.get(c))
                    .map(|s| s.chars().count())
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let mut out = String::new();
        for r in &self.rows {
            let mut line = " ".repeat(indent);
            for (c, cell) in r.iter().enumerate() {
                if c == 0 {
                    let _ = write!(line, "{cell:<w$}", w = width[c]);
                } else {
                    let _ = write!(line, "  {cell:>w$}", w = width[c]);
                }
            }
            out.push_str(line.trim_end());
            out.push('\n');
        }
        out
    }
}

/// A settle time in normalized units, or "not settled".
pub fn ta_cell(t: Option<f64>) -> String {
    t.map_or_else(|| "not settled".to_string(), |v| format!("{v:.2}"))
}

fn list(values: &[f64], digits: usize) -> String {
    values
        .iter()
        .map(|v| format!("{v:.digits$}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn crossings(margin: &[f64], hz: &[f64], unit: &str, ends: &[Option<String>]) -> String {
    if margin.is_empty() {
        return "none".to_string();
    }
    margin
        .iter()
        .zip(hz)
        .enumerate()
        .map(|(i, (m, f))| {
            let end = match ends.get(i).and_then(Option::as_deref) {
                Some("nyquist") => " (Nyquist)",
                Some("dc") => " (DC)",
                _ => "",
            };
            format!("{} {unit} @ {}{end}", fixed(*m, 2), fixed(*f, 1))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn minimum_line(a: &ArchReport, of: &str) -> String {
    match &a.minimum {
        None => format!(
            "{:<3} not settled anywhere in the sweep",
            a.arch.to_uppercase()
        ),
        Some(m) => format!(
            "{:<3} {:.2} ({} samples, {:.3} ms) at {of} = {}{}{}",
            a.arch.to_uppercase(),
            m.ta,
            m.samples,
            m.ms,
            list(&m.at, 2),
            if m.at_sweep_limit {
                " (sweep limit: a shorter value might do better)"
            } else {
                ""
            },
            if m.at_band_edge {
                " (decided at the band edge)"
            } else {
                ""
            }
        ),
    }
}

/// Every crossing of every case's loop.
fn margins_section(o: &mut String, p: &PresetReport) {
    let _ = writeln!(o, "  loop margins, every crossing in ascending frequency:");
    for c in &p.cases {
        let m = &c.loop_margins;
        let unstable = if c.stable {
            ""
        } else {
            "  (UNSTABLE closed loop)"
        };
        let _ = writeln!(o, "    {}{unstable}", c.name);
        let _ = writeln!(
            o,
            "      phase margin [deg] @ gain crossover [Hz]:  {}",
            crossings(&m.phase_margin_deg, &m.gain_crossover_hz, "deg", &[])
        );
        if !m.delay_margin_samples.is_empty() {
            let dm: Vec<String> = m
                .delay_margin_samples
                .iter()
                .zip(&m.delay_margin_s)
                .map(|(k, s)| format!("{} ({} ms)", fixed(*k, 2), fixed(s * 1e3, 4)))
                .collect();
            let _ = writeln!(
                o,
                "      delay margin [samples], each crossover:    {}",
                dm.join(", ")
            );
        }
        let _ = writeln!(
            o,
            "      gain margin [dB] @ phase crossover [Hz]:   {}",
            crossings(
                &m.gain_margin_db,
                &m.phase_crossover_hz,
                "dB",
                &m.phase_crossover_endpoint
            )
        );
        if let (Some(v), Some(f)) = (m.modulus_margin, m.modulus_margin_hz) {
            let _ = writeln!(
                o,
                "      modulus margin min|1 + L| @ [Hz]:          {} @ {}",
                fixed(v, 4),
                fixed(f, 1)
            );
        }
    }
}

/// The bench line and the inverse design.
fn design_section(o: &mut String, p: &PresetReport) {
    let _ = writeln!(o, "{} — {}", p.id, p.name);
    let _ = writeln!(
        o,
        "  {} Hz; 1 unit = {} ({:.4} ms); band {}; {} move of {}",
        p.sample_rate_hz,
        crate::report::samples(p.time_unit_samples),
        p.time_unit_ms,
        match p.settle_band_absolute {
            None => format!("±{:.2} % of the move", 100.0 * p.settle_band),
            Some(w) => format!(
                "±{} in output units ({:.2} % of the move)",
                crate::error::Short(w),
                100.0 * p.settle_band
            ),
        },
        p.trajectory,
        p.distance
    );
    let zeros = if p.model.uninvertible_zeros.is_empty() {
        "none".to_string()
    } else {
        p.model
            .uninvertible_zeros
            .iter()
            .map(|[re, im]| {
                if *im == 0.0 {
                    format!("{re:.4}")
                } else {
                    format!("{re:.4} ± {im:.4}j")
                }
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let _ = writeln!(
        o,
        "  {}: n = {}, d = {}, preview {} samples; uninvertible zeros (|z| ≥ {}): {zeros}{}",
        p.model.method,
        p.model.n,
        p.model.d,
        p.model.preview,
        p.model.uninvertible_radius,
        p.model.tracking_note()
    );
    for w in &p.warnings {
        let _ = writeln!(o, "  warning: {w}");
    }
}

/// The sweep: `ta` of every case and architecture per sweep value, then the minima.
fn sweep_section(o: &mut String, p: &PresetReport) {
    let of = p.sweep_of.as_str();
    let of_name = if of == "td" {
        "desired settle time td"
    } else {
        "trajectory duration tm"
    };
    let _ = writeln!(
        o,
        "  settle time ta [units] against {of_name} [units] ({} points), cases: {}",
        p.sweep.len(),
        p.cases
            .iter()
            .enumerate()
            .map(|(i, c)| format!("[{}] {}", i + 1, c.name))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let mut header = vec![format!("{of} [units]")];
    for (i, c) in p.cases.iter().enumerate() {
        for a in c.arch.values() {
            header.push(format!("[{}] {}", i + 1, a.arch.to_uppercase()));
        }
    }
    let mut t = TextTable::new(header);
    for (j, v) in p.sweep.iter().enumerate() {
        let mut row = vec![fixed(*v, 2)];
        for c in &p.cases {
            for a in c.arch.values() {
                let unconfirmed = a.unconfirmed_samples.get(j).copied().flatten();
                let edge = if a.band_edge.get(j).copied().unwrap_or(false) {
                    "*"
                } else {
                    ""
                };
                row.push(match unconfirmed {
                    Some(_) => "unconfirmed".to_string(),
                    None => format!("{}{edge}", ta_cell(a.ta.get(j).copied().flatten())),
                });
            }
        }
        t.row(row);
    }
    o.push_str(&t.render(4));
    if p.cases
        .iter()
        .any(|c| c.arch.values().any(ArchReport::any_band_edge))
    {
        let _ = writeln!(o, "{EDGE_LEGEND}");
    }
    let _ = writeln!(
        o,
        "  minimum ta [units], every {of} reaching it (longest first):"
    );
    for c in &p.cases {
        let _ = writeln!(o, "    {}", c.name);
        for a in c.arch.values() {
            let _ = writeln!(o, "      {}", minimum_line(a, of));
        }
    }
    step_info_section(o, p, of);
}

/// The step metrics of each minimum's seek (the longest sweep value reaching it), as
/// `stepinfo` gives them; nothing when no case has them.
fn step_info_section(o: &mut String, p: &PresetReport, of: &str) {
    let mut t = TextTable::new(
        [
            "case",
            "arch",
            of,
            "ta",
            "rise",
            "peak",
            "@",
            "over %",
            "under %",
            "settling min",
            "max",
        ]
        .map(String::from)
        .to_vec(),
    );
    let mut any = false;
    for (i, c) in p.cases.iter().enumerate() {
        for a in c.arch.values() {
            let Some(m) = &a.minimum else { continue };
            let Some(&v) = m.at.first() else { continue };
            let Some(j) = p.sweep.iter().position(|&x| x == v) else {
                continue;
            };
            let Some(Some(s)) = a.step_info.get(j) else {
                continue;
            };
            any = true;
            let level = |x: Option<f64>| x.map_or("-".into(), |x| crate::report::magnitude(x, 4));
            t.row(vec![
                format!("[{}]", i + 1),
                a.arch.to_uppercase(),
                format!("{v:.2}"),
                m.samples.to_string(),
                s.rise_samples.map_or("-".into(), |k| k.to_string()),
                crate::report::magnitude(s.peak, 4),
                s.peak_samples.to_string(),
                fixed(s.overshoot_pct, 2),
                fixed(s.undershoot_pct, 2),
                level(s.settling_min),
                level(s.settling_max),
            ]);
        }
    }
    if any {
        let _ = writeln!(
            o,
            "  step metrics of each minimum's seek ({of} the longest reaching it), as stepinfo \
             gives them: times in samples from the seek's start (rise 10-90 %, peak @ its \
             sample), over/undershoot % of the move, settling min/max once risen:"
        );
        o.push_str(&t.render(4));
    }
}

/// Render one preset's report.
pub fn render(p: &PresetReport) -> String {
    let mut o = String::new();
    design_section(&mut o, p);
    margins_section(&mut o, p);
    sweep_section(&mut o, p);
    between::between_section(&mut o, p);
    if let Some(pop) = &p.population {
        o.push_str(&render_population(
            &p.id,
            &p.name,
            &p.model.method,
            p.time_unit_samples,
            pop,
        ));
    }
    o
}

/// The `--method all` table: per preset, the minimum `ta` of every case × architecture
/// under every method, with the `td` reaching it.
pub fn render_methods(rep: &Report) -> String {
    let mut o = String::new();
    let mut ids: Vec<&str> = Vec::new();
    for p in &rep.presets {
        if !ids.contains(&p.id.as_str()) {
            ids.push(&p.id);
        }
    }
    for u in &rep.undefined {
        if !ids.contains(&u.preset.as_str()) {
            ids.push(&u.preset);
        }
    }
    for (n, id) in ids.iter().enumerate() {
        if n > 0 {
            o.push('\n');
        }
        let runs: Vec<&PresetReport> = rep.presets.iter().filter(|p| p.id == *id).collect();
        let name = runs.first().map_or("", |p| p.name.as_str());
        let _ = writeln!(o, "{id} — {name}");
        let of = runs.first().map_or("td", |p| p.sweep_of.as_str());
        let _ = writeln!(
            o,
            "  inversion methods (preview = the wait before the seek moves):"
        );
        let w = runs
            .iter()
            .map(|p| p.model.method.chars().count())
            .chain(
                rep.undefined
                    .iter()
                    .filter(|u| u.preset == *id)
                    .map(|u| u.method.chars().count()),
            )
            .max()
            .unwrap_or(0);
        for p in &runs {
            let _ = writeln!(
                o,
                "    {:<w$}  n = {}, d = {}, preview {} samples{}",
                p.model.method,
                p.model.n,
                p.model.d,
                p.model.preview,
                p.model.tracking_note()
            );
        }
        for u in rep.undefined.iter().filter(|u| u.preset == *id) {
            let _ = writeln!(o, "    {:<w$}  undefined: {}", u.method, u.why);
        }
        let _ = writeln!(
            o,
            "  minimum ta [units] @ {of} reaching it (longest first):"
        );
        let mut header = vec!["case".to_string(), "arch".to_string()];
        header.extend(runs.iter().map(|p| p.model.method.clone()));
        let mut t = TextTable::new(header);
        if let Some(first) = runs.first() {
            for (ci, c) in first.cases.iter().enumerate() {
                for (arch, a) in c.arch.iter() {
                    let mut row = vec![c.name.clone(), a.arch.to_uppercase()];
                    for p in &runs {
                        let cell = p.cases.get(ci).map(|c| &c.arch[arch]).map_or_else(
                            || "-".to_string(),
                            |a| match &a.minimum {
                                None => "not settled".to_string(),
                                Some(m) => format!(
                                    "{:.2}{} @ {}",
                                    m.ta,
                                    if m.at_band_edge { "*" } else { "" },
                                    m.at.iter()
                                        .map(|v| format!("{v}"))
                                        .collect::<Vec<_>>()
                                        .join(",")
                                ),
                            },
                        );
                        row.push(cell);
                    }
                    t.row(row);
                }
            }
        }
        o.push_str(&t.render(4));
        if runs.iter().any(|p| {
            p.cases.iter().any(|c| {
                c.arch
                    .values()
                    .any(|a| a.minimum.as_ref().is_some_and(|m| m.at_band_edge))
            })
        }) {
            let _ = writeln!(o, "{EDGE_LEGEND}");
        }
    }
    o
}

/// What a `*` after a settle time means.
const EDGE_LEGEND: &str = "    * decided at the band edge: a sample lies within 1e-9 of the band, so a band a \
hair narrower settles later; a knife-edge result, not a margin";

/// The population section of a preset.
pub fn render_population(
    id: &str,
    name: &str,
    method: &str,
    unit: f64,
    p: &PopulationReport,
) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{id} — {name}: population of {} members (seed {}), {method}",
        p.count, p.seed
    );
    let ta = |v: Option<usize>| {
        v.map_or_else(
            || "not settled".to_string(),
            |k| format!("{:.2}", k as f64 / unit),
        )
    };
    for (what, stats) in [
        ("minimum ta over the sweep", &p.min_ta),
        (&*format!("ta at td = {}", p.td), &p.ta_at_td),
    ] {
        let _ = writeln!(o, "  {what} [units] (never settled counts as +inf):");
        let mut t = TextTable::new(vec![
            "arch".into(),
            "settled".into(),
            "mean (settled)".into(),
            "median".into(),
            "95th pct".into(),
            "worst".into(),
        ]);
        for s in stats.values() {
            t.row(vec![
                s.arch.to_uppercase(),
                format!("{:.1} %", 100.0 * s.settled_fraction),
                s.mean_settled
                    .map_or_else(|| "-".to_string(), |m| format!("{m:.3}")),
                ta(s.median_samples),
                ta(s.p95_samples),
                ta(s.worst_samples),
            ]);
        }
        o.push_str(&t.render(4));
    }
    let _ = writeln!(
        o,
        "  CLI against PI (minimum ta): better {:.1} %, equal {:.1} %, worse {:.1} %",
        100.0 * p.cli_better,
        100.0 * p.cli_equal,
        100.0 * p.cli_worse
    );
    between::population_section(&mut o, p);
    troubled_section(&mut o, p);
    o
}

/// The members that are unstable, invalid or never settle, the first twenty of them.
fn troubled_section(o: &mut String, p: &PopulationReport) {
    if p.troubled.is_empty() {
        let _ = writeln!(
            o,
            "  every member is stable and settles with both architectures"
        );
    } else {
        let _ = writeln!(
            o,
            "  {} member(s) unstable, invalid or never settling:",
            p.troubled.len()
        );
        for m in p.troubled.iter().take(20) {
            let params: Vec<String> = m
                .params
                .iter()
                .map(|(n, v)| format!("{n} = {v:.4}"))
                .collect();
            let _ = writeln!(
                o,
                "    #{:<6} {:<12} {}",
                m.index,
                m.status,
                params.join(", ")
            );
        }
        if p.troubled.len() > 20 {
            let _ = writeln!(
                o,
                "    … and {} more (--population lists every member)",
                p.troubled.len() - 20
            );
        }
    }
}
