//! Population shards: one slice of a population's members, written by `--shard i/N` and
//! combined by `--merge` into exactly the report a single run gives.
//!
//! A shard records each member losslessly (its status, and its settle times with the
//! difference between "unconfirmed" and "not settled" kept), the bench's fingerprint and
//! the seekbench version, so that shards of different benches or builds are refused
//! rather than mixed.

use serde::{Deserialize, Serialize};

use crate::{
    error::Error,
    inverse::PerArch,
    population::{MemberResult, MemberStatus, PopulationResult},
    seek::SettleTime,
    study::Study,
};

/// The schema name of a shard file.
pub const SCHEMA: &str = "seekbench.shard/1";

/// One shard file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardFile {
    /// [`SCHEMA`].
    pub schema: String,
    /// The seekbench version that wrote it.
    pub version: String,
    /// Preset id.
    pub preset: String,
    /// The bench's fingerprint ([`fingerprint`]).
    pub fingerprint: String,
    /// This shard, from 1.
    pub shard: usize,
    /// Shards in all.
    pub shards: usize,
    /// Members of the whole population.
    pub count: usize,
    /// The sweep index `at_td` figures refer to.
    pub index: usize,
    /// The shard's members, in index order.
    pub members: Vec<ShardMember>,
}

/// One member, lossless.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardMember {
    /// Index in the population.
    pub index: usize,
    /// What was drawn.
    pub params: Vec<(String, f64)>,
    /// How it came out.
    pub status: ShardStatus,
    /// Minimum `ta` over the sweep, PI then CLI.
    pub min: PerArch<SettleRecord>,
    /// `ta` at the chosen sweep value, PI then CLI.
    pub at_value: PerArch<SettleRecord>,
}

/// A member's status.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ShardStatus {
    /// Stable and swept.
    Swept,
    /// Unstable loop.
    Unstable,
    /// No valid plant, and why.
    Invalid(String),
}

/// A settle time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum SettleRecord {
    /// Settled at this sample.
    Settled(usize),
    /// In the band to the end of a capped horizon, unproven after.
    Unconfirmed(usize),
    /// Never.
    NotSettled,
}

impl From<SettleTime> for SettleRecord {
    fn from(t: SettleTime) -> Self {
        match t {
            SettleTime::Settled(k) => SettleRecord::Settled(k),
            SettleTime::Unconfirmed(k) => SettleRecord::Unconfirmed(k),
            SettleTime::NotSettled => SettleRecord::NotSettled,
        }
    }
}

impl From<SettleRecord> for SettleTime {
    fn from(t: SettleRecord) -> Self {
        match t {
            SettleRecord::Settled(k) => SettleTime::Settled(k),
            SettleRecord::Unconfirmed(k) => SettleTime::Unconfirmed(k),
            SettleRecord::NotSettled => SettleTime::NotSettled,
        }
    }
}

/// A fingerprint of everything a member's results depend on: the validated bench (its
/// every number, exactly) and the member count (64-bit FNV-1a, hex).
pub fn fingerprint(study: &Study, count: usize) -> String {
    let text = format!("{:?}|{count}", study.parts());
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The members of shard `shard` of `shards` (from 1) of a population of `count`:
/// contiguous, every member in exactly one shard.
pub fn slice(shard: usize, shards: usize, count: usize) -> std::ops::Range<usize> {
    let at = |i: usize| (i as u128 * count as u128 / shards.max(1) as u128) as usize;
    at(shard.saturating_sub(1))..at(shard)
}

impl ShardMember {
    /// From a member's results.
    pub fn new(m: &MemberResult) -> Self {
        Self {
            index: m.index,
            params: crate::family::param::keyed(&m.params),
            status: match &m.status {
                MemberStatus::Swept => ShardStatus::Swept,
                MemberStatus::Unstable => ShardStatus::Unstable,
                MemberStatus::Invalid(e) => ShardStatus::Invalid(e.to_string()),
            },
            min: m.min.map(SettleRecord::from),
            at_value: m.at_value.map(SettleRecord::from),
        }
    }

    /// Back to a member's results, with its parameters as the population draws them
    /// (the shard's, once [`Merger`] checked them against the seed).
    pub fn result(&self, params: Vec<(crate::family::ParamId, f64)>) -> MemberResult {
        MemberResult {
            index: self.index,
            params,
            status: match &self.status {
                ShardStatus::Swept => MemberStatus::Swept,
                ShardStatus::Unstable => MemberStatus::Unstable,
                ShardStatus::Invalid(why) => {
                    MemberStatus::Invalid(Box::new(Error::Recorded(why.clone())))
                }
            },
            min: self.min.map(SettleTime::from),
            at_value: self.at_value.map(SettleTime::from),
            // Shards are judged at the samples (`--shard` refuses `--intersample`).
            between: None,
        }
    }
}

/// What a shard's member can be checked for without running it: its drawn parameters
/// against the seed (redrawn), and its minimum settle time over the sweep against its
/// settle time at one of the sweep's values (never longer), an unstable member never
/// settling.
fn consistent(study: &Study, m: &ShardMember) -> Result<(), String> {
    if let Some(pop) = study.population() {
        let drawn = crate::family::param::keyed(&pop.params(m.index));
        if drawn != m.params {
            return Err(format!(
                "its parameters {:?} are not what the seed draws for it ({drawn:?}): the shard \
                 was edited or written for another population",
                m.params
            ));
        }
    }
    for a in crate::inverse::Arch::ALL {
        let (min, at) = (m.min[a], m.at_value[a]);
        if let (SettleRecord::Settled(lo), SettleRecord::Settled(v)) = (min, at)
            && lo > v
        {
            return Err(format!(
                "its {} minimum over the sweep ({lo} samples) is longer than its settle time at \
                 a sweep value ({v} samples)",
                a.name()
            ));
        }
        if matches!(min, SettleRecord::NotSettled) && matches!(at, SettleRecord::Settled(_)) {
            return Err(format!(
                "its {} minimum over the sweep is 'not settled' but it settles at a sweep value",
                a.name()
            ));
        }
        if m.status == ShardStatus::Unstable
            && !(matches!(min, SettleRecord::NotSettled) && matches!(at, SettleRecord::NotSettled))
        {
            return Err(format!(
                "it is unstable but records a {} settle time",
                a.name()
            ));
        }
    }
    Ok(())
}

/// Why shards cannot be merged.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct MergeError(pub String);

/// Shards merged one at a time (each file's members kept, the file dropped), into the
/// population result of `study` (preset `id`) with `count` members: every member exactly
/// once, every shard of this bench and build, every member consistent (`consistent`: its draws and minima).
pub struct Merger<'a> {
    id: &'a str,
    study: &'a Study,
    count: usize,
    expected: String,
    members: Vec<Option<MemberResult>>,
    index: Option<usize>,
}

impl<'a> Merger<'a> {
    /// An empty merge.
    pub fn new(id: &'a str, study: &'a Study, count: usize) -> Self {
        Self {
            id,
            study,
            count,
            expected: fingerprint(study, count),
            members: vec![None; count],
            index: None,
        }
    }

    /// Add shard `s` read from `file`.
    pub fn add(&mut self, file: &str, s: &ShardFile) -> Result<(), MergeError> {
        let (id, count, expected) = (self.id, self.count, &self.expected);
        let version = env!("CARGO_PKG_VERSION");
        let refuse = |why: String| Err(MergeError(format!("{file}: {why}")));
        if s.schema != SCHEMA {
            return refuse(format!(
                "is not a shard (schema {:?}, not {SCHEMA})",
                s.schema
            ));
        }
        if s.version != version {
            return refuse(format!(
                "was written by seekbench {}, this is {version}; rerun the shard",
                s.version
            ));
        }
        if s.preset != id || &s.fingerprint != expected || s.count != count {
            return refuse(format!(
                "is a shard of {:?} with {} members (fingerprint {}), not of {id:?} with {count} \
                 (fingerprint {expected}): merge shards of the bench and --members they were \
                 run with",
                s.preset, s.count, s.fingerprint
            ));
        }
        if self.index.is_some_and(|i| i != s.index) {
            return refuse("reports a different sweep value from the other shards".into());
        }
        self.index = Some(s.index);
        for m in &s.members {
            let Some(slot) = self.members.get_mut(m.index) else {
                return refuse(format!("has member {} of a population of {count}", m.index));
            };
            if let Err(why) = consistent(self.study, m) {
                return refuse(format!("member {}: {why}", m.index));
            }
            if slot.is_some() {
                return refuse(format!(
                    "repeats member {}, already in another shard",
                    m.index
                ));
            }
            let params = self
                .study
                .population()
                .map(|p| p.params(m.index))
                .unwrap_or_default();
            *slot = Some(m.result(params));
        }
        Ok(())
    }

    /// The merged result, once every member is there.
    pub fn finish(self) -> Result<PopulationResult, MergeError> {
        let count = self.count;
        let missing: Vec<usize> = (0..count).filter(|&i| self.members[i].is_none()).collect();
        if let (Some(first), Some(last)) = (missing.first(), missing.last()) {
            return Err(MergeError(format!(
                "the shards leave {} of {count} members out (from member {first} to {last}): \
                 give every shard of the run",
                missing.len()
            )));
        }
        let members: Vec<MemberResult> = self.members.into_iter().flatten().collect();
        Ok(PopulationResult::from_members(
            self.study.population_value(self.index.unwrap_or(0)),
            members,
        ))
    }
}
