//! The population part of a preset's report.

use serde::{Deserialize, Serialize};

use crate::{
    family::Population,
    inverse::{Arch, PerArch},
    population::{ArchStats, GridStats, MemberStatus, PopulationBetween, PopulationResult},
    seek::SettleTime,
};

/// A population run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PopulationReport {
    /// Members drawn.
    pub count: usize,
    /// Generator seed (`ChaCha8`, member `i` on stream `i`).
    pub seed: u64,
    /// The sweep value `ta_at_td` figures refer to (normalized units; a duration in
    /// `tm` sweeps).
    pub td: f64,
    /// PI then CLI: statistics of the minimum `ta` over the sweep.
    pub min_ta: PerArch<PopulationStats>,
    /// PI then CLI: statistics of `ta` at `td`.
    pub ta_at_td: PerArch<PopulationStats>,
    /// Fractions of members where CLI's minimum `ta` is strictly better, equal, worse
    /// (unstable and invalid members are in none of the three).
    pub cli_better: f64,
    /// See `cli_better`.
    pub cli_equal: f64,
    /// See `cli_better`.
    pub cli_worse: f64,
    /// Members that are unstable, invalid, or never settle with one architecture.
    pub troubled: Vec<TroubledMember>,
    /// Every member (with `--population`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub members: Option<MemberList>,
    /// The members judged between the samples too (`intersample` above 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub between: Option<PopulationBetweenReport>,
}

/// A population judged between the samples: the members with a continuous model that is
/// their plant, on the grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PopulationBetweenReport {
    /// Grid points per sample (`null`: no member could be judged).
    pub per_sample: Option<usize>,
    /// Members judged between the samples.
    pub judged: usize,
    /// Swept members judged at the samples only, and why (the first one's reason).
    pub at_samples_only: usize,
    /// See `at_samples_only`.
    pub why: Option<String>,
    /// PI then CLI: statistics of the minimum `ta` over the sweep, on the grid.
    pub min_ta: PerArch<GridStatsReport>,
    /// PI then CLI: statistics of `ta` at `td`, on the grid.
    pub ta_at_td: PerArch<GridStatsReport>,
}

/// Statistics of one architecture on the grid; `null` settle figures mean "not settled".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridStatsReport {
    /// `"pi"` or `"cli"`.
    pub arch: String,
    /// Fraction of the judged members that settle.
    pub settled_fraction: f64,
    /// Mean over the settled members, normalized units.
    pub mean_settled: Option<f64>,
    /// Median, samples (a grid point: a multiple of 1/M).
    pub median_samples: Option<f64>,
    /// 95th percentile, samples.
    pub p95_samples: Option<f64>,
    /// Worst member, samples.
    pub worst_samples: Option<f64>,
}

impl GridStatsReport {
    fn new(arch: Arch, s: &GridStats, unit: f64) -> Self {
        Self {
            arch: arch.key().to_string(),
            settled_fraction: s.settled as f64 / s.count.max(1) as f64,
            mean_settled: s.mean_settled.map(|m| m / unit),
            median_samples: s.median,
            p95_samples: s.p95,
            worst_samples: s.worst,
        }
    }
}

impl PopulationBetweenReport {
    fn new(b: &PopulationBetween, unit: f64) -> Self {
        let stats = |st: &PerArch<GridStats>| {
            st.as_ref()
                .map_with(|a, s| GridStatsReport::new(a, s, unit))
        };
        Self {
            per_sample: b.per_sample,
            judged: b.min_stats.pi.count,
            at_samples_only: b.at_samples_only.0,
            why: b.at_samples_only.1.clone(),
            min_ta: stats(&b.min_stats),
            ta_at_td: stats(&b.value_stats),
        }
    }
}

/// Statistics of one architecture; `null` settle figures mean "not settled" (members
/// that never settle count as +∞).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PopulationStats {
    /// `"pi"` or `"cli"`.
    pub arch: String,
    /// Fraction of members that settle.
    pub settled_fraction: f64,
    /// Mean over the settled members, normalized units.
    pub mean_settled: Option<f64>,
    /// Median, samples.
    pub median_samples: Option<usize>,
    /// 95th percentile, samples.
    pub p95_samples: Option<usize>,
    /// Worst member, samples.
    pub worst_samples: Option<usize>,
}

/// A member that needs a look.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TroubledMember {
    /// Index.
    pub index: usize,
    /// `unstable`, `invalid: …`, or `not settled`.
    pub status: String,
    /// What was drawn.
    pub params: Vec<(String, f64)>,
}

/// One member.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MemberReport {
    /// Index.
    pub index: usize,
    /// What was drawn.
    pub params: Vec<(String, f64)>,
    /// `swept`, `unstable` or `invalid: …`.
    pub status: String,
    /// Minimum `ta` in samples, PI then CLI (`null`: never settles).
    pub min_samples: PerArch<Option<usize>>,
    /// `ta` at `td` in samples, PI then CLI.
    pub at_td_samples: PerArch<Option<usize>>,
    /// Judged between the samples too (`intersample` above 1): on the grid, or why at
    /// the samples only (absent at the samples, and for members without a stable loop).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub between: Option<MemberBetweenReport>,
}

/// One member judged between the samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MemberBetweenReport {
    /// Minimum `ta` over the sweep on the grid, samples, PI then CLI (`null`: never
    /// settles).
    pub min_samples: PerArch<Option<f64>>,
    /// `ta` at `td` on the grid, samples.
    pub at_td_samples: PerArch<Option<f64>>,
    /// Why the member is judged at the samples only (then the two above are `null`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at_samples_only: Option<String>,
}

impl MemberBetweenReport {
    fn new(b: &Result<crate::population::MemberBetween, String>) -> Self {
        match b {
            Ok(b) => Self {
                min_samples: b.min,
                at_td_samples: b.at_value,
                at_samples_only: None,
            },
            Err(why) => Self {
                min_samples: PerArch::from_fn(|_| None),
                at_td_samples: PerArch::from_fn(|_| None),
                at_samples_only: Some(why.clone()),
            },
        }
    }
}

fn status(s: &MemberStatus) -> String {
    match s {
        MemberStatus::Swept => "swept".to_string(),
        MemberStatus::Unstable => "unstable".to_string(),
        MemberStatus::Invalid(why) => format!("invalid: {why}"),
    }
}

impl PopulationStats {
    fn new(arch: Arch, s: &ArchStats, unit: f64) -> Self {
        Self {
            arch: arch.key().to_string(),
            settled_fraction: s.settled as f64 / s.count.max(1) as f64,
            mean_settled: s.mean_settled.map(|m| m / unit),
            median_samples: s.median.samples(),
            p95_samples: s.p95.samples(),
            worst_samples: s.worst.samples(),
        }
    }
}

impl PopulationReport {
    /// From a population run; `with_members` lists every member.
    pub fn new(pop: &Population, r: &PopulationResult, unit: f64, with_members: bool) -> Self {
        let stats = |st: &PerArch<ArchStats>| {
            st.as_ref()
                .map_with(|a, s| PopulationStats::new(a, s, unit))
        };
        let n = r.members.len().max(1) as f64;
        let troubled = r
            .troubled()
            .into_iter()
            .map(|i| {
                let m = &r.members[i];
                TroubledMember {
                    index: m.index,
                    status: match m.status {
                        MemberStatus::Swept => "not settled".to_string(),
                        ref s => status(s),
                    },
                    params: crate::family::param::keyed(&m.params),
                }
            })
            .collect();
        let c = &r.cli_vs_pi;
        Self {
            count: r.members.len(),
            seed: pop.seed,
            td: r.value,
            min_ta: stats(&r.min_stats),
            ta_at_td: stats(&r.value_stats),
            cli_better: c.better as f64 / n,
            cli_equal: c.equal as f64 / n,
            cli_worse: c.worse as f64 / n,
            troubled,
            between: r
                .between
                .as_ref()
                .map(|b| PopulationBetweenReport::new(b, unit)),
            members: with_members.then(|| MemberList::Results(std::sync::Arc::clone(&r.members))),
        }
    }
}

/// Every member of a population's report: a run's own results, each written as a
/// [`MemberReport`] when it is needed (a population of millions is never held twice,
/// and its JSON streams), or the reports read back.
#[derive(Debug, Clone, PartialEq)]
pub enum MemberList {
    /// The run's results.
    Results(std::sync::Arc<Vec<crate::population::MemberResult>>),
    /// Reports, as read.
    Reports(Vec<MemberReport>),
}

impl MemberList {
    /// Every member's report, in index order.
    pub fn reports(&self) -> Box<dyn Iterator<Item = std::borrow::Cow<'_, MemberReport>> + '_> {
        use std::borrow::Cow;
        match self {
            MemberList::Results(r) => Box::new(r.iter().map(|m| Cow::Owned(MemberReport::of(m)))),
            MemberList::Reports(v) => Box::new(v.iter().map(Cow::Borrowed)),
        }
    }

    /// Members listed.
    pub fn len(&self) -> usize {
        match self {
            MemberList::Results(r) => r.len(),
            MemberList::Reports(v) => v.len(),
        }
    }

    /// True for none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl Serialize for MemberList {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeSeq;
        let mut seq = s.serialize_seq(Some(self.len()))?;
        for m in self.reports() {
            seq.serialize_element(m.as_ref())?;
        }
        seq.end()
    }
}

impl<'de> Deserialize<'de> for MemberList {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Vec::<MemberReport>::deserialize(d).map(MemberList::Reports)
    }
}

impl MemberReport {
    /// The report of one member's results.
    pub fn of(m: &crate::population::MemberResult) -> Self {
        MemberReport {
            index: m.index,
            params: crate::family::param::keyed(&m.params),
            status: status(&m.status),
            min_samples: m.min.map(SettleTime::samples),
            at_td_samples: m.at_value.map(SettleTime::samples),
            between: m.between.as_deref().map(MemberBetweenReport::new),
        }
    }
}
