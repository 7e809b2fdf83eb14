//! A bench's uncertain population: what is drawn and how.

use serde::{Deserialize, Serialize};

/// A distribution of a physical parameter: the core's own type, read as it is.
pub use crate::family::Distribution;

/// What a population draws.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum Perturbation {
    /// A nominal mode's frequency, Hz.
    ModeHz {
        /// Mode index.
        mode: usize,
        /// Distribution of its frequency.
        hz: Distribution,
    },
    /// A nominal mode's damping ratio.
    ModeZeta {
        /// Mode index.
        mode: usize,
        /// Distribution of ζ.
        zeta: Distribution,
    },
    /// A nominal mode's modal gain (modal plants).
    ModeGain {
        /// Mode index.
        mode: usize,
        /// Distribution of the modal gain.
        gain: Distribution,
    },
    /// The overall gain (a multiplier).
    Gain(Distribution),
    /// An extra unmodeled resonance with random frequency and ζ.
    Resonance {
        /// Frequency, Hz.
        hz: Distribution,
        /// ζ.
        zeta: Distribution,
    },
    /// Extra delay samples, uniform on `[min, max]`.
    Delay {
        /// Fewest.
        min: usize,
        /// Most.
        max: usize,
    },
}

/// An uncertain plant population around the nominal.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PopulationSpec {
    /// Members (random draws; a variant table has as many as its rows combine to).
    #[serde(default)]
    pub count: Option<usize>,
    /// Seed of the `ChaCha8` generator.
    #[serde(default)]
    pub seed: u64,
    /// What is drawn, applied in order.
    #[serde(default)]
    pub draws: Vec<Perturbation>,
    /// Or explicit variants: tables of per-mode changes, every combination a member.
    #[serde(default)]
    pub variants: Option<crate::family::Variants>,
    /// The plant the population varies (default: the nominal) — e.g. a benchmark's
    /// full-order model when the inverses are designed on a reduced one.
    #[serde(default)]
    pub plant: Option<super::Plant>,
}
