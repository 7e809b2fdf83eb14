//! seekbench: a lab bench for feedforward seek design on discrete-time SISO servo loops.
//!
//! The core (everything but [`tui`]) is pure computation and knows nothing of terminals:
//!
//! ```text
//! lti  ←  inverse  ←  seek  ←  study  ←  {preset, report}  ←  batch, tui  ←  main
//! ```
//!
//! It reproduces and extends Rigney, Pao & Lawrence, *Model Inversion Architectures for
//! Settle Time Applications with Uncertainty*: plant inverse (PI) versus closed-loop
//! inverse (CLI) with ZPETC stable inversion, judged by settle time.

pub mod error;
pub mod lti;

pub use error::{Error, Result};
pub mod batch;
pub mod inverse;
pub mod io;
pub mod limits;
pub mod preset;
pub mod report;
pub mod seek;
pub mod study;
#[cfg(feature = "tui")]
pub mod tui;
