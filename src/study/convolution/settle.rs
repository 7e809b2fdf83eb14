//! The settle scan: a trajectory's settle time and band-edge flag from the step
//! response by convolution, walked back from where the tail bound proves every later
//! sample inside the band ([`super`] has the mathematics).

use super::{BOUND_MARGIN, LANES, SIMD, Taps, USABLE_FRACTION, conv_lanes, dot};
use crate::seek::{Horizon, SettleTime, settle_time::BAND_EDGE_TOL};

/// The settle time of a trajectory (its [`Taps`]) from the step response `step`, its
/// suffix envelope and the rounding estimate of `step` (see the module docs); `None`
/// where that rounding could change the answer, and the seek must be simulated.
///
/// `work` grows by the multiply-adds spent (the unit of [`crate::limits::WORK_BUDGET`]).
pub fn settle_by_convolution(
    step: &[f64],
    envelope: &[f64],
    rounding: f64,
    taps: &Taps,
    band: f64,
    horizon: &Horizon,
    work: &mut u64,
) -> Option<SettleTime> {
    settle_and_edge_by_convolution(step, envelope, rounding, taps, band, horizon, work)
        .map(|(s, _)| s)
}

/// [`settle_by_convolution`], and whether the settle time is decided at the band edge
/// ([`crate::seek::decided_at_band_edge`]: a band `1e-9` narrower settles later), found in
/// the same scan; `None` where rounding could change either answer.
pub fn settle_and_edge_by_convolution(
    step: &[f64],
    envelope: &[f64],
    rounding: f64,
    taps: &Taps,
    band: f64,
    horizon: &Horizon,
    work: &mut u64,
) -> Option<(SettleTime, bool)> {
    let ops = std::cell::Cell::new(0u64);
    let settle = SIMD.dispatch(Scan {
        step,
        envelope,
        rounding,
        taps,
        band,
        horizon,
        ops: &ops,
    });
    *work += ops.get();
    settle
}

/// The settle scan of one trajectory: dispatched ([`SIMD`]), it is compiled, inlined,
/// for each instruction set the dispatch chooses among (the tests compare them).
pub(super) struct Scan<'a> {
    pub(super) step: &'a [f64],
    pub(super) envelope: &'a [f64],
    pub(super) rounding: f64,
    pub(super) taps: &'a Taps,
    pub(super) band: f64,
    pub(super) horizon: &'a Horizon,
    /// The multiply-adds spent.
    pub(super) ops: &'a std::cell::Cell<u64>,
}

impl pulp::WithSimd for Scan<'_> {
    type Output = Option<(SettleTime, bool)>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) -> Self::Output {
        scan(self)
    }
}

#[inline(always)]
fn scan(
    Scan {
        step,
        envelope,
        rounding,
        taps,
        band,
        horizon,
        ops,
    }: Scan<'_>,
) -> Option<(SettleTime, bool)> {
    let n = step.len().min(horizon.samples).min(envelope.len());
    let target = taps.target;
    if n == 0 {
        return Some((SettleTime::NotSettled, false));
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
    // Tail bound B(k) = Σ |Δyd(i)| E(k − i), non-increasing in k for k ≥ len.
    let limit = half_width * (1.0 - BOUND_MARGIN) - slack;
    let start = proven_from(abs_rev, envelope, n, limit, ops);
    // Scan back for the last exit; a sample within the rounding of the edge could fall
    // either side of it, so the shortcut declines to call it. A sample inside the band
    // but outside one 1e-9 narrower makes the settle time a knife edge; past `start` the
    // tail bound keeps every sample inside the narrower band too (BOUND_MARGIN ≥
    // BAND_EDGE_TOL).
    let narrow = half_width * (1.0 - BAND_EDGE_TOL);
    let mut ts = 0;
    let mut knife = false;
    for k in (0..start).rev() {
        // y(k) = Σ_{i ≤ min(k, len)} Δyd(i) S(k − i).
        let e = (convolved_at(rev, step, k, ops) - target).abs();
        let off = e - edge;
        if off.is_nan() || off.abs() <= 2.0 * slack {
            return None;
        }
        if off > 0.0 {
            ts = k + 1;
            break;
        }
        let off_narrow = e - narrow;
        if off_narrow.abs() <= 2.0 * slack {
            return None;
        }
        knife |= off_narrow > 0.0;
    }
    Some(if ts >= n {
        (SettleTime::NotSettled, false)
    } else {
        (SettleTime::Settled(ts), knife)
    })
}

/// The smallest `k` in `[len, n)` from which the tail bound `B(k) = Σ |Δyd(i)| E(k − i)`
/// (`abs_rev` the reversed `|Δyd|`, `len + 1` of them; non-increasing in `k ≥ len`) is
/// at most `limit`, so that every sample from `k` on is inside the band; `n` where the
/// horizon holds no such `k`.
/// `Σ_{i ≤ min(k, len)} rev[len − i] x(k − i)`, `len = rev.len() − 1`: the convolution at
/// `k`, its multiply-adds counted in `ops`.
#[inline(always)]
fn convolved_at(rev: &[f64], x: &[f64], k: usize, ops: &std::cell::Cell<u64>) -> f64 {
    let len = rev.len() - 1;
    let m = k.min(len);
    ops.set(ops.get() + m as u64 + 1);
    dot(&rev[len - m..], &x[k - m..=k])
}

#[inline(always)]
pub(super) fn proven_from(
    abs_rev: &[f64],
    envelope: &[f64],
    n: usize,
    limit: f64,
    ops: &std::cell::Cell<u64>,
) -> usize {
    let len = abs_rev.len() - 1;
    // B(k) for k ≥ len.
    let bound = |k: usize| -> f64 { convolved_at(abs_rev, envelope, k, ops) };
    // The first few samples past the move, where the bound usually falls inside the
    // band, in one block.
    // (An `if`, not a closure: a closure is compiled apart from the dispatch's
    // instruction set unless it is inlined.)
    let first_lanes = if len + LANES <= n {
        ops.set(ops.get() + ((len + 1) * LANES) as u64);
        let b = conv_lanes(abs_rev, envelope);
        Some(b.iter().position(|&b| b <= limit))
    } else {
        None
    };
    if let Some(Some(w)) = first_lanes {
        len + w
    } else if bound(n - 1) > limit {
        n
    } else {
        // Smallest k in [len, n) with B(k) ≤ limit: gallop up from len (or from the
        // block's last lane: the bound is above the limit up to there), then bisect the
        // last bracket.
        let mut lo = if first_lanes.is_some() {
            len + LANES - 1
        } else {
            len
        };
        let mut step_size = 1;
        let mut hi = loop {
            let probe = (lo + step_size).min(n - 1);
            if bound(probe) <= limit || probe == n - 1 {
                break probe;
            }
            lo = probe;
            step_size *= 2;
        };
        if first_lanes.is_none() && bound(len) <= limit {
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
    }
}
