//! The batch report: one serializable record per preset, the same data behind every
//! output format (table, JSON, CSV) and the goldens.
//!
//! JSON schema `seekbench.batch/1` (see README "JSON output"): "not settled" is `null`;
//! settle times are given in samples, milliseconds and normalized units; margins are
//! arrays over every crossing in ascending frequency.

use serde::{Deserialize, Serialize};

use crate::{
    inverse::Arch,
    lti::Margins,
    seek::SettleTime,
    study::{Study, SweepResult},
};

/// The JSON schema identifier.
pub const SCHEMA: &str = "seekbench.batch/1";

/// A whole batch run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Always [`SCHEMA`].
    pub schema: String,
    /// One entry per preset (and method, with `--method all`), in the order run.
    pub presets: Vec<PresetReport>,
    /// Methods that are undefined for a preset (with `--method all`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub undefined: Vec<UndefinedMethod>,
}

/// A method that cannot invert a preset's nominal plant, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UndefinedMethod {
    /// Preset id.
    pub preset: String,
    /// Method name.
    pub method: String,
    /// Why.
    pub why: String,
}

/// One preset's results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PresetReport {
    /// Preset id (file stem).
    pub id: String,
    /// Bench name.
    pub name: String,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Samples per normalized unit.
    pub time_unit_samples: f64,
    /// Milliseconds per normalized unit.
    pub time_unit_ms: f64,
    /// Settle band, fraction of the move.
    pub settle_band: f64,
    /// Trajectory profile name.
    pub trajectory: String,
    /// Move distance.
    pub distance: f64,
    /// `"td"` (desired settle time) or `"tm"` (duration).
    pub sweep_of: String,
    /// Sweep values, normalized units.
    pub sweep: Vec<f64>,
    /// The inverse design.
    pub model: ModelReport,
    /// Per true plant, the nominal case first when the preset lists it first.
    pub cases: Vec<CaseReport>,
    /// The population's results, for presets that declare one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub population: Option<PopulationReport>,
}

/// A population run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PopulationReport {
    /// Members drawn.
    pub count: usize,
    /// Generator seed (`ChaCha8`, member `i` on stream `i`).
    pub seed: u64,
    /// The sweep value `at_td` figures refer to (normalized units).
    pub td: f64,
    /// PI then CLI: statistics of the minimum `ta` over the sweep.
    pub min_ta: Vec<PopulationStats>,
    /// PI then CLI: statistics of `ta` at `td`.
    pub ta_at_td: Vec<PopulationStats>,
    /// Fractions of members where CLI's minimum `ta` is strictly better, equal, worse.
    pub cli_better: f64,
    /// See `cli_better`.
    pub cli_equal: f64,
    /// See `cli_better`.
    pub cli_worse: f64,
    /// Members that are unstable, invalid, or never settle with one architecture.
    pub troubled: Vec<TroubledMember>,
    /// Every member (with `--population`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub members: Option<Vec<MemberReport>>,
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
    pub min_samples: [Option<usize>; 2],
    /// `ta` at `td` in samples, PI then CLI.
    pub at_td_samples: [Option<usize>; 2],
}

impl PopulationReport {
    /// From a population run.
    pub fn new(
        pop: &crate::study::Population,
        r: &crate::study::PopulationResult,
        unit: f64,
        with_members: bool,
    ) -> Self {
        use crate::study::population::{ArchStats, MemberStatus};
        let stats = |st: &[ArchStats; 2]| {
            st.iter()
                .zip(["pi", "cli"])
                .map(|(s, a)| PopulationStats {
                    arch: a.to_string(),
                    settled_fraction: s.settled as f64 / s.count.max(1) as f64,
                    mean_settled: s.mean_settled.map(|m| m / unit),
                    median_samples: s.median.samples(),
                    p95_samples: s.p95.samples(),
                    worst_samples: s.worst.samples(),
                })
                .collect()
        };
        let status = |s: &MemberStatus| match s {
            MemberStatus::Swept => "swept".to_string(),
            MemberStatus::Unstable => "unstable".to_string(),
            MemberStatus::Invalid(why) => format!("invalid: {why}"),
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
                    params: m.params.clone(),
                }
            })
            .collect();
        Self {
            count: r.members.len(),
            seed: pop.seed,
            td: r.td,
            min_ta: stats(&r.min_stats),
            ta_at_td: stats(&r.td_stats),
            cli_better: r.cli_vs_pi[0] as f64 / n,
            cli_equal: r.cli_vs_pi[1] as f64 / n,
            cli_worse: r.cli_vs_pi[2] as f64 / n,
            troubled,
            members: with_members.then(|| {
                r.members
                    .iter()
                    .map(|m| MemberReport {
                        index: m.index,
                        params: m.params.clone(),
                        status: status(&m.status),
                        min_samples: [m.min[0].samples(), m.min[1].samples()],
                        at_td_samples: [m.at_td[0].samples(), m.at_td[1].samples()],
                    })
                    .collect()
            }),
        }
    }
}

/// The nominal design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelReport {
    /// Inversion method.
    pub method: String,
    /// `n = deg Bu`.
    pub n: usize,
    /// Plant delay `d`.
    pub d: usize,
    /// Preview (wait) in samples.
    pub preview: usize,
    /// Uninvertible zeros `[re, im]` (conjugates listed once, `im ≥ 0`).
    pub uninvertible_zeros: Vec<[f64; 2]>,
    /// Radius ρ of the partition.
    pub uninvertible_radius: f64,
}

/// One case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseReport {
    /// Case name.
    pub name: String,
    /// False when the true closed loop is unstable (nothing settles).
    pub stable: bool,
    /// Samples simulated.
    pub horizon_samples: usize,
    /// True where the horizon cap bound.
    pub horizon_capped: bool,
    /// Loop margins.
    #[serde(rename = "loop")]
    pub loop_margins: LoopReport,
    /// PI and CLI.
    pub arch: Vec<ArchReport>,
}

/// Margins over every crossing, ascending in frequency.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoopReport {
    /// Phase margin at each gain crossover, degrees.
    pub phase_margin_deg: Vec<f64>,
    /// Each gain crossover, Hz.
    pub gain_crossover_hz: Vec<f64>,
    /// Gain margin at each phase crossover, dB.
    pub gain_margin_db: Vec<f64>,
    /// Each phase crossover, Hz.
    pub phase_crossover_hz: Vec<f64>,
}

/// One architecture's sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArchReport {
    /// `"pi"` or `"cli"`.
    pub arch: String,
    /// Settle time per sweep value, samples (`null`: not settled).
    pub ta_samples: Vec<Option<usize>>,
    /// Settle time per sweep value, normalized units (`null`: not settled).
    pub ta: Vec<Option<f64>>,
    /// Settle time per sweep value, ms (`null`: not settled).
    pub ta_ms: Vec<Option<f64>>,
    /// The minimum, `null` when nothing settled.
    pub minimum: Option<MinimumReport>,
}

/// The minimum achievable settle time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MinimumReport {
    /// Samples.
    pub samples: usize,
    /// Normalized units.
    pub ta: f64,
    /// Milliseconds.
    pub ms: f64,
    /// Every sweep value reaching it, longest first.
    pub at: Vec<f64>,
}

impl LoopReport {
    /// From margins.
    pub fn from_margins(m: &Margins) -> Self {
        Self {
            phase_margin_deg: m.gain_crossovers.iter().map(|c| c.margin).collect(),
            gain_crossover_hz: m.gain_crossovers.iter().map(|c| c.hz).collect(),
            gain_margin_db: m.phase_crossovers.iter().map(|c| c.margin).collect(),
            phase_crossover_hz: m.phase_crossovers.iter().map(|c| c.hz).collect(),
        }
    }
}

impl PresetReport {
    /// Assemble the report of a study and its sweep.
    pub fn new(id: &str, study: &Study, sweep: &SweepResult) -> Self {
        let part = study.design.partition();
        let unit = study.time_unit;
        let fs = study.fs;
        let cases = sweep
            .cases
            .iter()
            .enumerate()
            .map(|(i, c)| CaseReport {
                name: c.case.clone(),
                stable: !c.unstable,
                horizon_samples: c.horizon.samples,
                horizon_capped: c.horizon.capped,
                loop_margins: LoopReport::from_margins(&study.margins(i)),
                arch: c
                    .arch
                    .iter()
                    .map(|a| ArchReport {
                        arch: a.arch.key().to_string(),
                        ta_samples: a.ta.iter().map(|t| t.samples()).collect(),
                        ta: a.ta.iter().map(|t| t.normalized(unit)).collect(),
                        ta_ms: a.ta.iter().map(|t| t.ms(fs)).collect(),
                        minimum: a.minimum.as_ref().map(|m| MinimumReport {
                            samples: m.samples,
                            ta: m.samples as f64 / unit,
                            ms: SettleTime::Settled(m.samples).ms(fs).unwrap_or(0.0),
                            at: m.at.clone(),
                        }),
                    })
                    .collect(),
            })
            .collect();
        Self {
            id: id.to_string(),
            name: study.name.clone(),
            sample_rate_hz: fs,
            time_unit_samples: unit,
            time_unit_ms: study.unit_ms(),
            settle_band: study.band,
            trajectory: study.profile.name().to_string(),
            distance: study.distance,
            sweep_of: sweep.of.key().to_string(),
            sweep: sweep.values.clone(),
            model: ModelReport {
                method: study.design.inverse.method.name(),
                n: study.design.n(),
                d: study.design.d(),
                preview: study.design.preview(),
                uninvertible_zeros: part
                    .uninvertible
                    .iter()
                    .filter(|z| z.im >= 0.0)
                    .map(|z| [z.re, z.im])
                    .collect(),
                uninvertible_radius: part.radius,
            },
            cases,
            population: None,
        }
    }

    /// The report of `arch` in case `case`.
    pub fn arch(&self, case: usize, arch: Arch) -> Option<&ArchReport> {
        self.cases
            .get(case)?
            .arch
            .iter()
            .find(|a| a.arch == arch.key())
    }
}
