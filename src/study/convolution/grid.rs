//! Settle times between the samples from one step response on a grid of `M` points per
//! sample: the between-sample judge at about the cost of the samples' own scan.
//!
//! The head at `t = k + j/M` is the trajectory's increments convolved with phase `j` of
//! the step response, `S_j(k) = y_step(k + j/M)`. Scanning every phase as the samples are
//! costs `M` scans. Instead, each phase is split into the chord between two samples and
//! what departs from it,
//!
//! ```text
//! S_j(k) = S_0(k) + (j/M)·(S_0(k+1) − S_0(k)) + R_j(k),     Q(k) = max_j |R_j(k)|,
//! y_j(k) − D = chord of y_0(k) − D and y_0(k+1) − D  +  Σᵢ Δyd(i) R_j(k − i),
//! ```
//!
//! so `|y_j(k) − D| ≤ max(|y_0(k) − D|, |y_0(k+1) − D|) + Σᵢ |Δyd(i)| Q(k − i)`. One scan
//! walks back from where the tail bound on every phase (`E` the suffix maximum of
//! `|S_j − 1|` over all phases) proves the head inside the band: at each sample `y_0(k)`
//! and the departure bound are two dot products, and only where the bound reaches the
//! band are the `M − 1` other phases computed (the departure `Q` is second order in the
//! sample time: small wherever the response is smooth over a sample). The first grid point found outside, walking
//! back, is the last exit. Rounding is treated as in the samples' scan: a point within
//! twice the rounding of the edge makes the shortcut decline, and the seek is judged
//! directly.

use super::{BOUND_MARGIN, Taps, USABLE_FRACTION, dot, proven_from};
use crate::seek::{Horizon, PhaseTail, settle_time::BAND_EDGE_TOL};

/// Samples past the move the step response's tail bound may leave to walk before the
/// move's own modal sums ([`PhaseTail::after_move`]) are asked for a nearer start: below
/// it the walk is cheaper than the sums.
const WALK_BEFORE_MODAL: usize = 16;

/// A step response on `M` points per sample, arranged for the between-sample scan.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseGrid {
    /// `S_j(k)`, one vector per phase `j`.
    phases: Vec<Vec<f64>>,
    /// `max_{k' ≥ k} max_j |S_j(k') − 1|`.
    envelope: Vec<f64>,
    /// `Q(k) = max_j |S_j(k) − S_0(k) − (j/M)(S_0(k+1) − S_0(k))|` (infinite at the last
    /// sample, which has no next one).
    departure: Vec<f64>,
    /// `Some(b)` on a short horizon: every phase stays within `b` of 1 past the last
    /// sample ([`PhaseTail::bound`]); a scan must then prove the horizon's end inside
    /// the band, or decline.
    beyond: Option<f64>,
}

/// A settle time on the grid, in samples (`None`: not settled on the horizon), or
/// `None` outside: the shortcut declines (rounding could change the answer).
pub type GridSettle = Option<Option<f64>>;

/// The scan's refusal: a grid point within the rounding of the band edge.
struct Declined;

impl PhaseGrid {
    /// The grid step response `fine` (`M` points per sample, sample-major:
    /// `fine[k·M + j] = S_j(k)`), cut to whole samples.
    pub fn new(fine: &[f64], m: usize) -> Self {
        Self::with_beyond(fine, m, None)
    }

    /// [`PhaseGrid::new`] on a short horizon: past the last sample, every phase is known
    /// to stay within `beyond` of 1 (`None`: the horizon is the rule's, long enough by
    /// itself).
    pub fn with_beyond(fine: &[f64], m: usize, beyond: Option<f64>) -> Self {
        let m = m.max(1);
        let n = fine.len() / m;
        let phases = (0..m)
            .map(|j| (0..n).map(|k| fine[k * m + j]).collect())
            .collect();
        Self::of_phases(phases, beyond)
    }

    /// [`PhaseGrid::with_beyond`] from the step response already laid out phase by phase
    /// (`phases[j][k] = S_j(k)`, as [`crate::lti::Intersample::output_by_phase`] gives
    /// it), every phase as long as the first.
    pub fn of_phases(phases: Vec<Vec<f64>>, beyond: Option<f64>) -> Self {
        let m = phases.len().max(1);
        let n = phases.first().map_or(0, Vec::len);
        // max_j |S_j(k) − 1| and the departure from the chord, a phase at a time.
        let mut off = vec![0.0_f64; n];
        let mut departure = vec![0.0_f64; n];
        if let Some(s0) = phases.first() {
            for (j, p) in phases.iter().enumerate() {
                let frac = j as f64 / m as f64;
                for (o, s) in off.iter_mut().zip(&p[..n]) {
                    *o = o.max((s - 1.0).abs());
                }
                for (k, d) in departure.iter_mut().enumerate().take(n.saturating_sub(1)) {
                    let rise = s0[k + 1] - s0[k];
                    *d = d.max((p[k] - s0[k] - rise * frac).abs());
                }
            }
        }
        if let Some(last) = departure.last_mut() {
            *last = f64::INFINITY;
        }
        // Its suffix maximum, from the bound past the horizon.
        let mut envelope = off;
        let mut tail = beyond.unwrap_or(0.0);
        for e in envelope.iter_mut().rev() {
            tail = tail.max(*e);
            *e = tail;
        }
        Self {
            phases,
            envelope,
            departure,
            beyond,
        }
    }

    /// The bound past the last sample on a short horizon, `None` on the rule's.
    pub fn beyond(&self) -> Option<f64> {
        self.beyond
    }

    /// Points per sample.
    pub fn per_sample(&self) -> usize {
        self.phases.len()
    }

    /// Phase `j`: `S_j(k)` for every sample `k`.
    pub fn phase(&self, j: usize) -> &[f64] {
        &self.phases[j]
    }

    /// The settle time on the grid of the trajectory `taps`: one past the last grid point
    /// outside the band, in samples. `rounding` bounds the error of every `S_j(k)`; the
    /// grid's modal sum `tail`, where known, lets a long walk back start nearer the last
    /// exit; `work` grows by the multiply-adds spent.
    pub fn settle(
        &self,
        rounding: f64,
        taps: &Taps,
        band: f64,
        horizon: &Horizon,
        tail: Option<&PhaseTail>,
        work: &mut u64,
    ) -> GridSettle {
        let ops = std::cell::Cell::new(0u64);
        let settle = self.scan(rounding, taps, band, horizon, tail, &ops);
        *work += ops.get();
        settle.ok()
    }

    fn scan(
        &self,
        rounding: f64,
        taps: &Taps,
        band: f64,
        horizon: &Horizon,
        tail: Option<&PhaseTail>,
        ops: &std::cell::Cell<u64>,
    ) -> Result<Option<f64>, Declined> {
        let m = self.per_sample();
        let n = self.envelope.len().min(horizon.samples);
        let target = taps.target;
        if n == 0 {
            return Ok(None);
        }
        let slack = rounding * taps.variation;
        let half_width = band * target.abs();
        if slack.is_nan() || slack > USABLE_FRACTION * half_width {
            return Err(Declined);
        }
        let edge = half_width * (1.0 + BAND_EDGE_TOL);
        let full = taps.rev.len() - 1;
        let len = full.min(n - 1);
        let rev = &taps.rev[full - len..];
        let abs_rev = &taps.abs_rev[full - len..];
        let conv = |x: &[f64], w: &[f64], k: usize| -> f64 {
            let i = k.min(len);
            ops.set(ops.get() + i as u64 + 1);
            dot(&w[len - i..], &x[k - i..=k])
        };
        let limit = half_width * (1.0 - BOUND_MARGIN) - slack;
        let mut start = proven_from(abs_rev, &self.envelope, n, limit, ops);
        if let Some(tail) = tail
            && len == full
            && start > len + WALK_BEFORE_MODAL
        {
            // The move's own modal sums: every phase from `k` on within `limit`.
            let moved = tail.after_move(rev, target, limit);
            ops.set(ops.get() + 8 * (len as u64 + 8) * moved.modes() as u64);
            if let Some(k) = moved.first_below(limit, start - 1) {
                start = k;
            }
        }
        if start >= n && self.beyond.is_some() {
            // A short horizon whose end is not proven inside the band.
            return Err(Declined);
        }
        // Phase j at sample k is outside (Ok(true)), inside (Ok(false)), or too close to
        // the edge to call.
        let outside = |e: f64| -> Result<bool, Declined> {
            let off = e - edge;
            if off.is_nan() || off.abs() <= 2.0 * slack {
                Err(Declined)
            } else {
                Ok(off > 0.0)
            }
        };
        // |y_0(k + 1) − D|, carried back from the previous sample (none past the horizon).
        let mut later = (start < n).then(|| (conv(&self.phases[0], rev, start) - target).abs());
        for k in (0..start).rev() {
            let e0 = (conv(&self.phases[0], rev, k) - target).abs();
            let chord = later.map(|e1| e0.max(e1));
            later = Some(e0);
            // Every phase at sample k is within the departure bound of the chord; each
            // computed term is within the slack (the departure within three) of its
            // true value.
            let inside = |c: f64| c + conv(&self.departure, abs_rev, k) + 5.0 * slack < edge;
            if m == 1 || chord.is_some_and(inside) {
                if outside(e0)? {
                    return Ok(self.settled_after(k, 0, n));
                }
                continue;
            }
            for j in (1..m).rev() {
                let e = (conv(&self.phases[j], rev, k) - target).abs();
                if outside(e)? {
                    return Ok(self.settled_after(k, j, n));
                }
            }
            if outside(e0)? {
                return Ok(self.settled_after(k, 0, n));
            }
        }
        Ok(Some(0.0))
    }

    /// The settle time after the last exit at phase `j` of sample `k`: the next grid
    /// point, or none when the exit is at the horizon's last sample.
    fn settled_after(&self, k: usize, j: usize, n: usize) -> Option<f64> {
        let m = self.per_sample();
        (k + 1 < n).then(|| (k * m + j + 1) as f64 / m as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::horizon;
    use super::*;
    use crate::seek::{Profile, Trajectory};

    /// The step response of `s² + 2ζω s + ω²` (unit DC gain) at `t` samples: a lightly
    /// damped second order whose overshoot between the samples the samples miss.
    fn ringing(t: f64) -> f64 {
        let (w, z) = (1.3_f64, 0.15_f64);
        let wd = w * (1.0 - z * z).sqrt();
        1.0 - (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin())
    }

    /// The last grid point outside the band of the convolved output, by brute force.
    fn brute(fine: &[f64], m: usize, t: &Trajectory, band: f64) -> Option<f64> {
        let n = fine.len() / m;
        let yd = t.samples(n);
        let half = band * t.distance.abs() * (1.0 + BAND_EDGE_TOL);
        let mut last = None;
        for k in 0..n {
            for j in 0..m {
                let y: f64 = (0..=k)
                    .map(|i| {
                        let d = yd[i] - if i == 0 { 0.0 } else { yd[i - 1] };
                        d * fine[(k - i) * m + j]
                    })
                    .sum();
                if (y - t.distance).abs() > half {
                    last = Some((k, j));
                }
            }
        }
        match last {
            None => Some(0.0),
            Some((k, _)) if k + 1 >= n => None,
            Some((k, j)) => Some((k * m + j + 1) as f64 / m as f64),
        }
    }

    #[test]
    fn the_grid_scan_is_the_brute_force_last_exit() {
        let n = 120;
        let mut compared = 0;
        for m in [1, 2, 3, 10] {
            let fine: Vec<f64> = (0..n * m).map(|i| ringing(i as f64 / m as f64)).collect();
            let grid = PhaseGrid::new(&fine, m);
            for duration in [0.0, 1.0, 2.5, 4.0, 7.3, 12.0, 30.0] {
                for band in [0.01, 0.05, 0.2] {
                    let t = Trajectory {
                        profile: Profile::BANG_BANG,
                        distance: -2.0,
                        duration,
                    };
                    let got = grid.settle(1e-15, &Taps::of(&t), band, &horizon(n), None, &mut 0);
                    assert_eq!(
                        got,
                        Some(brute(&fine, m, &t, band)),
                        "M {m} Tm {duration} band {band}"
                    );
                    compared += 1;
                }
            }
        }
        assert_eq!(compared, 84);
    }

    #[test]
    fn the_envelope_and_departure_are_their_definitions_point_by_point() {
        let (n, m) = (50, 4);
        let fine: Vec<f64> = (0..n * m).map(|i| ringing(i as f64 / m as f64)).collect();
        for beyond in [None, Some(0.3)] {
            let grid = PhaseGrid::with_beyond(&fine, m, beyond);
            let s = |k: usize, j: usize| fine[k * m + j];
            for k in 0..n {
                // max over k' ≥ k and every phase of |S_j(k') − 1|, and the bound past.
                let env = (k..n)
                    .flat_map(|kk| (0..m).map(move |j| (kk, j)))
                    .fold(beyond.unwrap_or(0.0), |a, (kk, j)| {
                        a.max((s(kk, j) - 1.0).abs())
                    });
                assert_eq!(grid.envelope[k], env, "envelope at {k}");
                let dep = if k + 1 < n {
                    (0..m).fold(0.0_f64, |a, j| {
                        // Q(k) = max_j |S_j(k) − S_0(k) − (j/M)(S_0(k+1) − S_0(k))|.
                        let rise = s(k + 1, 0) - s(k, 0);
                        a.max((s(k, j) - s(k, 0) - rise * (j as f64 / m as f64)).abs())
                    })
                } else {
                    f64::INFINITY
                };
                assert_eq!(grid.departure[k], dep, "departure at {k}");
                assert!(
                    k + 1 == n || dep > 0.0,
                    "the ringing departs from its chords"
                );
            }
            let phases = (0..m).map(|j| grid.phase(j).to_vec()).collect();
            assert_eq!(PhaseGrid::of_phases(phases, beyond), grid);
        }
    }

    #[test]
    fn the_grid_scan_declines_near_the_edge_and_on_a_short_horizon_says_not_settled() {
        let m = 4;
        let fine: Vec<f64> = (0..40 * m).map(|i| ringing(i as f64 / m as f64)).collect();
        let grid = PhaseGrid::new(&fine, m);
        let t = Trajectory {
            profile: Profile::BANG_BANG,
            distance: 1.0,
            duration: 0.0,
        };
        // Too much rounding for the band.
        assert_eq!(
            grid.settle(1e-3, &Taps::of(&t), 0.05, &horizon(40), None, &mut 0),
            None
        );
        // A band whose edge is the largest error once risen: that grid point is reached
        // (nothing later is outside) and declined.
        let e = fine[2 * m..]
            .iter()
            .fold(0.0_f64, |a, s| a.max((s - 1.0).abs()));
        let band = e / (1.0 + BAND_EDGE_TOL);
        assert_eq!(
            grid.settle(1e-13, &Taps::of(&t), band, &horizon(40), None, &mut 0),
            None
        );
        // A horizon too short to settle on.
        assert_eq!(
            grid.settle(1e-15, &Taps::of(&t), 0.01, &horizon(6), None, &mut 0),
            Some(None)
        );
    }
}
