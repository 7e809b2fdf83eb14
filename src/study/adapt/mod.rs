//! Seeks that learn from repetition (the paper's future work): repeated seeks on one true
//! plant, each designed from the current estimate of the uncertain parameters (the model
//! learner), against norm-optimal ILC learning the feedforward signal itself, both on the
//! same seeks and the same measurement noise.
//!
//! - [`params`]: what is estimated — the parameters the population draws, with its bounds.
//! - [`estimator`]: the output-error fit through the closed loop.
//! - [`ilc`]: the lifted norm-optimal ILC baseline.
//!
//! Seek `k` on the true plant `P`: the feedforward (`r`, `u_ff`) is designed, then the
//! loop runs with white measurement noise `v` (seed, stream `k`; the same for every learner
//! and architecture) on the fed-back position, `u = C(r − y − v) + u_ff`; the settle time is
//! judged on the true `y`, and the learner sees only `r`, `u_ff` and `y_m = y + v`. The
//! **oracle** is the same seek with the same noise, designed from the true plant itself.

pub mod estimator;
pub mod ilc;
pub mod params;
pub mod population;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, Normal};

use super::{CaseLoop, Study};
use crate::{
    error::{Error, Result},
    inverse::{Arch, Design, PerArch},
    lti::Zpk,
    seek::{SettleTime, Trajectory, settle_time},
};
use estimator::Record;
use params::ParamSet;

/// An estimate whose designed unit-step feedforward peaks above this many times the
/// nominal design's is too poorly conditioned to use.
pub const CONDITION_BOUND: f64 = 100.0;

/// A seek's `r` and `u_ff`.
type Inputs = (Vec<f64>, Vec<f64>);

/// Samples of each seek the model learner fits (from the seek start).
pub const FIT_WINDOW: usize = 400;

/// Who learns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Learner {
    /// The adaptive model inverse: estimate θ, design from it.
    Model,
    /// Norm-optimal ILC on the feedforward signal.
    Ilc,
    /// Shaping `yd` from repetition: an online search over the sweep's `td` driven by
    /// the measured settle times (the nominal design throughout).
    Shaping,
}

impl Learner {
    /// Name as printed.
    pub fn name(self) -> &'static str {
        match self {
            Learner::Model => "model",
            Learner::Ilc => "ilc",
            Learner::Shaping => "shaping",
        }
    }
}

/// How an adaptation run goes.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptOptions {
    /// Seeks.
    pub seeks: usize,
    /// Measurement noise σ, output units.
    pub noise: f64,
    /// Noise seed.
    pub seed: u64,
    /// The learners to run.
    pub learners: Vec<Learner>,
    /// The sweep value (normalized units) the seeks are made at.
    pub value: f64,
    /// Keep each seek's true position (for plotting; off for populations).
    pub keep_signals: bool,
}

/// One seek of a learner.
#[derive(Debug, Clone, PartialEq)]
pub struct SeekOutcome {
    /// Settle time of the true position.
    pub ta: SettleTime,
    /// The oracle's settle time on the same seek and noise.
    pub oracle: SettleTime,
    /// The estimate the seek was designed from (model learner; empty for ILC).
    pub params: Vec<f64>,
    /// `‖q^(n+d) yd − y_m‖` over the ILC window (every learner, for comparison).
    pub error_norm: f64,
    /// Why the newest estimate was not used, if it was not.
    pub note: Option<String>,
    /// The true position, when the run keeps signals.
    pub y: Vec<f64>,
}

/// One learner on one architecture.
#[derive(Debug, Clone, PartialEq)]
pub struct LearnerRun {
    /// Who learns.
    pub learner: Learner,
    /// Which architecture.
    pub arch: Arch,
    /// Every seek, in order.
    pub seeks: Vec<SeekOutcome>,
    /// The estimate after the last seek (model learner).
    pub final_params: Vec<f64>,
    /// The estimate after each seek (model learner; `after[k]` designs seek `k + 1`).
    pub after: Vec<Vec<f64>>,
    /// The learned `r`, `u_ff` after the last seek (ILC).
    pub learned: Option<(Vec<f64>, Vec<f64>)>,
}

/// One sweep value after learning: every design judged on the true plant without noise.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneralizationRow {
    /// Sweep value, normalized units.
    pub value: f64,
    /// Designed from the true plant.
    pub oracle: PerArch<SettleTime>,
    /// The nominal design (no adaptation).
    pub fixed: PerArch<SettleTime>,
    /// Designed from the model learner's final estimate.
    pub model: PerArch<SettleTime>,
    /// ILC: its learned signal at the value it learned at; elsewhere the nominal design
    /// (the learned signal belongs to the old `yd`).
    pub ilc: PerArch<SettleTime>,
}

/// An adaptation run.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptResult {
    /// The estimated parameters' names.
    pub names: Vec<String>,
    /// Their nominal values (the first estimate).
    pub nominal: Vec<f64>,
    /// Their true values, where the true plant is a population member or given.
    pub truth: Option<Vec<f64>>,
    /// The seeks' trajectory.
    pub trajectory: Trajectory,
    /// Without adaptation (the nominal design), per architecture, seek by seek.
    pub fixed: crate::inverse::PerArch<Vec<SettleTime>>,
    /// Every learner on every architecture.
    pub runs: Vec<LearnerRun>,
    /// The model learner: after how many seeks the design from its estimate is within
    /// one sample of the oracle at every sweep value (without noise), per architecture;
    /// `None`: not within the run.
    pub seeks_to_oracle: PerArch<Option<usize>>,
    /// After learning at the run's value, the whole sweep.
    pub generalization: Vec<GeneralizationRow>,
}

/// Everything a run's seeks share.
struct Bench<'a> {
    study: &'a Study,
    truth: CaseLoop,
    yd: Vec<f64>,
    n: usize,
    noise: Vec<Vec<f64>>,
    keep: bool,
}

impl Bench<'_> {
    /// Run one seek on the true plant with the inputs `r`, `u_ff` and seek `k`'s noise:
    /// the true `y` and the measured one.
    fn run(&self, k: usize, r: &[f64], u_ff: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let v = &self.noise[k];
        let r_noisy: Vec<f64> = r.iter().zip(v).map(|(r, v)| r - v).collect();
        let (mut u, mut y) = (vec![0.0; self.n], vec![0.0; self.n]);
        self.truth.sim.simulate(&r_noisy, u_ff, &mut u, &mut y);
        let y_m = y.iter().zip(v).map(|(y, v)| y + v).collect();
        (y, y_m)
    }

    fn settle(&self, y: &[f64]) -> SettleTime {
        settle_time(y, self.study.distance(), self.study.band())
    }

    /// The inputs of `design` for the run's `yd`.
    fn inputs(&self, design: &Design, arch: Arch) -> (Vec<f64>, Vec<f64>) {
        self.inputs_for(design, arch, &self.yd)
    }

    /// The inputs of `design` for `yd`.
    fn inputs_for(&self, design: &Design, arch: Arch, yd: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let (mut r, mut u_ff) = (vec![0.0; self.n], vec![0.0; self.n]);
        design.feedforward(arch, yd, &mut r, &mut u_ff, &mut Vec::new());
        (r, u_ff)
    }

    /// `‖y* − y_m‖` over the first `window` samples and the error itself.
    fn error(&self, design: &Design, y_m: &[f64], window: usize) -> (f64, Vec<f64>) {
        let p = design.preview();
        let e: Vec<f64> = (0..self.n)
            .map(|k| {
                let target = if k >= p { self.yd[k - p] } else { 0.0 };
                target - y_m[k]
            })
            .collect();
        let norm = e[..window.min(self.n)]
            .iter()
            .map(|x| x * x)
            .sum::<f64>()
            .sqrt();
        (norm, e)
    }
}

/// What every adaptation run on a study shares: the parameters and the ILC's lifted
/// systems (the nominal's, built once).
#[derive(Debug, Clone)]
pub struct AdaptContext {
    set: ParamSet,
    ilc: PerArch<ilc::Ilc>,
}

impl AdaptContext {
    /// A population member's drawn parameters in the estimated order.
    pub fn values_of(&self, drawn: &[(String, f64)]) -> Option<Vec<f64>> {
        self.set.values_of(drawn)
    }
}

impl Study {
    /// The shared part of adaptation runs on this study.
    ///
    /// Errors: a bench with neither an `adapt:` block nor a population (nothing names the
    /// uncertain parameters).
    pub fn adapt_context(&self) -> Result<AdaptContext> {
        let set = match (&self.parts().adapt_draws, self.population()) {
            (Some(draws), _) => ParamSet::from_draws(draws, self.family().clone(), self.fs())?,
            (None, Some(pop)) => ParamSet::of(pop, self.family(), self.fs())?,
            (None, None) => {
                return Err(Error::Invalid {
                    what: "adaptation".into(),
                    why: "the bench declares no population and no adapt block, so nothing \
                          names the parameters to estimate (add adapt: (params: [ModeHz(mode: \
                          0, hz: Uniform(lo: …, hi: …))]))"
                        .into(),
                });
            }
        };
        let design = self.design();
        let nominal = crate::seek::Loop::new(design.nominal(), design.compensator());
        let nominal_loop = CaseLoop::new(design.nominal(), design.compensator())?;
        let window = ilc::MAX_WINDOW.min(
            self.horizon(&nominal_loop, self.longest_trajectory())
                .samples,
        );
        let build = |a: Arch| {
            ilc::Ilc::new(&nominal, a, window).ok_or_else(|| Error::NoConvergence {
                what: "the ILC's lifted system (GᵀG + λI is not positive definite)".into(),
            })
        };
        Ok(AdaptContext {
            set,
            ilc: PerArch::new(build(Arch::Pi)?, build(Arch::Cli)?),
        })
    }

    /// The design of the study's method and compensator on another nominal plant.
    fn design_for(&self, plant: &Zpk) -> Result<Design> {
        Design::new(plant, self.design().compensator(), self.design().options())
    }

    /// Repeated seeks on `true_plant` (with known true parameters `truth`, if any), each
    /// learner on each architecture.
    ///
    /// Errors: a bench without a population (nothing names the uncertain parameters), an
    /// unstable true loop, a sweep value no trajectory can have.
    pub fn adapt(
        &self,
        true_plant: &Zpk,
        truth: Option<Vec<f64>>,
        opts: &AdaptOptions,
    ) -> Result<AdaptResult> {
        self.adapt_in(&self.adapt_context()?, true_plant, truth, opts)
    }

    /// [`Study::adapt`] with a context built once ([`Study::adapt_context`]).
    pub fn adapt_in(
        &self,
        ctx: &AdaptContext,
        true_plant: &Zpk,
        truth: Option<Vec<f64>>,
        opts: &AdaptOptions,
    ) -> Result<AdaptResult> {
        let set = &ctx.set;
        super::validate::seek_value(
            opts.value,
            self.time_unit(),
            self.sweep_of(),
            self.profile(),
            self.band(),
        )?;
        let truth_loop = CaseLoop::new(true_plant, self.design().compensator())?;
        if let Some(p) = truth_loop.unstable_pole {
            return Err(Error::Invalid {
                what: "the true plant".into(),
                why: format!(
                    "its loop with C is unstable (pole at |z| = {:.6})",
                    p.norm()
                ),
            });
        }
        let trajectory = self.trajectory(opts.value, self.sweep_of());
        let n = self
            .horizon(
                &truth_loop,
                self.longest_trajectory().max(trajectory.length()),
            )
            .samples;
        let noise = (0..opts.seeks)
            .map(|k| {
                let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
                rng.set_stream(k as u64);
                match Normal::new(0.0, opts.noise) {
                    Ok(d) if opts.noise > 0.0 => (0..n).map(|_| d.sample(&mut rng)).collect(),
                    _ => vec![0.0; n],
                }
            })
            .collect();
        let bench = Bench {
            study: self,
            truth: truth_loop,
            yd: trajectory.samples(n),
            n,
            noise,
            keep: opts.keep_signals,
        };
        let oracle_design = self.design_for(true_plant)?;
        let nominal = self.design();
        let mut result = AdaptResult {
            names: set.params.iter().map(|p| p.name.clone()).collect(),
            nominal: set.nominal(),
            truth,
            trajectory,
            fixed: PerArch::from_fn(|_| Vec::new()),
            runs: Vec::new(),
            seeks_to_oracle: PerArch::from_fn(|_| None),
            generalization: Vec::new(),
        };
        for arch in Arch::ALL {
            let (r, u_ff) = bench.inputs(nominal, arch);
            let (or, ou) = bench.inputs(&oracle_design, arch);
            let oracle: Vec<SettleTime> = (0..opts.seeks)
                .map(|k| bench.settle(&bench.run(k, &or, &ou).0))
                .collect();
            result.fixed[arch] = (0..opts.seeks)
                .map(|k| bench.settle(&bench.run(k, &r, &u_ff).0))
                .collect();
            for &learner in &opts.learners {
                let run = match learner {
                    Learner::Model => model_run(&bench, set, arch, opts.seeks, &oracle),
                    Learner::Ilc => ilc_run(&bench, &ctx.ilc[arch], arch, opts.seeks, &oracle),
                    Learner::Shaping => shaping_run(&bench, arch, opts.seeks, opts.value, &oracle),
                };
                result.runs.push(run);
            }
        }
        self.judge(&bench, set, &oracle_design, opts.value, &mut result);
        Ok(result)
    }

    /// Every sweep value's settle time on the true plant, without noise, with `design`
    /// (or, at `learned_at`, with the ILC's learned inputs).
    fn sweep_on_truth(
        &self,
        truth: &CaseLoop,
        design: &Design,
        learned: Option<(f64, &PerArch<Inputs>)>,
    ) -> Vec<PerArch<SettleTime>> {
        let horizon = self.horizon(truth, self.longest_trajectory());
        self.sweep_values()
            .iter()
            .map(|&v| {
                PerArch::from_fn(|a| {
                    if let Some((at, inputs)) = learned {
                        if v == at {
                            let (r, u_ff) = &inputs[a];
                            let n = r.len();
                            let (mut u, mut y) = (vec![0.0; n], vec![0.0; n]);
                            truth.sim.simulate(r, u_ff, &mut u, &mut y);
                            return settle_time(&y, self.distance(), self.band());
                        }
                    }
                    let t = self.trajectory(v, self.sweep_of());
                    crate::seek::run(design, &truth.sim, a, &t, self.band(), &horizon).settle
                })
            })
            .collect()
    }

    /// Seeks to the oracle, and the generalization table.
    fn judge(
        &self,
        bench: &Bench<'_>,
        set: &ParamSet,
        oracle: &Design,
        value: f64,
        result: &mut AdaptResult,
    ) {
        let within = |a: &[PerArch<SettleTime>], b: &[PerArch<SettleTime>], arch: Arch| {
            a.iter()
                .zip(b)
                .all(|(x, y)| match (x[arch].samples(), y[arch].samples()) {
                    (Some(p), Some(q)) => p.abs_diff(q) <= 1,
                    (None, None) => true,
                    _ => false,
                })
        };
        let oracle_sweep = self.sweep_on_truth(&bench.truth, oracle, None);
        let fixed_sweep = self.sweep_on_truth(&bench.truth, self.design(), None);
        let design_of = |theta: &[f64]| set.plant(theta).and_then(|p| self.design_for(&p)).ok();
        let mut model_sweep = fixed_sweep.clone();
        for run in result.runs.iter().filter(|r| r.learner == Learner::Model) {
            let a = run.arch;
            if within(&fixed_sweep, &oracle_sweep, a) {
                result.seeks_to_oracle[a] = Some(0);
            } else {
                for (k, theta) in run.after.iter().enumerate() {
                    let Some(d) = design_of(theta) else { continue };
                    if within(
                        &self.sweep_on_truth(&bench.truth, &d, None),
                        &oracle_sweep,
                        a,
                    ) {
                        result.seeks_to_oracle[a] = Some(k + 1);
                        break;
                    }
                }
            }
            if let Some(d) = design_of(&run.final_params) {
                for (row, s) in
                    model_sweep
                        .iter_mut()
                        .zip(self.sweep_on_truth(&bench.truth, &d, None))
                {
                    row[a] = s[a];
                }
            }
        }
        let mut ilc_sweep = fixed_sweep.clone();
        let ilc_runs: Vec<&LearnerRun> = result
            .runs
            .iter()
            .filter(|r| r.learner == Learner::Ilc)
            .collect();
        if let [pi, cli] = ilc_runs[..] {
            if let (Some(p), Some(c)) = (&pi.learned, &cli.learned) {
                let inputs = PerArch::new(p.clone(), c.clone());
                ilc_sweep =
                    self.sweep_on_truth(&bench.truth, self.design(), Some((value, &inputs)));
            }
        }
        result.generalization = self
            .sweep_values()
            .iter()
            .enumerate()
            .map(|(j, &v)| GeneralizationRow {
                value: v,
                oracle: oracle_sweep[j],
                fixed: fixed_sweep[j],
                model: model_sweep[j],
                ilc: ilc_sweep[j],
            })
            .collect();
    }
}

/// The peak of a design's unit-step feedforward inputs.
fn conditioning(design: &Design, arch: Arch) -> f64 {
    let n = 200;
    let yd = vec![1.0; n];
    let (mut r, mut u_ff) = (vec![0.0; n], vec![0.0; n]);
    design.feedforward(arch, &yd, &mut r, &mut u_ff, &mut Vec::new());
    r.iter().chain(&u_ff).fold(0.0_f64, |m, v| m.max(v.abs()))
}

fn model_run(
    bench: &Bench<'_>,
    set: &ParamSet,
    arch: Arch,
    seeks: usize,
    oracle: &[SettleTime],
) -> LearnerRun {
    let study = bench.study;
    let comp = study.design().compensator();
    let bound = CONDITION_BOUND * conditioning(study.design(), arch);
    let mut theta = set.nominal();
    let mut good = (theta.clone(), study.design().clone());
    let mut records = Vec::new();
    let mut after = Vec::with_capacity(seeks);
    let mut out = Vec::with_capacity(seeks);
    for (k, &oracle_k) in oracle.iter().enumerate().take(seeks) {
        // Design from the newest estimate when it is safe, else from the last good one.
        let mut note = None;
        if theta != good.0 {
            match set.plant(&theta).and_then(|p| study.design_for(&p)) {
                Ok(d) if conditioning(&d, arch) <= bound => good = (theta.clone(), d),
                Ok(_) => {
                    note = Some(format!(
                        "estimate {theta:?} kept out: its inverse is worse conditioned than \
                         {CONDITION_BOUND} times the nominal's; the last good model is used"
                    ));
                }
                Err(e) => {
                    note = Some(format!(
                        "estimate {theta:?} kept out ({e}); the last good model is used"
                    ));
                }
            }
        }
        let (r, u_ff) = bench.inputs(&good.1, arch);
        let (y, y_m) = bench.run(k, &r, &u_ff);
        let (error_norm, _) = bench.error(&good.1, &y_m, ilc::MAX_WINDOW);
        out.push(SeekOutcome {
            ta: bench.settle(&y),
            oracle: oracle_k,
            params: good.0.clone(),
            error_norm,
            note,
            y: if bench.keep { y } else { Vec::new() },
        });
        // The fit sees the first samples, where the move excites the loop.
        let w = FIT_WINDOW.min(y_m.len());
        records.push(Record {
            r: r[..w].to_vec(),
            u_ff: u_ff[..w].to_vec(),
            y_m: y_m[..w].to_vec(),
        });
        theta = estimator::fit(set, comp, &records, &theta);
        after.push(theta.clone());
    }
    LearnerRun {
        learner: Learner::Model,
        arch,
        seeks: out,
        final_params: theta,
        after,
        learned: None,
    }
}

fn ilc_run(
    bench: &Bench<'_>,
    learner: &ilc::Ilc,
    arch: Arch,
    seeks: usize,
    oracle: &[SettleTime],
) -> LearnerRun {
    let design = bench.study.design();
    let window = learner.window;
    let (mut r, mut u_ff) = bench.inputs(design, arch);
    let mut out = Vec::with_capacity(seeks);
    for (k, &oracle_k) in oracle.iter().enumerate().take(seeks) {
        let (y, y_m) = bench.run(k, &r, &u_ff);
        let (error_norm, e) = bench.error(design, &y_m, window);
        out.push(SeekOutcome {
            ta: bench.settle(&y),
            oracle: oracle_k,
            params: Vec::new(),
            error_norm,
            note: None,
            y: if bench.keep { y } else { Vec::new() },
        });
        match arch {
            Arch::Pi => learner.update(&mut u_ff, &e),
            Arch::Cli => learner.update(&mut r, &e),
        }
    }
    LearnerRun {
        learner: Learner::Ilc,
        arch,
        seeks: out,
        final_params: Vec::new(),
        after: Vec::new(),
        learned: Some((r, u_ff)),
    }
}

/// The sweep value to try next: the untried neighbours of the best measured so far, the
/// shorter first; the best itself once both are known (`measured[j]`: the best settle time
/// measured at value `j`, `None` untried).
fn next_value(measured: &[Option<SettleTime>], best: usize) -> usize {
    for j in [best + 1, best.wrapping_sub(1)] {
        if j < measured.len() && measured[j].is_none() {
            return j;
        }
    }
    best
}

/// The best measured value: the shortest settle time, the longer value on a tie.
fn best_measured(measured: &[Option<SettleTime>]) -> Option<usize> {
    (0..measured.len())
        .filter_map(|j| measured[j].map(|t| (t, j)))
        .min()
        .map(|(_, j)| j)
}

fn shaping_run(
    bench: &Bench<'_>,
    arch: Arch,
    seeks: usize,
    value: f64,
    oracle: &[SettleTime],
) -> LearnerRun {
    let study = bench.study;
    let values = study.sweep_values();
    let mut j = values
        .iter()
        .position(|&v| v == value)
        .unwrap_or(values.len().saturating_sub(1));
    let mut measured: Vec<Option<SettleTime>> = vec![None; values.len()];
    let mut out = Vec::with_capacity(seeks);
    for (k, &oracle_k) in oracle.iter().enumerate().take(seeks) {
        let yd = study
            .trajectory(values[j], study.sweep_of())
            .samples(bench.n);
        let (r, u_ff) = bench.inputs_for(study.design(), arch, &yd);
        let (y, y_m) = bench.run(k, &r, &u_ff);
        // The drive sees its measured position; the better of repeated measurements of
        // one value is kept.
        let seen = bench.settle(&y_m);
        measured[j] = Some(measured[j].map_or(seen, |prev| prev.min(seen)));
        out.push(SeekOutcome {
            ta: bench.settle(&y),
            oracle: oracle_k,
            params: vec![values[j]],
            error_norm: 0.0,
            note: None,
            y: if bench.keep { y } else { Vec::new() },
        });
        j = next_value(&measured, best_measured(&measured).unwrap_or(j));
    }
    LearnerRun {
        learner: Learner::Shaping,
        arch,
        seeks: out,
        final_params: vec![values[j]],
        after: Vec::new(),
        learned: None,
    }
}
