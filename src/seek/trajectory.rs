//! Desired output trajectories `yd` for a move of distance `D`.
//!
//! The paper's profile is bang-bang in acceleration: `+a` for `Tm/2`, then `−a` for
//! `Tm/2`, `a = 4D/Tm²`, sampled at `k·T` from the seek start; `yd = D` after `Tm`.
//! Other shapes ([`super::shape`]) and input shapers ([`super::shaper`]) are options.
//! Every profile is evaluated in closed form at each sample: exact on the grid.

use super::{
    shape::{Shape, bisect, bisect_at_least},
    shaper::InputShaper,
};

/// The shape of a move and, optionally, the input shaper it is convolved with.
///
/// Unshaped, `yd(t) = D f(t/Tm)`; shaped, `yd(t) = D Σⱼ Aⱼ f((t − tⱼ)/Tm)`, so the move
/// lasts `Tm` plus the shaper's length, and `td` (where the continuous profile enters the
/// band for good) counts both.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Profile {
    /// The normalized shape.
    pub shape: Shape,
    /// The shaper it is convolved with, if any.
    pub shaper: Option<InputShaper>,
}

impl Profile {
    /// The paper's bang-bang profile, unshaped.
    pub const BANG_BANG: Profile = Profile {
        shape: Shape::BangBang,
        shaper: None,
    };

    /// An unshaped profile.
    pub fn new(shape: Shape) -> Self {
        Self {
            shape,
            shaper: None,
        }
    }

    /// `shape` convolved with `shaper`.
    pub fn shaped(shape: Shape, shaper: InputShaper) -> Self {
        Self {
            shape,
            shaper: Some(shaper),
        }
    }

    /// Name as printed: `bang-bang`, `s-curve 0.5`, `bang-bang * ZV 5000 Hz ζ 0.1`.
    pub fn name(&self) -> String {
        match &self.shaper {
            Some(s) => format!("{} * {}", self.shape.name(), s.name()),
            None => self.shape.name(),
        }
    }

    /// The name and shorter forms of it, longest first, for a column too narrow for the
    /// name: without the shaper's damping (`bang-bang * ZV 5000 Hz`), then abbreviated
    /// (`bb*ZV 5k`). Every form keeps what tells a design space's profiles apart: the
    /// shape's parameter, the shaper's kind and frequency.
    pub fn names(&self) -> [String; 3] {
        let short_shape = match self.shape {
            Shape::BangBang => "bb".to_string(),
            Shape::SCurve { jerk_fraction } => {
                format!("sc {}", crate::error::Short(jerk_fraction))
            }
            Shape::MinimumJerk => "min-jerk".to_string(),
            Shape::Cycloid => "cycloid".to_string(),
        };
        match &self.shaper {
            Some(s) => [
                self.name(),
                format!(
                    "{} * {} {} Hz",
                    self.shape.name(),
                    s.kind().name(),
                    crate::error::Short(s.hz())
                ),
                format!(
                    "{short_shape}*{} {}k",
                    s.kind().name(),
                    crate::error::Short(s.hz() / 1000.0)
                ),
            ],
            None => [self.name(), self.name(), short_shape],
        }
    }

    /// The family a design varies the parameter of: the shape's family, and the shaper's
    /// kind (`s-curve`, `bang-bang * ZV`).
    pub fn family(&self) -> String {
        match &self.shaper {
            Some(s) => format!("{} * {}", self.shape.family(), s.kind().name()),
            None => self.shape.family().to_string(),
        }
    }

    /// The normalized profile (0 to 1) at time `t` samples for a shape lasting `tm`
    /// samples (`tm ≤ 0`: a step at each impulse).
    pub fn at(&self, t: f64, tm: f64) -> f64 {
        let base = |t: f64| {
            if tm > 0.0 {
                self.shape.at(t / tm)
            } else if t > 0.0 {
                1.0
            } else {
                0.0
            }
        };
        match &self.shaper {
            None => base(t),
            // At rest on the target once the last copy has arrived (the amplitudes sum
            // to 1 only up to rounding).
            Some(_) if t >= self.length(tm) => 1.0,
            Some(s) => s.impulses().iter().map(|&(tj, a)| a * base(t - tj)).sum(),
        }
    }

    /// How long the move lasts, samples: `tm` plus the shaper's length.
    pub fn length(&self, tm: f64) -> f64 {
        tm.max(0.0) + self.shaper.as_ref().map_or(0.0, InputShaper::length)
    }

    /// When the continuous profile lasting `tm` enters the band `|f − 1| ≤ β` for good,
    /// samples (it is non-decreasing: the shapers' impulses are positive).
    pub fn band_entry_time(&self, tm: f64, beta: f64) -> f64 {
        match &self.shaper {
            None => tm.max(0.0) * self.shape.band_entry(beta),
            Some(_) => bisect(|t| self.at(t, tm) >= 1.0 - beta, 0.0, self.length(tm)),
        }
    }

    /// Whether [`Profile::band_entry_time`]`(tm, beta) ≥ t`, without bisecting further
    /// than it takes to tell.
    fn band_entry_at_least(&self, tm: f64, beta: f64, t: f64) -> bool {
        match &self.shaper {
            None => self.band_entry_time(tm, beta) >= t,
            Some(_) => bisect_at_least(|s| self.at(s, tm) >= 1.0 - beta, 0.0, self.length(tm), t),
        }
    }

    /// The shortest desired settle time the profile can give, samples: its entry into
    /// the band as `Tm → 0` (0 unshaped; a shaped step enters at one of its impulses).
    pub fn shortest_desired_settle(&self, beta: f64) -> f64 {
        let Some(s) = &self.shaper else {
            return 0.0;
        };
        let mut sum = 0.0;
        for &(t, a) in s.impulses() {
            sum += a;
            if sum >= 1.0 - beta {
                return t;
            }
        }
        s.length()
    }

    /// The duration `Tm` (samples) whose continuous profile enters the band at `td`
    /// samples (DESIGN §1: `td` is the desired settle time; unshaped `Tm = td / s*`);
    /// NaN below [`Profile::shortest_desired_settle`].
    pub fn duration_for_desired_settle(&self, td: f64, beta: f64) -> f64 {
        let entry = self.shape.band_entry(beta);
        if self.shaper.is_none() {
            return td / entry;
        }
        if td.is_nan() || td < self.shortest_desired_settle(beta) {
            return f64::NAN;
        }
        // The entry time grows with Tm, from the shaped step's to at most Tm s* + length.
        bisect(|tm| self.band_entry_at_least(tm, beta, td), 0.0, td / entry)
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
        self.distance * self.profile.at(k as f64, self.duration)
    }

    /// The first sample index at which `yd = D` for good: `⌈Tm + shaper length⌉`, and 1
    /// for a pure step (`yd(0) = 0` always: the seek starts at rest).
    pub fn length(&self) -> usize {
        (self.profile.length(self.duration).ceil() as usize).max(1)
    }

    /// `Δyd(i) = yd(i) − yd(i − 1)` for `i = 0 ..= length` (`yd(−1) = 0`): every step of
    /// the move, after which `yd` stays at `D`.
    pub fn increments(&self) -> Vec<f64> {
        differences(&self.samples(self.length() + 1))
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

/// What the sweep values mean.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum SweepOf {
    /// The desired settle time `td`: when the continuous `yd` enters the band for good.
    #[default]
    DesiredSettle,
    /// The trajectory's duration `Tm` directly.
    Duration,
}

impl SweepOf {
    /// Name as printed in every output.
    pub fn name(self) -> &'static str {
        match self {
            SweepOf::DesiredSettle => "desired settle time td",
            SweepOf::Duration => "trajectory duration Tm",
        }
    }

    /// Column key.
    pub fn key(self) -> &'static str {
        match self {
            SweepOf::DesiredSettle => "td",
            SweepOf::Duration => "tm",
        }
    }

    /// The trajectory duration in samples of a sweep value `v` of this kind (`unit`
    /// samples per normalized time unit; a desired settle time is solved for `profile`
    /// and band `band`).
    pub fn duration(self, v: f64, unit: f64, profile: Profile, band: f64) -> f64 {
        match self {
            SweepOf::DesiredSettle => profile.duration_for_desired_settle(v * unit, band),
            SweepOf::Duration => v * unit,
        }
    }
}

/// `x(k) − x(k − 1)` for every `k`, from rest (`x(−1) = 0`): a signal's increments, or
/// of a unit-step response, its impulse response.
pub fn differences(x: &[f64]) -> Vec<f64> {
    let mut prev = 0.0;
    x.iter()
        .map(|&v| {
            let d = v - prev;
            prev = v;
            d
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seek::shaper::ShaperKind;
    use approx::assert_relative_eq;

    /// Each shorter name is no longer than the one before it, the first is the name, and
    /// the shortest still tells apart the profiles of a design space: shapes, their
    /// parameter, shaper kinds and frequencies.
    #[test]
    fn shorter_names_keep_the_profiles_apart() {
        let mut profiles = vec![
            Profile::new(Shape::BangBang),
            Profile::new(Shape::MinimumJerk),
            Profile::new(Shape::Cycloid),
            Profile::new(Shape::SCurve { jerk_fraction: 0.5 }),
            Profile::new(Shape::SCurve {
                jerk_fraction: 0.25,
            }),
        ];
        for kind in [ShaperKind::Zv, ShaperKind::Zvd, ShaperKind::Ei] {
            for hz in [4500.0, 5000.0] {
                let s = InputShaper::new(kind, hz, 0.1, 30_000.0).unwrap();
                profiles.push(Profile::shaped(Shape::BangBang, s));
            }
        }
        let mut shortest = std::collections::HashSet::new();
        for p in &profiles {
            let n = p.names();
            assert_eq!(n[0], p.name());
            assert!(
                n.windows(2)
                    .all(|w| w[1].chars().count() <= w[0].chars().count())
            );
            assert!(shortest.insert(n[2].clone()), "{} is not unique", n[2]);
            assert!(n[2].chars().count() <= 11, "{}", n[2]);
        }
        let zv = &profiles[5].names();
        assert_eq!(zv[1], "bang-bang * ZV 4500 Hz");
        assert_eq!(zv[2], "bb*ZV 4.5k");
    }

    #[test]
    fn sampled_trajectory() {
        let t = Trajectory {
            profile: Profile::BANG_BANG,
            distance: 2.0,
            duration: Profile::BANG_BANG.duration_for_desired_settle(4.0, 0.05),
        };
        assert_eq!(t.length(), 5);
        let yd = t.samples(8);
        assert_eq!(yd[0], 0.0);
        assert_eq!(yd[5], 2.0);
        assert!(yd.windows(2).all(|w| w[1] >= w[0]));
        // At k = td·unit = 4 the sampled yd sits on the band edge (up to rounding).
        assert_relative_eq!(yd[4], 1.9, max_relative = 1e-14);
        // A pure step.
        let step = Trajectory { duration: 0.0, ..t };
        assert_eq!(step.samples(3), vec![0.0, 2.0, 2.0]);
    }

    #[test]
    fn a_shaped_profile_is_the_sum_of_its_shifted_copies_on_the_grid() {
        let shaper = InputShaper::new(ShaperKind::Zvd, 3500.0, 0.04, 15_000.0).unwrap();
        let p = Profile::shaped(Shape::Cycloid, shaper);
        let tm = 7.3;
        let t = Trajectory {
            profile: p,
            distance: -1.5,
            duration: tm,
        };
        assert_eq!(t.length(), (tm + shaper.length()).ceil() as usize);
        for k in 0..t.length() {
            let direct: f64 = shaper
                .impulses()
                .iter()
                .map(|&(tj, a)| a * Shape::Cycloid.at((k as f64 - tj) / tm))
                .sum();
            assert_eq!(t.at(k), -1.5 * direct, "k = {k}");
        }
        // At rest on the target once the last copy has arrived, exactly.
        assert_eq!(t.at(t.length()), -1.5);
        assert_eq!(t.at(t.length() + 7), -1.5);
    }

    #[test]
    fn td_counts_the_shaper() {
        let beta = 0.05;
        let zv = InputShaper::new(ShaperKind::Zv, 5000.0, 0.1, 15_000.0).unwrap();
        let p = Profile::shaped(Shape::BangBang, zv);
        // ZV's second impulse is below 95 %: the shaped step enters at Td/2.
        assert_relative_eq!(
            p.shortest_desired_settle(beta),
            zv.length(),
            max_relative = 1e-15
        );
        assert!(
            p.duration_for_desired_settle(0.9 * zv.length(), beta)
                .is_nan()
        );
        for td in [zv.length(), 4.0, 12.5, 40.0] {
            let tm = p.duration_for_desired_settle(td, beta);
            assert!(tm >= 0.0, "{td}");
            assert_relative_eq!(p.band_entry_time(tm, beta), td, max_relative = 1e-12);
            // Entering the band for good: 1e-9 earlier it is still outside.
            assert!(p.at(td * (1.0 - 1e-9), tm) < 1.0 - beta);
            // Unshaped, the same td takes a longer Tm: the shaper spends part of it.
            assert!(Profile::BANG_BANG.duration_for_desired_settle(td, beta) > tm - 1e-12);
        }
        // Unshaped, the entry is Tm s*.
        let sc = Profile::new(Shape::SCurve { jerk_fraction: 0.5 });
        let tm = sc.duration_for_desired_settle(10.0, beta);
        assert_relative_eq!(sc.band_entry_time(tm, beta), 10.0, max_relative = 1e-14);
        assert_relative_eq!(sc.at(10.0, tm), 1.0 - beta, max_relative = 1e-13);
    }

    /// The early-deciding comparison the duration's bisection uses gives the answer of
    /// the whole inner bisection, at and around the entry time itself.
    #[test]
    fn entry_comparison_is_the_bisection() {
        let beta = 0.05;
        for kind in [ShaperKind::Zv, ShaperKind::Zvd, ShaperKind::Ei] {
            let shaper = InputShaper::new(kind, 4500.0, 0.1, 15_000.0).unwrap();
            for shape in [Shape::BangBang, Shape::SCurve { jerk_fraction: 0.3 }] {
                let p = Profile::shaped(shape, shaper);
                for tm in [0.0, 0.37, 1.0, 2.5, 7.25, 19.0] {
                    let e = p.band_entry_time(tm, beta);
                    let below = f64::from_bits(e.to_bits() - 1);
                    let above = f64::from_bits(e.to_bits() + 1);
                    for t in [0.0, 0.5 * e, below, e, above, 2.0 * e + 1.0] {
                        assert_eq!(p.band_entry_at_least(tm, beta, t), e >= t, "{tm} {t}");
                    }
                }
            }
        }
    }
}
