//! Step metrics of one seek beside its settle time, as MATLAB's `stepinfo` and
//! python-control's `step_info` report them for a sampled response, with the move's
//! target as the final value:
//!
//! - **rise time**: from the first sample at or past 10 % of the move to the first at or
//!   past 90 % (samples, no interpolation between them);
//! - **settling min / max**: the extremes of `y` from that 90 % sample on, each clamped by
//!   the target (a response that never dips below it has the target as its minimum);
//! - **overshoot**: how far the largest `y` (in the move's direction) goes past the
//!   target, % of the move, 0 when it does not;
//! - **undershoot**: how far `y` first goes the wrong way (these plants are
//!   nonminimum-phase), % of the move, 0 when it never does;
//! - **peak** and **peak time**: the largest `|y|` and the first sample that reaches it
//!   (to within [`PEAK_TIE`] of the move: a seek resting at its peak, as the closed-loop
//!   inverse's does on its own model, peaks where it arrives, not where rounding puts the
//!   last bit).
//!
//! Times count from the seek's start (`k = 0`, so the preview's wait is in the peak time
//! but cancels out of the rise time). The settle time itself is
//! [`super::settle_time()`]'s, on the bench's own band.

use serde::{Deserialize, Serialize};

/// Samples within this fraction of the move of the largest `|y|` count as its peak, so
/// that the peak time is the first of them (`stepinfo` takes the first exact maximum,
/// which on a response resting at its peak is wherever rounding put it).
pub const PEAK_TIE: f64 = 1e-9;

/// The step metrics of one seek (as the batch's JSON writes them: times in samples from
/// the seek's start, levels in output units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepInfo {
    /// Samples from 10 % to 90 % of the move; `None` when `y` never reaches 90 %.
    pub rise_samples: Option<usize>,
    /// The smallest `y` once it has risen (clamped by the target); `None` as above.
    pub settling_min: Option<f64>,
    /// The largest `y` once it has risen (clamped by the target); `None` as above.
    pub settling_max: Option<f64>,
    /// Overshoot, % of the move.
    pub overshoot_pct: f64,
    /// Undershoot (the wrong way first), % of the move.
    pub undershoot_pct: f64,
    /// Largest `|y|`.
    pub peak: f64,
    /// The first sample where `|y|` is largest.
    pub peak_samples: usize,
}

impl StepInfo {
    /// The metrics of `y` for a move to `target`; `None` for an empty `y`, a zero or
    /// non-finite target, or a sample that is not finite.
    pub fn of(y: &[f64], target: f64) -> Option<Self> {
        if y.is_empty() || target == 0.0 || !target.is_finite() || y.iter().any(|v| !v.is_finite())
        {
            return None;
        }
        let sign = target.signum();
        // Signed towards the move: `s(k) = sign · y(k)`, the target `|D|`.
        let reach = |fraction: f64| {
            y.iter()
                .position(|&v| sign * (v - fraction * target) >= 0.0)
        };
        let lower = reach(0.1);
        let upper = reach(0.9);
        let (rise_samples, settling_min, settling_max) = match (lower, upper) {
            (Some(lo), Some(hi)) => {
                let after = &y[hi..];
                let min = after.iter().copied().fold(target, f64::min);
                let max = after.iter().copied().fold(target, f64::max);
                (Some(hi - lo), Some(min), Some(max))
            }
            _ => (None, None, None),
        };
        let furthest = y
            .iter()
            .map(|&v| sign * v)
            .fold(f64::NEG_INFINITY, f64::max);
        let past = furthest - target.abs();
        let overshoot_pct = if past > 0.0 {
            100.0 * past / target.abs()
        } else {
            0.0
        };
        let wrong_way = y.iter().map(|&v| sign * v).fold(f64::INFINITY, f64::min);
        let undershoot_pct = if wrong_way < 0.0 {
            -100.0 * wrong_way / target.abs()
        } else {
            0.0
        };
        let peak = y.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        // A response resting at its peak (a FIR seek at the target) is there to
        // rounding from its first sample on: that sample, not rounding's choice.
        let tie = PEAK_TIE * target.abs();
        let peak_samples = y.iter().position(|v| v.abs() >= peak - tie).unwrap_or(0);
        Some(Self {
            rise_samples,
            settling_min,
            settling_max,
            overshoot_pct,
            undershoot_pct,
            peak,
            peak_samples,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// A response worked by hand: dips to −0.2, crosses 10 % at k = 3 and 90 % at k = 5,
    /// peaks at 1.3 (k = 6), then rings down to 0.95 and back.
    #[test]
    fn a_response_by_hand() {
        let y = [0.0, -0.2, -0.05, 0.3, 0.8, 1.1, 1.3, 0.95, 1.02, 1.0];
        let s = StepInfo::of(&y, 1.0).unwrap();
        assert_eq!(s.rise_samples, Some(2));
        assert_eq!(s.settling_min, Some(0.95));
        assert_eq!(s.settling_max, Some(1.3));
        assert_relative_eq!(s.overshoot_pct, 30.0, max_relative = 1e-14);
        assert_relative_eq!(s.undershoot_pct, 20.0, max_relative = 1e-14);
        assert_eq!((s.peak, s.peak_samples), (1.3, 6));
    }

    /// A move the other way is the mirror image: the same times and percentages, the
    /// settling extremes and the peak's sign as `y`'s.
    #[test]
    fn a_negative_move_mirrors() {
        let y = [0.0, -0.2, -0.05, 0.3, 0.8, 1.1, 1.3, 0.95, 1.02, 1.0];
        let up = StepInfo::of(&y, 1.0).unwrap();
        let mirrored: Vec<f64> = y.iter().map(|v| -2.5 * v).collect();
        let down = StepInfo::of(&mirrored, -2.5).unwrap();
        assert_eq!(down.rise_samples, up.rise_samples);
        assert_relative_eq!(down.overshoot_pct, up.overshoot_pct, max_relative = 1e-14);
        assert_relative_eq!(down.undershoot_pct, up.undershoot_pct, max_relative = 1e-14);
        assert_eq!(down.settling_min, Some(-2.5 * 1.3));
        assert_eq!(down.settling_max, Some(-2.5 * 0.95));
        assert_eq!((down.peak, down.peak_samples), (2.5 * 1.3, 6));
    }

    /// A monotone response: no overshoot, no undershoot, the target clamps the settling
    /// maximum; one that never reaches 90 % has no rise time.
    #[test]
    fn monotone_and_unfinished() {
        let y = [0.0, 0.5, 0.92, 0.99, 1.0];
        let s = StepInfo::of(&y, 1.0).unwrap();
        assert_eq!(s.rise_samples, Some(1));
        assert_eq!((s.overshoot_pct, s.undershoot_pct), (0.0, 0.0));
        assert_eq!((s.settling_min, s.settling_max), (Some(0.92), Some(1.0)));
        let slow = StepInfo::of(&[0.0, 0.2, 0.5], 1.0).unwrap();
        assert_eq!(
            (slow.rise_samples, slow.settling_min, slow.settling_max),
            (None, None, None)
        );
        assert!(StepInfo::of(&[], 1.0).is_none());
        assert!(StepInfo::of(&[0.0, f64::NAN], 1.0).is_none());
        assert!(StepInfo::of(&[0.0, 1.0], 0.0).is_none());
    }

    /// Resting at its peak, the response peaks where it arrives, whatever the rounding
    /// after that.
    #[test]
    fn a_flat_peak_is_where_it_arrives() {
        let y = [0.0, 0.4, 1.0, 1.0 + 1e-16, 1.0, 1.0 + 2e-16, 1.0];
        let s = StepInfo::of(&y, 1.0).unwrap();
        assert_eq!(s.peak_samples, 2);
        assert_eq!(s.peak, 1.0 + 2e-16);
    }
}
