//! Headless runs: every preset × case × architecture swept, as a table, JSON or CSV;
//! golden comparison; single-seek traces and frequency responses for plotting elsewhere.
//!
//! - [`sources`]: which presets a run loads.
//! - [`sweeps`]: the sweep and population runs and their output.
//! - [`golden`]: recorded reports against a fresh run, and recording them.
//! - [`trace`]: `--trace` and `--freq`.
//!
//! Nothing here touches the terminal: output goes to the writers given, and every result
//! comes from the [`report`](crate::report) layer the bench renders too.

pub mod adapt;
mod check;
pub mod design;
pub mod feedforward;
pub mod golden;
pub mod loops;
mod progress;
pub mod shard;
pub mod sources;
pub mod sweeps;
pub mod trace;

use std::{io::Write, path::PathBuf};

use crate::{
    inverse::{Arch, Method},
    preset::PresetError,
};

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

/// Goldens to compare a sweep with, or to record.
#[derive(Debug, Clone, PartialEq)]
pub struct Golden {
    /// The directory of golden files.
    pub dir: PathBuf,
    /// Record the goldens instead of comparing.
    pub bless: bool,
}

/// What a batch run does: one job per run.
#[derive(Debug, Clone, PartialEq)]
pub enum Job {
    /// Sweep every preset (with its population, if it declares one), optionally against
    /// recorded goldens.
    Sweep {
        /// Compare with (or record) these goldens.
        golden: Option<Golden>,
    },
    /// One seek, sample by sample.
    Trace(TraceRequest),
    /// A case's frequency responses.
    Freq {
        /// Case name.
        case: String,
        /// Frequencies (Hz); empty: a log grid.
        hz: Vec<f64>,
    },
    /// Only the populations, every member listed; or one shard of them, or the merge of
    /// shard files.
    Population {
        /// Run this shard and write its file.
        shard: Option<shard::Shard>,
        /// Merge these shard files instead of running.
        merge: Vec<PathBuf>,
    },
    /// Every loop (cases and population members) with its margins, and PI/CLI at the
    /// robust td.
    Loops,
    /// The robust design of each preset.
    Design,
    /// Final-state-control seeks judged between the samples (one method's rows only, if
    /// given).
    FinalState {
        /// How the seeks run and are judged.
        options: feedforward::Requested,
        /// Only this method's rows.
        only: Option<crate::feedforward::FscMethod>,
        /// The residual vibration's spectra instead of the rows.
        residual: bool,
    },
    /// One final-state-control seek on the judge's grid.
    FinalStateTrace(feedforward::TraceRequest),
    /// Seeks that learn.
    Adapt(adapt::AdaptRequest),
}

impl Default for Job {
    fn default() -> Self {
        Job::Sweep { golden: None }
    }
}

/// A batch run: what it runs on, what it does, and how it reports.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Options {
    /// Preset files, directories or built-in ids (empty: every built-in preset).
    pub paths: Vec<PathBuf>,
    /// The job.
    pub job: Job,
    /// Output format.
    pub format: Format,
    /// Inversion method(s).
    pub method: MethodChoice,
    /// Override each population's member count.
    pub members: Option<usize>,
    /// Grid points per sample of the sweep's between-sample judge, instead of each
    /// bench's `intersample` (`--intersample`).
    pub intersample: Option<usize>,
    /// The work budget of the populations ([`crate::limits::WORK_BUDGET`] unless raised).
    pub budget: f64,
}

/// How a batch run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Everything ran (and matched the goldens, if asked).
    Ok,
    /// Results drifted from the goldens.
    Regression,
}

/// Why a batch run could not run. Every variant exits with code 2.
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// Arguments that do not fit together, or a name that matches nothing.
    #[error("{0}")]
    Usage(String),
    /// Presets that do not load, every one of them.
    #[error("{}", join_lines(.0))]
    Presets(Vec<PresetError>),
    /// A computation the core refused, and on what.
    #[error("{context}: {source}{hint}")]
    Core {
        /// Preset id (and what was being computed).
        context: String,
        /// The core's reason.
        #[source]
        source: crate::error::Error,
        /// What to type instead, when the command line can do something about it (the
        /// core knows nothing of flags).
        hint: String,
    },
    /// A golden file that cannot be read or is not a golden.
    #[error("{0}")]
    Golden(String),
    /// A golden file that cannot be read (its path, and the system's or the reader's
    /// reason).
    #[error("{}: the golden of preset {id} {source}; record it with --bless", .path.display())]
    GoldenUnreadable {
        /// The golden's path.
        path: PathBuf,
        /// Preset id.
        id: String,
        /// Why it could not be read.
        #[source]
        source: crate::io::ReadError,
    },
    /// The set of goldens could not be written or recovered.
    #[error("{source}; the goldens in {} are unchanged", .dir.display())]
    GoldenSet {
        /// The goldens' directory.
        dir: PathBuf,
        /// What the set writer reports.
        #[source]
        source: crate::io::set::SetError,
    },
    /// Output could not be written.
    #[error("cannot write the output: {0}")]
    Io(#[source] std::io::Error),
    /// A result could not be encoded.
    #[error("cannot encode {what}: {source}")]
    Encode {
        /// What was being encoded.
        what: &'static str,
        /// The encoder's reason.
        #[source]
        source: serde_json::Error,
    },
    /// seekbench disagreed with itself (a sweep's minimum that direct simulation does
    /// not reproduce): a bug to report, never a result.
    #[error("internal check failed: {0}; please report this with the preset")]
    Internal(String),
    /// The reader of the output went away (`seekbench … | head`).
    #[error("the output was closed")]
    BrokenPipe,
}

fn join_lines(errors: &[PresetError]) -> String {
    errors
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("\n")
}

impl BatchError {
    /// A core failure on preset `context`, with the command line's way out where it has
    /// one.
    pub fn core(context: impl Into<String>, source: crate::error::Error) -> Self {
        let hint = source
            .budget_needed()
            .map(|b| format!(" (--budget {})", crate::error::Short(b)))
            .unwrap_or_default();
        BatchError::Core {
            context: context.into(),
            source,
            hint,
        }
    }

    /// JSON that could not be encoded.
    pub fn json(source: serde_json::Error) -> Self {
        BatchError::Encode {
            what: "JSON",
            source,
        }
    }
}

/// A write error as a [`BatchError`] (a closed reader is its own case).
pub(crate) fn io_error(e: std::io::Error) -> BatchError {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        BatchError::BrokenPipe
    } else {
        BatchError::Io(e)
    }
}

/// Run a batch: write results to `out`, readable diffs and notes to `err`.
pub fn run(
    opts: &Options,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<Outcome, BatchError> {
    let srcs = sources::sources(&opts.paths)?;
    let studies = sources::load_all(&srcs)?;
    let job = feedforward_only(&studies, &opts.job, opts.intersample)?;
    match job.as_ref().unwrap_or(&opts.job) {
        Job::Trace(t) => {
            let (id, study) = sources::single(&studies, "--trace")?;
            let study = sweeps::with_method(id, study, opts.method, "--trace")?;
            trace::trace(id, &study, t, opts.format, out).map(|()| Outcome::Ok)
        }
        Job::Freq { case, hz } => {
            let (id, study) = sources::single(&studies, "--freq")?;
            let study = sweeps::with_method(id, study, opts.method, "--freq")?;
            trace::frequency(id, &study, case, hz, opts.format, out).map(|()| Outcome::Ok)
        }
        Job::Loops => {
            if opts.format != Format::Table {
                return Err(BatchError::Usage(
                    "--loops prints a table; drop --format".into(),
                ));
            }
            for (i, (id, study)) in studies.iter().enumerate() {
                let study = sweeps::with_method(id, study, opts.method, "--loops")?;
                let study = match opts.intersample {
                    Some(m) => study
                        .with_intersample(m)
                        .map_err(|e| BatchError::core(id, e))?,
                    None => study,
                };
                if i > 0 {
                    out.write_all(b"\n").map_err(io_error)?;
                }
                loops::print(id, &study, opts.members, opts.budget, out)?;
            }
            Ok(Outcome::Ok)
        }
        Job::Adapt(req) => {
            let studies = judged_on(studies, opts.intersample)?;
            let (id, study) = sources::single(&studies, "--adapt")?;
            let study = sweeps::with_method(id, study, opts.method, "--adapt")?;
            adapt::run(id, &study, req, opts.members, opts.budget, opts.format, out)?;
            Ok(Outcome::Ok)
        }
        Job::Design => {
            let studies = judged_on(studies, opts.intersample)?;
            let (runs, undefined) = sweeps::with_methods(studies, opts.method)?;
            for u in &undefined {
                // A note that cannot be written changes nothing.
                let _ = writeln!(err, "{}: {} is undefined: {}", u.preset, u.method, u.why);
            }
            design::run(&runs, opts.members, opts.budget, opts.format, out)?;
            Ok(Outcome::Ok)
        }
        Job::FinalState {
            options,
            only,
            residual,
        } => {
            let what = feedforward::Output {
                only: *only,
                residual: *residual,
            };
            feedforward::run(&studies, *options, what, opts.budget, opts.format, out)?;
            Ok(Outcome::Ok)
        }
        Job::FinalStateTrace(req) => {
            let (id, study) = sources::single(&studies, "--trace")?;
            feedforward::trace(id, study, req, opts.format, out)?;
            Ok(Outcome::Ok)
        }
        Job::Population { shard, merge } => {
            let studies = judged_on(studies, opts.intersample)?;
            let (runs, _) = sweeps::with_methods(studies, opts.method)?;
            sweeps::population_only(&runs, opts, *shard, merge, out, err)
        }
        Job::Sweep { golden } => sweep(studies, opts, golden.as_ref(), out, err),
    }
}

/// The benches judged on `intersample` points per sample (`--intersample`), or as
/// their files say.
fn judged_on(
    studies: Vec<(String, crate::study::Study)>,
    intersample: Option<usize>,
) -> Result<Vec<(String, crate::study::Study)>, BatchError> {
    match intersample {
        None => Ok(studies),
        Some(m) => studies
            .into_iter()
            .map(|(id, s)| match s.with_intersample(m) {
                Ok(s) => Ok((id, s)),
                Err(e) => Err(BatchError::core(&id, e)),
            })
            .collect(),
    }
}

/// What a job becomes on benches whose seeks run feedforward alone (`feedback: false`):
/// the sweep is their final-state table, a trace of PI their feedforward trace; the jobs
/// that study the loop are refused, naming the bench. `None`: the job as asked.
fn feedforward_only(
    studies: &[(String, crate::study::Study)],
    job: &Job,
    intersample: Option<usize>,
) -> Result<Option<Job>, BatchError> {
    let options = feedforward::Requested {
        intersample,
        open_loop: true,
    };
    let alone: Vec<&str> = studies
        .iter()
        .filter(|(_, s)| !s.feedback())
        .map(|(id, _)| id.as_str())
        .collect();
    let Some(first) = alone.first() else {
        return Ok(None);
    };
    let refuse = |what: &str| {
        Err(BatchError::Usage(format!(
            "{first} runs its seeks feedforward alone (feedback: false), but {what} needs the \
             loop; its seeks are in --final-state, --trace CASE --arch pi --td TD, and --trace \
             with an fsc --method"
        )))
    };
    match job {
        Job::Sweep { golden: None } if alone.len() == studies.len() => Ok(Some(Job::FinalState {
            options,
            only: None,
            residual: false,
        })),
        Job::Sweep { golden: None } => Err(BatchError::Usage(format!(
            "{} {} seeks feedforward alone (feedback: false) and the others through the \
             loop: run them apart, or all with --final-state",
            alone.join(", "),
            if alone.len() == 1 {
                "runs its"
            } else {
                "run their"
            }
        ))),
        Job::Sweep { golden: Some(_) } => refuse("--golden"),
        Job::Trace(t) => Ok(Some(Job::FinalStateTrace(feedforward::TraceRequest {
            options,
            method: crate::feedforward::SeekMethod::Paper(t.arch),
            member: t.case.clone(),
            value: t.value,
        }))),
        Job::Freq { .. } => refuse("--freq"),
        Job::Population { .. } => refuse("--population"),
        Job::Loops => refuse("--loops"),
        Job::Design => refuse("--design"),
        Job::Adapt(_) => refuse("--adapt"),
        Job::FinalState { .. } | Job::FinalStateTrace(_) => Ok(None),
    }
}

/// The sweep of every preset, against the goldens when asked.
fn sweep(
    studies: Vec<(String, crate::study::Study)>,
    opts: &Options,
    golden: Option<&Golden>,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<Outcome, BatchError> {
    if opts.method != MethodChoice::Preset && golden.is_some() {
        return Err(BatchError::Usage(
            "--golden compares each preset with its own inversion method; drop --method".into(),
        ));
    }
    if opts.intersample.is_some() && golden.is_some() {
        return Err(BatchError::Usage(
            "--golden compares each preset as its file judges it; drop --intersample".into(),
        ));
    }
    let studies = judged_on(studies, opts.intersample)?;
    let (runs, undefined) = sweeps::with_methods(studies, opts.method)?;
    let run = sweeps::PopulationOptions {
        members: opts.members,
        budget: opts.budget,
        with_members: false,
    };
    // The table prints the step metrics of the minima only; JSON, CSV and the goldens
    // carry every seek's.
    let every_step = golden.is_some() || opts.format != Format::Table;
    let mut rep = sweeps::report_with(&runs, run, every_step)?;
    rep.undefined = undefined;
    // The verdict (or the recorded set) comes first: a closed output afterwards cannot
    // turn drift into success, nor leave a bless half done.
    let outcome = match golden {
        None => Outcome::Ok,
        Some(g) if g.bless => golden::bless(&g.dir, &rep, err)?,
        Some(g) => golden::compare(&g.dir, &rep, err)?,
    };
    match sweeps::write(&rep, opts, out) {
        Err(BatchError::BrokenPipe) if golden.is_some() => Ok(outcome),
        Err(e) => Err(e),
        Ok(()) => Ok(outcome),
    }
}
