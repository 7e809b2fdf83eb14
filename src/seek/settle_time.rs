//! Settle time: from the seek start until `y` enters and stays inside the band.
//!
//! `ts` is the first sample `k` with `|y(j) − D| ≤ β|D|` for every `j ≥ k` up to the
//! horizon. A response still outside the band at the last sample is *not settled*, a value
//! of its own, never a number. Where the horizon cap cut the simulation short, a settle
//! index the tail bound beyond the cap cannot confirm is *unconfirmed* ([`super::tail`]):
//! it stays in the band as far as simulated, and nothing proves it stays after.

use std::fmt;

/// A settle time in samples, or "not settled".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SettleTime {
    /// Settled at this sample index (samples after the seek start).
    Settled(usize),
    /// In the band from this index to the end of a capped horizon, but the bound on the
    /// tail beyond the cap cannot confirm that it stays there.
    Unconfirmed(usize),
    /// Outside the band at the end of the horizon (or unstable).
    NotSettled,
}

impl SettleTime {
    /// The sample count, if settled (an unconfirmed settle is not a settle time).
    pub fn samples(self) -> Option<usize> {
        match self {
            SettleTime::Settled(k) => Some(k),
            SettleTime::Unconfirmed(_) | SettleTime::NotSettled => None,
        }
    }

    /// The index from which the response stays in the band as far as it was simulated
    /// (settled or unconfirmed).
    pub fn in_band_from(self) -> Option<usize> {
        match self {
            SettleTime::Settled(k) | SettleTime::Unconfirmed(k) => Some(k),
            SettleTime::NotSettled => None,
        }
    }

    /// The unconfirmed index, if that is what it is.
    pub fn unconfirmed(self) -> Option<usize> {
        match self {
            SettleTime::Unconfirmed(k) => Some(k),
            _ => None,
        }
    }

    /// Milliseconds at sample rate `fs` Hz.
    pub fn ms(self, fs: f64) -> Option<f64> {
        self.samples().map(|k| k as f64 * 1000.0 / fs)
    }

    /// Normalized units of `unit` samples (`ts·T / time_unit`).
    pub fn normalized(self, unit: f64) -> Option<f64> {
        self.samples().map(|k| k as f64 / unit)
    }

    /// True when settled.
    pub fn is_settled(self) -> bool {
        matches!(self, SettleTime::Settled(_))
    }
}

impl fmt::Display for SettleTime {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SettleTime::Settled(k) => write!(f, "{k}"),
            SettleTime::Unconfirmed(k) => write!(f, "unconfirmed ({k})"),
            SettleTime::NotSettled => f.write_str("not settled"),
        }
    }
}

/// Settle time judged on a grid of `per_sample` points per sample (`y[i]` at `t = i /
/// per_sample` samples): the time of the first grid point after the last one outside
/// `|y − target| ≤ half_width` (widened by [`BAND_EDGE_TOL`]), in samples; `None` when
/// the last point is outside (NaN counts as outside). At one point per sample it is
/// [`settle_time`]'s sample index.
pub fn settle_on_grid(y: &[f64], per_sample: usize, target: f64, half_width: f64) -> Option<f64> {
    let edge = half_width * (1.0 + BAND_EDGE_TOL);
    let outside = |v: &f64| (v - target).abs().is_nan() || (v - target).abs() > edge;
    match y.iter().rposition(outside) {
        None if y.is_empty() => None,
        None => Some(0.0),
        Some(i) if i + 1 < y.len() => Some((i + 1) as f64 / per_sample.max(1) as f64),
        Some(_) => None,
    }
}

/// Relative tolerance on the band edge.
///
/// A sample that sits on the edge in exact arithmetic (perfect tracking of a bang-bang `yd`
/// puts `y` exactly at `(1 − β)·D` whenever `td·unit` is a whole number of samples) must
/// not be decided by rounding: the edge counts as inside, widened by 1e-9 of the band
/// (far below any physical meaning, far above the simulation's rounding).
pub const BAND_EDGE_TOL: f64 = 1e-9;

/// True when `y` is inside the band `|y − D| ≤ β|D|` (the edge counts as inside, see
/// [`BAND_EDGE_TOL`]).
#[inline]
pub fn in_band(y: f64, target: f64, band: f64) -> bool {
    (y - target).abs() <= band * target.abs() * (1.0 + BAND_EDGE_TOL)
}

/// Settle time of `y` toward `target` in the band `β` (fraction of `|target|`), over the
/// samples given.
pub fn settle_time(y: &[f64], target: f64, band: f64) -> SettleTime {
    settle_with_edge(y, target, band * target.abs() * (1.0 + BAND_EDGE_TOL))
}

/// True when the settle time is decided at the band edge: a band `BAND_EDGE_TOL` wider
/// or narrower gives another settle index, so some sample sits on the edge (within 1e-9
/// of `β`) and the result is a knife edge, not a margin. Perfect tracking of a bang-bang
/// `yd` does this whenever `td·unit` is a whole number of samples.
pub fn decided_at_band_edge(y: &[f64], target: f64, band: f64) -> bool {
    let edge = band * target.abs();
    settle_with_edge(y, target, edge * (1.0 + BAND_EDGE_TOL))
        != settle_with_edge(y, target, edge * (1.0 - BAND_EDGE_TOL))
}

/// Settle time with the band's half width `edge` given outright.
fn settle_with_edge(y: &[f64], target: f64, edge: f64) -> SettleTime {
    let n = y.len();
    // Scan back from the end for the last sample outside the band.
    // NaN counts as outside: `(v − target).abs() <= edge` is false for it.
    let inside = |v: f64| (v - target).abs() <= edge;
    let k = match y.iter().rposition(|&v| !inside(v)) {
        Some(last_out) => last_out + 1,
        None => 0,
    };
    if n == 0 || k >= n {
        SettleTime::NotSettled
    } else {
        SettleTime::Settled(k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_judge_at_one_point_per_sample_is_settle_time() {
        let cases: [&[f64]; 6] = [
            &[0.0, 0.5, 0.97, 1.02, 0.99, 1.0],
            &[1.0, 1.0, 1.2],
            &[0.0, f64::NAN, 1.0, 1.0],
            &[1.0],
            &[],
            &[0.0, 1.06, 0.95, 1.0],
        ];
        for y in cases {
            assert_eq!(
                settle_on_grid(y, 1, 1.0, 0.05).map(|t| t as usize),
                settle_time(y, 1.0, 0.05).samples(),
                "{y:?}"
            );
        }
        // Four points per sample: out at t = 1.25, in from t = 1.5.
        let y = [0.0, 0.3, 0.6, 0.9, 0.98, 1.07, 1.01, 1.0, 1.0];
        assert_eq!(settle_on_grid(&y, 4, 1.0, 0.05), Some(1.5));
    }

    #[test]
    fn hand_built_edge_cases() {
        // Settles at k = 0: inside from the start.
        assert_eq!(
            settle_time(&[1.0, 1.0, 1.0], 1.0, 0.05),
            SettleTime::Settled(0)
        );
        // Leaves the band on the last sample: not settled.
        assert_eq!(
            settle_time(&[1.0, 1.0, 1.2], 1.0, 0.05),
            SettleTime::NotSettled
        );
        // Never enters.
        assert_eq!(
            settle_time(&[0.0, 0.5, 0.9], 1.0, 0.05),
            SettleTime::NotSettled
        );
        // Overshoots and comes back: the last exit counts.
        let y = [0.0, 0.6, 0.97, 1.08, 1.02, 0.99, 1.0];
        assert_eq!(settle_time(&y, 1.0, 0.05), SettleTime::Settled(4));
        // Band exactly touched counts as inside (0.95 and 1.05 are on the edge; they are
        // exact in binary for these operands: |0.75 − 1.0| = 0.25 = 0.25·1).
        let y = [0.0, 0.75, 1.25, 1.0];
        assert_eq!(settle_time(&y, 1.0, 0.25), SettleTime::Settled(1));
        // Negative moves use |D|.
        let y = [0.0, -0.5, -1.1, -0.98];
        assert_eq!(settle_time(&y, -1.0, 0.05), SettleTime::Settled(3));
        // Empty response.
        assert_eq!(settle_time(&[], 1.0, 0.05), SettleTime::NotSettled);
    }

    #[test]
    fn a_sample_on_the_band_edge_is_a_knife_edge() {
        // 0.75 sits exactly on the 25 % edge: inside by the rule, one sample later if the
        // band were a hair narrower.
        let y = [0.0, 0.75, 1.0, 1.0];
        assert!(decided_at_band_edge(&y, 1.0, 0.25));
        let y = [0.0, 0.7, 0.9, 1.0];
        assert!(!decided_at_band_edge(&y, 1.0, 0.25));
        // An edge sample before a clear exit decides nothing.
        let y = [0.75, 0.5, 1.0, 1.0];
        assert!(!decided_at_band_edge(&y, 1.0, 0.25));
    }

    #[test]
    fn units() {
        let t = SettleTime::Settled(9);
        assert_eq!(t.normalized(4.0), Some(2.25));
        assert_eq!(t.ms(15_000.0), Some(0.6));
        assert_eq!(SettleTime::NotSettled.ms(1.0), None);
        assert_eq!(SettleTime::NotSettled.to_string(), "not settled");
    }
}
