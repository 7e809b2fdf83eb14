//! Settle times from one step response: the sweep's shortcut, and the checks that say
//! when it cannot be trusted.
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
//! The result is the settle time DESIGN's horizon rule gives, sample for sample.
//!
//! The shortcut is only as good as `S`. A step `yd` is the harshest input the inverses
//! see (an inverse of a high-order strictly proper plant answers a step with impulses of
//! 10¹⁴ or more), so `S` carries rounding of order `ε · max(|r|, |u_ff|, |u|)`, which the
//! convolution multiplies by `Σ |Δyd|`. Where that a-priori estimate is not far below the
//! band, the rounding is measured instead: `S` is simulated again from inputs scaled by 3
//! (which rounds differently), and a multiple of the largest difference is used. Where the
//! estimate is still too large, or a sample lands within it of the band edge, the seek is
//! simulated directly: ill-conditioned benches are slower, never wrong.

#![allow(
    clippy::inline_always,
    reason = "the scans inline into the instruction-set dispatch (SIMD), or they are compiled for the baseline instruction set"
)]

mod grid;
mod peak;
mod settle;

pub use grid::{GridSettle, PhaseGrid};
use settle::proven_from;
pub use settle::{settle_and_edge_by_convolution, settle_by_convolution};

pub use peak::{
    convolved_block, peak_block, peak_by_convolution, peak_by_convolution_past, peak_tail_bound,
    suffix_envelope_about_into, suffix_envelope_about_last_into,
};

use super::CaseLoop;
use crate::inverse::{Arch, PerArch};
use crate::seek::Trajectory;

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

/// The feedforward inputs of a unit-step `yd`, PI then CLI: identical for every true
/// plant, so a sweep or a population computes them once.
#[derive(Debug, Clone, PartialEq)]
pub struct StepInputs {
    /// `r` per architecture.
    pub r: PerArch<Vec<f64>>,
    /// `u_ff` per architecture.
    pub u_ff: PerArch<Vec<f64>>,
    /// `max(|r|, |u_ff|)` per architecture.
    peak: PerArch<f64>,
}

impl StepInputs {
    /// The inputs `r`, `u_ff` of PI and CLI for `yd = 1(k)`.
    pub fn new(r: PerArch<Vec<f64>>, u_ff: PerArch<Vec<f64>>) -> Self {
        let peak = PerArch::from_fn(|a| max_abs(&r[a]).max(max_abs(&u_ff[a])));
        Self { r, u_ff, peak }
    }

    /// The rounding estimate of the step response of architecture `a` whose simulation
    /// drove the plant with `u`.
    pub(super) fn rounding(&self, a: Arch, u: &[f64]) -> f64 {
        let peak = self.peak[a].max(max_abs(u));
        if peak.is_finite() {
            STEP_ROUNDING_ULPS * f64::EPSILON * peak.max(1.0)
        } else {
            f64::INFINITY
        }
    }

    /// Samples.
    pub fn len(&self) -> usize {
        self.r.pi.len()
    }

    /// True for none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A simulated unit step response and the plant input that produced it.
pub(super) struct StepResponse<'a> {
    pub arch: Arch,
    pub s: &'a [f64],
    pub u: &'a [f64],
    /// A bound on `|S(m) − 1|` past the simulated samples (0 when the horizon is the
    /// rule's: every transient has decayed).
    pub beyond: f64,
}

/// True when the a-priori `rounding` leaves the shortcut worth trying on every trajectory.
pub(super) fn usable(rounding: f64, taps: &[Taps], band: f64) -> bool {
    taps.iter()
        .all(|t| rounding * t.variation <= USABLE_FRACTION * band * t.target.abs())
}

/// The rounding of the step response `step` of architecture `a`, measured: `S` again
/// from inputs scaled by 3, times [`MEASURED_SAFETY`] the largest difference (never
/// below a few ulps of `S`).
pub(super) fn measured_rounding(
    cl: &CaseLoop,
    inputs: &StepInputs,
    a: Arch,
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
    /// `Σ |Δyd|`: the gain from rounding in `S` to rounding in `y`, and from the tail
    /// of `S` to the tail of `y`.
    pub(super) variation: f64,
    /// `Σ Δyd`, summed as the reversed increments run.
    moved: f64,
    target: f64,
    pub(crate) trajectory: Trajectory,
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
#[inline(always)]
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

/// Outputs [`conv_lanes`] keeps in registers at a time.
const LANES: usize = 8;

/// The instruction sets of this processor, found once: the convolution kernels run
/// through its dispatch, compiled for the widest vectors the processor has (AVX2 on a
/// recent x86-64), while the binary still runs on any. The arithmetic is the same
/// multiply then add, in the same order, on every instruction set (no fused
/// multiply-add), so the results are identical bit for bit.
static SIMD: std::sync::LazyLock<pulp::Arch> = std::sync::LazyLock::new(pulp::Arch::new);

/// `out[w] = Σⱼ a[j] · x[j + w]` for the [`LANES`] `w`, summed in registers (`x` holds at
/// least `a.len() + LANES − 1` samples).
#[inline(always)]
fn conv_lanes(a: &[f64], x: &[f64]) -> [f64; LANES] {
    let mut acc = [0.0_f64; LANES];
    // Cut to length once, so that no tap checks its window's bounds.
    let x = &x[..a.len() + LANES - 1];
    for (j, r) in a.iter().enumerate() {
        let x = &x[j..j + LANES];
        for (o, v) in acc.iter_mut().zip(x) {
            *o += r * v;
        }
    }
    acc
}

impl Taps {
    /// `L = ⌈Tm⌉`: the last increment's index.
    pub fn last_index(&self) -> usize {
        self.rev.len() - 1
    }

    /// `Σ |Δyd|`.
    pub fn variation(&self) -> f64 {
        self.variation
    }

    /// `Σ Δyd`: the move.
    pub fn moved(&self) -> f64 {
        self.moved
    }

    /// The increments reversed: `rev[s] = Δyd(L − s)`.
    #[cfg(test)]
    pub(in crate::study) fn reversed(&self) -> &[f64] {
        &self.rev
    }

    /// The move distance.
    pub(super) fn target(&self) -> f64 {
        self.target
    }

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
            moved: rev.iter().sum(),
            rev,
            abs_rev,
            target: t.distance,
            trajectory: *t,
        }
    }
}
#[cfg(test)]
mod tests {
    use super::settle::Scan;
    use super::*;
    use crate::seek::{
        Horizon, Profile, SettleTime, Shape, settle_time::BAND_EDGE_TOL, settle_time::settle_time,
    };

    /// An uncapped horizon of `samples` (the grid scan's tests too).
    pub(super) fn horizon(samples: usize) -> Horizon {
        Horizon {
            samples,
            rho: 0.5,
            decay_samples: 10,
            capped: false,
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
                profile: Profile::BANG_BANG,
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
            let direct = settle_time(&y, 2.0, 0.01);
            let fast = settle_by_convolution(&step, &env, 1e-15, &taps, 0.01, &horizon(n), &mut 0);
            assert_eq!(fast, Some(direct), "Tm = {duration}");
        }
    }

    #[test]
    fn the_shortcut_declines_when_its_rounding_could_change_the_answer() {
        let n = 100;
        let step = first_order(0.7, n);
        let env = suffix_envelope(&step);
        let step_yd = Trajectory {
            profile: Profile::BANG_BANG,
            distance: 1.0,
            duration: 0.0,
        };
        let taps = Taps::of(&step_yd);
        // Rounding comparable to the band: no answer.
        assert_eq!(
            settle_by_convolution(&step, &env, 1e-3, &taps, 0.05, &horizon(n), &mut 0),
            None
        );
        // A band whose edge (widened by BAND_EDGE_TOL) falls on y(6) = 1 − 0.7⁵ to within
        // the rounding: no answer either.
        let band = 0.7_f64.powi(5) / (1.0 + BAND_EDGE_TOL);
        assert_eq!(
            settle_by_convolution(&step, &env, 1e-12, &taps, band, &horizon(n), &mut 0),
            None
        );
        // Away from the edge the same rounding is harmless.
        assert_eq!(
            settle_by_convolution(&step, &env, 1e-12, &taps, band * 1.01, &horizon(n), &mut 0),
            Some(SettleTime::Settled(6))
        );
    }

    #[test]
    fn the_peak_by_convolution_is_the_peak_of_the_convolved_signal() {
        // A plant input that overshoots, rings and settles at 0.4.
        let n = 300;
        let unit: Vec<f64> = (0..n)
            .map(|k| {
                let k = k as f64;
                0.4 + 2.0 * 0.93_f64.powf(k) * (0.7 * k).cos() - 1.6 * 0.5_f64.powf(k)
            })
            .collect();
        let mut env = Vec::new();
        suffix_envelope_about_last_into(&unit, &mut env);
        for duration in [0.0, 2.5, 9.0, 40.0, 400.0] {
            let t = Trajectory {
                profile: Profile::BANG_BANG,
                distance: -3.0,
                duration,
            };
            let yd = t.samples(n);
            let direct = (0..n)
                .map(|k| {
                    (0..=k)
                        .map(|i| (yd[i] - if i == 0 { 0.0 } else { yd[i - 1] }) * unit[k - i])
                        .sum::<f64>()
                        .abs()
                })
                .fold(0.0, f64::max);
            let fast = peak_by_convolution(&unit, &env, &Taps::of(&t));
            assert!(
                (fast - direct).abs() <= 1e-13 * direct,
                "Tm {duration}: {fast} vs {direct}"
            );
        }
    }

    /// Every instruction set the dispatch can choose among on this processor, scalar
    /// code first.
    fn instruction_sets() -> Vec<pulp::Arch> {
        #[allow(unused_mut, reason = "only x86-64 has more than the scalar set here")]
        let mut sets = vec![pulp::Arch::Scalar];
        #[cfg(target_arch = "x86_64")]
        {
            sets.extend(pulp::x86::V3::try_new().map(pulp::Arch::V3));
            sets.extend(pulp::x86::V4::try_new().map(pulp::Arch::V4));
        }
        sets
    }

    #[test]
    fn every_instruction_set_gives_the_same_bits() {
        // The kernels through every instruction set this processor has (on this
        // machine AVX2 and AVX-512) against plain scalar code: the same settle times,
        // flags and peaks, bit for bit, on responses that ring at several rates, four
        // shapes and moves from shorter than a sample to longer than the lanes, in
        // bands tight and wide.
        let sets = instruction_sets();
        let n = 400;
        let shapes = [
            Shape::BangBang,
            Shape::SCurve { jerk_fraction: 0.4 },
            Shape::MinimumJerk,
            Shape::Cycloid,
        ];
        let (mut compared, mut settled) = (0, 0);
        for (rho, w) in [(0.93_f64, 0.7), (0.8, 2.1), (0.97, 0.3), (0.5, 1.0)] {
            let step: Vec<f64> = (0..n)
                .map(|k| 1.0 - rho.powf(k as f64) * (w * k as f64).cos())
                .collect();
            let unit: Vec<f64> = (0..n)
                .map(|k| 0.4 + 3.0 * rho.powf(k as f64) * (w * k as f64 + 0.3).sin())
                .collect();
            let env = suffix_envelope(&step);
            let mut unit_env = Vec::new();
            suffix_envelope_about_last_into(&unit, &mut unit_env);
            for shape in shapes {
                for duration in [0.4, 1.0, 2.5, 4.75, 9.0, 13.3, 22.0, 40.0] {
                    let t = Trajectory {
                        profile: Profile::new(shape),
                        distance: -1.7,
                        duration,
                    };
                    let taps = Taps::of(&t);
                    for band in [0.2, 0.05, 0.01, 1e-3] {
                        let h = horizon(n);
                        let on = |arch: pulp::Arch| {
                            arch.dispatch(Scan {
                                step: &step,
                                envelope: &env,
                                rounding: 1e-12,
                                taps: &taps,
                                band,
                                horizon: &h,
                                ops: &std::cell::Cell::new(0),
                            })
                        };
                        let scalar = on(pulp::Arch::Scalar);
                        for &set in &sets[1..] {
                            assert_eq!(on(set), scalar, "{set:?}: {t:?} band {band}");
                        }
                        settled += usize::from(matches!(scalar, Some((SettleTime::Settled(_), _))));
                    }
                    let peak = |arch: pulp::Arch| {
                        arch.dispatch(peak::PeakScan {
                            unit: &unit,
                            envelope: &unit_env,
                            taps: &taps,
                            final_value: unit[n - 1],
                            must_prove: false,
                        })
                        .map(f64::to_bits)
                    };
                    for &set in &sets[1..] {
                        assert_eq!(peak(set), peak(pulp::Arch::Scalar), "{set:?}: {t:?}");
                    }
                    compared += 1;
                }
            }
        }
        assert_eq!(compared, 4 * 4 * 8);
        // Most scans decide (the rest decline, and declining is compared too).
        assert!(settled > compared * 4 / 2, "{settled} of {}", compared * 4);
    }

    #[test]
    fn a_plant_input_not_finite_within_the_move_makes_the_peak_infinite() {
        let t = Trajectory {
            profile: Profile::BANG_BANG,
            distance: 1.0,
            duration: 9.0,
        };
        let taps = Taps::of(&t);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            // In the first lanes, in the move's last block, and just past the move.
            for at in [0, 3, 9, 12] {
                let mut unit = vec![0.5; 60];
                unit[at] = bad;
                let mut env = Vec::new();
                suffix_envelope_about_last_into(&unit, &mut env);
                let peak = peak_by_convolution(&unit, &env, &taps);
                assert_eq!(peak, f64::INFINITY, "{bad} at {at}");
            }
        }
    }

    #[test]
    fn non_finite_inputs_make_the_rounding_infinite() {
        let inputs = StepInputs {
            r: PerArch::new(vec![1.0], vec![1.0]),
            u_ff: PerArch::new(vec![f64::NAN], vec![0.0]),
            peak: PerArch::new(f64::INFINITY, 1.0),
        };
        assert!(inputs.rounding(Arch::Pi, &[0.0]).is_infinite());
        assert!(inputs.rounding(Arch::Cli, &[f64::NAN]).is_infinite());
        assert!(inputs.rounding(Arch::Cli, &[2.0]) < 1e-12);
    }
}
