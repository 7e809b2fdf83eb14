//! Stable approximate inversion and the two feedforward architectures.
//!
//! - [`partition`]: the zero partition `B = Bc·Bu` (eq. 3–4).
//! - [`zpetc`]: Tomizuka's zero phase error tracking controller (eq. 5).
//! - [`architecture`]: plant inverse (PI, eq. 1) and closed-loop inverse (CLI, eq. 2).

pub mod architecture;
pub mod partition;
pub mod zpetc;

pub use architecture::{Arch, Design, DesignOptions};
pub use partition::{DEFAULT_UNINVERTIBLE_RADIUS, Partition};
pub use zpetc::zpetc;

use crate::lti::Filter;

/// A stable approximate inversion method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Method {
    /// Zero phase error tracking controller (Tomizuka 1987).
    #[default]
    Zpetc,
}

impl Method {
    /// Short name, as in tables.
    pub fn name(self) -> &'static str {
        match self {
            Method::Zpetc => "ZPETC",
        }
    }
}

/// A causal stable approximate inverse `G†` of a model `G`.
#[derive(Debug, Clone, PartialEq)]
pub struct Inverse {
    /// The method that built it.
    pub method: Method,
    /// `G†`, causal (the noncausal form delayed by `preview`).
    pub filter: Filter,
    /// The advance of the noncausal form: the seek waits this many samples.
    pub preview: usize,
    /// `G · G†`, what tracking the inverse achieves (ideally `q^preview`).
    pub residual: Filter,
    /// The zero partition used.
    pub partition: Partition,
}
