//! Every bound on what a user controls, in one table shared by bench files and the
//! command line (docs/limits.md lists them with their reasons).
//!
//! A value is bounded where it is read; work that each bound allows on its own but that
//! multiplies up (members × sweep points × horizon) is bounded by [`WORK_BUDGET`].

/// Largest bench or golden file read, in bytes.
pub const MAX_FILE_BYTES: u64 = 1 << 20;
/// Largest model order (poles, or zeros plus delay).
pub const MAX_ORDER: usize = 40;
/// Most sweep points.
pub const MAX_SWEEP_POINTS: usize = 2000;
/// Most true plants (cases) in a bench.
pub const MAX_CASES: usize = 64;
/// The cap on the simulation horizon, in samples (DESIGN §1).
pub const HORIZON_CAP: usize = 20_000;
/// Longest trajectory, in samples: half the horizon cap, so that every seek has room to
/// settle inside the horizon.
pub const MAX_TRAJECTORY_SAMPLES: f64 = (HORIZON_CAP / 2) as f64;
/// Longest truncated series or preview, in samples.
pub const MAX_SERIES_LENGTH: usize = 1000;
/// Most population members (in a file or with `--members`).
pub const MAX_MEMBERS: usize = 1_000_000;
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
/// Lowest frequency of `--freq --hz`, as a fraction of the sample rate: below it the
/// loop gain of a type-k loop overflows and `z = e^(jωT)` is 1 to within rounding.
pub const MIN_FREQUENCY_FRACTION: f64 = 1e-12;
