//! Final-state-control seeks' report (`--batch --final-state`): every method at every
//! `N`, and each method's best, judged between the samples.

use serde::{Deserialize, Serialize};

use crate::{
    feedforward::{FeedforwardResult, OVERSHOOT_LIMIT_BANDS, SeekMethod, StepsResult},
    study::Study,
};

/// One preset's feedforward seeks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FeedforwardReport {
    /// Preset id.
    pub preset: String,
    /// Bench name.
    pub name: String,
    /// Points per sample of the judge (1: at the samples).
    pub intersample: usize,
    /// Feedforward alone (no compensator).
    pub open_loop: bool,
    /// Move distance, output units.
    pub distance: f64,
    /// Settle band half-width, output units.
    pub band: f64,
    /// Overshoot a best row must stay below, output units.
    pub overshoot_limit: f64,
    /// Peak |u| a best row must stay within (the bench's actuator limit), if any.
    pub actuator_limit: Option<f64>,
    /// Peak |Δu| a best row must stay within (the bench's slew limit), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slew_limit: Option<f64>,
    /// Sample rate, Hz.
    pub fs: f64,
    /// The judged members.
    pub members: Vec<String>,
    /// The bench's cases left out: known by their samples only.
    pub not_judged: Vec<String>,
    /// Each method's best row: shortest worst seek time, overshoot and |u| within limits
    /// (a method with no such row has none).
    pub best: Vec<RowReport>,
    /// Every row, method by method, `N` ascending.
    pub rows: Vec<RowReport>,
    /// Method and `N` pairs that could not be designed, and why.
    pub skipped: Vec<SkippedReport>,
    /// The residual vibration of each best row's worst plant, from its seek time to
    /// 10 ms later: a one-sided amplitude spectrum.
    pub residual: Vec<ResidualReport>,
}

/// The residual vibration of one seek.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResidualReport {
    /// The method.
    pub method: String,
    /// Input steps.
    pub steps: usize,
    /// The plant (the row's worst).
    pub member: String,
    /// Window start, samples after the seek start.
    pub from_samples: f64,
    /// Its three largest peaks, `[Hz, amplitude]`, largest first.
    pub peaks: Vec<[f64; 2]>,
    /// Bin frequencies, Hz.
    pub hz: Vec<f64>,
    /// Amplitudes, output units.
    pub amplitude: Vec<f64>,
}

/// A method at an `N` it cannot design, or not run at all.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SkippedReport {
    /// The method.
    pub method: String,
    /// Input steps (`None`: the method as a whole).
    pub steps: Option<usize>,
    /// Why.
    pub why: String,
}

/// One method at one sweep value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RowReport {
    /// `PI`, `CLI`, `fsc`, `fsc-shaped` or `fsc-robust`.
    pub method: String,
    /// Input steps `N` (PI, CLI: their sweep value in samples, rounded).
    pub steps: usize,
    /// The sweep value in samples: `N`, or PI's and CLI's `td` (or `Tm`).
    pub value: f64,
    /// Worst seek time over the members, samples, judged on the grid (`None`: one does
    /// not settle).
    pub worst: Option<f64>,
    /// Median seek time, samples.
    pub median: Option<f64>,
    /// Worst seek time judged at the samples only.
    pub worst_sampled: Option<usize>,
    /// Members the samples call settled before the continuous output is (an excursion
    /// between two samples that they miss).
    pub sampled_differs: usize,
    /// Largest overshoot, output units.
    pub overshoot: f64,
    /// Peak |u|.
    pub peak_u: f64,
    /// Peak |Δu|.
    pub peak_du: f64,
    /// Time-optimal bang-bang on the rigid body at this row's peak |u|, samples.
    pub floor: Option<f64>,
    /// Through the loop with loop-gain errors among the members: the worst seek time of
    /// the members at loop gain 0 %, and of those with an error (what the feedforward
    /// leaves, and what the loop's correction of the gain error takes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub worst_at_zero_gain: Option<f64>,
    /// The worst seek time of the members with a loop-gain error (see above).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub worst_with_gain_error: Option<f64>,
    /// The input, `u(0..N−1)` (empty for PI and CLI).
    pub input: Vec<f64>,
}

impl RowReport {
    fn new(r: &StepsResult, res: &FeedforwardResult) -> Self {
        Self {
            method: r.method.key().into(),
            steps: r.steps,
            value: r.value,
            worst: r.worst(),
            median: r.median(),
            worst_sampled: r.worst_sampled(),
            sampled_differs: r.sampled_differs(),
            overshoot: r.overshoot(),
            peak_u: r.peak_u(),
            peak_du: r.peak_du(),
            floor: res.floor(r.peak_u()),
            worst_at_zero_gain: split(res).and_then(|g| r.worst_of(|i| g[i] == 0.0)),
            worst_with_gain_error: split(res).and_then(|g| r.worst_of(|i| g[i] != 0.0)),
            input: r.input.clone(),
        }
    }
}

/// The members' loop gains when the run goes through the loop and some have an error.
fn split(res: &FeedforwardResult) -> Option<&[f64]> {
    let g = &res.loop_gains;
    (!res.options.open_loop && g.iter().any(|v| *v != 0.0) && g.contains(&0.0)).then_some(g)
}

impl FeedforwardReport {
    /// The report of `res`, run on preset `id`'s `study`.
    pub fn new(id: &str, study: &Study, res: &FeedforwardResult) -> Self {
        let limit = study.design_space().actuator_limit;
        Self {
            preset: id.into(),
            name: study.name().into(),
            intersample: res.options.intersample,
            open_loop: res.options.open_loop,
            distance: res.distance,
            band: res.band,
            overshoot_limit: OVERSHOOT_LIMIT_BANDS * res.band,
            actuator_limit: limit,
            slew_limit: res.slew_limit,
            fs: res.fs,
            members: res.members.clone(),
            not_judged: res.not_judged.clone(),
            best: SeekMethod::ALL
                .iter()
                .filter_map(|&m| res.best(m, limit))
                .map(|r| RowReport::new(r, res))
                .collect(),
            rows: res.rows.iter().map(|r| RowReport::new(r, res)).collect(),
            skipped: res
                .skipped
                .iter()
                .map(|k| SkippedReport {
                    method: k.method.key().into(),
                    steps: k.steps,
                    why: k.why.clone(),
                })
                .collect(),
            residual: res
                .residuals
                .iter()
                .map(|(m, n, r)| ResidualReport {
                    method: m.key().into(),
                    steps: *n,
                    member: r.member.clone(),
                    from_samples: r.from,
                    peaks: r.peaks(3).into_iter().map(|(f, a)| [f, a]).collect(),
                    hz: r.hz.clone(),
                    amplitude: r.amplitude.clone(),
                })
                .collect(),
        }
    }
}
