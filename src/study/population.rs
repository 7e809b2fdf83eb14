//! Uncertain plant populations: members drawn around the nominal, each swept with PI and
//! CLI, summarized the way a design review reads them.
//!
//! Draws are reproducible on every platform: member `i` uses `ChaCha8` seeded with the
//! preset's seed on stream `i`, so a member does not depend on how many others are drawn
//! or on the order threads run in. A drawn member is the physical plant: the nominal's
//! gain normalization is kept, never redone (DESIGN §3).
//!
//! The inverse filters are the nominal's, built once; a member costs its closed-loop poles,
//! two step responses and the sweep's convolutions ([`super::sweep`]), so its settle times
//! are those of DESIGN's horizon rule, sample for sample.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, StandardNormal};
use rayon::prelude::*;

use super::{
    CaseLoop, Family, ModeChange, Study,
    convolution::{StepInputs, Taps},
    sweep::Workspace,
};
use crate::{
    error::Result,
    inverse::Arch,
    lti::{ModalModel, ModalTerm, Zpk},
    seek::SettleTime,
};

/// Attempts at a bounded normal draw before falling back to the nearest bound.
const NORMAL_ATTEMPTS: usize = 1000;

/// A distribution of one physical parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Distribution {
    /// Uniform on `[lo, hi]`.
    Uniform {
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// Normal with mean and standard deviation, redrawn until inside `[lo, hi]`.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        sd: f64,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
}

impl Distribution {
    /// One draw.
    pub fn sample(&self, rng: &mut ChaCha8Rng) -> f64 {
        match *self {
            Distribution::Uniform { lo, hi } => lo + (hi - lo) * rng.random::<f64>(),
            Distribution::Normal { mean, sd, lo, hi } => {
                for _ in 0..NORMAL_ATTEMPTS {
                    let z: f64 = StandardNormal.sample(rng);
                    let v = mean + sd * z;
                    if (lo..=hi).contains(&v) {
                        return v;
                    }
                }
                mean.clamp(lo, hi)
            }
        }
    }

    /// The bounds `[lo, hi]`.
    pub fn bounds(&self) -> (f64, f64) {
        match *self {
            Distribution::Uniform { lo, hi } | Distribution::Normal { lo, hi, .. } => (lo, hi),
        }
    }
}

/// What a population draws, applied in order.
#[derive(Debug, Clone, PartialEq)]
pub enum Draw {
    /// A nominal mode's frequency (its residue kept).
    ModeHz {
        /// Mode index.
        mode: usize,
        /// Hz.
        dist: Distribution,
    },
    /// A nominal mode's damping ratio.
    ModeZeta {
        /// Mode index.
        mode: usize,
        /// ζ.
        dist: Distribution,
    },
    /// A nominal mode's modal (DC) gain.
    ModeGain {
        /// Mode index.
        mode: usize,
        /// Gain.
        dist: Distribution,
    },
    /// A multiplier on the overall gain.
    Gain(Distribution),
    /// An extra unmodeled resonance (ZOH of `ω²/(s² + 2ζωs + ω²)`).
    Resonance {
        /// Hz.
        hz: Distribution,
        /// ζ.
        zeta: Distribution,
    },
    /// Extra delay samples, uniform on `[min, max]`.
    Delay {
        /// Fewest.
        min: usize,
        /// Most.
        max: usize,
    },
}

/// A population around the nominal.
#[derive(Debug, Clone, PartialEq)]
pub struct Population {
    /// Members.
    pub count: usize,
    /// Generator seed.
    pub seed: u64,
    /// Draws, applied in order to each member.
    pub draws: Vec<Draw>,
}

/// One drawn member.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// Index (also its generator stream).
    pub index: usize,
    /// What was drawn: `(name, value)`.
    pub params: Vec<(String, f64)>,
    /// The plant, or why the draw gives none.
    pub plant: std::result::Result<Zpk, String>,
}

impl Population {
    /// Member `index`, drawn around `family` at sample rate `fs`.
    pub fn member(&self, index: usize, family: &Family, fs: f64) -> Member {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(index as u64);
        let mut fam = family.clone();
        let mut extra = Zpk::gain_only(1.0);
        let mut params = Vec::with_capacity(self.draws.len());
        let mut error: Option<String> = None;
        for d in &self.draws {
            let mut change = |mode: usize, c: ModeChange, name: String, v: f64| {
                params.push((name, v));
                match fam.with_mode(mode, &c) {
                    Ok(f) => fam = f,
                    Err(e) => error = error.take().or(Some(e.message)),
                }
            };
            match d {
                Draw::ModeHz { mode, dist } => {
                    let v = dist.sample(&mut rng);
                    change(
                        *mode,
                        ModeChange {
                            hz: Some(v),
                            ..ModeChange::default()
                        },
                        format!("mode{mode}.hz"),
                        v,
                    );
                }
                Draw::ModeZeta { mode, dist } => {
                    let v = dist.sample(&mut rng);
                    change(
                        *mode,
                        ModeChange {
                            zeta: Some(v),
                            ..ModeChange::default()
                        },
                        format!("mode{mode}.zeta"),
                        v,
                    );
                }
                Draw::ModeGain { mode, dist } => {
                    let v = dist.sample(&mut rng);
                    change(
                        *mode,
                        ModeChange {
                            gain: Some(v),
                            ..ModeChange::default()
                        },
                        format!("mode{mode}.gain"),
                        v,
                    );
                }
                Draw::Gain(dist) => {
                    let v = dist.sample(&mut rng);
                    params.push(("gain".into(), v));
                    fam = fam.scaled(v);
                }
                Draw::Resonance { hz, zeta } => {
                    let (h, z) = (hz.sample(&mut rng), zeta.sample(&mut rng));
                    params.push(("resonance.hz".into(), h));
                    params.push(("resonance.zeta".into(), z));
                    match ModalModel::sum(vec![ModalTerm::resonance(h, z)]).zoh(1.0 / fs, 0) {
                        Ok(r) => extra = extra.series(&r),
                        Err(e) => error = error.take().or(Some(e.to_string())),
                    }
                }
                Draw::Delay { min, max } => {
                    let k = rng.random_range(*min as u64..=*max as u64) as usize;
                    params.push(("delay".into(), k as f64));
                    extra.delay += k;
                }
            }
        }
        let plant = match error {
            Some(e) => Err(e),
            None => fam
                .zpk(fs)
                .map(|g| g.series(&extra))
                .map_err(|e| e.to_string()),
        };
        Member {
            index,
            params,
            plant,
        }
    }
}

/// How a member came out.
#[derive(Debug, Clone, PartialEq)]
pub enum MemberStatus {
    /// Its loop is stable and it was swept.
    Swept,
    /// Its closed loop is unstable: it never settles.
    Unstable,
    /// The draw gave no valid plant (the reason).
    Invalid(String),
}

/// One member's results.
#[derive(Debug, Clone, PartialEq)]
pub struct MemberResult {
    /// Index.
    pub index: usize,
    /// What was drawn.
    pub params: Vec<(String, f64)>,
    /// Swept, unstable, or invalid.
    pub status: MemberStatus,
    /// Minimum `ta` over the sweep, PI and CLI (samples; `None`: never settles).
    pub min: [SettleTime; 2],
    /// `ta` at the chosen sweep value, PI and CLI.
    pub at_td: [SettleTime; 2],
}

/// Summary of one architecture over the population. Members that never settle count as
/// +∞, so a percentile can read "not settled".
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArchStats {
    /// Members that settle somewhere.
    pub settled: usize,
    /// Members in all.
    pub count: usize,
    /// Mean over the settled members, samples.
    pub mean_settled: Option<f64>,
    /// Median (nearest rank).
    pub median: SettleTime,
    /// 95th percentile (nearest rank).
    pub p95: SettleTime,
    /// Worst member.
    pub worst: SettleTime,
}

impl ArchStats {
    /// Statistics of a list of settle times.
    pub fn of(values: &[SettleTime]) -> Self {
        let mut v: Vec<SettleTime> = values.to_vec();
        v.sort(); // Settled(k) < NotSettled: "not settled" sorts as +∞
        let n = v.len();
        let rank = |p: f64| -> SettleTime {
            if n == 0 {
                return SettleTime::NotSettled;
            }
            let r = ((p * n as f64).ceil() as usize).clamp(1, n);
            v[r - 1]
        };
        let settled: Vec<usize> = v.iter().filter_map(|t| t.samples()).collect();
        Self {
            settled: settled.len(),
            count: n,
            mean_settled: (!settled.is_empty())
                .then(|| settled.iter().sum::<usize>() as f64 / settled.len() as f64),
            median: rank(0.5),
            p95: rank(0.95),
            worst: v.last().copied().unwrap_or(SettleTime::NotSettled),
        }
    }
}

/// The population's results.
#[derive(Debug, Clone, PartialEq)]
pub struct PopulationResult {
    /// The sweep value `at_td` refers to (normalized units).
    pub td: f64,
    /// Every member, in index order.
    pub members: Vec<MemberResult>,
    /// Statistics of the minimum `ta`, PI then CLI.
    pub min_stats: [ArchStats; 2],
    /// Statistics of `ta` at `td`, PI then CLI.
    pub td_stats: [ArchStats; 2],
    /// Members where CLI's minimum `ta` is strictly better, equal, worse than PI's.
    pub cli_vs_pi: [usize; 3],
}

impl PopulationResult {
    /// Indices of members that are unstable or never settle with either architecture.
    pub fn troubled(&self) -> Vec<usize> {
        self.members
            .iter()
            .filter(|m| m.status != MemberStatus::Swept || m.min.iter().any(|t| !t.is_settled()))
            .map(|m| m.index)
            .collect()
    }

    /// The member with the worst minimum `ta` for `arch` (first on ties).
    pub fn worst(&self, arch: Arch) -> Option<&MemberResult> {
        let a = usize::from(arch == Arch::Cli);
        self.members
            .iter()
            .max_by(|x, y| x.min[a].cmp(&y.min[a]).then(y.index.cmp(&x.index)))
    }
}

impl Study {
    /// Sweep `count` members of `pop` with both architectures; `at_td` is reported at the
    /// sweep value of index `td_index`.
    pub fn run_population(
        &self,
        pop: &Population,
        count: usize,
        td_index: usize,
    ) -> Result<PopulationResult> {
        let trajectories = self.trajectories();
        let longest = super::longest(&trajectories);
        let td_index = td_index.min(self.sweep.len().saturating_sub(1));
        // The feedforward inputs are the nominal's: computed once, to the horizon cap.
        let inputs = self.step_inputs(crate::seek::HORIZON_CAP);
        let taps: Vec<Taps> = trajectories.iter().map(Taps::of).collect();
        let members: Vec<MemberResult> = (0..count)
            .into_par_iter()
            .map_init(Workspace::default, |ws, i| {
                self.member_result(pop, i, &taps, longest, td_index, &inputs, ws)
            })
            .collect();
        let pick =
            |f: &dyn Fn(&MemberResult) -> SettleTime| members.iter().map(f).collect::<Vec<_>>();
        let min_stats = [
            ArchStats::of(&pick(&|m| m.min[0])),
            ArchStats::of(&pick(&|m| m.min[1])),
        ];
        let td_stats = [
            ArchStats::of(&pick(&|m| m.at_td[0])),
            ArchStats::of(&pick(&|m| m.at_td[1])),
        ];
        let mut cli_vs_pi = [0usize; 3];
        for m in &members {
            let k = match m.min[1].cmp(&m.min[0]) {
                std::cmp::Ordering::Less => 0,
                std::cmp::Ordering::Equal => 1,
                std::cmp::Ordering::Greater => 2,
            };
            cli_vs_pi[k] += 1;
        }
        Ok(PopulationResult {
            td: self.sweep.get(td_index).copied().unwrap_or(0.0),
            members,
            min_stats,
            td_stats,
            cli_vs_pi,
        })
    }

    // The arguments are the population run's shared state, passed down once per member.
    #[allow(clippy::too_many_arguments)]
    fn member_result(
        &self,
        pop: &Population,
        index: usize,
        taps: &[Taps],
        longest: usize,
        td_index: usize,
        inputs: &StepInputs,
        ws: &mut Workspace,
    ) -> MemberResult {
        let member = pop.member(index, &self.family, self.fs);
        let never = [SettleTime::NotSettled; 2];
        let mut out = MemberResult {
            index,
            params: member.params,
            status: MemberStatus::Swept,
            min: never,
            at_td: never,
        };
        let plant = match member.plant {
            Ok(p) => p,
            Err(e) => {
                out.status = MemberStatus::Invalid(e);
                return out;
            }
        };
        let cl = match CaseLoop::new(&plant, &self.design.compensator) {
            Ok(cl) => cl,
            Err(e) => {
                out.status = MemberStatus::Invalid(e.to_string());
                return out;
            }
        };
        if !cl.is_stable() {
            out.status = MemberStatus::Unstable;
            return out;
        }
        let horizon = self.horizon(&cl, longest);
        let both = self.sweep_both_with(&cl, taps, &horizon, inputs, ws);
        for (a, ta) in both.iter().enumerate() {
            // NotSettled sorts above every settle time, so the minimum is the best settled one.
            out.min[a] = ta.iter().copied().min().unwrap_or(SettleTime::NotSettled);
            out.at_td[a] = ta.get(td_index).copied().unwrap_or(SettleTime::NotSettled);
        }
        out
    }

    /// Every settle time of member `index` (PI, CLI, per sweep value), or why there are
    /// none: the same computation as [`Study::run_population`], one member at a time.
    pub fn member_sweep(
        &self,
        pop: &Population,
        index: usize,
    ) -> std::result::Result<[Vec<SettleTime>; 2], MemberStatus> {
        let trajectories = self.trajectories();
        let longest = super::longest(&trajectories);
        let taps: Vec<Taps> = trajectories.iter().map(Taps::of).collect();
        let plant = pop
            .member(index, &self.family, self.fs)
            .plant
            .map_err(MemberStatus::Invalid)?;
        let cl = CaseLoop::new(&plant, &self.design.compensator)
            .map_err(|e| MemberStatus::Invalid(e.to_string()))?;
        if !cl.is_stable() {
            return Err(MemberStatus::Unstable);
        }
        let horizon = self.horizon(&cl, longest);
        let inputs = self.step_inputs(horizon.samples);
        Ok(self.sweep_both_with(&cl, &taps, &horizon, &inputs, &mut Workspace::default()))
    }

    /// Member `index` of the study's population as a case (to open in the seek screen).
    pub fn population_case(&self, index: usize) -> Option<super::Case> {
        let pop = self.population.as_ref()?;
        let m = pop.member(index, &self.family, self.fs);
        let plant = m.plant.ok()?;
        Some(super::Case {
            name: format!("population member #{index}"),
            plant,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_count_never_settled_as_infinite() {
        let s = |k| SettleTime::Settled(k);
        let v = [s(10), s(12), s(11), SettleTime::NotSettled];
        let st = ArchStats::of(&v);
        assert_eq!(st.settled, 3);
        assert_eq!(st.median, s(11));
        assert_eq!(st.p95, SettleTime::NotSettled);
        assert_eq!(st.worst, SettleTime::NotSettled);
        assert_eq!(st.mean_settled, Some(11.0));
    }

    #[test]
    fn draws_are_reproducible_and_order_free() {
        let pop = Population {
            count: 10,
            seed: 42,
            draws: vec![Draw::Gain(Distribution::Uniform { lo: 0.5, hi: 1.5 })],
        };
        let fam = Family::Discrete(Zpk::new(vec![], vec![], 1.0, 1));
        let a = pop.member(7, &fam, 1000.0);
        let b = pop.member(7, &fam, 1000.0);
        assert_eq!(a, b);
        assert_ne!(pop.member(3, &fam, 1000.0).params, a.params);
        let g = a.params[0].1;
        assert!((0.5..=1.5).contains(&g));
    }
}
