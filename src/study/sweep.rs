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
        let loops = (0..self.cases.len())
            .map(|i| self.case_loop(i))
            .collect::<Result<Vec<_>>>()?;
        let horizons: Vec<Horizon> = loops.iter().map(|cl| self.horizon(cl, longest)).collect();
        let inputs = self.step_inputs(horizons.iter().map(|h| h.samples).max().unwrap_or(0));
        let taps: Vec<Taps> = trajectories.iter().map(Taps::of).collect();
        let mut ws = Workspace::default();
        let mut cases = Vec::with_capacity(self.cases.len());
        for ((case, cl), horizon) in self.cases.iter().zip(&loops).zip(horizons) {
            let arch = Arch::ALL
                .iter()
                .map(|&a| {
                    let ta = if cl.is_stable() {
                        self.sweep_arch_with(cl, a, &taps, &horizon, &inputs, &mut ws)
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
        let inputs = self.step_inputs(horizon.samples);
        let taps: Vec<Taps> = trajectories.iter().map(Taps::of).collect();
        self.sweep_arch_with(cl, arch, &taps, horizon, &inputs, &mut Workspace::default())
    }

    /// [`Study::sweep_arch`] with the feedforward inputs computed once (they are the same
    /// for every true plant) and reusable buffers.
    pub fn sweep_arch_with(
        &self,
        cl: &CaseLoop,
        arch: Arch,
        taps: &[Taps],
        horizon: &Horizon,
        inputs: &StepInputs,
        ws: &mut Workspace,
    ) -> Vec<SettleTime> {
        let n = horizon.samples.min(inputs.len());
        let a = usize::from(arch == Arch::Cli);
        ws.step.resize(n, 0.0);
        ws.u.resize(n, 0.0);
        cl.sim.simulate(
            &inputs.r[a][..n],
            &inputs.u_ff[a][..n],
            &mut ws.u,
            &mut ws.step,
        );
        suffix_envelope_into(&ws.step, &mut ws.envelope);
        taps.iter()
            .map(|t| settle_by_convolution(&ws.step, &ws.envelope, t, self.band, horizon))
            .collect()
    }

    /// [`Study::sweep_arch_with`] for PI and CLI together, their two step responses
    /// simulated side by side.
    pub fn sweep_both_with(
        &self,
        cl: &CaseLoop,
        taps: &[Taps],
        horizon: &Horizon,
        inputs: &StepInputs,
        ws: &mut Workspace,
    ) -> [Vec<SettleTime>; 2] {
        let n = horizon.samples.min(inputs.len());
        for v in [&mut ws.step, &mut ws.u, &mut ws.step_b, &mut ws.u_b] {
            v.resize(n, 0.0);
        }
        cl.sim.simulate_pair(
            (&inputs.r[0][..n], &inputs.u_ff[0][..n]),
            (&inputs.r[1][..n], &inputs.u_ff[1][..n]),
            &mut ws.u,
            &mut ws.u_b,
            &mut ws.step,
            &mut ws.step_b,
        );
        let mut out = [Vec::new(), Vec::new()];
        for (a, slot) in out.iter_mut().enumerate() {
            let step = if a == 0 { &ws.step } else { &ws.step_b };
            suffix_envelope_into(step, &mut ws.envelope);
            *slot = taps
                .iter()
                .map(|t| settle_by_convolution(step, &ws.envelope, t, self.band, horizon))
                .collect();
        }
        out
    }

    /// The feedforward inputs `(r, u_ff)` of a unit-step `yd` for both architectures,
    /// `n` samples.
    pub fn step_inputs(&self, n: usize) -> StepInputs {
        let yd = vec![1.0; n];
        let mut scratch = Vec::new();
        let mut out = StepInputs {
            r: [vec![0.0; n], vec![0.0; n]],
            u_ff: [vec![0.0; n], vec![0.0; n]],
        };
        for (a, arch) in Arch::ALL.iter().enumerate() {
            let (r, u) = (&mut out.r[a], &mut out.u_ff[a]);
            self.design.feedforward(*arch, &yd, r, u, &mut scratch);
        }
        out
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

/// The feedforward inputs of a unit-step `yd`, PI then CLI: identical for every true
/// plant, so a sweep or a population computes them once.
#[derive(Debug, Clone, PartialEq)]
pub struct StepInputs {
    /// `r` for PI, CLI.
    pub r: [Vec<f64>; 2],
    /// `u_ff` for PI, CLI.
    pub u_ff: [Vec<f64>; 2],
}

impl StepInputs {
    /// Samples.
    pub fn len(&self) -> usize {
        self.r[0].len()
    }

    /// True for none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Buffers one thread reuses across sweeps.
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    step: Vec<f64>,
    u: Vec<f64>,
    step_b: Vec<f64>,
    u_b: Vec<f64>,
    envelope: Vec<f64>,
}

/// A trajectory's increments, reversed so that the convolution runs forward in memory.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Taps {
    rev: Vec<f64>,
    abs_rev: Vec<f64>,
    target: f64,
}

/// `Σ aᵢ bᵢ` over the common length, four partial sums at a time (vectorizable).
#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0_f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        acc[0] += x[0] * y[0];
        acc[1] += x[1] * y[1];
        acc[2] += x[2] * y[2];
        acc[3] += x[3] * y[3];
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// `E(m) = max_{m' ≥ m} |S(m') − 1|`.
pub fn suffix_envelope(step: &[f64]) -> Vec<f64> {
    let mut e = Vec::new();
    suffix_envelope_into(step, &mut e);
    e
}

/// [`suffix_envelope`] into a reused buffer.
pub fn suffix_envelope_into(step: &[f64], e: &mut Vec<f64>) {
    e.clear();
    e.resize(step.len(), 0.0);
    let mut m = 0.0_f64;
    for (k, s) in step.iter().enumerate().rev() {
        m = m.max((s - 1.0).abs());
        e[k] = m;
    }
}

impl Taps {
    /// The increments `Δyd(i) = yd(i) − yd(i − 1)`, `i = 0..=⌈Tm⌉`, of a trajectory.
    pub fn of(t: &Trajectory) -> Self {
        let len = t.length();
        let mut rev = vec![0.0; len + 1];
        let mut prev = 0.0;
        for i in 0..=len {
            let v = t.at(i);
            rev[len - i] = v - prev;
            prev = v;
        }
        let abs_rev = rev.iter().map(|v| v.abs()).collect();
        Self {
            rev,
            abs_rev,
            target: t.distance,
        }
    }
}

/// The settle time of a trajectory (its [`Taps`]) from the step response `step` and its
/// suffix envelope (see the module docs).
pub fn settle_by_convolution(
    step: &[f64],
    envelope: &[f64],
    taps: &Taps,
    band: f64,
    horizon: &Horizon,
) -> SettleTime {
    let n = step.len().min(horizon.samples).min(envelope.len());
    let target = taps.target;
    if n == 0 {
        return SettleTime::NotSettled;
    }
    // A trajectory longer than the horizon only uses the increments the horizon sees.
    let full = taps.rev.len() - 1;
    let len = full.min(n - 1);
    let rev = &taps.rev[full - len..];
    let abs_rev = &taps.abs_rev[full - len..];
    // y(k) = Σ_{i ≤ min(k, len)} Δyd(i) S(k − i).
    let y_at = |k: usize| -> f64 {
        let m = k.min(len);
        dot(&rev[len - m..], &step[k - m..=k])
    };
    // Tail bound B(k) = Σ |Δyd(i)| E(k − i), non-increasing in k for k ≥ len.
    let limit = band * target.abs() * (1.0 - BOUND_MARGIN);
    let bound = |k: usize| -> f64 { dot(abs_rev, &envelope[k - len..=k]) };
    let start = if bound(n - 1) > limit {
        n
    } else {
        // Smallest k in [len, n) with B(k) ≤ limit: gallop up from len (the answer is
        // usually a few samples past the trajectory), then bisect the last bracket.
        let (mut lo, mut step_size) = (len, 1);
        let mut hi = loop {
            let probe = (lo + step_size).min(n - 1);
            if bound(probe) <= limit || probe == n - 1 {
                break probe;
            }
            lo = probe;
            step_size *= 2;
        };
        if bound(len) <= limit {
            hi = len;
        }
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if bound(mid) <= limit {
                hi = mid;
            } else {
                lo = mid + 1;
            }
        }
        hi
    };
    let mut ts = 0;
    for k in (0..start).rev() {
        if !in_band(y_at(k), target, band) {
            ts = k + 1;
            break;
        }
    }
    if ts >= n || ts + horizon.confirmation > n {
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
