//! Robust design: the profile, its shape parameter and the desired settle time that
//! minimize a statistic of the members' settle times, per architecture (the paper's `F`,
//! chosen for a population of drives rather than for one model).
//!
//! Every system between `yd` and `y` (and `u`) is linear and starts at rest, so each
//! member's two unit-step responses serve every design point: settle times come from the
//! sweep's convolution ([`crate::study::convolution`]) with its checks and its fallback to direct
//! simulation, peak `|u|` from [`peak_by_convolution`], the largest over the members
//! taken without scanning those a bound proves cannot raise it ([`peaks`]). The
//! objective is then a statistic over the members of exact settle times; nothing is
//! sampled or fitted.
//!
//! The members are the population's (or the bench's cases when it has none). A member
//! whose loop is unstable or whose draw is invalid never settles; it counts in the
//! objective as "not settled" and not in peak `|u|`.

use rayon::prelude::*;

mod candidate;
mod final_state;
mod member;
mod peaks;
mod rank;

pub use candidate::Candidate;
pub use final_state::FinalStateSearch;
use member::MemberDesign;
use rank::arch_design;

use crate::{
    inverse::{Arch, PerArch},
    population::{MemberStatus, Progress},
    seek::{Profile, Trajectory},
    study::{
        Objective, Study,
        convolution::{StepInputs, Taps},
        design_space::NOT_SETTLED,
        sweep::Workspace,
    },
};

/// The robust design search on a study: every profile of its design space at every
/// sweep value, judged over its members (the population's, or its cases without one).
#[derive(Debug, Clone, Copy)]
pub struct RobustSearch<'a> {
    study: &'a Study,
}

/// One design point: a profile (or a final-state input) at a sweep value, judged over
/// the members.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignPoint {
    /// The profile, or the final-state method.
    pub candidate: Candidate,
    /// The sweep value (normalized units, of the study's kind); for a final-state input
    /// its steps `N` in those units.
    pub value: f64,
    /// A final-state input's steps `N` (`None` for a profile).
    pub steps: Option<usize>,
    /// The objective, samples (`None`: not settled).
    pub objective: Option<f64>,
    /// The other statistics in their tie-break order ([`Objective::tie_breaks`]),
    /// samples (`None`: not settled): equal objectives are told apart by these.
    pub tie_breaks: [Option<f64>; 2],
    /// Members that settle.
    pub settled: usize,
    /// The largest peak `|u|` of any stable member.
    pub peak_u: f64,
    /// The largest peak `|Δu|` (from one sample to the next) of any stable member, where
    /// the design has a slew limit.
    pub peak_du: Option<f64>,
    /// True when `peak_u` is within the actuator limit and `peak_du` within the slew
    /// limit (always, without them).
    pub within_limit: bool,
}

impl DesignPoint {
    /// The candidate's names, longest first ([`Candidate::names`]), a final-state
    /// input's with its steps (`fsc N=8`).
    pub fn names(&self) -> [String; 3] {
        let names = self.candidate.names();
        match self.steps {
            Some(n) => names.map(|s| format!("{s} N={n}")),
            None => names,
        }
    }
}

/// One architecture's design.
#[derive(Debug, Clone, PartialEq)]
pub struct ArchDesign {
    /// Every point, profile by profile, each at every sweep value (sweep order).
    pub points: Vec<DesignPoint>,
    /// The best point within the limit, if any settles.
    pub optimum: Option<usize>,
    /// The best point of each profile family (`Profile::family`), best first: the
    /// optimum's family first, then the runners-up.
    pub families: Vec<usize>,
    /// The points no other beats in both objective and peak `|u|`, by objective.
    pub pareto: Vec<usize>,
}

impl ArchDesign {
    /// The best bang-bang point, the paper's profile, if the space has it.
    pub fn bang_bang(&self) -> Option<&DesignPoint> {
        self.families
            .iter()
            .map(|&i| &self.points[i])
            .find(|p| p.candidate == Candidate::Profile(Profile::BANG_BANG))
    }

    /// The optimum.
    pub fn best(&self) -> Option<&DesignPoint> {
        self.optimum.map(|i| &self.points[i])
    }
}

/// A robust design's results.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustDesign {
    /// What was minimized.
    pub objective: Objective,
    /// The actuator limit applied.
    pub actuator_limit: Option<f64>,
    /// The slew limit applied.
    pub slew_limit: Option<f64>,
    /// True when the members are the population's, false for the bench's cases.
    pub over_population: bool,
    /// Members judged.
    pub members: usize,
    /// Members whose loop is unstable.
    pub unstable: usize,
    /// Members whose draw gave no valid plant.
    pub invalid: usize,
    /// Profiles and sweep values left out: the profile cannot reach that desired settle
    /// time (a shaper takes longer) or would exceed the trajectory limit; a final-state
    /// method's `N` below the model's shortest or one it cannot design.
    pub unreachable: Vec<(Candidate, f64)>,
    /// Per architecture.
    pub arch: PerArch<ArchDesign>,
    /// Sweep values the search added past the end of the sweep, because an optimum sat
    /// there with the objective still improving (empty when it did not need to).
    pub extended: Vec<f64>,
    /// Where the bench judges between the samples (`intersample` above 1): on how many
    /// points per sample, and how many members were judged there. `None` at the samples.
    pub between: Option<DesignBetween>,
    /// The final-state methods searched beside the profiles (`None`: the design space
    /// has none).
    pub final_state: Option<FinalStateSearch>,
}

/// A robust design judged between the samples: every settle time of a member with a
/// continuous model is its head's on a grid of `per_sample` points per sample
/// (`Study::loop_between`'s judge), so the statistics are in steps of `1/per_sample`.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignBetween {
    /// Grid points per sample.
    pub per_sample: usize,
    /// Stable members judged on the grid.
    pub judged: usize,
    /// Stable members judged at the samples only (no continuous model, or one that does
    /// not reproduce their samples), with the first one's reason.
    pub at_samples: usize,
    /// Why the first of those is judged at the samples.
    pub why_at_samples: Option<String>,
}

impl DesignShared {
    /// More points, after these.
    fn append(&mut self, more: DesignShared) {
        self.points.extend(more.points);
        self.taps.extend(more.taps);
        self.unreachable.extend(more.unreachable);
        self.longest = self.longest.max(more.longest);
    }
}

/// A design point's candidate and sweep value, before its members' column is summarized.
struct Column {
    candidate: Candidate,
    value: f64,
    steps: Option<usize>,
}

impl Column {
    /// The point of the members' settle times `column` (grid points of `1/per_sample`
    /// sample, reordered), peak `|u|` and peak `|Δu|` (with a slew limit).
    fn point(
        self,
        space: &crate::study::DesignSpace,
        per_sample: usize,
        column: &mut [u32],
        peak_u: f64,
        peak_du: Option<f64>,
    ) -> DesignPoint {
        // Settle times are kept in grid points: back to samples.
        let in_samples = |grid_points: f64| grid_points / per_sample as f64;
        let settled = column.iter().filter(|&&t| t != NOT_SETTLED).count();
        let mut ties = space
            .objective
            .tie_breaks()
            .map(|o| o.of(column).map(in_samples));
        let tie_breaks = [ties.next().flatten(), ties.next().flatten()];
        DesignPoint {
            candidate: self.candidate,
            value: self.value,
            steps: self.steps,
            objective: space.objective.of(column).map(in_samples),
            tie_breaks,
            settled,
            peak_u,
            peak_du,
            within_limit: space.actuator_limit.is_none_or(|l| peak_u <= l)
                && space
                    .slew_limit
                    .is_none_or(|l| peak_du.is_some_and(|d| d <= l)),
        }
    }
}

/// Most sweep values a design adds past the end of its sweep ([`RobustSearch::run_with`]).
pub const MAX_EXTENSION: usize = 64;
/// Sweep values added at a time.
pub const EXTENSION_BLOCK: usize = 4;
/// Design points summarized together ([`RobustSearch::summarize_points`]).
const POINT_BLOCK: usize = 16;

/// True when some architecture's optimum lies at the most aggressive of `values` with
/// the objective still improving there (it beats the best at every other value) and
/// within the actuator limit: the search would be decided by its own edge.
fn at_the_edge(d: &RobustDesign, values: &[f64]) -> bool {
    let Some(&last) = values.last() else {
        return false;
    };
    Arch::ALL.iter().any(|&a| {
        let arch = &d.arch[a];
        let Some(best) = arch.optimum.map(|i| &arch.points[i]) else {
            return false;
        };
        if best.value != last {
            return false;
        }
        // Strictly better than anything at a longer value: still improving.
        let elsewhere = arch
            .points
            .iter()
            .filter(|p| p.value != last && p.within_limit)
            .filter_map(|p| p.objective)
            .fold(f64::INFINITY, f64::min);
        best.objective.is_some_and(|o| o < elsewhere)
    })
}

/// What every member of a design run shares.
struct DesignShared {
    points: Vec<(Profile, f64)>,
    taps: Vec<Taps>,
    unreachable: Vec<(Candidate, f64)>,
    longest: usize,
    inputs: StepInputs,
}

impl<'a> RobustSearch<'a> {
    /// The search on `study`'s design space over its members.
    pub fn new(study: &'a Study) -> Self {
        Self { study }
    }

    /// The robust design over `count` members (of the population, or the bench's cases
    /// when it has none: then `count` is at most their number).
    pub fn run(&self, count: usize) -> RobustDesign {
        let progress = Progress::default();
        self.run_with(count, &progress)
            .unwrap_or_else(|| self.summarize_design(&self.design_shared(), &[]))
    }

    /// [`RobustSearch::run`] watched by `progress`: `None` when it was cancelled.
    ///
    /// The search is never decided by the edge of its own sweep: while an
    /// architecture's optimum sits at the sweep's most aggressive value, the sweep is
    /// continued by its own step in blocks of [`EXTENSION_BLOCK`] values (at most
    /// [`MAX_EXTENSION`] in all, and never to a value of zero or less) until the
    /// optimum moves inside, the actuator limit binds or nothing more can be reached;
    /// [`RobustDesign::extended`] lists the values added.
    pub fn run_with(&self, count: usize, progress: &Progress) -> Option<RobustDesign> {
        let count = self.design_count(count);
        // The sweep's pass counts each member once on `progress`; a pass over values
        // added past its end is watched for cancellation only, so a watcher's total
        // (the members times [`RobustSearch::passes`]) is never exceeded.
        let run = |shared: &DesignShared, counted: bool| -> Option<Vec<MemberDesign>> {
            (0..count)
                .into_par_iter()
                .map_init(Workspace::default, |ws, i| {
                    if progress.is_cancelled() {
                        return None;
                    }
                    let m = self.design_member(shared, i, ws);
                    if counted {
                        progress.tick().then_some(m)
                    } else {
                        (!progress.is_cancelled()).then_some(m)
                    }
                })
                .collect()
        };
        let mut values = self.study.sweep_values().to_vec();
        let mut shared = self.design_shared_for(&values);
        let mut members = run(&shared, true)?;
        let mut peaks = self.largest_peaks(&shared, &members);
        let mut points = self.summarize_points(&shared, &members, &peaks, 0);
        let mut design = self.assemble_design(&shared, &members, &points);
        let step = match values[..] {
            [.., a, b] => a - b,
            _ => 0.0,
        };
        let mut extended = Vec::new();
        while step > 0.0 && extended.len() < MAX_EXTENSION && at_the_edge(&design, &values) {
            let last = values[values.len() - 1];
            let block: Vec<f64> = (1..=EXTENSION_BLOCK)
                .map(|k| last - step * k as f64)
                .filter(|&v| v > 0.5 * step)
                .collect();
            let more = self.design_shared_for(&block);
            if more.points.is_empty() {
                break;
            }
            let more_members = run(&more, false)?;
            let more_peaks = self.largest_peaks(&more, &more_members);
            for a in Arch::ALL {
                peaks[a].extend(&more_peaks[a]);
            }
            shared.append(more);
            for (m, extra) in members.iter_mut().zip(&more_members) {
                m.append(extra);
            }
            values.extend(&block);
            extended.extend(&block);
            // The earlier points' columns are unchanged: only the new ones are summarized.
            let more_points = self.summarize_points(&shared, &members, &peaks, points.pi.len());
            for a in Arch::ALL {
                points[a].extend(more_points[a].iter().cloned());
            }
            design = self.assemble_design(&shared, &members, &points);
        }
        design.extended = extended;
        if !self.study.design_space().final_state.is_empty() {
            // At the sweep's own values: the final-state methods extend their own way.
            self.add_final_state(&mut design, &members, self.study.sweep_values(), progress)?;
        }
        Some(design)
    }

    /// The work of a design over `count` members ([`Workspace::work`]'s unit), estimated
    /// from the first members as [`crate::population::PopulationRun::work`] does.
    pub fn work(&self, count: usize) -> f64 {
        let shared = self.design_shared();
        let count = self.design_count(count);
        crate::population::pilot_work(count, |i, ws| {
            self.design_member(&shared, i, ws);
        }) + self.final_state_work(count)
    }

    /// Passes over the members a run counts on its progress, for a watcher's total: the
    /// profiles', and the final-state methods' where the space has them (a pass over
    /// values added past the sweep is not counted).
    pub fn passes(&self) -> usize {
        1 + usize::from(!self.study.design_space().final_state.is_empty())
    }

    fn design_count(self, count: usize) -> usize {
        if self.study.population().is_some() {
            count
        } else {
            count.min(self.study.cases().len())
        }
    }

    fn design_shared(self) -> DesignShared {
        self.design_shared_for(self.study.sweep_values())
    }

    /// The design points of every profile at `values`.
    fn design_shared_for(self, values: &[f64]) -> DesignShared {
        let mut shared = DesignShared {
            points: Vec::new(),
            taps: Vec::new(),
            unreachable: Vec::new(),
            longest: 0,
            inputs: self.study.step_inputs(crate::limits::HORIZON_CAP),
        };
        // Each point's duration is a bisection over the shaped profile: on all cores.
        let grid: Vec<(Profile, f64)> = self
            .study
            .design_space()
            .profiles
            .iter()
            .flat_map(|&profile| values.iter().map(move |&v| (profile, v)))
            .collect();
        let trajectories: Vec<Trajectory> = grid
            .par_iter()
            .map(|&(profile, v)| self.study.trajectory_with(profile, v))
            .collect();
        for (point, t) in grid.into_iter().zip(trajectories) {
            let length = point.0.length(t.duration);
            if t.duration.is_finite() && length <= crate::limits::MAX_TRAJECTORY_SAMPLES {
                shared.points.push(point);
                shared.longest = shared.longest.max(t.length());
                shared.taps.push(Taps::of(&t));
            } else {
                shared.unreachable.push((point.0.into(), point.1));
            }
        }
        shared
    }

    fn summarize_design(self, sh: &DesignShared, members: &[MemberDesign]) -> RobustDesign {
        let peaks = self.largest_peaks(sh, members);
        let points = self.summarize_points(sh, members, &peaks, 0);
        self.assemble_design(sh, members, &points)
    }

    /// The design from its points' summaries ([`RobustSearch::summarize_points`]).
    fn assemble_design(
        self,
        sh: &DesignShared,
        members: &[MemberDesign],
        points: &PerArch<Vec<DesignPoint>>,
    ) -> RobustDesign {
        let space = self.study.design_space();
        let unstable = members
            .iter()
            .filter(|m| m.status == MemberStatus::Unstable)
            .count();
        let invalid = members
            .iter()
            .filter(|m| matches!(m.status, MemberStatus::Invalid(_)))
            .count();
        RobustDesign {
            objective: space.objective,
            actuator_limit: space.actuator_limit,
            slew_limit: space.slew_limit,
            over_population: self.study.population().is_some(),
            members: members.len(),
            unstable,
            invalid,
            unreachable: sh.unreachable.clone(),
            arch: PerArch::from_fn(|a| arch_design(points[a].clone())),
            extended: Vec::new(),
            between: self.design_between(members),
            final_state: None,
        }
    }

    /// The largest peak `|u|` of every point of `sh` over the members of a run on it
    /// ([`peaks::largest_peaks`]).
    fn largest_peaks(self, sh: &DesignShared, members: &[MemberDesign]) -> PerArch<Vec<f64>> {
        PerArch::from_fn(|a| {
            let inputs: Vec<_> = members
                .iter()
                .map(|m| m.input.as_ref().map(|p| &p[a]))
                .collect();
            peaks::largest_peaks(&sh.taps, &inputs, |i| self.rule_horizon_input(sh, i, a))
        })
    }

    /// The objective, tie-breaks, settled count and peak `|u|` (`peaks`, per point) of
    /// the design points `from..` over the members: each point's column on its own, on
    /// all cores.
    fn summarize_points(
        self,
        sh: &DesignShared,
        members: &[MemberDesign],
        peaks: &PerArch<Vec<f64>>,
        from: usize,
    ) -> PerArch<Vec<DesignPoint>> {
        let space = self.study.design_space();
        let per_sample = self.study.intersample();
        let point = |p: usize, column: &mut [u32], peak_u: f64, peak_du: Option<f64>| {
            let (profile, value) = sh.points[p];
            let at = Column {
                candidate: profile.into(),
                value,
                steps: None,
            };
            at.point(space, per_sample, column, peak_u, peak_du)
        };
        let slewed = space.slew_limit.is_some();
        let starts: Vec<usize> = (from..sh.points.len()).step_by(POINT_BLOCK).collect();
        PerArch::from_fn(|a| {
            // A block of points at a time, so that each member's results are read a
            // cache line at a time; the blocks on all cores.
            let blocks: Vec<Vec<DesignPoint>> = starts
                .par_iter()
                .map_init(
                    || vec![0u32; POINT_BLOCK * members.len()],
                    |columns, &p0| {
                        let p1 = (p0 + POINT_BLOCK).min(sh.points.len());
                        let mut slews = [0.0_f64; POINT_BLOCK];
                        for (i, m) in members.iter().enumerate() {
                            for (j, &t) in m.ta[a][p0..p1].iter().enumerate() {
                                columns[j * members.len() + i] = t;
                            }
                            for (j, &d) in m.slew[a].get(p0..p1).unwrap_or(&[]).iter().enumerate() {
                                if !d.is_nan() {
                                    slews[j] = slews[j].max(d);
                                }
                            }
                        }
                        let n = members.len();
                        (p0..p1)
                            .enumerate()
                            .map(|(j, p)| {
                                let du = slewed.then_some(slews[j]);
                                point(p, &mut columns[j * n..(j + 1) * n], peaks[a][p], du)
                            })
                            .collect()
                    },
                )
                .collect();
            blocks.into_iter().flatten().collect()
        })
    }

    fn design_between(self, members: &[MemberDesign]) -> Option<DesignBetween> {
        let per_sample = self.study.intersample();
        if per_sample == 1 {
            return None;
        }
        let judged = members
            .iter()
            .filter(|m| matches!(m.grid, Some(Ok(()))))
            .count();
        let mut why = members.iter().filter_map(|m| match &m.grid {
            Some(Err(why)) => Some(why),
            _ => None,
        });
        let why_at_samples = why.next().cloned();
        Some(DesignBetween {
            per_sample,
            judged,
            at_samples: usize::from(why_at_samples.is_some()) + why.count(),
            why_at_samples,
        })
    }
}
