//! Desired output trajectories `yd` for a move of distance `D`.
//!
//! The paper's profile is bang-bang in acceleration: `+a` for `Tm/2`, then `−a` for
//! `Tm/2`, `a = 4D/Tm²`, sampled at `k·T` from the seek start; `yd = D` after `Tm`.
//! A minimum-jerk profile (`D(10s³ − 15s⁴ + 6s⁵)`) is offered as an option.

/// The shape of the move.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Profile {
    /// Constant acceleration `+a` then `−a` (the paper's).
    #[default]
    BangBang,
    /// The minimum-jerk polynomial `10s³ − 15s⁴ + 6s⁵` (zero velocity and acceleration at
    /// both ends).
    MinimumJerk,
}

impl Profile {
    /// Display name.
    pub fn name(self) -> &'static str {
        match self {
            Profile::BangBang => "bang-bang",
            Profile::MinimumJerk => "minimum-jerk",
        }
    }

    /// The normalized shape `f(s)`, `s = t/Tm`: 0 at `s ≤ 0`, 1 at `s ≥ 1`, monotone.
    pub fn shape(self, s: f64) -> f64 {
        if s <= 0.0 {
            return 0.0;
        }
        if s >= 1.0 {
            return 1.0;
        }
        match self {
            Profile::BangBang => {
                if s <= 0.5 {
                    2.0 * s * s
                } else {
                    let r = 1.0 - s;
                    1.0 - 2.0 * r * r
                }
            }
            Profile::MinimumJerk => s * s * s * (10.0 + s * (-15.0 + 6.0 * s)),
        }
    }

    /// The fraction `s*` of the duration at which the continuous profile enters the band
    /// `|f − 1| ≤ β` for good (it is monotone, so for the first time).
    ///
    /// Bang-bang: `1 − √(β/2)` for `β ≤ ½` (≈ 0.842 at ±5%), `√((1 − β)/2)` above.
    pub fn band_entry(self, beta: f64) -> f64 {
        match self {
            Profile::BangBang => {
                if beta <= 0.5 {
                    1.0 - (beta / 2.0).sqrt()
                } else {
                    ((1.0 - beta) / 2.0).sqrt()
                }
            }
            Profile::MinimumJerk => {
                // Solve f(s) = 1 − β by bisection (f is monotone on [0, 1]).
                let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if self.shape(mid) < 1.0 - beta {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                hi
            }
        }
    }

    /// The duration `Tm` whose continuous profile enters the band at `td` (DESIGN §1:
    /// `td` is the desired settle time; `Tm = td / s*`).
    pub fn duration_for_desired_settle(self, td: f64, beta: f64) -> f64 {
        td / self.band_entry(beta)
    }
}

/// One move: a profile, a distance and a duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trajectory {
    /// Shape.
    pub profile: Profile,
    /// Move distance `D`.
    pub distance: f64,
    /// Duration `Tm` in samples (need not be an integer).
    pub duration: f64,
}

impl Trajectory {
    /// `yd(k)` at sample `k`.
    pub fn at(&self, k: usize) -> f64 {
        if self.duration <= 0.0 {
            return if k == 0 { 0.0 } else { self.distance };
        }
        self.distance * self.profile.shape(k as f64 / self.duration)
    }

    /// The first sample index at which `yd = D` for good: `⌈Tm⌉`, and 1 for a pure step
    /// (`yd(0) = 0` always: the seek starts at rest).
    pub fn length(&self) -> usize {
        (self.duration.max(0.0).ceil() as usize).max(1)
    }

    /// Fill `yd` with samples `0 .. yd.len()`.
    pub fn sample_into(&self, yd: &mut [f64]) {
        for (k, v) in yd.iter_mut().enumerate() {
            *v = self.at(k);
        }
    }

    /// `n` samples of `yd`.
    pub fn samples(&self, n: usize) -> Vec<f64> {
        let mut v = vec![0.0; n];
        self.sample_into(&mut v);
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn bang_bang_shape() {
        let p = Profile::BangBang;
        assert_eq!(p.shape(0.0), 0.0);
        assert_eq!(p.shape(0.5), 0.5);
        assert_eq!(p.shape(1.0), 1.0);
        assert_eq!(p.shape(2.0), 1.0);
        // Continuity of slope at s = ½: both branches have f'(½) = 2.
        let h = 1e-7;
        assert_relative_eq!(
            (p.shape(0.5) - p.shape(0.5 - h)) / h,
            2.0,
            max_relative = 1e-6
        );
        assert_relative_eq!(
            (p.shape(0.5 + h) - p.shape(0.5)) / h,
            2.0,
            max_relative = 1e-6
        );
    }

    #[test]
    fn band_entry_at_five_percent() {
        let s = Profile::BangBang.band_entry(0.05);
        assert_relative_eq!(s, 1.0 - 0.025_f64.sqrt(), max_relative = 1e-15);
        assert_relative_eq!(Profile::BangBang.shape(s), 0.95, max_relative = 1e-14);
        // Above β = ½ the entry is on the accelerating branch.
        let s = Profile::BangBang.band_entry(0.7);
        assert_relative_eq!(Profile::BangBang.shape(s), 0.3, max_relative = 1e-14);
        let s = Profile::MinimumJerk.band_entry(0.05);
        assert_relative_eq!(Profile::MinimumJerk.shape(s), 0.95, max_relative = 1e-12);
    }

    #[test]
    fn sampled_trajectory() {
        let t = Trajectory {
            profile: Profile::BangBang,
            distance: 2.0,
            duration: 4.0 / Profile::BangBang.band_entry(0.05),
        };
        assert_eq!(t.length(), 5);
        let yd = t.samples(8);
        assert_eq!(yd[0], 0.0);
        assert_eq!(yd[5], 2.0);
        assert!(yd.windows(2).all(|w| w[1] >= w[0]));
        // At k = td·unit = 4 the sampled yd sits on the band edge (up to rounding).
        assert_relative_eq!(yd[4], 1.9, max_relative = 1e-14);
    }
}
