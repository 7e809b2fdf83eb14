//! After learning, the whole sweep on the true plant without noise: the oracle, the
//! fixed design, the design the model learner ends with and ILC's learned signal, at the
//! samples and on the grid where the run judges there; and how many seeks the model
//! learner took to come within one sample of the oracle.

use super::{AdaptResult, Adaptation, Bench, Inputs, Judged, Learner, LearnerRun, ParamSet};
use crate::{
    inverse::{Arch, Design, PerArch},
    seek::{
        SettleTime,
        settle_time::{settle_on_grid, settle_time},
    },
    study::CaseLoop,
};

/// One sweep value after learning: every design judged on the true plant without noise.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneralizationRow {
    /// Sweep value, normalized units.
    pub value: f64,
    /// Designed from the true plant.
    pub oracle: PerArch<SettleTime>,
    /// The nominal design (no adaptation).
    pub fixed: PerArch<SettleTime>,
    /// Designed from the model learner's final estimate.
    pub model: PerArch<SettleTime>,
    /// ILC: its learned signal at the value it learned at; elsewhere the nominal design
    /// (the learned signal belongs to the old `yd`).
    pub ilc: PerArch<SettleTime>,
    /// The same four judged between the samples, where the run is
    /// ([`AdaptResult::between`]).
    pub between: Option<GeneralizationBetween>,
}

/// A generalization row between the samples: settle times on the grid, samples (`None`:
/// not settled).
#[derive(Debug, Clone, PartialEq)]
pub struct GeneralizationBetween {
    /// Designed from the true plant.
    pub oracle: PerArch<Option<f64>>,
    /// The nominal design.
    pub fixed: PerArch<Option<f64>>,
    /// Designed from the model learner's final estimate.
    pub model: PerArch<Option<f64>>,
    /// ILC, as [`GeneralizationRow::ilc`].
    pub ilc: PerArch<Option<f64>>,
}

impl Adaptation<'_> {
    /// Every sweep value's settle time on the true plant, without noise, with `design`
    /// (or, at `learned_at`, with the ILC's learned inputs).
    fn sweep_on_truth(
        &self,
        truth: &CaseLoop,
        design: &Design,
        learned: Option<(f64, &PerArch<Inputs>)>,
        grid: Option<&crate::lti::Intersample>,
    ) -> Vec<PerArch<Judged>> {
        let horizon = self.study.horizon(truth, self.study.longest_trajectory());
        let (d, half) = (self.study.distance(), self.study.band_width());
        let on_grid =
            |u: &[f64]| grid.and_then(|g| settle_on_grid(&g.output(u), g.per_sample(), d, half));
        self.study
            .sweep_values()
            .iter()
            .map(|&v| {
                PerArch::from_fn(|a| {
                    if let Some((at, inputs)) = learned
                        && v == at
                    {
                        let (r, u_ff) = &inputs[a];
                        let n = r.len();
                        let (mut u, mut y) = (vec![0.0; n], vec![0.0; n]);
                        truth.sim.simulate(r, u_ff, &mut u, &mut y);
                        return Judged {
                            at_samples: settle_time(&y, d, self.study.band()),
                            between: on_grid(&u),
                        };
                    }
                    let t = self.study.trajectory(v, self.study.sweep_of());
                    let s =
                        crate::seek::run(design, &truth.sim, a, &t, self.study.band(), &horizon);
                    Judged {
                        at_samples: s.settle,
                        between: on_grid(&s.signals.u),
                    }
                })
            })
            .collect()
    }

    /// Seeks to the oracle, and the generalization table.
    pub(super) fn judge(
        &self,
        bench: &Bench<'_>,
        set: &ParamSet,
        oracle: &Design,
        value: f64,
        result: &mut AdaptResult,
    ) {
        // Within one sample at every sweep value, judged at the samples.
        let within = |a: &[PerArch<Judged>], b: &[PerArch<Judged>], arch: Arch| {
            a.iter().zip(b).all(|(x, y)| {
                match (x[arch].at_samples.samples(), y[arch].at_samples.samples()) {
                    (Some(p), Some(q)) => p.abs_diff(q) <= 1,
                    (None, None) => true,
                    _ => false,
                }
            })
        };
        let grid = bench.grid.as_ref();
        let truth = &bench.truth;
        let oracle_sweep = self.sweep_on_truth(truth, oracle, None, grid);
        let fixed_sweep = self.sweep_on_truth(truth, self.study.design(), None, grid);
        let design_of = |theta: &[f64]| {
            set.plant(theta)
                .and_then(|p| self.study.design_for(&p))
                .ok()
        };
        let mut model_sweep = fixed_sweep.clone();
        for run in result.runs.iter().filter(|r| r.learner == Learner::Model) {
            let a = run.arch;
            if within(&fixed_sweep, &oracle_sweep, a) {
                result.seeks_to_oracle[a] = Some(0);
            } else {
                for (k, theta) in run.after.iter().enumerate() {
                    let Some(d) = design_of(theta) else { continue };
                    if within(
                        &self.sweep_on_truth(truth, &d, None, None),
                        &oracle_sweep,
                        a,
                    ) {
                        result.seeks_to_oracle[a] = Some(k + 1);
                        break;
                    }
                }
            }
            if let Some(d) = design_of(&run.kept) {
                for (row, s) in model_sweep
                    .iter_mut()
                    .zip(self.sweep_on_truth(truth, &d, None, grid))
                {
                    row[a] = s[a];
                }
            }
        }
        let mut ilc_sweep = fixed_sweep.clone();
        let ilc_runs: Vec<&LearnerRun> = result
            .runs
            .iter()
            .filter(|r| r.learner == Learner::Ilc)
            .collect();
        if let [pi, cli] = ilc_runs[..]
            && let (Some(p), Some(c)) = (&pi.learned, &cli.learned)
        {
            let inputs = PerArch::new(p.clone(), c.clone());
            ilc_sweep =
                self.sweep_on_truth(truth, self.study.design(), Some((value, &inputs)), grid);
        }
        let at = |j: &PerArch<Judged>| j.map(|x| x.at_samples);
        let on_grid = |j: &PerArch<Judged>| j.map(|x| x.between);
        result.generalization = self
            .study
            .sweep_values()
            .iter()
            .enumerate()
            .map(|(j, &v)| GeneralizationRow {
                value: v,
                oracle: at(&oracle_sweep[j]),
                fixed: at(&fixed_sweep[j]),
                model: at(&model_sweep[j]),
                ilc: at(&ilc_sweep[j]),
                between: grid.map(|_| GeneralizationBetween {
                    oracle: on_grid(&oracle_sweep[j]),
                    fixed: on_grid(&fixed_sweep[j]),
                    model: on_grid(&model_sweep[j]),
                    ilc: on_grid(&ilc_sweep[j]),
                }),
            })
            .collect();
    }
}
