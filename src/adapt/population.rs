//! Adaptation over a population: every member its own true plant, the same seeks and
//! noise seed, summarized as the distribution of (settle time − oracle's) per learner.

use rayon::prelude::*;

use super::{AdaptOptions, AdaptResult, Adaptation, Learner};
use crate::{
    inverse::{Arch, PerArch},
    seek::SettleTime,
};

/// Who made the seek: no learning, or a learner.
pub const WHO: [&str; 3] = ["none", "model", "ilc"];
// Shaping searches td, so its gap at one td is not comparable: the population summary
// leaves it out.

/// One member's gaps to the oracle, samples (`None`: one of the two never settles).
#[derive(Debug, Clone, PartialEq)]
pub struct MemberGaps {
    /// Index.
    pub index: usize,
    /// The member's true parameters.
    pub truth: Vec<f64>,
    /// The last seek at the run's value: `[none, model, ilc]` per architecture.
    pub at_value: PerArch<[Option<i64>; 3]>,
    /// The minimum over the sweep (no noise): `[none, model, ilc]` per architecture.
    pub at_minimum: PerArch<[Option<i64>; 3]>,
    /// Why the member was not run, if it was not.
    pub skipped: Option<String>,
    /// Where the bench judges between the samples (`intersample` above 1): the same gaps
    /// on the member's continuous head, or why it is judged at the samples only; `None`
    /// at the samples.
    pub between: Option<Result<GapsBetween, String>>,
    /// The member's run seek by seek, as a case's (its generalization table left out:
    /// the gaps above hold what the population reports of it); `None` when skipped.
    pub run: Option<Box<AdaptResult>>,
}

/// A member's gaps to the oracle on the grid between the samples, samples (in steps of
/// `1/M`; `None`: one of the two never settles).
#[derive(Debug, Clone, PartialEq)]
pub struct GapsBetween {
    /// The last seek at the run's value: `[none, model, ilc]` per architecture.
    pub at_value: PerArch<[Option<f64>; 3]>,
    /// The minimum over the sweep (no noise): `[none, model, ilc]` per architecture.
    pub at_minimum: PerArch<[Option<f64>; 3]>,
}

/// Percentiles of gaps (whole samples, or on the grid between them); a gap that is
/// `None` ranks above all.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GapStats<T = i64> {
    /// Median.
    pub median: Option<T>,
    /// 95th percentile (nearest rank).
    pub p95: Option<T>,
    /// Worst.
    pub worst: Option<T>,
    /// Members within one sample of the oracle.
    pub within_one: usize,
}

impl<T: Copy + PartialOrd + From<i8>> GapStats<T> {
    /// Statistics of `gaps`.
    pub fn of(gaps: &[Option<T>]) -> Self {
        let mut v: Vec<Option<T>> = gaps.to_vec();
        // None (never settles) after every gap.
        v.sort_by(|a, b| match (a, b) {
            (Some(a), Some(b)) => a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal),
            (Some(_), None) => std::cmp::Ordering::Less,
            (None, Some(_)) => std::cmp::Ordering::Greater,
            (None, None) => std::cmp::Ordering::Equal,
        });
        let n = v.len();
        let rank = |p: f64| -> Option<T> {
            if n == 0 {
                return None;
            }
            let r = ((p * n as f64).ceil() as usize).clamp(1, n);
            v[r - 1]
        };
        let one = T::from(1);
        Self {
            median: rank(0.5),
            p95: rank(0.95),
            worst: rank(1.0),
            within_one: v.iter().filter(|g| g.is_some_and(|g| g <= one)).count(),
        }
    }
}

fn gap(a: SettleTime, oracle: SettleTime) -> Option<i64> {
    Some(a.samples()? as i64 - oracle.samples()? as i64)
}

fn minimum(rows: impl Iterator<Item = SettleTime>) -> SettleTime {
    rows.min().unwrap_or(SettleTime::NotSettled)
}

impl Adaptation<'_> {
    /// The work of [`Adaptation::population`] on `count` members, estimated before it
    /// runs from the first members (up to two, run here), refused above `budget`.
    pub fn population_within(
        &self,
        count: usize,
        opts: &AdaptOptions,
        budget: f64,
    ) -> crate::error::Result<f64> {
        let Some(pop) = self.study.population() else {
            return Ok(0.0);
        };
        let pilots = count.clamp(1, 2);
        let work: f64 = (0..pilots)
            .map(|i| {
                let m = pop.member(i, self.study.family(), self.study.fs());
                let truth = self.set.values_of(&m.params).unwrap_or_default();
                m.plant.map_or(0.0, |p| {
                    let grid = self.member_grid(i, &p);
                    self.work_judged(&p, grid.as_ref(), Some(&truth), opts)
                })
            })
            .sum();
        let estimate = work / pilots as f64 * count as f64;
        if estimate <= budget {
            Ok(estimate)
        } else {
            Err(crate::error::Error::OverBudget {
                what: format!(
                    "the adaptation over the population of {:?}",
                    self.study.name()
                ),
                members: count,
                per_member: estimate / count.max(1) as f64,
                work: estimate,
                budget,
            })
        }
    }

    /// The work of one adaptation run ([`Adaptation::run`]), measured on a run of at most
    /// four seeks: with more, the work at two and four seeks is extrapolated as
    /// `a·s + b·s²` (the estimator refits every seek recorded so far, so the work per seek
    /// grows with the seek).
    pub fn work(&self, plant: &crate::lti::Zpk, truth: Option<&[f64]>, opts: &AdaptOptions) -> f64 {
        self.work_judged(plant, None, truth, opts)
    }

    /// [`Adaptation::work`] of a run judged on `grid` as well ([`Adaptation::run_judged`]).
    pub fn work_judged(
        &self,
        plant: &crate::lti::Zpk,
        grid: Option<&Result<crate::lti::Intersample, String>>,
        truth: Option<&[f64]>,
        opts: &AdaptOptions,
    ) -> f64 {
        let measure = |seeks: usize| {
            let o = AdaptOptions {
                seeks,
                ..opts.clone()
            };
            crate::seek::closed_loop::metered(|| {
                let _ = self.run_judged(plant, grid.cloned(), truth.map(<[f64]>::to_vec), &o);
            })
            .1 as f64
        };
        if opts.seeks <= 4 {
            return measure(opts.seeks);
        }
        let (w2, w4) = (measure(2), measure(4));
        let b = ((w4 - 2.0 * w2) / 8.0).max(0.0);
        let a = ((w2 - 4.0 * b) / 2.0).max(0.0);
        let s = opts.seeks as f64;
        a * s + b * s * s
    }

    /// Member `index`'s grid between the samples (its plant `plant`), where the bench
    /// judges there: built from the member's own continuous model ([`Study::grid_for`]),
    /// or why it is judged at the samples only; `None` at the samples.
    ///
    /// [`Study::grid_for`]: crate::study::Study::grid_for
    fn member_grid(
        &self,
        index: usize,
        plant: &crate::lti::Zpk,
    ) -> Option<Result<crate::lti::Intersample, String>> {
        let s = self.study;
        if s.intersample() == 1 {
            return None;
        }
        let pop = s.population()?;
        Some(
            pop.member_family(index, s.family(), s.fs())
                .map_err(|e| e.to_string())
                .and_then(|f| s.grid_for(Some(&f), plant)),
        )
    }

    /// Adaptation on members `0..count` of the population, each from the nominal (judged
    /// between the samples too where the bench asks for it).
    pub fn population(&self, count: usize, opts: &AdaptOptions) -> Vec<MemberGaps> {
        self.population_with(count, opts, &crate::population::Progress::default())
    }

    /// [`Adaptation::population`], each member counted on `progress` as it finishes.
    pub fn population_with(
        &self,
        count: usize,
        opts: &AdaptOptions,
        progress: &crate::population::Progress,
    ) -> Vec<MemberGaps> {
        let Some(pop) = self.study.population() else {
            return Vec::new();
        };
        (0..count)
            .into_par_iter()
            .map(|i| {
                let m = pop.member(i, self.study.family(), self.study.fs());
                let truth = self.set.values_of(&m.params).unwrap_or_default();
                let o = AdaptOptions {
                    seed: super::member_seed(opts.seed, i),
                    ..opts.clone()
                };
                let run = m.plant.and_then(|p| {
                    let grid = self.member_grid(i, &p);
                    self.run_judged(&p, grid, Some(truth.clone()), &o)
                });
                progress.tick();
                match run {
                    Ok(mut r) => {
                        let mut g = gaps(i, truth, &r);
                        r.generalization = Vec::new();
                        g.run = Some(Box::new(r));
                        g
                    }
                    Err(e) => MemberGaps {
                        index: i,
                        truth,
                        at_value: PerArch::from_fn(|_| [None; 3]),
                        at_minimum: PerArch::from_fn(|_| [None; 3]),
                        skipped: Some(e.to_string()),
                        between: None,
                        run: None,
                    },
                }
            })
            .collect()
    }
}

/// The last seek of `learner` (any learner: `None`) on architecture `a`.
fn last_seek(r: &AdaptResult, learner: Option<Learner>, a: Arch) -> Option<&super::SeekOutcome> {
    r.runs
        .iter()
        .find(|x| x.arch == a && learner.is_none_or(|l| x.learner == l))
        .and_then(|x| x.seeks.last())
}

fn gaps(index: usize, truth: Vec<f64>, r: &AdaptResult) -> MemberGaps {
    let last = |learner: Learner, a: Arch| {
        last_seek(r, Some(learner), a).and_then(|s| gap(s.ta, s.oracle))
    };
    let oracle_last = |a: Arch| last_seek(r, None, a).map(|s| s.oracle);
    let at_value = PerArch::from_fn(|a| {
        let fixed = r.fixed[a].last().copied();
        [
            fixed.zip(oracle_last(a)).and_then(|(f, o)| gap(f, o)),
            last(Learner::Model, a),
            last(Learner::Ilc, a),
        ]
    });
    let at_minimum = PerArch::from_fn(|a| {
        let g = &r.generalization;
        let oracle = minimum(g.iter().map(|row| row.oracle[a]));
        [
            gap(minimum(g.iter().map(|row| row.fixed[a])), oracle),
            gap(minimum(g.iter().map(|row| row.model[a])), oracle),
            gap(minimum(g.iter().map(|row| row.ilc[a])), oracle),
        ]
    });
    MemberGaps {
        index,
        truth,
        at_value,
        at_minimum,
        skipped: None,
        between: r.between.as_ref().map(|b| match b {
            super::AdaptBetween::Judged(_) => Ok(gaps_between(r)),
            super::AdaptBetween::AtSamplesOnly(why) => Err(why.clone()),
        }),
        run: None,
    }
}

/// [`gaps`] on the grid between the samples, from a run judged there.
fn gaps_between(r: &AdaptResult) -> GapsBetween {
    let gap = |a: Option<f64>, o: Option<f64>| Some(a? - o?);
    let last = |learner: Learner, a: Arch| {
        last_seek(r, Some(learner), a).and_then(|s| gap(s.ta_between, s.oracle_between))
    };
    let oracle_last = |a: Arch| last_seek(r, None, a).and_then(|s| s.oracle_between);
    let at_value = PerArch::from_fn(|a| {
        let fixed = r.fixed_between[a].last().copied().flatten();
        [
            gap(fixed, oracle_last(a)),
            last(Learner::Model, a),
            last(Learner::Ilc, a),
        ]
    });
    // Not settled ranks above every settle time, as at the samples.
    let minimum = |rows: &mut dyn Iterator<Item = Option<f64>>| {
        rows.flatten()
            .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.min(x))))
    };
    let b = |row: &super::GeneralizationRow| row.between.clone();
    let at_minimum = PerArch::from_fn(|a| {
        let g: Vec<_> = r.generalization.iter().filter_map(b).collect();
        let oracle = minimum(&mut g.iter().map(|x| x.oracle[a]));
        [
            gap(minimum(&mut g.iter().map(|x| x.fixed[a])), oracle),
            gap(minimum(&mut g.iter().map(|x| x.model[a])), oracle),
            gap(minimum(&mut g.iter().map(|x| x.ilc[a])), oracle),
        ]
    });
    GapsBetween {
        at_value,
        at_minimum,
    }
}

#[cfg(test)]
mod tests {
    use crate::{
        adapt::{
            Adaptation, Learner,
            testing::{disk_drive, options},
        },
        population::Progress,
    };

    /// Every member is counted on the progress as it finishes (what the command line's
    /// bar draws), and the members are the run's without one.
    #[test]
    fn the_population_counts_every_member_on_its_progress() {
        let study = disk_drive();
        let ctx = Adaptation::new(&study).unwrap();
        let opts = options(2, 0.001, vec![Learner::Model]);
        let progress = Progress::default();
        let counted = ctx.population_with(7, &opts, &progress);
        assert_eq!(progress.done(), 7);
        assert_eq!(counted, ctx.population(7, &opts));
    }
}
