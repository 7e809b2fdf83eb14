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
/// Most estimated work of one run, in simulated samples (members × 2 architectures ×
/// horizon, plus sweep points × the convolution). About a minute on two cores; the
/// command line can raise it with `--budget`.
pub const WORK_BUDGET: f64 = 2e10;
