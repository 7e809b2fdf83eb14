//! The robust design's search space in a bench file (`design: (…)`).

use serde::{Deserialize, Serialize};

use super::{ShapeSpec, ShaperSpec};

/// What the robust design minimizes and over which profiles.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    /// The statistic of the members' settle times to minimize (default `P95`).
    #[serde(default)]
    pub objective: ObjectiveSpec,
    /// The profiles searched, each with its grid of shape parameters (empty: bang-bang,
    /// S-curves of jerk fraction 0.1 to 1, minimum-jerk and cycloid).
    #[serde(default)]
    pub profiles: Vec<ProfileGrid>,
    /// Final-state-control inputs searched beside the profiles, each at every sweep value
    /// as its steps `N` (empty: none).
    #[serde(default)]
    pub final_state: Vec<FinalStateSpec>,
}

/// A final-state-control method, as the design block names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
pub enum FinalStateSpec {
    /// `fsc`: minimum input norm.
    Fsc,
    /// `fsc-shaped`: input energy near the model's resonances weighted.
    FscShaped,
    /// `fsc-robust`: the members' residual vibration minimized.
    FscRobust,
}

/// The objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
pub enum ObjectiveSpec {
    /// 95th percentile (nearest rank) of the members' settle times.
    #[default]
    P95,
    /// Mean (not settled when any member is not).
    Mean,
    /// The worst member.
    Worst,
}

/// One profile family and the values of its shape parameter to try.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum ProfileGrid {
    /// Bang-bang (no parameter).
    BangBang,
    /// S-curves, one per jerk fraction.
    SCurve {
        /// Jerk fractions, each in `(0, 1]`.
        jerk_fraction: Vec<f64>,
    },
    /// Minimum-jerk (no parameter).
    MinimumJerk,
    /// Cycloid (no parameter).
    Cycloid,
    /// A profile shaped for a mode, one shaper per frequency.
    Shaped {
        /// The profile shaped.
        profile: ShapeSpec,
        /// The shaper.
        shaper: ShaperSpec,
        /// The frequencies the shaper is tuned to, Hz.
        hz: Vec<f64>,
        /// The mode's damping ratio.
        zeta: f64,
    },
}
