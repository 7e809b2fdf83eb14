//! `seekbench`: the bench in a terminal, or headless with `--batch`.
//!
//! Exit codes: 0 ok, 1 regression against goldens, 2 bad input (parse, validation,
//! arguments). Errors go to stderr in plain words.

use std::{path::PathBuf, process::ExitCode};

use clap::{Parser, ValueEnum};
use seekbench::{
    FscMethod, SeekMethod,
    adapt::Learner,
    batch::{self, BatchError, Format, Golden, Job, MethodChoice, Outcome, TraceRequest},
    inverse::{Arch, Method},
};

const EXAMPLES: &str = "\
Examples:
  seekbench                                   the bench on the built-in presets and ./presets/*.ron
  seekbench my-drive.ron                      the bench on that preset file only
  seekbench --batch                           every built-in preset, as a table
  seekbench --batch presets --format json     every preset in ./presets, as JSON
  seekbench --batch presets --golden tests/golden          compare with recorded results
  seekbench --batch presets --golden tests/golden --bless  record them
  seekbench --batch disk-drive --trace nominal --arch cli --td 1.0   one seek, sample by sample
  seekbench --batch disk-drive --freq 'low-frequency error'          frequency responses as CSV
  seekbench --batch disk-drive --freq 'low-frequency error' --hz 1000 the same at 1 kHz
  seekbench --batch disk-drive --method all   minimum ta for every inversion method
  seekbench --batch disk-drive --population --members 10000            the population, every member

Exit codes: 0 ok, 1 regression against the goldens, 2 bad input.";

/// A terminal lab bench for feedforward seek design: plant inverse (PI) against
/// closed-loop inverse (CLI) with ZPETC, judged by settle time.
// Command-line switches are booleans by nature.
#[allow(clippy::struct_excessive_bools)]
#[derive(Debug, Parser)]
#[command(name = "seekbench", version, about, after_help = EXAMPLES)]
// One job per batch run: the sweep (the default), or exactly one of these.
#[command(group(clap::ArgGroup::new("job").args(["trace", "freq", "population", "loops", "design", "adapt", "final_state"])))]
struct Cli {
    /// Preset files (.ron), directories of them, or (with --batch) built-in preset names.
    /// The bench opens exactly these (default: the built-in presets and ./presets/*.ron);
    /// --batch runs exactly these (default: every built-in preset).
    #[arg(value_name = "FILE|DIR")]
    paths: Vec<PathBuf>,

    /// Run headless: sweep every preset × case × architecture and print the results.
    #[arg(long)]
    batch: bool,

    /// Output format of --batch (--trace and --freq print CSV unless json).
    #[arg(long, value_enum, default_value_t = FormatArg::Table, requires = "batch")]
    format: FormatArg,

    /// Compare the results with the goldens in DIR (one JSON file per preset); exit 1 on
    /// drift. Example: --golden tests/golden
    #[arg(long, value_name = "DIR", requires = "batch", conflicts_with = "job")]
    golden: Option<PathBuf>,

    /// With --golden: record the goldens instead of comparing.
    #[arg(long, requires = "golden")]
    bless: bool,

    /// Print one seek of CASE sample by sample (k, `t_ms`, yd, r, `u_ff`, u, y). Needs --arch
    /// and --td. Example: --trace nominal --arch cli --td 1.0
    #[arg(long, value_name = "CASE", requires_all = ["batch", "arch", "td"])]
    trace: Option<String>,

    /// Architecture of --trace.
    #[arg(long, value_enum, requires = "trace")]
    arch: Option<ArchArg>,

    /// Sweep value of --trace (or --adapt) in normalized units (on or off the sweep grid).
    #[arg(long, value_name = "VALUE", allow_negative_numbers = true)]
    td: Option<f64>,

    /// Print CASE's loop gain and the PI/CLI yd → y responses (preview delay removed) on a
    /// log frequency grid. Example: --freq nominal
    #[arg(long, value_name = "CASE", requires = "batch")]
    freq: Option<String>,

    /// Frequencies in Hz for --freq instead of the log grid (repeat or comma-separate).
    /// Example: --freq 'low-frequency error' --hz 1000
    #[arg(long, value_name = "HZ", requires = "freq", value_delimiter = ',')]
    hz: Vec<f64>,

    /// Inversion method for every preset instead of each preset's own: zpetc, npz-ignore,
    /// zmetc, series[=N], preview[=P], or all (a method column is added).
    /// Example: --method all
    #[arg(long, value_name = "METHOD", requires = "batch", value_parser = parse_method)]
    method: Option<MethodArg>,

    /// Run only the populations of the presets that declare one, every member listed.
    #[arg(long, requires = "batch")]
    population: bool,

    /// Print every loop of each preset — its cases and its population's members — with
    /// its stability and margins, and PI and CLI at the td giving each its shortest
    /// worst-case settle time over the loops (ta, overshoot, peak |u|; median and worst).
    /// Example: --batch nss-hdd --loops
    #[arg(long, requires = "batch")]
    loops: bool,

    /// Find the trajectory profile, its shape parameter and td that minimize the preset's
    /// objective (p95 of ta by default) over its population, or its cases when it has
    /// none, per architecture: the optimum, the best of each profile family and the
    /// Pareto front against peak |u|. Example: --batch disk-drive --design
    #[arg(long, requires = "batch")]
    design: bool,

    /// Final-state control, the NSS benchmark's design method: the inputs fsc (minimum
    /// norm), fsc-shaped (input energy near the resonances weighted) and fsc-robust (the
    /// members' residual vibration minimized, the nominal brought exactly to rest) at
    /// every N of the sweep (in samples), judged on the continuous output between the
    /// samples (at the samples for a plant given in discrete time), each method's best
    /// first. Example: --batch nss-hdd@10 --final-state
    #[arg(long, requires = "batch")]
    final_state: bool,

    /// Grid points per sample of the between-sample judge. With --final-state (or --trace
    /// and an fsc method): the bench's `intersample`, else 10, unless given (1: at the
    /// samples only). With a sweep or --loops: every seek is judged between the samples
    /// too, on each case's (each loop's) continuous model, instead of the bench's
    /// `intersample` (1 unless set). Example: --batch wafer-stage --intersample 10
    #[arg(long, value_name = "M", requires = "batch", value_parser = clap::value_parser!(u64).range(1..=seekbench::limits::MAX_INTERSAMPLE as u64))]
    intersample: Option<u64>,

    /// With --final-state (or --trace and an fsc method): feedforward alone, the plant
    /// input is the feedforward input, no compensator (judged on the members at loop gain
    /// 0 %); without it the inputs run through the loop.
    #[arg(long, requires = "batch")]
    open_loop: bool,

    /// With --final-state: the residual vibration's spectra instead of the rows: every
    /// bin of each best row's worst member, from its seek time to 10 ms later (CSV:
    /// `preset,open_loop,method,steps,member,from_samples,hz,amplitude`).
    #[arg(long, requires = "final_state")]
    residual: bool,

    /// With --population: run shard i of N of the population (members split in N
    /// contiguous slices, each member from its own random stream) and print its results
    /// as a shard file (JSON) for --merge. Example: --shard 2/4 > shard-2.json
    #[arg(long, value_name = "i/N", requires = "population", value_parser = parse_shard, conflicts_with = "merge")]
    shard: Option<batch::shard::Shard>,

    /// With --population: print what one run prints, from the shard files of every
    /// shard of it. Example: --merge shard-*.json
    #[arg(long, value_name = "FILES", requires = "population", num_args = 1..)]
    merge: Vec<PathBuf>,

    /// Repeated seeks that learn, on a true plant: a CASE, a population member (member:I),
    /// or every member (population). Each seek is designed from the current estimate of
    /// the population's parameters (the model learner) or learned by norm-optimal ILC,
    /// with measurement noise. Example: --batch disk-drive --adapt 'low-frequency error'
    #[arg(long, value_name = "TARGET", requires = "batch")]
    adapt: Option<String>,

    /// With --adapt: seeks per run.
    #[arg(long, value_name = "N", requires = "adapt", default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..=seekbench::limits::MAX_ADAPT_SEEKS))]
    seeks: u64,

    /// With --adapt: measurement noise σ in output units; several (comma-separated) give
    /// a table over them. Example: --noise 0,0.001,0.01
    #[arg(long, value_name = "SIGMA", requires = "adapt", value_delimiter = ',', value_parser = parse_noise, default_value = "0", allow_negative_numbers = true)]
    noise: Vec<f64>,

    /// With --adapt: the noise seed.
    #[arg(long, value_name = "S", requires = "adapt", default_value_t = 1)]
    seed: u64,

    /// With --adapt: who learns (both: the model learner and ILC; shaping: an online
    /// search over td from measured settle times; model-td: the model learner choosing
    /// td as well, by the model and by measured settle times; all four).
    #[arg(long, value_enum, requires = "adapt", default_value_t = LearnerArg::Both)]
    learner: LearnerArg,

    /// Members of each population instead of the preset's count. Example: --members 10000
    #[arg(long, value_name = "N", requires = "batch", value_parser = clap::value_parser!(u64).range(1..=seekbench::limits::MAX_MEMBERS as u64))]
    members: Option<u64>,

    /// Most estimated work of the populations, in multiply-adds (default 2.5e11, about a
    /// minute on two cores); a run estimated above it is refused before it starts.
    /// Example: --budget 1e13
    #[arg(long, value_name = "WORK", value_parser = parse_budget, allow_negative_numbers = true)]
    budget: Option<f64>,

    /// Print every limit on what a bench file or the command line may ask for, and exit.
    #[arg(long, exclusive = true)]
    limits: bool,

    /// Draw with 7-bit ASCII only (automatic when the locale is not UTF-8, and for
    /// TERM=dumb or vt100).
    #[arg(long, conflicts_with = "batch")]
    ascii: bool,
}

#[derive(Debug, Clone, Copy)]
enum MethodArg {
    One(Method),
    All,
    /// A final-state-control method (with --final-state or --trace).
    Fsc(FscMethod),
}

fn parse_method(s: &str) -> Result<MethodArg, String> {
    if s.eq_ignore_ascii_case("all") {
        return Ok(MethodArg::All);
    }
    if let Some(m) = FscMethod::ALL
        .into_iter()
        .find(|m| m.key().eq_ignore_ascii_case(s.trim()))
    {
        return Ok(MethodArg::Fsc(m));
    }
    Method::parse(s).map(MethodArg::One).map_err(|e| match e {
        seekbench::inverse::MethodParseError::Unknown(_) => format!(
            "unknown method {s:?}: use zpetc, npz-ignore, zmetc, series[=N], preview[=P], all, or (with --final-state or --trace) fsc, fsc-shaped, fsc-robust"
        ),
        other => other.to_string(),
    })
}

fn parse_shard(s: &str) -> Result<batch::shard::Shard, String> {
    batch::shard::Shard::parse(s)
}

fn parse_budget(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!(
            "must be a positive number of multiply-adds, such as 1e13, but is {s:?}"
        )),
    }
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum FormatArg {
    Table,
    Json,
    Csv,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum LearnerArg {
    Model,
    Ilc,
    Both,
    Shaping,
    ModelTd,
    All,
}

fn parse_noise(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!(
            "must be a noise level σ ≥ 0 in output units, but is {s:?}"
        )),
    }
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum ArchArg {
    Pi,
    Cli,
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return arguments(&e),
    };
    if cli.limits {
        use std::io::Write;
        let text = seekbench::limits::render();
        let mut out = std::io::stdout().lock();
        return match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                say_error(&format!("cannot write the table of limits: {e}"));
                ExitCode::from(2)
            }
        };
    }
    if cli.batch {
        return run_batch(&cli);
    }
    run_bench(&cli)
}

/// Help, the version, or an argument error, printed by clap: 0 for help and version, 2
/// for an error; 2 as well when the text cannot be written (a full or closed output
/// must not pass for success).
fn arguments(e: &clap::Error) -> ExitCode {
    use std::io::Write;
    let shown = e.print().and_then(|()| std::io::stdout().flush());
    match (e.kind(), shown) {
        (clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion, Ok(())) => {
            ExitCode::SUCCESS
        }
        (clap::error::ErrorKind::DisplayHelp, Err(w)) => {
            say_error(&format!("cannot write the help: {w}"));
            ExitCode::from(2)
        }
        (clap::error::ErrorKind::DisplayVersion, Err(w)) => {
            say_error(&format!("cannot write the version: {w}"));
            ExitCode::from(2)
        }
        _ => ExitCode::from(2),
    }
}

/// The interactive bench.
#[cfg(feature = "tui")]
fn run_bench(cli: &Cli) -> ExitCode {
    let opts = seekbench::tui::Options {
        paths: cli.paths.clone(),
        ascii: cli.ascii,
        budget: budget(cli),
    };
    match seekbench::tui::run(&opts) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            say_error(&format!("{e:#}"));
            ExitCode::from(2)
        }
    }
}

/// Built without the bench: say so.
#[cfg(not(feature = "tui"))]
fn run_bench(_: &Cli) -> ExitCode {
    say_error(
        "this seekbench was built without the interactive bench (cargo feature `tui`); use --batch",
    );
    ExitCode::from(2)
}

/// `seekbench: error: …` on stderr, one line per line of the message; a closed or full
/// stderr is ignored (the exit code still says what happened).
fn say_error(msg: &str) {
    use std::io::Write;
    let mut err = std::io::stderr().lock();
    for line in msg.lines() {
        let line = seekbench::report::printable(line);
        let _ = writeln!(err, "seekbench: error: {line}");
    }
}

fn budget(cli: &Cli) -> f64 {
    cli.budget.unwrap_or(seekbench::limits::WORK_BUDGET)
}

/// What the final-state flags ask for, or why they do not go together.
fn final_state_job(cli: &Cli) -> Result<Option<Job>, String> {
    let fsc = match cli.method {
        Some(MethodArg::Fsc(m)) => Some(m),
        _ => None,
    };
    let options = batch::feedforward::Requested {
        intersample: cli.intersample.map(|m| m as usize),
        open_loop: cli.open_loop,
    };
    if cli.final_state {
        return Ok(Some(Job::FinalState {
            options,
            only: fsc,
            residual: cli.residual,
        }));
    }
    let trace = |method: SeekMethod, member: &String| {
        Job::FinalStateTrace(batch::feedforward::TraceRequest {
            options,
            method,
            member: member.clone(),
            value: cli.td.unwrap_or(f64::NAN),
        })
    };
    match (fsc, &cli.trace) {
        (Some(method), Some(member)) => {
            if matches!(cli.arch, Some(ArchArg::Cli)) {
                return Err(
                    "an fsc input is a feedforward input u_ff, which is PI's: use \
                            --arch pi (CLI shapes only r)"
                        .into(),
                );
            }
            let steps = cli.td.unwrap_or(f64::NAN);
            if !(steps.is_finite() && steps >= 1.0 && steps.fract() == 0.0) {
                return Err(format!(
                    "--td is the number of input steps N of an fsc input, a whole number of \
                     samples, but is {steps}"
                ));
            }
            Ok(Some(trace(SeekMethod::Fsc(method), member)))
        }
        (Some(m), None) => Err(format!(
            "--method {} is final-state control: use it with --final-state or --trace",
            m.key()
        )),
        (None, _) if cli.open_loop && matches!(cli.arch, Some(ArchArg::Cli)) => Err(
            "--open-loop with --arch cli: CLI shapes only r, so without the loop it has \
             nothing to drive"
                .into(),
        ),
        (None, Some(member)) if cli.open_loop => {
            if cli.td.is_none() {
                return Err("--trace needs --td, the sweep value of the seek".into());
            }
            Ok(Some(trace(SeekMethod::Paper(Arch::Pi), member)))
        }
        (None, _) if cli.open_loop => Err("--open-loop goes with --final-state or --trace".into()),
        (None, _) if cli.intersample.is_some() && (cli.trace.is_some() || cli.freq.is_some()) => {
            Err(
                "--intersample judges the sweep, --population, --loops, --design, --adapt, \
                 --final-state and fsc traces between the samples; --trace and --freq judge \
                 at the samples for now"
                    .into(),
            )
        }
        (None, _) => Ok(None),
    }
}

fn run_batch(cli: &Cli) -> ExitCode {
    if cli.td.is_some() && cli.trace.is_none() && cli.adapt.is_none() {
        say_error("--td goes with --trace or --adapt");
        return ExitCode::from(2);
    }
    let job = match final_state_job(cli) {
        Ok(Some(job)) => job,
        Ok(None) => job(cli),
        Err(why) => {
            say_error(&why);
            return ExitCode::from(2);
        }
    };
    let opts = batch::Options {
        paths: cli.paths.clone(),
        job,
        format: match cli.format {
            FormatArg::Table => Format::Table,
            FormatArg::Json => Format::Json,
            FormatArg::Csv => Format::Csv,
        },
        members: cli.members.map(|m| m as usize),
        intersample: cli.intersample.map(|m| m as usize),
        budget: budget(cli),
        method: match cli.method {
            // Final-state methods are the job's own (final_state_job).
            None | Some(MethodArg::Fsc(_)) => MethodChoice::Preset,
            Some(MethodArg::One(m)) => MethodChoice::One(m),
            Some(MethodArg::All) => MethodChoice::All,
        },
    };
    let stdout = std::io::stdout();
    // stderr is not held locked for the run: a long population's progress bar draws on
    // it from its own thread (held, that thread waited forever for it, and the run's end
    // for that thread).
    match batch::run(&opts, &mut stdout.lock(), &mut std::io::stderr()) {
        // A closed pipe (`seekbench --batch | head`) is not an error; a golden verdict
        // was decided before any output and is returned as it is.
        Ok(Outcome::Ok) | Err(BatchError::BrokenPipe) => ExitCode::SUCCESS,
        Ok(Outcome::Regression) => ExitCode::from(1),
        Err(e) => {
            say_error(&e.to_string());
            ExitCode::from(2)
        }
    }
}

/// The batch job the arguments ask for (clap's `job` group admits at most one).
fn job(cli: &Cli) -> Job {
    if let Some(case) = &cli.trace {
        return Job::Trace(TraceRequest {
            case: case.clone(),
            arch: match cli.arch {
                Some(ArchArg::Cli) => Arch::Cli,
                _ => Arch::Pi,
            },
            value: cli.td.unwrap_or(f64::NAN),
        });
    }
    if let Some(case) = &cli.freq {
        return Job::Freq {
            case: case.clone(),
            hz: cli.hz.clone(),
        };
    }
    if let Some(t) = &cli.adapt {
        return Job::Adapt(batch::adapt::AdaptRequest {
            target: t.clone(),
            seeks: cli.seeks as usize,
            noise: cli.noise.clone(),
            seed: cli.seed,
            learners: match cli.learner {
                LearnerArg::Model => vec![Learner::Model],
                LearnerArg::Ilc => vec![Learner::Ilc],
                LearnerArg::Both => vec![Learner::Model, Learner::Ilc],
                LearnerArg::Shaping => vec![Learner::Shaping],
                LearnerArg::ModelTd => vec![Learner::ModelTd],
                LearnerArg::All => vec![
                    Learner::Model,
                    Learner::Ilc,
                    Learner::Shaping,
                    Learner::ModelTd,
                ],
            },
            value: cli.td,
        });
    }
    if cli.population {
        return Job::Population {
            shard: cli.shard,
            merge: cli.merge.clone(),
        };
    }
    if cli.loops {
        return Job::Loops;
    }
    if cli.design {
        return Job::Design;
    }
    Job::Sweep {
        golden: cli.golden.clone().map(|dir| Golden {
            dir,
            bless: cli.bless,
        }),
    }
}
