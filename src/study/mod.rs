//! A bench study: one nominal design, several true plants, a sweep of desired settle
//! times (or durations), for both architectures (the paper's §V).
//!
//! - [`Study`]: the validated bench (its invariants in `validate`).
//! - [`sweep`]: `ta(td)` per case and architecture, and the minimum achievable `ta`.
//! - [`convolution`]: the sweep's shortcut (one step response per case) and its checks.
//! - [`frequency`]: loop gains, `yd → y` responses, margins.
//! - [`design_space`]: what a robust design searches, as the bench states it.
//! - [`tail`]: past a simulated horizon: the capped horizon's bound, the short horizon's
//!   modal sums.
//! - [`CaseLoop`]: a true plant's loop, ready to simulate, with its poles.
//!
//! What runs *on* a study lives one floor up, each with its own entry type taking
//! `&Study`: [`crate::population`], [`crate::robust`], [`crate::adapt`].

pub mod between;
mod case_loop;
pub mod convolution;
pub mod design_space;
pub mod frequency;
pub mod sweep;
pub mod tail;
pub(crate) mod validate;

pub use crate::family::{Family, Population};
pub use crate::seek::SweepOf;
pub use between::{BetweenSamples, CaseBetween};
pub use case_loop::CaseLoop;
pub use design_space::{DesignSpace, Objective, default_profiles};
pub use frequency::FrequencyResponses;
pub use sweep::{ArchSweep, CaseSweep, Minimum, STATE_UPDATE_WORK, SweepResult, Workspace};
pub use tail::{HORIZON_EXTENSION, confirmed};

use rayon::prelude::*;

use crate::{
    error::{Error, Result},
    inverse::{Arch, Design},
    lti::Zpk,
    seek::{self, Horizon, Profile, Seek, Trajectory},
};

/// One true plant to run the design against.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Name (unique in a study).
    pub name: String,
    /// The true plant `P`.
    pub plant: Zpk,
    /// Its physical model, when the bench gives one (a continuous one is what the
    /// between-sample judge integrates; `None`: the plant is known by its samples only).
    pub family: Option<Family>,
}

/// The settle band, in the units the bench gave it: settle times are judged on its
/// fraction of the move, β, and it is shown in its own units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SettleBand {
    /// A fraction β of the move: `|y − D| ≤ β·|D|`.
    Relative(f64),
    /// A half-width in output units: `|y − D| ≤ width` (β = width/|D|).
    Absolute(f64),
}

impl SettleBand {
    /// β, the band as a fraction of a move of `distance`.
    pub fn fraction(self, distance: f64) -> f64 {
        match self {
            SettleBand::Relative(beta) => beta,
            SettleBand::Absolute(width) => width / distance.abs(),
        }
    }
}

/// The parts of a study, before validation (what a bench file describes).
#[derive(Debug, Clone, PartialEq)]
pub struct StudyParts {
    /// Bench name.
    pub name: String,
    /// Sample rate in Hz.
    pub fs: f64,
    /// Samples per normalized time unit.
    pub time_unit: f64,
    /// PI and CLI designed on the nominal plant.
    pub design: Design,
    /// The true plants.
    pub cases: Vec<Case>,
    /// Trajectory shape.
    pub profile: Profile,
    /// Move distance `D`.
    pub distance: f64,
    /// The settle band, in the units the bench gave it.
    pub band: SettleBand,
    /// Sweep values (normalized units), long to short.
    pub sweep_values: Vec<f64>,
    /// What the sweep values mean.
    pub sweep_of: SweepOf,
    /// The nominal's physical description (for populations).
    pub family: Family,
    /// An uncertain population around the nominal, if the bench declares one.
    pub population: Option<Population>,
    /// The robust design's objective, profiles and actuator limit.
    pub design_space: DesignSpace,
    /// What seeks that learn estimate when the bench names it (`adapt:`), as draws; else
    /// the population's.
    pub adapt_draws: Option<Vec<crate::family::Draw>>,
    /// Grid points per sample of the between-sample judge (1: at the samples only).
    pub intersample: usize,
    /// Whether the seeks run through the loop (`false`: feedforward alone, the bench's
    /// `feedback: false`).
    pub feedback: bool,
    /// What the bench's user should be told (multiple roots its coefficients define),
    /// each naming the field it concerns.
    pub warnings: Vec<String>,
}

/// A complete, validated bench. Its fields are private: every change goes through a
/// constructor that validates again ([`Study::with_band`], [`Study::with_method`],
/// [`Study::with_case`]), so a `Study` is always one the validator has seen.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    parts: StudyParts,
    /// The cases' between-sample grids, built on first use ([`Study::case_grid`]).
    grids: between::GridCache,
    /// The cases' loops, each built on first use ([`Study::case_loop`]).
    loops: case_loop::LoopCache,
    /// The cases' grid modal sums, each built on first use ([`Study::between_samples`]).
    tails: between::TailCache,
}

impl Study {
    /// Validate the parts of a study.
    ///
    /// Errors name the quantity that is wrong: a name that is empty, a sample rate,
    /// time unit, band or distance out of range, a sweep that is empty, inverted or too
    /// long for the horizon, no cases or too many, a duplicate case name, a case plant that
    /// is not finite or above the order limit.
    pub fn new(parts: StudyParts) -> Result<Study> {
        validate::study(&parts)?;
        Ok(Study {
            loops: case_loop::LoopCache::new(parts.cases.len()),
            tails: between::TailCache::new(parts.cases.len()),
            parts,
            grids: between::GridCache::default(),
        })
    }

    /// Bench name.
    pub fn name(&self) -> &str {
        &self.parts.name
    }

    /// Sample rate in Hz.
    pub fn fs(&self) -> f64 {
        self.parts.fs
    }

    /// Samples per normalized time unit.
    pub fn time_unit(&self) -> f64 {
        self.parts.time_unit
    }

    /// PI and CLI designed on the nominal plant.
    pub fn design(&self) -> &Design {
        &self.parts.design
    }

    /// The true plants.
    pub fn cases(&self) -> &[Case] {
        &self.parts.cases
    }

    /// Trajectory shape.
    pub fn profile(&self) -> Profile {
        self.parts.profile
    }

    /// Move distance `D`.
    pub fn distance(&self) -> f64 {
        self.parts.distance
    }

    /// Settle band β (fraction of the move).
    pub fn band(&self) -> f64 {
        self.parts.band.fraction(self.parts.distance)
    }

    /// The band's half-width in output units, `β·|D|`.
    pub fn band_width(&self) -> f64 {
        self.band() * self.parts.distance.abs()
    }

    /// True when the bench gave the band in output units.
    pub fn band_is_absolute(&self) -> bool {
        matches!(self.parts.band, SettleBand::Absolute(_))
    }

    /// The band in words, in the units the bench gave it: `±5 % of the move`, or
    /// `±0.1 (output units; 1 % of the move)`.
    pub fn band_label(&self) -> String {
        let pct = crate::error::Short(100.0 * self.band());
        if self.band_is_absolute() {
            format!(
                "±{} (output units; {pct} % of the move)",
                crate::error::Short(self.band_width())
            )
        } else {
            format!("±{pct} % of the move")
        }
    }

    /// Sweep values (normalized units), in the order given (long to short).
    pub fn sweep_values(&self) -> &[f64] {
        &self.parts.sweep_values
    }

    /// What the sweep values mean.
    pub fn sweep_of(&self) -> SweepOf {
        self.parts.sweep_of
    }

    /// The nominal's physical description.
    pub fn family(&self) -> &Family {
        &self.parts.family
    }

    /// The uncertain population, if the bench declares one.
    pub fn population(&self) -> Option<&Population> {
        self.parts.population.as_ref()
    }

    /// What the bench's user should be told about it.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = self.parts.warnings.clone();
        w.extend(self.parts.design.warnings());
        w
    }

    /// The validated parts.
    pub fn parts(&self) -> &StudyParts {
        &self.parts
    }

    /// The same bench with another settle band (validated again: the band changes every
    /// trajectory's duration).
    pub fn with_band(&self, band: f64) -> Result<Study> {
        let mut parts = self.parts.clone();
        // A band chosen in the bench is a fraction of the move.
        parts.band = SettleBand::Relative(band);
        Study::new(parts)
    }

    /// The same bench judged on `m` grid points per sample (`--intersample`).
    ///
    /// Errors: `m` is 0 or above [`crate::limits::MAX_INTERSAMPLE`].
    pub fn with_intersample(&self, m: usize) -> Result<Study> {
        crate::lti::sampled::check_points(m)?;
        let mut parts = self.parts.clone();
        parts.intersample = m;
        Study::new(parts)
    }

    /// Grid points per sample of the between-sample judge (1: at the samples only).
    pub fn intersample(&self) -> usize {
        self.parts.intersample
    }

    /// Whether the bench's seeks run through its loop (`false`: feedforward alone,
    /// `feedback: false` in the bench file).
    pub fn feedback(&self) -> bool {
        self.parts.feedback
    }

    /// The same bench with its inverses built by another method.
    pub fn with_method(&self, method: crate::inverse::Method) -> Result<Study> {
        let mut parts = self.parts.clone();
        parts.design = self.parts.design.with_method(method)?;
        Study::new(parts)
    }

    /// The same bench with another design of its method and compensator (one
    /// [`Study::design_for`] built on another nominal plant): its sweeps judge that
    /// design's seeks.
    pub fn with_design(&self, design: Design) -> Result<Study> {
        if design.compensator() != self.design().compensator() {
            return Err(Error::Invalid {
                what: "the design".into(),
                why: "its compensator is not the bench's".into(),
            });
        }
        let mut parts = self.parts.clone();
        parts.design = design;
        Study::new(parts)
    }

    /// The same bench with another trajectory profile (validated again: the sweep's
    /// durations change).
    pub fn with_profile(&self, profile: Profile) -> Result<Study> {
        let mut parts = self.parts.clone();
        parts.profile = profile;
        Study::new(parts)
    }

    /// The same bench with one more true plant (its name must be new).
    pub fn with_case(&self, case: Case) -> Result<Study> {
        let mut parts = self.parts.clone();
        parts.cases.push(case);
        Study::new(parts)
    }

    /// The trajectory for a sweep value `v` (normalized units) of kind `of`.
    pub fn trajectory(&self, v: f64, of: SweepOf) -> Trajectory {
        let p = &self.parts;
        Trajectory {
            profile: p.profile,
            distance: p.distance,
            duration: of.duration(v, p.time_unit, p.profile, self.band()),
        }
    }

    /// The design space of the bench.
    pub fn design_space(&self) -> &DesignSpace {
        &self.parts().design_space
    }

    /// The trajectory of `profile` at sweep value `v` (of the study's kind).
    pub fn trajectory_with(&self, profile: Profile, v: f64) -> Trajectory {
        Trajectory {
            profile,
            distance: self.distance(),
            duration: self
                .sweep_of()
                .duration(v, self.time_unit(), profile, self.band()),
        }
    }

    /// How many members a design judges by default: the population's count, else the
    /// cases.
    pub fn design_members(&self) -> usize {
        self.population().map_or(self.cases().len(), |p| p.count)
    }

    /// The sweep value of index `index` (clamped to the sweep), as population runs
    /// report it.
    pub fn population_value(&self, index: usize) -> f64 {
        let v = &self.parts.sweep_values;
        v.get(index.min(v.len().saturating_sub(1)))
            .copied()
            .unwrap_or(0.0)
    }

    /// Member `index` of the study's population as drawn: its parameters and its plant
    /// (`None` without a population).
    pub fn population_member(&self, index: usize) -> Option<crate::family::Member> {
        Some(self.population()?.member(index, self.family(), self.fs()))
    }

    /// Population member `index` as a case of its own (`None` without a population, or
    /// when the draw gives no valid plant).
    pub fn population_case(&self, index: usize) -> Option<Case> {
        let m = self.population_member(index)?;
        let family = self
            .population()?
            .member_family(index, self.family(), self.fs())
            .ok();
        let name = match self.population().and_then(|p| p.variants.as_ref()) {
            Some(v) => format!("variant #{index} ({})", v.name(index)),
            None => format!("population member #{index}"),
        };
        Some(Case {
            name,
            plant: m.plant.ok()?,
            family,
        })
    }

    /// The design of the study's method and compensator on another nominal plant.
    pub fn design_for(&self, plant: &Zpk) -> Result<Design> {
        self.design().on(plant)
    }

    /// The sweep's trajectories, in sweep order.
    pub fn trajectories(&self) -> Vec<Trajectory> {
        self.parts
            .sweep_values
            .iter()
            .map(|&v| self.trajectory(v, self.parts.sweep_of))
            .collect()
    }

    /// The longest trajectory of the sweep, in samples.
    pub fn longest_trajectory(&self) -> usize {
        longest(&self.trajectories())
    }

    /// The loop of case `i`.
    ///
    /// Each case's loop (its closed-loop poles an eigenvalue problem) is built once and
    /// kept: the sweep, the between-sample judge and the bench's seeks share it.
    pub fn case_loop(&self, i: usize) -> Result<CaseLoop> {
        let case = self.parts.cases.get(i).ok_or_else(|| Error::Invalid {
            what: format!("case {i}"),
            why: format!("the bench has {} case(s)", self.parts.cases.len()),
        })?;
        self.loops.get_or_build(i, || {
            CaseLoop::new(
                &case.plant,
                self.parts.design.compensator_for("simulating the loop")?,
            )
        })
    }

    /// The horizon for a case's loop and a longest trajectory of `trajectory` samples:
    /// the same for both architectures (DESIGN §1).
    pub fn horizon(&self, cl: &CaseLoop, trajectory: usize) -> Horizon {
        let design = &self.parts.design;
        let mut poles = cl.poles.clone();
        for arch in Arch::ALL {
            poles.extend(design.feedforward_poles(arch));
        }
        Horizon::new(&poles, trajectory, design.preview(), design.n(), design.d())
    }

    /// One seek of case `case` with `arch` at sweep value `v` (normalized, of kind
    /// `self.sweep_of()`, on or off the grid). The horizon covers the sweep's longest
    /// trajectory, so the settle time equals the sweep's at grid points.
    pub fn seek(&self, case: usize, arch: Arch, v: f64) -> Result<Seek> {
        let p = &self.parts;
        validate::seek_value(v, p.time_unit, p.sweep_of, p.profile, self.band())?;
        let cl = self.case_loop(case)?;
        Ok(self.seek_on(&cl, arch, v))
    }

    /// True when the settle time of this seek is decided at the band edge
    /// ([`seek::decided_at_band_edge`]): a knife-edge result, simulated directly.
    pub fn at_band_edge(&self, case: usize, arch: Arch, v: f64) -> Result<bool> {
        let s = self.seek(case, arch, v)?;
        Ok(s.settle.is_settled()
            && seek::decided_at_band_edge(&s.signals.y, self.parts.distance, self.band()))
    }

    /// For every settled point of `sweep`, whether it is decided at the band edge; per
    /// case, per architecture, per sweep value. The sweep found them in its own scans
    /// (by convolution where rounding cannot change the answer, else by the direct
    /// simulation it fell back to); `tests` check them against direct simulation.
    pub fn band_edges(
        &self,
        sweep: &SweepResult,
    ) -> Result<Vec<crate::inverse::PerArch<Vec<bool>>>> {
        Ok(sweep
            .cases
            .iter()
            .map(|c| c.arch.as_ref().map(|a| a.band_edge.clone()))
            .collect())
    }

    /// The step metrics ([`seek::StepInfo`]) of every seek of `sweep`: per case, per
    /// architecture, per sweep value, the seek [`Study::seek_on`] simulates (over the
    /// horizon the sweep gives it; `None` where its response is not finite). The
    /// feedforward inputs of a trajectory do not depend on the case: each is computed
    /// once, over the longest case horizon (the filters are causal, so its first samples
    /// are each case's own), and run through every case's loop.
    pub fn step_infos(
        &self,
        sweep: &SweepResult,
    ) -> Result<Vec<crate::inverse::PerArch<Vec<Option<seek::StepInfo>>>>> {
        let loops: Vec<CaseLoop> = (0..sweep.cases.len())
            .map(|i| self.case_loop(i))
            .collect::<Result<_>>()?;
        let longest = self.longest_trajectory();
        let target = self.parts.distance;
        let per_value = crate::inverse::PerArch::from_fn(|a| {
            sweep
                .values
                .par_iter()
                .map(|&v| {
                    let traj = self.trajectory(v, self.parts.sweep_of);
                    let span = longest.max(traj.length());
                    let n: Vec<usize> = loops
                        .iter()
                        .map(|cl| self.horizon(cl, span).samples)
                        .collect();
                    let most = n.iter().copied().max().unwrap_or(0);
                    let yd = traj.samples(most);
                    let (mut r, mut u_ff) = (vec![0.0; most], vec![0.0; most]);
                    self.parts
                        .design
                        .feedforward(a, &yd, &mut r, &mut u_ff, &mut Vec::new());
                    let (mut u, mut y) = (vec![0.0; most], vec![0.0; most]);
                    loops
                        .iter()
                        .zip(&n)
                        .map(|(cl, &n)| {
                            cl.sim
                                .simulate(&r[..n], &u_ff[..n], &mut u[..n], &mut y[..n]);
                            seek::StepInfo::of(&y[..n], target)
                        })
                        .collect::<Vec<_>>()
                })
                .collect::<Vec<_>>()
        });
        Ok((0..loops.len())
            .map(|i| {
                per_value
                    .as_ref()
                    .map(|rows| rows.iter().map(|r| r[i]).collect())
            })
            .collect())
    }

    /// [`Study::seek`] on an already built case loop.
    pub fn seek_on(&self, cl: &CaseLoop, arch: Arch, v: f64) -> Seek {
        self.seek_along(cl, arch, &self.trajectory(v, self.parts.sweep_of))
    }

    /// A seek along any trajectory `traj` on an already built case loop, on the horizon
    /// the sweep would give it (and confirmed or extended as [`Study::seek_on`]).
    pub fn seek_along(&self, cl: &CaseLoop, arch: Arch, traj: &Trajectory) -> Seek {
        let traj = *traj;
        let horizon = self.horizon(cl, self.longest_trajectory().max(traj.length()));
        let mut s = seek::run(
            &self.parts.design,
            &cl.sim,
            arch,
            &traj,
            self.band(),
            &horizon,
        );
        if !cl.is_stable() {
            s.settle = seek::SettleTime::NotSettled;
        } else if horizon.capped {
            let bound = self.tail_bound(cl, arch);
            s.settle = confirmed(
                s.settle,
                &horizon,
                &bound,
                &traj,
                self.band() * self.parts.distance.abs(),
            );
            if s.settle.unconfirmed().is_some() {
                s.settle = self.settle_extended(cl, arch, &traj, &horizon, &bound);
            }
        }
        s
    }

    /// Index of the case named `name`.
    pub fn case_index(&self, name: &str) -> Option<usize> {
        self.parts.cases.iter().position(|c| c.name == name)
    }

    /// Milliseconds per normalized unit.
    pub fn unit_ms(&self) -> f64 {
        self.parts.time_unit * 1000.0 / self.parts.fs
    }
}

/// The longest of `trajectories`, in samples (0 for none).
pub(crate) fn longest(trajectories: &[Trajectory]) -> usize {
    trajectories
        .iter()
        .map(Trajectory::length)
        .max()
        .unwrap_or(0)
}
