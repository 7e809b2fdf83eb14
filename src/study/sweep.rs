//! `ta(td)` sweeps (the paper's Figs. 6, 8, 11) and the minimum achievable settle time.
//!
//! Every system between `yd` and `y` is linear and starts at rest, so the response to any
//! trajectory is the trajectory's increments convolved with one step response `S`:
//!
//! ```text
//! y(k) = Σᵢ Δyd(i) · S(k − i),     Δyd(i) = yd(i) − yd(i − 1),  i ≤ L = ⌈Tm⌉
//! ```
//!
//! One simulation per case and architecture thus serves the whole sweep. Past the end of
//! the move, `|y(k) − D| ≤ Σᵢ |Δyd(i)| · E(k − i)` with `E(m) = max_{m' ≥ m} |S(m') − 1|`
//! (a suffix maximum over the horizon): where that bound is inside the band no sample can
//! be outside it, so the exact scan for the last band exit starts there and runs back.
//! The result is the settle time DESIGN's horizon rule gives, sample for sample (a test
//! checks it against direct simulation of every seek).

use super::{CaseLoop, Study, SweepOf};
use crate::{
    error::Result,
    inverse::Arch,
    seek::{Horizon, SettleTime, Signals, Trajectory, in_band},
};

/// Relative safety margin on the tail bound, far above the rounding of the convolution.
const BOUND_MARGIN: f64 = 1e-9;

/// The minimum achievable settle time of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Minimum {
    /// Settle time in samples.
    pub samples: usize,
    /// Every sweep value that reaches it, the longest (least aggressive) first.
    pub at: Vec<f64>,
}

/// One architecture's sweep on one case.
#[derive(Debug, Clone, PartialEq)]
pub struct ArchSweep {
    /// The architecture.
    pub arch: Arch,
    /// `ta` per sweep value.
    pub ta: Vec<SettleTime>,
    /// The minimum, if anything settled.
    pub minimum: Option<Minimum>,
}

/// One case's sweep, both architectures.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseSweep {
    /// Case name.
    pub case: String,
    /// The horizon used.
    pub horizon: Horizon,
    /// True when the case's closed loop is unstable (then nothing settles).
    pub unstable: bool,
    /// PI then CLI.
    pub arch: Vec<ArchSweep>,
}

/// A whole study's sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepResult {
    /// Sweep values, normalized units.
    pub values: Vec<f64>,
    /// What they mean.
    pub of: SweepOf,
    /// Per case.
    pub cases: Vec<CaseSweep>,
}

impl Study {
    /// Sweep every case with both architectures.
    pub fn sweep(&self) -> Result<SweepResult> {
        let trajectories = self.trajectories();
        let longest = trajectories
            .iter()
            .map(Trajectory::length)
            .max()
            .unwrap_or(0);
        let mut cases = Vec::with_capacity(self.cases.len());
        for (i, case) in self.cases.iter().enumerate() {
            let cl = self.case_loop(i)?;
            let horizon = self.horizon(&cl, longest);
            let arch = Arch::ALL
                .iter()
                .map(|&a| {
                    let ta = if cl.is_stable() {
                        self.sweep_arch(&cl, a, &trajectories, &horizon)
                    } else {
                        vec![SettleTime::NotSettled; trajectories.len()]
                    };
                    let minimum = minimum(&self.sweep, &ta);
                    ArchSweep {
                        arch: a,
                        ta,
                        minimum,
                    }
                })
                .collect();
            cases.push(CaseSweep {
                case: case.name.clone(),
                horizon,
                unstable: !cl.is_stable(),
                arch,
            });
        }
        Ok(SweepResult {
            values: self.sweep.clone(),
            of: self.sweep_of,
            cases,
        })
    }

    /// Settle times of `arch` on a (stable) case loop for each trajectory.
    pub fn sweep_arch(
        &self,
        cl: &CaseLoop,
        arch: Arch,
        trajectories: &[Trajectory],
        horizon: &Horizon,
    ) -> Vec<SettleTime> {
        let step = self.step_response(cl, arch, horizon.samples);
        let envelope = suffix_envelope(&step);
        let mut dyd = Vec::new();
        trajectories
            .iter()
            .map(|t| settle_by_convolution(&step, &envelope, t, self.band, horizon, &mut dyd))
            .collect()
    }

    /// The unit step response `yd = 1(k) → y` of `arch` on a case loop, `n` samples.
    pub fn step_response(&self, cl: &CaseLoop, arch: Arch, n: usize) -> Vec<f64> {
        let mut s = Signals::zeros(n);
        s.yd.fill(1.0);
        let mut scratch = Vec::new();
        self.design
            .feedforward(arch, &s.yd, &mut s.r, &mut s.u_ff, &mut scratch);
        cl.sim.simulate(&s.r, &s.u_ff, &mut s.u, &mut s.y);
        s.y
    }
}

/// `E(m) = max_{m' ≥ m} |S(m') − 1|`.
pub fn suffix_envelope(step: &[f64]) -> Vec<f64> {
    let mut e = vec![0.0; step.len()];
    let mut m = 0.0_f64;
    for (k, s) in step.iter().enumerate().rev() {
        m = m.max((s - 1.0).abs());
        e[k] = m;
    }
    e
}

/// The settle time of trajectory `t` from the step response `step` (see the module docs).
pub fn settle_by_convolution(
    step: &[f64],
    envelope: &[f64],
    t: &Trajectory,
    band: f64,
    horizon: &Horizon,
    dyd: &mut Vec<f64>,
) -> SettleTime {
    let n = step.len().min(horizon.samples);
    let target = t.distance;
    let len = t.length().min(n.saturating_sub(1));
    dyd.clear();
    let mut prev = 0.0;
    for i in 0..=len {
        let v = t.at(i);
        dyd.push(v - prev);
        prev = v;
    }
    let y_at = |k: usize| -> f64 {
        let m = k.min(len);
        (0..=m).map(|i| dyd[i] * step[k - i]).sum()
    };
    // Tail bound B(k) = Σ |Δyd(i)| E(k − i), non-increasing in k for k ≥ len.
    let limit = band * target.abs() * (1.0 - BOUND_MARGIN);
    let bound = |k: usize| -> f64 { (0..=len).map(|i| dyd[i].abs() * envelope[k - i]).sum() };
    let start = if n == 0 || bound(len.max(n - 1)) > limit {
        n
    } else {
        // Smallest k in [len, n) with B(k) ≤ limit.
        let (mut lo, mut hi) = (len, n - 1);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if bound(mid) <= limit {
                hi = mid;
            } else {
                lo = mid + 1;
            }
        }
        lo
    };
    let mut ts = 0;
    for k in (0..start).rev() {
        if !in_band(y_at(k), target, band) {
            ts = k + 1;
            break;
        }
    }
    if n == 0 || ts >= n || ts + horizon.confirmation > n {
        SettleTime::NotSettled
    } else {
        SettleTime::Settled(ts)
    }
}

/// The minimum settled value and every sweep value that reaches it (sweep order, which
/// runs from long to short).
pub fn minimum(values: &[f64], ta: &[SettleTime]) -> Option<Minimum> {
    let best = ta.iter().filter_map(|t| t.samples()).min()?;
    let mut at: Vec<f64> = values
        .iter()
        .zip(ta)
        .filter(|(_, t)| t.samples() == Some(best))
        .map(|(&v, _)| v)
        .collect();
    at.sort_by(|a, b| b.total_cmp(a));
    Some(Minimum { samples: best, at })
}
