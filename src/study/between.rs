//! Settle times between the samples (`intersample: M`, `--intersample M`): each seek of
//! the sweep judged on the continuous output of its case's plant, M points per sample.
//!
//! The loop runs at the samples as always; its plant input `u`, held for each sample
//! (ZOH), drives the case's continuous model, whose output between the samples is exact
//! ([`crate::lti::Intersample`]: each sample's state advanced by the partial-interval
//! exponentials, not a finer discretization). A case known by its samples only (a
//! discrete plant, or the nominal times a discrete factor) is judged at the samples and
//! says so.

use super::{Study, SweepResult};
use crate::{
    error::Result,
    inverse::{Arch, PerArch},
    lti::Intersample,
    seek::settle_time::settle_on_grid,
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

impl Study {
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
        let mut cases = Vec::with_capacity(self.cases().len());
        for (i, case) in self.cases().iter().enumerate() {
            let grid = match case.family.as_ref().map(|f| f.sampled(self.fs())) {
                None => {
                    cases.push(CaseBetween::AtSamplesOnly(
                        "its plant is known by its samples only (no continuous model)".into(),
                    ));
                    continue;
                }
                Some(Err(e)) => {
                    cases.push(CaseBetween::AtSamplesOnly(e.to_string()));
                    continue;
                }
                Some(Ok(s)) => s.intersample(m)?,
            };
            let unstable = sweep.cases.get(i).is_none_or(|c| c.unstable);
            cases.push(CaseBetween::Judged(if unstable {
                PerArch::from_fn(|_| vec![None; self.sweep_values().len()])
            } else {
                self.case_between(i, &grid)?
            }));
        }
        Ok(Some(BetweenSamples {
            per_sample: m,
            cases,
        }))
    }

    /// One case's seeks, both architectures, every sweep value, on `grid`.
    fn case_between(&self, i: usize, grid: &Intersample) -> Result<PerArch<Vec<Option<f64>>>> {
        let cl = self.case_loop(i)?;
        let (m, target, half) = (self.intersample(), self.distance(), self.band_width());
        let judge = |arch: Arch| {
            self.sweep_values()
                .iter()
                .map(|&v| {
                    let s = self.seek_on(&cl, arch, v);
                    settle_on_grid(&grid.output(&s.signals.u), m, target, half)
                })
                .collect()
        };
        Ok(PerArch::from_fn(judge))
    }
}
