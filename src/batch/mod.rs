//! Headless runs: every preset × case × architecture swept, as a table, JSON or CSV;
//! golden comparison; single-seek traces and frequency responses for plotting elsewhere.
//!
//! Nothing here touches the terminal: output goes to the writer given.

pub mod csv;
pub mod golden;
pub mod report;
pub mod table;
pub mod trace;

use std::{
    io::Write,
    path::{Path, PathBuf},
};

use crate::{
    inverse::{Arch, Method},
    preset::{self, Source},
    study::Study,
};

pub use report::{PresetReport, Report, SCHEMA, UndefinedMethod};

/// Which inversion method a batch run uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MethodChoice {
    /// Each preset's own.
    #[default]
    Preset,
    /// This one for every preset.
    One(Method),
    /// Every method (a method column is added).
    All,
}

/// Output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Format {
    /// Aligned text.
    #[default]
    Table,
    /// One JSON document.
    Json,
    /// One row per (preset, case, arch, td).
    Csv,
}

/// One seek to print sample by sample.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceRequest {
    /// Case name.
    pub case: String,
    /// Architecture.
    pub arch: Arch,
    /// Sweep value, normalized units, on or off the grid.
    pub value: f64,
}

/// What a batch run does.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Options {
    /// Preset files, directories or built-in ids (empty: every built-in preset).
    pub paths: Vec<PathBuf>,
    /// Output format.
    pub format: Format,
    /// Compare with the goldens in this directory.
    pub golden: Option<PathBuf>,
    /// Record the goldens instead of comparing.
    pub bless: bool,
    /// Print one seek instead of the sweep.
    pub trace: Option<TraceRequest>,
    /// Print the frequency responses of this case instead of the sweep.
    pub freq: Option<String>,
    /// Frequencies (Hz) for `freq`; empty: a log grid.
    pub hz: Vec<f64>,
    /// Inversion method(s).
    pub method: MethodChoice,
    /// Run only the populations (with every member listed).
    pub population_only: bool,
    /// Override each population's member count.
    pub members: Option<usize>,
}

/// How a batch run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Everything ran (and matched the goldens, if asked).
    Ok,
    /// Results drifted from the goldens.
    Regression,
}

/// Why a batch run could not run.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BatchError {
    /// A preset, path or argument is wrong (exit code 2).
    #[error("{0}")]
    BadInput(String),
    /// Output or golden files could not be written or read (exit code 2).
    #[error("{0}")]
    Io(String),
    /// The reader of the output went away (`seekbench … | head`): stop quietly.
    #[error("the output was closed")]
    BrokenPipe,
}

/// A write error as a [`BatchError`].
pub(crate) fn io_error(e: &std::io::Error) -> BatchError {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        BatchError::BrokenPipe
    } else {
        BatchError::Io(format!("cannot write the output: {e}"))
    }
}

/// `x` to `digits` decimals, never printing a negative zero (`-0.000`).
pub fn fixed(x: f64, digits: usize) -> String {
    let s = format!("{x:.digits$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// Resolve paths to preset sources: a directory gives its `*.ron` files, a file itself,
/// and a name that is neither but is a built-in id gives that built-in. No paths: every
/// built-in.
pub fn sources(paths: &[PathBuf]) -> Result<Vec<Source>, BatchError> {
    if paths.is_empty() {
        return Ok(preset::builtin());
    }
    let mut out: Vec<Source> = Vec::new();
    let mut push = |s: Source| {
        if let Some(slot) = out.iter_mut().find(|o| o.id == s.id) {
            *slot = s;
        } else {
            out.push(s);
        }
    };
    for p in paths {
        if p.is_dir() {
            for f in preset::ron_files(p).map_err(|e| BatchError::BadInput(e.to_string()))? {
                push(preset::read_file(&f).map_err(|e| BatchError::BadInput(e.to_string()))?);
            }
        } else if p.exists() {
            push(preset::read_file(p).map_err(|e| BatchError::BadInput(e.to_string()))?);
        } else if let Some(b) = preset::builtin()
            .into_iter()
            .find(|b| Path::new(&b.id) == p.as_path())
        {
            push(b);
        } else {
            return Err(BatchError::BadInput(format!(
                "{}: no such file, directory or built-in preset (built-in: {})",
                p.display(),
                preset::BUILTIN
                    .iter()
                    .map(|(id, _)| *id)
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
    }
    Ok(out)
}

/// Load every source; all failures are reported together.
pub fn load_all(sources: &[Source]) -> Result<Vec<(String, Study)>, BatchError> {
    let mut ok = Vec::new();
    let mut errors = Vec::new();
    for s in sources {
        match s.load() {
            Ok(study) => ok.push((s.id.clone(), study)),
            Err(e) => errors.push(e.to_string()),
        }
    }
    if errors.is_empty() {
        Ok(ok)
    } else {
        Err(BatchError::BadInput(errors.join("\n")))
    }
}

/// Studies to run, each with its preset id.
pub type Runs = Vec<(String, Study)>;

/// Apply a method choice: the studies to run and, for `All`, the undefined combinations.
pub fn with_methods(
    studies: Runs,
    choice: MethodChoice,
) -> Result<(Runs, Vec<UndefinedMethod>), BatchError> {
    match choice {
        MethodChoice::Preset => Ok((studies, Vec::new())),
        MethodChoice::One(m) => studies
            .into_iter()
            .map(|(id, s)| {
                s.with_method(m)
                    .map(|s| (id.clone(), s))
                    .map_err(|e| BatchError::BadInput(format!("{id}: {e}")))
            })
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

/// Sweep every study into a report.
pub fn report(studies: &[(String, Study)]) -> Result<Report, BatchError> {
    report_with(studies, None, false)
}

/// Run a study's population (if it declares one) at the sweep's most aggressive value.
fn population(
    s: &Study,
    members: Option<usize>,
    with_members: bool,
) -> Result<Option<report::PopulationReport>, BatchError> {
    let Some(pop) = &s.population else {
        return Ok(None);
    };
    let count = members.unwrap_or(pop.count);
    let limit = crate::preset::MAX_MEMBER_SWEEP_POINTS;
    if count.saturating_mul(s.sweep.len()) > limit {
        return Err(BatchError::BadInput(format!(
            "{}: {count} members × {} sweep points is above the limit of {limit} member-points; \
             ask for fewer members",
            s.name,
            s.sweep.len()
        )));
    }
    let td_index = s.sweep.len().saturating_sub(1);
    let r = s
        .run_population(pop, count, td_index)
        .map_err(|e| BatchError::BadInput(e.to_string()))?;
    Ok(Some(report::PopulationReport::new(
        pop,
        &r,
        s.time_unit,
        with_members,
    )))
}

/// Sweep every study, with its population when it declares one.
pub fn report_with(
    studies: &[(String, Study)],
    members: Option<usize>,
    with_members: bool,
) -> Result<Report, BatchError> {
    let presets = studies
        .iter()
        .map(|(id, s)| {
            let sweep = s
                .sweep()
                .map_err(|e| BatchError::BadInput(format!("{id}: {e}")))?;
            let mut p = PresetReport::new(id, s, &sweep);
            p.population = population(s, members, with_members)?;
            Ok(p)
        })
        .collect::<Result<Vec<_>, BatchError>>()?;
    Ok(Report {
        schema: SCHEMA.to_string(),
        presets,
        undefined: Vec::new(),
    })
}

fn io(e: &std::io::Error) -> BatchError {
    io_error(e)
}

/// Run a batch: write results to `out`, readable diffs and notes to `err`.
pub fn run(
    opts: &Options,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<Outcome, BatchError> {
    let srcs = sources(&opts.paths)?;
    let studies = load_all(&srcs)?;
    if let Some(t) = &opts.trace {
        let [(id, study)] = studies.as_slice() else {
            return Err(BatchError::BadInput(format!(
                "--trace needs exactly one preset, but {} were given",
                studies.len()
            )));
        };
        return trace::trace(id, study, t, opts.format, out).map(|()| Outcome::Ok);
    }
    if let Some(case) = &opts.freq {
        let [(id, study)] = studies.as_slice() else {
            return Err(BatchError::BadInput(format!(
                "--freq needs exactly one preset, but {} were given",
                studies.len()
            )));
        };
        return trace::frequency(id, study, case, &opts.hz, opts.format, out).map(|()| Outcome::Ok);
    }
    if opts.method != MethodChoice::Preset && opts.golden.is_some() {
        return Err(BatchError::BadInput(
            "--golden compares each preset with its own inversion method; drop --method".into(),
        ));
    }
    let (runs, undefined) = with_methods(studies, opts.method)?;
    if opts.population_only {
        return population_only(&runs, opts, out, err);
    }
    let mut rep = report_with(&runs, opts.members, false)?;
    rep.undefined = undefined;
    let all = opts.method == MethodChoice::All;
    match opts.format {
        Format::Table if all => out
            .write_all(table::render_methods(&rep).as_bytes())
            .map_err(|e| io(&e))?,
        Format::Csv if all => out
            .write_all(csv::render_with_methods(&rep).as_bytes())
            .map_err(|e| io(&e))?,
        Format::Table => {
            for (i, p) in rep.presets.iter().enumerate() {
                if i > 0 {
                    writeln!(out).map_err(|e| io(&e))?;
                }
                out.write_all(table::render(p).as_bytes())
                    .map_err(|e| io(&e))?;
            }
        }
        Format::Json => {
            let s = serde_json::to_string_pretty(&rep)
                .map_err(|e| BatchError::Io(format!("cannot encode JSON: {e}")))?;
            writeln!(out, "{s}").map_err(|e| io(&e))?;
        }
        Format::Csv => out
            .write_all(csv::render(&rep).as_bytes())
            .map_err(|e| io(&e))?,
    }
    match &opts.golden {
        None => Ok(Outcome::Ok),
        Some(dir) if opts.bless => {
            bless(dir, &rep)?;
            writeln!(
                err,
                "recorded {} golden file(s) in {}",
                rep.presets.len(),
                dir.display()
            )
            .map_err(|e| io(&e))?;
            Ok(Outcome::Ok)
        }
        Some(dir) => compare(dir, &rep, err),
    }
}

/// `--population`: only the populations, every member listed.
fn population_only(
    runs: &[(String, Study)],
    opts: &Options,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<Outcome, BatchError> {
    let mut pops = Vec::new();
    for (id, s) in runs {
        match population(s, opts.members, true)? {
            Some(p) => pops.push((id.clone(), s.name.clone(), s.time_unit, p)),
            None => writeln!(err, "{id}: declares no population (skipped)").map_err(|e| io(&e))?,
        }
    }
    if pops.is_empty() {
        return Err(BatchError::BadInput(
            "--population: none of the presets declares a population".into(),
        ));
    }
    let text = match opts.format {
        Format::Table => pops
            .iter()
            .map(|(id, name, unit, p)| table::render_population(id, name, *unit, p))
            .collect::<Vec<_>>()
            .join("\n"),
        Format::Csv => csv::render_population(&pops),
        Format::Json => {
            let doc: Vec<serde_json::Value> = pops
                .iter()
                .map(|(id, name, _, p)| serde_json::json!({ "id": id, "name": name, "population": p }))
                .collect();
            let s = serde_json::to_string_pretty(&serde_json::json!({
                "schema": "seekbench.population/1",
                "presets": doc,
            }))
            .map_err(|e| BatchError::Io(format!("cannot encode JSON: {e}")))?;
            format!("{s}\n")
        }
    };
    out.write_all(text.as_bytes()).map_err(|e| io(&e))?;
    Ok(Outcome::Ok)
}

fn bless(dir: &Path, rep: &Report) -> Result<(), BatchError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| BatchError::Io(format!("cannot create {}: {e}", dir.display())))?;
    for p in &rep.presets {
        let path = golden::path_for(dir, &p.id);
        let text = serde_json::to_string_pretty(p)
            .map_err(|e| BatchError::Io(format!("cannot encode JSON: {e}")))?;
        crate::io::write_atomic(&path, format!("{text}\n").as_bytes())
            .map_err(|e| BatchError::Io(format!("cannot write {}: {e}", path.display())))?;
    }
    Ok(())
}

fn compare(dir: &Path, rep: &Report, err: &mut dyn Write) -> Result<Outcome, BatchError> {
    let mut drift = Vec::new();
    for p in &rep.presets {
        let path = golden::path_for(dir, &p.id);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            BatchError::BadInput(format!(
                "{}: cannot read the golden for preset {} ({e}); record it with --bless",
                path.display(),
                p.id
            ))
        })?;
        let old: PresetReport = serde_json::from_str(&text).map_err(|e| {
            BatchError::BadInput(format!("{}: not a seekbench golden: {e}", path.display()))
        })?;
        drift.extend(golden::diff(&old, p));
    }
    if drift.is_empty() {
        writeln!(
            err,
            "golden: {} preset(s) match {} (settle times to the sample, other figures to {:e} relative)",
            rep.presets.len(),
            dir.display(),
            golden::RELATIVE_TOLERANCE
        )
        .map_err(|e| io(&e))?;
        Ok(Outcome::Ok)
    } else {
        writeln!(
            err,
            "golden: {} difference(s) from {}:",
            drift.len(),
            dir.display()
        )
        .map_err(|e| io(&e))?;
        err.write_all(golden::render(&drift).as_bytes())
            .map_err(|e| io(&e))?;
        Ok(Outcome::Regression)
    }
}
