//! The sweep and population tables as CSV (RFC 4180, written by the `csv` crate): one
//! row per (preset, case, architecture, sweep value), or per member; empty settle fields
//! mean "not settled". Fixed precision: sweep values and `ta` to 4 decimals, `ta_ms` to 6.

use std::io::{self, Write};

use super::{PopulationReport, Report, fixed, population::MemberList};

/// The header row of the sweep table.
pub const HEADER: [&str; 18] = [
    "preset",
    "case",
    "arch",
    "sweep_of",
    "td",
    "ta_samples",
    "ta_ms",
    "ta",
    "stable",
    "status",
    "band_edge",
    "rise_samples",
    "peak",
    "peak_samples",
    "overshoot_pct",
    "undershoot_pct",
    "settling_min",
    "settling_max",
];

/// The step-metric fields of a row ([`crate::seek::StepInfo`]; empty where there is
/// none).
fn step_fields(s: Option<&crate::seek::StepInfo>) -> [String; 7] {
    let Some(s) = s else {
        return Default::default();
    };
    [
        opt(s.rise_samples, |k| k.to_string()),
        super::num(s.peak),
        s.peak_samples.to_string(),
        super::num(s.overshoot_pct),
        super::num(s.undershoot_pct),
        opt(s.settling_min, super::num),
        opt(s.settling_max, super::num),
    ]
}

fn writer(out: &mut dyn Write) -> csv::Writer<&mut dyn Write> {
    csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(out)
}

fn io_err(e: csv::Error) -> io::Error {
    match e.into_kind() {
        csv::ErrorKind::Io(e) => e,
        other => io::Error::other(format!("{other:?}")),
    }
}

/// `settled`, `unconfirmed` (in the band to the end of a capped horizon, unproven
/// after) or `not settled`.
fn status(a: &super::ArchReport, j: usize) -> &'static str {
    if a.ta_samples.get(j).copied().flatten().is_some() {
        "settled"
    } else if a.unconfirmed_samples.get(j).copied().flatten().is_some() {
        "unconfirmed"
    } else {
        "not settled"
    }
}

fn opt<T>(v: Option<T>, f: impl Fn(T) -> String) -> String {
    v.map(f).unwrap_or_default()
}

/// Write the sweep table; `with_method` adds a `method` column after `arch`
/// (`--method all`).
pub fn write_sweeps(out: &mut dyn Write, rep: &Report, with_method: bool) -> io::Result<()> {
    let mut w = writer(out);
    let mut header: Vec<&str> = HEADER.to_vec();
    if with_method {
        header.insert(3, "method");
    }
    // Judged between the samples: two columns more (empty for a case judged at the
    // samples only).
    let between = rep.presets.iter().any(|p| p.intersample.is_some());
    if between {
        header.extend(["ta_between_samples", "between_differs"]);
    }
    w.write_record(&header).map_err(io_err)?;
    for p in &rep.presets {
        for c in &p.cases {
            for (_, a) in c.arch.iter() {
                for (j, v) in p.sweep.iter().enumerate() {
                    let mut row = vec![p.id.clone(), c.name.clone(), a.arch.clone()];
                    if with_method {
                        row.push(p.model.method.clone());
                    }
                    row.extend([
                        p.sweep_of.clone(),
                        fixed(*v, 4),
                        opt(a.ta_samples.get(j).copied().flatten(), |k| k.to_string()),
                        opt(a.ta_ms.get(j).copied().flatten(), |x| fixed(x, 6)),
                        opt(a.ta.get(j).copied().flatten(), |x| fixed(x, 4)),
                        c.stable.to_string(),
                        status(a, j).to_string(),
                        a.band_edge.get(j).copied().unwrap_or(false).to_string(),
                    ]);
                    row.extend(step_fields(a.step_info.get(j).and_then(Option::as_ref)));
                    if between {
                        let judged = !a.ta_between_samples.is_empty();
                        row.push(if judged {
                            opt(a.ta_between_samples.get(j).copied().flatten(), |x| {
                                super::num(x)
                            })
                        } else {
                            String::new()
                        });
                        row.push(
                            a.between_differs
                                .get(j)
                                .map_or(String::new(), ToString::to_string),
                        );
                    }
                    w.write_record(&row).map_err(io_err)?;
                }
            }
        }
    }
    w.flush()
}

/// One population to list member by member: preset id, samples per unit, method name,
/// and the report.
pub struct PopulationRows<'a> {
    /// Preset id.
    pub id: &'a str,
    /// Samples per normalized unit.
    pub unit: f64,
    /// Inversion method.
    pub method: &'a str,
    /// The population report (with members).
    pub report: &'a PopulationReport,
}

/// `--population --format csv`: one row per member; judged between the samples, four
/// more columns of settle times on the grid (samples; empty: not settled, or judged at
/// the samples only).
pub fn write_population(out: &mut dyn Write, pops: &[PopulationRows<'_>]) -> io::Result<()> {
    let mut w = writer(out);
    let between = pops
        .iter()
        .flat_map(|p| p.report.members.iter().flat_map(MemberList::reports))
        .any(|m| m.between.is_some());
    let mut head = vec![
        "preset",
        "method",
        "member",
        "params",
        "status",
        "pi_min_samples",
        "cli_min_samples",
        "pi_min",
        "cli_min",
        "td",
        "pi_at_td_samples",
        "cli_at_td_samples",
    ];
    if between {
        head.extend([
            "pi_min_between_samples",
            "cli_min_between_samples",
            "pi_at_td_between_samples",
            "cli_at_td_between_samples",
        ]);
    }
    w.write_record(&head).map_err(io_err)?;
    let grid = |v: Option<f64>| opt(v, super::num);
    let samples = |v: Option<usize>| opt(v, |k| k.to_string());
    for p in pops {
        let units = |v: Option<usize>| opt(v, |k| fixed(k as f64 / p.unit, 4));
        for m in p.report.members.iter().flat_map(MemberList::reports) {
            let params = m
                .params
                .iter()
                .map(|(n, v)| format!("{n}={}", super::num(*v)))
                .collect::<Vec<_>>()
                .join(";");
            let mut row = vec![
                p.id.to_string(),
                p.method.to_string(),
                m.index.to_string(),
                params,
                m.status.clone(),
                samples(m.min_samples.pi),
                samples(m.min_samples.cli),
                units(m.min_samples.pi),
                units(m.min_samples.cli),
                fixed(p.report.td, 4),
                samples(m.at_td_samples.pi),
                samples(m.at_td_samples.cli),
            ];
            if between {
                let b = m.between.as_ref();
                row.extend([
                    grid(b.and_then(|b| b.min_samples.pi)),
                    grid(b.and_then(|b| b.min_samples.cli)),
                    grid(b.and_then(|b| b.at_td_samples.pi)),
                    grid(b.and_then(|b| b.at_td_samples.cli)),
                ]);
            }
            w.write_record(&row).map_err(io_err)?;
        }
    }
    w.flush()
}

/// The sweep table as a string (the bench's export, tests).
pub fn sweeps_string(rep: &Report, with_method: bool) -> String {
    let mut v = Vec::new();
    // Writing into memory cannot fail.
    let _ = write_sweeps(&mut v, rep, with_method);
    String::from_utf8_lossy(&v).into_owned()
}

/// The robust designs' points, one row per (preset, architecture, profile, sweep value);
/// `optimum` and `pareto` mark the point's roles, an empty objective is "not settled".
pub fn write_design(
    out: &mut dyn Write,
    reports: &[super::design::DesignReport],
) -> io::Result<()> {
    let mut w = writer(out);
    w.write_record([
        "preset",
        "method",
        "arch",
        "objective",
        "profile",
        "family",
        "sweep_of",
        "value",
        "steps",
        "objective_samples",
        "objective_ms",
        "settled",
        "members",
        "peak_u",
        "peak_du",
        "within_limit",
        "optimum",
        "pareto",
    ])
    .map_err(io_err)?;
    for r in reports {
        for a in r.arch.values() {
            for p in &a.points {
                let same =
                    |q: &super::design::PointReport| q.profile == p.profile && q.value == p.value;
                w.write_record([
                    r.preset.clone(),
                    r.method.clone(),
                    a.arch.clone(),
                    r.objective.clone(),
                    p.profile.clone(),
                    p.family.clone(),
                    r.sweep_of.clone(),
                    fixed(p.value, 4),
                    opt(p.steps, |n| n.to_string()),
                    opt(p.objective_samples, |v| fixed(v, 4)),
                    opt(p.objective_ms, |v| fixed(v, 6)),
                    p.settled.to_string(),
                    r.members.to_string(),
                    super::num(p.peak_u),
                    opt(p.peak_du, super::num),
                    p.within_limit.to_string(),
                    a.optimum.as_ref().is_some_and(same).to_string(),
                    a.pareto.iter().any(same).to_string(),
                ])
                .map_err(io_err)?;
            }
        }
    }
    w.flush()
}

/// [`write_design`] as a string.
pub fn design_string(reports: &[super::design::DesignReport]) -> String {
    let mut v = Vec::new();
    // Writing into memory cannot fail.
    let _ = write_design(&mut v, reports);
    String::from_utf8_lossy(&v).into_owned()
}

/// The columns of an adaptation's rows ([`adapt_string`], [`adapt_population_string`]).
const ADAPT_HEADER: [&str; 11] = [
    "preset",
    "target",
    "noise",
    "seed",
    "learner",
    "arch",
    "seek",
    "ta_samples",
    "oracle_samples",
    "fixed_samples",
    "params",
];

/// Adaptation runs, one row per (noise level, realization, learner, architecture, seek):
/// the settle times of the seek, the oracle's and the fixed design's (empty: not
/// settled), and the estimate the seek was designed from (`name=value;…`; with
/// `model-td`, the sweep value the seek ran at last, `sweep_value=…`).
pub fn adapt_string(
    id: &str,
    target: &str,
    reports: &[(u64, super::adapt::AdaptReport)],
) -> String {
    let mut v = Vec::new();
    let mut w = writer(&mut v);
    let _ = w.write_record(ADAPT_HEADER);
    for (seed, r) in reports {
        adapt_rows(&mut w, id, target, *seed, r);
    }
    let _ = w.flush();
    drop(w);
    String::from_utf8_lossy(&v).into_owned()
}

/// `--adapt population`: every member's rows as [`adapt_string`] writes a case's, the
/// target `member:I` (the rows `--adapt member:I` prints); a member not run has none.
pub fn adapt_population_string(
    id: &str,
    seed: u64,
    members: &[super::adapt::MemberReport],
) -> String {
    let mut v = Vec::new();
    let mut w = writer(&mut v);
    let _ = w.write_record(ADAPT_HEADER);
    for m in members {
        if let Some(r) = &m.run {
            adapt_rows(&mut w, id, &format!("member:{}", m.member), seed, r);
        }
    }
    let _ = w.flush();
    drop(w);
    String::from_utf8_lossy(&v).into_owned()
}

/// One run's rows: per learner, architecture and seek.
fn adapt_rows<W: Write>(
    w: &mut csv::Writer<W>,
    id: &str,
    target: &str,
    seed: u64,
    r: &super::adapt::AdaptReport,
) {
    let samples = |x: Option<usize>| opt(x, |k| k.to_string());
    for run in &r.runs {
        let fixed = if run.arch == "pi" {
            &r.fixed_ta_samples.pi
        } else {
            &r.fixed_ta_samples.cli
        };
        for k in 0..run.ta_samples.len() {
            let mut params = run.params.get(k).map_or(String::new(), |p| {
                r.names
                    .iter()
                    .zip(p)
                    .map(|(n, v)| format!("{n}={}", super::num(*v)))
                    .collect::<Vec<_>>()
                    .join(";")
            });
            // The model learner choosing td: the sweep value the seek ran at, too.
            if let Some(v) = run.values.get(k) {
                params.push_str(";sweep_value=");
                params.push_str(&super::num(*v));
            }
            let _ = w.write_record([
                id.to_string(),
                target.to_string(),
                super::num(r.noise),
                seed.to_string(),
                run.learner.clone(),
                run.arch.clone(),
                (k + 1).to_string(),
                samples(run.ta_samples[k]),
                samples(run.oracle_samples[k]),
                samples(fixed.get(k).copied().flatten()),
                params,
            ]);
        }
    }
}

/// Final-state-control seeks, one row per (preset, method, N): seek times in samples
/// (empty: not settled), overshoot, peak |u| and |Δu|, the floor, and whether the row is
/// its method's best.
pub fn feedforward_string(reports: &[super::feedforward::FeedforwardReport]) -> String {
    let mut v = Vec::new();
    let mut w = writer(&mut v);
    let _ = w.write_record([
        "preset",
        "open_loop",
        "intersample",
        "method",
        "steps",
        "value_samples",
        "worst_samples",
        "median_samples",
        "worst_at_samples",
        "sampled_differs",
        "overshoot",
        "peak_u",
        "peak_du",
        "floor_samples",
        "best",
    ]);
    for r in reports {
        for row in &r.rows {
            let best = r
                .best
                .iter()
                .any(|b| b.method == row.method && b.steps == row.steps);
            let _ = w.write_record([
                r.preset.clone(),
                r.open_loop.to_string(),
                r.intersample.to_string(),
                row.method.clone(),
                row.steps.to_string(),
                super::num(row.value),
                opt(row.worst, super::num),
                opt(row.median, super::num),
                opt(row.worst_sampled, |k| k.to_string()),
                row.sampled_differs.to_string(),
                super::num(row.overshoot),
                super::num(row.peak_u),
                super::num(row.peak_du),
                opt(row.floor, super::num),
                best.to_string(),
            ]);
        }
    }
    drop(w);
    String::from_utf8_lossy(&v).into_owned()
}

/// The residual vibration's spectra of the final-state seeks, one row per bin of each
/// best row's worst member: `preset,open_loop,method,steps,member,from_samples,hz,amplitude`
/// (amplitude in output units, one-sided, rectangular window from the seek time to 10 ms
/// later).
pub fn residual_string(reports: &[super::feedforward::FeedforwardReport]) -> String {
    let mut v = Vec::new();
    let mut w = writer(&mut v);
    let _ = w.write_record([
        "preset",
        "open_loop",
        "method",
        "steps",
        "member",
        "from_samples",
        "hz",
        "amplitude",
    ]);
    for r in reports {
        for res in &r.residual {
            for (hz, a) in res.hz.iter().zip(&res.amplitude) {
                let _ = w.write_record([
                    r.preset.clone(),
                    r.open_loop.to_string(),
                    res.method.clone(),
                    res.steps.to_string(),
                    res.member.clone(),
                    super::num(res.from_samples),
                    super::num(*hz),
                    super::num(*a),
                ]);
            }
        }
    }
    drop(w);
    String::from_utf8_lossy(&v).into_owned()
}
