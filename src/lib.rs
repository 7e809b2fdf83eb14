//! seekbench: a lab bench for feedforward seek design on discrete-time SISO servo loops.
//!
//! It reproduces and extends Rigney, Pao & Lawrence, *Model Inversion Architectures for
//! Settle Time Applications with Uncertainty*: plant inverse (PI) versus closed-loop
//! inverse (CLI) with ZPETC stable inversion, judged by settle time.
//!
//! # Example
//!
//! The paper's study on the built-in disk drive: sweep the desired settle time `td` on
//! every true plant, with both architectures, and read off the shortest settle time.
//!
//! ```
//! use seekbench::{Arch, preset};
//!
//! let study = preset::load_builtin("disk-drive")?;
//! let sweep = study.sweep()?;
//! let nominal = &sweep.cases[0];
//! assert_eq!(nominal.case, "nominal");
//! // On the nominal plant CLI settles in 9 samples, PI in 10 (`--batch disk-drive`).
//! let best = |arch| nominal.arch[arch].minimum.as_ref().map(|m| m.samples);
//! assert_eq!(best(Arch::Cli), Some(9));
//! assert_eq!(best(Arch::Pi), Some(10));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! More in `examples/` (`cargo run --example sweep`, `cargo run --example population`).
//!
//! # The front door
//!
//! The types re-exported here are the ones a study needs: load a bench
//! ([`preset::load_builtin`], [`preset::load_str`]) into a [`Study`], then
//!
//! - [`Study::sweep`]: `ta(td)` per case and architecture ([`SweepResult`]);
//! - [`Study::seek`]: one seek's signals;
//! - [`PopulationRun`]: the design against an uncertain population's members;
//! - [`RobustSearch`]: the profile and `td` that minimize a statistic over them;
//! - [`Adaptation`]: repeated seeks that learn;
//! - [`FeedforwardRun`]: final-state-control seeks, alone or through the loop, judged on
//!   the continuous output between the samples (the NSS benchmark's question).
//!
//! # The module chain
//!
//! The core (everything but `tui`) is pure computation and knows nothing of terminals;
//! each module imports only from the ones to its left (ARCHITECTURE.md has the recipes):
//!
//! ```text
//! lti ← family ← inverse ← seek ← study ← {population, adapt, feedforward} ← robust
//!     ← {preset, report} ← batch, tui ← main
//! ```

pub mod adapt;
pub mod error;
pub mod family;
pub mod feedforward;
pub mod inverse;
pub mod limits;
pub mod lti;
pub mod population;
pub mod preset;
pub mod report;
pub mod robust;
pub mod seek;
pub mod study;

// The binary's halves: `--batch`, the terminal bench and the file writes they share.
// Public for the binary and the integration tests, not a library interface.
#[doc(hidden)]
pub mod batch;
#[doc(hidden)]
pub mod io;
#[cfg(feature = "tui")]
#[doc(hidden)]
pub mod tui;

pub use error::{Error, Result};

pub use adapt::{AdaptOptions, AdaptResult, Adaptation, Learner};
pub use family::Population;
pub use feedforward::{FeedforwardResult, FeedforwardRun, FscMethod, SeekMethod};
pub use inverse::{Arch, Design, Method, PerArch};
pub use population::{PopulationResult, PopulationRun};
pub use robust::{RobustDesign, RobustSearch};
pub use seek::{Profile, SettleTime, Shape, Signals, Trajectory};
pub use study::{Study, SweepResult};
