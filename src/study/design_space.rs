//! What a robust design searches and what it minimizes, as the bench file states it:
//! the objective, the profiles and final-state methods tried and the actuator limit. The search itself is
//! [`crate::robust`].

use crate::{
    inverse::final_state::FscMethod,
    seek::{Profile, Shape},
};

/// A settle time that never comes, in the members' table.
pub(crate) const NOT_SETTLED: u32 = u32::MAX;

/// The statistic of the members' settle times a design minimizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Objective {
    /// 95th percentile, nearest rank (a member that never settles ranks above all).
    #[default]
    P95,
    /// Mean (not settled when any member is not).
    Mean,
    /// The worst member.
    Worst,
}

impl Objective {
    /// Every statistic, in the order ties are broken: p95, then mean, then worst.
    pub const ALL: [Objective; 3] = [Objective::P95, Objective::Mean, Objective::Worst];

    /// The statistics that break a tie in `self`: the others, in [`Objective::ALL`]'s
    /// order.
    pub fn tie_breaks(self) -> impl Iterator<Item = Objective> {
        Self::ALL.into_iter().filter(move |&o| o != self)
    }

    /// Name as printed.
    pub fn name(self) -> &'static str {
        match self {
            Objective::P95 => "p95",
            Objective::Mean => "mean",
            Objective::Worst => "worst",
        }
    }

    /// The statistic of `ta` (samples, [`NOT_SETTLED`] for never), reordering it; `None`
    /// when it is "not settled".
    pub(crate) fn of(self, ta: &mut [u32]) -> Option<f64> {
        let n = ta.len();
        if n == 0 {
            return None;
        }
        let v = match self {
            Objective::P95 => {
                let rank = ((0.95 * n as f64).ceil() as usize).clamp(1, n);
                *ta.select_nth_unstable(rank - 1).1
            }
            Objective::Worst => ta.iter().copied().max().unwrap_or(NOT_SETTLED),
            Objective::Mean => {
                if ta.contains(&NOT_SETTLED) {
                    return None;
                }
                return Some(ta.iter().map(|&t| f64::from(t)).sum::<f64>() / n as f64);
            }
        };
        (v != NOT_SETTLED).then(|| f64::from(v))
    }
}

/// What a robust design searches and what it minimizes.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignSpace {
    /// The statistic minimized.
    pub objective: Objective,
    /// The profiles tried, each at every sweep value.
    pub profiles: Vec<Profile>,
    /// The final-state-control methods tried (PI's architecture), each at every sweep
    /// value as its steps `N` (from the model's shortest `N`); none by default.
    pub final_state: Vec<FscMethod>,
    /// The largest peak `|u|` allowed of any member, if limited.
    pub actuator_limit: Option<f64>,
    /// The largest `|u(k) − u(k−1)|` allowed of any member, if limited.
    pub slew_limit: Option<f64>,
}

impl Default for DesignSpace {
    fn default() -> Self {
        Self {
            objective: Objective::P95,
            profiles: default_profiles(),
            final_state: Vec::new(),
            actuator_limit: None,
            slew_limit: None,
        }
    }
}

/// The profiles a bench without a `design` block searches: bang-bang, S-curves of jerk
/// fraction 0.1 to 1 in steps of 0.1, minimum-jerk and cycloid.
pub fn default_profiles() -> Vec<Profile> {
    let mut p = vec![Profile::BANG_BANG];
    p.extend((1..=10).map(|i| {
        Profile::new(Shape::SCurve {
            jerk_fraction: f64::from(i) / 10.0,
        })
    }));
    p.push(Profile::new(Shape::MinimumJerk));
    p.push(Profile::new(Shape::Cycloid));
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objectives_read_like_their_names() {
        let mut ta: Vec<u32> = (1..=100).collect();
        assert_eq!(Objective::P95.of(&mut ta), Some(95.0));
        assert_eq!(Objective::Worst.of(&mut ta), Some(100.0));
        assert_eq!(Objective::Mean.of(&mut ta), Some(50.5));
        // Five members that never settle: p95 still settles, the mean and worst do not.
        let mut ta: Vec<u32> = (1..=95).chain([NOT_SETTLED; 5]).collect();
        assert_eq!(Objective::P95.of(&mut ta), Some(95.0));
        assert_eq!(Objective::Mean.of(&mut ta), None);
        assert_eq!(Objective::Worst.of(&mut ta), None);
        let mut ta: Vec<u32> = (1..=94).chain([NOT_SETTLED; 6]).collect();
        assert_eq!(Objective::P95.of(&mut ta), None);
    }
}
