//! Settle times between the samples (`intersample: M`, `--intersample M`): each seek of
//! the sweep judged on the continuous output of its case's plant, M points per sample.
//!
//! The loop runs at the samples as always; its plant input `u`, held for each sample
//! (ZOH), drives the case's continuous model, whose output between the samples is exact
//! ([`crate::lti::Intersample`]: each sample's state advanced by the partial-interval
//! exponentials, not a finer discretization). A case known by its samples only (a
//! discrete plant, or the nominal times a discrete factor) is judged at the samples and
//! says so.

use std::borrow::Cow;

use super::{CaseLoop, Study, SweepResult, convolution::Taps};
use crate::{
    error::Result,
    family::Family,
    inverse::PerArch,
    lti::{Intersample, Zpk},
    seek::PhaseTail,
};

/// One case judged between the samples, or why it cannot be.
#[derive(Debug, Clone, PartialEq)]
pub enum CaseBetween {
    /// Per architecture and sweep value: the settle time on the grid, samples (`None`:
    /// not settled on the horizon).
    Judged(PerArch<Vec<Option<f64>>>),
    /// The case has no continuous model: why (it is judged at the samples).
    AtSamplesOnly(String),
}

mod judge;

/// The sweep's seeks judged between the samples.
#[derive(Debug, Clone, PartialEq)]
pub struct BetweenSamples {
    /// Grid points per sample.
    pub per_sample: usize,
    /// Per case, in case order.
    pub cases: Vec<CaseBetween>,
}

impl BetweenSamples {
    /// True when the samples call a seek settled sooner than the continuous output is
    /// (`ta` at the samples before `⌈t⌉` on the grid, or settled at the samples and not
    /// on the grid): an excursion outside the band between two samples.
    pub fn differs(at_samples: Option<usize>, between: Option<f64>) -> bool {
        match (at_samples, between) {
            (Some(k), Some(t)) => (k as f64) < (t - 1e-9).ceil(),
            (Some(_), None) => true,
            _ => false,
        }
    }
}

/// The grids of a study's cases, built once on first use: building one (the matrix
/// exponentials in double-double, then the check against the plant's samples) costs more
/// than judging a sweep on it. Two caches always compare equal: the study they belong to
/// is the same either way.
#[derive(Debug, Clone, Default)]
pub(super) struct GridCache(std::sync::OnceLock<Vec<std::result::Result<Intersample, String>>>);

impl PartialEq for GridCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// Each case's grid modal sums per architecture ([`PhaseTail`]), built on first use
/// and kept: they depend on the loop, the design and the grid, not on the band or the
/// trajectories, so every later judge of the bench reuses them.
#[derive(Debug, Clone)]
pub(super) struct TailCache(Vec<std::sync::OnceLock<PerArch<Option<PhaseTail>>>>);

impl PartialEq for TailCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl TailCache {
    /// An empty cache for `cases` cases.
    pub(super) fn new(cases: usize) -> Self {
        Self((0..cases).map(|_| std::sync::OnceLock::new()).collect())
    }
}

/// A case of [`Study::between_samples`]: decided already, or to judge on its loop and
/// grid by its plan (boxed: a few per bench, far larger than a verdict).
enum Step<'a> {
    Done(CaseBetween),
    Judge(Box<(CaseLoop, &'a Intersample, judge::BetweenPlan<'a>)>),
}

impl Study {
    /// Case `i`'s grid of [`Study::intersample`] points per sample ([`Study::grid_for`]),
    /// built for every case on first use and kept; `None` for no such case.
    pub fn case_grid(&self, i: usize) -> Option<&std::result::Result<Intersample, String>> {
        self.grids
            .0
            .get_or_init(|| {
                self.cases()
                    .iter()
                    .map(|c| self.grid_for(c.family.as_ref(), &c.plant))
                    .collect()
            })
            .get(i)
    }

    /// The grid of [`Study::intersample`] points per sample on which a loop of `plant`
    /// is judged between the samples, from its physical model `family`; `Err(why)` when
    /// it is judged at the samples: no continuous model, or one that does not reproduce
    /// the plant the loop runs (its samples from a held pulse train must be the discrete
    /// plant's output to 1e-9, else the grid would judge another plant).
    pub fn grid_for(
        &self,
        family: Option<&Family>,
        plant: &Zpk,
    ) -> std::result::Result<Intersample, String> {
        let sampled = match family.map(|f| f.sampled(self.fs())) {
            None => {
                return Err("its plant is known by its samples only (no continuous model)".into());
            }
            Some(Err(e)) => return Err(e.to_string()),
            Some(Ok(s)) => s,
        };
        let m = self.intersample();
        let grid = sampled.intersample(m).map_err(|e| e.to_string())?;
        let u: Vec<f64> = (0..256).map(|k| f64::from(u8::from(k % 7 < 3))).collect();
        let y = crate::lti::Sections::from_zpk(plant).filter(&u);
        let fine = grid.output(&u);
        let scale = y.iter().fold(1e-300_f64, |a, v| a.max(v.abs()));
        let off = y
            .iter()
            .enumerate()
            .fold(0.0_f64, |a, (k, v)| a.max((fine[k * m] - v).abs()));
        if off.is_nan() || off > 1e-9 * scale {
            return Err(format!(
                "its continuous model does not reproduce its samples (off by {:.1e} of the \
                 output): judged at the samples",
                off / scale
            ));
        }
        Ok(grid)
    }

    /// Every seek of `sweep` judged on [`Study::intersample`] points per sample, for the
    /// cases with a continuous model; `None` at one point per sample (the sweep's own
    /// verdicts are then the whole answer).
    ///
    /// Errors: a case loop cannot be built (as for the sweep).
    pub fn between_samples(&self, sweep: &SweepResult) -> Result<Option<BetweenSamples>> {
        let m = self.intersample();
        if m == 1 {
            return Ok(None);
        }
        let taps: Vec<Taps> = self.trajectories().iter().map(Taps::of).collect();
        // Each judged case's loop, grid and plan first, so that the unit-step inputs
        // (the same for every case) are filtered once, as long as the longest plan.
        let steps = (0..self.cases().len())
            .map(|i| {
                let grid = match self.case_grid(i) {
                    Some(Ok(g)) => g,
                    Some(Err(why)) => {
                        return Ok(Step::Done(CaseBetween::AtSamplesOnly(why.clone())));
                    }
                    None => {
                        return Ok(Step::Done(CaseBetween::AtSamplesOnly(
                            "no such case".into(),
                        )));
                    }
                };
                if sweep.cases.get(i).is_none_or(|c| c.unstable) {
                    let never = PerArch::from_fn(|_| vec![None; self.sweep_values().len()]);
                    return Ok(Step::Done(CaseBetween::Judged(never)));
                }
                let cl = self.case_loop(i)?;
                let tails = match self.tails.0.get(i) {
                    Some(cell) => Cow::Borrowed(cell.get_or_init(|| self.phase_tails(&cl, grid))),
                    None => Cow::Owned(self.phase_tails(&cl, grid)),
                };
                let plan = self.between_plan(&cl, &taps, tails);
                Ok(Step::Judge(Box::new((cl, grid, plan))))
            })
            .collect::<Result<Vec<_>>>()?;
        let longest = steps.iter().filter_map(|s| match s {
            Step::Judge(j) => Some(j.2.samples()),
            Step::Done(_) => None,
        });
        let inputs = self.step_inputs(longest.max().unwrap_or(0));
        let cases = steps
            .into_iter()
            .map(|s| match s {
                Step::Done(c) => c,
                Step::Judge(j) => {
                    let (cl, grid, plan) = *j;
                    CaseBetween::Judged(self.between_planned(&cl, grid, &taps, &plan, &inputs))
                }
            })
            .collect();
        Ok(Some(BetweenSamples {
            per_sample: m,
            cases,
        }))
    }
}
