//! What a final-state-control run finds: each member's verdict, each method's rows at
//! every `N`, and the statistics read off them.

use super::{OVERSHOOT_LIMIT_BANDS, Options, Residual, SeekMethod};

/// One member's seek.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    /// Seek time on the judge's grid, in samples (`None`: not settled).
    pub seek: Option<f64>,
    /// Seek time judged at the samples only.
    pub sampled: Option<usize>,
    /// Largest excursion past the target, output units (0 for none).
    pub overshoot: f64,
    /// Peak `|u|` of the plant input.
    pub peak_u: f64,
    /// Peak `|Δu|` from sample to sample (smoothness).
    pub peak_du: f64,
}

/// One method at one sweep value, over the judged members.
#[derive(Debug, Clone, PartialEq)]
pub struct StepsResult {
    /// The method.
    pub method: SeekMethod,
    /// Input steps `N` of a final-state input; for PI and CLI their sweep value in
    /// samples, rounded ([`StepsResult::value`] holds it exactly).
    pub steps: usize,
    /// The sweep value in samples: `N`, or PI's and CLI's sweep value (`td` or `Tm`).
    pub value: f64,
    /// The designed input `u(0..N−1)` (empty for PI and CLI, whose inputs come from the
    /// bench's trajectory).
    pub input: Vec<f64>,
    /// Each judged member's seek, in [`FeedforwardResult::members`] order.
    pub verdicts: Vec<Verdict>,
}

impl StepsResult {
    /// Worst seek time over the members (`None` when one does not settle).
    pub fn worst(&self) -> Option<f64> {
        self.verdicts
            .iter()
            .map(|v| v.seek)
            .try_fold(0.0_f64, |a, s| s.map(|s| a.max(s)))
    }

    /// Worst seek time over the members `keep` selects by index (`None` when one does
    /// not settle, or none is selected).
    pub fn worst_of(&self, keep: impl Fn(usize) -> bool) -> Option<f64> {
        let mut any = false;
        let w = self
            .verdicts
            .iter()
            .enumerate()
            .filter(|(i, _)| keep(*i))
            .map(|(_, v)| {
                any = true;
                v.seek
            })
            .try_fold(0.0_f64, |a, s| s.map(|s| a.max(s)));
        w.filter(|_| any)
    }

    /// Median seek time (a member that does not settle counts as the longest).
    pub fn median(&self) -> Option<f64> {
        let mut t: Vec<f64> = self
            .verdicts
            .iter()
            .map(|v| v.seek.unwrap_or(f64::INFINITY))
            .collect();
        t.sort_by(f64::total_cmp);
        let m = *t.get(t.len() / 2)?;
        m.is_finite().then_some(m)
    }

    /// Worst seek time judged at the samples only.
    pub fn worst_sampled(&self) -> Option<usize> {
        self.verdicts
            .iter()
            .map(|v| v.sampled)
            .try_fold(0, |a, s| s.map(|s| a.max(s)))
    }

    /// Largest overshoot over the members.
    pub fn overshoot(&self) -> f64 {
        self.verdicts
            .iter()
            .map(|v| v.overshoot)
            .fold(0.0, f64::max)
    }

    /// Peak `|u|` over the members.
    pub fn peak_u(&self) -> f64 {
        self.verdicts.iter().map(|v| v.peak_u).fold(0.0, f64::max)
    }

    /// Peak `|Δu|` over the members.
    pub fn peak_du(&self) -> f64 {
        self.verdicts.iter().map(|v| v.peak_du).fold(0.0, f64::max)
    }

    /// Members the samples call settled before the continuous output is: an excursion
    /// outside the band between two samples that the samples miss (the sampled verdict
    /// `k` is earlier than the first sample at or after the continuous one, `⌈t⌉`).
    pub fn sampled_differs(&self) -> usize {
        self.verdicts
            .iter()
            .filter(|v| match (v.seek, v.sampled) {
                (Some(t), Some(k)) => (k as f64) < (t - 1e-9).ceil(),
                (None, Some(_)) => true,
                _ => false,
            })
            .count()
    }
}

/// A method at an `N` it cannot design, or not run at all (`steps` is `None`).
#[derive(Debug, Clone, PartialEq)]
pub struct Skipped {
    /// The method.
    pub method: SeekMethod,
    /// Input steps, or `None` for the method as a whole.
    pub steps: Option<usize>,
    /// Why.
    pub why: String,
}

/// Every method at every `N` of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct FeedforwardResult {
    /// How the seeks were run.
    pub options: Options,
    /// Names of the judged members.
    pub members: Vec<String>,
    /// The bench's cases left out, known by their samples only (no physical model to
    /// steer or to judge between the samples).
    pub not_judged: Vec<String>,
    /// Each judged member's loop-gain error, percent (0 without one).
    pub loop_gains: Vec<f64>,
    /// The move distance and the settle band's half-width, output units.
    pub distance: f64,
    /// The settle band's half-width, output units.
    pub band: f64,
    /// The final-state rows, `N` ascending, then PI's and CLI's, sweep value ascending.
    pub rows: Vec<StepsResult>,
    /// The method and `N` pairs that could not be designed, and why.
    pub skipped: Vec<Skipped>,
    /// The residual vibration of each method's best row (within the bench's actuator
    /// limit), its worst member's: method, `N`, spectrum.
    pub residuals: Vec<(SeekMethod, usize, Residual)>,
    /// Time-optimal bang-bang on the rigid body at the peak |u| of each method's best row:
    /// the physical floor at that current, samples (`None` without a rigid body).
    pub rigid_gain: Option<f64>,
    /// Sample rate, Hz.
    pub fs: f64,
    /// The bench's slew limit on `|u(k) − u(k−1)|`, if it has one.
    pub slew_limit: Option<f64>,
}

impl FeedforwardResult {
    /// The admissible row with the shortest worst seek time of `method`: overshoot below
    /// [`OVERSHOOT_LIMIT_BANDS`] band half-widths, peak |u| within `limit` when given,
    /// peak |Δu| within the bench's slew limit when it has one.
    pub fn best(&self, method: SeekMethod, limit: Option<f64>) -> Option<&StepsResult> {
        self.rows
            .iter()
            .filter(|r| r.method == method)
            .filter(|r| r.overshoot() < OVERSHOOT_LIMIT_BANDS * self.band)
            .filter(|r| limit.is_none_or(|l| r.peak_u() <= l))
            .filter(|r| self.slew_limit.is_none_or(|l| r.peak_du() <= l))
            .filter_map(|r| r.worst().map(|w| (w, r)))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, r)| r)
    }

    /// Time-optimal bang-bang on the rigid body alone at current `peak`: `2√(D/(K·peak))`,
    /// in samples (the input delay not counted).
    pub fn floor(&self, peak: f64) -> Option<f64> {
        let k = self.rigid_gain?;
        (peak > 0.0).then(|| 2.0 * (self.distance.abs() / (k.abs() * peak)).sqrt() * self.fs)
    }
}

/// One seek on the judge's grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// The member.
    pub member: String,
    /// Grid points per sample.
    pub per_sample: usize,
    /// The head position at `t = i/M` samples.
    pub y: Vec<f64>,
    /// The plant input per sample (held for the sample, before the input delay).
    pub u: Vec<f64>,
    /// Its verdict.
    pub verdict: Verdict,
}

/// The verdict of the grid output `y` (`m` points per sample) for plant input `u`.
pub(super) fn verdict(y: &[f64], u: &[f64], m: usize, target: f64, half_width: f64) -> Verdict {
    use crate::seek::settle_time::settle_on_grid;
    let samples: Vec<f64> = y.iter().step_by(m).copied().collect();
    let sign = target.signum();
    Verdict {
        seek: settle_on_grid(y, m, target, half_width),
        sampled: settle_on_grid(&samples, 1, target, half_width).map(|k| k as usize),
        // An excursion below 1e-12 of the move is the rounding of an exact arrival.
        overshoot: Some(y.iter().map(|v| sign * (v - target)).fold(0.0, f64::max))
            .filter(|o| *o > 1e-12 * target.abs())
            .unwrap_or(0.0),
        peak_u: u.iter().map(|v| v.abs()).fold(0.0, f64::max),
        peak_du: u
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(u.first().map_or(0.0, |v| v.abs()), f64::max),
    }
}
