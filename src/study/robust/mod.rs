//! Robust design: the profile, its shape parameter and the desired settle time that
//! minimize a statistic of the members' settle times, per architecture (the paper's `F`,
//! chosen for a population of drives rather than for one model).
//!
//! Every system between `yd` and `y` (and `u`) is linear and starts at rest, so each
//! member's two unit-step responses serve every design point: settle times come from the
//! sweep's convolution ([`super::convolution`]) with its checks and its fallback to direct
//! simulation, peak `|u|` from [`peak_by_convolution`]. The objective is then a statistic
//! over the members of exact settle times; nothing is sampled or fitted.
//!
//! The members are the population's (or the bench's cases when it has none). A member
//! whose loop is unstable or whose draw is invalid never settles; it counts in the
//! objective as "not settled" and not in peak `|u|`.

use rayon::prelude::*;

mod rank;

use rank::arch_design;

use super::{
    CaseLoop, Study,
    convolution::{StepInputs, Taps, peak_by_convolution, suffix_envelope_about_last_into},
    population::{MemberStatus, Progress},
    sweep::Workspace,
};
use crate::{
    inverse::{Arch, PerArch},
    seek::{Profile, Shape, Trajectory},
};

/// A settle time that never comes, in the members' table.
const NOT_SETTLED: u32 = u32::MAX;

/// The statistic of the members' settle times a design minimizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Objective {
    /// 95th percentile, nearest rank (a member that never settles ranks above all).
    #[default]
    P95,
    /// Mean (not settled when any member is not).
    Mean,
    /// The worst member.
    Worst,
}

impl Objective {
    /// Every statistic, in the order ties are broken: p95, then mean, then worst.
    pub const ALL: [Objective; 3] = [Objective::P95, Objective::Mean, Objective::Worst];

    /// The statistics that break a tie in `self`: the others, in [`Objective::ALL`]'s
    /// order.
    pub fn tie_breaks(self) -> impl Iterator<Item = Objective> {
        Self::ALL.into_iter().filter(move |&o| o != self)
    }

    /// Name as printed.
    pub fn name(self) -> &'static str {
        match self {
            Objective::P95 => "p95",
            Objective::Mean => "mean",
            Objective::Worst => "worst",
        }
    }

    /// The statistic of `ta` (samples, [`NOT_SETTLED`] for never), reordering it; `None`
    /// when it is "not settled".
    fn of(self, ta: &mut [u32]) -> Option<f64> {
        let n = ta.len();
        if n == 0 {
            return None;
        }
        let v = match self {
            Objective::P95 => {
                let rank = ((0.95 * n as f64).ceil() as usize).clamp(1, n);
                *ta.select_nth_unstable(rank - 1).1
            }
            Objective::Worst => ta.iter().copied().max().unwrap_or(NOT_SETTLED),
            Objective::Mean => {
                if ta.contains(&NOT_SETTLED) {
                    return None;
                }
                return Some(ta.iter().map(|&t| f64::from(t)).sum::<f64>() / n as f64);
            }
        };
        (v != NOT_SETTLED).then(|| f64::from(v))
    }
}

/// What a robust design searches and what it minimizes.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignSpace {
    /// The statistic minimized.
    pub objective: Objective,
    /// The profiles tried, each at every sweep value.
    pub profiles: Vec<Profile>,
    /// The largest peak `|u|` allowed of any member, if limited.
    pub actuator_limit: Option<f64>,
}

impl Default for DesignSpace {
    fn default() -> Self {
        Self {
            objective: Objective::P95,
            profiles: default_profiles(),
            actuator_limit: None,
        }
    }
}

/// The profiles a bench without a `design` block searches: bang-bang, S-curves of jerk
/// fraction 0.1 to 1 in steps of 0.1, minimum-jerk and cycloid.
pub fn default_profiles() -> Vec<Profile> {
    let mut p = vec![Profile::BANG_BANG];
    p.extend((1..=10).map(|i| {
        Profile::new(Shape::SCurve {
            jerk_fraction: f64::from(i) / 10.0,
        })
    }));
    p.push(Profile::new(Shape::MinimumJerk));
    p.push(Profile::new(Shape::Cycloid));
    p
}

/// One design point: a profile at a sweep value, judged over the members.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignPoint {
    /// The profile.
    pub profile: Profile,
    /// The sweep value (normalized units, of the study's kind).
    pub value: f64,
    /// The objective, samples (`None`: not settled).
    pub objective: Option<f64>,
    /// The other statistics in their tie-break order ([`Objective::tie_breaks`]),
    /// samples (`None`: not settled): equal objectives are told apart by these.
    pub tie_breaks: [Option<f64>; 2],
    /// Members that settle.
    pub settled: usize,
    /// The largest peak `|u|` of any stable member.
    pub peak_u: f64,
    /// True when `peak_u` is within the actuator limit (always, without one).
    pub within_limit: bool,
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
            .find(|p| p.profile == Profile::BANG_BANG)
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
    /// True when the members are the population's, false for the bench's cases.
    pub over_population: bool,
    /// Members judged.
    pub members: usize,
    /// Members whose loop is unstable.
    pub unstable: usize,
    /// Members whose draw gave no valid plant.
    pub invalid: usize,
    /// Profiles and sweep values left out: the profile cannot reach that desired settle
    /// time (a shaper takes longer) or would exceed the trajectory limit.
    pub unreachable: Vec<(Profile, f64)>,
    /// Per architecture.
    pub arch: PerArch<ArchDesign>,
    /// Sweep values the search added past the end of the sweep, because an optimum sat
    /// there with the objective still improving (empty when it did not need to).
    pub extended: Vec<f64>,
}

/// One member's settle times and peaks at every design point.
struct MemberDesign {
    status: MemberStatus,
    ta: PerArch<Vec<u32>>,
    peak: PerArch<Vec<f64>>,
}

impl MemberDesign {
    /// The member's results at more points, after its own.
    fn append(&mut self, more: &MemberDesign) {
        for a in Arch::ALL {
            self.ta[a].extend(&more.ta[a]);
            self.peak[a].extend(&more.peak[a]);
        }
    }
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

/// Most sweep values a design adds past the end of its sweep ([`Study::robust_design_with`]).
pub const MAX_EXTENSION: usize = 64;
/// Sweep values added at a time.
pub const EXTENSION_BLOCK: usize = 4;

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
    unreachable: Vec<(Profile, f64)>,
    longest: usize,
    inputs: StepInputs,
}

impl Study {
    /// The design space of the bench.
    pub fn design_space(&self) -> &DesignSpace {
        &self.parts().design_space
    }

    /// The trajectory of `profile` at sweep value `v` (of the study's kind).
    pub fn trajectory_with(&self, profile: Profile, v: f64) -> Trajectory {
        Trajectory {
            profile,
            distance: self.distance(),
            duration: super::validate::duration(
                v,
                self.time_unit(),
                self.sweep_of(),
                profile,
                self.band(),
            ),
        }
    }

    /// How many members a design judges by default: the population's count, else the
    /// cases.
    pub fn design_members(&self) -> usize {
        self.population().map_or(self.cases().len(), |p| p.count)
    }

    /// The robust design over `count` members (of the population, or the bench's cases
    /// when it has none: then `count` is at most their number).
    pub fn robust_design(&self, count: usize) -> RobustDesign {
        let progress = Progress::default();
        self.robust_design_with(count, &progress)
            .unwrap_or_else(|| self.summarize_design(&self.design_shared(), &[]))
    }

    /// [`Study::robust_design`] watched by `progress`: `None` when it was cancelled.
    ///
    /// The search is never decided by the edge of its own sweep: while an
    /// architecture's optimum sits at the sweep's most aggressive value, the sweep is
    /// continued by its own step in blocks of [`EXTENSION_BLOCK`] values (at most
    /// [`MAX_EXTENSION`] in all, and never to a value of zero or less) until the
    /// optimum moves inside, the actuator limit binds or nothing more can be reached;
    /// [`RobustDesign::extended`] lists the values added.
    pub fn robust_design_with(&self, count: usize, progress: &Progress) -> Option<RobustDesign> {
        let count = self.design_count(count);
        let run = |shared: &DesignShared| -> Option<Vec<MemberDesign>> {
            (0..count)
                .into_par_iter()
                .map_init(Workspace::default, |ws, i| {
                    if progress.is_cancelled() {
                        return None;
                    }
                    let m = self.design_member(shared, i, ws);
                    progress.tick().then_some(m)
                })
                .collect()
        };
        let mut values = self.sweep_values().to_vec();
        let mut shared = self.design_shared_for(&values);
        let mut members = run(&shared)?;
        let mut design = self.summarize_design(&shared, &members);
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
            let more_members = run(&more)?;
            shared.append(more);
            for (m, extra) in members.iter_mut().zip(&more_members) {
                m.append(extra);
            }
            values.extend(&block);
            extended.extend(&block);
            design = self.summarize_design(&shared, &members);
        }
        design.extended = extended;
        Some(design)
    }

    /// The work of a design over `count` members ([`Workspace::work`]'s unit), estimated
    /// from the first members as [`Study::population_work`] does.
    pub fn design_work(&self, count: usize) -> f64 {
        let shared = self.design_shared();
        super::population::pilot_work(self.design_count(count), |i, ws| {
            self.design_member(&shared, i, ws);
        })
    }

    fn design_count(&self, count: usize) -> usize {
        if self.population().is_some() {
            count
        } else {
            count.min(self.cases().len())
        }
    }

    fn design_shared(&self) -> DesignShared {
        self.design_shared_for(self.sweep_values())
    }

    /// The design points of every profile at `values`.
    fn design_shared_for(&self, values: &[f64]) -> DesignShared {
        let mut shared = DesignShared {
            points: Vec::new(),
            taps: Vec::new(),
            unreachable: Vec::new(),
            longest: 0,
            inputs: self.step_inputs(crate::limits::HORIZON_CAP),
        };
        for &profile in &self.design_space().profiles {
            for &v in values {
                let t = self.trajectory_with(profile, v);
                let length = profile.length(t.duration);
                if t.duration.is_finite() && length <= crate::limits::MAX_TRAJECTORY_SAMPLES {
                    shared.points.push((profile, v));
                    shared.longest = shared.longest.max(t.length());
                    shared.taps.push(Taps::of(&t));
                } else {
                    shared.unreachable.push((profile, v));
                }
            }
        }
        shared
    }

    /// The stable loop of design member `i` (population member `i`, or case `i`), or
    /// how it came out without one.
    fn design_loop(&self, i: usize) -> Result<CaseLoop, MemberStatus> {
        let plant = match self.population() {
            Some(pop) => pop.member(i, self.family(), self.fs()).plant,
            None => self.case_loop(i).map(|cl| cl.plant),
        };
        super::population::stable_loop(plant, self.design().compensator())
    }

    fn design_member(&self, sh: &DesignShared, i: usize, ws: &mut Workspace) -> MemberDesign {
        let n = sh.points.len();
        let mut out = MemberDesign {
            status: MemberStatus::Swept,
            ta: PerArch::from_fn(|_| vec![NOT_SETTLED; n]),
            peak: PerArch::from_fn(|_| vec![f64::NAN; n]),
        };
        let cl = match self.design_loop(i) {
            Ok(cl) => cl,
            Err(status) => {
                out.status = status;
                return out;
            }
        };
        let horizon = self.horizon(&cl, sh.longest);
        let ta = self.sweep_both_with(&cl, &sh.taps, &horizon, &sh.inputs, ws);
        for arch in Arch::ALL {
            for (slot, t) in out.ta[arch].iter_mut().zip(&ta[arch]) {
                *slot = t
                    .samples()
                    .and_then(|k| u32::try_from(k).ok())
                    .unwrap_or(NOT_SETTLED);
            }
            let (unit, envelope) = ws.plant_input(arch);
            let mut env = std::mem::take(envelope);
            suffix_envelope_about_last_into(unit, &mut env);
            let mut work = 0;
            for (slot, t) in out.peak[arch].iter_mut().zip(&sh.taps) {
                *slot = peak_by_convolution(unit, &env, t);
                let len = t.trajectory.length() as u64;
                work += 2 * (len + 1) * len;
            }
            *ws.plant_input(arch).1 = env;
            ws.add_work(work);
        }
        out
    }

    fn summarize_design(&self, sh: &DesignShared, members: &[MemberDesign]) -> RobustDesign {
        let space = self.design_space();
        let unstable = members
            .iter()
            .filter(|m| m.status == MemberStatus::Unstable)
            .count();
        let invalid = members
            .iter()
            .filter(|m| matches!(m.status, MemberStatus::Invalid(_)))
            .count();
        let arch = PerArch::from_fn(|a| {
            let mut column = vec![0u32; members.len()];
            let points: Vec<DesignPoint> = (0..sh.points.len())
                .map(|p| {
                    for (c, m) in column.iter_mut().zip(members) {
                        *c = m.ta[a][p];
                    }
                    let settled = column.iter().filter(|&&t| t != NOT_SETTLED).count();
                    let peak_u = members
                        .iter()
                        .map(|m| m.peak[a][p])
                        .filter(|v| !v.is_nan())
                        .fold(0.0, f64::max);
                    let mut ties = space.objective.tie_breaks().map(|o| o.of(&mut column));
                    let tie_breaks = [ties.next().flatten(), ties.next().flatten()];
                    DesignPoint {
                        profile: sh.points[p].0,
                        value: sh.points[p].1,
                        objective: space.objective.of(&mut column),
                        tie_breaks,
                        settled,
                        peak_u,
                        within_limit: space.actuator_limit.is_none_or(|l| peak_u <= l),
                    }
                })
                .collect();
            arch_design(points)
        });
        RobustDesign {
            objective: space.objective,
            actuator_limit: space.actuator_limit,
            over_population: self.population().is_some(),
            members: members.len(),
            unstable,
            invalid,
            unreachable: sh.unreachable.clone(),
            arch,
            extended: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objectives_read_like_their_names() {
        let mut ta: Vec<u32> = (1..=100).collect();
        assert_eq!(Objective::P95.of(&mut ta), Some(95.0));
        assert_eq!(Objective::Worst.of(&mut ta), Some(100.0));
        assert_eq!(Objective::Mean.of(&mut ta), Some(50.5));
        // Five members that never settle: p95 still settles, the mean and worst do not.
        let mut ta: Vec<u32> = (1..=95).chain([NOT_SETTLED; 5]).collect();
        assert_eq!(Objective::P95.of(&mut ta), Some(95.0));
        assert_eq!(Objective::Mean.of(&mut ta), None);
        assert_eq!(Objective::Worst.of(&mut ta), None);
        let mut ta: Vec<u32> = (1..=94).chain([NOT_SETTLED; 6]).collect();
        assert_eq!(Objective::P95.of(&mut ta), None);
    }
}
