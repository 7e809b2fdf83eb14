//! `--adapt CASE|member:I|population`: repeated seeks that learn (the model learner and
//! ILC), as a table or JSON.
//!
//! ```text
//! seekbench --batch disk-drive --adapt 'low-frequency error' --seeks 5
//! seekbench --batch disk-drive --adapt 'low-frequency error' --noise 0,0.001,0.01
//! seekbench --batch disk-drive --adapt population --seeks 10 --noise 0.001
//! ```

use std::io::Write;

use super::{BatchError, Format, io_error};
use crate::{
    adapt::{AdaptOptions, Adaptation, Learner},
    error::Short,
    report::{
        self,
        adapt::{AdaptReport, MemberReport, PopulationAdaptReport},
        text::adapt::{noise_table, population_table, seek_table},
    },
    study::Study,
};

/// Noise realizations (seeds `seed`, `seed + 1`, …) per level of a noise table.
pub const NOISE_SEEDS: u64 = 8;

/// What an adaptation run asks for.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptRequest {
    /// A case name, `member:I`, or `population`.
    pub target: String,
    /// Seeks per run.
    pub seeks: usize,
    /// Noise levels σ (output units), one run each.
    pub noise: Vec<f64>,
    /// Noise seed.
    pub seed: u64,
    /// Learners.
    pub learners: Vec<Learner>,
    /// Sweep value (default: the sweep's shortest).
    pub value: Option<f64>,
}

/// How many noise realizations a population run's figures average over, as its table
/// says it (nothing without noise).
fn realizations(noise: f64, draws: usize) -> String {
    if noise > 0.0 {
        format!(
            "noise: every member and every seek its own realization (streams from the seed, \
             the member and the seek): {draws} of them\n"
        )
    } else {
        String::new()
    }
}

/// The noise seed of a run on `target` seeded `seed`: a population member draws its own
/// noise, as in the population's run ([`crate::adapt::member_seed`]).
fn noise_seed(target: &str, seed: u64) -> u64 {
    target
        .strip_prefix("member:")
        .and_then(|i| i.trim().parse::<usize>().ok())
        .map_or(seed, |i| crate::adapt::member_seed(seed, i))
}

/// The options of a run of `req` at sweep value `value` and noise `noise`.
fn options(req: &AdaptRequest, value: f64, noise: f64) -> AdaptOptions {
    AdaptOptions {
        seeks: req.seeks,
        noise,
        seed: req.seed,
        learners: req.learners.clone(),
        value,
        keep_signals: false,
    }
}

/// Run `req` on preset `id` and print it.
pub fn run(
    id: &str,
    s: &Study,
    req: &AdaptRequest,
    members: Option<usize>,
    budget: f64,
    format: Format,
    out: &mut dyn Write,
) -> Result<(), BatchError> {
    let value = req.value.unwrap_or_else(|| {
        s.sweep_values()
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    });
    noise_in_range(id, s, req)?;
    let opts = |noise: f64| options(req, value, noise);
    let ctx = Adaptation::new(s).map_err(|e| BatchError::core(id, e))?;
    let head = |noise: &str| {
        format!(
            "{} — adaptation on {}: {} seeks at {} {}, noise σ {noise} (seed {}), {}\n",
            report::printable(s.name()),
            report::printable(&req.target),
            req.seeks,
            s.sweep_of().key(),
            Short(value),
            req.seed,
            s.design().method_label()
        )
    };
    if req.target == "population" {
        let text = population(id, s, req, &ctx, value, members, budget, format, &head)?;
        return write(out, &text);
    }
    let (plant, truth, grid) = target(id, s, &ctx, &req.target, members)?;
    let mut reports = Vec::new();
    let mut seeds_used = Vec::new();
    // One noise level: one run. Several: NOISE_SEEDS realizations of each.
    let seeds = if req.noise.len() == 1 { 1 } else { NOISE_SEEDS };
    let runs = req.noise.len() * seeds as usize;
    within_budget(id, s, req, budget, runs, &|noise| {
        ctx.work(&plant, truth.as_deref(), &opts(noise))
    })?;
    for &noise in &req.noise {
        for k in 0..seeds {
            let seed = req.seed + k;
            let o = AdaptOptions {
                seed: noise_seed(&req.target, seed),
                ..opts(noise)
            };
            let r = ctx
                .run_judged(&plant, grid.clone(), truth.clone(), &o)
                .map_err(|e| BatchError::core(id, e))?;
            reports.push(AdaptReport::new(&r, noise));
            seeds_used.push(seed);
        }
    }
    let text = match format {
        Format::Json => json(&serde_json::json!({
            "schema": "seekbench.adapt/1", "preset": id, "target": req.target,
            "value": value, "seeks": req.seeks, "seed": req.seed, "runs": reports,
        }))?,
        Format::Table if reports.len() == 1 => {
            head(&Short(req.noise[0]).to_string()) + &seek_table(&reports[0], s)
        }
        Format::Table => {
            let levels: Vec<String> = req.noise.iter().map(|n| Short(*n).to_string()).collect();
            head(&levels.join(", ")) + &noise_table(&reports, seeds as usize)
        }
        Format::Csv => {
            let rows: Vec<(u64, AdaptReport)> = seeds_used.into_iter().zip(reports).collect();
            report::csv::adapt_string(id, &req.target, &rows)
        }
    };
    write(out, &text)
}

/// `--adapt population`: every member's run, with a progress bar where it is long, and
/// its report as `format` asks (`head` opens the table).
#[allow(clippy::too_many_arguments)]
fn population(
    id: &str,
    s: &Study,
    req: &AdaptRequest,
    ctx: &Adaptation<'_>,
    value: f64,
    members: Option<usize>,
    budget: f64,
    format: Format,
    head: &dyn Fn(&str) -> String,
) -> Result<String, BatchError> {
    let pop = s.population().ok_or_else(|| {
        BatchError::Usage(format!("--adapt population: {id} declares no population"))
    })?;
    let count = members.unwrap_or(pop.count);
    let noise = single_noise(req)?;
    let mut opts = options(req, value, noise);
    // The population's table compares the model learner and ILC at the run's td; the
    // learner that chooses its td runs on one case or member.
    opts.learners.retain(|&l| l != Learner::ModelTd);
    if opts.learners.is_empty() {
        return Err(BatchError::Usage(
            "--adapt population --learner model-td: the population's table compares the \
             learners at the run's td; the model learner that chooses its td runs on a case \
             or member:I (--adapt member:0 --learner model-td)"
                .into(),
        ));
    }
    let work = ctx
        .population_within(count, &opts, budget)
        .map_err(|e| BatchError::core(id, e))?;
    let label = format!("adaptation on {}", report::printable(s.name()));
    let gaps = super::progress::with_bar(count, work, &label, |p| {
        ctx.population_with(count, &opts, p)
    });
    let learners: Vec<&str> = opts.learners.iter().map(|l| l.name()).collect();
    let rep = PopulationAdaptReport::new(&gaps, &learners, s.intersample());
    Ok(match format {
        Format::Json => json(&serde_json::json!({
            "schema": "seekbench.adapt-population/1",
            "preset": id, "value": value, "noise": noise, "seeks": req.seeks,
            "seed": req.seed, "report": rep,
            "judged_at_samples_only": rep.judged_at_samples_only(),
            "noise_realizations": if noise > 0.0 { count * req.seeks } else { 0 },
            "members": MemberReport::all(&gaps, noise),
        }))?,
        Format::Table => {
            head(&Short(noise).to_string())
                + &realizations(noise, count * req.seeks)
                + &population_table(&rep)
        }
        Format::Csv => {
            report::csv::adapt_population_string(id, req.seed, &MemberReport::all(&gaps, noise))
        }
    })
}

/// Write `text` with no trailing blanks on its lines.
fn write(out: &mut dyn Write, text: &str) -> Result<(), BatchError> {
    let mut t: String = text
        .lines()
        .map(str::trim_end)
        .collect::<Vec<_>>()
        .join("\n");
    t.push('\n');
    out.write_all(t.as_bytes()).map_err(io_error)
}

fn single_noise(req: &AdaptRequest) -> Result<f64, BatchError> {
    match req.noise[..] {
        [n] => Ok(n),
        _ => Err(BatchError::Usage(
            "--adapt population takes one --noise level".into(),
        )),
    }
}

fn json(v: &serde_json::Value) -> Result<String, BatchError> {
    report::json::to_string_pretty(v)
        .map(|s| format!("{s}\n"))
        .map_err(BatchError::json)
}

/// The work of `runs` runs (the most expensive noise level's, each) within `budget`.
fn within_budget(
    id: &str,
    s: &Study,
    req: &AdaptRequest,
    budget: f64,
    runs: usize,
    work_of: &dyn Fn(f64) -> f64,
) -> Result<(), BatchError> {
    let per_run = req.noise.iter().fold(0.0_f64, |w, &n| w.max(work_of(n)));
    let work = per_run * runs as f64;
    if work <= budget {
        return Ok(());
    }
    Err(BatchError::core(
        id,
        crate::error::Error::OverBudget {
            what: format!("--adapt {} on {:?}", req.target, s.name()),
            members: runs,
            per_member: per_run,
            work,
            budget,
        },
    ))
}

/// Every noise level at most [`MAX_NOISE_MOVES`](crate::limits::MAX_NOISE_MOVES) moves.
fn noise_in_range(id: &str, s: &Study, req: &AdaptRequest) -> Result<(), BatchError> {
    let d = s.distance().abs();
    let max_noise = crate::limits::MAX_NOISE_MOVES * d;
    if let Some(&n) = req.noise.iter().find(|&&n| n > max_noise) {
        Err(BatchError::Usage(format!(
            "--noise {}: must be at most {} × the move ({} output units of {id}); noise \
             larger than that buries every seek",
            Short(n),
            Short(crate::limits::MAX_NOISE_MOVES),
            Short(max_noise)
        )))
    } else {
        Ok(())
    }
}

/// A target's true plant, its parameters where known, and where the bench judges
/// between the samples its grid (or why it has none).
type Target = (
    crate::lti::Zpk,
    Option<Vec<f64>>,
    Option<Result<crate::lti::Intersample, String>>,
);

/// The true plant of a target, its parameters where known, and its grid where the
/// bench judges between the samples.
fn target(
    id: &str,
    s: &Study,
    ctx: &Adaptation<'_>,
    name: &str,
    members: Option<usize>,
) -> Result<Target, BatchError> {
    let between = s.intersample() > 1;
    if let Some(i) = name.strip_prefix("member:") {
        let i: usize = i.trim().parse().map_err(|_| {
            BatchError::Usage(format!("--adapt {name:?}: member:I takes a member index"))
        })?;
        let count = s
            .population()
            .map(|p| members.unwrap_or(p.count))
            .ok_or_else(|| BatchError::Usage(format!("--adapt: {id} declares no population")))?;
        let m = s
            .population_member(i)
            .filter(|_| i < count)
            .ok_or_else(|| {
                BatchError::Usage(format!(
                    "--adapt {name:?}: the population of {id} has members 0 to {} (--members \
                     changes the count); member {i} is not one of them",
                    count.saturating_sub(1)
                ))
            })?;
        let truth = ctx.values_of(&m.params);
        let plant = m.plant.map_err(|e| BatchError::core(id, e))?;
        let grid = between.then(|| {
            let family = s
                .population()
                .and_then(|p| p.member_family(i, s.family(), s.fs()).ok());
            s.grid_for(family.as_ref(), &plant)
        });
        return Ok((plant, truth, grid));
    }
    let c = s.case_index(name).ok_or_else(|| {
        let names: Vec<String> = s.cases().iter().map(|c| format!("{:?}", c.name)).collect();
        BatchError::Usage(format!(
            "--adapt {name:?}: {id} has no such case; give one of {}, member:I, or population",
            names.join(", ")
        ))
    })?;
    let grid = s.case_grid(c).filter(|_| between).cloned();
    Ok((s.cases()[c].plant.clone(), None, grid))
}
