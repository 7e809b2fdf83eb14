//! Adaptation reports: one true plant seek by seek with the generalization table, a noise
//! study, or a population's gaps to the oracle.

use serde::{Deserialize, Serialize};

use crate::{
    adapt::{
        AdaptBetween, AdaptResult, Learner,
        population::{GapStats, GapsBetween, MemberGaps, WHO},
    },
    inverse::{Arch, PerArch},
    seek::SettleTime,
};

/// One adaptation run on one true plant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AdaptReport {
    /// Measurement noise σ, output units.
    pub noise: f64,
    /// The estimated parameters.
    pub names: Vec<String>,
    /// Their nominal values (the first estimate).
    pub nominal: Vec<f64>,
    /// Their true values, where known.
    pub truth: Option<Vec<f64>>,
    /// Without adaptation, seek by seek, PI then CLI (samples; `null`: not settled).
    pub fixed_ta_samples: PerArch<Vec<Option<usize>>>,
    /// Every learner on every architecture.
    pub runs: Vec<RunReport>,
    /// Model learner: seeks until its design is within one sample of the oracle at every
    /// sweep value (no noise); `null`: not within the run.
    pub seeks_to_oracle: PerArch<Option<usize>>,
    /// After learning, every sweep value (no noise); absent for a population's member
    /// (its gaps are the population's report).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub generalization: Vec<GeneralizationReport>,
    /// Grid points per sample where the seeks are judged between the samples too
    /// (absent: at the samples).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intersample: Option<usize>,
    /// The bench asks for the judge between the samples but the true plant is known by
    /// its samples only: why (absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at_samples_only: Option<String>,
    /// Without adaptation, on the grid (samples; `null`: not settled), where judged there.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fixed_ta_between_samples: Option<PerArch<Vec<Option<f64>>>>,
}

/// One learner on one architecture.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    /// `model` or `ilc`.
    pub learner: String,
    /// `pi` or `cli`.
    pub arch: String,
    /// Each seek's settle time, samples.
    pub ta_samples: Vec<Option<usize>>,
    /// The oracle's on the same seek and noise.
    pub oracle_samples: Vec<Option<usize>>,
    /// The estimate each seek was designed from (model learner).
    pub params: Vec<Vec<f64>>,
    /// The sweep value each seek ran at, where the learner chooses it (`model-td`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub values: Vec<f64>,
    /// `‖q^(n+d) yd − y_m‖` per seek.
    pub error_norm: Vec<f64>,
    /// The estimate after the last seek (model learner).
    pub final_params: Vec<f64>,
    /// The estimate of the design the model learner ends with (the last its guard kept).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub kept: Vec<f64>,
    /// Estimates kept out by the safety checks, and why.
    pub notes: Vec<String>,
    /// The shaping search: each seek's profile.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub profiles: Vec<String>,
    /// Each seek's settle time on the grid, where judged between the samples.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ta_between_samples: Vec<Option<f64>>,
    /// The oracle's on the grid.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub oracle_between_samples: Vec<Option<f64>>,
    /// ILC's weight and windows at the run's noise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ilc: Option<IlcReport>,
}

/// ILC's settings (docs/adapt.md): λ from the noise, the input and error windows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IlcReport {
    /// The weight λ on the change of the learned signal.
    pub lambda: f64,
    /// λ's floor (the weight without noise).
    pub lambda_floor: f64,
    /// The largest per-sample standard deviation of the noise the learning leaves on `y`
    /// (predicted, output units).
    pub noise_on_y: f64,
    /// Samples of the learned signal.
    pub input_window: usize,
    /// Samples of the error it learns from (the input window and the loop's tail).
    pub error_window: usize,
}

/// One sweep value after learning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GeneralizationReport {
    /// Sweep value.
    pub value: f64,
    /// Designed from the true plant, PI then CLI.
    pub oracle: PerArch<Option<usize>>,
    /// The nominal design.
    pub fixed: PerArch<Option<usize>>,
    /// Designed from the model learner's estimate.
    pub model: PerArch<Option<usize>>,
    /// ILC (its signal at the value it learned; the nominal design elsewhere).
    pub ilc: PerArch<Option<usize>>,
    /// The same four on the grid (samples), where judged between the samples.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub between: Option<GeneralizationBetweenReport>,
}

/// A generalization row on the grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GeneralizationBetweenReport {
    /// Designed from the true plant.
    pub oracle: PerArch<Option<f64>>,
    /// The nominal design.
    pub fixed: PerArch<Option<f64>>,
    /// Designed from the model learner's estimate.
    pub model: PerArch<Option<f64>>,
    /// ILC.
    pub ilc: PerArch<Option<f64>>,
}

fn samples(v: &[SettleTime]) -> Vec<Option<usize>> {
    v.iter().map(|t| t.samples()).collect()
}

fn per(p: &PerArch<SettleTime>) -> PerArch<Option<usize>> {
    p.map(SettleTime::samples)
}

/// One member of `--adapt population`, seek by seek, with the fields of a case's run
/// (`--adapt member:I` runs the same member on the same noise, and prints the same).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MemberReport {
    /// The member's index.
    pub member: usize,
    /// Why it was not run, if it was not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub skipped: Option<String>,
    /// Its run.
    #[serde(flatten)]
    pub run: Option<AdaptReport>,
}

impl MemberReport {
    /// Every member's report, in member order.
    pub fn all(members: &[MemberGaps], noise: f64) -> Vec<MemberReport> {
        members
            .iter()
            .map(|m| MemberReport {
                member: m.index,
                skipped: m.skipped.clone(),
                run: m.run.as_deref().map(|r| AdaptReport::new(r, noise)),
            })
            .collect()
    }
}

impl AdaptReport {
    /// The report of `r`, run with noise `noise`.
    pub fn new(r: &AdaptResult, noise: f64) -> Self {
        let judged = matches!(r.between, Some(AdaptBetween::Judged(_)));
        Self {
            intersample: match r.between {
                Some(AdaptBetween::Judged(m)) => Some(m),
                _ => None,
            },
            at_samples_only: match &r.between {
                Some(AdaptBetween::AtSamplesOnly(why)) => Some(why.clone()),
                _ => None,
            },
            fixed_ta_between_samples: judged.then(|| r.fixed_between.clone()),
            noise,
            names: r.names.iter().map(|p| p.key()).collect(),
            nominal: r.nominal.clone(),
            truth: r.truth.clone(),
            fixed_ta_samples: r.fixed.as_ref().map(|v| samples(v)),
            runs: r
                .runs
                .iter()
                .map(|run| RunReport {
                    learner: run.learner.name().to_string(),
                    arch: run.arch.key().to_string(),
                    ta_samples: run.seeks.iter().map(|s| s.ta.samples()).collect(),
                    oracle_samples: run.seeks.iter().map(|s| s.oracle.samples()).collect(),
                    ta_between_samples: if judged {
                        run.seeks.iter().map(|s| s.ta_between).collect()
                    } else {
                        Vec::new()
                    },
                    oracle_between_samples: if judged {
                        run.seeks.iter().map(|s| s.oracle_between).collect()
                    } else {
                        Vec::new()
                    },
                    params: run.seeks.iter().map(|s| s.params.clone()).collect(),
                    values: run.seeks.iter().filter_map(|s| s.value).collect(),
                    error_norm: run.seeks.iter().map(|s| s.error_norm).collect(),
                    final_params: run.final_params.clone(),
                    kept: run.kept.clone(),
                    notes: if run.learner == Learner::Shaping {
                        Vec::new()
                    } else {
                        run.seeks.iter().filter_map(|s| s.note.clone()).collect()
                    },
                    profiles: if run.learner == Learner::Shaping {
                        run.seeks
                            .iter()
                            .map(|s| s.note.clone().unwrap_or_default())
                            .collect()
                    } else {
                        Vec::new()
                    },
                    ilc: run.ilc.map(|t| IlcReport {
                        lambda: t.lambda,
                        lambda_floor: t.floor,
                        noise_on_y: t.noise_on_y,
                        input_window: t.window,
                        error_window: t.rows,
                    }),
                })
                .collect(),
            seeks_to_oracle: r.seeks_to_oracle,
            generalization: r
                .generalization
                .iter()
                .map(|g| GeneralizationReport {
                    value: g.value,
                    oracle: per(&g.oracle),
                    fixed: per(&g.fixed),
                    model: per(&g.model),
                    ilc: per(&g.ilc),
                    between: g.between.as_ref().map(|b| GeneralizationBetweenReport {
                        oracle: b.oracle,
                        fixed: b.fixed,
                        model: b.model,
                        ilc: b.ilc,
                    }),
                })
                .collect(),
        }
    }
}

/// A population's gaps to the oracle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PopulationAdaptReport {
    /// Members run.
    pub members: usize,
    /// Members that could not be run, and why.
    pub skipped: Vec<(usize, String)>,
    /// Per architecture, per learner (`none`, `model`, `ilc`): the last seek at the run's
    /// value, minus the oracle's, samples.
    pub at_value: Vec<GapRow>,
    /// The same at each member's minimum over the sweep (no noise).
    pub at_minimum: Vec<GapRow>,
    /// Where the bench judges between the samples: the same gaps on each member's
    /// continuous head (`null` at the samples).
    #[serde(default)]
    pub between: Option<PopulationBetween>,
}

/// A population's gaps to the oracle judged between the samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PopulationBetween {
    /// Grid points per sample.
    pub per_sample: usize,
    /// Members run but judged at the samples only (no continuous model), and why; the
    /// rows below leave them out.
    pub at_samples_only: Vec<(usize, String)>,
    /// As [`PopulationAdaptReport::at_value`], samples in steps of `1/per_sample`.
    pub at_value: Vec<GapRow<f64>>,
    /// As [`PopulationAdaptReport::at_minimum`].
    pub at_minimum: Vec<GapRow<f64>>,
}

/// One line of gap statistics: whole samples, or on the grid between them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GapRow<T = i64> {
    /// `pi` or `cli`.
    pub arch: String,
    /// `none`, `model` or `ilc`.
    pub learner: String,
    /// Median gap, samples (`null`: not settled).
    pub median: Option<T>,
    /// 95th percentile.
    pub p95: Option<T>,
    /// Worst.
    pub worst: Option<T>,
    /// Members within one sample of the oracle.
    pub within_one: usize,
}

/// The gap rows of `members`, per architecture and learner (`learners` says which ran),
/// from each member's `[none, model, ilc]` gaps `f`.
fn gap_rows<'g, G, T: Copy + PartialOrd + From<i8> + 'g>(
    members: &[&'g G],
    learners: &[&str],
    f: impl Fn(&'g G) -> &'g PerArch<[Option<T>; 3]>,
) -> Vec<GapRow<T>> {
    let mut out = Vec::new();
    for a in Arch::ALL {
        for (w, who) in WHO.iter().enumerate() {
            if w > 0 && !learners.contains(who) {
                continue;
            }
            let v: Vec<Option<T>> = members.iter().map(|g| f(g)[a][w]).collect();
            let s = GapStats::of(&v);
            out.push(GapRow {
                arch: a.key().to_string(),
                learner: (*who).to_string(),
                median: s.median,
                p95: s.p95,
                worst: s.worst,
                within_one: s.within_one,
            });
        }
    }
    out
}

impl PopulationAdaptReport {
    /// The bench asks for the judge between the samples, but no member it ran has a
    /// continuous model.
    pub fn judged_at_samples_only(&self) -> bool {
        self.between
            .as_ref()
            .is_some_and(|b| b.at_samples_only.len() == self.members - self.skipped.len())
    }

    /// The report of members' gaps; `learners` says which columns ran; `per_sample` the
    /// bench's grid points per sample (above 1, the members' gaps between the samples
    /// are reported too).
    pub fn new(gaps: &[MemberGaps], learners: &[&str], per_sample: usize) -> Self {
        let run: Vec<&MemberGaps> = gaps.iter().filter(|g| g.skipped.is_none()).collect();
        let between = (per_sample > 1).then(|| {
            let only_b: Vec<&GapsBetween> = run
                .iter()
                .filter_map(|g| match &g.between {
                    Some(Ok(b)) => Some(b),
                    _ => None,
                })
                .collect();
            PopulationBetween {
                per_sample,
                at_samples_only: run
                    .iter()
                    .filter_map(|g| match &g.between {
                        Some(Ok(_)) => None,
                        Some(Err(why)) => Some((g.index, why.clone())),
                        None => Some((g.index, "not judged between the samples".into())),
                    })
                    .collect(),
                at_value: gap_rows(&only_b, learners, |b| &b.at_value),
                at_minimum: gap_rows(&only_b, learners, |b| &b.at_minimum),
            }
        });
        Self {
            members: gaps.len(),
            skipped: gaps
                .iter()
                .filter_map(|g| g.skipped.clone().map(|s| (g.index, s)))
                .collect(),
            at_value: gap_rows(&run, learners, |g| &g.at_value),
            at_minimum: gap_rows(&run, learners, |g| &g.at_minimum),
            between,
        }
    }
}
