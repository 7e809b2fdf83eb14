//! Peak `|u|` by convolution: the plant input of every trajectory from one simulated
//! plant input of a unit step, as the settle scan gets `y` from one step response
//! ([`super`]), and the envelopes that bound what lies past the samples scanned.

use super::{LANES, Taps, conv_lanes, dot};

/// `E(m) = max_{m' ≥ m} |x(m') − x(last)|`: how far a signal still moves from where the
/// horizon leaves it.
pub fn suffix_envelope_about_last_into(x: &[f64], e: &mut Vec<f64>) {
    e.clear();
    e.resize(x.len(), 0.0);
    let last = x.last().copied().unwrap_or(0.0);
    let mut m = 0.0_f64;
    for (k, v) in x.iter().enumerate().rev() {
        m = m.max((v - last).abs());
        e[k] = m;
    }
}

/// `E(m) = max(max_{m' ≥ m} |x(m') − about|, floor)`: the envelope of a signal about its
/// final value when the samples past its end are known only to stay within `floor` of it.
pub fn suffix_envelope_about_into(x: &[f64], about: f64, floor: f64, e: &mut Vec<f64>) {
    e.clear();
    e.resize(x.len(), 0.0);
    let mut m = floor;
    for (k, v) in x.iter().enumerate().rev() {
        m = m.max((v - about).abs());
        e[k] = m;
    }
}

/// The peak `|u|` over the horizon of a trajectory (its [`Taps`]) from the plant input
/// `unit` of a unit-step `yd` and its envelope ([`suffix_envelope_about_last_into`]).
///
/// `u(k) = Σᵢ Δyd(i) U(k − i)`; past the move `|u(k)| ≤ |U(last) Σ Δyd| + Σᵢ |Δyd(i)|
/// E(k − i)`, non-increasing in `k`, so the scan stops where that bound falls to the peak
/// found so far: the result is the maximum over every sample of the horizon. Infinite
/// when a sample is not finite.
pub fn peak_by_convolution(unit: &[f64], envelope: &[f64], taps: &Taps) -> f64 {
    let final_value = unit.last().copied().unwrap_or(0.0);
    super::SIMD
        .dispatch(PeakScan {
            unit,
            envelope,
            taps,
            final_value,
            must_prove: false,
        })
        .unwrap_or(f64::INFINITY)
}

/// [`peak_by_convolution`] of a plant input simulated over a short horizon whose tail
/// is known only by its bound: `envelope` is `max_{m' ≥ m} |U(m') − final|` with the
/// bound on the samples past the horizon in it
/// ([`suffix_envelope_about_into`]), `final` is `U(∞)`. The peak over every sample,
/// simulated or not; `None` when the horizon ends before the bound proves it.
pub fn peak_by_convolution_past(
    unit: &[f64],
    envelope: &[f64],
    taps: &Taps,
    final_value: f64,
) -> Option<f64> {
    super::SIMD.dispatch(PeakScan {
        unit,
        envelope,
        taps,
        final_value,
        must_prove: true,
    })
}

/// The peak scan of one trajectory: dispatched ([`super::SIMD`]), it is compiled,
/// inlined, for each instruction set the dispatch chooses among (the tests compare
/// them).
pub(super) struct PeakScan<'a> {
    pub(super) unit: &'a [f64],
    pub(super) envelope: &'a [f64],
    pub(super) taps: &'a Taps,
    /// `U(∞)`.
    pub(super) final_value: f64,
    /// The horizon is short: the peak must be proven within it.
    pub(super) must_prove: bool,
}

impl pulp::WithSimd for PeakScan<'_> {
    type Output = Option<f64>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) -> Option<f64> {
        peak_scan(self)
    }
}

#[inline(always)]
fn peak_scan(
    PeakScan {
        unit,
        envelope,
        taps,
        final_value,
        must_prove,
    }: PeakScan<'_>,
) -> Option<f64> {
    let n = unit.len().min(envelope.len());
    if n == 0 {
        return (!must_prove).then_some(0.0);
    }
    let full = taps.rev.len() - 1;
    let len = full.min(n - 1);
    let rev = &taps.rev[full - len..];
    let abs_rev = &taps.abs_rev[full - len..];
    let moved = if len == full {
        taps.moved
    } else {
        rev.iter().sum::<f64>()
    };
    let at_rest = (final_value * moved).abs();
    // The move and the samples after it up to a whole number of lanes, where the peak
    // is, in one block (never shorter than the move: len < n).
    let block = (len + 1).next_multiple_of(LANES).min(n);
    let mut peak = block_peak(rev, unit, block);
    if !peak.is_finite() {
        return Some(f64::INFINITY);
    }
    for k in block..n {
        // B(k) = |U(∞) Σ Δyd| + Σ |Δyd(i)| E(k − i) ≥ |u(m)| for every m ≥ k ≥ len.
        if at_rest + dot(abs_rev, &envelope[k - len..=k]) <= peak {
            return Some(peak);
        }
        let v = dot(rev, &unit[k - len..=k]).abs();
        if !v.is_finite() {
            return Some(f64::INFINITY);
        }
        peak = peak.max(v);
    }
    // A short horizon needs the proof; the rule's horizon is the whole seek.
    (!must_prove).then_some(peak)
}

/// `max_{k < block} |u(k)|`, `u(k) = Σᵢ Δyd(i) U(k − i)` (`rev` holds `Δyd` reversed),
/// from [`block_outputs`]. NaN or infinite when a sample is.
#[inline(always)]
fn block_peak(rev: &[f64], unit: &[f64], block: usize) -> f64 {
    // Each lane keeps its own maximum (one running maximum would chain every output on
    // the one before it), and `v · 0` is NaN exactly when `v` is not finite.
    let mut peak = [0.0_f64; LANES];
    let mut poison = [0.0_f64; LANES];
    block_outputs(rev, unit, block, |_, u| {
        for ((m, p), v) in peak.iter_mut().zip(&mut poison).zip(u) {
            let a = v.abs();
            if a > *m {
                *m = a;
            }
            *p += v * 0.0;
        }
    });
    if poison.iter().any(|p| p.is_nan()) {
        return f64::INFINITY;
    }
    peak.iter().fold(0.0_f64, |m, &v| m.max(v))
}

/// The outputs `u(k) = Σᵢ Δyd(i) U(k − i)`, `k < block` (`rev` holds `Δyd` reversed,
/// `block ≤ unit.len()`), handed to `take` [`LANES`] at a time with their first `k`
/// (the last lanes of the last call past `block` cut off): each output summed over
/// every increment in registers (`U` zero-padded in front, so every lane runs the same
/// loop; nothing is stored between increments, which a sliding store-and-reload would
/// stall on).
#[inline(always)]
fn block_outputs(rev: &[f64], unit: &[f64], block: usize, mut take: impl FnMut(usize, &[f64])) {
    let len = rev.len() - 1;
    let chunks = block.div_ceil(LANES);
    // padded[len + m] = U(m) for m < block, zero before and after.
    let size = len + chunks * LANES;
    let mut stack = [0.0_f64; 128];
    let mut heap = Vec::new();
    let padded: &mut [f64] = if size <= stack.len() {
        &mut stack[..size]
    } else {
        heap.resize(size, 0.0);
        &mut heap
    };
    padded[len..len + block].copy_from_slice(&unit[..block]);
    for c in 0..chunks {
        let k0 = c * LANES;
        // For j + k0 + LANES ≤ len every lane reads the zeros in front.
        let first = (len + 1).saturating_sub(k0 + LANES);
        let u = conv_lanes(&rev[first..], &padded[k0 + first..]);
        let valid = (block - k0).min(LANES);
        take(k0, &u[..valid]);
    }
}

/// The samples `k < peak_block(taps, n)` that a peak scan of `taps` over a signal of
/// `n` samples computes before it turns to its tail bound; 0 when the trajectory is
/// longer than the signal (the scan then uses the increments the signal sees).
pub fn peak_block(taps: &Taps, n: usize) -> usize {
    let len = taps.last_index();
    if len >= n {
        return 0;
    }
    (len + 1).next_multiple_of(LANES).min(n)
}

/// The trajectory's `u(k) = Σᵢ Δyd(i) x(k − i)` for `k < end` (`x` zero before its
/// start, `end ≤ x.len()`, the trajectory no longer than `x`): at `k` below the
/// [`peak_block`], each output summed as the peak scan sums it, so the same bits.
pub fn convolved_block(taps: &Taps, x: &[f64], end: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(end);
    if end > 0 {
        block_outputs(&taps.rev, x, end, |_, u| out.extend_from_slice(u));
    }
    out
}

/// The peak scan's tail bound at `k` (`L ≤ k < envelope.len()`, the trajectory no
/// longer than the signal): `|U(∞) Σ Δyd| + Σᵢ |Δyd(i)| E(k − i)`, at least `|u(m)|`
/// for every `m ≥ k`, with `envelope` and `final_value` as [`peak_by_convolution_past`]
/// takes them (or [`peak_by_convolution`]: then for every `m ≥ k` in the horizon).
pub fn peak_tail_bound(taps: &Taps, envelope: &[f64], final_value: f64, k: usize) -> f64 {
    let len = taps.last_index();
    (final_value * taps.moved).abs() + dot(&taps.abs_rev, &envelope[k - len..=k])
}
