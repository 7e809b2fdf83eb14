//! Feedforward seeks as the NSS benchmark poses them: final-state-control inputs of `N`
//! steps ([`crate::inverse::final_state`]), run on the bench's members alone
//! (`u = u_ff`, no compensator) or through its loop, and judged on the continuous head
//! position between the samples ([`crate::lti::Intersample`]).
//!
//! - The input is designed on the bench's full-order model (the population's plant when
//!   it varies one around a reduced nominal, else the nominal); `fsc-robust` brings the
//!   bench's nominal exactly to rest and weighs the members' residual vibration.
//! - Feedforward alone is judged on the members at loop gain 0 % (a gain error leaves the
//!   head off target for good without a loop: the benchmark judges such a design there
//!   alone). Through the loop, every member is judged, with `r` the nominal's response to
//!   the input (the loop sees no error on the nominal plant).
//! - Each seek runs until every mode has decayed to 1e-10 of its size after the input
//!   ends (the horizon rule of DESIGN §6, on the member's own poles, or the closed loop's),
//!   so its settle time is final.
//!
//! Entry type: [`FeedforwardRun`]; the residual vibration's spectrum in [`spectrum`].

mod design;
mod paper;
mod result;
pub mod spectrum;
mod trace;

pub use crate::inverse::final_state::FscMethod;
pub use result::{FeedforwardResult, Skipped, StepsResult, Trace, Verdict};
pub use spectrum::Residual;

use rayon::prelude::*;
use result::verdict;

use crate::{
    error::{Error, Result},
    family::{Family, ParamId},
    inverse::{
        Arch,
        final_state::{self, Member as RobustMember, RestToRest, RobustWeights, Shaping},
    },
    limits::{HORIZON_CAP, MAX_FSC_STEPS},
    lti::{Intersample, ModalTerm, SampledSs, Zpk},
    seek::{Loop, horizon::decay_samples},
    study::Study,
};

/// The benchmark's limit on overshoot, in settle-band half-widths: 0.5 track over its
/// ±0.1-track band ("an overshoot of 0.5 track or more is undesirable").
pub const OVERSHOOT_LIMIT_BANDS: f64 = 5.0;

/// What a row of the final-state table is: one of the paper's architectures with the
/// bench's own design (its sweep value a `td`), or a final-state-control input (its
/// sweep value the steps `N`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SeekMethod {
    /// PI or CLI, the bench's trajectory and inversion method.
    Paper(Arch),
    /// A final-state-control input.
    Fsc(FscMethod),
}

impl SeekMethod {
    /// All five, in table order: the paper's two, then the final-state methods.
    pub const ALL: [SeekMethod; 5] = [
        SeekMethod::Paper(Arch::Pi),
        SeekMethod::Paper(Arch::Cli),
        SeekMethod::Fsc(FscMethod::Fsc),
        SeekMethod::Fsc(FscMethod::Shaped),
        SeekMethod::Fsc(FscMethod::Robust),
    ];

    /// Table spelling: `PI`, `CLI`, or the final-state method's key.
    pub fn key(self) -> &'static str {
        match self {
            SeekMethod::Paper(a) => a.name(),
            SeekMethod::Fsc(m) => m.key(),
        }
    }
}

/// How the seeks are run and judged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Options {
    /// Grid points per sample of the judge (1: at the samples only).
    pub intersample: usize,
    /// Feedforward alone (`u = u_ff`), without the compensator.
    pub open_loop: bool,
}

/// The benchmark's judge: 10 points per sample (its example's simulation grid).
pub const BENCHMARK_INTERSAMPLE: usize = 10;

impl Options {
    /// How `study`'s seeks run and are judged when `intersample` and `open_loop` are
    /// what was asked: feedforward alone when its bench has no loop (`feedback: false`)
    /// whatever was asked; on the asked grid, else the bench's own when it is finer than
    /// the samples, else the benchmark's [`BENCHMARK_INTERSAMPLE`] — at the samples for a
    /// plant given in discrete time, which has nothing between them.
    pub fn for_study(study: &Study, intersample: Option<usize>, open_loop: bool) -> Self {
        let own = study.intersample();
        let default = if own > 1 {
            own
        } else if study.family().is_continuous() {
            BENCHMARK_INTERSAMPLE
        } else {
            1
        };
        Self {
            intersample: intersample.unwrap_or(default),
            open_loop: open_loop || !study.feedback(),
        }
    }
}

impl Default for Options {
    fn default() -> Self {
        Self {
            intersample: BENCHMARK_INTERSAMPLE,
            open_loop: true,
        }
    }
}

/// A member, ready to judge.
struct Judged {
    name: String,
    sampled: SampledSs,
    grid: Intersample,
    plant: Zpk,
    /// Samples for its slowest mode to decay to 1e-10 (integrators left out).
    decay: usize,
    /// Its loop-gain error, percent (0 without one).
    loop_gain: f64,
}

/// What a run's inputs and judges share.
struct Setup {
    full: RestToRest,
    nominal: RestToRest,
    members: Vec<Judged>,
    shaping: Shaping,
    window: usize,
}

/// Feedforward seeks of a study's bench, by final-state control.
pub struct FeedforwardRun<'a> {
    study: &'a Study,
    options: Options,
    /// The compensator the seeks run through (`None`: feedforward alone).
    comp: Option<&'a Zpk>,
}

impl<'a> FeedforwardRun<'a> {
    /// The run of `study` with `options`.
    ///
    /// Errors: an intersample count out of range, or seeks through the loop on a bench
    /// without one.
    pub fn new(study: &'a Study, options: Options) -> Result<Self> {
        crate::lti::sampled::check_points(options.intersample)?;
        let comp = if options.open_loop {
            None
        } else {
            Some(
                study
                    .design()
                    .compensator_for("running the final-state seeks through the loop")?,
            )
        };
        Ok(Self {
            study,
            options,
            comp,
        })
    }

    /// How many members the run judges: the population's (at loop gain 0 % for
    /// feedforward alone), else the cases with a physical model, else the full-order
    /// model alone.
    pub fn judged_count(&self) -> usize {
        match self.study.population() {
            Some(pop) if self.options.open_loop => (0..pop.count)
                .filter(|&i| {
                    pop.params(i)
                        .iter()
                        .all(|(p, v)| *p != ParamId::LoopGainPercent || *v == 0.0)
                })
                .count(),
            Some(pop) => pop.count,
            None => self
                .study
                .cases()
                .iter()
                .filter(|c| c.family.is_some())
                .count()
                .max(1),
        }
    }

    /// Estimated work of [`FeedforwardRun::run`] in multiply-adds, before it starts:
    /// members × the sweep's values × the methods (three final-state, PI, and CLI
    /// through the loop) × grid points of a seek's horizon
    /// × the model's order (each grid point is a row of the state; each sample a state
    /// update), with the horizon of the full-order model's slowest mode (through the loop,
    /// the nominal loop's), plus `fsc-robust`'s normal equations (N² per grid point of
    /// each member's residual window). Errors: the models cannot be sampled.
    pub fn work(&self) -> Result<f64> {
        let study = self.study;
        let fs = study.fs();
        let order = self.design_family().realization(fs)?.order() as f64;
        let members = self.judged_count();
        let longest = study
            .sweep_values()
            .iter()
            .map(|v| v * study.time_unit())
            .fold(0.0, f64::max);
        let rho = if self.options.open_loop {
            self.design_family()
                .zpk(fs)?
                .poles
                .iter()
                .map(|p| p.norm())
                .filter(|r| *r < 1.0 - 1e-9)
                .fold(0.0, f64::max)
        } else {
            study
                .design()
                .nominal_loop_poles()
                .iter()
                .map(|p| p.norm())
                .fold(0.0, f64::max)
        };
        let horizon = (longest + decay_samples(rho) as f64).min(HORIZON_CAP as f64);
        let m = self.options.intersample as f64;
        let (members, steps) = (members as f64, study.sweep_values().len() as f64);
        // The judge: every member's grid over its horizon, per method and N — the
        // final-state methods, and PI (and CLI through the loop) at every sweep value.
        let paper = if self.options.open_loop { 1.0 } else { 2.0 };
        let methods = FscMethod::ALL.len() as f64 + paper;
        let judge = members * steps * methods * horizon * (m * order + order * order);
        // fsc-robust's normal equations: N² per grid point of each member's 10 ms window.
        let window = 0.01 * fs * m;
        let normal = members * steps * window * longest * longest;
        Ok(judge + normal)
    }

    /// The full-order model the inputs are designed on.
    fn design_family(&self) -> &Family {
        self.study
            .population()
            .and_then(|p| p.base.as_ref())
            .unwrap_or_else(|| self.study.family())
    }

    /// Member `name` of model `fam` (loop-gain error `loop_gain` percent), ready to judge.
    fn ready(&self, name: String, fam: &Family, loop_gain: f64) -> Result<Judged> {
        let fs = self.study.fs();
        let sampled = fam.realization(fs).map_err(|e| in_member(&name, &e))?;
        let grid = sampled
            .intersample(self.options.intersample)
            .map_err(|e| in_member(&name, &e))?;
        let plant = fam.zpk(fs).map_err(|e| in_member(&name, &e))?;
        let rho = plant
            .poles
            .iter()
            .map(|p| p.norm())
            .filter(|r| *r < 1.0 - 1e-9)
            .fold(0.0, f64::max);
        Ok(Judged {
            name,
            sampled,
            grid,
            plant,
            decay: decay_samples(rho),
            loop_gain,
        })
    }

    /// The members judged: the population's (at loop gain 0 % for feedforward alone),
    /// else the cases with a physical model (a case known by its samples only has no
    /// state to steer nor output between the samples), else the full-order model alone.
    fn judged(&self) -> Result<Vec<Judged>> {
        let (study, fs) = (self.study, self.study.fs());
        let mut out = Vec::new();
        let mut add = |name: String, fam: &Family, loop_gain: f64| -> Result<()> {
            out.push(self.ready(name, fam, loop_gain)?);
            Ok(())
        };
        if let Some(pop) = study.population() {
            for i in 0..pop.count {
                let loop_gain = pop
                    .params(i)
                    .iter()
                    .find(|(p, _)| *p == ParamId::LoopGainPercent)
                    .map_or(0.0, |(_, v)| *v);
                if self.options.open_loop && loop_gain != 0.0 {
                    continue;
                }
                let fam = pop.member_family(i, study.family(), fs)?;
                let name = match &pop.variants {
                    Some(v) => format!("#{i} {}", v.name(i)),
                    None => format!("member #{i}"),
                };
                add(name, &fam, loop_gain)?;
            }
        } else {
            // The cases with a physical model; the full-order model when none has.
            for case in study.cases() {
                if let Some(fam) = &case.family {
                    add(case.name.clone(), fam, 0.0)?;
                }
            }
            if study.cases().iter().all(|c| c.family.is_none()) {
                add("full-order model".into(), self.design_family(), 0.0)?;
            }
        }
        Ok(out)
    }

    /// What every input and judge of the run shares: the models, the members, the
    /// weighting and the residual's window.
    fn setup(&self) -> Result<Setup> {
        self.setup_with(self.judged()?)
    }

    /// [`FeedforwardRun::setup`] with `members` judged.
    fn setup_with(&self, members: Vec<Judged>) -> Result<Setup> {
        let study = self.study;
        let (fs, distance) = (study.fs(), study.distance());
        Ok(Setup {
            full: RestToRest::new(&self.design_family().realization(fs)?, distance)?,
            nominal: RestToRest::new(&study.family().realization(fs)?, distance)?,
            members,
            shaping: Shaping::around(resonances(self.design_family())),
            window: (0.01 * fs).round().max(1.0) as usize,
        })
    }

    /// The input of `method` in `n` steps.
    fn input(&self, setup: &Setup, method: FscMethod, n: usize) -> Result<Vec<f64>> {
        let study = self.study;
        match method {
            FscMethod::Fsc => final_state::minimum_norm(&setup.full, n),
            FscMethod::Shaped => final_state::shaped(&setup.full, n, &setup.shaping, study.fs()),
            FscMethod::Robust => {
                let members: Vec<RobustMember> = setup
                    .members
                    .iter()
                    .map(|m| {
                        let mut unit = vec![0.0; n + setup.window + 1];
                        unit[0] = 1.0;
                        RobustMember {
                            impulse: m.grid.output(&unit),
                            target: study.distance(),
                        }
                    })
                    .collect();
                let weights = RobustWeights {
                    per_sample: self.options.intersample,
                    window: setup.window,
                    limit: study.design_space().actuator_limit,
                    ..RobustWeights::default()
                };
                final_state::robust(&setup.nominal, &members, n, &weights)
            }
        }
    }

    /// Every FSC method at every `N` of the study's sweep (its values in samples, from the
    /// model's shortest `N` up).
    pub fn run(&self) -> Result<FeedforwardResult> {
        let study = self.study;
        let setup = self.setup()?;
        let shortest = setup.full.shortest().max(setup.nominal.shortest());
        let mut steps: Vec<usize> = study
            .sweep_values()
            .iter()
            .map(|v| (v * study.time_unit()).round() as usize)
            .filter(|&n| n >= shortest && n <= MAX_FSC_STEPS)
            .collect();
        steps.sort_unstable();
        steps.dedup();
        if steps.is_empty() {
            return Err(Error::Invalid {
                what: "the sweep as final-state steps N".into(),
                why: format!("no sweep value reaches the model's shortest N = {shortest} samples"),
            });
        }
        let mut rows = Vec::new();
        let mut skipped = Vec::new();
        for &n in &steps {
            for method in FscMethod::ALL {
                // An N the method cannot design (too few steps for the actuator limit)
                // is a row of its own kind, not the end of the run.
                let input = match self.input(&setup, method, n) {
                    Ok(u) => u,
                    Err(e) => {
                        skipped.push(Skipped {
                            method: SeekMethod::Fsc(method),
                            steps: Some(n),
                            why: e.to_string(),
                        });
                        continue;
                    }
                };
                // The members on all cores (in their order).
                let verdicts = setup
                    .members
                    .par_iter()
                    .map(|m| self.judge(m, &setup.full, &input))
                    .collect();
                rows.push(StepsResult {
                    method: SeekMethod::Fsc(method),
                    steps: n,
                    value: n as f64,
                    input,
                    verdicts,
                });
            }
        }
        // The paper's two after the final-state rows, for comparison.
        self.paper_rows(&setup, &mut rows, &mut skipped)?;
        let mut res = FeedforwardResult {
            options: self.options,
            members: setup.members.iter().map(|m| m.name.clone()).collect(),
            not_judged: match study.population() {
                Some(_) => Vec::new(),
                None => study
                    .cases()
                    .iter()
                    .filter(|c| c.family.is_none())
                    .map(|c| c.name.clone())
                    .collect(),
            },
            loop_gains: setup.members.iter().map(|m| m.loop_gain).collect(),
            distance: study.distance(),
            band: study.band_width(),
            rows,
            skipped,
            residuals: Vec::new(),
            rigid_gain: rigid_gain(self.design_family()),
            slew_limit: study.design_space().slew_limit,
            fs: study.fs(),
        };
        let limit = study.design_space().actuator_limit;
        res.residuals = SeekMethod::ALL
            .iter()
            .filter_map(|&m| {
                let row = res.best(m, limit)?;
                Some((m, row.steps, self.residual(&setup, row)?))
            })
            .collect();
        Ok(res)
    }

    /// The head on the judge's grid and the plant input, for member `m` and input `u`
    /// (held at the rest input after it).
    fn head(&self, m: &Judged, model: &RestToRest, u: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let plant_input = if let Some(c) = self.comp {
            let decay = loop_decay(&m.plant, c);
            let r = self.reference(model, u, Self::loop_len(m, u, decay));
            loop_input(&Loop::new(&m.plant, c), &r, model, u)
        } else {
            let len = (u.len() + m.sampled.lag())
                .saturating_add(m.decay)
                .min(HORIZON_CAP);
            model.held(u, len)
        };
        (m.grid.output(&plant_input), plant_input)
    }

    /// Samples of member `m`'s seek with `u` through a loop whose slowest mode decays to
    /// 1e-10 in `decay` samples: the input, the plant's lag, that decay (capped).
    fn loop_len(m: &Judged, u: &[f64], decay: usize) -> usize {
        (u.len() + m.sampled.lag())
            .saturating_add(decay)
            .min(HORIZON_CAP)
    }

    /// `r` for the input `u` over `len` samples: the nominal model's response to it held,
    /// so the loop sees no error on the nominal plant.
    fn reference(&self, model: &RestToRest, u: &[f64], len: usize) -> Vec<f64> {
        crate::lti::Sections::from_zpk(self.study.design().nominal()).filter(&model.held(u, len))
    }

    /// One member's seek with the input `u`.
    fn judge(&self, m: &Judged, model: &RestToRest, u: &[f64]) -> Verdict {
        let (y, plant_input) = self.head(m, model, u);
        let study = self.study;
        verdict(
            &y,
            &plant_input,
            self.options.intersample,
            study.distance(),
            study.band_width(),
        )
    }

    /// The residual vibration of the row's worst member: from its seek time (or the end
    /// of the input, unsettled) to 10 ms later.
    fn residual(&self, setup: &Setup, row: &StepsResult) -> Option<Residual> {
        let (k, v) = row.verdicts.iter().enumerate().max_by(|a, b| {
            let t = |v: &Verdict| v.seek.unwrap_or(f64::INFINITY);
            t(a.1).total_cmp(&t(b.1))
        })?;
        let m = setup.members.get(k)?;
        let (y, _) = match row.method {
            SeekMethod::Fsc(_) => self.head(m, &setup.full, &row.input),
            SeekMethod::Paper(arch) => {
                let len = self.paper_horizon(m, arch).ok()?;
                self.paper_head(m, arch, row.value / self.study.time_unit(), len)
            }
        };
        let per = self.options.intersample;
        let from = v.seek.unwrap_or(row.value);
        let start = (from * per as f64).round() as usize;
        let len = (0.01 * self.study.fs() * per as f64).round() as usize;
        let d = self.study.distance();
        let e: Vec<f64> = y.iter().skip(start).take(len).map(|v| v - d).collect();
        let (hz, amplitude) =
            spectrum::amplitude_spectrum(&e, 1.0 / (self.study.fs() * per as f64));
        Some(Residual {
            member: m.name.clone(),
            from,
            hz,
            amplitude,
        })
    }
}

/// Samples for the slowest pole of plant `p`'s loop with `c` to decay to 1e-10 (the cap
/// when its poles cannot be found).
fn loop_decay(p: &Zpk, c: &Zpk) -> usize {
    Loop::poles(p, c).map_or(HORIZON_CAP, |poles| {
        decay_samples(poles.iter().map(|z| z.norm()).fold(0.0, f64::max))
    })
}

/// The plant input of a seek through `sim` with `r` (as long as the seek) and `u_ff` the
/// input `u` held at the model's rest input.
fn loop_input(sim: &Loop, r: &[f64], model: &RestToRest, u: &[f64]) -> Vec<f64> {
    let len = r.len();
    let u_ff = model.held(u, len);
    let mut u_out = vec![0.0; len];
    let mut y = vec![0.0; len];
    sim.simulate(r, &u_ff, &mut u_out, &mut y);
    u_out
}

fn in_member(name: &str, e: &Error) -> Error {
    Error::Invalid {
        what: format!("member {name}"),
        why: e.to_string(),
    }
}

/// The resonances `fsc-shaped` keeps the input away from: the family's modes.
fn resonances(f: &Family) -> Vec<f64> {
    (0..f.mode_count())
        .filter_map(|i| match f.mode(i)? {
            ModalTerm::Mode { hz, .. } if hz > 0.0 => Some(hz),
            _ => None,
        })
        .collect()
}

/// `K` of the rigid body `K/s²` of a modal family (its gain times the rigid term's).
fn rigid_gain(f: &Family) -> Option<f64> {
    match f {
        Family::Modal { terms, gain, .. } => terms.iter().find_map(|t| match t {
            ModalTerm::Rigid { gain: k } => Some(k * gain),
            ModalTerm::Mode { hz, gain: k, .. } if *hz == 0.0 => Some(k * gain),
            _ => None,
        }),
        _ => None,
    }
}
