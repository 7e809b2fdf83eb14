//! Seeks that learn as text (`--batch --adapt`).

use std::fmt::Write as _;

use crate::{
    error::Short,
    inverse::Arch,
    report::{
        self,
        adapt::{AdaptReport, GapRow, PopulationAdaptReport, RunReport},
    },
    study::Study,
};

fn ta(v: Option<usize>) -> String {
    v.map_or("n/s".into(), |k| k.to_string())
}

/// A settle time on the grid, samples.
fn ta_grid(v: Option<f64>) -> String {
    v.map_or("n/s".into(), |t| report::fixed(t, 2))
}

fn params(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.6}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// One learner's seeks, row by row.
fn seek_rows(o: &mut String, r: &AdaptReport, run: &RunReport, grid: bool) {
    let arch = if run.arch == "pi" {
        Arch::Pi
    } else {
        Arch::Cli
    };
    let _ = writeln!(
        o,
        "\n{} {}  seek  ta [smp]  oracle  fixed  {}‖e‖        {}",
        arch.name(),
        run.learner,
        if grid {
            "grid: ta  oracle   fixed  "
        } else {
            ""
        },
        match run.learner.as_str() {
            "model" => "estimate used",
            "shaping" => "tried",
            _ => "",
        }
    );
    for k in 0..run.ta_samples.len() {
        let on_grid = if grid {
            format!(
                "{:>8}  {:>6}  {:>6}  ",
                ta_grid(run.ta_between_samples.get(k).copied().flatten()),
                ta_grid(run.oracle_between_samples.get(k).copied().flatten()),
                ta_grid(
                    r.fixed_ta_between_samples
                        .as_ref()
                        .and_then(|f| f[arch].get(k).copied().flatten())
                ),
            )
        } else {
            String::new()
        };
        let _ = writeln!(
            o,
            "         {:>4}  {:>8}  {:>6}  {:>5}  {on_grid}{:<10.3e} {}",
            k + 1,
            ta(run.ta_samples[k]),
            ta(run.oracle_samples[k]),
            ta(r.fixed_ta_samples[arch].get(k).copied().flatten()),
            run.error_norm[k],
            if let Some(p) = run.profiles.get(k) {
                // The shaping search: the td and profile it tried.
                format!("td {} {p}", run.params[k][0])
            } else {
                let est = params(run.params.get(k).map_or(&[][..], Vec::as_slice));
                // The model learner choosing td: the td it ran at, then the estimate.
                match run.values.get(k) {
                    Some(v) => format!("at {} {est}", crate::error::Short(*v)),
                    None => est,
                }
            }
        );
    }
    if run.learner == "model" || run.learner == "model-td" {
        let last = params(&run.final_params);
        let _ = writeln!(o, "         final estimate {last}");
        // Named only where it reads differently: estimates apart by rounding print alike
        // (the JSON report keeps both exactly).
        let kept = params(&run.kept);
        if !run.kept.is_empty() && kept != last {
            let _ = writeln!(
                o,
                "         design kept: from {kept} (the guard's last accepted estimate)"
            );
        }
    }
    if let Some(t) = &run.ilc {
        let _ = writeln!(
            o,
            "         λ {:.3e} ({}); the noise it leaves on y: sd ≤ {:.2e}; learns {} samples from \
             {} of error",
            t.lambda,
            if t.lambda > t.lambda_floor {
                let ratio = t.lambda / t.lambda_floor;
                let digits = if ratio >= 10.0 { 0 } else { 2 };
                format!("{ratio:.digits$}× the floor, from the noise")
            } else {
                "the floor".to_string()
            },
            t.noise_on_y,
            t.input_window,
            t.error_window
        );
    }
    for n in &run.notes {
        let _ = writeln!(o, "         note: {n}");
    }
}

/// A generalization table: one row per sweep value, `oracle / fixed / model / ilc` per
/// architecture as `cell` gives them (rows it gives nothing for are left out).
fn generalization_table(
    o: &mut String,
    r: &AdaptReport,
    s: &Study,
    title: &str,
    width: usize,
    cell: impl Fn(&report::adapt::GeneralizationReport, Arch) -> Option<[String; 4]>,
) {
    let _ = writeln!(
        o,
        "\n{title}: oracle / fixed / model / ilc\n{:>6}  {:<width$} {:<width$}",
        s.sweep_of().key(),
        "PI",
        "CLI"
    );
    for g in &r.generalization {
        let (Some(pi), Some(cli)) = (cell(g, Arch::Pi), cell(g, Arch::Cli)) else {
            continue;
        };
        let _ = writeln!(
            o,
            "{:>6}  {:<width$} {:<width$}",
            report::fixed(g.value, 2),
            pi.join(" / "),
            cli.join(" / ")
        );
    }
}

/// One plant: every seek, then the generalization table.
pub fn seek_table(r: &AdaptReport, s: &Study) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "estimating {} from {} (nominal){}",
        r.names.join(", "),
        params(&r.nominal),
        r.truth
            .as_ref()
            .map_or(String::new(), |t| format!("; truth {}", params(t)))
    );
    let grid = r.intersample.is_some();
    if let Some(m) = r.intersample {
        let _ = writeln!(
            o,
            "judged between the samples too, {m} points per sample: the true head's ta, the \
             oracle's and the fixed design's on the grid [smp] after the sampled ones"
        );
    }
    if let Some(why) = &r.at_samples_only {
        let _ = writeln!(o, "judged at the samples only: the true plant {why}");
    }
    for run in &r.runs {
        seek_rows(&mut o, r, run, grid);
    }
    let _ = writeln!(
        o,
        "\nmodel learner within one sample of the oracle at every {} after: PI {}, CLI {} seeks",
        s.sweep_of().key(),
        r.seeks_to_oracle.pi.map_or("no".into(), |k| k.to_string()),
        r.seeks_to_oracle.cli.map_or("no".into(), |k| k.to_string()),
    );
    generalization_table(
        &mut o,
        r,
        s,
        "generalization (no noise), ta [smp]",
        24,
        |g, a| {
            Some([
                ta(g.oracle[a]),
                ta(g.fixed[a]),
                ta(g.model[a]),
                ta(g.ilc[a]),
            ])
        },
    );
    if grid {
        generalization_table(
            &mut o,
            r,
            s,
            "the same between the samples, ta [smp] on the grid",
            36,
            |g, a| {
                let b = g.between.as_ref()?;
                Some([b.oracle[a], b.fixed[a], b.model[a], b.ilc[a]].map(ta_grid))
            },
        );
    }
    o
}

/// Several noise levels, each over its realizations: convergence (the most seeks any
/// realization needed), the estimate's bias and spread, the worst last-seek gap.
pub fn noise_table(reports: &[AdaptReport], seeds: usize) -> String {
    let mut o = String::new();
    let truth = reports.first().and_then(|r| r.truth.clone());
    let _ = writeln!(
        o,
        "{seeds} noise realizations per level; estimate: mean ± sd over them{}",
        truth.as_ref().map_or(String::new(), |t| format!(
            ", bias = mean − truth ({})",
            params(t)
        ))
    );
    let _ = writeln!(
        o,
        "{:>8}  {:>8}  {:>8}  {:<30}  {:<30}  worst last seek − oracle [smp]: PI model/ilc, CLI model/ilc",
        "noise σ", "PI seeks", "CLI seeks", "PI estimate", "CLI estimate"
    );
    for level in reports.chunks(seeds.max(1)) {
        let worst_seeks = |a: Arch| {
            level
                .iter()
                .map(|r| r.seeks_to_oracle[a])
                .try_fold(0, |m, k| k.map(|k| m.max(k)))
                .map_or("no".into(), |k| k.to_string())
        };
        let est = |arch: &str| {
            let v: Vec<f64> = level
                .iter()
                .filter_map(|r| {
                    r.runs
                        .iter()
                        .find(|x| x.learner == "model" && x.arch == arch)
                        .and_then(|x| x.final_params.first().copied())
                })
                .collect();
            if v.is_empty() {
                return "-".to_string();
            }
            let n = v.len() as f64;
            let mean = v.iter().sum::<f64>() / n;
            let sd = (v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n).sqrt();
            let bias = truth
                .as_ref()
                .and_then(|t| t.first())
                .map_or(String::new(), |t| format!(" ({:+.1e})", mean - t));
            format!("{mean:.4} ± {sd:.1e}{bias}")
        };
        let worst_gap = |learner: &str, arch: &str| {
            level
                .iter()
                .filter_map(|r| {
                    let x = r
                        .runs
                        .iter()
                        .find(|x| x.learner == learner && x.arch == arch)?;
                    let k = x.ta_samples.len().checked_sub(1)?;
                    Some(match (x.ta_samples[k], x.oracle_samples[k]) {
                        (Some(a), Some(b)) => a as i64 - b as i64,
                        _ => i64::MAX,
                    })
                })
                .max()
                .map_or("-".into(), |g| {
                    if g == i64::MAX {
                        "n/s".into()
                    } else {
                        format!("{g:+}")
                    }
                })
        };
        let _ = writeln!(
            o,
            "{:>8}  {:>8}  {:>8}  {:<30}  {:<30}  {} / {}, {} / {}",
            Short(level[0].noise).to_string(),
            worst_seeks(Arch::Pi),
            worst_seeks(Arch::Cli),
            est("pi"),
            est("cli"),
            worst_gap("model", "pi"),
            worst_gap("ilc", "pi"),
            worst_gap("model", "cli"),
            worst_gap("ilc", "cli"),
        );
    }
    o
}

/// The population's gaps to the oracle, per learner and architecture: at the samples,
/// and on the grid between them where the bench judges there.
pub fn population_table(r: &PopulationAdaptReport) -> String {
    let mut o = String::new();
    let run = r.members - r.skipped.len();
    let _ = writeln!(
        o,
        "{} members ({} not run); ta − oracle ta [samples], n/s: not settled",
        r.members,
        r.skipped.len()
    );
    let whole = |v: Option<i64>| v.map_or("n/s".into(), |x| format!("{x:+}"));
    for (title, rows) in [
        ("last seek, at the run's td", &r.at_value),
        ("minimum over the sweep (no noise)", &r.at_minimum),
    ] {
        gap_block(&mut o, title, rows, run, 6, whole);
    }
    if let Some(b) = &r.between {
        let judged = run - b.at_samples_only.len();
        let _ = write!(
            o,
            "\njudged between the samples, {} points per sample, on each member's continuous \
             head ({judged} of {run} members",
            b.per_sample
        );
        match b.at_samples_only.first() {
            Some((i, why)) => {
                let _ = writeln!(o, "; member {i} and others at the samples only: {why})");
            }
            None => {
                let _ = writeln!(o, ")");
            }
        }
        let frac = |v: Option<f64>| v.map_or("n/s".into(), |x| format!("{x:+.1}"));
        if judged == 0 {
            return o;
        }
        for (title, rows) in [
            (
                "last seek, at the run's td, between the samples",
                &b.at_value,
            ),
            (
                "minimum over the sweep (no noise), between the samples",
                &b.at_minimum,
            ),
        ] {
            gap_block(&mut o, title, rows, judged, 8, frac);
        }
    }
    o
}

/// One block of gap rows under `title`, `of` members counted, the figures `w` wide.
fn gap_block<T: Copy>(
    o: &mut String,
    title: &str,
    rows: &[GapRow<T>],
    of: usize,
    w: usize,
    f: impl Fn(Option<T>) -> String,
) {
    let (m, p) = (w, w.saturating_sub(1));
    let _ = writeln!(
        o,
        "\n{title}\n  arch  learner  {:>m$}  {:>p$}  {:>p$}  within 1 sample",
        "median", "p95", "worst"
    );
    for g in rows {
        let _ = writeln!(
            o,
            "  {:<4}  {:<7}  {:>m$}  {:>p$}  {:>p$}  {}/{of}",
            g.arch,
            g.learner,
            f(g.median),
            f(g.p95),
            f(g.worst),
            g.within_one,
        );
    }
}
