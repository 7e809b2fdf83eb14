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
//! loop runs with white measurement noise `v` (seed, stream `k`; a population member its
//! own seed, [`member_seed`]; the same for every learner and architecture) on the
//! fed-back position, `u = C(r − y − v) + u_ff`; the settle time is
//! judged on the true `y`, and the learner sees only `r`, `u_ff` and `y_m = y + v`. The
//! **oracle** is the same seek with the same noise, designed from the true plant itself.

pub mod estimator;
mod generalization;
mod guard;
pub mod ilc;
mod learners;
mod model_learner;
pub mod params;
pub mod population;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, Normal};

use crate::study::{CaseLoop, Study};
use crate::{
    error::{Error, Result},
    inverse::{Arch, Design, PerArch},
    lti::Zpk,
    seek::{
        SettleTime, Trajectory,
        settle_time::{settle_on_grid, settle_time},
    },
};
use params::ParamSet;

pub use generalization::{GeneralizationBetween, GeneralizationRow};

/// An estimate whose designed unit-step feedforward peaks above this many times the
/// nominal design's is too poorly conditioned to use.
pub const CONDITION_BOUND: f64 = 100.0;

/// A seek's `r` and `u_ff`.
type Inputs = (Vec<f64>, Vec<f64>);

/// The noise seed of population member `member` in a run seeded `seed`: its own
/// generator (`ChaCha8`, seeded `seed`, on a stream of its own, disjoint from the seeks'
/// streams), so that every member, and within it every seek (stream `k`), draws its own
/// noise and a population's statistics average over noise as well as over plants. A
/// member run alone (`--adapt member:I`) uses the same seed, so it reproduces that
/// member's population run.
pub fn member_seed(seed: u64, member: usize) -> u64 {
    use rand::RngCore as _;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream((1 << 63) | member as u64);
    rng.next_u64()
}

/// Samples of each seek the model learner fits (from the seek start).
pub const FIT_WINDOW: usize = 400;

/// Who learns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Learner {
    /// The adaptive model inverse: estimate θ, design from it.
    Model,
    /// Norm-optimal ILC on the feedforward signal.
    Ilc,
    /// Shaping `yd` from repetition: an online search over the design space's profiles
    /// and the sweep's `td`, driven by the measured settle times (the nominal design
    /// throughout).
    Shaping,
    /// The model learner that also chooses the sweep value its seeks run at: by the
    /// model (the soonest settle on the estimated plant within the actuator limit) and by
    /// the measured settle times (a value measured worse is rolled back).
    ModelTd,
}

impl Learner {
    /// Name as printed.
    pub fn name(self) -> &'static str {
        match self {
            Learner::Model => "model",
            Learner::Ilc => "ilc",
            Learner::Shaping => "shaping",
            Learner::ModelTd => "model-td",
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
    /// Where the run judges between the samples ([`AdaptResult::between`]): the true
    /// head's settle time on the grid, samples (`None`: not settled, or not judged there).
    pub ta_between: Option<f64>,
    /// The oracle's, likewise.
    pub oracle_between: Option<f64>,
    /// The estimate the seek was designed from (model learner; empty for ILC).
    pub params: Vec<f64>,
    /// The sweep value the seek ran at, where the learner chooses it (`model-td`);
    /// `None`: the run's.
    pub value: Option<f64>,
    /// `‖q^(n+d) yd − y_m‖` over the ILC's error window of the architecture (every
    /// learner, for comparison).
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
    /// The estimate of the design the model learner ends with: the last one its guard
    /// kept (the nominal when it kept none); empty for the other learners.
    pub kept: Vec<f64>,
    /// The estimate after each seek (model learner; `after[k]` designs seek `k + 1`).
    pub after: Vec<Vec<f64>>,
    /// The learned `r`, `u_ff` after the last seek (ILC).
    pub learned: Option<(Vec<f64>, Vec<f64>)>,
    /// ILC's weight and windows at the run's noise.
    pub ilc: Option<ilc::Tuning>,
}

/// How an adaptation run judged its seeks between the samples.
#[derive(Debug, Clone, PartialEq)]
pub enum AdaptBetween {
    /// On the true plant's continuous head, this many points per sample.
    Judged(usize),
    /// The bench asks for it, but the true plant is known by its samples only: why.
    AtSamplesOnly(String),
}

/// A settle time as a run judges it: at the samples, and on the grid where it judges
/// there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Judged {
    at_samples: SettleTime,
    between: Option<f64>,
}

/// One seek on the true plant: its true position, the measured one, and the true head's
/// settle time on the grid (where the run judges there).
pub(crate) struct Ran {
    y: Vec<f64>,
    y_m: Vec<f64>,
    between: Option<f64>,
}

/// An adaptation run.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptResult {
    /// The estimated parameters.
    pub names: Vec<crate::family::ParamId>,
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
    /// Where the bench judges between the samples (`intersample` above 1): on the grid,
    /// or why at the samples only; `None` at the samples.
    pub between: Option<AdaptBetween>,
    /// Without adaptation, on the grid where the run judges there, seek by seek
    /// (samples; `None`: not settled); empty otherwise.
    pub fixed_between: PerArch<Vec<Option<f64>>>,
}

/// Everything a run's seeks share.
struct Bench<'a> {
    study: &'a Study,
    /// The bench's compensator, which every learner's loop closes.
    comp: &'a Zpk,
    truth: CaseLoop,
    yd: Vec<f64>,
    /// The run's sweep value, whose trajectory `yd` is.
    value: f64,
    n: usize,
    noise: Vec<Vec<f64>>,
    keep: bool,
    /// The true plant's grid, where the run judges between the samples.
    grid: Option<crate::lti::Intersample>,
    /// The measurement noise σ the drive is known to have (output units).
    sigma: f64,
    /// The samples every learner's error norm is measured over: the ILC's error window.
    error_window: PerArch<usize>,
}

impl Bench<'_> {
    /// Run one seek on the true plant with the inputs `r`, `u_ff` and seek `k`'s noise:
    /// the true `y` and the measured one.
    fn run(&self, k: usize, r: &[f64], u_ff: &[f64]) -> Ran {
        let v = &self.noise[k];
        let r_noisy: Vec<f64> = r.iter().zip(v).map(|(r, v)| r - v).collect();
        let (mut u, mut y) = (vec![0.0; self.n], vec![0.0; self.n]);
        self.truth.sim.simulate(&r_noisy, u_ff, &mut u, &mut y);
        let y_m = y.iter().zip(v).map(|(y, v)| y + v).collect();
        Ran {
            between: self.between(&u),
            y,
            y_m,
        }
    }

    /// The true head's settle time on the grid from its plant input `u`, where the run
    /// judges between the samples.
    fn between(&self, u: &[f64]) -> Option<f64> {
        let grid = self.grid.as_ref()?;
        // Each sample: M output rows and the state update, over the model's order.
        let (m, order) = (grid.per_sample() as u64, grid.order() as u64);
        crate::seek::closed_loop::meter_work(u.len() as u64 * (m + 2) * order);
        settle_on_grid(
            &grid.output(u),
            grid.per_sample(),
            self.study.distance(),
            self.study.band_width(),
        )
    }

    /// A seek's verdicts.
    fn judged(&self, ran: &Ran) -> Judged {
        Judged {
            at_samples: self.settle(&ran.y),
            between: ran.between,
        }
    }

    fn settle(&self, y: &[f64]) -> SettleTime {
        settle_time(y, self.study.distance(), self.study.band())
    }

    /// `yd` at sweep value `v` over the run's samples (the run's own at its value).
    fn yd_at(&self, v: f64) -> Vec<f64> {
        if v == self.value {
            return self.yd.clone();
        }
        self.study
            .trajectory(v, self.study.sweep_of())
            .samples(self.n)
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
        self.error_for(design, &self.yd, y_m, window)
    }

    /// [`Bench::error`] for the seek of `yd`.
    fn error_for(
        &self,
        design: &Design,
        yd: &[f64],
        y_m: &[f64],
        window: usize,
    ) -> (f64, Vec<f64>) {
        let p = design.preview();
        let e: Vec<f64> = (0..self.n)
            .map(|k| {
                let target = if k >= p { yd[k - p] } else { 0.0 };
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

/// Adaptation on a study: what every run shares (the parameters estimated and the ILC's
/// lifted systems, the nominal's, built once), and the runs.
#[derive(Debug, Clone)]
pub struct Adaptation<'a> {
    study: &'a Study,
    comp: &'a Zpk,
    set: ParamSet,
    ilc: PerArch<ilc::Ilc>,
}

/// Repeated seeks on `true_plant` for a one-off run: [`Adaptation::new`], then
/// [`Adaptation::run`] (build the [`Adaptation`] once for many runs).
pub fn run(
    study: &Study,
    true_plant: &Zpk,
    truth: Option<Vec<f64>>,
    opts: &AdaptOptions,
) -> Result<AdaptResult> {
    Adaptation::new(study)?.run(true_plant, truth, opts)
}

impl<'a> Adaptation<'a> {
    /// A population member's drawn parameters in the estimated order.
    pub fn values_of(&self, drawn: &[(crate::family::ParamId, f64)]) -> Option<Vec<f64>> {
        self.set.values_of(drawn)
    }

    /// The study this adaptation runs on.
    pub fn study(&self) -> &'a Study {
        self.study
    }

    /// Adaptation on `study`.
    ///
    /// Errors: a bench with neither an `adapt:` block nor a population (nothing names the
    /// uncertain parameters).
    pub fn new(study: &'a Study) -> Result<Self> {
        let set = match (&study.parts().adapt_draws, study.population()) {
            (Some(draws), _) => ParamSet::from_draws(draws, study.family().clone(), study.fs())?,
            (None, Some(pop)) => ParamSet::of(pop, study.family(), study.fs())?,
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
        let design = study.design();
        let comp = design.compensator_for("seeks that learn")?;
        let nominal = crate::seek::Loop::new(design.nominal(), comp);
        let nominal_loop = CaseLoop::new(design.nominal(), comp)?;
        let horizon = study
            .horizon(&nominal_loop, study.longest_trajectory())
            .samples;
        let window = ilc::MAX_WINDOW.min(horizon);
        let build = |a: Arch| {
            ilc::Ilc::new(&nominal, a, window, horizon).ok_or_else(|| Error::NoConvergence {
                what: "the ILC's lifted system (the eigenvalues of GᵀG)".into(),
            })
        };
        Ok(Adaptation {
            study,
            comp,
            set,
            ilc: PerArch::new(build(Arch::Pi)?, build(Arch::Cli)?),
        })
    }

    /// The bench of a run on `true_plant`: its loop, the run's trajectory sampled over
    /// the true loop's horizon, and each seek's noise.
    fn bench(
        &self,
        true_plant: &Zpk,
        grid: Option<&crate::lti::Intersample>,
        opts: &AdaptOptions,
    ) -> Result<(Bench<'a>, Trajectory)> {
        crate::study::validate::seek_value(
            opts.value,
            self.study.time_unit(),
            self.study.sweep_of(),
            self.study.profile(),
            self.study.band(),
        )?;
        let truth_loop = CaseLoop::new(true_plant, self.comp)?;
        if let Some(p) = truth_loop.unstable_pole {
            return Err(Error::Invalid {
                what: "the true plant".into(),
                why: format!(
                    "its loop with C is unstable (pole at |z| = {:.6})",
                    p.norm()
                ),
            });
        }
        let trajectory = self.study.trajectory(opts.value, self.study.sweep_of());
        // The true loop's horizon, and at least the ILC's error window.
        let n = self
            .study
            .horizon(
                &truth_loop,
                self.study.longest_trajectory().max(trajectory.length()),
            )
            .samples
            .max(self.ilc.pi.rows.max(self.ilc.cli.rows));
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
            study: self.study,
            comp: self.comp,
            truth: truth_loop,
            yd: trajectory.samples(n),
            value: opts.value,
            n,
            noise,
            keep: opts.keep_signals,
            grid: grid.cloned(),
            sigma: opts.noise,
            error_window: PerArch::from_fn(|a| self.ilc[a].rows),
        };
        Ok((bench, trajectory))
    }

    /// Repeated seeks on `true_plant` (with known true parameters `truth`, if any), each
    /// learner on each architecture.
    ///
    /// Errors: a bench without a population (nothing names the uncertain parameters), an
    /// unstable true loop, a sweep value no trajectory can have.
    pub fn run(
        &self,
        true_plant: &Zpk,
        truth: Option<Vec<f64>>,
        opts: &AdaptOptions,
    ) -> Result<AdaptResult> {
        self.run_judged(true_plant, None, truth, opts)
    }

    /// [`Adaptation::run`] judged where the bench asks: with `grid`, the true plant's
    /// between-sample grid ([`Study::grid_for`]: `Ok` on its continuous model, `Err(why)`
    /// known by its samples only), every seek is also judged on the true head between
    /// the samples (`None`: at the samples only, as [`Adaptation::run`]).
    ///
    /// Errors: as [`Adaptation::run`].
    pub fn run_judged(
        &self,
        true_plant: &Zpk,
        grid: Option<std::result::Result<crate::lti::Intersample, String>>,
        truth: Option<Vec<f64>>,
        opts: &AdaptOptions,
    ) -> Result<AdaptResult> {
        let set = &self.set;
        let (bench, trajectory) = self.bench(
            true_plant,
            grid.as_ref().and_then(|g| g.as_ref().ok()),
            opts,
        )?;
        let between = grid.map(|g| match g {
            Ok(g) => AdaptBetween::Judged(g.per_sample()),
            Err(why) => AdaptBetween::AtSamplesOnly(why),
        });
        let oracle_design = self.study.design_for(true_plant)?;
        let nominal = self.study.design();
        let mut result = AdaptResult {
            names: set.params.iter().map(|p| p.id).collect(),
            nominal: set.nominal(),
            truth,
            trajectory,
            fixed: PerArch::from_fn(|_| Vec::new()),
            runs: Vec::new(),
            seeks_to_oracle: PerArch::from_fn(|_| None),
            generalization: Vec::new(),
            between,
            fixed_between: PerArch::from_fn(|_| Vec::new()),
        };
        for arch in Arch::ALL {
            let (r, u_ff) = bench.inputs(nominal, arch);
            let (or, ou) = bench.inputs(&oracle_design, arch);
            let oracle: Vec<Judged> = (0..opts.seeks)
                .map(|k| bench.judged(&bench.run(k, &or, &ou)))
                .collect();
            let fixed: Vec<Judged> = (0..opts.seeks)
                .map(|k| bench.judged(&bench.run(k, &r, &u_ff)))
                .collect();
            result.fixed[arch] = fixed.iter().map(|j| j.at_samples).collect();
            if bench.grid.is_some() {
                result.fixed_between[arch] = fixed.iter().map(|j| j.between).collect();
            }
            for &learner in &opts.learners {
                let run = match learner {
                    Learner::Model => {
                        model_learner::model_run(&bench, set, arch, opts.seeks, &oracle, false)
                    }
                    Learner::ModelTd => {
                        model_learner::model_run(&bench, set, arch, opts.seeks, &oracle, true)
                    }
                    Learner::Ilc => {
                        learners::ilc_run(&bench, &self.ilc[arch], arch, opts.seeks, &oracle)
                    }
                    Learner::Shaping => {
                        learners::shaping_run(&bench, arch, opts.seeks, opts.value, &oracle)
                    }
                };
                result.runs.push(run);
            }
        }
        self.judge(&bench, set, &oracle_design, opts.value, &mut result);
        Ok(result)
    }
}

/// What the unit tests of the learners share: the built-in disk drive, and run options.
#[cfg(test)]
pub(crate) mod testing {
    use super::{AdaptOptions, Learner};
    use crate::{
        preset::{self, BUILTIN},
        study::Study,
    };

    /// The built-in disk-drive bench.
    pub(crate) fn disk_drive() -> Study {
        let (_, text) = BUILTIN.iter().find(|(id, _)| *id == "disk-drive").unwrap();
        preset::load_str(text).unwrap()
    }

    /// `seeks` seeks at td 1 with noise `noise`, seed 1, by `learners`, signals not kept.
    pub(crate) fn options(seeks: usize, noise: f64, learners: Vec<Learner>) -> AdaptOptions {
        AdaptOptions {
            seeks,
            noise,
            seed: 1,
            learners,
            value: 1.0,
            keep_signals: false,
        }
    }
}
