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
    study::{CaseLoop, Workspace, convolution::Taps},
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
        let pi: Vec<Judged> = self
            .sweep_arch(truth, design, Arch::Pi, learned, grid)
            .collect();
        let cli = self.sweep_arch(truth, design, Arch::Cli, learned, grid);
        pi.into_iter()
            .zip(cli)
            .map(|(p, c)| PerArch::new(p, c))
            .collect()
    }

    /// One architecture's sweep on the true plant, one value at a time (a caller that
    /// has its answer stops it there).
    fn sweep_arch<'s>(
        &'s self,
        truth: &'s CaseLoop,
        design: &'s Design,
        arch: Arch,
        learned: Option<(f64, &'s PerArch<Inputs>)>,
        grid: Option<&'s crate::lti::Intersample>,
    ) -> impl Iterator<Item = Judged> + 's {
        let horizon = self.study.horizon(truth, self.study.longest_trajectory());
        // At the samples, a design's whole sweep at once through the study's own
        // convolution scans (the settle times of the seeks simulated one by one).
        let mut swept = match (grid, learned) {
            (None, None) => self.sweep_at_samples(truth, design, &horizon, arch),
            _ => None,
        }
        .map(Vec::into_iter);
        let (d, half) = (self.study.distance(), self.study.band_width());
        let on_grid = move |u: &[f64]| {
            grid.and_then(|g| settle_on_grid(&g.output(u), g.per_sample(), d, half))
        };
        self.study.sweep_values().iter().map(move |&v| {
            if let Some(at_samples) = swept.as_mut().and_then(Iterator::next) {
                return Judged {
                    at_samples,
                    between: None,
                };
            }
            if let Some((at, inputs)) = learned
                && v == at
            {
                let (r, u_ff) = &inputs[arch];
                let n = r.len();
                let (mut u, mut y) = (vec![0.0; n], vec![0.0; n]);
                truth.sim.simulate(r, u_ff, &mut u, &mut y);
                return Judged {
                    at_samples: settle_time(&y, d, self.study.band()),
                    between: on_grid(&u),
                };
            }
            let t = self.study.trajectory(v, self.study.sweep_of());
            let s = crate::seek::run(design, &truth.sim, arch, &t, self.study.band(), &horizon);
            Judged {
                at_samples: s.settle,
                between: on_grid(&s.signals.u),
            }
        })
    }

    /// `design`'s settle times on the true plant at every sweep value, from the study's
    /// sweep with that design (`None` where the loop is not stable or the design is
    /// not the study's kind; the caller then simulates each seek).
    fn sweep_at_samples(
        &self,
        truth: &CaseLoop,
        design: &Design,
        horizon: &crate::seek::Horizon,
        arch: Arch,
    ) -> Option<Vec<SettleTime>> {
        if !truth.is_stable() {
            return None;
        }
        let study = self.study.with_design(design.clone()).ok()?;
        let taps: Vec<Taps> = study.trajectories().iter().map(Taps::of).collect();
        let inputs = study.step_inputs(horizon.samples);
        let mut ws = Workspace::default();
        let mut both = study.sweep_both_with(truth, &taps, horizon, &inputs, &mut ws);
        // The scans' work counts toward the run's estimate (its simulations twice:
        // they are metered as they run, too).
        crate::seek::closed_loop::meter_work(ws.work());
        Some(std::mem::take(&mut both[arch]))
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
        // Within one sample at every sweep value, judged at the samples (an iterator
        // of the one side stops at the first value that is not).
        let close = |x: &Judged, y: &Judged| match (x.at_samples.samples(), y.at_samples.samples())
        {
            (Some(p), Some(q)) => p.abs_diff(q) <= 1,
            (None, None) => true,
            _ => false,
        };
        let within = |a: &[PerArch<Judged>], b: &[PerArch<Judged>], arch: Arch| {
            a.iter().zip(b).all(|(x, y)| close(&x[arch], &y[arch]))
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
                    // An estimate the same as the one before it has the same sweep.
                    if k > 0 && run.after[k - 1] == *theta {
                        continue;
                    }
                    let Some(d) = design_of(theta) else { continue };
                    if self
                        .sweep_arch(truth, &d, a, None, None)
                        .zip(&oracle_sweep)
                        .all(|(x, y)| close(&x, &y[a]))
                    {
                        result.seeks_to_oracle[a] = Some(k + 1);
                        break;
                    }
                }
            }
            if let Some(d) = design_of(&run.kept) {
                for (row, s) in model_sweep
                    .iter_mut()
                    .zip(self.sweep_arch(truth, &d, a, None, grid))
                {
                    row[a] = s;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adapt::{
        Learner,
        testing::{disk_drive, options},
    };

    /// The sweep at the samples through the study's convolution scans gives, at every
    /// sweep value and for both architectures, the settle time of the seek simulated one
    /// by one over the same horizon: for the nominal design and for each member's own
    /// (the oracle's), on 40 members of the disk drive's population and on its cases.
    #[test]
    fn the_sweep_at_the_samples_is_the_seeks_simulated_one_by_one() {
        let study = disk_drive();
        let ctx = Adaptation::new(&study).unwrap();
        let opts = options(1, 0.0, vec![Learner::Model]);
        let pop = study.population().unwrap();
        let mut plants: Vec<_> = (0..40)
            .map(|i| pop.member(i, study.family(), study.fs()).plant.unwrap())
            .collect();
        plants.extend(study.cases().iter().map(|c| c.plant.clone()));
        let mut compared = 0;
        for plant in &plants {
            let (bench, _) = ctx.bench(plant, None, &opts).unwrap();
            let own = study.design_for(plant).unwrap();
            let horizon = study.horizon(&bench.truth, study.longest_trajectory());
            for design in [study.design(), &own] {
                for arch in Arch::ALL {
                    let Some(fast) = ctx.sweep_at_samples(&bench.truth, design, &horizon, arch)
                    else {
                        assert!(!bench.truth.is_stable());
                        continue;
                    };
                    for (&v, got) in study.sweep_values().iter().zip(&fast) {
                        let t = study.trajectory(v, study.sweep_of());
                        let s = crate::seek::run(
                            design,
                            &bench.truth.sim,
                            arch,
                            &t,
                            study.band(),
                            &horizon,
                        );
                        assert_eq!(*got, s.settle, "{arch:?} at td {v}");
                        compared += 1;
                    }
                }
            }
        }
        assert!(compared > 40 * 2 * 2 * 20, "{compared} seeks compared");
    }
}
