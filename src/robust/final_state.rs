//! The design space's final-state methods as design points of PI's architecture: each
//! method at every `N` the sweep's values give (in samples, from the model's shortest
//! `N`), judged on the same members, objective and limits as the profiles
//! ([`crate::feedforward::FeedforwardRun::design_points`]).
//!
//! `N` has a hard end, the model's shortest (its order plus its delayed inputs), so the
//! search does not stop where the objective first stops improving (it need not be
//! monotone in `N`: a plateau can hide a better `N` below it): below the sweep's shortest
//! `N` it goes on by the sweep's own step down to the model's shortest, and stops early
//! only where the actuator limit binds, a whole block of shorter `N` over it.

use super::{
    Candidate, Column, EXTENSION_BLOCK, MAX_EXTENSION, MemberDesign, RobustDesign, RobustSearch,
    rank::arch_design,
};
use crate::{
    error::{Error, Result},
    feedforward::{FeedforwardRun, Options},
    inverse::{Arch, final_state::FscMethod},
    limits::MAX_FSC_STEPS,
    population::{MemberStatus, Progress},
};

/// What a design's final-state methods searched.
#[derive(Debug, Clone, PartialEq)]
pub struct FinalStateSearch {
    /// The methods, each a family of PI's points with `N` its parameter.
    pub methods: Vec<FscMethod>,
    /// The model's shortest `N` (`None` when the methods could not be judged).
    pub shortest: Option<usize>,
    /// The `N` judged, shortest first.
    pub steps: Vec<usize>,
    /// `N` added below the sweep's shortest, down to the model's shortest or until the
    /// limit bound (empty when the sweep reached the model's shortest).
    pub extended: Vec<usize>,
    /// Why the methods were not judged (`None`: they were).
    pub left_out: Option<String>,
}

impl<'a> RobustSearch<'a> {
    /// The final-state run the design judges its methods with: through the loop, on the
    /// design's grid.
    fn final_state_run(self) -> Result<FeedforwardRun<'a>> {
        FeedforwardRun::new(
            self.study,
            Options {
                intersample: self.study.intersample(),
                open_loop: false,
            },
        )
    }

    /// The work of the final-state points over `count` members (0 without methods).
    pub(super) fn final_state_work(self, count: usize) -> f64 {
        let methods = &self.study.design_space().final_state;
        if methods.is_empty() {
            return 0.0;
        }
        let tu = self.study.time_unit();
        let steps: Vec<usize> = self
            .study
            .sweep_values()
            .iter()
            .map(|v| (v * tu).round() as usize)
            .filter(|&n| n <= MAX_FSC_STEPS)
            .collect();
        self.final_state_run()
            .map_or(0.0, |run| run.design_work(count, methods, &steps))
    }

    /// The final-state points at `values` (sweep values) added to PI's design, and what
    /// was searched in [`RobustDesign::final_state`] (with why, where they could not be
    /// judged); `None` when `progress` was cancelled.
    pub(super) fn add_final_state(
        self,
        design: &mut RobustDesign,
        members: &[MemberDesign],
        values: &[f64],
        progress: &Progress,
    ) -> Option<()> {
        let mut search = FinalStateSearch {
            methods: self.study.design_space().final_state.clone(),
            shortest: None,
            steps: Vec::new(),
            extended: Vec::new(),
            left_out: None,
        };
        match self.judge_final_state(design, members, values, progress, &mut search) {
            Ok(Some(())) => {}
            Ok(None) => return None,
            Err(e) => search.left_out = Some(e.to_string()),
        }
        design.final_state = Some(search);
        Some(())
    }

    fn judge_final_state(
        self,
        design: &mut RobustDesign,
        members: &[MemberDesign],
        values: &[f64],
        progress: &Progress,
        search: &mut FinalStateSearch,
    ) -> Result<Option<()>> {
        let run = self.final_state_run()?;
        let shortest = run.shortest_steps()?;
        search.shortest = Some(shortest);
        let tu = self.study.time_unit();
        let methods = search.methods.clone();
        let mut steps = Vec::new();
        for &v in values {
            let n = (v * tu).round();
            if n >= shortest as f64 && n <= MAX_FSC_STEPS as f64 {
                steps.push(n as usize);
            } else {
                for &m in &methods {
                    design.unreachable.push((Candidate::FinalState(m), v));
                }
            }
        }
        steps.sort_unstable();
        steps.dedup();
        if steps.is_empty() {
            return Err(Error::Invalid {
                what: "the design's final-state methods".into(),
                why: format!("no sweep value reaches the model's shortest N = {shortest} samples"),
            });
        }
        let stable: Vec<bool> = members
            .iter()
            .map(|m| m.status == MemberStatus::Swept)
            .collect();
        let space = self.study.design_space();
        let per_sample = self.study.intersample();
        let mut pi = design.arch[Arch::Pi].points.clone();
        let mut judged_from = pi.len();
        // The sweep's own step in N (at least one sample).
        let step = match steps[..] {
            [.., a, b] => b - a,
            _ => 1,
        }
        .max(1);
        let mut block = steps;
        loop {
            let Some(found) = run.design_points(&stable, &methods, &block, progress)? else {
                return Ok(None);
            };
            for (m, n, _) in &found.skipped {
                design
                    .unreachable
                    .push((Candidate::FinalState(*m), *n as f64 / tu));
            }
            for mut c in found.columns {
                let peak = |x: &[f64]| {
                    x.iter()
                        .filter(|v| !v.is_nan())
                        .fold(0.0, |a: f64, &b| a.max(b))
                };
                let peak_u = peak(&c.peak_u);
                let peak_du = space.slew_limit.is_some().then(|| peak(&c.peak_du));
                let at = Column {
                    candidate: Candidate::FinalState(c.method),
                    value: c.steps as f64 / tu,
                    steps: Some(c.steps),
                };
                pi.push(at.point(space, per_sample, &mut c.ta, peak_u, peak_du));
            }
            // The limit binds once no method has a point within it in the block judged
            // (a shorter N only asks more of the actuator).
            let bound = !pi[judged_from..]
                .iter()
                .any(|p| p.within_limit && p.objective.is_some());
            judged_from = pi.len();
            search.steps.extend(&block);
            search.steps.sort_unstable();
            let low = search.steps[0];
            let more: Vec<usize> = (1..=EXTENSION_BLOCK)
                .filter_map(|k| low.checked_sub(k * step))
                .filter(|&n| n >= shortest)
                .collect();
            let go_on = !more.is_empty() && search.extended.len() < MAX_EXTENSION && !bound;
            if !go_on {
                design.arch[Arch::Pi] = arch_design(pi);
                return Ok(Some(()));
            }
            search.extended.extend(&more);
            block = more;
        }
    }
}
