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
//!
//! The shortcut is only as good as `S`. A step `yd` is the harshest input the inverses
//! see (an inverse of a high-order strictly proper plant answers a step with impulses of
//! 10¹⁴ or more), so `S` carries rounding of order `ε · max(|r|, |u_ff|, |u|)`, which the
//! convolution multiplies by `Σ |Δyd|`. Where that a-priori estimate is not far below the
//! band, the rounding is measured instead: `S` is simulated again from inputs scaled by 3
//! (which rounds differently), and a multiple of the largest difference is used. Where the
//! estimate is still too large, or a sample lands within it of the band edge, the seek is
//! simulated directly: ill-conditioned benches are slower, never wrong.

use super::{CaseLoop, Study, SweepOf};
use crate::{
    error::Result,
    inverse::Arch,
    seek::{Horizon, SettleTime, Signals, Trajectory, settle_time::BAND_EDGE_TOL},
};

/// Relative safety margin on the tail bound, far above the rounding of the convolution.
const BOUND_MARGIN: f64 = 1e-9;

/// Rounding of a simulated step response per unit of its largest signal, in units of
/// `ε`: a generous multiple of the few operations per sample of each DF2T section,
/// accumulated over the sections and the loop.
const STEP_ROUNDING_ULPS: f64 = 1024.0;

/// The shortcut is used only when its rounding estimate is below this fraction of the
/// band half-width.
const USABLE_FRACTION: f64 = 1e-2;

/// The measured rounding is the largest difference of two simulations of `S` times this
/// (on the shipped presets the difference between the shortcut and direct simulation
/// stays within 5× the measured difference).
const MEASURED_SAFETY: f64 = 32.0;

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
        let step = StepResponse {
            arch,
            s: &ws.step,
            u: &ws.u,
        };
        self.settle_all(
            cl,
            &step,
            taps,
            horizon,
            inputs,
            &mut ws.envelope,
            &mut ws.probe,
        )
    }

    /// The settle time of every trajectory from one step response: by the shortcut with
    /// the a-priori rounding estimate, then with the measured one, then directly.
    #[allow(clippy::too_many_arguments)]
    fn settle_all(
        &self,
        cl: &CaseLoop,
        step: &StepResponse<'_>,
        taps: &[Taps],
        horizon: &Horizon,
        inputs: &StepInputs,
        envelope: &mut Vec<f64>,
        probe: &mut [Vec<f64>; 4],
    ) -> Vec<SettleTime> {
        let a = usize::from(step.arch == Arch::Cli);
        suffix_envelope_into(step.s, envelope);
        let mut rounding = inputs.rounding(a, step.u);
        let mut measured = false;
        let mut measure = |rounding: &mut f64| {
            *rounding = rounding.min(measured_rounding(cl, inputs, a, step.s, probe));
        };
        if !usable(rounding, taps, self.band) {
            measure(&mut rounding);
            measured = true;
        }
        let fast =
            |t: &Taps, r: f64| settle_by_convolution(step.s, envelope, r, t, self.band, horizon);
        taps.iter()
            .map(|t| {
                fast(t, rounding)
                    .or_else(|| {
                        if measured {
                            return None;
                        }
                        measure(&mut rounding);
                        measured = true;
                        fast(t, rounding)
                    })
                    .unwrap_or_else(|| self.settle_directly(cl, step.arch, t, horizon))
            })
            .collect()
    }

    /// The settle time of one seek by direct simulation (the fallback of the shortcut).
    fn settle_directly(
        &self,
        cl: &CaseLoop,
        arch: Arch,
        taps: &Taps,
        horizon: &Horizon,
    ) -> SettleTime {
        crate::seek::run(
            &self.design,
            &cl.sim,
            arch,
            &taps.trajectory,
            self.band,
            horizon,
        )
        .settle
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
            let (step, u) = if a == 0 {
                (&ws.step, &ws.u)
            } else {
                (&ws.step_b, &ws.u_b)
            };
            let step = StepResponse {
                arch: Arch::ALL[a],
                s: step,
                u,
            };
            *slot = self.settle_all(
                cl,
                &step,
                taps,
                horizon,
                inputs,
                &mut ws.envelope,
                &mut ws.probe,
            );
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
            peak: [0.0; 2],
        };
        for (a, arch) in Arch::ALL.iter().enumerate() {
            let (r, u) = (&mut out.r[a], &mut out.u_ff[a]);
            self.design.feedforward(*arch, &yd, r, u, &mut scratch);
            out.peak[a] = max_abs(r).max(max_abs(u));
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
    /// `max(|r|, |u_ff|)` for PI, CLI.
    pub peak: [f64; 2],
}

impl StepInputs {
    /// The rounding estimate of the step response of architecture `a` (0 PI, 1 CLI)
    /// whose simulation drove the plant with `u`.
    fn rounding(&self, a: usize, u: &[f64]) -> f64 {
        let peak = self.peak[a].max(max_abs(u));
        if peak.is_finite() {
            STEP_ROUNDING_ULPS * f64::EPSILON * peak.max(1.0)
        } else {
            f64::INFINITY
        }
    }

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
    /// `r`, `u_ff`, `u`, `y` of the rounding probe.
    probe: [Vec<f64>; 4],
}

/// A simulated unit step response and the plant input that produced it.
struct StepResponse<'a> {
    arch: Arch,
    s: &'a [f64],
    u: &'a [f64],
}

/// True when the a-priori `rounding` leaves the shortcut worth trying on every trajectory.
fn usable(rounding: f64, taps: &[Taps], band: f64) -> bool {
    taps.iter()
        .all(|t| rounding * t.variation <= USABLE_FRACTION * band * t.target.abs())
}

/// The rounding of the step response `step` of architecture `a`, measured: `S` again
/// from inputs scaled by 3, times [`MEASURED_SAFETY`] the largest difference (never
/// below a few ulps of `S`).
fn measured_rounding(
    cl: &CaseLoop,
    inputs: &StepInputs,
    a: usize,
    step: &[f64],
    probe: &mut [Vec<f64>; 4],
) -> f64 {
    let n = step.len();
    let [r, f, u, y] = probe;
    r.clear();
    r.extend(inputs.r[a][..n].iter().map(|v| 3.0 * v));
    f.clear();
    f.extend(inputs.u_ff[a][..n].iter().map(|v| 3.0 * v));
    u.resize(n, 0.0);
    y.resize(n, 0.0);
    cl.sim.simulate(r, f, u, y);
    let diff = max_abs_diff(step, y, 1.0 / 3.0);
    let floor = 4.0 * f64::EPSILON * max_abs(step).max(1.0);
    if diff.is_finite() {
        MEASURED_SAFETY * diff.max(floor)
    } else {
        f64::INFINITY
    }
}

/// `max |a − s·b|` (NaN propagates as infinity).
fn max_abs_diff(a: &[f64], b: &[f64], s: f64) -> f64 {
    a.iter().zip(b).fold(0.0_f64, |m, (x, y)| {
        let d = (x - s * y).abs();
        if d.is_nan() { f64::INFINITY } else { m.max(d) }
    })
}

/// A trajectory's increments, reversed so that the convolution runs forward in memory.
#[derive(Debug, Clone, PartialEq)]
pub struct Taps {
    rev: Vec<f64>,
    abs_rev: Vec<f64>,
    /// `Σ |Δyd|`: the gain from rounding in `S` to rounding in `y`.
    variation: f64,
    target: f64,
    trajectory: Trajectory,
}

/// `max |x|`, in four lanes (vectorizable); infinity when any sample is NaN or infinite
/// (`v · 0` is NaN exactly then).
fn max_abs(x: &[f64]) -> f64 {
    let (mut m, mut z) = ([0.0_f64; 4], [0.0_f64; 4]);
    let chunks = x.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for ((l, zl), v) in m.iter_mut().zip(&mut z).zip(c) {
            *l = l.max(v.abs());
            *zl += v * 0.0;
        }
    }
    let tail = rest.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    let zero = z.iter().sum::<f64>() + rest.iter().map(|v| v * 0.0).sum::<f64>();
    if zero.is_nan() {
        f64::INFINITY
    } else {
        m[0].max(m[1]).max(m[2].max(m[3])).max(tail)
    }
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
        let abs_rev: Vec<f64> = rev.iter().map(|v| v.abs()).collect();
        Self {
            variation: abs_rev.iter().sum(),
            rev,
            abs_rev,
            target: t.distance,
            trajectory: *t,
        }
    }
}

/// The settle time of a trajectory (its [`Taps`]) from the step response `step`, its
/// suffix envelope and the rounding estimate of `step` (see the module docs); `None`
/// where that rounding could change the answer, and the seek must be simulated.
pub fn settle_by_convolution(
    step: &[f64],
    envelope: &[f64],
    rounding: f64,
    taps: &Taps,
    band: f64,
    horizon: &Horizon,
) -> Option<SettleTime> {
    let n = step.len().min(horizon.samples).min(envelope.len());
    let target = taps.target;
    if n == 0 {
        return Some(SettleTime::NotSettled);
    }
    // Rounding carried into y, and the band edge in_band uses.
    let slack = rounding * taps.variation;
    let half_width = band * target.abs();
    if slack.is_nan() || slack > USABLE_FRACTION * half_width {
        return None;
    }
    let edge = half_width * (1.0 + BAND_EDGE_TOL);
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
    let limit = half_width * (1.0 - BOUND_MARGIN) - slack;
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
    // Scan back for the last exit; a sample within the rounding of the edge could fall
    // either side of it, so the shortcut declines to call it.
    let mut ts = 0;
    for k in (0..start).rev() {
        let off = (y_at(k) - target).abs() - edge;
        if off.is_nan() || off.abs() <= 2.0 * slack {
            return None;
        }
        if off > 0.0 {
            ts = k + 1;
            break;
        }
    }
    Some(if ts >= n || ts + horizon.confirmation > n {
        SettleTime::NotSettled
    } else {
        SettleTime::Settled(ts)
    })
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seek::{Profile, settle_time::settle_time};

    fn horizon(samples: usize) -> Horizon {
        Horizon {
            samples,
            rho: 0.5,
            decay_samples: 10,
            capped: false,
            confirmation: 0,
        }
    }

    /// A first-order step response `S(k) = 1 − a^k`, `n` samples.
    fn first_order(a: f64, n: usize) -> Vec<f64> {
        (0..n).map(|k| 1.0 - a.powi(k as i32)).collect()
    }

    #[test]
    fn convolution_equals_the_scan_of_the_convolved_output() {
        let n = 200;
        let step = first_order(0.8, n);
        let env = suffix_envelope(&step);
        for duration in [0.0, 1.0, 3.5, 12.0, 40.0] {
            let t = Trajectory {
                profile: Profile::BangBang,
                distance: 2.0,
                duration,
            };
            let taps = Taps::of(&t);
            let yd = t.samples(n);
            let y: Vec<f64> = (0..n)
                .map(|k| {
                    (0..=k)
                        .map(|i| (yd[i] - if i == 0 { 0.0 } else { yd[i - 1] }) * step[k - i])
                        .sum()
                })
                .collect();
            let direct = settle_time(&y, 2.0, 0.01, 0);
            let fast = settle_by_convolution(&step, &env, 1e-15, &taps, 0.01, &horizon(n));
            assert_eq!(fast, Some(direct), "Tm = {duration}");
        }
    }

    #[test]
    fn the_shortcut_declines_when_its_rounding_could_change_the_answer() {
        let n = 100;
        let step = first_order(0.7, n);
        let env = suffix_envelope(&step);
        let step_yd = Trajectory {
            profile: Profile::BangBang,
            distance: 1.0,
            duration: 0.0,
        };
        let taps = Taps::of(&step_yd);
        // Rounding comparable to the band: no answer.
        assert_eq!(
            settle_by_convolution(&step, &env, 1e-3, &taps, 0.05, &horizon(n)),
            None
        );
        // A band whose edge (widened by BAND_EDGE_TOL) falls on y(6) = 1 − 0.7⁵ to within
        // the rounding: no answer either.
        let band = 0.7_f64.powi(5) / (1.0 + BAND_EDGE_TOL);
        assert_eq!(
            settle_by_convolution(&step, &env, 1e-12, &taps, band, &horizon(n)),
            None
        );
        // Away from the edge the same rounding is harmless.
        assert_eq!(
            settle_by_convolution(&step, &env, 1e-12, &taps, band * 1.01, &horizon(n)),
            Some(SettleTime::Settled(6))
        );
    }

    #[test]
    fn non_finite_inputs_make_the_rounding_infinite() {
        let inputs = StepInputs {
            r: [vec![1.0], vec![1.0]],
            u_ff: [vec![f64::NAN], vec![0.0]],
            peak: [f64::INFINITY, 1.0],
        };
        assert!(inputs.rounding(0, &[0.0]).is_infinite());
        assert!(inputs.rounding(1, &[f64::NAN]).is_infinite());
        assert!(inputs.rounding(1, &[2.0]) < 1e-12);
    }
}
