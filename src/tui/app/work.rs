//! The population, design and learning screens' work: run at once when small, else the
//! job to start in the background (screen 8's is in `final_state`).

use super::{ADAPT_NOISE, ADAPT_SEEKS, App, INLINE_MEMBER_POINTS, refusal};
use crate::tui::{jobs::Start, results::Work};
use crate::{adapt::Adaptation, population::PopulationRun, robust::RobustSearch};

impl App {
    /// Run the population (if the preset declares one and it has not run for the
    /// current sweep value): small ones at once; for large ones, the job to start in the
    /// background.
    pub fn ensure_population(&mut self) -> Option<Start> {
        let index = self.selection.sweep_index;
        let r = self.results.as_mut()?;
        match &r.population {
            Work::Done(p) if p.index == index => return None,
            Work::Refused(_) => return None,
            Work::Running(j) if j.index == Some(index) => return None,
            _ => {}
        }
        let pop = r.study.population().cloned()?;
        let count = pop.count;
        if let Err(e) = PopulationRun::new(&r.study, &pop).within(count, self.budget) {
            let why = refusal(&e);
            self.status = Some(format!("population: {why}"));
            r.population = Work::Refused(why);
            return None;
        }
        if count.saturating_mul(r.study.sweep_values().len()) <= INLINE_MEMBER_POINTS {
            r.population = Work::Done(crate::tui::jobs::PopulationDone {
                index,
                result: PopulationRun::new(&r.study, &pop).run(count, index),
            });
            return None;
        }
        self.status = Some(format!("population: running {count} members on all cores…"));
        Some(Start::Population {
            study: r.study.clone(),
            pop: Box::new(pop),
            count,
            index,
        })
    }

    /// Run the robust design (if it has not run for this study): small ones at once; for
    /// large ones, the job to start in the background.
    pub fn ensure_design(&mut self) -> Option<Start> {
        let r = self.results.as_mut()?;
        if !matches!(r.design, Work::NotRun) {
            return None;
        }
        let count = r.study.design_members();
        let work = RobustSearch::new(&r.study).work(count);
        if work > self.budget {
            let why = refusal(&crate::error::Error::OverBudget {
                what: "the robust design".into(),
                members: count,
                per_member: work / count.max(1) as f64,
                work,
                budget: self.budget,
            });
            self.status = Some(format!("design: {why}"));
            r.design = Work::Refused(why);
            return None;
        }
        let points = r.study.design_space().profiles.len() * r.study.sweep_values().len();
        if count.saturating_mul(points) <= INLINE_MEMBER_POINTS {
            r.design = Work::Done(RobustSearch::new(&r.study).run(count));
            return None;
        }
        self.status = Some(format!("design: running {count} members on all cores…"));
        Some(Start::Design {
            study: r.study.clone(),
            count,
        })
    }

    /// Run the seeks that learn on the selected case at the selected sweep value, if
    /// they have not run for them ([`ADAPT_SEEKS`] seeks, noise [`ADAPT_NOISE`] of the
    /// move, the model learner, the model learner choosing td as well, and ILC).
    pub fn ensure_adapt(&mut self) {
        let (case, index) = (self.selection.case, self.selection.sweep_index);
        let Some(r) = self.results.as_mut() else {
            return;
        };
        if r.adapt
            .as_ref()
            .is_some_and(|(c, i, _)| (*c, *i) == (case, index))
        {
            return;
        }
        let (Some(c), Some(&value)) =
            (r.study.cases().get(case), r.study.sweep_values().get(index))
        else {
            return;
        };
        let opts = crate::adapt::AdaptOptions {
            seeks: ADAPT_SEEKS,
            noise: ADAPT_NOISE * r.study.distance().abs(),
            seed: 1,
            learners: vec![
                crate::adapt::Learner::Model,
                crate::adapt::Learner::ModelTd,
                crate::adapt::Learner::Ilc,
            ],
            value,
            keep_signals: true,
        };
        let plant = c.plant.clone();
        // A population member opened as a case: its drawn parameters are the truth, and
        // it draws its own noise as in the population's run.
        let member = r.member_cases.iter().find(|(c, _)| *c == case).map(|m| m.1);
        let opts = crate::adapt::AdaptOptions {
            seed: member.map_or(opts.seed, |m| crate::adapt::member_seed(opts.seed, m)),
            ..opts
        };
        let result = Adaptation::new(&r.study).and_then(|ctx| {
            let truth = member
                .and_then(|m| r.study.population_member(m))
                .and_then(|m| ctx.values_of(&m.params));
            let grid = r
                .study
                .case_grid(case)
                .filter(|_| r.study.intersample() > 1)
                .cloned();
            ctx.run_judged(&plant, grid, truth, &opts)
        });
        r.adapt = Some((case, index, result));
    }
}
