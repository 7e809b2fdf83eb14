//! Every bound on what a user controls, in one table shared by bench files and the
//! command line (docs/limits.md lists them with their reasons).
//!
//! A value is bounded where it is read; work that each bound allows on its own but that
//! multiplies up (members × sweep points × horizon) is bounded by [`WORK_BUDGET`].

/// Lowest and highest sample rate, Hz: below 1 mHz a sample lasts longer than any bench,
/// above 10 GHz the milliseconds of a sample are below what the outputs print.
pub const SAMPLE_RATE_RANGE: (f64, f64) = (1e-3, 1e10);
/// Smallest and largest `|D|`: beyond these the inverses' impulses over- or underflow.
pub const DISTANCE_RANGE: (f64, f64) = (1e-12, 1e12);

/// Largest bench file read, in bytes.
pub const MAX_FILE_BYTES: u64 = 1 << 20;
/// Largest golden file, in bytes: `--bless` refuses to write one larger and `--golden`
/// reads up to it, so every golden that is written can be read back. A bench at every
/// limit at once (2000 sweep points × 64 cases) writes about 25 MB.
pub const MAX_GOLDEN_BYTES: u64 = 64 << 20;
/// Largest population shard file `--merge` reads, in bytes: a shard of a million
/// members (150–250 bytes each) fits; more members take more shards. Shards are read one
/// at a time, so this bounds a merge's memory beside the members' results.
pub const MAX_SHARD_BYTES: u64 = 256 << 20;
/// Largest model order (poles, or zeros plus delay).
pub const MAX_ORDER: usize = 40;
/// Most sweep points.
pub const MAX_SWEEP_POINTS: usize = 2000;
/// Most moves in a bench's `moves` (each runs the whole bench once).
pub const MAX_MOVES: usize = 64;
/// Most true plants (cases) in a bench.
pub const MAX_CASES: usize = 64;
/// The cap on the simulation horizon, in samples (DESIGN §1).
pub const HORIZON_CAP: usize = 20_000;
/// Longest trajectory, in samples: half the horizon cap, so that every seek has room to
/// settle inside the horizon.
pub const MAX_TRAJECTORY_SAMPLES: f64 = (HORIZON_CAP / 2) as f64;
/// Longest truncated series or preview, in samples.
pub const MAX_SERIES_LENGTH: usize = 4000;
/// Most population members (in a file or with `--members`).
pub const MAX_MEMBERS: usize = 1_000_000;
/// Most profiles a robust design searches (each at every sweep value).
pub const MAX_DESIGN_PROFILES: usize = 256;
/// Most seeks of an adaptation run (`--seeks`).
pub const MAX_ADAPT_SEEKS: u64 = 1000;
/// Largest |s| of a continuous model's pole or zero, in multiples of 2π × the sample rate:
/// beyond it the hold sees only the root's static gain.
pub const MAX_ROOT_SAMPLE_RATIO: f64 = 1e6;
/// Largest measurement noise σ of `--adapt`, in moves (`|D|`).
pub const MAX_NOISE_MOVES: f64 = 10.0;
/// Most points per sample of the between-sample judge (`intersample`, `--intersample`).
pub const MAX_INTERSAMPLE: usize = 100;
/// Most input steps of a final-state-control input (its sweep value N), in samples.
pub const MAX_FSC_STEPS: usize = 2000;
/// Most draws in a population.
pub const MAX_DRAWS: usize = 64;
/// Most extra delay a population may draw, in samples.
pub const MAX_DRAWN_DELAY: usize = MAX_ORDER;
/// Most members × sweep points a population may ask for.
pub const MAX_MEMBER_SWEEP_POINTS: usize = 50_000_000;
/// Most estimated work of a population run, in multiply-adds (a simulated state update
/// counts as [`STATE_UPDATE_WORK`](crate::study::STATE_UPDATE_WORK)), estimated from the
/// first members before the run starts: about a minute on the two cores of the machine
/// in docs/benchmarks.md. `--budget` raises it.
pub const WORK_BUDGET: f64 = 2.5e11;

/// Largest damping ratio: above it a mode is two real poles decades apart (write them as
/// `Lag` terms), and the ZOH of the slow one is indistinguishable from z = 1.
pub const MAX_ZETA: f64 = 1e3;
/// Range of a drawn multiplier on the overall gain.
pub const GAIN_FACTOR_RANGE: (f64, f64) = (1e-6, 1e6);
/// Largest magnitude of a drawn modal gain.
pub const MODAL_GAIN_MAX: f64 = 1e12;
/// Longest path typed at the bench's open prompt (key `o`), in characters.
pub const MAX_PROMPT_CHARS: usize = 4096;
/// Lowest frequency of `--freq --hz`, as a fraction of the sample rate: below it the
/// loop gain of a type-k loop overflows and `z = e^(jωT)` is 1 to within rounding.
pub const MIN_FREQUENCY_FRACTION: f64 = 1e-12;

/// One row of the table of limits: what is bounded, where a user sets it, the bound.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Limit {
    /// What is bounded.
    pub what: &'static str,
    /// Where a user sets it (file field, command-line flag).
    pub set_by: &'static str,
    /// The bound, in words.
    pub bound: String,
}

fn e(x: f64) -> String {
    crate::error::Short(x).to_string()
}

/// Every limit, as `seekbench --limits` prints it and docs/limits.md shows it.
pub fn table() -> Vec<Limit> {
    let mut rows = model_limits();
    rows.extend(run_limits());
    rows
}

fn row(what: &'static str, set_by: &'static str, bound: String) -> Limit {
    Limit {
        what,
        set_by,
        bound,
    }
}

/// What a bench file describes.
fn model_limits() -> Vec<Limit> {
    vec![
        row(
            "bench file",
            "any path",
            format!("regular file of at most {MAX_FILE_BYTES} bytes, UTF-8"),
        ),
        row(
            "golden file",
            "--golden, --bless",
            format!("at most {MAX_GOLDEN_BYTES} bytes, written and read"),
        ),
        row(
            "population shard file",
            "--merge",
            format!("regular file of at most {MAX_SHARD_BYTES} bytes"),
        ),
        row(
            "sample rate",
            "sample_rate_hz",
            format!(
                "{} to {} Hz",
                e(SAMPLE_RATE_RANGE.0),
                e(SAMPLE_RATE_RANGE.1)
            ),
        ),
        row(
            "time unit",
            "time_unit_samples, time_unit_ms",
            format!("1 to {} samples", e(MAX_TRAJECTORY_SAMPLES)),
        ),
        row(
            "move distance |D|",
            "trajectory.distance",
            format!("{} to {}", e(DISTANCE_RANGE.0), e(DISTANCE_RANGE.1)),
        ),
        row(
            "settle band",
            "settle_band",
            "strictly between 0 and 1".into(),
        ),
        row(
            "model order",
            "nominal, cases, compensator",
            format!("at most {MAX_ORDER} poles, or zeros plus delay"),
        ),
        row(
            "damping ratio",
            "zeta (modes, resonances, draws)",
            format!("0 to {}", e(MAX_ZETA)),
        ),
        row("cases", "cases", format!("1 to {MAX_CASES}")),
        row("moves", "moves", format!("at most {MAX_MOVES}")),
        row(
            "continuous pole or zero |s|",
            "Continuous, ContinuousZpk",
            format!("at most {} × 2π·fs", e(MAX_ROOT_SAMPLE_RATIO)),
        ),
        row(
            "measurement noise σ",
            "--noise",
            format!("0 to {} × |D|", e(MAX_NOISE_MOVES)),
        ),
        row("sweep points", "sweep", format!("1 to {MAX_SWEEP_POINTS}")),
        row(
            "trajectory",
            "sweep, --td",
            format!(
                "1 to {} samples (half the {HORIZON_CAP}-sample horizon cap)",
                e(MAX_TRAJECTORY_SAMPLES)
            ),
        ),
        row(
            "horizon",
            "(derived)",
            format!(
                "at most {HORIZON_CAP} samples; beyond, a tail bound confirms or the seek is unconfirmed"
            ),
        ),
        row(
            "input delay",
            "input_delay_s",
            format!("0 s up to {MAX_ORDER} samples (any fraction of a sample)"),
        ),
        row(
            "series / preview length",
            "inversion.method, --method",
            format!("1 to {MAX_SERIES_LENGTH}"),
        ),
    ]
}

/// What a run may ask for.
fn run_limits() -> Vec<Limit> {
    vec![
        row(
            "population members",
            "population.count, --members",
            format!("1 to {MAX_MEMBERS}"),
        ),
        row(
            "between-sample judge",
            "--intersample",
            format!("1 to {MAX_INTERSAMPLE} points per sample"),
        ),
        row(
            "final-state steps N",
            "sweep (with --final-state)",
            format!("the model's order plus its delayed inputs, up to {MAX_FSC_STEPS} samples"),
        ),
        row(
            "members x sweep points",
            "population.count, --members",
            format!("at most {MAX_MEMBER_SWEEP_POINTS}"),
        ),
        row(
            "robust design profiles",
            "design.profiles",
            format!("at most {MAX_DESIGN_PROFILES}, each at every sweep value"),
        ),
        row(
            "adaptation seeks",
            "--seeks",
            format!("1 to {MAX_ADAPT_SEEKS} per run"),
        ),
        row(
            "population draws",
            "population.draws",
            format!("at most {MAX_DRAWS}; a member of order at most {MAX_ORDER}"),
        ),
        row(
            "drawn delay",
            "Delay(min, max)",
            format!("min < max, at most {MAX_DRAWN_DELAY} samples in all"),
        ),
        row(
            "drawn gain factor",
            "Gain(..)",
            format!("{} to {}", e(GAIN_FACTOR_RANGE.0), e(GAIN_FACTOR_RANGE.1)),
        ),
        row(
            "drawn modal gain",
            "ModeGain(..)",
            format!("|gain| at most {}", e(MODAL_GAIN_MAX)),
        ),
        row(
            "drawn distribution",
            "Uniform, Normal",
            "finite, lo < hi; a normal's mean inside, >= 1 % of it inside".into(),
        ),
        row(
            "population work",
            "--budget",
            format!(
                "estimated at most {} multiply-adds (about a minute on two cores)",
                e(WORK_BUDGET)
            ),
        ),
        row(
            "path typed in the bench",
            "key o",
            format!("at most {MAX_PROMPT_CHARS} characters"),
        ),
        row(
            "frequency",
            "--hz",
            format!(
                "{} of the sample rate to Nyquist",
                e(MIN_FREQUENCY_FRACTION)
            ),
        ),
    ]
}

/// The table as text: one row per line, columns aligned.
pub fn render() -> String {
    use std::fmt::Write as _;
    let rows = table();
    let w0 = rows.iter().map(|r| r.what.len()).max().unwrap_or(0);
    let w1 = rows.iter().map(|r| r.set_by.len()).max().unwrap_or(0);
    let mut out = format!("{:<w0$}  {:<w1$}  bound\n", "what", "set by");
    for r in rows {
        let _ = writeln!(out, "{:<w0$}  {:<w1$}  {}", r.what, r.set_by, r.bound);
    }
    out
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_limit_is_in_the_table_with_its_value() {
        let t = super::render();
        for v in [
            super::MAX_FILE_BYTES.to_string(),
            super::MAX_GOLDEN_BYTES.to_string(),
            super::MAX_MOVES.to_string(),
            super::MAX_SHARD_BYTES.to_string(),
            super::MAX_ORDER.to_string(),
            super::MAX_SWEEP_POINTS.to_string(),
            super::MAX_CASES.to_string(),
            super::HORIZON_CAP.to_string(),
            super::MAX_SERIES_LENGTH.to_string(),
            super::MAX_MEMBERS.to_string(),
            super::MAX_DESIGN_PROFILES.to_string(),
            super::MAX_ADAPT_SEEKS.to_string(),
            super::MAX_DRAWS.to_string(),
            super::MAX_MEMBER_SWEEP_POINTS.to_string(),
            super::MAX_PROMPT_CHARS.to_string(),
            "2.5e11".into(),
            "1e-12 of the sample rate".into(),
        ] {
            assert!(t.contains(&v), "{v} missing from\n{t}");
        }
    }
}
