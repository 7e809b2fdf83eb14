//! Uncertain plant populations: members drawn around the nominal, each swept with PI and
//! CLI, summarized the way a design review reads them.
//!
//! - [`PopulationRun`]: the entry point: a study's design against a population's members.
//! - [`stats`]: percentiles and the CLI-against-PI comparison.
//!
//! What a population draws (distributions, variant tables, reproducible members) is the
//! plant family's ([`crate::family`]).
//!
//! The inverse filters are the nominal's, built once; a member costs its closed-loop poles,
//! two step responses and the sweep's convolutions ([`crate::study::sweep`]), so its settle times
//! are those of DESIGN's horizon rule, sample for sample. A run reports its progress and
//! stops at the next member when asked to ([`Progress`]).

pub mod stats;

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use rayon::prelude::*;

pub use stats::{ArchStats, Comparison, GridStats};

use crate::{
    error::Error,
    family::Population,
    inverse::{Arch, PerArch},
    seek::SettleTime,
    study::{
        CaseLoop, Study,
        convolution::{StepInputs, Taps},
        sweep::Workspace,
    },
};

/// How a member came out.
#[derive(Debug, Clone, PartialEq)]
pub enum MemberStatus {
    /// Its loop is stable and it was swept.
    Swept,
    /// Its closed loop is unstable: it never settles.
    Unstable,
    /// The draw gave no valid plant (the reason; boxed, so that the common members stay
    /// small in a population of millions).
    Invalid(Box<Error>),
}

/// One member's results.
#[derive(Debug, Clone, PartialEq)]
pub struct MemberResult {
    /// Index.
    pub index: usize,
    /// What was drawn.
    pub params: Vec<(crate::family::ParamId, f64)>,
    /// Swept, unstable, or invalid.
    pub status: MemberStatus,
    /// Minimum `ta` over the sweep per architecture (`NotSettled`: never settles).
    pub min: PerArch<SettleTime>,
    /// `ta` at the chosen sweep value per architecture.
    pub at_value: PerArch<SettleTime>,
    /// Judged between the samples too (the bench's `intersample` above 1): the member's
    /// verdicts on the grid, or why it is judged at the samples only; `None` at one
    /// point per sample, or for a member that was not swept.
    pub between: Option<Box<Result<MemberBetween, String>>>,
}

/// A member judged on the head between the samples: per architecture, settle times in
/// samples on the grid (`None`: never settles).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MemberBetween {
    /// Grid points per sample.
    pub per_sample: usize,
    /// The shortest over the sweep.
    pub min: PerArch<Option<f64>>,
    /// At the chosen sweep value.
    pub at_value: PerArch<Option<f64>>,
}

/// The population's results.
#[derive(Debug, Clone, PartialEq)]
pub struct PopulationResult {
    /// The sweep value `at_value` refers to (normalized units).
    pub value: f64,
    /// Every member, in index order (shared with the report that lists them, so that a
    /// population of millions is never held twice).
    pub members: std::sync::Arc<Vec<MemberResult>>,
    /// Statistics of the minimum `ta`.
    pub min_stats: PerArch<ArchStats>,
    /// Statistics of `ta` at `value`.
    pub value_stats: PerArch<ArchStats>,
    /// CLI's minimum `ta` against PI's.
    pub cli_vs_pi: Comparison,
    /// The members judged between the samples too, if the run judged them.
    pub between: Option<PopulationBetween>,
}

/// A population's settle times judged between the samples.
#[derive(Debug, Clone, PartialEq)]
pub struct PopulationBetween {
    /// Grid points per sample (`None`: no member could be judged between the samples).
    pub per_sample: Option<usize>,
    /// Swept members judged at the samples only (no continuous model, or one that is
    /// not their plant), and the first one's reason.
    pub at_samples_only: (usize, Option<String>),
    /// Statistics of the minimum `ta` over the judged members.
    pub min_stats: PerArch<GridStats>,
    /// Statistics of `ta` at the run's value.
    pub value_stats: PerArch<GridStats>,
}

impl PopulationResult {
    /// Indices of members that are unstable or never settle with either architecture.
    pub fn troubled(&self) -> Vec<usize> {
        self.members
            .iter()
            .filter(|m| m.status != MemberStatus::Swept || m.min.values().any(|t| !t.is_settled()))
            .map(|m| m.index)
            .collect()
    }

    /// The member with the worst minimum `ta` for `arch` (first on ties).
    pub fn worst(&self, arch: Arch) -> Option<&MemberResult> {
        self.members
            .iter()
            .max_by(|x, y| x.min[arch].cmp(&y.min[arch]).then(y.index.cmp(&x.index)))
    }

    /// The summary of `members` (in index order) at sweep value `value`: what a run
    /// reports, whether its members ran here or were merged from shards.
    pub fn from_members(value: f64, members: Vec<MemberResult>) -> Self {
        Self::summarize(value, members)
    }

    fn summarize(value: f64, members: Vec<MemberResult>) -> Self {
        let stats = |f: &dyn Fn(&MemberResult) -> PerArch<SettleTime>| {
            PerArch::from_fn(|a| ArchStats::of_owned(members.iter().map(|m| f(m)[a]).collect()))
        };
        let min_stats = stats(&|m| m.min);
        let value_stats = stats(&|m| m.at_value);
        let mut cli_vs_pi = Comparison::default();
        for m in &members {
            cli_vs_pi.count((m.status == MemberStatus::Swept).then_some((m.min.pi, m.min.cli)));
        }
        let between = Self::summarize_between(&members);
        Self {
            value,
            members: std::sync::Arc::new(members),
            min_stats,
            value_stats,
            cli_vs_pi,
            between,
        }
    }

    fn summarize_between(members: &[MemberResult]) -> Option<PopulationBetween> {
        let judged: Vec<&MemberBetween> = members
            .iter()
            .filter_map(|m| m.between.as_deref()?.as_ref().ok())
            .collect();
        let refused: Vec<&String> = members
            .iter()
            .filter_map(|m| m.between.as_deref()?.as_ref().err())
            .collect();
        if judged.is_empty() && refused.is_empty() {
            return None;
        }
        let per_sample = judged.first().map(|m| m.per_sample);
        let stats = |f: &dyn Fn(&MemberBetween) -> PerArch<Option<f64>>| {
            PerArch::from_fn(|a| GridStats::of(&judged.iter().map(|m| f(m)[a]).collect::<Vec<_>>()))
        };
        Some(PopulationBetween {
            per_sample,
            at_samples_only: (refused.len(), refused.first().map(|s| (*s).clone())),
            min_stats: stats(&|m| m.min),
            value_stats: stats(&|m| m.at_value),
        })
    }
}

/// Progress of a population run, shared with whoever watches it: members done, and a flag
/// that stops the run before its next member.
#[derive(Debug, Default)]
pub struct Progress {
    done: AtomicUsize,
    cancelled: AtomicBool,
}

impl Progress {
    /// Members finished so far.
    pub fn done(&self) -> usize {
        self.done.load(Ordering::Relaxed)
    }

    /// Ask the run to stop; members under way finish, no new one starts.
    pub fn cancel(&self) {
        self.cancelled.store(true, Ordering::Relaxed);
    }

    /// True once [`Progress::cancel`] was called.
    pub fn is_cancelled(&self) -> bool {
        self.cancelled.load(Ordering::Relaxed)
    }

    /// Before a member: false when the run was cancelled.
    pub(crate) fn may_start(&self) -> bool {
        !self.is_cancelled()
    }

    /// After a member: count it; false when the run was cancelled meanwhile.
    pub(crate) fn tick(&self) -> bool {
        self.done.fetch_add(1, Ordering::Relaxed);
        !self.is_cancelled()
    }
}

/// The loop of a member's plant with `comp` when it is stable, else how the member came
/// out: invalid (no plant, or no loop) or unstable.
pub(crate) fn stable_loop(
    plant: crate::error::Result<crate::lti::Zpk>,
    design: &crate::inverse::Design,
) -> Result<CaseLoop, MemberStatus> {
    // A member is near the nominal: its poles are refined from the nominal loop's.
    let cl = plant
        .and_then(|p| {
            let c = design.compensator_for("the population's loops")?;
            CaseLoop::near(&p, c, design.nominal_loop_poles())
        })
        .map_err(|e| MemberStatus::Invalid(Box::new(e)))?;
    if cl.is_stable() {
        Ok(cl)
    } else {
        Err(MemberStatus::Unstable)
    }
}

/// Members swept to estimate a population's work.
pub const PILOT_MEMBERS: usize = 8;

/// The work of `count` members, estimated from the first ones (up to [`PILOT_MEMBERS`],
/// each run once by `run`): their mean work times `count`.
pub(crate) fn pilot_work(count: usize, run: impl Fn(usize, &mut Workspace) + Sync) -> f64 {
    let pilots = count.clamp(1, PILOT_MEMBERS);
    let total: u64 = (0..pilots)
        .into_par_iter()
        .map(|i| {
            let mut ws = Workspace::default();
            run(i, &mut ws);
            ws.work()
        })
        .sum();
    total as f64 / pilots as f64 * count as f64
}

/// What every member of a run shares.
struct RunShared {
    taps: Vec<Taps>,
    longest: usize,
    index: usize,
    inputs: StepInputs,
}

/// A population run: the study's design (its nominal inverse filters, built once) against
/// the members of `pop`, each with both architectures over the study's sweep.
#[derive(Debug, Clone, Copy)]
pub struct PopulationRun<'a> {
    study: &'a Study,
    pop: &'a Population,
}

impl<'a> PopulationRun<'a> {
    /// The run of `study`'s design on the members of `pop`.
    pub fn new(study: &'a Study, pop: &'a Population) -> Self {
        Self { study, pop }
    }

    /// The run of `study`'s design on its own population (`None` when it declares none).
    pub fn of(study: &'a Study) -> Option<Self> {
        Some(Self::new(study, study.population()?))
    }

    /// Sweep members `0..count` with both architectures; `at_value` is reported at the
    /// sweep value of index `index`.
    pub fn run(&self, count: usize, index: usize) -> PopulationResult {
        let shared = self.shared(index);
        let members = (0..count)
            .into_par_iter()
            .map_init(Workspace::default, |ws, i| {
                self.member_result(&shared, i, ws)
            })
            .collect();
        PopulationResult::summarize(self.study.population_value(shared.index), members)
    }

    /// [`PopulationRun::run`] watched by `progress`: `None` when it was cancelled before
    /// every member ran.
    pub fn run_with(
        &self,
        count: usize,
        index: usize,
        progress: &Progress,
    ) -> Option<PopulationResult> {
        let shared = self.shared(index);
        // Collected by index into one exact allocation, then unwrapped in place: a
        // population of millions is held once (an `Option<Vec<_>>` collect would gather
        // chunks and copy them).
        let members: Vec<Option<MemberResult>> = (0..count)
            .into_par_iter()
            .map_init(Workspace::default, |ws, i| {
                if !progress.may_start() {
                    return None;
                }
                let m = self.member_result(&shared, i, ws);
                progress.tick().then_some(m)
            })
            .collect();
        let members: Option<Vec<MemberResult>> = members.into_iter().collect();
        members.map(|m| PopulationResult::summarize(self.study.population_value(shared.index), m))
    }

    /// Members `range` (each from its own random stream, so a slice gives the members a
    /// whole run gives), `at_value` at the sweep value of index `index`.
    pub fn members(&self, range: std::ops::Range<usize>, index: usize) -> Vec<MemberResult> {
        let shared = self.shared(index);
        range
            .into_par_iter()
            .map_init(Workspace::default, |ws, i| {
                self.member_result(&shared, i, ws)
            })
            .collect()
    }

    /// The work of running `count` members ([`Workspace::work`]'s unit): the mean of the
    /// first members' (up to [`PILOT_MEMBERS`], each swept once here) times `count`.
    /// Deterministic: members are drawn from the preset's seed.
    pub fn work(&self, count: usize) -> f64 {
        let shared = self.shared(self.study.sweep_values().len().saturating_sub(1));
        pilot_work(count, |i, ws| {
            self.member_result(&shared, i, ws);
        })
    }

    /// [`PopulationRun::work`] held to `budget`: the estimate, or why it is refused.
    pub fn within(&self, count: usize, budget: f64) -> crate::error::Result<f64> {
        let work = self.work(count);
        if work <= budget {
            Ok(work)
        } else {
            Err(Error::OverBudget {
                what: format!("the population of {:?}", self.study.name()),
                members: count,
                per_member: work / count.max(1) as f64,
                work,
                budget,
            })
        }
    }

    /// Every settle time of member `index` (per architecture and sweep value), or why
    /// there are none: the same computation as [`PopulationRun::run`], one member at a
    /// time.
    pub fn member_sweep(&self, index: usize) -> Result<PerArch<Vec<SettleTime>>, MemberStatus> {
        let s = self.study;
        let trajectories = s.trajectories();
        let longest = crate::study::longest(&trajectories);
        let taps: Vec<Taps> = trajectories.iter().map(Taps::of).collect();
        let cl = self
            .pop
            .member(index, s.family(), s.fs())
            .plant
            .map_or_else(
                |e| Err(MemberStatus::Invalid(Box::new(e))),
                |p| stable_loop(Ok(p), s.design()),
            )?;
        let horizon = s.horizon(&cl, longest);
        let inputs = s.step_inputs(horizon.samples);
        Ok(s.sweep_both_with(&cl, &taps, &horizon, &inputs, &mut Workspace::default()))
    }

    fn shared(&self, index: usize) -> RunShared {
        let s = self.study;
        let trajectories = s.trajectories();
        RunShared {
            longest: crate::study::longest(&trajectories),
            taps: trajectories.iter().map(Taps::of).collect(),
            index: index.min(s.sweep_values().len().saturating_sub(1)),
            // The feedforward inputs are the nominal's: computed once, to the horizon cap.
            inputs: s.step_inputs(crate::limits::HORIZON_CAP),
        }
    }

    fn member_result(&self, sh: &RunShared, index: usize, ws: &mut Workspace) -> MemberResult {
        let s = self.study;
        let member = self.pop.member(index, s.family(), s.fs());
        let never = PerArch::new(SettleTime::NotSettled, SettleTime::NotSettled);
        let mut out = MemberResult {
            index,
            params: member.params,
            status: MemberStatus::Swept,
            min: never,
            at_value: never,
            between: None,
        };
        let cl = match stable_loop(member.plant, s.design()) {
            Ok(cl) => cl,
            Err(status) => {
                out.status = status;
                return out;
            }
        };
        let horizon = s.horizon(&cl, sh.longest);
        let before = ws.work();
        let ta = s.sweep_both_with(&cl, &sh.taps, &horizon, &sh.inputs, ws);
        // NotSettled sorts above every settle time, so the minimum is the best settled one.
        out.min = ta
            .as_ref()
            .map(|t| t.iter().copied().min().unwrap_or(SettleTime::NotSettled));
        out.at_value = ta.map(|t| t.get(sh.index).copied().unwrap_or(SettleTime::NotSettled));
        if s.intersample() > 1 {
            // The judge between the samples costs about one more sampled sweep on the
            // shipped presets at M = 10 (docs/benchmarks.md), more where its short horizon
            // cannot be proven: M keeps the estimate on the safe side.
            ws.add_work((ws.work() - before).saturating_mul(s.intersample() as u64));
            out.between = Some(Box::new(self.between(&cl, index, sh.index, &sh.inputs)));
        }
        out
    }

    /// Member `index`'s loop `cl` judged between the samples, or why it is judged at
    /// them only; `at` is the chosen sweep value's index, `inputs` the shared unit-step
    /// inputs.
    fn between(
        &self,
        cl: &CaseLoop,
        index: usize,
        at: usize,
        inputs: &StepInputs,
    ) -> Result<MemberBetween, String> {
        let s = self.study;
        let family = self.pop.member_family(index, s.family(), s.fs()).ok();
        let grid = s.grid_for(family.as_ref(), &cl.plant)?;
        let t = s.loop_between(cl, &grid, inputs);
        Ok(MemberBetween {
            per_sample: s.intersample(),
            min: t.as_ref().map(|v| {
                v.iter()
                    .flatten()
                    .copied()
                    .fold(None, |a: Option<f64>, x| Some(a.map_or(x, |a| a.min(x))))
            }),
            at_value: t.map(|v| v.get(at).copied().flatten()),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cancelled_progress_stops_before_the_next_member() {
        let p = Progress::default();
        assert!(p.may_start() && p.tick());
        p.cancel();
        assert!(!p.may_start());
        assert_eq!(p.done(), 1);
    }
}
