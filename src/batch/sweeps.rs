//! The sweep and population runs of a batch, and their output in every format.

use rayon::prelude::*;
use std::io::Write;

use super::{BatchError, Format, MethodChoice, Options, Outcome, io_error};
use crate::population::PopulationRun;
use crate::report::text as table;
use crate::{
    inverse::Method,
    report::{self, Analysis, PopulationReport, PresetReport, Report, UndefinedMethod},
    study::Study,
};

/// Studies to run, each with its preset id.
pub type Runs = Vec<(String, Study)>;

/// One study with the method choice applied (`All` is not a single method).
pub fn with_method(
    id: &str,
    study: &Study,
    choice: MethodChoice,
    option: &str,
) -> Result<Study, BatchError> {
    match choice {
        MethodChoice::Preset => Ok(study.clone()),
        MethodChoice::One(m) => study.with_method(m).map_err(|e| BatchError::core(id, e)),
        MethodChoice::All => Err(BatchError::Usage(format!(
            "{option} shows one seek or loop: give one --method, not all"
        ))),
    }
}

/// Apply a method choice: the studies to run and, for `All`, the undefined combinations.
pub fn with_methods(
    studies: Runs,
    choice: MethodChoice,
) -> Result<(Runs, Vec<UndefinedMethod>), BatchError> {
    match choice {
        MethodChoice::Preset => Ok((studies, Vec::new())),
        MethodChoice::One(_) => studies
            .into_iter()
            .map(|(id, s)| with_method(&id, &s, choice, "--method").map(|s| (id, s)))
            .collect::<Result<Vec<_>, _>>()
            .map(|v| (v, Vec::new())),
        MethodChoice::All => {
            let mut runs = Vec::new();
            let mut undefined = Vec::new();
            for (id, s) in studies {
                for m in Method::ALL {
                    match s.with_method(m) {
                        Ok(sm) => runs.push((id.clone(), sm)),
                        Err(e) => undefined.push(UndefinedMethod {
                            preset: id.clone(),
                            method: m.name(),
                            why: e.to_string(),
                        }),
                    }
                }
            }
            Ok((runs, undefined))
        }
    }
}

/// How the populations of a run are run.
#[derive(Debug, Clone, Copy)]
pub struct PopulationOptions {
    /// Members instead of each preset's count.
    pub members: Option<usize>,
    /// The work budget ([`crate::limits::WORK_BUDGET`] unless raised).
    pub budget: f64,
    /// List every member in the report.
    pub with_members: bool,
}

/// Every study's population estimated against the budget before any runs, so that a
/// run over it is refused before work starts. The check holds for the whole run: the
/// estimates add up.
fn within_budget(studies: &[(String, Study)], run: PopulationOptions) -> Result<(), BatchError> {
    let mut total = 0.0;
    for (id, s) in studies {
        let Some(pop) = s.population() else {
            continue;
        };
        let count = run.members.unwrap_or(pop.count);
        let limit = crate::limits::MAX_MEMBER_SWEEP_POINTS;
        let points = s.sweep_values().len();
        if count.saturating_mul(points) > limit {
            return Err(BatchError::Usage(format!(
                "{id}: {count} members × {points} sweep points is above the limit of {limit} \
                 member-points; ask for fewer members"
            )));
        }
        total += PopulationRun::new(s, pop)
            .within(count, run.budget - total)
            .map_err(|e| BatchError::core(id, e))?;
    }
    Ok(())
}

/// Run a study's population (if it declares one) at the sweep's most aggressive value,
/// with a progress bar on stderr when it is a terminal and the run is long.
fn population(
    id: &str,
    s: &Study,
    run: PopulationOptions,
    merged: Option<crate::population::PopulationResult>,
) -> Result<Option<PopulationReport>, BatchError> {
    let Some(pop) = s.population() else {
        return Ok(None);
    };
    let count = run.members.unwrap_or(pop.count);
    let index = s.sweep_values().len().saturating_sub(1);
    let r = match merged {
        Some(r) => r,
        None => run_population(s, pop, count, index)?,
    };
    super::check::worst_members(id, s, &r)?;
    Ok(Some(PopulationReport::new(
        pop,
        &r,
        s.time_unit(),
        run.with_members,
    )))
}

/// Run the population with a progress bar on stderr when it is a terminal and the run
/// long enough to want one (only the command line draws bars).
fn run_population(
    s: &Study,
    pop: &crate::family::Population,
    count: usize,
    index: usize,
) -> Result<crate::population::PopulationResult, BatchError> {
    let run = PopulationRun::new(s, pop);
    let label = format!("population of {}", report::printable(s.name()));
    super::progress::with_bar(count, run.work(count), &label, |p| {
        run.run_with(count, index, p)
    })
    .ok_or_else(|| BatchError::Usage("the population run was cancelled".into()))
}

/// Sweep every study, with its population when it declares one, and the step metrics
/// of every seek (`every_step`; else of each minimum's only, all the table prints).
pub fn report_with(
    studies: &[(String, Study)],
    run: PopulationOptions,
    every_step: bool,
) -> Result<Report, BatchError> {
    within_budget(studies, run)?;
    // The presets are independent: swept side by side on every core, reported in order
    // (and the first failure in that order is the one reported).
    let presets = studies
        .par_iter()
        .map(|(id, s)| {
            let analysis = Analysis::of(s).map_err(|e| BatchError::core(id, e))?;
            super::check::minima(id, s, &analysis)?;
            let mut p = PresetReport::with_steps(id, s, &analysis, every_step);
            p.population = population(id, s, run, None)?;
            Ok(p)
        })
        .collect::<Vec<Result<PresetReport, BatchError>>>()
        .into_iter()
        .collect::<Result<Vec<_>, BatchError>>()?;
    Ok(Report::new(presets))
}

/// Write the sweep report in the chosen format.
pub fn write(rep: &Report, opts: &Options, out: &mut dyn Write) -> Result<(), BatchError> {
    let all = opts.method == MethodChoice::All;
    let text = match opts.format {
        Format::Table if all => table::render_methods(&rep.printable()),
        Format::Table => rep
            .printable()
            .presets
            .iter()
            .map(table::render)
            .collect::<Vec<_>>()
            .join("\n"),
        Format::Json => json(rep)?,
        Format::Csv => report::csv::sweeps_string(rep, all),
    };
    out.write_all(text.as_bytes()).map_err(io_error)
}

fn json(v: &impl serde::Serialize) -> Result<String, BatchError> {
    report::json::to_string_pretty(v)
        .map(|s| format!("{s}\n"))
        .map_err(BatchError::json)
}

/// `--shard` (write one shard's file) or `--merge` (print what one run prints, from
/// the shards): one preset with a population.
fn shards(
    runs: &[(String, Study)],
    opts: &Options,
    run: PopulationOptions,
    shard: Option<super::shard::Shard>,
    merge: &[std::path::PathBuf],
    out: &mut dyn Write,
) -> Result<Outcome, BatchError> {
    let [(id, s)] = runs else {
        return Err(BatchError::Usage(
            "--shard and --merge take one preset and its inversion method".into(),
        ));
    };
    let Some(pop) = s.population() else {
        return Err(BatchError::Usage(format!(
            "--shard and --merge: {id} declares no population"
        )));
    };
    if s.intersample() > 1 {
        // A shard file records settle times at the samples: a merge could not give the
        // between-sample figures one run gives.
        return Err(BatchError::Usage(format!(
            "--shard and --merge judge at the samples, and {id} judges between them \
             ({} points per sample): run --population whole, or add --intersample 1",
            s.intersample()
        )));
    }
    let count = run.members.unwrap_or(pop.count);
    if let Some(sh) = shard {
        if opts.format != Format::Table {
            return Err(BatchError::Usage(
                "--shard writes its own JSON file; drop --format".into(),
            ));
        }
        let slice = crate::report::shard::slice(sh.index, sh.of, count);
        PopulationRun::new(s, pop)
            .within(slice.len(), run.budget)
            .map_err(|e| BatchError::core(id, e))?;
        return super::shard::write(id, s, count, sh, out).map(|()| Outcome::Ok);
    }
    let merged = super::shard::merge(id, s, count, merge)?;
    let pops: Vec<_> = population(id, s, run, Some(merged))?
        .into_iter()
        .map(|p| (id.as_str(), s, p))
        .collect();
    write_populations(&pops, opts, out)
}

/// `--population`: only the populations, every member listed, each labelled with its
/// preset and inversion method.
pub fn population_only(
    runs: &[(String, Study)],
    opts: &Options,
    shard: Option<super::shard::Shard>,
    merge: &[std::path::PathBuf],
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<Outcome, BatchError> {
    let run = PopulationOptions {
        members: opts.members,
        budget: opts.budget,
        with_members: true,
    };
    if shard.is_some() || !merge.is_empty() {
        return shards(runs, opts, run, shard, merge, out);
    }
    within_budget(runs, run)?;
    let mut pops = Vec::new();
    for (id, s) in runs {
        match population(id, s, run, None)? {
            Some(p) => pops.push((id.as_str(), s, p)),
            // A note that cannot be written changes nothing.
            None => {
                let _ = writeln!(err, "{id}: declares no population (skipped)");
            }
        }
    }
    if pops.is_empty() {
        return Err(BatchError::Usage(
            "--population: none of the presets declares a population".into(),
        ));
    }
    write_populations(&pops, opts, out)
}

/// Print population reports as a table, CSV or JSON.
fn write_populations(
    pops: &[(&str, &Study, PopulationReport)],
    opts: &Options,
    out: &mut dyn Write,
) -> Result<Outcome, BatchError> {
    let method = |s: &Study| s.design().method_label();
    let text = match opts.format {
        Format::Table => pops
            .iter()
            .map(|(id, s, p)| {
                table::render_population(
                    &report::printable(id),
                    &report::printable(s.name()),
                    &method(s),
                    s.time_unit(),
                    p,
                )
            })
            .collect::<Vec<_>>()
            .join("\n"),
        Format::Csv => {
            let methods: Vec<String> = pops.iter().map(|(_, s, _)| method(s)).collect();
            let rows: Vec<report::csv::PopulationRows<'_>> = pops
                .iter()
                .zip(&methods)
                .map(|((id, s, p), m)| report::csv::PopulationRows {
                    id,
                    unit: s.time_unit(),
                    method: m,
                    report: p,
                })
                .collect();
            // Streamed, as the JSON is.
            let mut w = std::io::BufWriter::new(&mut *out);
            report::csv::write_population(&mut w, &rows).map_err(io_error)?;
            w.flush().map_err(io_error)?;
            return Ok(Outcome::Ok);
        }
        Format::Json => {
            // Streamed: a population's every member is written as it is serialized.
            #[derive(serde::Serialize)]
            struct Entry<'a> {
                id: &'a str,
                name: &'a str,
                method: String,
                population: &'a PopulationReport,
            }
            #[derive(serde::Serialize)]
            struct Doc<'a> {
                schema: &'static str,
                presets: Vec<Entry<'a>>,
            }
            let doc = Doc {
                schema: "seekbench.population/1",
                presets: pops
                    .iter()
                    .map(|(id, s, p)| Entry {
                        id,
                        name: s.name(),
                        method: method(s),
                        population: p,
                    })
                    .collect(),
            };
            let mut w = std::io::BufWriter::new(&mut *out);
            report::json::to_writer_pretty(&mut w, &doc).map_err(BatchError::json)?;
            w.write_all(b"\n").map_err(io_error)?;
            w.flush().map_err(io_error)?;
            return Ok(Outcome::Ok);
        }
    };
    out.write_all(text.as_bytes()).map_err(io_error)?;
    Ok(Outcome::Ok)
}
