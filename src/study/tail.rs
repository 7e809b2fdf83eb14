//! What lies past a simulated horizon: the capped horizon's tail bound and its
//! extension, and the modal sums that prove a short horizon.

use super::{CaseLoop, Study};
use crate::{
    inverse::Arch,
    seek::{self, Horizon, ModalTail, TailBound, Trajectory, modal_tail::Output},
};

impl Study {
    /// A seek the bound could not confirm on the capped horizon, simulated again over
    /// [`HORIZON_EXTENSION`] times the cap and judged there (its settle index there, then
    /// the bound from the longer horizon's end): a near-marginal loop's seeks are decided
    /// rather than left unconfirmed. Its work is one seek over the longer horizon.
    pub(crate) fn settle_extended(
        &self,
        cl: &CaseLoop,
        arch: Arch,
        traj: &Trajectory,
        horizon: &Horizon,
        bound: &TailBound,
    ) -> seek::SettleTime {
        let long = Horizon {
            samples: crate::limits::HORIZON_CAP * HORIZON_EXTENSION,
            ..*horizon
        };
        let s = seek::run(&self.parts.design, &cl.sim, arch, traj, self.band(), &long);
        confirmed(
            s.settle,
            &long,
            bound,
            traj,
            self.band() * self.parts.distance.abs(),
        )
    }

    /// The bound on the step response's tail of `arch` on a case loop (for seeks whose
    /// horizon the cap cut short).
    pub fn tail_bound(&self, cl: &CaseLoop, arch: Arch) -> TailBound {
        let design = &self.parts.design;
        let mut poles = cl.poles.clone();
        poles.extend(design.feedforward_poles(arch));
        TailBound::new(|z| design.tracking_at(arch, &cl.plant, z), &poles)
    }

    /// The modal sum of the unit-step response of `output` of `arch` on a case loop
    /// ([`ModalTail`]), `None` where it cannot be trusted.
    pub fn modal_tail(&self, cl: &CaseLoop, arch: Arch, output: Output) -> Option<ModalTail> {
        let design = &self.parts.design;
        let (a, b) = design.tracking_parts(arch);
        ModalTail::new(output, &cl.plant, &cl.compensator, &cl.poles, &a, b)
    }
}

/// How many times the horizon cap a seek the tail bound cannot confirm is simulated
/// again (`Study::settle_extended`).
pub const HORIZON_EXTENSION: usize = 3;

/// A settle index on a capped horizon, confirmed by the tail bound or marked unconfirmed
/// (the move `trajectory`, the band `half_width`): first by `Σ|Δyd|` times the bound on
/// the step response's tail, then, where that cannot decide, through the move's own
/// modal sums ([`TailBound::error_bound`]), which a near-marginal loop needs.
pub fn confirmed(
    settle: seek::SettleTime,
    horizon: &Horizon,
    bound: &TailBound,
    trajectory: &Trajectory,
    half_width: f64,
) -> seek::SettleTime {
    let seek::SettleTime::Settled(k) = settle else {
        return settle;
    };
    if !horizon.capped {
        return settle;
    }
    let length = trajectory.length();
    let since_end = horizon.samples.saturating_sub(length);
    let steps = trajectory.increments();
    let variation: f64 = steps.iter().map(|d| d.abs()).sum();
    if bound.confirms(variation, since_end, half_width)
        || bound
            .error_bound(&steps, since_end)
            .is_some_and(|e| e <= half_width)
    {
        settle
    } else {
        seek::SettleTime::Unconfirmed(k)
    }
}
