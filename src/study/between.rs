//! Settle times between the samples (`intersample: M`, `--intersample M`): each seek of
//! the sweep judged on the continuous output of its case's plant, M points per sample.
//!
//! The loop runs at the samples as always; its plant input `u`, held for each sample
//! (ZOH), drives the case's continuous model, whose output between the samples is exact
//! ([`crate::lti::Intersample`]: each sample's state advanced by the partial-interval
//! exponentials, not a finer discretization). A case known by its samples only (a
//! discrete plant, or the nominal times a discrete factor) is judged at the samples and
//! says so.

use super::{
    CaseLoop, Study, SweepResult,
    convolution::{PhaseGrid, Taps},
};
use crate::{
    error::Result,
    family::Family,
    inverse::{Arch, PerArch},
    lti::{Intersample, Zpk},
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
        let cases = (0..self.cases().len())
            .map(|i| self.case_verdict(i, sweep))
            .collect::<Result<Vec<_>>>()?;
        Ok(Some(BetweenSamples {
            per_sample: m,
            cases,
        }))
    }

    /// Case `i` judged between the samples, or why it cannot be.
    fn case_verdict(&self, i: usize, sweep: &SweepResult) -> Result<CaseBetween> {
        let grid = match self.case_grid(i) {
            Some(Ok(g)) => g,
            Some(Err(why)) => return Ok(CaseBetween::AtSamplesOnly(why.clone())),
            None => return Ok(CaseBetween::AtSamplesOnly("no such case".into())),
        };
        let unstable = sweep.cases.get(i).is_none_or(|c| c.unstable);
        Ok(CaseBetween::Judged(if unstable {
            PerArch::from_fn(|_| vec![None; self.sweep_values().len()])
        } else {
            self.loop_between(&self.case_loop(i)?, grid)
        }))
    }

    /// The seeks of a loop `cl` (a case's, or a population member's), both
    /// architectures, every sweep value, judged on `grid`: by the sweep's shortcut where
    /// it can decide, else directly.
    ///
    /// Every system from `yd` to the continuous head is linear and starts at rest, so
    /// the head at `t = k + j/M` for any trajectory is its increments convolved with the
    /// unit-step response sampled at phase `j` (`S_j(k) = y_step(k + j/M)`): one grid
    /// output per case and architecture, then one scan back over all phases at once
    /// ([`PhaseGrid`]: the other phases are computed only where their departure from
    /// the chord between two samples could reach the band edge; same tail bound and
    /// rounding checks). The rounding
    /// estimate adds the measured difference between phase 0 and the loop's own step
    /// response. A seek the scan cannot decide, or on a horizon the cap cut short, is
    /// simulated and integrated directly.
    pub(crate) fn loop_between(
        &self,
        cl: &CaseLoop,
        grid: &Intersample,
    ) -> PerArch<Vec<Option<f64>>> {
        let taps: Vec<Taps> = self.trajectories().iter().map(Taps::of).collect();
        self.loop_between_along(cl, grid, &taps)
    }

    /// [`Study::loop_between`] for any trajectories (their [`Taps`]): the robust
    /// design's profiles at its sweep values, say. Settle times in samples, one per
    /// trajectory and architecture (`None`: not settled on the horizon).
    pub(crate) fn loop_between_along(
        &self,
        cl: &CaseLoop,
        grid: &Intersample,
        taps: &[Taps],
    ) -> PerArch<Vec<Option<f64>>> {
        let longest = taps
            .iter()
            .map(|t| t.trajectory.length())
            .max()
            .unwrap_or(0);
        let horizon = self.horizon(cl, longest);
        let n = horizon.samples;
        let inputs = self.step_inputs(n);
        let mut u = PerArch::from_fn(|_| vec![0.0; n]);
        let mut y = PerArch::from_fn(|_| vec![0.0; n]);
        {
            let (u, y) = (&mut u, &mut y);
            cl.sim.simulate_pair(
                (&inputs.r.pi[..n], &inputs.u_ff.pi[..n]),
                (&inputs.r.cli[..n], &inputs.u_ff.cli[..n]),
                &mut u.pi,
                &mut u.cli,
                &mut y.pi,
                &mut y.cli,
            );
        }
        let m = self.intersample();
        let (target, half) = (self.distance(), self.band_width());
        let mut work = 0;
        let judge = |arch: Arch| -> Vec<Option<f64>> {
            let grid_step = PhaseGrid::new(&grid.output(&u[arch]), m);
            let agree = grid_step
                .phase(0)
                .iter()
                .zip(&y[arch])
                .fold(0.0_f64, |a, (p, s)| a.max((p - s).abs()));
            let rounding = inputs.rounding(arch, &u[arch]) + 32.0 * agree;
            let directly = |t: &Taps| {
                let s = self.seek_along(cl, arch, &t.trajectory);
                settle_on_grid(&grid.output(&s.signals.u), m, target, half)
            };
            taps.iter()
                .map(|t| {
                    if horizon.capped || !rounding.is_finite() {
                        return directly(t);
                    }
                    grid_step
                        .settle(rounding, t, self.band(), &horizon, &mut work)
                        .unwrap_or_else(|| directly(t))
                })
                .collect()
        };
        PerArch::from_fn(judge)
    }

    /// [`Study::between_samples`] with every seek simulated and integrated directly (the
    /// reference the shortcut is tested against).
    #[cfg(test)]
    fn case_between_directly(
        &self,
        i: usize,
        grid: &Intersample,
    ) -> Result<PerArch<Vec<Option<f64>>>> {
        let cl = self.case_loop(i)?;
        let (m, target, half) = (self.intersample(), self.distance(), self.band_width());
        Ok(PerArch::from_fn(|arch| {
            self.sweep_values()
                .iter()
                .map(|&v| {
                    let s = self.seek_on(&cl, arch, v);
                    settle_on_grid(&grid.output(&s.signals.u), m, target, half)
                })
                .collect()
        }))
    }
}

#[cfg(test)]
mod tests {
    use crate::{inverse::Arch, preset::load_builtin, study::CaseBetween};

    #[test]
    fn the_shortcut_between_the_samples_is_the_direct_judge() {
        let mut compared = 0;
        for id in [
            "fast-sampling",
            "flexible-arm",
            "wafer-stage",
            "nss-hdd@10",
            "nss-hdd@1",
        ] {
            for m in [3, 10] {
                let s = load_builtin(id)
                    .ok()
                    .and_then(|s| s.with_intersample(m).ok())
                    .unwrap_or_else(|| panic!("{id}"));
                let sweep = s.sweep().unwrap_or_else(|e| panic!("{e}"));
                let b = s
                    .between_samples(&sweep)
                    .ok()
                    .flatten()
                    .unwrap_or_else(|| panic!("{id}"));
                for (i, c) in b.cases.iter().enumerate() {
                    let CaseBetween::Judged(fast) = c else {
                        continue;
                    };
                    let grid = s.cases()[i]
                        .family
                        .as_ref()
                        .and_then(|f| f.sampled(s.fs()).ok())
                        .and_then(|x| x.intersample(m).ok())
                        .unwrap_or_else(|| panic!("{id} case {i}"));
                    let direct = s
                        .case_between_directly(i, &grid)
                        .unwrap_or_else(|e| panic!("{e}"));
                    for a in Arch::ALL {
                        assert_eq!(fast[a], direct[a], "{id} M {m} case {i} {a:?}");
                        compared += fast[a].len();
                    }
                }
            }
        }
        assert!(compared > 1000, "{compared}");
    }
}
