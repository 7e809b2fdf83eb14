//! One seek: trajectory, exogenous inputs, closed-loop simulation, settle time.
//!
//! - [`trajectory`]: the desired output `yd`, from a [`shape`] and an optional [`shaper`].
//! - [`closed_loop`]: the loop `u = C(r − y) + u_ff`, `y = P u`.
//! - [`mod@settle_time`]: when `y` enters the band for good.
//! - [`horizon`]: how long to simulate so that the settle time is final.

pub mod closed_loop;
pub mod ei;
pub mod horizon;
pub mod modal_tail;
pub mod phase_tail;
pub mod settle_time;
pub mod shape;
pub mod shaper;
pub mod step_info;
pub mod tail;
pub mod trajectory;

pub use closed_loop::Loop;
pub use horizon::{HORIZON_CAP, Horizon};
pub use modal_tail::ModalTail;
pub use phase_tail::PhaseTail;
pub use settle_time::{SettleTime, decided_at_band_edge, in_band, settle_time};
pub use shape::Shape;
pub use shaper::{InputShaper, ShaperKind};
pub use step_info::StepInfo;
pub use tail::TailBound;
pub use trajectory::{Profile, SweepOf, Trajectory};

use crate::inverse::{Arch, Design};

/// Every signal of a seek, sample by sample from the seek start (`k = 0`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Signals {
    /// Desired output `yd`.
    pub yd: Vec<f64>,
    /// Reference `r`.
    pub r: Vec<f64>,
    /// Feedforward input `u_ff`.
    pub u_ff: Vec<f64>,
    /// Plant input `u = C(r − y) + u_ff`.
    pub u: Vec<f64>,
    /// Plant output `y`.
    pub y: Vec<f64>,
}

impl Signals {
    /// Zeroed signals of `n` samples.
    pub fn zeros(n: usize) -> Self {
        Self {
            yd: vec![0.0; n],
            r: vec![0.0; n],
            u_ff: vec![0.0; n],
            u: vec![0.0; n],
            y: vec![0.0; n],
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.y.len()
    }

    /// True for no samples.
    pub fn is_empty(&self) -> bool {
        self.y.is_empty()
    }
}

/// Figures of one seek besides its settle time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeekMetrics {
    /// Overshoot beyond the target, % of the move (0 when none).
    pub overshoot_pct: f64,
    /// Peak `|u|`.
    pub peak_u: f64,
    /// Peak `|u_ff|`.
    pub peak_u_ff: f64,
    /// Rise time, peak, undershoot and the settling extremes, as `stepinfo` gives them
    /// (`None` when `y` is not finite).
    pub step: Option<StepInfo>,
}

/// One simulated seek.
#[derive(Debug, Clone, PartialEq)]
pub struct Seek {
    /// The architecture.
    pub arch: Arch,
    /// The move.
    pub trajectory: Trajectory,
    /// Settle band β (fraction of the move).
    pub band: f64,
    /// The horizon simulated.
    pub horizon: Horizon,
    /// All signals over the horizon.
    pub signals: Signals,
    /// Settle time of `y`.
    pub settle: SettleTime,
    /// Overshoot and peaks.
    pub metrics: SeekMetrics,
}

/// Simulate one seek of `arch` along `trajectory` on the loop `plant_loop`, over
/// `horizon`, and measure it against the band `β`.
pub fn run(
    design: &Design,
    plant_loop: &Loop,
    arch: Arch,
    trajectory: &Trajectory,
    band: f64,
    horizon: &Horizon,
) -> Seek {
    let mut s = Signals::zeros(horizon.samples);
    trajectory.sample_into(&mut s.yd);
    let mut scratch = Vec::new();
    design.feedforward(arch, &s.yd, &mut s.r, &mut s.u_ff, &mut scratch);
    plant_loop.simulate(&s.r, &s.u_ff, &mut s.u, &mut s.y);
    let target = trajectory.distance;
    let settle = settle_time(&s.y, target, band);
    let metrics = metrics(&s, target);
    Seek {
        arch,
        trajectory: *trajectory,
        band,
        horizon: *horizon,
        signals: s,
        settle,
        metrics,
    }
}

/// Overshoot (% of the move), the peaks of `|u|` and `|u_ff|`, and the step metrics.
pub fn metrics(s: &Signals, target: f64) -> SeekMetrics {
    let peak = |v: &[f64]| v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let over =
        s.y.iter()
            .map(|&y| (y - target) * target.signum())
            .fold(0.0_f64, f64::max);
    SeekMetrics {
        overshoot_pct: if target == 0.0 {
            0.0
        } else {
            100.0 * over / target.abs()
        },
        peak_u: peak(&s.u),
        peak_u_ff: peak(&s.u_ff),
        step: StepInfo::of(&s.y, target),
    }
}
