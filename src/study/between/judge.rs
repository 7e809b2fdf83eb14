//! The between-sample judge of one loop: the horizon its grid modal sums prove, the
//! grid step responses over it, and every trajectory's scan (or, where a scan cannot
//! decide, its direct simulation).

use std::borrow::Cow;

use super::super::{
    CaseLoop, Study,
    convolution::{PhaseGrid, StepInputs, Taps},
    sweep::AGREEMENT,
};
use crate::{
    inverse::{Arch, PerArch},
    lti::Intersample,
    seek::{Horizon, ModalTail, PhaseTail, modal_tail::Output, settle_time::settle_on_grid},
};

/// A grid step response arranged for the scan, with the rounding of its values.
struct GridStep {
    phases: PhaseGrid,
    rounding: f64,
}

impl GridStep {
    fn per_sample(&self) -> usize {
        self.phases.per_sample()
    }

    fn phase(&self, j: usize) -> &[f64] {
        self.phases.phase(j)
    }
}

/// What a short horizon between the samples knows past its end: per architecture, the
/// bound on `|S_j − 1|` for every phase, and the level it was chosen for.
struct Beyond {
    bound: PerArch<f64>,
    level: f64,
}

/// The horizons a loop's judge may run on ([`Study::between_plan`]).
pub(super) struct BetweenPlan<'t> {
    /// The rule's.
    horizon: Horizon,
    /// Each architecture's grid modal sum, where it can be trusted.
    tails: Cow<'t, PerArch<Option<PhaseTail>>>,
    /// The short horizon the sums prove, with the bound past it.
    short: Option<(Horizon, Beyond)>,
}

impl BetweenPlan<'_> {
    /// The longest horizon the judge simulates when the short one holds.
    pub(super) fn samples(&self) -> usize {
        self.short
            .as_ref()
            .map_or(self.horizon.samples, |(h, _)| h.samples)
    }
}

impl Study {
    /// The seeks of a loop `cl` (a case's, or a population member's), both
    /// architectures, every sweep value, judged on `grid`: by the sweep's shortcut where
    /// it can decide, else directly; `inputs` the unit-step inputs, filtered afresh
    /// where they are shorter than the judge's horizon.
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
        inputs: &StepInputs,
    ) -> PerArch<Vec<Option<f64>>> {
        let taps: Vec<Taps> = self.trajectories().iter().map(Taps::of).collect();
        self.loop_between_along(cl, grid, &taps, inputs)
    }

    /// [`Study::loop_between`] for any trajectories (their [`Taps`]): the robust
    /// design's profiles at its sweep values, say. Settle times in samples, one per
    /// trajectory and architecture (`None`: not settled on the horizon).
    pub(crate) fn loop_between_along(
        &self,
        cl: &CaseLoop,
        grid: &Intersample,
        taps: &[Taps],
        inputs: &StepInputs,
    ) -> PerArch<Vec<Option<f64>>> {
        let plan = self.between_plan(cl, taps, Cow::Owned(self.phase_tails(cl, grid)));
        self.between_planned(cl, grid, taps, &plan, inputs)
    }

    /// The horizons of a loop's judge, given its grid modal sums `tails`: the rule's,
    /// and the short one the sums prove, if any.
    pub(super) fn between_plan<'t>(
        &self,
        cl: &CaseLoop,
        taps: &[Taps],
        tails: Cow<'t, PerArch<Option<PhaseTail>>>,
    ) -> BetweenPlan<'t> {
        let longest = taps
            .iter()
            .map(|t| t.trajectory.length())
            .max()
            .unwrap_or(0);
        let horizon = self.horizon(cl, longest);
        let short = self.short_between(&tails, taps, &horizon);
        BetweenPlan {
            horizon,
            tails,
            short,
        }
    }

    /// Both architectures' grid modal sums on a loop ([`Study::phase_tail`]).
    pub(super) fn phase_tails(
        &self,
        cl: &CaseLoop,
        grid: &Intersample,
    ) -> PerArch<Option<PhaseTail>> {
        PerArch::from_fn(|a| self.phase_tail(cl, a, grid))
    }

    /// The judge of [`Study::loop_between_along`] on its `plan`: on the short horizon
    /// where the modal sums and the simulated grid agree at its end, else on the rule's.
    pub(super) fn between_planned(
        &self,
        cl: &CaseLoop,
        grid: &Intersample,
        taps: &[Taps],
        plan: &BetweenPlan<'_>,
        inputs: &StepInputs,
    ) -> PerArch<Vec<Option<f64>>> {
        let tails: &PerArch<Option<PhaseTail>> = &plan.tails;
        if let Some((short, beyond)) = &plan.short {
            let steps = self.grid_steps(cl, grid, short.samples, Some(beyond), inputs);
            let agree = Arch::ALL.into_iter().all(|a| {
                let (Some(tail), Some(step)) = (&tails[a], &steps[a]) else {
                    return false;
                };
                let last = short.samples - 1;
                (0..step.per_sample()).all(|j| {
                    tail.value(j, last).is_some_and(|v| {
                        (step.phase(j)[last] - v).abs() <= AGREEMENT * beyond.level
                    })
                })
            });
            if agree {
                return self.judge_between(cl, grid, taps, short, &steps, tails);
            }
        }
        let horizon = &plan.horizon;
        let steps = self.grid_steps(cl, grid, horizon.samples, None, inputs);
        self.judge_between(cl, grid, taps, horizon, &steps, tails)
    }

    /// The grid's modal sum for `arch` on a loop ([`PhaseTail`]), `None` where it cannot
    /// be trusted.
    fn phase_tail(&self, cl: &CaseLoop, arch: Arch, grid: &Intersample) -> Option<PhaseTail> {
        let u = self.modal_tail(cl, arch, Output::U)?;
        let design = &self.parts.design;
        let (a, b) = design.tracking_parts(arch);
        let dc = ModalTail::dc_gain(Output::Y, &cl.plant, &cl.compensator, &a, b)?;
        PhaseTail::new(&u, dc, grid, grid.lag())
    }

    /// The shortest horizon the grid's modal sums prove long enough for every
    /// trajectory of `taps` (as [`Study::short_horizon`] does at the samples: past it
    /// `Σ|Δyd| · |S_j − 1|` stays below a quarter of the band on every phase, and so
    /// it does over the longest move before it), with each architecture's bound past it;
    /// `None` where the cap binds, a sum cannot be trusted, or the rule's horizon is no
    /// longer.
    fn short_between(
        &self,
        tails: &PerArch<Option<PhaseTail>>,
        taps: &[Taps],
        horizon: &Horizon,
    ) -> Option<(Horizon, Beyond)> {
        if horizon.capped {
            return None;
        }
        let level = self.short_level(taps)?;
        let longest = taps.iter().map(Taps::last_index).max()?;
        let mut decayed = 0;
        for t in tails.values() {
            decayed = decayed.max(t.as_ref()?.first_below(level, 0, horizon.samples)?);
        }
        let samples = decayed + longest + 1;
        if samples >= horizon.samples {
            return None;
        }
        let bound = PerArch::from_fn(|a| {
            tails[a]
                .as_ref()
                .map_or(f64::INFINITY, |t| t.bound(samples))
        });
        Some((
            Horizon {
                samples,
                ..*horizon
            },
            Beyond { bound, level },
        ))
    }

    /// Both architectures' grid step responses over `n` samples (`beyond`: on a short
    /// horizon, their bounds past it), with the rounding of each; `None` for an
    /// architecture whose rounding is not finite. `inputs`, the unit-step inputs, are
    /// used as far as they reach, and filtered afresh where they are shorter.
    fn grid_steps(
        &self,
        cl: &CaseLoop,
        grid: &Intersample,
        n: usize,
        beyond: Option<&Beyond>,
        inputs: &StepInputs,
    ) -> PerArch<Option<GridStep>> {
        let fresh;
        let inputs = if inputs.len() >= n {
            inputs
        } else {
            fresh = self.step_inputs(n);
            &fresh
        };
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
        PerArch::from_fn(|arch| {
            let phases = PhaseGrid::of_phases(
                grid.output_by_phase(&u[arch]),
                beyond.map(|b| b.bound[arch]),
            );
            let agree = phases
                .phase(0)
                .iter()
                .zip(&y[arch])
                .fold(0.0_f64, |a, (p, s)| a.max((p - s).abs()));
            let rounding = inputs.rounding(arch, &u[arch]) + 32.0 * agree;
            rounding
                .is_finite()
                .then_some(GridStep { phases, rounding })
        })
    }

    /// Every trajectory of `taps` judged on the grid step responses `steps` over
    /// `horizon`: by the scan where it can decide, else simulated and integrated over
    /// the rule's horizon.
    fn judge_between(
        &self,
        cl: &CaseLoop,
        grid: &Intersample,
        taps: &[Taps],
        horizon: &Horizon,
        steps: &PerArch<Option<GridStep>>,
        tails: &PerArch<Option<PhaseTail>>,
    ) -> PerArch<Vec<Option<f64>>> {
        let (m, target, half) = (self.intersample(), self.distance(), self.band_width());
        let mut work = 0;
        PerArch::from_fn(|arch| {
            let directly = |t: &Taps| {
                let s = self.seek_along(cl, arch, &t.trajectory);
                settle_on_grid(&grid.output(&s.signals.u), m, target, half)
            };
            taps.iter()
                .map(|t| {
                    let Some(step) = steps[arch].as_ref().filter(|_| !horizon.capped) else {
                        return directly(t);
                    };
                    let tail = tails[arch].as_ref();
                    match step.phases.settle(
                        step.rounding,
                        t,
                        self.band(),
                        horizon,
                        tail,
                        &mut work,
                    ) {
                        // On a short horizon, a seek still outside at its end is judged
                        // over the rule's.
                        Some(Some(ts)) => Some(ts),
                        Some(None) if step.phases.beyond().is_none() => None,
                        _ => directly(t),
                    }
                })
                .collect()
        })
    }

    /// [`Study::between_samples`] with every seek simulated and integrated directly (the
    /// reference the shortcut is tested against).
    #[cfg(test)]
    fn case_between_directly(
        &self,
        i: usize,
        grid: &Intersample,
    ) -> crate::error::Result<PerArch<Vec<Option<f64>>>> {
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
    use super::{PhaseGrid, Taps};
    use crate::{inverse::Arch, preset::load_builtin, study::CaseBetween};

    /// The benches whose loops the between-sample judge runs on.
    const JUDGED: [&str; 5] = [
        "fast-sampling",
        "flexible-arm",
        "wafer-stage",
        "nss-hdd@10",
        "nss-hdd@1",
    ];

    /// Every case with a continuous model of the benches whose loops the between-sample
    /// judge runs on, at `m` points per sample: (bench, case index).
    fn judged_cases(m: usize) -> Vec<(crate::study::Study, usize)> {
        let mut out = Vec::new();
        for id in JUDGED {
            let s = load_builtin(id)
                .ok()
                .and_then(|s| s.with_intersample(m).ok())
                .unwrap_or_else(|| panic!("{id}"));
            for i in 0..s.cases().len() {
                if matches!(s.case_grid(i), Some(Ok(_))) {
                    out.push((s.clone(), i));
                }
            }
        }
        out
    }

    /// [`judged_cases`] whose loop is stable, with the loop.
    fn judged_loops(m: usize) -> Vec<(crate::study::Study, usize, crate::study::CaseLoop)> {
        judged_cases(m)
            .into_iter()
            .filter_map(|(s, i)| {
                let cl = s.case_loop(i).unwrap_or_else(|e| panic!("{e}"));
                cl.is_stable().then_some((s, i, cl))
            })
            .collect()
    }

    /// Case `i`'s grid, which [`judged_cases`] checked is there.
    fn grid_of(s: &crate::study::Study, i: usize) -> &crate::lti::Intersample {
        match s.case_grid(i) {
            Some(Ok(g)) => g,
            _ => panic!("case {i} has a grid"),
        }
    }

    #[test]
    fn the_grid_modal_sum_is_the_simulated_step_response_at_every_phase() {
        // S_j(m) from the residues against the grid simulated over the rule's horizon,
        // every phase, every sample the sum holds for; and the bound above every later
        // |S_j − 1|.
        let m = 4;
        let mut compared = 0;
        for (s, i, cl) in judged_loops(m) {
            let grid = grid_of(&s, i);
            let n = s.horizon(&cl, 0).samples.min(600);
            let steps = s.grid_steps(&cl, grid, n, None, &s.step_inputs(0));
            for a in Arch::ALL {
                let (Some(tail), Some(step)) = (s.phase_tail(&cl, a, grid), &steps[a]) else {
                    panic!("{} case {i} {a:?}: no modal sum", s.name());
                };
                let mut later = 0.0_f64;
                for k in (0..n).rev() {
                    for j in 0..m {
                        later = later.max((step.phase(j)[k] - 1.0).abs());
                        let Some(v) = tail.value(j, k) else { continue };
                        let got = step.phase(j)[k];
                        // The simulation's own rounding, as the judge estimates it.
                        assert!(
                            (got - v).abs() <= 1e-9 * (1.0 + got.abs()) + step.rounding,
                            "{} case {i} {a:?} phase {j} sample {k}: {got} against {v} \
                             (rounding {:.1e})",
                            s.name(),
                            step.rounding
                        );
                        compared += 1;
                    }
                    let b = tail.bound(k) + step.rounding;
                    assert!(
                        b >= later,
                        "{} case {i} {a:?} at {k}: {b} < {later}",
                        s.name()
                    );
                }
            }
        }
        assert!(compared > 10_000, "{compared}");
    }

    #[test]
    fn a_move_s_modal_bound_holds_on_every_later_grid_point() {
        // |y_j(k′) − D| from the grid step response convolved directly, against the
        // bound from the move's own modal sums, for every sweep value.
        let m = 3;
        let (mut checked, mut proofs, mut paired) = (0, 0, 0);
        for (s, i, cl) in judged_loops(m) {
            let grid = grid_of(&s, i);
            let n = s.horizon(&cl, 400).samples.min(900);
            // Longer inputs than the horizon: their prefix is used.
            let steps = s.grid_steps(&cl, grid, n, None, &s.step_inputs(n + 37));
            for a in Arch::ALL {
                let (Some(tail), Some(step)) = (s.phase_tail(&cl, a, grid), &steps[a]) else {
                    continue;
                };
                for t in s.trajectories().iter().step_by(5) {
                    let taps = Taps::of(t);
                    let d = t.distance;
                    let bound = tail.after_move(taps.reversed(), d, 1e-3 * d.abs());
                    let inc: Vec<f64> = taps.reversed().iter().rev().copied().collect();
                    paired += bound.pairs();
                    let level = 0.02 * d.abs();
                    let proven = bound.first_below(level, n - 1);
                    let mut later = 0.0_f64;
                    for k in (0..n).rev() {
                        for j in 0..m {
                            let y: f64 = inc
                                .iter()
                                .enumerate()
                                .take_while(|(l, _)| *l <= k)
                                .map(|(l, dy)| dy * step.phase(j)[k - l])
                                .sum();
                            later = later.max((y - d).abs());
                        }
                        // Up to the simulation's rounding, carried by the move's increments.
                        let b = bound.bound(k) + step.rounding * taps.variation;
                        assert!(
                            b >= later * (1.0 - 1e-9),
                            "{} case {i} {a:?} Tm {} at {k}: {b} < {later}",
                            s.name(),
                            t.duration
                        );
                        checked += usize::from(b.is_finite());
                        // From the first sample the move's sums prove, none is outside.
                        if proven.is_some_and(|p| k >= p) {
                            let off = later - step.rounding * taps.variation;
                            assert!(
                                off <= level,
                                "{} case {i} {a:?} Tm {} from {proven:?}: {later} at {k}",
                                s.name(),
                                t.duration
                            );
                            proofs += 1;
                        }
                    }
                }
            }
        }
        assert!(checked > 10_000, "{checked}");
        assert!(proofs > 1000, "{proofs}");
        // The wafer stage's detuned mode puts a feedforward pole beside the loop's.
        assert!(paired > 0);
    }

    #[test]
    fn the_judge_runs_on_a_proven_short_horizon_and_declines_an_unproven_end() {
        // The shipped continuous benches' nominal loops are judged on a horizon their
        // modal sums prove, far shorter than the rule's.
        let mut short = 0;
        for (s, i, cl) in judged_loops(10) {
            let grid = grid_of(&s, i);
            let taps: Vec<Taps> = s.trajectories().iter().map(Taps::of).collect();
            let longest = s
                .trajectories()
                .iter()
                .map(crate::seek::Trajectory::length)
                .max()
                .unwrap_or(0);
            let rule = s.horizon(&cl, longest);
            let tails = crate::inverse::PerArch::from_fn(|a| s.phase_tail(&cl, a, grid));
            if let Some((h, _)) = s.short_between(&tails, &taps, &rule) {
                assert!(h.samples < rule.samples);
                short += 1;
            }
        }
        assert!(short >= 8, "{short}");
        // A grid known past its end only to within the whole band: no proof point, so
        // the scan declines rather than call the seek settled.
        let fine: Vec<f64> = (0..40).map(|k| 1.0 - 0.5_f64.powi(k)).collect();
        let t = crate::seek::Trajectory {
            profile: crate::seek::Profile::BANG_BANG,
            distance: 1.0,
            duration: 0.0,
        };
        let h = crate::seek::Horizon {
            samples: 40,
            rho: 0.5,
            decay_samples: 40,
            capped: false,
        };
        let loose = PhaseGrid::with_beyond(&fine, 1, Some(0.5));
        assert_eq!(
            loose.settle(1e-15, &Taps::of(&t), 0.05, &h, None, &mut 0),
            None
        );
        // Known to within 1e-9 past its end, it is judged as on a long horizon: the
        // sample after the last exit (at 1 − 0.5⁴, the step arriving at sample 1).
        let tight = PhaseGrid::with_beyond(&fine, 1, Some(1e-9));
        assert_eq!(
            tight.settle(1e-15, &Taps::of(&t), 0.05, &h, None, &mut 0),
            Some(Some(6.0))
        );
    }

    #[test]
    fn the_shortcut_between_the_samples_is_the_direct_judge() {
        let mut compared = 0;
        for id in JUDGED {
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
